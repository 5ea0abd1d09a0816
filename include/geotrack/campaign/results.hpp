// SPDX-License-Identifier: MIT
/// @file Campaign results: per-trial metrics, per-combination JSON in the reference's format
/// (`results` per scene: `Mean_IoU`, `Homography_error_norm`, `Mean_corner_error`,
/// `Computation_time`; `params`), reading result folders (ours or the authors' stored ones),
/// and the per-combination summary (HEA at several epsilons, MIoU mean and min, median corner
/// error, mean time) with its CSV.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "geotrack/campaign/spec.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/metrics/registration.hpp"

namespace geotrack::campaign {

/// Metrics of the trials of one scene, one entry per kept trial (the reference's lists).
struct SceneResult {
  std::string name;
  std::vector<double> mean_iou;          ///< miou_aabb (paper eq. 7)
  std::vector<double> mean_iou_polygon;  ///< miou_polygon (exact); empty in reference files
  std::vector<double> homography_error_norm;
  std::vector<double> mean_corner_error;  ///< px
  std::vector<double> computation_time;   ///< wall seconds per registration
  std::vector<double> cpu_time;           ///< CPU seconds of the registering thread; empty in reference files
  std::vector<std::string> status;        ///< registration status per trial; empty in reference files
  [[nodiscard]] std::size_t size() const noexcept { return mean_corner_error.size(); }
};

/// All scenes of one combination.
struct CombinationResult {
  Json params;                      ///< registration parameters (the file's `params`)
  std::vector<SceneResult> scenes;  ///< in the order visited (sorted)
  std::size_t dropped = 0;          ///< trials whose registration threw (dropped as the reference does)
  std::filesystem::path file;       ///< where it was read from or written to
};

namespace detail {

inline Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

inline std::vector<double> read_numbers(const Json& a, const std::string& file, const std::string& key) {
  if (!a.is_array()) throw make_error({file, 0, key}, "expected a list of numbers");
  std::vector<double> v;
  v.reserve(a.size());
  for (const auto& x : a) {
    if (x.is_null())
      v.push_back(metrics::kInf);  // a non-finite value (written as null)
    else if (x.is_number())
      v.push_back(x.get<double>());
    else
      throw make_error({file, 0, key}, "expected a number", x.dump());
  }
  return v;
}

}  // namespace detail

/// The JSON of one combination (reference keys, plus geotrack's `Mean_IoU_polygon` and `Status`).
[[nodiscard]] inline Json to_json(const CombinationResult& r) {
  Json res = Json::object();
  for (const auto& s : r.scenes) {
    Json j = Json::object();
    auto arr = [](const std::vector<double>& v) {
      Json a = Json::array();
      for (double x : v) a.push_back(detail::number_or_null(x));
      return a;
    };
    j["Mean_IoU"] = arr(s.mean_iou);
    j["Homography_error_norm"] = arr(s.homography_error_norm);
    j["Mean_corner_error"] = arr(s.mean_corner_error);
    j["Computation_time"] = arr(s.computation_time);
    j["Mean_IoU_polygon"] = arr(s.mean_iou_polygon);
    j["Cpu_time"] = arr(s.cpu_time);
    j["Status"] = s.status;
    res[s.name] = std::move(j);
  }
  Json out = Json::object();
  out["results"] = std::move(res);
  out["params"] = r.params;
  out["dropped_trials"] = r.dropped;
  return out;
}

/// Parses one combination file. @throws Error naming the file and key when malformed.
[[nodiscard]] inline CombinationResult combination_from_json(const Json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("results") || !j.contains("params") || !j["results"].is_object())
    throw make_error({file}, "not a campaign result file (needs 'results' and 'params')");
  CombinationResult r;
  r.params = j["params"];
  r.file = file;
  if (j.contains("dropped_trials") && j["dropped_trials"].is_number_unsigned())
    r.dropped = j["dropped_trials"].get<std::size_t>();
  for (const auto& item : j["results"].items()) {
    // Not a structured binding: Clang 14 cannot capture one in the lambda below.
    const std::string& name = item.key();
    const Json& s = item.value();
    SceneResult sr;
    sr.name = name;
    auto need = [&](const char* key) -> const Json& {
      if (!s.contains(key)) throw make_error({file, 0, name + "." + key}, "missing key");
      return s[key];
    };
    sr.mean_iou = detail::read_numbers(need("Mean_IoU"), file, "Mean_IoU");
    sr.homography_error_norm = detail::read_numbers(need("Homography_error_norm"), file, "Homography_error_norm");
    sr.mean_corner_error = detail::read_numbers(need("Mean_corner_error"), file, "Mean_corner_error");
    sr.computation_time = detail::read_numbers(need("Computation_time"), file, "Computation_time");
    if (s.contains("Mean_IoU_polygon"))
      sr.mean_iou_polygon = detail::read_numbers(s["Mean_IoU_polygon"], file, "Mean_IoU_polygon");
    if (s.contains("Cpu_time")) sr.cpu_time = detail::read_numbers(s["Cpu_time"], file, "Cpu_time");
    if (s.contains("Status") && s["Status"].is_array())
      for (const auto& x : s["Status"]) sr.status.push_back(x.is_string() ? x.get<std::string>() : "");
    const std::size_t n = sr.mean_corner_error.size();
    if (sr.mean_iou.size() != n || sr.homography_error_norm.size() != n || sr.computation_time.size() != n)
      throw make_error({file, 0, name}, "the per-trial lists have different lengths");
    r.scenes.push_back(std::move(sr));
  }
  return r;
}

