// SPDX-License-Identifier: MIT
/// @file Lane paths of a synthetic flight: arc-length parametrised centre lines (straight and
/// turning movements through an intersection), signal groups, parking spots, and the layout
/// traced by eye on Songdo scene 00003 (docs/synthetic.md, "Lanes of scene 00003").
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <optional>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/lanes.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::sim {

/// Kind of movement through the intersection.
enum class Movement : std::uint8_t { straight, left, right };

[[nodiscard]] constexpr const char* to_string(Movement m) noexcept {
  return m == Movement::left ? "left" : m == Movement::right ? "right" : "straight";
}

/// A lane path in scene pixels, resampled at ~1 px, with arc length, heading and curvature.
class Path {
 public:
  Path() = default;
  /// @param points polyline in scene px (>= 2 distinct points), resampled at `step_px`.
  Path(std::string name, const std::vector<Vec2>& points, double step_px = 1.0) : name_(std::move(name)) {
    GEOTRACK_ASSERT(points.size() >= 2, "a path needs two points");
    std::vector<double> cum{0};
    for (std::size_t i = 1; i < points.size(); ++i) cum.push_back(cum.back() + (points[i] - points[i - 1]).norm());
    const double total = cum.back();
    const auto n = static_cast<std::size_t>(std::max(2.0, std::ceil(total / step_px) + 1));
    std::size_t seg = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double s = total * static_cast<double>(k) / static_cast<double>(n - 1);
      while (seg + 2 < cum.size() && cum[seg + 1] < s) ++seg;
      const double len = cum[seg + 1] - cum[seg];
      const double t = len > 0 ? std::clamp((s - cum[seg]) / len, 0.0, 1.0) : 0.0;
      pts_.push_back(points[seg] + t * (points[seg + 1] - points[seg]));
      s_.push_back(s);
    }
    heading_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 d = pts_[std::min(k + 1, n - 1)] - pts_[k == 0 ? 0 : k - 1];
      heading_[k] = std::atan2(d.y(), d.x());
    }
    curvature_.assign(n, 0.0);
    const std::size_t w = 8;  // curvature over +-8 samples
    for (std::size_t k = w; k + w < n; ++k) {
      double dh = heading_[k + w] - heading_[k - w];
      dh = std::remainder(dh, 2 * M_PI);
      curvature_[k] = std::abs(dh) / (s_[k + w] - s_[k - w]);
    }
  }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] double length() const noexcept { return s_.empty() ? 0 : s_.back(); }
  /// Point at arc length s (px), clamped to the path.
  [[nodiscard]] Vec2 point(double s) const {
    return interp(s, [this](std::size_t i) { return pts_[i]; });
  }
  /// Heading at arc length s: angle of the direction of travel in image axes (rad, atan2(dy, dx)).
  [[nodiscard]] double heading(double s) const {
    const auto [i, t] = locate(s);
    if (t == 0 || i + 1 >= heading_.size()) return heading_[i];
    const double d = std::remainder(heading_[i + 1] - heading_[i], 2 * M_PI);
    return heading_[i] + t * d;
  }
  /// Curvature |dheading/ds| (1/px) at arc length s.
  [[nodiscard]] double curvature(double s) const { return curvature_[locate(s).first]; }
  [[nodiscard]] const std::vector<Vec2>& samples() const noexcept { return pts_; }

 private:
  [[nodiscard]] std::pair<std::size_t, double> locate(double s) const {
    if (s <= 0) return {0, 0.0};
    if (s >= s_.back()) return {s_.size() - 1, 0.0};
    const auto it = std::upper_bound(s_.begin(), s_.end(), s);
    const auto i = static_cast<std::size_t>(it - s_.begin()) - 1;
    return {i, (s - s_[i]) / (s_[i + 1] - s_[i])};
  }
  template <class F>
  [[nodiscard]] Vec2 interp(double s, F f) const {
    const auto [i, t] = locate(s);
    if (t == 0 || i + 1 >= pts_.size()) return f(i);
    return (1 - t) * f(i) + t * f(i + 1);
  }
  std::string name_;
  std::vector<Vec2> pts_;
  std::vector<double> s_, heading_, curvature_;
};

