// SPDX-License-Identifier: MIT
/// @file The data of the interactive report of one processed video, as compact JSON: per vehicle
/// its summary (from every CSV row) and its display path (rows kept by traffic::simplify_*,
/// within a stated tolerance: display only, the CSV holds the data), raw vs stabilised paths,
/// lane changes, the space-time diagram of every lane, registration quality per frame, the flight
/// log, the findings of check-dataset / check-log and the run's provenance.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/csv_table.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/registration_log.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/simplify.hpp"
#include "geotrack/traffic/space_time.hpp"
#include "geotrack/version.hpp"
#include "geotrack/wrangling/dataset_checks.hpp"
#include "geotrack/wrangling/log_checks.hpp"
#include "geotrack/report/json_out.hpp"
#include "geotrack/report/run_files.hpp"

namespace geotrack::report {

/// How the report is built. The tolerances bound what the page draws, not the data: every
/// dropped row lies within them of the drawn line (traffic/simplify.hpp).
struct ReportOptions {
  double path_tolerance_px = 1.0;    ///< display paths: synchronised distance (orthophoto px), >= 0
  double speed_tolerance_kmh = 0.5;  ///< speed profile (km/h), >= 0
  double accel_tolerance = 0.1;      ///< acceleration profile (m/s^2), >= 0
  double st_tolerance_m = 0.25;      ///< space-time diagrams: distance (m), >= 0
  double fps = 0;                    ///< frames/s; 0 = from the run's summary, else 29.97002997
  int frame_w = 0, frame_h = 0;      ///< video frame size (px); 0 = from the run's summary or video, else 3840 x 2160
  int background_max_px = 2048;      ///< longest side of the embedded background (px), >= 64
  int jpeg_quality = 85;             ///< JPEG quality of the embedded background, 1..100
  std::string title;                 ///< page title; '' = the stem
  std::string csv_href;              ///< link to the full CSV, relative to the report; '' = the CSV's path
  wrangling::DatasetCheckOptions dataset_checks{};
  wrangling::LogCheckOptions log_checks{};
};

/// @throws Error naming the option and value.
inline void validate(const ReportOptions& o) {
  const auto bad = [](const char* f, double v, const char* what) {
    return make_error({"", 0, f}, what, std::to_string(v));
  };
  if (!(o.path_tolerance_px >= 0)) throw bad("path_tolerance_px", o.path_tolerance_px, "expected >= 0");
  if (!(o.speed_tolerance_kmh >= 0)) throw bad("speed_tolerance_kmh", o.speed_tolerance_kmh, "expected >= 0");
  if (!(o.accel_tolerance >= 0)) throw bad("accel_tolerance", o.accel_tolerance, "expected >= 0");
  if (!(o.st_tolerance_m >= 0)) throw bad("st_tolerance_m", o.st_tolerance_m, "expected >= 0");
  if (!(o.fps >= 0)) throw bad("fps", o.fps, "expected > 0 (or 0 = from the run)");
  if (o.frame_w < 0 || o.frame_h < 0) throw bad("frame_size", o.frame_w, "expected positive sizes");
  if (o.background_max_px < 64) throw bad("background_max_px", o.background_max_px, "expected >= 64");
  if (o.jpeg_quality < 1 || o.jpeg_quality > 100) throw bad("jpeg_quality", o.jpeg_quality, "expected 1..100");
}

/// What the report holds, for the command's summary line and the batch index.
struct ReportSummary {
  std::size_t vehicles = 0, rows = 0, kept = 0, frames = 0;
  std::size_t findings = 0, errors = 0, warnings = 0, registration_failures = 0;
  double fps = 0, duration_s = 0, mean_speed_kmh = 0;
  std::string background;  ///< orthophoto, reference frame or none
};

/// The page's data (JSON text) and its background image (a data: URI, or '').
struct ReportData {
  std::string json;
  std::string background_uri;
  ReportSummary summary;
};

namespace detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline nlohmann::json read_json_or_null(const fs::path& p) {
  if (p.empty()) return nullptr;
  try {
    return nlohmann::json::parse(io::read_file(p));
  } catch (const nlohmann::json::parse_error& e) {
    throw make_error({p.string()}, std::string("invalid JSON: ") + e.what());
  }
}

inline std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

/// Size and modification time of an input file, for the provenance table.
inline nlohmann::json file_entry(const fs::path& p) {
  if (p.empty()) return nullptr;
  std::error_code ec;
  nlohmann::json j = {{"path", p.string()}};
  const auto size = fs::file_size(p, ec);
  if (!ec) j["bytes"] = size;
  return j;
}

struct Background {
  std::string uri, kind = "none", source;
  double x0 = 0, y0 = 0, scale = 1;  ///< image px = (ortho px - x0) * scale
  int w = 0, h = 0;
};

inline std::string encode_jpeg(const cv::Mat& img, int quality) {
  std::vector<uchar> buf;
  if (!cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw Error("cannot encode the background as JPEG");
  return "data:image/jpeg;base64," + base64(std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

/// The orthophoto (scaled to fit), else the video's reference frame warped into orthophoto
/// pixels by the reference -> orthophoto homography, else none.
inline Background load_background(const RunFiles& f, const ReportOptions& o, const Homography* ortho_from_ref,
                                  FrameIndex ref_frame) {
  Background b;
  if (!f.background.empty()) {
    cv::Mat img = cv::imread(f.background.string(), cv::IMREAD_COLOR);
    if (img.empty()) throw make_error({f.background.string()}, "cannot read the background image");
    const double s = std::min(1.0, static_cast<double>(o.background_max_px) / std::max(img.cols, img.rows));
    if (s < 1) cv::resize(img, img, cv::Size(), s, s, cv::INTER_AREA);
    b.kind = "orthophoto", b.source = f.background.string(), b.scale = s, b.w = img.cols, b.h = img.rows;
    b.uri = encode_jpeg(img, o.jpeg_quality);
    return b;
  }
  if (f.video.empty() || ortho_from_ref == nullptr) return b;
  cv::VideoCapture cap(f.video.string());
  cv::Mat frame;
  if (!cap.isOpened()) return b;
  if (ref_frame > 0) cap.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(ref_frame));
  if (!cap.read(frame) || frame.empty()) return b;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  const Vec2 corners[4] = {{0, 0}, {frame.cols - 1.0, 0}, {frame.cols - 1.0, frame.rows - 1.0}, {0, frame.rows - 1.0}};
  for (const auto& c : corners) {
    const auto m = apply(*ortho_from_ref, c);
    if (!m) return b;
    x0 = std::min(x0, m.point.x()), y0 = std::min(y0, m.point.y()), x1 = std::max(x1, m.point.x()),
    y1 = std::max(y1, m.point.y());
  }
  const double s = std::min(1.0, static_cast<double>(o.background_max_px) / std::max(x1 - x0, y1 - y0));
  Eigen::Matrix3d S;
  S << s, 0, -s * x0, 0, s, -s * y0, 0, 0, 1;
  const Eigen::Matrix3d M = S * *ortho_from_ref;
  cv::Mat Mcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Mcv.at<double>(r, c) = M(r, c);
  cv::Mat out;
  cv::warpPerspective(frame, out, Mcv,
                      cv::Size(static_cast<int>(std::ceil((x1 - x0) * s)), static_cast<int>(std::ceil((y1 - y0) * s))));
  b.kind = "reference frame", b.source = f.video.string() + " frame " + std::to_string(ref_frame);
  b.x0 = x0, b.y0 = y0, b.scale = s, b.w = out.cols, b.h = out.rows;
  b.uri = encode_jpeg(out, o.jpeg_quality);
  return b;
}

/// Kept rows of a vehicle for display: the union of its path's, speed's and acceleration's.
inline std::vector<std::size_t> display_rows(const traffic::DatasetTable& d, const std::vector<std::size_t>& rows,
                                             const ReportOptions& o) {
  std::vector<double> t, x, y, v, a;
  for (const auto i : rows) {
    t.push_back(static_cast<double>(d.frame[i])), x.push_back(d.ortho_x[i]), y.push_back(d.ortho_y[i]);
    v.push_back(d.speed_kmh[i]), a.push_back(d.accel_mps2[i]);
  }
  const std::vector<std::vector<std::size_t>> sets{traffic::simplify_trajectory(t, x, y, o.path_tolerance_px),
                                                   traffic::simplify_series(t, v, o.speed_tolerance_kmh),
                                                   traffic::simplify_series(t, a, o.accel_tolerance)};
  std::vector<std::size_t> out;
  for (const auto k : traffic::union_indices(sets)) out.push_back(rows[k]);
  return out;
}

/// The run's inputs, read once: what every section of the report's data is built from.
struct ReportInputs {
  traffic::DatasetTable d;
  nlohmann::json prov, exsum;  ///< batch's provenance record and extract's summary (null when absent)
  double fps = 0;              ///< frames/s
  int fw = 0, fh = 0;          ///< video frame size (px)
  std::map<TrackId, std::vector<std::size_t>> by_id;  ///< vehicles in ID order, rows in frame order
  FrameIndex fmin = 0, fmax = 0;                      ///< the dataset's first and last frame
  io::FrameHomographies vid;
  std::optional<Homography> ortho_from_ref;
  io::RegistrationLog reglog;
  FrameIndex ref_frame = 0;
  std::optional<TrackTable> tracks;  ///< the track file, for raw paths
};

/// Reads the dataset, the summaries, the homographies, the registration log and the track file;
/// the frame rate and size from the options, else the run's summary or video, else the defaults.
inline ReportInputs read_report_inputs(const RunFiles& f, const ReportOptions& opt) {
  ReportInputs in;
  in.d = io::read_dataset(f.csv);
  const traffic::DatasetTable& d = in.d;
  in.prov = read_json_or_null(f.provenance);
  in.exsum = read_json_or_null(f.extract_summary);
  const nlohmann::json& exsum = in.exsum;
  double fps = opt.fps;
  if (!(fps > 0) && exsum.is_object() && exsum.contains("fps") && exsum["fps"].is_number())
    fps = exsum["fps"].get<double>();
  if (!(fps > 0)) fps = 30000.0 / 1001.0;
  int fw = opt.frame_w, fh = opt.frame_h;
  if ((fw == 0 || fh == 0) && exsum.is_object() && exsum.contains("width") && exsum.contains("height"))
    fw = exsum["width"].get<int>(), fh = exsum["height"].get<int>();
  if (fw == 0 || fh == 0) {
    cv::VideoCapture cap;
    if (!f.video.empty() && cap.open(f.video.string()))
      fw = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)),
      fh = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  }
  if (fw <= 0 || fh <= 0) fw = 3840, fh = 2160;
  in.fps = fps, in.fw = fw, in.fh = fh;

  // Vehicles in ID order, rows in frame order.
  for (std::size_t i = 0; i < d.size(); ++i) in.by_id[d.vehicle_id[i]].push_back(i);
  for (auto& [id, r] : in.by_id)
    std::stable_sort(r.begin(), r.end(), [&](std::size_t a, std::size_t b) { return d.frame[a] < d.frame[b]; });
  if (!d.empty()) {
    in.fmin = *std::min_element(d.frame.begin(), d.frame.end());
    in.fmax = *std::max_element(d.frame.begin(), d.frame.end());
  }

  // Registration: homographies, log, corner displacement; the track file for raw paths.
  if (!f.vid_transf.empty()) in.vid = io::read_vid_transf(f.vid_transf);
  if (!f.geo_transf.empty()) in.ortho_from_ref = io::read_geo_transf(f.geo_transf);
  if (!f.registration.empty()) in.reglog = io::read_registration_log(f.registration);
  for (const auto& r : in.reglog)
    if (r.status == "reference") in.ref_frame = r.frame;
  if (in.reglog.empty() && !in.vid.empty()) in.ref_frame = in.vid.begin()->first - 1;
  if (!f.tracks.empty()) in.tracks = io::read_tracks(f.tracks);
  return in;
}

/// "meta": title, frame rate and size, frame range, the CSV, metres per orthophoto pixel, tolerances.
inline void append_meta(std::string& s, const ReportInputs& in, const RunFiles& f, const ReportOptions& opt) {
  const traffic::DatasetTable& d = in.d;
  nlohmann::ordered_json m;
  m["title"] = opt.title.empty() ? f.stem : opt.title;
  m["stem"] = f.stem;
  m["fps"] = in.fps;
  m["frame_w"] = in.fw, m["frame_h"] = in.fh;
  m["first_frame"] = in.fmin, m["last_frame"] = in.fmax;
  m["reference_frame"] = in.ref_frame;
  m["rows"] = d.size();
  m["csv"] = f.csv.filename().string();
  m["csv_href"] = opt.csv_href.empty() ? f.csv.string() : opt.csv_href;
  m["has_road"] = d.has_road;
  // metres per orthophoto pixel: the two rows farthest apart of the longest-travelling vehicle
  double best = 0, mpp = 0;
  for (const auto& [id, r] : in.by_id) {
    const std::size_t a = r.front(), b = r.back();
    const double px = std::hypot(d.ortho_x[b] - d.ortho_x[a], d.ortho_y[b] - d.ortho_y[a]);
    const double metres = std::hypot(d.local_x[b] - d.local_x[a], d.local_y[b] - d.local_y[a]);
    if (std::isfinite(px) && std::isfinite(metres) && px > best) best = px, mpp = metres / px;
  }
  m["m_per_px"] = mpp;
  m["tolerances"] = {{"path_px", opt.path_tolerance_px},
                     {"speed_kmh", opt.speed_tolerance_kmh},
                     {"accel_mps2", opt.accel_tolerance},
                     {"st_m", opt.st_tolerance_m}};
  m["classes"] = io::paper_class_names();
  append_key(s, "meta", true);
  s += m.dump();
}

/// "bg": the background's placement; its image goes to `out.background_uri`.
inline void append_background(ReportData& out, const ReportInputs& in, const RunFiles& f, const ReportOptions& opt) {
  const Background bg = load_background(f, opt, in.ortho_from_ref ? &*in.ortho_from_ref : nullptr, in.ref_frame);
  out.background_uri = bg.uri;
  out.summary.background = bg.kind;
  std::string& s = out.json;
  append_key(s, "bg");
  s += nlohmann::json{{"kind", bg.kind},   {"source", bg.source}, {"x0", bg.x0}, {"y0", bg.y0},
                      {"scale", bg.scale}, {"w", bg.w},           {"h", bg.h}}
           .dump();
}

/// Appends one vehicle's lane changes to `lanes_json`: [[frame, from section, from lane, to
/// section, to lane], ...] (an empty list without road sections).
inline void append_lane_changes(std::string& lanes_json, const traffic::DatasetTable& d,
                                const std::vector<std::size_t>& r) {
  lanes_json += '[';
  if (d.has_road) {
    std::string psec;
    std::int64_t plane = traffic::kNoLane;
    bool first = true, any = false;
    for (const auto i : r) {
      if (d.lane[i] == traffic::kNoLane || d.road_section[i].empty()) continue;
      if (!first && (d.lane[i] != plane || d.road_section[i] != psec)) {
        if (any) lanes_json += ',';
        any = true;
        lanes_json += '[' + std::to_string(d.frame[i]) + ',';
        append_string(lanes_json, psec);
        lanes_json += ',' + std::to_string(plane) + ',';
        append_string(lanes_json, d.road_section[i]);
        lanes_json += ',' + std::to_string(d.lane[i]) + ']';
      }
      first = false, psec = d.road_section[i], plane = d.lane[i];
    }
  }
  lanes_json += ']';
}

/// The vehicles' columns: summaries from every row, display rows kept by the simplifier.
struct VehicleColumns {
  std::vector<TrackId> ids;
  std::vector<double> vlen, vwid, vmean, vmax, amax, dist;
  std::vector<ClassId> vcls;
  std::vector<FrameIndex> f0, f1;
  std::vector<std::size_t> nrows, off{0};
  std::vector<std::size_t> kept_rows;
  std::string lanes_json = "[";
  double speed_sum = 0;
  std::size_t speed_n = 0;
};

inline VehicleColumns collect_vehicles(const ReportInputs& in, const ReportOptions& opt) {
  const traffic::DatasetTable& d = in.d;
  VehicleColumns v;
  for (const auto& [id, r] : in.by_id) {
    v.ids.push_back(id);
    const std::size_t i0 = r.front();
    v.vcls.push_back(d.vehicle_class[i0]), v.vlen.push_back(d.length_m[i0]), v.vwid.push_back(d.width_m[i0]);
    v.f0.push_back(d.frame[r.front()]), v.f1.push_back(d.frame[r.back()]), v.nrows.push_back(r.size());
    double sv = 0, mx = -1, ma = -1, len = 0;
    std::size_t nv = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::size_t i = r[k];
      if (std::isfinite(d.speed_kmh[i])) sv += d.speed_kmh[i], ++nv, mx = std::max(mx, d.speed_kmh[i]);
      if (std::isfinite(d.accel_mps2[i])) ma = std::max(ma, std::abs(d.accel_mps2[i]));
      if (k > 0) {
        const double step = std::hypot(d.local_x[i] - d.local_x[r[k - 1]], d.local_y[i] - d.local_y[r[k - 1]]);
        if (std::isfinite(step)) len += step;
      }
    }
    v.speed_sum += sv, v.speed_n += nv;
    v.vmean.push_back(nv ? sv / static_cast<double>(nv) : kNaN), v.vmax.push_back(mx >= 0 ? mx : kNaN),
        v.amax.push_back(ma >= 0 ? ma : kNaN);
    v.dist.push_back(len);
    const auto kr = display_rows(d, r, opt);
    v.kept_rows.insert(v.kept_rows.end(), kr.begin(), kr.end());
    v.off.push_back(v.kept_rows.size());
    if (v.lanes_json.size() > 1) v.lanes_json += ',';
    append_lane_changes(v.lanes_json, d, r);
  }
  v.lanes_json += ']';
  return v;
}