[[nodiscard]] inline CombinationResult read_combination(const std::filesystem::path& path) {
  const std::string text = io::read_file(path);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for numbers such as 1e999
    throw make_error({path.string()}, std::string("malformed JSON: ") + e.what());
  }
  return combination_from_json(j, path.string());
}

/// Every result file of a folder (any `*.json` with `results` and `params`, sorted by name);
/// a single result file is accepted too.
[[nodiscard]] inline std::vector<CombinationResult> read_result_set(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::vector<CombinationResult> out;
  if (fs::is_regular_file(path)) {
    out.push_back(read_combination(path));
    return out;
  }
  if (!fs::is_directory(path)) throw make_error({path.string()}, "result folder or file not found");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(path))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    Json j;
    try {
      j = Json::parse(io::read_file(f));
    } catch (const Json::exception&) {
      continue;
    }
    if (j.is_object() && j.contains("results") && j.contains("params"))
      out.push_back(combination_from_json(j, f.string()));
  }
  return out;
}

/// One row of the summary: pooled over scenes.
struct Summary {
  std::size_t trials = 0;
  std::vector<double> hea;  ///< one per epsilon of `summarize`
  double miou_mean = metrics::kNaN, miou_min = metrics::kNaN;
  double miou_polygon_mean = metrics::kNaN;
  double median_corner_error_px = metrics::kNaN;
  double mean_time_s = metrics::kNaN;
  double mean_cpu_s = metrics::kNaN;  ///< NaN when the files hold no CPU times
};

/// Pools the trials of all scenes. @param epsilons_px HEA thresholds (strict <).
[[nodiscard]] inline Summary summarize(const CombinationResult& r, const std::vector<double>& epsilons_px) {
  std::vector<double> ce, iou, poly, t, cpu;
  for (const auto& s : r.scenes) {
    ce.insert(ce.end(), s.mean_corner_error.begin(), s.mean_corner_error.end());
    iou.insert(iou.end(), s.mean_iou.begin(), s.mean_iou.end());
    poly.insert(poly.end(), s.mean_iou_polygon.begin(), s.mean_iou_polygon.end());
    t.insert(t.end(), s.computation_time.begin(), s.computation_time.end());
    cpu.insert(cpu.end(), s.cpu_time.begin(), s.cpu_time.end());
  }
  Summary out;
  out.trials = ce.size();
  for (double e : epsilons_px) out.hea.push_back(metrics::hea(ce, e));
  out.miou_mean = metrics::mean(iou);
  if (!iou.empty()) out.miou_min = *std::min_element(iou.begin(), iou.end());
  out.miou_polygon_mean = metrics::mean(poly);
  out.median_corner_error_px = metrics::median(ce);
  out.mean_time_s = metrics::mean(t);
  out.mean_cpu_s = metrics::mean(cpu);
  return out;
}

/// A parameter value as text for tables (`0.9`, `orb`, `true`).
[[nodiscard]] inline std::string param_text(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return python_repr(v.get<double>());
  return v.dump();
}

/// The summary CSV: one row per combination, parameter columns (in `params` order) then
/// trials, hea_<eps>px..., miou_mean, miou_min, miou_polygon_mean, median_corner_error_px,
/// mean_time_ms (wall), mean_cpu_ms (CPU of the registering thread), dropped.
[[nodiscard]] inline std::string summary_csv(const std::vector<std::pair<int, CombinationResult>>& runs,
                                             const std::vector<double>& epsilons_px) {
  std::ostringstream s;
  std::vector<std::string> keys;
  for (const auto& [run, r] : runs)
    for (const auto& [k, v] : r.params.items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  s << "run";
  for (const auto& k : keys) s << ',' << k;
  s << ",trials";
  for (double e : epsilons_px) s << ",hea_" << python_repr(e) << "px";
  s << ",miou_mean,miou_min,miou_polygon_mean,median_corner_error_px,mean_time_ms,mean_cpu_ms,dropped\n";
  char buf[64];
  auto num = [&](double v, const char* fmt) {
    if (!std::isfinite(v)) return std::string("nan");
    std::snprintf(buf, sizeof buf, fmt, v);
    return std::string(buf);
  };
  for (const auto& [run, r] : runs) {
    const Summary m = summarize(r, epsilons_px);
    s << run;
    for (const auto& k : keys) s << ',' << (r.params.contains(k) ? param_text(r.params[k]) : "");
    s << ',' << m.trials;
    for (double h : m.hea) s << ',' << num(h, "%.4f");
    s << ',' << num(m.miou_mean, "%.4f") << ',' << num(m.miou_min, "%.4f") << ',' << num(m.miou_polygon_mean, "%.4f")
      << ',' << num(m.median_corner_error_px, "%.4f") << ',' << num(m.mean_time_s * 1e3, "%.2f") << ','
      << num(m.mean_cpu_s * 1e3, "%.2f") << ',' << r.dropped << '\n';
  }
  return s.str();
}

/// File name of a run: seven digits, as the reference (`0000009.json`).
[[nodiscard]] inline std::string run_file_name(int run) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%07d.json", run);
  return buf;
}

}  // namespace geotrack::campaign
