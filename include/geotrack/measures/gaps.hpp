// SPDX-License-Identifier: MIT
/// @file Gap acceptance at an unsignalised conflict (docs/measures.md, "Gap acceptance"): the
/// gaps in the major stream at a conflict gate that each minor-stream driver rejected and the one
/// it accepted, the critical gap by maximum likelihood (Troutbeck 1992) with a log-normal
/// distribution and its standard error, and the follow-up time.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/measures/stops.hpp"

namespace geotrack::measures {

struct GapOptions {
  /// The gate where the streams meet: a zone (a passage is an entry into it) or a line (a
  /// crossing of it, either way); by name.
  std::string conflict_gate;
  std::vector<std::string> major_entries;  ///< entry gates of the major stream's journeys (by name)
  std::vector<std::string> minor_entries;  ///< entry gates of the minor stream's journeys (by name)
  /// The time from a minor driver's arrival (the start of its final standstill before the conflict gate)
  /// to the next major passage is a gap it was offered (a lag); default on.
  bool lags = true;
  /// Drivers who took the first gap (or lag) offered enter the likelihood with a largest rejected
  /// gap of 0 (F(a) alone: the probability of a consistent driver taking it); default on. Off:
  /// only drivers who rejected a gap, a common restriction, which favours the slow deciders (the
  /// estimate is biased up: docs/measures.md).
  bool include_unrejected = true;
};

/// One minor-stream driver at the conflict.
struct GapDriver {
  std::size_t journey = 0;         ///< index into JourneySet::journeys
  TrackId vehicle = 0;             ///< its first piece
  double arrival_s = 0;            ///< start of its final standstill before the conflict gate (s)
  double passage_s = 0;            ///< its own passage of the conflict gate (s)
  std::vector<double> rejected_s;  ///< the gaps (and lag) it let pass (s), in order
  double accepted_s = std::numeric_limits<double>::quiet_NaN();  ///< the gap (or lag) it went in (s)
  bool accepted_lag = false;  ///< it went before the first major passage after its arrival
  /// It stood behind another minor-stream driver (stopped before the one ahead of it passed): its
  /// gaps are not its own choice (it is used for the follow-up time only).
  bool queued = false;
  bool used = false;  ///< in the likelihood
  /// The largest gap (or lag) it let pass (s), 0 when it took the first one offered.
  [[nodiscard]] double largest_rejected_s() const {
    return rejected_s.empty() ? 0.0 : *std::max_element(rejected_s.begin(), rejected_s.end());
  }
};

struct GapAcceptance {
  std::vector<GapDriver> drivers;        ///< minor-stream drivers that stopped before the gate, by passage
  std::vector<double> major_passages_s;  ///< the major stream's passages of the gate (s), ascending
  std::size_t used = 0;                  ///< drivers in the likelihood
  std::size_t inconsistent = 0;          ///< drivers whose accepted gap is not longer than a rejected one (left out)
  std::size_t not_stopped = 0;           ///< minor-stream drivers that passed without stopping (left out)
  /// The log-normal of the critical gap: the mean and sd of its log, and the critical gap's
  /// mean exp(mu + sigma^2 / 2) and median exp(mu) with their standard errors (s; from the
  /// inverse of the log-likelihood's Hessian, the delta method). NaN with fewer than 3 drivers.
  double mu = std::numeric_limits<double>::quiet_NaN(), sigma = std::numeric_limits<double>::quiet_NaN();
  double mean_s = std::numeric_limits<double>::quiet_NaN(), mean_se_s = std::numeric_limits<double>::quiet_NaN();
  double median_s = std::numeric_limits<double>::quiet_NaN(), median_se_s = std::numeric_limits<double>::quiet_NaN();
  /// Follow-up time: the mean headway between consecutive minor-stream passages in one major gap,
  /// the second driver queued behind the first (s), its standard deviation and count.
  double follow_up_s = std::numeric_limits<double>::quiet_NaN();
  double follow_up_sd_s = std::numeric_limits<double>::quiet_NaN();
  std::size_t follow_ups = 0;
};

namespace detail {

[[nodiscard]] inline double normal_cdf(double z) noexcept { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

/// Troutbeck's log-likelihood of (mu, log sigma): sum over the drivers of log(F(a) - F(r)).
[[nodiscard]] inline double gap_log_likelihood(const std::vector<std::array<double, 2>>& ra, double mu,
                                               double log_sigma) {
  const double sigma = std::exp(log_sigma);
  double ll = 0;
  for (const auto& [r, a] : ra) {
    const double fa = normal_cdf((std::log(a) - mu) / sigma);
    const double fr = r > 0 ? normal_cdf((std::log(r) - mu) / sigma) : 0.0;
    ll += std::log(std::max(fa - fr, 1e-300));
  }
  return ll;
}

/// Nelder-Mead on the negative log-likelihood from (mu0, log sigma0).
[[nodiscard]] inline std::array<double, 2> maximise_gap_likelihood(const std::vector<std::array<double, 2>>& ra,
                                                                   double mu0, double ls0) {
  using P = std::array<double, 2>;
  const auto f = [&](const P& p) { return -gap_log_likelihood(ra, p[0], p[1]); };
  std::array<P, 3> x{P{mu0, ls0}, P{mu0 + 0.1, ls0}, P{mu0, ls0 + 0.2}};
  std::array<double, 3> fx{f(x[0]), f(x[1]), f(x[2])};
  for (int it = 0; it < 500; ++it) {
    std::array<int, 3> o{0, 1, 2};
    std::sort(o.begin(), o.end(), [&](int a, int b) { return fx[a] < fx[b]; });
    const P best = x[o[0]], mid = x[o[1]], worst = x[o[2]];
    const double fb = fx[o[0]], fm = fx[o[1]], fw = fx[o[2]];
    if (std::abs(fw - fb) < 1e-12 && std::abs(worst[0] - best[0]) + std::abs(worst[1] - best[1]) < 1e-9) break;
    const P c{(best[0] + mid[0]) / 2, (best[1] + mid[1]) / 2};
    const auto along = [&](double t) { return P{c[0] + t * (worst[0] - c[0]), c[1] + t * (worst[1] - c[1])}; };
    P xr = along(-1);
    double fr = f(xr);
    P next = worst;
    double fnext = fw;
    if (fr < fb) {
      const P xe = along(-2);
      const double fe = f(xe);
      next = fe < fr ? xe : xr, fnext = std::min(fe, fr);
    } else if (fr < fm) {
      next = xr, fnext = fr;
    } else {
      const P xc = along(fr < fw ? -0.5 : 0.5);
      const double fc = f(xc);
      if (fc < std::min(fr, fw)) {
        next = xc, fnext = fc;
      } else {  // shrink towards the best
        for (const int k : {o[1], o[2]}) {
          x[k] = P{(x[k][0] + best[0]) / 2, (x[k][1] + best[1]) / 2};
          fx[k] = f(x[k]);
        }
        continue;
      }
    }
    x[o[2]] = next, fx[o[2]] = fnext;
  }
  return x[std::min_element(fx.begin(), fx.end()) - fx.begin()];
}

}  // namespace detail

/// Gap acceptance at `o.conflict_gate`: the major stream's passages of it, each minor-stream
/// driver's arrival (the start of its final standstill before its own passage), the gaps it rejected
/// (every interval between two major passages that ended before it passed, and the lag from its
/// arrival to the first major passage) and the one it went in; the log-normal critical gap by
/// maximum likelihood (Troutbeck 1992: maximise sum log(F(a_i) - F(r_i)), r_i the largest rejected
/// gap or 0, a_i the accepted one) over the drivers who were not queued behind another
/// minor-stream driver and accepted more than they rejected (with GapOptions::include_unrejected
/// off, only those who rejected a gap); the follow-up time from the queued ones. `stops` is find_stops of the dataset;
/// `crossings` holds the conflict gate's, found with no debounce (a vehicle crosses a small conflict zone in less than
/// the default second: the overload with the dataset finds them so).
/// @throws Error naming the option for a conflict gate or an entry gate that is not among `gates`.
[[nodiscard]] inline GapAcceptance gap_acceptance(const std::vector<Gate>& gates,
                                                  const std::vector<GateCrossing>& crossings, const JourneySet& js,
                                                  const std::vector<VehicleStop>& stops, const GapOptions& o) {
  const auto gate_index = [&](const std::string& name, const char* field) {
    for (std::size_t g = 0; g < gates.size(); ++g)
      if (gates[g].name == name) return static_cast<int>(g);
    throw make_error({"", 0, field}, "no gate of that name", name);
  };
  const int zone = gate_index(o.conflict_gate, "conflict_gate");
  std::vector<int> major, minor;
  for (const auto& n : o.major_entries) major.push_back(gate_index(n, "major_entries"));
  for (const auto& n : o.minor_entries) minor.push_back(gate_index(n, "minor_entries"));
  const bool is_zone = gates[static_cast<std::size_t>(zone)].kind == GateKind::zone;
  // each vehicle's first passage of the conflict gate
  std::map<TrackId, double> passage;
  for (const GateCrossing& c : crossings)
    if (c.gate == static_cast<std::size_t>(zone) && (!is_zone || c.direction == CrossingDirection::in))
      passage.emplace(c.vehicle, c.time_s);  // crossings are in time order per vehicle: the first wins
  std::map<TrackId, std::vector<const VehicleStop*>> stops_of;
  for (const VehicleStop& s : stops) stops_of[s.vehicle].push_back(&s);
  GapAcceptance out;
  const auto in = [](const std::vector<int>& v, int g) { return std::find(v.begin(), v.end(), g) != v.end(); };
  std::vector<GapDriver> minors;
  for (std::size_t k = 0; k < js.journeys.size(); ++k) {
    const Journey& j = js.journeys[k];
    double t = std::numeric_limits<double>::quiet_NaN();
    for (const TrackId id : j.pieces)
      if (const auto it = passage.find(id); it != passage.end() && !(it->second >= t)) t = it->second;
    if (!std::isfinite(t)) continue;
    if (in(major, j.entry_gate)) out.major_passages_s.push_back(t);
    if (!in(minor, j.entry_gate)) continue;
    GapDriver g;
    g.journey = k, g.vehicle = j.pieces.front(), g.passage_s = t;
    double arrival = std::numeric_limits<double>::quiet_NaN();
    for (const TrackId id : j.pieces)
      for (const VehicleStop* s : stops_of[id])
        if (s->start_s < t && !(s->start_s <= arrival)) arrival = s->start_s;
    if (!std::isfinite(arrival)) {
      ++out.not_stopped;
      continue;
    }
    g.arrival_s = arrival;
    minors.push_back(g);
  }
  std::sort(out.major_passages_s.begin(), out.major_passages_s.end());
  std::sort(minors.begin(), minors.end(),
            [](const GapDriver& a, const GapDriver& b) { return a.passage_s < b.passage_s; });
  const auto& T = out.major_passages_s;
  std::vector<std::array<double, 2>> ra;
  std::vector<double> follow;
  for (std::size_t i = 0; i < minors.size(); ++i) {
    GapDriver& g = minors[i];
    g.queued = i > 0 && g.arrival_s < minors[i - 1].passage_s;
    // the major passages around: first after the arrival, last before and first after its passage
    const auto first_after_arrival = std::upper_bound(T.begin(), T.end(), g.arrival_s);
    const auto after_passage = std::upper_bound(T.begin(), T.end(), g.passage_s);
    if (after_passage == T.end()) continue;      // the gap it went in is not closed: censored
    if (first_after_arrival == after_passage) {  // it went before the first major passage: the lag
      g.accepted_lag = true;
      g.accepted_s = *after_passage - g.arrival_s;
    } else {
      if (o.lags) g.rejected_s.push_back(*first_after_arrival - g.arrival_s);
      for (auto it = first_after_arrival; it + 1 < after_passage; ++it) g.rejected_s.push_back(*(it + 1) - *it);
      g.accepted_s = *after_passage - *(after_passage - 1);
    }
    if (g.queued) {
      const GapDriver& p = minors[i - 1];
      if (std::upper_bound(T.begin(), T.end(), p.passage_s) == after_passage)
        follow.push_back(g.passage_s - p.passage_s);
      continue;
    }
    const double r = g.largest_rejected_s();
    if (r <= 0 && !o.include_unrejected) continue;
    if (!(g.accepted_s > r)) {
      ++out.inconsistent;
      continue;
    }
    g.used = true;
    ra.push_back({r, g.accepted_s});
  }
  out.drivers = std::move(minors);
  out.used = ra.size();
  if (!follow.empty()) {
    double s = 0, ss = 0;
    for (const double f : follow) s += f;
    out.follow_up_s = s / static_cast<double>(follow.size());
    for (const double f : follow) ss += (f - out.follow_up_s) * (f - out.follow_up_s);
    out.follow_up_sd_s = follow.size() > 1 ? std::sqrt(ss / static_cast<double>(follow.size() - 1)) : 0.0;
    out.follow_ups = follow.size();
  }
  if (ra.size() < 3) return out;
  double m0 = 0;
  for (const auto& [r, a] : ra) m0 += std::log(r > 0 ? (r + a) / 2 : a);
  m0 /= static_cast<double>(ra.size());
  const auto p = detail::maximise_gap_likelihood(ra, m0, std::log(0.3));
  // the observed information: the Hessian of -log L in (mu, log sigma) by central differences
  const double h = 1e-4;
  const auto nll = [&](double a, double b) { return -detail::gap_log_likelihood(ra, a, b); };
  const double f0 = nll(p[0], p[1]);
  const double hmm = (nll(p[0] + h, p[1]) - 2 * f0 + nll(p[0] - h, p[1])) / (h * h);
  const double hss = (nll(p[0], p[1] + h) - 2 * f0 + nll(p[0], p[1] - h)) / (h * h);
  const double hms =
      (nll(p[0] + h, p[1] + h) - nll(p[0] + h, p[1] - h) - nll(p[0] - h, p[1] + h) + nll(p[0] - h, p[1] - h)) /
      (4 * h * h);
  const double det = hmm * hss - hms * hms;
  out.mu = p[0], out.sigma = std::exp(p[1]);
  out.median_s = std::exp(out.mu);
  out.mean_s = std::exp(out.mu + out.sigma * out.sigma / 2);
  if (det > 0) {
    const double vmm = hss / det, vss = hmm / det, vms = -hms / det;  // covariance of (mu, log sigma)
    out.median_se_s = out.median_s * std::sqrt(vmm);
    // d mean / d mu = mean, d mean / d log sigma = mean sigma^2
    const double gm = out.mean_s, gs = out.mean_s * out.sigma * out.sigma;
    out.mean_se_s = std::sqrt(std::max(0.0, gm * gm * vmm + 2 * gm * gs * vms + gs * gs * vss));
  }
  return out;
}

/// The same, with the conflict gate's passages found in `d` (find_crossings without debounce).
/// @throws Error as above, or for an invalid frame rate.
[[nodiscard]] inline GapAcceptance gap_acceptance(const DatasetTable& d, const std::vector<Gate>& gates,
                                                  const JourneySet& js, const std::vector<VehicleStop>& stops,
                                                  const GapOptions& o, double fps) {
  std::vector<GateCrossing> xs;
  for (std::size_t g = 0; g < gates.size(); ++g)
    if (gates[g].name == o.conflict_gate) {
      xs = find_crossings(d, {gates[g]}, {.fps = fps, .debounce_s = 0});
      for (GateCrossing& x : xs) x.gate = g;
    }
  return gap_acceptance(gates, xs, js, stops, o);
}

}  // namespace geotrack::measures