/// "veh" (per vehicle summaries) and "trk" (the display rows, deltas within each vehicle); the
/// summary's counts, duration and mean speed.
inline void append_vehicles(ReportData& out, const ReportInputs& in, const VehicleColumns& v) {
  const traffic::DatasetTable& d = in.d;
  ReportSummary& sum = out.summary;
  sum.vehicles = v.ids.size(), sum.rows = d.size(), sum.kept = v.kept_rows.size();
  sum.frames = d.empty() ? 0 : static_cast<std::size_t>(in.fmax - in.fmin + 1);
  sum.duration_s = static_cast<double>(sum.frames) / in.fps;
  sum.mean_speed_kmh = v.speed_n ? v.speed_sum / static_cast<double>(v.speed_n) : kNaN;
  std::string& s = out.json;
  append_key(s, "veh");
  s += '{';
  append_key(s, "id", true), append_numbers(s, v.ids, 0);
  append_key(s, "cls"), append_numbers(s, v.vcls, 0);
  append_key(s, "len"), append_numbers(s, v.vlen, 2);
  append_key(s, "wid"), append_numbers(s, v.vwid, 2);
  append_key(s, "vmean"), append_numbers(s, v.vmean, 2);
  append_key(s, "vmax"), append_numbers(s, v.vmax, 2);
  append_key(s, "amax"), append_numbers(s, v.amax, 2);
  append_key(s, "dist"), append_numbers(s, v.dist, 1);
  append_key(s, "f0"), append_numbers(s, v.f0, 0);
  append_key(s, "f1"), append_numbers(s, v.f1, 0);
  append_key(s, "rows"), append_numbers(s, v.nrows, 0);
  append_key(s, "lanes"), s += v.lanes_json;
  s += '}';
  append_key(s, "trk");
  s += '{';
  append_key(s, "off", true), append_numbers(s, v.off, 0);
  const auto col = [&](const char* key, auto get, int dec) {
    append_key(s, key);
    append_array(s, v.kept_rows.size(),
                 [&](std::size_t k) { append_number(s, static_cast<double>(get(v.kept_rows[k])), dec); });
  };
  {
    std::vector<double> kf, kx, ky;
    for (const auto i : v.kept_rows)
      kf.push_back(static_cast<double>(d.frame[i])), kx.push_back(d.ortho_x[i]), ky.push_back(d.ortho_y[i]);
    // frames and coordinates (0.1 px) as deltas within each vehicle; speeds and accelerations as in the CSV
    append_key(s, "f"), append_deltas(s, kf, v.off, 1);
    append_key(s, "x"), append_deltas(s, kx, v.off, 10);
    append_key(s, "y"), append_deltas(s, ky, v.off, 10);
  }
  col(
      "v", [&](std::size_t i) { return d.speed_kmh[i]; }, 2);
  col(
      "a", [&](std::size_t i) { return d.accel_mps2[i]; }, 2);
  s += '}';
}

