// SPDX-License-Identifier: MIT
/// @file Flight-log checks of a hovering clip (paper Appendix C): hovering stability (position and
/// altitude spread), abrupt camera-parameter changes (focal length, ISO, shutter, f-number, colour
/// temperature), timestamp continuity and gaps, frame continuity and the frame count of the video.
#pragma once

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/findings.hpp"
#include "geotrack/wrangling/hover.hpp"
#include "geotrack/wrangling/local_frame.hpp"

namespace geotrack::wrangling {

struct LogCheckOptions {
  double fps = 30000.0 / 1001.0;             ///< video frame rate (frames/s)
  double max_offset_m = 5.0;                 ///< hover drift: distance from the median position (m)
  double max_alt_range_m = 2.0;              ///< hover altitude spread max - min (m)
  double max_iso_step = 1.5;                 ///< ISO jump: ratio between consecutive frames (x)
  double max_shutter_step = 1.5;             ///< shutter jump: ratio of exposure times between frames (x)
  double max_ct_step_k = 500.0;              ///< colour-temperature jump between frames (K)
  double gap_factor = 1.5;                   ///< timestamp gap: interval > gap_factor / fps
  std::optional<std::int64_t> video_frames;  ///< frame count of the video, when known
};

namespace detail {
/// "1/100.0" -> 0.01 s, "0.5" -> 0.5 s; nullopt when not a positive number.
inline std::optional<double> shutter_seconds(const std::string& s) {
  if (s.empty()) return std::nullopt;
  const auto slash = s.find('/');
  char* end = nullptr;
  if (slash == std::string::npos) {
    const double v = std::strtod(s.c_str(), &end);
    return (end != s.c_str() && v > 0) ? std::optional<double>(v) : std::nullopt;
  }
  const double num = std::strtod(s.substr(0, slash).c_str(), nullptr);
  const double den = std::strtod(s.substr(slash + 1).c_str(), nullptr);
  return (num > 0 && den > 0) ? std::optional<double>(num / den) : std::nullopt;
}
inline std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}
}  // namespace detail

/// Runs every flight-log check; findings are in frame order per kind. A clean log gives none.
[[nodiscard]] inline Findings check_flight_log(const io::FlightLog& log, const LogCheckOptions& opt = {}) {
  Findings out;
  if (log.empty()) {
    out.push_back({"empty_log", Severity::error, -1, -1, -1, "the flight log has no records"});
    return out;
  }
  auto add = [&](std::string kind, Severity s, FrameIndex a, FrameIndex b, std::string msg) {
    // Merge with the previous finding of the same kind when contiguous.
    if (!out.empty() && out.back().kind == kind && out.back().last_frame + 1 >= a) {
      out.back().last_frame = std::max(out.back().last_frame, b);
      return;
    }
    out.push_back({std::move(kind), s, a, b, -1, std::move(msg)});
  };
  // Video frame count.
  if (opt.video_frames && static_cast<std::int64_t>(log.size()) != *opt.video_frames)
    add("frame_count_mismatch", Severity::error, log.front().frame, log.back().frame,
        "flight log has " + std::to_string(log.size()) + " records, the video " + std::to_string(*opt.video_frames) +
            " frames");
  // Frame continuity and missing values.
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& r = log[i];
    if (i > 0 && r.frame != log[i - 1].frame + 1)
      add("frame_gap", Severity::error, log[i - 1].frame, r.frame,
          "frame counter jumps from " + std::to_string(log[i - 1].frame) + " to " + std::to_string(r.frame));
    if (!r.latitude || !r.longitude) add("position_missing", Severity::warning, r.frame, r.frame, "no GPS position");
    if (!io::parse_timestamp_ms(r.timestamp))
      add("timestamp_missing", Severity::warning, r.frame, r.frame, "no valid timestamp");
  }
  // Camera parameters between consecutive frames.
  for (std::size_t i = 1; i < log.size(); ++i) {
    const auto &p = log[i - 1], &r = log[i];
    if (p.focal_len && r.focal_len && *p.focal_len != *r.focal_len)
      add("zoom_change", Severity::error, p.frame, r.frame,
          detail::fmt("focal length changes from %g to %g mm", *p.focal_len, *r.focal_len));
    if (p.fnum && r.fnum && *p.fnum != *r.fnum)
      add("fnum_change", Severity::warning, p.frame, r.frame,
          detail::fmt("f-number changes from %g to %g", *p.fnum, *r.fnum));
    if (p.iso && r.iso && *p.iso > 0 && *r.iso > 0 && std::max(*p.iso / *r.iso, *r.iso / *p.iso) > opt.max_iso_step)
      add("iso_jump", Severity::warning, p.frame, r.frame, detail::fmt("ISO jumps from %g to %g", *p.iso, *r.iso));
    const auto sp = detail::shutter_seconds(p.shutter), sr = detail::shutter_seconds(r.shutter);
    if (sp && sr && std::max(*sp / *sr, *sr / *sp) > opt.max_shutter_step)
      add("shutter_jump", Severity::warning, p.frame, r.frame,
          "shutter jumps from " + p.shutter + " to " + r.shutter + " s");
    if (p.ct && r.ct && std::abs(*p.ct - *r.ct) > opt.max_ct_step_k)
      add("ct_jump", Severity::warning, p.frame, r.frame,
          detail::fmt("colour temperature jumps from %g to %g K", *p.ct, *r.ct));
    const auto tp = io::parse_timestamp_ms(p.timestamp), tr = io::parse_timestamp_ms(r.timestamp);
    if (tp && tr) {
      const double dt = static_cast<double>(*tr - *tp),
                   expect = 1000.0 * static_cast<double>(r.frame - p.frame) / opt.fps;
      if (dt <= 0)
        add("timestamp_backwards", Severity::error, p.frame, r.frame,
            detail::fmt("timestamp does not increase (%g ms)", dt));
      else if (dt > opt.gap_factor * std::max(expect, 1000.0 / opt.fps) + 1.0)
        add("timestamp_gap", Severity::error, p.frame, r.frame,
            detail::fmt("%g ms between records, %.1f ms expected", dt, expect));
    }
  }
  // Hovering stability: distance from the clip's median position, altitude spread.
  std::vector<double> xs, ys, zs;
  std::vector<FrameIndex> fr;
  std::optional<LocalFrame> lf;
  for (const auto& r : log) {
    if (!r.latitude || !r.longitude) continue;
    if (!lf) lf.emplace(*r.latitude, *r.longitude);
    const Vec2 p = lf->to_local(*r.latitude, *r.longitude);
    xs.push_back(p.x()), ys.push_back(p.y()), zs.push_back(r.rel_alt ? *r.rel_alt : (r.abs_alt ? *r.abs_alt : 0.0));
    fr.push_back(r.frame);
  }
  if (!xs.empty()) {
    const Vec2 med(detail::median_of(xs), detail::median_of(ys));
    const double zmed = detail::median_of(zs);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double d = (Vec2(xs[i], ys[i]) - med).norm();
      if (d > opt.max_offset_m)
        add("hover_drift", Severity::warning, fr[i], fr[i],
            detail::fmt("drone %.1f m from its median hover position (limit %.1f m)", d, opt.max_offset_m));
    }
    for (std::size_t i = 0; i < zs.size(); ++i)
      if (std::abs(zs[i] - zmed) > opt.max_alt_range_m / 2)
        add("altitude_drift", Severity::warning, fr[i], fr[i],
            detail::fmt("altitude %.1f m off its median (limit +-%.1f m)", zs[i] - zmed, opt.max_alt_range_m / 2));
  }
  return out;
}

}  // namespace geotrack::wrangling
