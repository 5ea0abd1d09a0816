// SPDX-License-Identifier: MIT
/// @file Lanes derived from trajectories alone (traffic/lane_derivation.hpp) against the exact
/// layouts of synthetic flights over the three scenes: every lane that at least 10 true vehicles
/// drove is found, the centre lines lie within a few decimetres, the stop lines where the queues
/// stand, the turning movements and their shares; too few vehicles are reported, not invented; a
/// dataset from two sites is refused.
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <set>

#include "geotrack/sim/flight.hpp"
#include "geotrack/sim/layout_file.hpp"
#include "geotrack/traffic/lane_derivation.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
using test::Flight;
using test::fly;

namespace {

/// How the derived lanes compare with the true ones.
struct Score {
  std::size_t true_lanes_used = 0, found = 0, derived = 0, matched = 0;
  std::vector<double> centre_err_m, stop_err_m;
  std::size_t true_routes_used = 0, routes_found = 0;
  double worst_share_err = 0;
  std::size_t true_route_vehicles = 0, derived_route_vehicles = 0;  ///< over the found routes
  std::vector<std::string> missed;
};

/// Matching rule: derived lane d matches true lane t when their directions agree (cos > 0.9) and at
/// least 10 m of d's centre line lies inside t's strip (|lateral| < w / 2, foot inside t); one to one,
/// greedily by that overlap. A true lane is used by a vehicle that drove 15 m inside its strip (the
/// derivation's minimum lane length).
Score score(const Flight& f, const traffic::LaneDerivation& got) {
  Score s;
  const double gsd = got.gsd_m_per_px;
  const auto& tl = f.spec.lanes;
  const auto inside = [&](const sim::LaneSpec& t, const Vec2& p) {
    const auto foot = traffic::detail::project_onto(t.points, p);
    return foot.interior && std::abs(foot.lateral) < t.width_px / 2 ? std::optional<double>(foot.lateral)
                                                                    : std::nullopt;
  };
  // true use: vehicles with >= 10 m inside a lane (moving rows of the exact truth)
  std::vector<std::set<int>> users(tl.size());
  std::map<std::pair<int, std::size_t>, double> driven;
  std::map<int, int> route_of;
  for (const auto& frame : f.plan.frames)
    for (const auto& r : frame) {
      if (!r.in_truth || r.parked || r.speed_mps < 1.5) continue;
      route_of[r.uid] = r.route;
      const Vec2 dir(std::cos(r.heading_rad), std::sin(r.heading_rad));
      for (std::size_t i = 0; i < tl.size(); ++i)
        if (inside(tl[i], r.scene_px) && traffic::detail::mean_direction(tl[i].points).dot(dir) > 0.9)
          driven[{r.uid, i}] += r.speed_mps / f.plan.options.fps;
    }
  for (const auto& [k, m] : driven)
    if (m >= 15) users[k.second].insert(k.first);
  // one-to-one matching by overlap
  std::vector<std::tuple<double, std::size_t, std::size_t>> cand;
  for (std::size_t j = 0; j < got.lanes.size(); ++j)
    for (std::size_t i = 0; i < tl.size(); ++i) {
      const auto& dl = got.lanes[j];
      if (traffic::detail::mean_direction(dl.centre_px).dot(traffic::detail::mean_direction(tl[i].points)) < 0.9)
        continue;
      std::size_t in = 0;
      for (const auto& p : dl.centre_px) in += inside(tl[i], p) ? 1 : 0;
      const double overlap_m = static_cast<double>(in) * 1.0;  // centre lines are sampled every metre
      if (overlap_m >= 10) cand.push_back({overlap_m, i, j});
    }
  std::sort(cand.rbegin(), cand.rend());
  std::map<std::size_t, std::size_t> true_of, derived_of;
  for (const auto& [ov, i, j] : cand)
    if (!true_of.count(j) && !derived_of.count(i)) true_of[j] = i, derived_of[i] = j;
  s.derived = got.lanes.size(), s.matched = true_of.size();
  for (std::size_t i = 0; i < tl.size(); ++i) {
    if (users[i].size() < 10) continue;
    ++s.true_lanes_used;
    if (derived_of.count(i))
      ++s.found;
    else
      s.missed.push_back(tl[i].name + " (" + std::to_string(users[i].size()) + " vehicles)");
  }
  for (const auto& [j, i] : true_of) {
    for (const auto& p : got.lanes[j].centre_px)
      if (const auto lat = inside(tl[i], p)) s.centre_err_m.push_back(std::abs(*lat) * gsd);
    // stop line: the true one is the end of an entry lane of a signalised route
    const auto& l = got.lanes[j];
    const bool entry = std::any_of(f.spec.routes.begin(), f.spec.routes.end(),
                                   [&](const auto& r) { return r.from == tl[i].name && r.signal_group >= 0; });
    if (entry && std::isfinite(l.stop_s_px)) {
      const Vec2 p = traffic::detail::point_at(l.centre_px, l.stop_s_px);
      const auto foot = traffic::detail::project_onto(tl[i].points, p);
      double len = 0;
      for (std::size_t k = 1; k < tl[i].points.size(); ++k) len += (tl[i].points[k] - tl[i].points[k - 1]).norm();
      s.stop_err_m.push_back((foot.s - len) * gsd);
    }
  }
  // routes: vehicles per true route that drove 15 m of both its lanes; found when the derivation has the
  // movement between the lanes matched to them
  std::map<std::size_t, std::size_t> per_route;
  for (const auto& [uid, r] : route_of) {
    const auto& rs = f.spec.routes[static_cast<std::size_t>(r)];
    const auto lane_index = [&](const std::string& n) {
      for (std::size_t i = 0; i < tl.size(); ++i)
        if (tl[i].name == n) return static_cast<std::int64_t>(i);
      return std::int64_t{-1};
    };
    const auto a = lane_index(rs.from), b = lane_index(rs.to);
    if (a < 0 || b < 0) continue;
    if (driven[{uid, static_cast<std::size_t>(a)}] >= 15 && driven[{uid, static_cast<std::size_t>(b)}] >= 15)
      ++per_route[static_cast<std::size_t>(r)];
  }
  std::map<std::string, std::size_t> from_total;
  for (const auto& [r, n] : per_route) from_total[f.spec.routes[r].from] += n;
  for (const auto& [r, n] : per_route) {
    if (n < 10) continue;
    ++s.true_routes_used;
    const auto& rs = f.spec.routes[r];
    const std::size_t before = s.routes_found;
    for (const auto& m : got.movements) {
      if (!true_of.count(m.from) || !true_of.count(m.to)) continue;
      if (tl[true_of[m.from]].name != rs.from || tl[true_of[m.to]].name != rs.to) continue;
      ++s.routes_found;
      s.true_route_vehicles += n, s.derived_route_vehicles += m.vehicles;
      const double share = static_cast<double>(n) / static_cast<double>(from_total[rs.from]);
      s.worst_share_err = std::max(s.worst_share_err, std::abs(m.share - share));
    }
    if (s.routes_found == before) s.missed.push_back("route " + rs.name + " (" + std::to_string(n) + " vehicles)");
  }
  return s;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double p95(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(0.95 * static_cast<double>(v.size() - 1))];
}

}  // namespace

