// SPDX-License-Identifier: MIT
/// @file Inputs and outputs of the georeferencing tiers and the uncertainty: the flight log's
/// optional camera columns (CSV and SRT, byte-identical without them), the registration error
/// file, and the dataset CSV's uncertainty columns.
#include <doctest/doctest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/reg_sigma.hpp"
#include "test_support.hpp"

namespace {
std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
}  // namespace

using namespace geotrack;

TEST_CASE("flight log: camera columns round-trip through CSV and SRT and a log without them is written as before") {
  test::TempDir dir;
  io::FlightLog log(2);
  for (int k = 0; k < 2; ++k) {
    log[k].frame = k, log[k].timestamp = "2000-01-01 00:00:00.0" + std::to_string(k * 33);
    log[k].focal_len = 24.0, log[k].latitude = 37.39, log[k].longitude = 126.64, log[k].rel_alt = 125.5;
  }
  io::write_flight_log(dir / "plain.csv", log);
  const std::string plain = read_text(dir / "plain.csv");
  CHECK(plain.substr(0, plain.find('\n')) ==
        "frame,timestamp,iso,shutter,fnum,ev,ct,color_md,focal_len,latitude,longitude,rel_alt,abs_alt");
  log[0].gb_yaw = -12.5, log[0].gb_pitch = -90.0, log[0].gb_roll = 0.0, log[0].camera = "mavic3";
  log[0].sensor_w_mm = 17.3, log[0].sensor_h_mm = 13.0;
  io::write_flight_log(dir / "cam.csv", log);
  const io::FlightLog back = io::read_flight_log(dir / "cam.csv");
  REQUIRE(back.size() == 2);
  CHECK(*back[0].gb_yaw == -12.5);
  CHECK(*back[0].gb_pitch == -90);
  CHECK(back[0].camera == "mavic3");
  CHECK(*back[0].sensor_w_mm == 17.3);
  CHECK_FALSE(back[1].gb_yaw.has_value());
  // SRT: the gimbal angles in a bracket as newer DJI firmware writes them
  io::write_dji_srt(dir / "cam.srt", log);
  const io::FlightLog srt = io::read_dji_srt(dir / "cam.srt");
  REQUIRE(srt.size() == 2);
  CHECK(*srt[0].gb_yaw == -12.5);
  CHECK(*srt[0].gb_pitch == -90);
  CHECK(*srt[0].rel_alt == 125.5);
  CHECK_FALSE(srt[1].gb_yaw.has_value());
  std::ofstream(dir / "m30.srt")
      << "1\n00:00:00,000 --> 00:00:00,033\n<font size=\"28\">FrameCnt: 1, DiffTime: 33ms\n"
         "2023-05-01 10:00:00.000\n[latitude: 47.1] [longitude: 8.5] [rel_alt: 80.0 abs_alt: 500.0] "
         "[gb_yaw: 171.3 gb_pitch: -89.9 gb_roll: 0.0] </font>\n";
  const auto m = io::read_dji_srt(dir / "m30.srt");
  REQUIRE(m.size() == 1);
  CHECK(*m[0].gb_yaw == doctest::Approx(171.3));
  CHECK(*m[0].gb_pitch == doctest::Approx(-89.9));
}

TEST_CASE("registration error file: round trip and bad lines name the line and field") {
  test::TempDir dir;
  const std::map<FrameIndex, double> s = {{1, 0.21}, {2, 0.1875}, {5, 1.5}};
  io::write_reg_sigma(dir / "v_reg_sigma.txt", s);
  CHECK(io::read_reg_sigma(dir / "v_reg_sigma.txt") == s);
  std::ofstream(dir / "bad.txt") << "1 0.2\n2 x\n";
  try {
    (void)io::read_reg_sigma(dir / "bad.txt");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("bad.txt:2") != std::string::npos);
    CHECK(std::string(e.what()).find("sigma_px") != std::string::npos);
  }
  std::ofstream(dir / "twice.txt") << "1 0.2\n1 0.3\n";
  CHECK_THROWS_AS((void)io::read_reg_sigma(dir / "twice.txt"), Error);
  std::ofstream(dir / "neg.txt") << "1 -0.2\n";
  CHECK_THROWS_AS((void)io::read_reg_sigma(dir / "neg.txt"), Error);
}

TEST_CASE("dataset CSV: the uncertainty columns come last and rounded and read back") {
  traffic::DatasetTable t;
  t.resize(2);
  for (std::size_t i = 0; i < 2; ++i) {
    t.vehicle_id[i] = 1, t.frame[i] = static_cast<FrameIndex>(i), t.visibility[i] = 1;
    t.ortho_x[i] = t.ortho_y[i] = t.latitude[i] = t.longitude[i] = std::nan("");
    t.local_x[i] = 10.0 + static_cast<double>(i), t.local_y[i] = -5.0;
    t.length_m[i] = 4.5, t.width_m[i] = 1.9, t.speed_kmh[i] = i ? 36.04 : std::nan(""), t.accel_mps2[i] = std::nan("");
  }
  const std::string before = io::format_dataset(t);
  CHECK(before.find("Sigma") == std::string::npos);
  t.has_uncertainty = true;
  t.position_sigma_m = {0.12345, 0.2};
  t.speed_sigma_kmh = {std::nan(""), 0.7351};
  t.length_sigma_m = {0.0812, 0.0812};
  t.width_sigma_m = {0.0433, 0.0433};
  const std::string s = io::format_dataset(t);
  CHECK(s.substr(0, s.find('\n')).ends_with(",Visibility,Position_Sigma,Speed_Sigma,Length_Sigma,Width_Sigma"));
  CHECK(s.find(",1,0.123,,0.081,0.043\n") != std::string::npos);
  CHECK(s.find(",1,0.2,0.74,0.081,0.043\n") != std::string::npos);
  test::TempDir dir;
  io::write_dataset(dir / "u.csv", t);
  const auto back = io::read_dataset(dir / "u.csv");
  CHECK(back.has_uncertainty);
  CHECK(back.position_sigma_m[0] == doctest::Approx(0.123));
  CHECK(std::isnan(back.speed_sigma_kmh[0]));
  CHECK(std::isnan(back.ortho_x[0]));
}
