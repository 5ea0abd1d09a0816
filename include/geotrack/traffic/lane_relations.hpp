// SPDX-License-Identifier: MIT
/// @file Lane-following relations per frame (docs/exports.md, "Lane relations"): for every row
/// with a road section and a lane, the preceding and following vehicle in the same lane of the
/// same section, the preceding / alongside / following vehicle in the lanes to its left and right,
/// the distance headway DHW (m, bumper to bumper), time headway THW (s) and time to collision TTC
/// (s, only when closing) - the quantities of the highD dataset, computed from `Road_Section`,
/// `Lane_Number`, the local CRS position, `Vehicle_Length` and the smoothed velocity.
///
/// Geometry: each (section, lane) has a direction of travel, the normalised sum of the unit
/// headings of its rows (traffic/heading.hpp), over the whole table; a lane whose vehicles never
/// moved takes its section's (the sum over the section's lanes). Positions along the lane are
/// the projections of Local_X/Y onto the ego lane's direction; bumpers are +-length/2 from the centre.
/// The lanes numbered lane - 1 and lane + 1 of the same section whose direction is within 60 deg of
/// the ego lane's are its neighbours; which of them lies to the left of the direction of travel is
/// decided by their mean positions (a y-north CRS: left = counter-clockwise of the direction).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/traffic/heading.hpp"