TEST_CASE("lane derivation: every lane that 10 true vehicles drove is found on flights over the three scenes") {
  for (const std::string name : {"00003", "00972", "03936"}) {
    CAPTURE(name);
    const Flight f = fly(test::scene_spec(name, test::source_dir()), 600, 0, 11);
    const auto got = traffic::derive_lanes(f.data);
    REQUIRE(got.status == Status::ok);
    CHECK(got.gsd_m_per_px == doctest::Approx(0.05).epsilon(1e-6));
    const Score s = score(f, got);
    std::string missed;
    for (const auto& m : s.missed) missed += " " + m;
    MESSAGE(name << ": " << s.found << " of " << s.true_lanes_used << " used lanes found (missed:" << missed << "), "
                 << s.matched << " of " << s.derived << " derived lanes matched; centre line error mean "
                 << mean(s.centre_err_m) << " m, p95 " << p95(s.centre_err_m) << " m; stop line error mean "
                 << mean(s.stop_err_m) << " m over " << s.stop_err_m.size() << " lanes; " << s.routes_found << " of "
                 << s.true_routes_used << " routes (" << s.derived_route_vehicles << " vehicles, truth "
                 << s.true_route_vehicles << "), worst share error " << s.worst_share_err << "; " << got.rejected.size()
                 << " rejected candidates");
    CHECK(s.true_lanes_used >= 13);
    CHECK(s.found == s.true_lanes_used);
    CHECK(s.matched + 3 >= s.derived);  // at most three pieces of through paths inside the intersection
    CHECK(mean(s.centre_err_m) < 0.1);
    CHECK(p95(s.centre_err_m) < 0.2);
    // the simulator's queue heads stand the IDM standstill gap (2 m) short of the line
    CHECK(s.stop_err_m.size() >= 9);
    for (const double e : s.stop_err_m) CHECK(e == doctest::Approx(-2.0).epsilon(0).scale(1).epsilon(0.1));
    CHECK(s.routes_found == s.true_routes_used);
    CHECK(s.worst_share_err < 0.05);
    // a lane is on its section's side of the travel direction: numbers 1..n, no gaps
    std::map<std::string, std::set<std::int64_t>> numbers;
    for (const auto& l : got.lanes) numbers[l.section].insert(l.number);
    for (const auto& [sec, nums] : numbers) CHECK(*nums.rbegin() == static_cast<std::int64_t>(nums.size()));
    for (const auto& l : got.lanes) CHECK(l.vehicles >= 10);
  }
}

