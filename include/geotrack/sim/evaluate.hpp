// SPDX-License-Identifier: MIT
/// @file End-to-end accuracy of an extraction against a synthetic flight's ground truth:
/// vehicles matched by proximity, the paper's positional deviation d_P and speed difference
/// (§4.2, eqs. 10-11, via metrics/probe.hpp), acceleration difference, length/width errors, MOT
/// metrics of the pixel tracks (metrics/mot.hpp) and the stabilisation corner error and HEA of
/// the estimated homographies (paper §3.4.3, eq. 6). No OpenCV.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/metrics/mot.hpp"
#include "geotrack/metrics/probe.hpp"

namespace geotrack::sim {

/// How extracted vehicles are matched and compared.
struct EvaluationOptions {
  double match_radius_m = 2.0;  ///< a frame counts for a (truth, extracted) pair within this distance (m), default 2
  std::size_t min_common_frames = 15;  ///< pairs with fewer such frames are not matched, default 15
  double min_ref_speed_kmh = 1.0;      ///< speed differences at true speeds <= this are left out (paper), default 1
  double hea_epsilon_px = 1.0;         ///< HEA threshold (px), default 1
  ClassId dimension_class = 0;         ///< class of the length/width headline (0 = cars), default 0
};

inline void validate(const EvaluationOptions& o) {
  if (!(o.match_radius_m > 0))
    throw make_error({"", 0, "match_radius_m"}, "must be positive", value_text(o.match_radius_m));
  if (!(o.hea_epsilon_px > 0))
    throw make_error({"", 0, "hea_epsilon_px"}, "must be positive", value_text(o.hea_epsilon_px));
}

/// One matched vehicle.
struct VehicleMatch {
  TrackId truth_id = 0, extracted_id = 0;
  ClassId truth_class = 0, extracted_class = 0;
  std::size_t common_frames = 0;
  double d_p_mean_m = 0, dv_mean_kmh = 0;
  double length_err_m = std::numeric_limits<double>::quiet_NaN();  ///< extracted - true
  double width_err_m = std::numeric_limits<double>::quiet_NaN();
};

/// Mean, population sd and count of a sample.
struct Stat {
  double mean = std::numeric_limits<double>::quiet_NaN(), sd = std::numeric_limits<double>::quiet_NaN();
  std::size_t n = 0;
};
[[nodiscard]] inline Stat stat_of(const std::vector<double>& v) {
  Stat s;
  s.n = v.size();
  if (v.empty()) return s;
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double q = 0;
  for (const double x : v) q += (x - m) * (x - m);
  s.mean = m, s.sd = std::sqrt(q / static_cast<double>(v.size()));
  return s;
}
[[nodiscard]] inline double median_of(std::vector<double> v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : percentile_linear(v, 50);
}

/// Everything the evaluator reports. NaN = not computed (input absent).
struct Evaluation {
  Status status = Status::ok;
  std::size_t vehicles_truth = 0, vehicles_extracted = 0, vehicles_matched = 0;
  Stat position_dev_m;   ///< d_P over all reference samples of matched vehicles (m)
  Stat speed_diff_kmh;   ///< paper eq. 11: v_true - weighted v_extracted (km/h), true speed > 1 km/h
  Stat accel_diff_mps2;  ///< extracted - true, frame by frame (m/s^2)
  double length_err_m_median = std::numeric_limits<double>::quiet_NaN();  ///< median |error| of `dimension_class`
  double width_err_m_median = std::numeric_limits<double>::quiet_NaN();
  double length_err_m_median_signed = std::numeric_limits<double>::quiet_NaN();
  double width_err_m_median_signed = std::numeric_limits<double>::quiet_NaN();
  std::size_t dimension_vehicles = 0;
  double length_err_m_median_all = std::numeric_limits<double>::quiet_NaN();  ///< all classes, |error|
  double width_err_m_median_all = std::numeric_limits<double>::quiet_NaN();
  double class_accuracy = std::numeric_limits<double>::quiet_NaN();     ///< matched vehicles with the true class
  double trajectory_length_m_mean = 0, trajectory_duration_s_mean = 0;  ///< of the matched true vehicles
  // MOT metrics of the pixel tracks
  bool has_mot = false;
  double mota = std::numeric_limits<double>::quiet_NaN(), idf1 = std::numeric_limits<double>::quiet_NaN();
  double idp = std::numeric_limits<double>::quiet_NaN(), idr = std::numeric_limits<double>::quiet_NaN();
  double hota = std::numeric_limits<double>::quiet_NaN();
  std::size_t id_switches = 0;
  // stabilisation
  bool has_stabilisation = false;
  std::size_t stabilisation_frames = 0;
  double hea_1px = std::numeric_limits<double>::quiet_NaN();
  double corner_err_px_mean = std::numeric_limits<double>::quiet_NaN(),
         corner_err_px_median = std::numeric_limits<double>::quiet_NaN();
  double corner_err_px_max = std::numeric_limits<double>::quiet_NaN();
  std::vector<VehicleMatch> matches;
};

namespace detail {
inline std::map<TrackId, std::vector<std::size_t>> rows_by_id(const traffic::DatasetTable& t) {
  std::map<TrackId, std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < t.size(); ++i) out[t.vehicle_id[i]].push_back(i);
  for (auto& [id, v] : out)
    std::stable_sort(v.begin(), v.end(), [&](std::size_t a, std::size_t b) { return t.frame[a] < t.frame[b]; });
  return out;
}
inline double first_finite(const std::vector<double>& col, const std::vector<std::size_t>& rows) {
  for (const auto i : rows)
    if (std::isfinite(col[i])) return col[i];
  return std::numeric_limits<double>::quiet_NaN();
}
}  // namespace detail