/// "raw": the track file's unstabilised box centres mapped to the orthophoto by H_ref->ortho,
/// what the trajectory would be without stabilisation, per vehicle of `ids` (null without the
/// track file or the homography). The stabilised path is the dataset's own Ortho_X/Y (the
/// stabilised centres through the same homography: equal within 0.07 px on the geo-trax sample),
/// so it is not stored twice.
inline void append_raw_paths(std::string& s, const ReportInputs& in, const std::vector<TrackId>& ids,
                             const ReportOptions& opt) {
  append_key(s, "raw");
  if (!in.tracks || !in.ortho_from_ref) {
    s += "null";
    return;
  }
  const TrackTable& tracks = *in.tracks;
  std::map<TrackId, std::vector<std::size_t>> trows;
  for (std::size_t i = 0; i < tracks.size(); ++i) trows[tracks.id[i]].push_back(i);
  std::vector<std::size_t> roff{0};
  std::vector<double> rf, rx, ry;
  for (const auto id : ids) {
    const auto it = trows.find(id);
    if (it != trows.end()) {
      auto r = it->second;
      std::stable_sort(r.begin(), r.end(),
                       [&](std::size_t a, std::size_t b) { return tracks.frame[a] < tracks.frame[b]; });
      std::vector<double> t, x, y;
      for (const auto i : r) {
        const auto p = apply(*in.ortho_from_ref, Vec2(tracks.cx[i], tracks.cy[i]));
        t.push_back(static_cast<double>(tracks.frame[i]));
        x.push_back(p ? p.point.x() : kNaN), y.push_back(p ? p.point.y() : kNaN);
      }
      for (const auto k : traffic::simplify_trajectory(t, x, y, opt.path_tolerance_px))
        rf.push_back(t[k]), rx.push_back(x[k]), ry.push_back(y[k]);
    }
    roff.push_back(rf.size());
  }
  s += '{';
  append_key(s, "off", true), append_numbers(s, roff, 0);
  append_key(s, "f"), append_deltas(s, rf, roff, 1);
  append_key(s, "x"), append_deltas(s, rx, roff, 10);
  append_key(s, "y"), append_deltas(s, ry, roff, 10);
  s += '}';
}

