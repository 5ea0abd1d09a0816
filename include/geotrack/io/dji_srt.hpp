// SPDX-License-Identifier: MIT
/// @file DJI subtitle (SRT) flight logs -> flight-log records (paper §3.1). Two layouts:
/// - Mavic 3 / Air 2S style, one block per frame: `FrameCnt: N, DiffTime: 33ms`, a timestamp line,
///   and bracketed `[key: value]` fields (several pairs may share one bracket, separated by blanks or
///   commas: `[rel_alt: 146.000 abs_alt: 94.465]`);
/// - older Phantom / Mavic Pro style, typically one block per second:
///   `F/2.8, SS 206.14, ISO 150, EV 0, GPS (lon, lat, alt), D 2.80m, H 0.00m, H.S ..., V.S ...`.
/// Unknown keys are ignored; missing fields stay empty. The gimbal angles of newer firmware
/// (`[gb_yaw: 12.3 gb_pitch: -90.0 gb_roll: 0.0]`) fill the log's camera columns.
#pragma once

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/io/flight_log.hpp"

namespace geotrack::io {

/// The largest frame counter read or written (1000 years at 30 frames/s): every frame's time then
/// fits the "hh:mm:ss,mmm" of the writer.
inline constexpr std::int64_t kMaxSrtFrame = 1000000000000;

struct SrtOptions {
  /// Video frame rate (frames/s) used to place blocks without a FrameCnt (older layout: one block
  /// per second) at frame round(start_time * fps). Default 29.97002997 (DJI 30000/1001).
  double fps = 30000.0 / 1001.0;
};

namespace detail {

/// Canonical flight-log key for a DJI key, or "" for keys we do not keep.
inline std::string canonical_srt_key(std::string key) {
  for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::pair<const char*, const char*> aliases[] = {
      {"iso", "iso"},
      {"shutter", "shutter"},
      {"ss", "shutter"},
      {"fnum", "fnum"},
      {"f_num", "fnum"},
      {"fnumber", "fnum"},
      {"ev", "ev"},
      {"ct", "ct"},
      {"color_temp", "ct"},
      {"color_md", "color_md"},
      {"colormd", "color_md"},
      {"focal_len", "focal_len"},
      {"focal_length", "focal_len"},
      {"latitude", "latitude"},
      {"lat", "latitude"},
      {"longitude", "longitude"},
      {"longtitude", "longitude"},
      {"lon", "longitude"},
      {"lng", "longitude"},
      {"rel_alt", "rel_alt"},
      {"relative_alt", "rel_alt"},
      {"abs_alt", "abs_alt"},
      {"altitude", "abs_alt"},
      {"absolute_alt", "abs_alt"},
      {"gb_yaw", "gb_yaw"},
      {"gimbal_yaw", "gb_yaw"},
      {"gb_pitch", "gb_pitch"},
      {"gimbal_pitch", "gb_pitch"},
      {"gb_roll", "gb_roll"},
      {"gimbal_roll", "gb_roll"},
  };
  for (const auto& [from, to] : aliases)
    if (key == from) return to;
  return "";
}

/// Removes HTML-like tags (`<font size="28">`, `</font>`).
inline std::string strip_tags(std::string_view s) {
  std::string out;
  bool in_tag = false;
  for (char c : s) {
    if (c == '<')
      in_tag = true;
    else if (c == '>')
      in_tag = false;
    else if (!in_tag)
      out.push_back(c);
  }
  return out;
}

/// Parses "hh:mm:ss,mmm" (or "hh:mm:ss.mmm") to seconds; nullopt for anything else (signs, values
/// above 10^9, trailing text).
inline std::optional<double> parse_srt_time(std::string_view s) {
  s = trim(s);
  const char* p = s.data();
  const char* const end = s.data() + s.size();
  long long v[4] = {};
  for (int i = 0; i < 4; ++i) {
    const auto [q, ec] = std::from_chars(p, end, v[i]);
    if (ec != std::errc() || v[i] < 0 || v[i] > 1000000000) return std::nullopt;
    p = q;
    if (i == 3) break;
    if (p == end) return std::nullopt;
    const char c = *p++;
    if (i < 2 ? c != ':' : (c != ',' && c != '.')) return std::nullopt;
  }
  if (p != end) return std::nullopt;
  return static_cast<double>(v[0]) * 3600.0 + static_cast<double>(v[1]) * 60.0 + static_cast<double>(v[2]) +
         static_cast<double>(v[3]) / 1000.0;
}

inline void assign_field(FlightLogRecord& r, const std::string& key, std::string_view value,
                         const SourceLocation& where) {
  value = trim(value);
  if (value.empty()) return;
  if (key == "shutter") {
    r.shutter = std::string(value);
    return;
  }
  if (key == "color_md") {
    r.color_md = std::string(value);
    return;
  }
  double v = 0;
  try {
    v = parse_double(value, where);
  } catch (const Error&) {
    return;  // a non-numeric value of a known key (e.g. "N/A") is left empty
  }
  if (key == "iso")
    r.iso = v;
  else if (key == "fnum")
    r.fnum = v;
  else if (key == "ev")
    r.ev = v;
  else if (key == "ct")
    r.ct = v;
  else if (key == "focal_len")
    r.focal_len = v;
  else if (key == "latitude")
    r.latitude = v;
  else if (key == "longitude")
    r.longitude = v;
  else if (key == "rel_alt")
    r.rel_alt = v;
  else if (key == "abs_alt")
    r.abs_alt = v;
  else if (key == "gb_yaw")
    r.gb_yaw = v;
  else if (key == "gb_pitch")
    r.gb_pitch = v;
  else if (key == "gb_roll")
    r.gb_roll = v;
}

/// `[k: v k2: v2] [k3: v3]` -> fields.
inline void parse_bracketed(FlightLogRecord& r, std::string_view line, const SourceLocation& where) {
  std::size_t pos = 0;
  while ((pos = line.find('[', pos)) != std::string_view::npos) {
    const std::size_t end = line.find(']', pos);
    if (end == std::string_view::npos)
      throw make_error(where, "unterminated '[' in a bracketed field", line.substr(pos));
    std::string_view inside = line.substr(pos + 1, end - pos - 1);
    // Tokens: key ':' value, pairs separated by blanks or commas.
    std::size_t i = 0;
    while (i < inside.size()) {
      while (i < inside.size() && (inside[i] == ' ' || inside[i] == ',' || inside[i] == '\t')) ++i;
      const std::size_t colon = inside.find(':', i);
      if (colon == std::string_view::npos) break;
      const std::string key(trim(inside.substr(i, colon - i)));
      std::size_t v = colon + 1;
      while (v < inside.size() && inside[v] == ' ') ++v;
      std::size_t ve = v;
      while (ve < inside.size() && inside[ve] != ' ' && inside[ve] != ',' && inside[ve] != '\t') ++ve;
      const std::string canon = canonical_srt_key(key);
      if (!canon.empty()) assign_field(r, canon, inside.substr(v, ve - v), where);
      i = ve;
    }
    pos = end + 1;
  }
}

/// Older layout: `F/2.8, SS 206.14, ISO 150, EV 0, GPS (lon, lat, alt), D 2.80m, H 0.00m, ...`.
inline void parse_older_layout(FlightLogRecord& r, std::string_view line, const SourceLocation& where) {
  std::string s(line);
  // GPS (lon, lat, alt) first: its commas would split the other fields.
  if (const auto g = s.find("GPS"); g != std::string::npos) {
    const auto open = s.find('(', g), close = s.find(')', g);
    if (open == std::string::npos || close == std::string::npos || close < open)
      throw make_error(where, "malformed GPS field", s.substr(g));
    const auto parts = split(std::string_view(s).substr(open + 1, close - open - 1), ',');
    if (parts.size() >= 2) {
      assign_field(r, "longitude", parts[0], where);
      assign_field(r, "latitude", parts[1], where);
    }
    if (parts.size() >= 3) assign_field(r, "abs_alt", parts[2], where);
    s.erase(g, close - g + 1);
  }
  for (auto tok : split(s, ',')) {
    tok = trim(tok);
    if (tok.empty()) continue;
    if (tok.size() > 2 && (tok[0] == 'F' || tok[0] == 'f') && tok[1] == '/') {
      assign_field(r, "fnum", tok.substr(2), where);
      continue;
    }
    const auto sp = tok.find(' ');
    if (sp == std::string_view::npos) continue;
    const std::string key(trim(tok.substr(0, sp)));
    std::string value(trim(tok.substr(sp + 1)));
    if (key == "SS") {
      // Older DJI firmware writes the shutter as its reciprocal (SS 206.14 = 1/206.14 s).
      r.shutter = "1/" + value;
    } else if (key == "ISO") {
      assign_field(r, "iso", value, where);
    } else if (key == "EV") {
      assign_field(r, "ev", value, where);
    } else if (key == "H") {
      if (!value.empty() && value.back() == 'm') value.pop_back();
      assign_field(r, "rel_alt", value, where);
    }
  }
}

}  // namespace detail

/// Parses a DJI SRT text. Frames are 0-based: FrameCnt - 1 when present, else
/// round(block start time * fps).
/// @throws Error with the line number for a block whose index or time range is malformed, whose
/// frame counter is not a positive integer (or whose start time is negative), or whose frame was
/// already given by an earlier block (a flight log lists each frame once).
[[nodiscard]] inline FlightLog parse_dji_srt(LineReader& r, const SrtOptions& opt = {}) {
  FlightLog out;
  std::set<FrameIndex> frames;
  std::string_view line;
  auto next_nonblank = [&]() -> bool {
    while (r.next(line))
      if (!trim(line).empty()) return true;
    return false;
  };
  while (next_nonblank()) {
    // 1. block index
    const std::string_view idx = trim(line);
    if (idx.empty() || idx.find_first_not_of("0123456789\xEF\xBB\xBF") != std::string_view::npos)
      throw make_error(r.where("index"), "expected a subtitle block index", idx);
    const SourceLocation block = r.where("index");
    // 2. time range
    if (!r.next(line)) throw make_error(r.where("time"), "block ends before its time range");
    const auto arrow = line.find("-->");
    std::optional<double> t0;
    if (arrow != std::string_view::npos) t0 = detail::parse_srt_time(line.substr(0, arrow));
    if (!t0)
      throw make_error(r.where("time"), "malformed time range (expected hh:mm:ss,mmm --> hh:mm:ss,mmm)", trim(line));
    // 3. text lines up to a blank line
    FlightLogRecord rec;
    std::optional<std::int64_t> frame_cnt;
    while (r.next(line) && !trim(line).empty()) {
      const std::string text = detail::strip_tags(line);
      const std::string_view t = trim(text);
      if (t.empty()) continue;
      if (const auto fc = t.find("FrameCnt"); fc != std::string_view::npos) {
        const auto colon = t.find(':', fc);
        std::size_t e = colon + 1;
        while (e < t.size() && t[e] == ' ') ++e;
        std::size_t stop = e;
        while (stop < t.size() && std::isdigit(static_cast<unsigned char>(t[stop]))) ++stop;
        if (colon == std::string_view::npos || stop == e)
          throw make_error(r.where("FrameCnt"), "malformed frame counter", t);
        std::int64_t n = 0;
        const auto [p, ec] = std::from_chars(t.data() + e, t.data() + stop, n);
        if (ec != std::errc() || n < 1 || n > kMaxSrtFrame)
          throw make_error(r.where("FrameCnt"), "frame counters are integers from 1 to 1e12", t.substr(e, stop - e));
        frame_cnt = n;
      } else if (parse_timestamp_ms(t)) {
        rec.timestamp = std::string(t);
      } else if (t.find('[') != std::string_view::npos) {
        detail::parse_bracketed(rec, t, r.where());
      } else if (t.find("GPS") != std::string_view::npos || t.find("ISO") != std::string_view::npos) {
        detail::parse_older_layout(rec, t, r.where());
      }
    }
    if (!frame_cnt) {
      const double f = std::round(*t0 * opt.fps);
      if (!(f >= 0 && f < static_cast<double>(kMaxSrtFrame)))
        throw make_error(block, "block start time out of range", std::to_string(*t0));
      rec.frame = static_cast<FrameIndex>(f);
    } else {
      rec.frame = *frame_cnt - 1;
    }
    if (!frames.insert(rec.frame).second)
      throw make_error(block, "frame " + std::to_string(rec.frame) + " already given by an earlier block");
    out.push_back(std::move(rec));
  }
  return out;
}

/// Reads and parses a DJI SRT file. @throws Error naming the file and line.
[[nodiscard]] inline FlightLog read_dji_srt(const std::filesystem::path& path, const SrtOptions& opt = {}) {
  LineReader r(path);
  return parse_dji_srt(r, opt);
}

/// Writes a flight log back as a Mavic 3 style SRT (one block per record, times from the frame
/// rate), the layout `read_dji_srt` reads. @throws Error for a frame outside [0, kMaxSrtFrame).
inline void write_dji_srt(const std::filesystem::path& path, const FlightLog& log, double fps = 30000.0 / 1001.0) {
  auto srt_time = [](double s) {
    const auto ms = static_cast<long long>(std::llround(s * 1000));
    char b[32];
    std::snprintf(b, sizeof b, "%02lld:%02lld:%02lld,%03lld", ms / 3600000, ms / 60000 % 60, ms / 1000 % 60, ms % 1000);
    return std::string(b);
  };
  auto num = [](const std::optional<double>& v, int decimals) {
    if (!v) return std::string();
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", decimals, *v);
    return std::string(b);
  };
  for (const auto& r : log)
    if (r.frame < 0 || r.frame >= kMaxSrtFrame)
      throw make_error({path.string(), 0, "frame"}, "frame out of the range an SRT time can hold",
                       std::to_string(r.frame));
  AtomicWriter w(path);
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& r = log[i];
    const double a = static_cast<double>(r.frame) / fps, b = static_cast<double>(r.frame + 1) / fps;
    w.stream() << i + 1 << '\n'
               << srt_time(a) << " --> " << srt_time(b) << '\n'
               << "<font size=\"28\">FrameCnt: " << r.frame + 1 << ", DiffTime: " << std::llround(1000 / fps) << "ms\n"
               << (r.timestamp.empty() ? "" : r.timestamp + "\n")  // an empty line would end the block
               << "[iso: " << detail::format_log_number(r.iso, true) << "] [shutter: " << r.shutter
               << "] [fnum: " << detail::format_log_number(r.fnum, false)
               << "] [ev: " << detail::format_log_number(r.ev, false) << "] [color_md: " << r.color_md
               << "] [focal_len: " << num(r.focal_len, 2)
               << "] [latitude: " << detail::format_log_number(r.latitude, false)
               << "] [longitude: " << detail::format_log_number(r.longitude, false)
               << "] [rel_alt: " << num(r.rel_alt, 3) << " abs_alt: " << num(r.abs_alt, 3)
               << "] [ct: " << detail::format_log_number(r.ct, true) << "]";
    if (r.gb_yaw || r.gb_pitch || r.gb_roll)
      w.stream() << " [gb_yaw: " << detail::format_log_number(r.gb_yaw, false)
                 << " gb_pitch: " << detail::format_log_number(r.gb_pitch, false)
                 << " gb_roll: " << detail::format_log_number(r.gb_roll, false) << "]";
    w.stream() << " </font>\n\n";
  }
  w.commit();
}

/// A flight log from a flight-log CSV or a DJI .SRT, told apart by the extension
/// (case-insensitive); `fps` is the video's frame rate (the .SRT's frame times).
/// @throws Error naming the file, line and field of a bad entry.
[[nodiscard]] inline FlightLog read_any_flight_log(const std::filesystem::path& p, double fps) {
  auto ext = p.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".srt" ? read_dji_srt(p, {.fps = fps}) : read_flight_log(p);
}

}  // namespace geotrack::io