/// Compares an extracted dataset with the true one (both in the dataset CSV form).
/// @param fps frame rate (frames/s), for trajectory durations.
[[nodiscard]] inline Evaluation evaluate_trajectories(const traffic::DatasetTable& extracted,
                                                      const traffic::DatasetTable& truth, double fps,
                                                      const EvaluationOptions& o = {}) {
  validate(o);
  Evaluation e;
  const auto tr = detail::rows_by_id(truth), ex = detail::rows_by_id(extracted);
  e.vehicles_truth = tr.size();
  e.vehicles_extracted = ex.size();
  if (truth.empty() || extracted.empty()) {
    e.status = Status::empty_input;
    return e;
  }
  // extracted rows by frame
  std::map<FrameIndex, std::vector<std::size_t>> ex_by_frame;
  for (std::size_t i = 0; i < extracted.size(); ++i) ex_by_frame[extracted.frame[i]].push_back(i);
  std::map<std::pair<TrackId, TrackId>, std::size_t> common;
  const double r2 = o.match_radius_m * o.match_radius_m;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto it = ex_by_frame.find(truth.frame[i]);
    if (it == ex_by_frame.end()) continue;
    for (const auto j : it->second) {
      const double dx = extracted.local_x[j] - truth.local_x[i], dy = extracted.local_y[j] - truth.local_y[i];
      if (dx * dx + dy * dy <= r2) ++common[{truth.vehicle_id[i], extracted.vehicle_id[j]}];
    }
  }
  std::vector<std::pair<std::size_t, std::pair<TrackId, TrackId>>> pairs;
  for (const auto& [k, n] : common)
    if (n >= o.min_common_frames) pairs.push_back({n, k});
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::map<TrackId, TrackId> t2e;
  std::map<TrackId, bool> used;
  for (const auto& [n, k] : pairs) {
    if (t2e.count(k.first) || used[k.second]) continue;
    t2e[k.first] = k.second;
    used[k.second] = true;
  }

  std::vector<double> dp, dv, da, len_abs, wid_abs, len_s, wid_s, len_all, wid_all;
  std::size_t class_ok = 0;
  double traj_len = 0, traj_dur = 0;
  for (const auto& [tid, eid] : t2e) {
    const auto& trows = tr.at(tid);
    const auto& erows = ex.at(eid);
    VehicleMatch m;
    m.truth_id = tid, m.extracted_id = eid;
    m.truth_class = truth.vehicle_class[trows.front()];
    m.extracted_class = extracted.vehicle_class[erows.front()];
    m.common_frames = common[{tid, eid}];
    // positional deviation / speed difference on fully visible rows in the time overlap
    std::vector<Vec2> traj, ref;
    std::vector<double> traj_v, ref_v;
    FrameIndex f0 = std::numeric_limits<FrameIndex>::max(), f1 = std::numeric_limits<FrameIndex>::min();
    for (const auto j : erows)
      if (extracted.visibility[j]) {
        traj.emplace_back(extracted.local_x[j], extracted.local_y[j]);
        traj_v.push_back(extracted.speed_kmh[j]);
        f0 = std::min(f0, extracted.frame[j]), f1 = std::max(f1, extracted.frame[j]);
      }
    for (const auto i : trows)
      if (truth.visibility[i] && truth.frame[i] >= f0 && truth.frame[i] <= f1) {
        ref.emplace_back(truth.local_x[i], truth.local_y[i]);
        ref_v.push_back(truth.speed_kmh[i]);
      }
    if (traj.size() >= 2 && !ref.empty()) {
      const auto p = metrics::compare_probe(traj, traj_v, ref, ref_v, {.min_ref_speed = o.min_ref_speed_kmh});
      m.d_p_mean_m = p.mean_d_p_m;
      m.dv_mean_kmh = p.mean_dv;
      for (std::size_t k = 0; k < p.samples.size(); ++k) {
        dp.push_back(p.samples[k].d_p_m);
        if (ref_v[k] > o.min_ref_speed_kmh && std::isfinite(p.samples[k].dv)) dv.push_back(p.samples[k].dv);
      }
    }
    // acceleration difference, frame-synchronous
    std::map<FrameIndex, std::size_t> tf;
    for (const auto i : trows) tf[truth.frame[i]] = i;
    for (const auto j : erows) {
      const auto it = tf.find(extracted.frame[j]);
      if (it != tf.end() && std::isfinite(extracted.accel_mps2[j]) && std::isfinite(truth.accel_mps2[it->second]))
        da.push_back(extracted.accel_mps2[j] - truth.accel_mps2[it->second]);
    }
    m.length_err_m = detail::first_finite(extracted.length_m, erows) - detail::first_finite(truth.length_m, trows);
    m.width_err_m = detail::first_finite(extracted.width_m, erows) - detail::first_finite(truth.width_m, trows);
    if (std::isfinite(m.length_err_m)) {
      len_all.push_back(std::abs(m.length_err_m)), wid_all.push_back(std::abs(m.width_err_m));
      if (m.truth_class == o.dimension_class) {
        len_abs.push_back(std::abs(m.length_err_m)), wid_abs.push_back(std::abs(m.width_err_m));
        len_s.push_back(m.length_err_m), wid_s.push_back(m.width_err_m);
      }
    }
    class_ok += m.truth_class == m.extracted_class;
    double l = 0;
    for (std::size_t k = 1; k < trows.size(); ++k)
      l += std::hypot(truth.local_x[trows[k]] - truth.local_x[trows[k - 1]],
                      truth.local_y[trows[k]] - truth.local_y[trows[k - 1]]);
    traj_len += l;
    traj_dur += static_cast<double>(truth.frame[trows.back()] - truth.frame[trows.front()]) / fps;
    e.matches.push_back(m);
  }
  e.vehicles_matched = t2e.size();
  e.position_dev_m = stat_of(dp);
  e.speed_diff_kmh = stat_of(dv);
  e.accel_diff_mps2 = stat_of(da);
  e.length_err_m_median = median_of(len_abs), e.width_err_m_median = median_of(wid_abs);
  e.length_err_m_median_signed = median_of(len_s), e.width_err_m_median_signed = median_of(wid_s);
  e.length_err_m_median_all = median_of(len_all), e.width_err_m_median_all = median_of(wid_all);
  e.dimension_vehicles = len_abs.size();
  if (!t2e.empty()) {
    const auto n = static_cast<double>(t2e.size());
    e.class_accuracy = static_cast<double>(class_ok) / n;
    e.trajectory_length_m_mean = traj_len / n, e.trajectory_duration_s_mean = traj_dur / n;
  }
  return e;
}