/// The pieces of one space-time diagram: (vehicle index, its rows).
using StPieces = std::vector<std::pair<std::size_t, std::vector<std::size_t>>>;

/// Appends one space-time diagram (`first`: no comma before it; set to false): each piece's
/// distance over time (`dist_of` a row), simplified within the space-time tolerance.
inline void append_st_diagram(std::string& s, bool& first, const ReportInputs& in, const std::vector<double>& time,
                              const ReportOptions& opt, const std::string& name, const std::string& section,
                              std::int64_t lane, const StPieces& pieces,
                              const std::function<double(std::size_t)>& dist_of) {
  std::vector<std::size_t> poff{0}, pveh;
  std::vector<double> pt, ps, pv;
  for (const auto& [vi, rows] : pieces) {
    std::vector<double> t, x, y0;
    for (const auto i : rows) t.push_back(time[i]), x.push_back(dist_of(i)), y0.push_back(0);
    // the 1-D distance over time: simplify it as a trajectory with y = 0 (SED = |distance error|)
    for (const auto k : traffic::simplify_trajectory(t, x, y0, opt.st_tolerance_m))
      pt.push_back(t[k]), ps.push_back(x[k]), pv.push_back(in.d.speed_kmh[rows[k]]);
    pveh.push_back(vi), poff.push_back(pt.size());
  }
  if (!first) s += ',';
  first = false;
  s += '{';
  append_key(s, "name", true), append_string(s, name);
  append_key(s, "section"), append_string(s, section);
  append_key(s, "lane"), s += std::to_string(lane);
  append_key(s, "veh"), append_numbers(s, pveh, 0);
  append_key(s, "off"), append_numbers(s, poff, 0);
  append_key(s, "t"), append_deltas(s, pt, poff, 100);  // s, 0.01 s steps
  append_key(s, "s"), append_deltas(s, ps, poff, 100);  // m, 0.01 m steps
  append_key(s, "v"), append_numbers(s, pv, 1);
  s += '}';
}