/// Where two paths first cross: arc lengths on each (px), the point (scene px) and the angle
/// between their headings there (deg, [0, 180]).
struct PathCrossing {
  double s_a_px = 0, s_b_px = 0;
  Vec2 point{0, 0};
  double angle_deg = 0;
};

/// The first crossing of `a` by `b` along `a` (samples every `step_px`, refined on the paths'
/// own samples), or none.
[[nodiscard]] inline std::optional<PathCrossing> first_crossing(const Path& a, const Path& b, double step_px = 20) {
  const auto coarse = [&](const Path& p) {
    std::vector<double> s;
    for (double x = 0; x < p.length(); x += step_px) s.push_back(x);
    s.push_back(p.length());
    return s;
  };
  const auto cross = [](const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1, double& t, double& u) {
    const Vec2 r = p1 - p0, q = q1 - q0, w = q0 - p0;
    const double den = r.x() * q.y() - r.y() * q.x();
    if (den == 0) return false;
    t = (w.x() * q.y() - w.y() * q.x()) / den, u = (w.x() * r.y() - w.y() * r.x()) / den;
    return t >= 0 && t < 1 && u >= 0 && u <= 1;
  };
  const std::vector<double> sa = coarse(a), sb = coarse(b);
  for (std::size_t i = 0; i + 1 < sa.size(); ++i)
    for (std::size_t j = 0; j + 1 < sb.size(); ++j) {
      double t = 0, u = 0;
      // a little wider than the coarse pieces: the fine paths bend between the samples
      const double ea = sa[i + 1] - sa[i], eb = sb[j + 1] - sb[j];
      if (!cross(a.point(sa[i]), a.point(sa[i + 1]), b.point(sb[j]), b.point(sb[j + 1]), t, u)) continue;
      // refine on 1-px steps around the coarse crossing
      double s0 = sa[i] - ea, s1 = sa[i + 1] + ea, r0 = sb[j] - eb, r1 = sb[j + 1] + eb;
      for (double x = std::max(0.0, s0); x < std::min(a.length(), s1); x += 1)
        for (double y = std::max(0.0, r0); y < std::min(b.length(), r1); y += 1) {
          double tt = 0, uu = 0;
          if (!cross(a.point(x), a.point(x + 1), b.point(y), b.point(y + 1), tt, uu)) continue;
          PathCrossing c;
          c.s_a_px = x + tt, c.s_b_px = y + uu;
          c.point = a.point(c.s_a_px);
          const double d = std::abs(std::remainder(a.heading(c.s_a_px) - b.heading(c.s_b_px), 2 * M_PI));
          c.angle_deg = d * 180 / M_PI;
          return c;
        }
    }
  return std::nullopt;
}

/// A lane path with its signal group and the arc length of its stop line.
struct Route {
  Path path;
  Movement movement = Movement::straight;
  int signal_group = 0;         ///< index into the signal plan's green phases; < 0 = no signal
  double stop_s_px = 0;         ///< arc length of the stop line (px)
  double flow_veh_per_h = 400;  ///< arrival rate at the path start (vehicles per hour)
  /// Routes this one yields to (a two-way stop): its drivers stop at the stop line and go when the
  /// time between two passages of those routes' vehicles at the crossing of the paths, or from
  /// their own arrival to the next passage, is at least their critical gap; empty = none.
  std::vector<int> yield_to;
};

/// A stationary (parked) vehicle: centre and heading in scene px / rad.
struct ParkingSpot {
  Vec2 centre{0, 0};
  double heading_rad = 0;
};

/// Lanes, signals and parking of one scene.
struct Layout {
  std::string scene;  ///< scene name (e.g. "00003")
  std::vector<Route> routes;
  std::vector<ParkingSpot> parking;
  int signal_groups = 4;  ///< one green phase per group, in order
};

