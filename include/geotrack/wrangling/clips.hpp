// SPDX-License-Identifier: MIT
/// @file From a flight session to per-intersection clips (paper §3.1): the cut list
/// (`start, end[, rotation]`, 1-based inclusive, end -1 = to the end), lossless cutting with the
/// start moved to the next key frame, one flight-log CSV per clip (frames rebased to 0), clip names
/// `<label><N>` from the nearest monitored location (N counts per label within the session), and
/// the adjusted cut list.
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/hover.hpp"
#include "geotrack/wrangling/local_frame.hpp"
#include "geotrack/wrangling/remux.hpp"

namespace geotrack::wrangling {

/// One line of a cut list, in the file's 1-based inclusive numbering.
struct Cut {
  std::int64_t start = 1;   ///< first frame, 1-based
  std::int64_t end = -1;    ///< last frame, 1-based inclusive; -1 = to the end of the video
  double rotation_deg = 0;  ///< display rotation to record in the clip (degrees)
};

/// Reads a cut list: `start,end[,rotation]` per line, `#` comments and a header line allowed.
/// @throws Error naming file, line and field for bad values (start < 1, end < start unless -1, a
/// non-finite rotation).
[[nodiscard]] inline std::vector<Cut> read_cut_list(const std::filesystem::path& path) {
  io::LineReader r(path);
  std::vector<Cut> out;
  std::string_view line;
  bool first = true;  // the first line with content may be the header (after comments: hover-segments writes one)
  while (r.next(line)) {
    const auto t = io::trim(line.substr(0, line.find('#')));  // '#' starts a comment
    if (t.empty()) continue;
    const auto f = io::split_fields(t);
    const bool header = first && !f.empty() && f[0] == "start";
    first = false;
    if (header) continue;
    if (f.size() < 2 || f.size() > 3)
      throw make_error(r.where(), "expected start,end[,rotation], found " + value_text(f.size()) + " fields");
    Cut c;
    c.start = io::parse_int(f[0], r.where("start"));
    c.end = io::parse_int(f[1], r.where("end"));
    if (f.size() == 3) c.rotation_deg = io::parse_double(f[2], r.where("rotation"));
    if (!std::isfinite(c.rotation_deg)) throw make_error(r.where("rotation"), "value is not finite", f[2]);
    if (c.start < 1) throw make_error(r.where("start"), "frames are 1-based: start must be >= 1", f[0]);
    if (c.end != -1 && c.end < c.start)
      throw make_error(r.where("end"), "end before start (use -1 for the end of the video)", f[1]);
    out.push_back(c);
  }
  return out;
}

/// A monitored location (an intersection centre).
struct Location {
  std::string label;
  double lat_deg = 0, lon_deg = 0;
};

/// The location nearest to a WGS84 position, or nullptr when `locations` is empty.
[[nodiscard]] inline const Location* nearest_location(const std::vector<Location>& locations, double lat_deg,
                                                      double lon_deg) {
  const Location* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  const LocalFrame lf(lat_deg, lon_deg);
  for (const auto& l : locations) {
    const double d = lf.to_local(l.lat_deg, l.lon_deg).norm();
    if (d < best_d) best_d = d, best = &l;
  }
  return best;
}

/// One written clip.
struct ClipReport {
  std::string name;  ///< `<label><N>` (or `clip<N>` without a location map)
  std::filesystem::path video, flight_log;
  FrameIndex first_frame = -1;  ///< 0-based source frame of the clip's first frame
  FrameIndex last_frame = -1;
  Status status = Status::ok;  ///< empty_input when no key frame lies inside the cut
  double distance_m = 0;       ///< from the clip's median position to its location
};

/// Cuts every clip of `cuts` from `video`, with its slice of `log`, into `out_dir`, and writes
/// `out_dir/cut_list_adjusted.csv` (`name,start,end,rotation`, 1-based, the actual frames).
/// @throws Error on I/O errors; outputs are written atomically, one clip at a time.
[[nodiscard]] inline std::vector<ClipReport> cut_clips(const std::filesystem::path& video, const io::FlightLog& log,
                                                       const std::vector<Cut>& cuts,
                                                       const std::vector<Location>& locations,
                                                       const std::filesystem::path& out_dir) {
  std::vector<ClipReport> out;
  std::map<std::string, int> count;
  std::string adjusted = "name,start,end,rotation\n";
  for (const auto& c : cuts) {
    ClipReport rep;
    const std::filesystem::path tmp_video = out_dir / ("cut-in-progress" + video.extension().string());
    const auto cut = cut_video(video, tmp_video, c.start - 1, c.end < 0 ? -1 : c.end - 1, c.rotation_deg);
    rep.status = cut.status;
    if (cut.status != Status::ok) {
      out.push_back(rep);
      continue;
    }
    rep.first_frame = cut.first_frame;
    rep.last_frame = cut.last_frame;
    io::FlightLog slice;
    std::vector<double> lats, lons;
    for (const auto& r : log)
      if (r.frame >= cut.first_frame && r.frame <= cut.last_frame) {
        auto s = r;
        s.frame -= cut.first_frame;
        if (s.latitude && s.longitude) lats.push_back(*s.latitude), lons.push_back(*s.longitude);
        slice.push_back(std::move(s));
      }
    std::string label = "clip";
    if (!lats.empty()) {
      const double lat = detail::median_of(lats), lon = detail::median_of(lons);
      if (const Location* l = nearest_location(locations, lat, lon)) {
        label = l->label;
        rep.distance_m = LocalFrame(lat, lon).to_local(l->lat_deg, l->lon_deg).norm();
      }
    }
    rep.name = label + std::to_string(++count[label]);
    rep.video = out_dir / (rep.name + video.extension().string());
    rep.flight_log = out_dir / (rep.name + ".csv");
    std::filesystem::rename(tmp_video, rep.video);
    io::write_flight_log(rep.flight_log, slice);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s,%lld,%lld,%s\n", rep.name.c_str(), static_cast<long long>(cut.first_frame + 1),
                  static_cast<long long>(cut.last_frame + 1), python_repr(c.rotation_deg).c_str());
    adjusted += buf;
    out.push_back(std::move(rep));
  }
  io::write_file_atomic(out_dir / "cut_list_adjusted.csv", adjusted);
  return out;
}