/// "st": the space-time diagrams, per road section and lane (the paper's Fig. st_diagram),
/// distance along the section's principal direction; without sections one diagram of every
/// trajectory along its own principal direction (as `geotrack plot`).
inline void append_space_time(std::string& s, const ReportInputs& in, const std::vector<TrackId>& ids,
                              const ReportOptions& opt) {
  const traffic::DatasetTable& d = in.d;
  append_key(s, "st");
  s += '[';
  const auto time = traffic::row_times_s(d, in.fps);
  auto finite = [&](std::size_t i) { return std::isfinite(d.local_x[i]) && std::isfinite(d.local_y[i]); };
  bool first_diagram = true;
  std::map<TrackId, std::size_t> vindex;
  for (std::size_t k = 0; k < ids.size(); ++k) vindex[ids[k]] = k;
  std::map<std::string, std::vector<std::size_t>> by_section;
  if (d.has_road)
    for (std::size_t i = 0; i < d.size(); ++i)
      if (!d.road_section[i].empty() && d.lane[i] != traffic::kNoLane && finite(i))
        by_section[d.road_section[i]].push_back(i);
  if (by_section.empty()) {
    StPieces pieces;
    std::vector<double> dist_row(d.size(), kNaN);
    for (const auto& [id, r] : in.by_id) {
      std::vector<std::array<double, 2>> pts;
      std::vector<std::size_t> fr;
      for (const auto i : r)
        if (finite(i)) pts.push_back({d.local_x[i], d.local_y[i]}), fr.push_back(i);
      if (pts.size() < 2) continue;
      const auto u =
          traffic::principal_direction(pts, {pts.back()[0] - pts.front()[0], pts.back()[1] - pts.front()[1]});
      for (const auto i : fr)
        dist_row[i] = (d.local_x[i] - pts.front()[0]) * u[0] + (d.local_y[i] - pts.front()[1]) * u[1];
      pieces.emplace_back(vindex[id], fr);
    }
    append_st_diagram(s, first_diagram, in, time, opt,
                      "all vehicles (no road sections: distance along each trajectory's principal direction)", "", -1,
                      pieces, [&](std::size_t i) { return dist_row[i]; });
  }
  for (const auto& [sec, rows] : by_section) {
    std::vector<std::array<double, 2>> pts;
    for (const auto i : rows) pts.push_back({d.local_x[i], d.local_y[i]});
    std::map<TrackId, std::pair<std::size_t, std::size_t>> span;
    for (const auto i : rows) {
      auto [it, fresh] = span.try_emplace(d.vehicle_id[i], i, i);
      if (!fresh) it->second.second = i;
    }
    std::array<double, 2> travel{0, 0};
    for (const auto& [id, ab] : span)
      travel[0] += d.local_x[ab.second] - d.local_x[ab.first], travel[1] += d.local_y[ab.second] - d.local_y[ab.first];
    const auto u = traffic::principal_direction(pts, travel);
    double dmin = 1e300;
    for (const auto& p : pts) dmin = std::min(dmin, p[0] * u[0] + p[1] * u[1]);
    std::map<std::int64_t, std::map<TrackId, std::vector<std::size_t>>> by_lane;
    for (const auto i : rows) by_lane[d.lane[i]][d.vehicle_id[i]].push_back(i);
    for (auto& [lane, per] : by_lane) {
      StPieces pieces;
      for (auto& [id, vr] : per) {
        std::stable_sort(vr.begin(), vr.end(), [&](std::size_t a, std::size_t b) { return d.frame[a] < d.frame[b]; });
        std::vector<std::size_t> piece;
        for (std::size_t j = 0; j < vr.size(); ++j) {
          if (j > 0 && d.frame[vr[j]] - d.frame[vr[j - 1]] > 1 && !piece.empty())
            pieces.emplace_back(vindex[id], std::move(piece)), piece.clear();
          piece.push_back(vr[j]);
        }
        if (!piece.empty()) pieces.emplace_back(vindex[id], std::move(piece));
      }
      append_st_diagram(s, first_diagram, in, time, opt, "section " + sec + ", lane " + std::to_string(lane), sec, lane,
                        pieces, [&](std::size_t i) { return d.local_x[i] * u[0] + d.local_y[i] * u[1] - dmin; });
    }
  }
  s += ']';
}