namespace detail {

/// Cubic Bezier from p0 (tangent t0) to p3 (tangent t3), sampled every ~2 px.
inline std::vector<Vec2> bezier(const Vec2& p0, const Vec2& t0, const Vec2& p3, const Vec2& t3) {
  const double d = (p3 - p0).norm() / 2.6;
  const Vec2 p1 = p0 + d * t0, p2 = p3 - d * t3;
  const int n = std::max(8, static_cast<int>((p3 - p0).norm() / 2));
  std::vector<Vec2> out;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n, u = 1 - t;
    out.push_back(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
  }
  return out;
}

/// One arm of an intersection: centre line from `far` (outside the image) to `near` (the stop
/// line); inbound lanes lie to the right of the inbound direction, outbound lanes to its left.
struct Arm {
  Vec2 far, near;
  double lane_w_px;
  [[nodiscard]] Vec2 dir_in() const { return (near - far).normalized(); }
  [[nodiscard]] Vec2 right_in() const {
    const Vec2 u = dir_in();
    return {-u.y(), u.x()};
  }
  /// Inbound lane i (1 = next to the centre line): far and near points.
  [[nodiscard]] std::pair<Vec2, Vec2> in_lane(int i) const {
    const Vec2 o = (i - 0.5) * lane_w_px * right_in();
    return {far + o, near + o};
  }
  [[nodiscard]] std::pair<Vec2, Vec2> out_lane(int j) const {
    const Vec2 o = -(j - 0.5) * lane_w_px * right_in();
    return {near + o, far + o};
  }
};

inline Route make_route(const std::string& name, const Arm& from, int lane_in, const Arm& to, int lane_out, Movement m,
                        int group, double flow) {
  const auto [a0, a1] = from.in_lane(lane_in);
  const auto [b0, b1] = to.out_lane(lane_out);
  std::vector<Vec2> pts{a0};
  const auto mid = bezier(a1, from.dir_in(), b0, -to.dir_in());
  pts.insert(pts.end(), mid.begin(), mid.end());
  pts.push_back(b1);
  Route r;
  r.path = Path(name, pts);
  r.movement = m;
  r.signal_group = group;
  r.stop_s_px = (a1 - a0).norm();
  r.flow_veh_per_h = flow;
  return r;
}

}  // namespace detail

/// The layout of Songdo scene 00003 (3840 x 2160), traced on the image: a four-arm signalised
/// intersection, right-hand traffic, lanes 60 px (3.0 m at the default 0.05 m/px) wide.
/// Arms (centre line far -> stop line, scene px): west (-300, 1331) -> (1550, 1277), 5 inbound
/// (eastbound) and 3 outbound lanes; east (4140, 1239) -> (2590, 1289), 3 in / 3 out; north
/// (2681, -300) -> (2270, 850), 5 in / 4 out; south (1989, 2460) -> (1989, 1705), 5 in / 3 out.
/// Movements per approach: left from lane 1, straight from lanes 2-3 (1 for the east arm),
/// right from the outermost used lane. Split signal phasing: west, east, north, south approaches
/// get their green in turn, so no two conflicting movements move together. Parking: three spots
/// in the unused kerb lane of the west arm and one beside the east exit.
namespace detail {
/// The four arms of scene 00003 (scene px; lanes 60 px wide) with their inbound and outbound lane counts.
struct SongdoArm {
  const char* name;
  Arm arm;
  int lanes_in, lanes_out;
};
inline std::array<SongdoArm, 4> songdo_00003_arms() {
  const double w = 60;
  return {{{"W", {{-300, 1331}, {1550, 1277}, w}, 5, 3},
           {"E", {{4140, 1239}, {2590, 1289}, w}, 3, 3},
           {"N", {{2681, -300}, {2270, 850}, w}, 5, 4},
           {"S", {{1989, 2460}, {1989, 1705}, w}, 5, 3}}};
}
}  // namespace detail

