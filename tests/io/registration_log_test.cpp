// SPDX-License-Identifier: MIT
/// @file The per-frame registration log `<video>_registration.csv` (io/registration_log.hpp).
#include <doctest/doctest.h>

#include "geotrack/io/registration_log.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
// The header, then `rows`, streamed (GCC 12 -O2 reports a false -Warray-bounds inside
// std::string's operator+ for `std::string(header) + rows`).
void write_with_header(const std::filesystem::path& path, std::string_view rows) {
  io::AtomicWriter w(path);
  w.stream() << io::kRegistrationLogHeader << rows;
  w.commit();
}
}  // namespace

TEST_CASE("registration log round-trips and names the file line and field of a bad row") {
  test::TempDir dir;
  const io::RegistrationLog log{
      {0, "reference", 0, 0, "none"}, {1, "ok", 812, 640, "none"}, {2, "no_consensus", 9, 0, "last_good"}};
  io::write_registration_log(dir / "v_registration.csv", log);
  CHECK(io::read_file(dir / "v_registration.csv")
            .rfind("frame,status,good_matches,inliers,fallback\n0,reference,0,0,none\n1,ok,812,640,none\n", 0) == 0);
  const auto back = io::read_registration_log(dir / "v_registration.csv");
  REQUIRE(back.size() == 3);
  CHECK(back[1].frame == 1);
  CHECK(back[1].inliers == 640);
  CHECK(back[1].good_matches == 812);
  CHECK(back[2].status == "no_consensus");
  CHECK(back[2].fallback == "last_good");
  write_with_header(dir / "bad.csv", "\n0,ok,5,x,none\n");
  CHECK_THROWS_WITH_AS((void)io::read_registration_log(dir / "bad.csv"), doctest::Contains("bad.csv:2"), Error);
  CHECK_THROWS_WITH_AS((void)io::read_registration_log(dir / "bad.csv"), doctest::Contains("inliers"), Error);
  write_with_header(dir / "neg.csv", "\n0,ok,-5,1,none\n");
  CHECK_THROWS_WITH_AS((void)io::read_registration_log(dir / "neg.csv"), doctest::Contains("good_matches"), Error);
  io::write_file_atomic(dir / "hdr.csv", "frame,status\n");
  CHECK_THROWS_WITH_AS((void)io::read_registration_log(dir / "hdr.csv"), doctest::Contains("expected the header"),
                       Error);
}