/// "reg": registration quality per frame (mean corner displacement, inliers, matches, status,
/// fallback; null without homographies and log); counts the failures in the summary.
/// @returns the registration's findings: one per run of consecutive failed frames.
inline wrangling::Findings append_registration(ReportData& out, const ReportInputs& in, const RunFiles& f) {
  const io::FrameHomographies& vid = in.vid;
  const io::RegistrationLog& reglog = in.reglog;
  std::string& s = out.json;
  wrangling::Findings reg_findings;
  append_key(s, "reg");
  if (vid.empty() && reglog.empty()) {
    s += "null";
    return reg_findings;
  }
  std::map<FrameIndex, const io::RegistrationLogRow*> logrow;
  for (const auto& r : reglog) logrow[r.frame] = &r;
  std::vector<FrameIndex> frames;
  for (const auto& [k, h] : vid) frames.push_back(k);
  for (const auto& r : reglog) frames.push_back(r.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  std::vector<std::string> status_names, fallback_names;
  const auto code = [](std::vector<std::string>& names, const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it != names.end()) return static_cast<double>(it - names.begin());
    names.push_back(n);
    return static_cast<double>(names.size() - 1);
  };
  std::vector<double> corner, inl, mat, st, fb;
  const double fw = in.fw, fh = in.fh;
  const Vec2 cs[4] = {{0, 0}, {fw - 1.0, 0}, {fw - 1.0, fh - 1.0}, {0, fh - 1.0}};
  FrameIndex fail_first = -1, fail_last = -1;
  std::string fail_what;
  const auto close_failure = [&] {
    if (fail_first < 0) return;
    reg_findings.push_back({"registration_failure",
                            fail_last - fail_first >= 29 ? wrangling::Severity::error : wrangling::Severity::warning,
                            fail_first, fail_last, -1,
                            std::to_string(fail_last - fail_first + 1) + " frame(s) not registered (" + fail_what +
                                "); the failure policy's homography was used"});
    fail_first = -1;
  };
  for (const auto k : frames) {
    const auto it = vid.find(k);
    double c = k == in.ref_frame ? 0.0 : kNaN;
    if (it != vid.end()) {
      double acc = 0;
      for (const auto& p : cs) {
        const auto m = apply(it->second, p);
        acc += m ? (m.point - p).norm() : kNaN;
      }
      c = acc / 4;
    }
    corner.push_back(c);
    const auto lr = logrow.find(k);
    if (lr != logrow.end()) {
      const auto& r = *lr->second;
      inl.push_back(static_cast<double>(r.inliers)), mat.push_back(static_cast<double>(r.good_matches));
      st.push_back(code(status_names, r.status)), fb.push_back(code(fallback_names, r.fallback));
      const bool failed = r.status != "ok" && r.status != "reference";
      if (failed) {
        ++out.summary.registration_failures;
        if (fail_first < 0) fail_first = k, fail_what = r.status + ", fallback " + r.fallback;
        fail_last = k;
      } else {
        close_failure();
      }
    } else {
      inl.push_back(kNaN), mat.push_back(kNaN), st.push_back(kNaN), fb.push_back(kNaN);
    }
  }
  close_failure();
  s += '{';
  append_key(s, "frame", true), append_deltas(s, frames, {0, frames.size()}, 1);
  append_key(s, "corner_px"), append_numbers(s, corner, 2);
  append_key(s, "inliers"), append_numbers(s, inl, 0);
  append_key(s, "matches"), append_numbers(s, mat, 0);
  append_key(s, "status"), append_numbers(s, st, 0);
  append_key(s, "fallback"), append_numbers(s, fb, 0);
  append_key(s, "status_names"), s += nlohmann::json(status_names).dump();
  append_key(s, "fallback_names"), s += nlohmann::json(fallback_names).dump();
  append_key(s, "has_log"), s += reglog.empty() ? "false" : "true";
  append_key(s, "source"),
      append_string(s, (f.vid_transf.empty() ? std::string() : f.vid_transf.filename().string()) +
                           (f.registration.empty() ? std::string() : " + " + f.registration.filename().string()));
  s += '}';
  return reg_findings;
}