[[nodiscard]] inline Layout songdo_00003_layout(double through_flow = 400, double turn_flow = 160) {
  using detail::Arm;
  using detail::make_route;
  const auto arms = detail::songdo_00003_arms();
  const double w = arms[0].arm.lane_w_px;
  const Arm& west = arms[0].arm;
  const Arm& east = arms[1].arm;
  const Arm& north = arms[2].arm;
  const Arm& south = arms[3].arm;
  Layout l;
  l.scene = "00003";
  using M = Movement;
  // group 0: west approach (eastbound)
  l.routes.push_back(make_route("EB-left", west, 1, north, 1, M::left, 0, turn_flow));
  l.routes.push_back(make_route("EB-straight-2", west, 2, east, 2, M::straight, 0, through_flow));
  l.routes.push_back(make_route("EB-straight-3", west, 3, east, 3, M::straight, 0, through_flow));
  l.routes.push_back(make_route("EB-right", west, 4, south, 3, M::right, 0, turn_flow));
  // group 1: east approach (westbound)
  l.routes.push_back(make_route("WB-left", east, 1, south, 1, M::left, 1, turn_flow));
  l.routes.push_back(make_route("WB-straight-2", east, 2, west, 2, M::straight, 1, through_flow));
  l.routes.push_back(make_route("WB-right", east, 3, north, 4, M::right, 1, turn_flow));
  // group 2: north approach (southbound)
  l.routes.push_back(make_route("SB-left", north, 1, east, 1, M::left, 2, turn_flow));
  l.routes.push_back(make_route("SB-straight-2", north, 2, south, 2, M::straight, 2, through_flow));
  l.routes.push_back(make_route("SB-straight-3", north, 3, south, 3, M::straight, 2, through_flow));
  l.routes.push_back(make_route("SB-right", north, 5, west, 3, M::right, 2, turn_flow));
  // group 3: south approach (northbound)
  l.routes.push_back(make_route("NB-left", south, 1, west, 1, M::left, 3, turn_flow));
  l.routes.push_back(make_route("NB-straight-2", south, 2, north, 2, M::straight, 3, through_flow));
  l.routes.push_back(make_route("NB-straight-3", south, 3, north, 3, M::straight, 3, through_flow));
  l.routes.push_back(make_route("NB-right", south, 5, east, 3, M::right, 3, turn_flow));
  const auto spot = [&](double x) {
    const Vec2 c = west.far + (x - west.far.x()) / west.dir_in().x() * west.dir_in() + 4.4 * w * west.right_in();
    return ParkingSpot{c, std::atan2(west.dir_in().y(), west.dir_in().x())};
  };
  l.parking = {spot(520), spot(820), spot(1150)};
  const auto [e_near, e_far] = east.out_lane(4);
  const double t_e = (3350 - e_near.x()) / (e_far.x() - e_near.x());
  l.parking.push_back({e_near + t_e * (e_far - e_near), std::atan2(-east.dir_in().y(), -east.dir_in().x())});
  return l;
}

/// The road segmentation of scene 00003 (what `georeference --segmentation` reads): one lane
/// quadrilateral per inbound and outbound lane of each arm, from its far point to the stop line,
/// sections "<arm>_in" / "<arm>_out" (arms W, E, N, S), lanes numbered from the centre line (1).
/// The intersection box itself belongs to no lane.
[[nodiscard]] inline traffic::RoadSegmentation songdo_00003_segmentation() {
  traffic::RoadSegmentation seg;
  for (const auto& a : detail::songdo_00003_arms()) {
    const Vec2 r = a.arm.right_in();
    const double w = a.arm.lane_w_px;
    const auto strip = [&](const std::string& section, int lane, double o0, double o1) {
      traffic::LanePolygon p;
      p.section = section, p.lane = lane;
      p.corners = {a.arm.far + o0 * r, a.arm.near + o0 * r, a.arm.near + o1 * r, a.arm.far + o1 * r};
      seg.lanes.push_back(p);
    };
    for (int i = 1; i <= a.lanes_in; ++i) strip(std::string(a.name) + "_in", i, (i - 1) * w, i * w);
    for (int j = 1; j <= a.lanes_out; ++j) strip(std::string(a.name) + "_out", j, -(j - 1) * w, -j * w);
  }
  return seg;
}

/// The built-in road segmentation of a scene by name ("00003").
/// @throws Error for a scene without one.
[[nodiscard]] inline traffic::RoadSegmentation builtin_segmentation(const std::string& scene) {
  if (scene == "00003") return songdo_00003_segmentation();
  throw make_error({"", 0, "scene"}, "no built-in road segmentation for this scene (available: 00003)", scene);
}

/// The built-in layout of a scene by name ("00003").
/// @throws Error for a scene without a built-in layout.
[[nodiscard]] inline Layout builtin_layout(const std::string& scene) {
  if (scene == "00003") return songdo_00003_layout();
  throw make_error({"", 0, "scene"}, "no built-in lane layout for this scene (available: 00003)", scene);
}

}  // namespace geotrack::sim