/// Merges the flight logs of the files of one session: frame counters continue across files
/// (file k's frames are offset by the frame counts of files 0..k-1, `frames[k]`).
[[nodiscard]] inline io::FlightLog merge_flight_logs(const std::vector<io::FlightLog>& logs,
                                                     const std::vector<std::int64_t>& frames) {
  GEOTRACK_ASSERT(logs.size() == frames.size(), "one frame count per log");
  io::FlightLog out;
  std::int64_t offset = 0;
  for (std::size_t k = 0; k < logs.size(); ++k) {
    for (auto r : logs[k]) {
      r.frame += offset;
      out.push_back(std::move(r));
    }
    offset += frames[k];
  }
  return out;
}

/// Writes hover segments as a cut list a person can review (1-based inclusive frames, with the
/// segment's duration and stability figures as comments).
inline void write_hover_cut_list(const std::filesystem::path& path, const std::vector<HoverSegment>& segs) {
  std::string s = "# proposed hover segments: review, then pass to `geotrack cut`\nstart,end,rotation\n";
  for (const auto& h : segs) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%lld,%lld,0  # %.1f s, max offset %.1f m, altitude range %.1f m, at %.6f %.6f\n",
                  static_cast<long long>(h.first_frame + 1), static_cast<long long>(h.last_frame + 1), h.duration_s,
                  h.max_offset_m, h.alt_range_m, h.lat_deg, h.lon_deg);
    s += buf;
  }
  io::write_file_atomic(path, s);
}

}  // namespace geotrack::wrangling