/// "log": the flight log's hover stability, altitude, camera parameters and timestamp steps
/// (null without a flight log). @returns check-log's findings.
inline wrangling::Findings append_flight_log(std::string& s, const ReportInputs& in, const RunFiles& f,
                                             const ReportOptions& opt) {
  wrangling::Findings log_findings;
  append_key(s, "log");
  if (f.flight_log.empty()) {
    s += "null";
    return log_findings;
  }
  auto lopt = opt.log_checks;
  lopt.fps = in.fps;
  const io::FlightLog log = io::read_any_flight_log(f.flight_log, in.fps);
  if (!f.video.empty()) {
    cv::VideoCapture cap(f.video.string());
    if (cap.isOpened() && cap.get(cv::CAP_PROP_FRAME_COUNT) > 0)
      lopt.video_frames = static_cast<std::int64_t>(cap.get(cv::CAP_PROP_FRAME_COUNT));
  }
  log_findings = wrangling::check_flight_log(log, lopt);
  std::vector<double> lat, lon;
  for (const auto& r : log)
    if (r.latitude && r.longitude) lat.push_back(*r.latitude), lon.push_back(*r.longitude);
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return kNaN;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double mlat = median(lat), mlon = median(lon);
  constexpr double kR = 6371008.8, kDeg = 3.14159265358979323846 / 180;
  std::vector<double> fr, offm, alt, iso, shut, ct, fnum, focal, dtms;
  std::optional<std::int64_t> prev_ms;
  for (const auto& r : log) {
    fr.push_back(static_cast<double>(r.frame));
    offm.push_back(r.latitude && r.longitude
                       ? kR * kDeg * std::hypot(*r.latitude - mlat, (*r.longitude - mlon) * std::cos(mlat * kDeg))
                       : kNaN);
    alt.push_back(r.rel_alt.value_or(kNaN)), iso.push_back(r.iso.value_or(kNaN)), ct.push_back(r.ct.value_or(kNaN));
    fnum.push_back(r.fnum.value_or(kNaN)), focal.push_back(r.focal_len.value_or(kNaN));
    shut.push_back(wrangling::detail::shutter_seconds(r.shutter).value_or(kNaN) * 1000.0);
    const auto ms = io::parse_timestamp_ms(r.timestamp);
    dtms.push_back(ms && prev_ms ? static_cast<double>(*ms - *prev_ms) : kNaN);
    if (ms) prev_ms = ms;
  }
  s += '{';
  append_key(s, "file", true), append_string(s, f.flight_log.filename().string());
  append_key(s, "frame"), append_numbers(s, fr, 0);
  append_key(s, "offset_m"), append_numbers(s, offm, 2);
  append_key(s, "alt_m"), append_numbers(s, alt, 2);
  append_key(s, "iso"), append_numbers(s, iso, 0);
  append_key(s, "shutter_ms"), append_numbers(s, shut, 3);
  append_key(s, "ct_k"), append_numbers(s, ct, 0);
  append_key(s, "fnum"), append_numbers(s, fnum, 2);
  append_key(s, "focal_mm"), append_numbers(s, focal, 2);
  append_key(s, "dt_ms"), append_numbers(s, dtms, 0);
  s += '}';
  return log_findings;
}

/// "findings" of check-dataset (vehicles), check-log and the registration (frame ranges), and
/// "checks" (which ran); counts them in the summary.
inline void append_findings(ReportData& out, const ReportInputs& in, const RunFiles& f, const ReportOptions& opt,
                            const wrangling::Findings& log_findings, const wrangling::Findings& reg_findings) {
  const traffic::DatasetTable& d = in.d;
  ReportSummary& sum = out.summary;
  auto dopt = opt.dataset_checks;
  dopt.fps = in.fps;
  std::vector<double> t(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) t[i] = static_cast<double>(d.frame[i]) / in.fps;
  std::vector<std::int64_t> cls(d.vehicle_class.begin(), d.vehicle_class.end()),
      vid_ids(d.vehicle_id.begin(), d.vehicle_id.end());
  const auto df = wrangling::check_dataset({vid_ids, t, cls, d.speed_kmh, d.accel_mps2, d.local_x, d.local_y}, dopt);
  nlohmann::json a = nlohmann::json::array();
  const auto add = [&](const wrangling::Findings& fs_, const char* source) {
    for (const auto& x : fs_) {
      a.push_back({{"source", source},
                   {"kind", x.kind},
                   {"severity", std::string(wrangling::to_string(x.severity))},
                   {"first_frame", x.first_frame},
                   {"last_frame", x.last_frame},
                   {"vehicle_id", x.vehicle_id},
                   {"message", x.message}});
      sum.errors += x.severity == wrangling::Severity::error,
          sum.warnings += x.severity == wrangling::Severity::warning;
    }
  };
  add(df, "check-dataset");
  add(log_findings, "check-log");
  add(reg_findings, "registration");
  sum.findings = a.size();
  std::string& s = out.json;
  append_key(s, "findings");
  s += a.dump();
  append_key(s, "checks");
  s +=
      nlohmann::json{
          {"check-dataset", true}, {"check-log", !f.flight_log.empty()}, {"registration", !in.reglog.empty()}}
          .dump();
}

/// "prov": the report's generator and time, its inputs (path, size), batch's run record and
/// extract's summary.
inline void append_provenance(std::string& s, const ReportInputs& in, const RunFiles& f) {
  nlohmann::ordered_json p;
  p["report"] = {{"generator", std::string("geotrack ") + GEOTRACK_VERSION_STRING},
                 {"generated_utc", utc_now()},
                 {"command", "geotrack report " + f.run_dir.string()}};
  p["inputs"] = {{"dataset_csv", file_entry(f.csv)},
                 {"tracks", file_entry(f.tracks)},
                 {"vid_transf", file_entry(f.vid_transf)},
                 {"geo_transf", file_entry(f.geo_transf)},
                 {"registration_log", file_entry(f.registration)},
                 {"flight_log", file_entry(f.flight_log)},
                 {"background", file_entry(f.background)},
                 {"video", file_entry(f.video)}};
  p["run"] = in.prov;               // batch's record: version, configuration, inputs, stage timings
  p["extract_summary"] = in.exsum;  // extract's frames, rates and per-stage milliseconds
  append_key(s, "prov");
  s += p.dump();
}