/// The pixel tracks of a run (geo-trax track file, unstabilised boxes) as a MOT table.
[[nodiscard]] inline io::MotTable mot_of_tracks(const TrackTable& t) {
  io::MotTable m;
  for (std::size_t i = 0; i < t.size(); ++i)
    m.push_back(t.frame[i], t.id[i], t.box(i).tlwh(), t.score[i], t.class_id[i]);
  return m;
}

/// Adds the MOT metrics of the pixel tracks (IoU 0.5) to `e`.
inline void add_mot_metrics(Evaluation& e, const io::MotTable& truth, const io::MotTable& tracks) {
  const auto m = metrics::evaluate_mot(truth, tracks);
  e.has_mot = true;
  e.mota = m.clear.mota;
  e.idf1 = m.identity.idf1, e.idp = m.identity.idp, e.idr = m.identity.idr;
  e.hota = m.hota.hota;
  e.id_switches = static_cast<std::size_t>(m.clear.id_switches);
}

/// Mean corner error of an estimated ref_from_cur against the true one: the reference image's
/// corners c mapped to the current frame by the truth and back by the estimate,
/// mean || c - est(true^-1(c)) || (px; +inf when a corner maps to infinity).
[[nodiscard]] inline double corner_error(const Homography& true_ref_from_cur, const Homography& est_ref_from_cur,
                                         double w, double h) {
  const auto inv = invert(true_ref_from_cur);
  if (!inv) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (const Vec2& c : {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)}) {
    const auto cur = apply(inv.matrix, c);
    if (!cur) return std::numeric_limits<double>::infinity();
    const auto back = apply(est_ref_from_cur, cur.point);
    if (!back) return std::numeric_limits<double>::infinity();
    s += (back.point - c).norm();
  }
  return s / 4;
}

/// Adds the stabilisation error over the frames of `truth` (a frame missing in `estimated`
/// counts as identity, i.e. a failure).
inline void add_stabilisation(Evaluation& e, const io::FrameHomographies& estimated, const io::FrameHomographies& truth,
                              double w, double h, const EvaluationOptions& o = {}) {
  std::vector<double> err;
  for (const auto& [k, ht] : truth) {
    const auto it = estimated.find(k);
    err.push_back(corner_error(ht, it == estimated.end() ? Homography::Identity() : it->second, w, h));
  }
  e.has_stabilisation = true;
  e.stabilisation_frames = err.size();
  if (err.empty()) return;
  std::size_t ok = 0;
  double sum = 0, mx = 0;
  for (const double x : err) ok += x < o.hea_epsilon_px, sum += x, mx = std::max(mx, x);
  e.hea_1px = static_cast<double>(ok) / static_cast<double>(err.size());
  e.corner_err_px_mean = sum / static_cast<double>(err.size());
  e.corner_err_px_median = median_of(err);
  e.corner_err_px_max = mx;
}

}  // namespace geotrack::sim