TEST_CASE("lane derivation: too few vehicles are reported as candidates and make no lane") {
  const Flight f = fly(test::scene_spec("00003", test::source_dir()), 60, 0, 5);
  const auto got = traffic::derive_lanes(f.data);
  REQUIRE(got.status == Status::ok);
  for (const auto& l : got.lanes) CHECK(l.vehicles >= 10);
  REQUIRE(!got.rejected.empty());
  std::size_t thin = 0;
  for (const auto& c : got.rejected) thin += c.vehicles < 10 ? 1 : 0;
  CHECK(thin > 0);
  MESSAGE(got.lanes.size() << " lanes and " << got.rejected.size() << " rejected candidates from a 60-s flight");
  // with a lower bar the same flight gives more lanes, each with the vehicles asked for
  traffic::LaneDerivationOptions o;
  o.min_vehicles = 3;
  const auto more = traffic::derive_lanes(f.data, o);
  CHECK(more.lanes.size() > got.lanes.size());
  for (const auto& l : more.lanes) CHECK(l.vehicles >= 3);
}

TEST_CASE("lane derivation: a dataset from two sites is refused and bad options are named") {
  Flight f = fly(test::scene_spec("00003", test::source_dir()), 20, 0, 5);
  DatasetTable two = f.data;
  const std::size_t n = two.size();
  for (std::size_t i = 0; i < n; ++i) {  // the same pixels at a site 5 km away
    two.vehicle_id.push_back(f.data.vehicle_id[i] + 100000), two.frame.push_back(f.data.frame[i]);
    two.ortho_x.push_back(f.data.ortho_x[i]), two.ortho_y.push_back(f.data.ortho_y[i]);
    two.local_x.push_back(f.data.local_x[i] + 5000), two.local_y.push_back(f.data.local_y[i]);
    two.speed_kmh.push_back(f.data.speed_kmh[i]), two.length_m.push_back(f.data.length_m[i]);
  }
  CHECK_THROWS_WITH(static_cast<void>(traffic::derive_lanes(two)), doctest::Contains("several sites"));
  DatasetTable bare = f.data;
  bare.local_x.assign(n, std::numeric_limits<double>::quiet_NaN());
  CHECK_THROWS_WITH(static_cast<void>(traffic::derive_lanes(bare)), doctest::Contains("gsd_m_per_px"));
  traffic::LaneDerivationOptions o;
  o.gsd_m_per_px = 0.05;
  CHECK(traffic::derive_lanes(bare, o).status == Status::ok);
  o.heading_bins = 3;
  CHECK_THROWS_WITH(static_cast<void>(traffic::derive_lanes(f.data, o)), doctest::Contains("heading_bins"));
  CHECK(traffic::derive_lanes(DatasetTable{}).status == Status::empty_input);
  DatasetTable standing = f.data;
  standing.speed_kmh.assign(n, 0.0);
  CHECK(traffic::derive_lanes(standing).status == Status::empty_input);
}

TEST_CASE("lane derivation: the segmentation of the derived lanes gives the rows their lane") {
  const Flight f = fly(test::scene_spec("03936", test::source_dir()), 600, 0, 11);
  const auto got = traffic::derive_lanes(f.data);
  const RoadSegmentation seg = traffic::to_segmentation(got);
  REQUIRE(!seg.lanes.empty());
  const RoadSegmentation truth = sim::layout_to_segmentation(f.spec);
  // rows inside a true lane: the derived (section, lane) after the best one-to-one relabelling
  std::map<std::pair<std::string, std::string>, std::size_t> pairs;
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    const Vec2 p(f.data.ortho_x[i], f.data.ortho_y[i]);
    const auto t = truth.find(p);
    if (t < 0) continue;
    ++labelled;
    const auto d = seg.find(p);
    if (d < 0) continue;
    const auto& dl = seg.lanes[static_cast<std::size_t>(d)];
    ++pairs[{truth.lanes[static_cast<std::size_t>(t)].section, dl.section + ":" + std::to_string(dl.lane)}];
  }
  const std::size_t agree = test::one_to_one_agreement(pairs);
  const double share = static_cast<double>(agree) / static_cast<double>(labelled);
  MESSAGE("rows in a true lane with the derived lane after relabelling: " << share << " of " << labelled);
  CHECK(share > 0.9);
}

TEST_CASE("lane derivation: the derived lanes as a layout file build and the simulator flies over them") {
  const Flight f = fly(test::scene_spec("03936", test::source_dir()), 600, 0, 11);
  const auto got = traffic::derive_lanes(f.data);
  const sim::DerivedLayout dl = sim::layout_from_lanes(got, {.fps = 10});
  REQUIRE(dl.status == Status::ok);
  CHECK(dl.spec.lanes.size() == got.lanes.size());
  CHECK(dl.spec.routes.size() >= got.movements.size());
  CHECK(dl.spec.signal_groups == 4);
  const sim::LayoutSpec back = sim::read_layout([&] {
    const auto p = test::binary_dir() / "tests" / "derived_03936.layout";
    sim::write_layout(p, dl.spec);
    return p;
  }());
  CHECK(sim::format_layout(back) == sim::format_layout(dl.spec));
  // a flight over the derived site: its vehicles drive the derived lanes
  const Flight g = fly(back, 120, 0, 2, 0.0);
  CHECK(g.data.size() > 1000);
  const auto again = traffic::derive_lanes(g.data, {.min_vehicles = 3});
  CHECK(again.lanes.size() >= got.lanes.size() / 2);
  CHECK(sim::layout_from_lanes({}).status == Status::empty_input);
}