/// "measures": what `geotrack measures` wrote (null without a measures folder): its summary.json,
/// the OD matrix (od_matrix.csv), the queues per approach over time (queues.csv) and the
/// conflicts (conflicts.csv), each table only when its file is there.
/// @throws Error naming the file, line and field of an unreadable table.
inline void append_measures(std::string& s, const RunFiles& f) {
  append_key(s, "measures");
  if (f.measures.empty()) {
    s += "null";
    return;
  }
  nlohmann::ordered_json m;
  m["dir"] = f.measures.parent_path().string();
  m["summary"] = read_json_or_null(f.measures);
  const fs::path dir = f.measures.parent_path();
  std::error_code ec;
  const auto have = [&](const char* name) { return fs::is_regular_file(dir / name, ec); };
  if (have("od_matrix.csv")) {
    const CsvTable t(dir / "od_matrix.csv");
    nlohmann::ordered_json od;
    od["cols"] = std::vector<std::string>(t.header().begin() + 1, t.header().end());
    auto rows = nlohmann::ordered_json::array(), cells = nlohmann::ordered_json::array();
    for (std::size_t r = 0; r < t.size(); ++r) {
      rows.push_back(t.text(r, 0));
      auto line = nlohmann::ordered_json::array();
      for (std::size_t c = 1; c < t.header().size(); ++c)
        line.push_back(parse_int(t.text(r, c), {t.file(), t.line_of(r), t.header()[c]}));
      cells.push_back(line);
    }
    od["rows"] = rows, od["v"] = cells;
    m["od"] = od;
  }
  if (have("queues.csv")) {
    const CsvTable t(dir / "queues.csv");
    const auto time = t.numbers("Time_s"), veh = t.numbers("Vehicles"), back = t.numbers("Back_Of_Queue_m");
    const std::size_t ca = t.require("Approach");
    std::vector<std::string> names;
    std::map<std::string, std::size_t> slot;
    std::map<double, std::size_t> at;  // sample time -> column
    for (std::size_t r = 0; r < t.size(); ++r) {
      if (!std::isfinite(time[r]))
        throw make_error({t.file(), t.line_of(r), "Time_s"}, "must be a finite time (s)",
                         t.text(r, t.require("Time_s")));
      if (slot.emplace(t.text(r, ca), names.size()).second) names.push_back(t.text(r, ca));
      at.emplace(time[r], 0);
    }
    std::vector<double> times;
    for (auto& [x, k] : at) k = times.size(), times.push_back(x);
    std::vector<std::vector<double>> v(names.size(), std::vector<double>(times.size(), 0)), b = v;
    for (std::size_t r = 0; r < t.size(); ++r) {
      const std::size_t a = slot.at(t.text(r, ca)), k = at.at(time[r]);
      v[a][k] = veh[r], b[a][k] = std::round(back[r] * 10) / 10;
    }
    m["queues"] = {{"t", times}, {"approaches", names}, {"veh", v}, {"back", b}};
  }
  if (have("conflicts.csv")) {
    const CsvTable t(dir / "conflicts.csv");
    const auto a = t.integers("Vehicle_A"), b = t.integers("Vehicle_B");
    const auto time = t.numbers("Time_s");
    const auto ttc = t.numbers("Min_TTC_s"), pet = t.numbers("PET_s"), drac = t.numbers("Max_DRAC_mps2");
    const auto angle = t.numbers("Angle_deg");
    const std::size_t ct = t.require("Type"), cs = t.require("Severity");
    const auto num = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(); };
    auto list = nlohmann::ordered_json::array();
    for (std::size_t r = 0; r < t.size(); ++r)
      list.push_back(
          {t.text(r, ct), t.text(r, cs), a[r], b[r], time[r], num(ttc[r]), num(pet[r]), num(drac[r]), num(angle[r])});
    m["conflicts"] = list;
  }
  s += m.dump();
}

}  // namespace detail

/// Reads the run's files and builds the report's data, one section after the other (the keys of
/// the page's JSON object, in this order).
/// @throws Error naming the file, line and field of an unreadable input.
[[nodiscard]] inline ReportData build_report_data(const RunFiles& f, const ReportOptions& opt) {
  validate(opt);
  ReportData out;
  const detail::ReportInputs in = detail::read_report_inputs(f, opt);
  out.summary.fps = in.fps;
  std::string& s = out.json;
  s.reserve(in.d.size() * 24 + 4096);
  s += '{';
  detail::append_meta(s, in, f, opt);
  detail::append_background(out, in, f, opt);
  const detail::VehicleColumns vehicles = detail::collect_vehicles(in, opt);
  detail::append_vehicles(out, in, vehicles);
  detail::append_raw_paths(s, in, vehicles.ids, opt);
  detail::append_space_time(s, in, vehicles.ids, opt);
  const wrangling::Findings reg_findings = detail::append_registration(out, in, f);
  const wrangling::Findings log_findings = detail::append_flight_log(s, in, f, opt);
  detail::append_findings(out, in, f, opt, log_findings, reg_findings);
  detail::append_measures(s, f);
  detail::append_provenance(s, in, f);
  s += '}';
  return out;
}

}  // namespace geotrack::report