namespace geotrack::traffic {

/// Options of the relation search.
struct LaneRelationOptions {
  /// THW needs the ego's speed along its lane above this (m/s, >= 0; default 0.5, the heading's
  /// standstill speed: a queued vehicle's jitter gives no meaningful headway): THW = DHW / v.
  double min_speed_mps = 0.5;
  /// TTC needs a closing speed above this (m/s, > 0; default 0.1, above the jitter of standing
  /// vehicles' smoothed speeds on the geo-trax sample): TTC = DHW / (v_ego - v_pre).
  double min_closing_mps = 0.1;
  /// A lane needs this many rows with a heading to have a direction (>= 1; default 1).
  std::size_t min_direction_rows = 1;
};
inline void validate(const LaneRelationOptions& o) {
  if (!(o.min_speed_mps >= 0))
    throw make_error({"", 0, "min_speed_mps"}, "must be >= 0", std::to_string(o.min_speed_mps));
  if (!(o.min_closing_mps > 0))
    throw make_error({"", 0, "min_closing_mps"}, "must be > 0", std::to_string(o.min_closing_mps));
  if (o.min_direction_rows < 1) throw make_error({"", 0, "min_direction_rows"}, "must be >= 1", "0");
}

/// Relations per row (same order and size as the table). IDs are Vehicle_IDs, 0 = none. NaN where
/// undefined: DHW without a preceding vehicle or without lengths; THW also when the ego's speed
/// along the lane is at most min_speed_mps; TTC also when not closing.
struct LaneRelations {
  std::vector<TrackId> preceding, following;
  std::vector<TrackId> left_preceding, left_alongside, left_following;
  std::vector<TrackId> right_preceding, right_alongside, right_following;
  std::vector<double> dhw_m, thw_s, ttc_s;
  std::vector<double> speed_along_mps;      ///< ego speed along its lane direction (m/s)
  std::vector<double> preceding_speed_mps;  ///< the preceding vehicle's speed along the ego lane (m/s)
  std::vector<std::int32_t> lane_key;       ///< index into `lanes` (-1 = no section / lane / direction)
  struct Lane {
    std::string section;
    std::int64_t lane = 0;
    Vec2 direction{0, 0};      ///< unit direction of travel (local CRS)
    Vec2 mean_position{0, 0};  ///< mean Local_X/Y of its rows (m)
    std::size_t rows = 0;
    std::int32_t left = -1, right = -1;  ///< neighbour lanes (index into `lanes`, -1 = none)
  };
  std::vector<Lane> lanes;
  Status status = Status::ok;  ///< not_available without Road_Section / Lane_Number, empty_input without rows
  [[nodiscard]] std::size_t size() const noexcept { return preceding.size(); }
};

/// Computes the relations of every row.
/// @param d the dataset (any row order)
/// @param m its motion (traffic::dataset_motion of the same table)
/// @throws Error for invalid options or a motion of another size. O(n k) for k vehicles per lane and frame.
[[nodiscard]] inline LaneRelations lane_relations(const DatasetTable& d, const DatasetMotion& m,
                                                  const LaneRelationOptions& o = {}) {
  validate(o);
  const std::size_t n = d.size();
  if (m.size() != n)
    throw make_error({"", 0, "motion"}, "motion has another number of rows than the dataset", std::to_string(m.size()));
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  LaneRelations r;
  for (auto* v : {&r.preceding, &r.following, &r.left_preceding, &r.left_alongside, &r.left_following,
                  &r.right_preceding, &r.right_alongside, &r.right_following})
    v->assign(n, 0);
  for (auto* v : {&r.dhw_m, &r.thw_s, &r.ttc_s, &r.speed_along_mps, &r.preceding_speed_mps}) v->assign(n, nan);
  r.lane_key.assign(n, -1);
  if (n == 0) {
    r.status = Status::empty_input;
    return r;
  }
  if (!d.has_road) {
    r.status = Status::not_available;
    return r;
  }
  // Lanes: interned (section, lane), direction from the headings, mean position.
  std::map<std::pair<std::string, std::int64_t>, std::int32_t> key_of;
  std::vector<Vec2> dir_sum, pos_sum;
  std::vector<std::size_t> dir_rows;
  for (std::size_t i = 0; i < n; ++i) {
    if (d.road_section[i].empty() || d.lane[i] == kNoLane || !std::isfinite(d.local_x[i]) ||
        !std::isfinite(d.local_y[i]))
      continue;
    auto [it, fresh] = key_of.try_emplace({d.road_section[i], d.lane[i]}, static_cast<std::int32_t>(r.lanes.size()));
    if (fresh) {
      r.lanes.push_back({d.road_section[i], d.lane[i]});
      dir_sum.emplace_back(0, 0), pos_sum.emplace_back(0, 0), dir_rows.push_back(0);
    }
    const auto k = static_cast<std::size_t>(it->second);
    r.lane_key[i] = it->second;
    ++r.lanes[k].rows;
    pos_sum[k] += Vec2(d.local_x[i], d.local_y[i]);
    if (std::isfinite(m.heading_deg[i])) {
      const double a = m.heading_deg[i] * (M_PI / 180.0);
      dir_sum[k] += Vec2(std::cos(a), std::sin(a));
      ++dir_rows[k];
    }
  }
  std::map<std::string, Vec2> section_sum;  // a lane whose vehicles never moved takes its section's direction
  std::map<std::string, std::size_t> section_rows;
  for (std::size_t k = 0; k < r.lanes.size(); ++k) {
    r.lanes[k].mean_position = pos_sum[k] / static_cast<double>(r.lanes[k].rows);
    if (dir_rows[k] >= o.min_direction_rows && dir_sum[k].norm() > 1e-9 * static_cast<double>(dir_rows[k]))
      r.lanes[k].direction = dir_sum[k].normalized();
    auto [it, fresh] = section_sum.try_emplace(r.lanes[k].section, Vec2(0, 0));
    it->second += dir_sum[k];
    section_rows[r.lanes[k].section] += dir_rows[k];
  }
  for (auto& L : r.lanes) {
    const Vec2& sum = section_sum[L.section];
    const std::size_t rows = section_rows[L.section];
    if (L.direction.squaredNorm() == 0 && rows >= o.min_direction_rows && sum.norm() > 1e-9 * static_cast<double>(rows))
      L.direction = sum.normalized();
  }
  const double cos60 = 0.5;
  for (std::size_t k = 0; k < r.lanes.size(); ++k) {
    auto& L = r.lanes[k];
    if (L.direction.squaredNorm() == 0) continue;
    for (const std::int64_t dl : {std::int64_t{-1}, std::int64_t{1}}) {
      const auto it = key_of.find({L.section, L.lane + dl});
      if (it == key_of.end()) continue;
      const auto& A = r.lanes[static_cast<std::size_t>(it->second)];
      if (A.direction.dot(L.direction) < cos60) continue;
      const Vec2 off = A.mean_position - L.mean_position;
      const double side = L.direction.x() * off.y() - L.direction.y() * off.x();  // > 0: left of travel
      (side > 0 ? L.left : L.right) = it->second;
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (r.lane_key[i] >= 0 && r.lanes[static_cast<std::size_t>(r.lane_key[i])].direction.squaredNorm() == 0)
      r.lane_key[i] = -1;

  // Speed along the own lane: the smoothed velocity projected, else the dataset's speed.
  auto along = [&](std::size_t i, const Vec2& dir) {
    if (std::isfinite(m.vx_mps[i]) && std::isfinite(m.vy_mps[i])) return m.vx_mps[i] * dir.x() + m.vy_mps[i] * dir.y();
    return std::isfinite(d.speed_kmh[i]) ? d.speed_kmh[i] / 3.6 : nan;
  };
  auto half_len = [&](std::size_t i) { return std::isfinite(d.length_m[i]) ? d.length_m[i] / 2 : 0.0; };

  // Rows by frame, then by lane within the frame.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d.frame[a] < d.frame[b]; });
  std::vector<std::vector<std::size_t>> in_lane(r.lanes.size());
  std::vector<std::int32_t> touched;
  for (std::size_t s = 0; s < n;) {
    std::size_t e = s;
    while (e < n && d.frame[order[e]] == d.frame[order[s]]) ++e;
    for (const auto k : touched) in_lane[static_cast<std::size_t>(k)].clear();
    touched.clear();
    for (std::size_t q = s; q < e; ++q) {
      const std::size_t i = order[q];
      if (r.lane_key[i] < 0) continue;
      auto& v = in_lane[static_cast<std::size_t>(r.lane_key[i])];
      if (v.empty()) touched.push_back(r.lane_key[i]);
      v.push_back(i);
    }
    for (std::size_t q = s; q < e; ++q) {
      const std::size_t i = order[q];
      if (r.lane_key[i] < 0) continue;
      const auto& L = r.lanes[static_cast<std::size_t>(r.lane_key[i])];
      const Vec2 dir = L.direction;
      const double si = d.local_x[i] * dir.x() + d.local_y[i] * dir.y();
      const double vi = along(i, dir);
      r.speed_along_mps[i] = vi;
      // same lane: nearest centre ahead and behind
      double best_ahead = std::numeric_limits<double>::infinity(), best_behind = best_ahead;
      std::size_t pre = n, fol = n;
      for (const std::size_t j : in_lane[static_cast<std::size_t>(r.lane_key[i])]) {
        if (j == i || d.vehicle_id[j] == d.vehicle_id[i]) continue;
        const double ds = d.local_x[j] * dir.x() + d.local_y[j] * dir.y() - si;
        if (ds > 0 && ds < best_ahead) best_ahead = ds, pre = j;
        if (ds < 0 && -ds < best_behind) best_behind = -ds, fol = j;
      }
      if (fol < n) r.following[i] = d.vehicle_id[fol];
      if (pre < n) {
        r.preceding[i] = d.vehicle_id[pre];
        const double vj = along(pre, dir);
        r.preceding_speed_mps[i] = vj;
        if (std::isfinite(d.length_m[i]) && std::isfinite(d.length_m[pre])) {
          const double dhw = best_ahead - (d.length_m[i] + d.length_m[pre]) / 2;
          r.dhw_m[i] = dhw;
          if (vi > o.min_speed_mps) r.thw_s[i] = dhw / vi;
          if (dhw > 0 && vi - vj > o.min_closing_mps) r.ttc_s[i] = dhw / (vi - vj);
        }
      }
      // neighbour lanes: preceding (rear ahead of our front), alongside (overlap), following
      auto neighbours = [&](std::int32_t lane, TrackId& p_id, TrackId& a_id, TrackId& f_id) {
        if (lane < 0) return;
        const double front = si + half_len(i), rear = si - half_len(i);
        double bp = std::numeric_limits<double>::infinity(), bf = bp, ba = bp;
        for (const std::size_t j : in_lane[static_cast<std::size_t>(lane)]) {
          if (d.vehicle_id[j] == d.vehicle_id[i]) continue;
          const double sj = d.local_x[j] * dir.x() + d.local_y[j] * dir.y();
          const double jf = sj + half_len(j), jr = sj - half_len(j);
          if (jr >= front) {
            if (jr - front < bp) bp = jr - front, p_id = d.vehicle_id[j];
          } else if (jf <= rear) {
            if (rear - jf < bf) bf = rear - jf, f_id = d.vehicle_id[j];
          } else if (std::abs(sj - si) < ba) {
            ba = std::abs(sj - si), a_id = d.vehicle_id[j];
          }
        }
      };
      neighbours(L.left, r.left_preceding[i], r.left_alongside[i], r.left_following[i]);
      neighbours(L.right, r.right_preceding[i], r.right_alongside[i], r.right_following[i]);
    }
    s = e;
  }
  return r;
}

}  // namespace geotrack::traffic
