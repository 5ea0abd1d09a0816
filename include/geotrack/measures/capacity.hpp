// SPDX-License-Identifier: MIT
/// @file Capacity and volume-to-capacity ratio per signalised approach (HCM): c = sum over the
/// approach's lanes of s_lane * g / C, X = v / c, with the lanes' saturation flows measured from the
/// discharges (signals.hpp) or given, the cycle measured from the green starts or given, and the
/// effective green given: the trajectories show when the queue starts to move, not when the signal
/// turns red (docs/measures.md, "Capacity").
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/signals.hpp"

namespace geotrack::measures {

/// The known signal timing of one approach (from the controller's timing sheet).
struct ApproachTiming {
  std::string approach;  ///< the name of its entry gate
  /// Effective green per cycle (s; HCM: displayed green + yellow + all-red - lost time), > 0.
  double effective_green_s = std::numeric_limits<double>::quiet_NaN();
  /// Cycle length (s), >= effective_green_s; NaN (default): measured from the approach's green starts.
  double cycle_s = std::numeric_limits<double>::quiet_NaN();
};

/// Reads `NAME=GREEN` or `NAME=GREEN/CYCLE` (seconds), the form of `geotrack measures
/// --signal-timing`. @throws Error naming `where` and the text.
[[nodiscard]] inline ApproachTiming parse_approach_timing(std::string_view text,
                                                          const SourceLocation& where = {"", 0, "--signal-timing"}) {
  const auto eq = text.rfind('=');
  if (eq == std::string_view::npos || eq == 0)
    throw make_error(where, "expected NAME=GREEN or NAME=GREEN/CYCLE (s)", std::string(text));
  ApproachTiming t;
  t.approach = std::string(text.substr(0, eq));
  const std::string_view rest = text.substr(eq + 1);
  const auto slash = rest.find('/');
  t.effective_green_s = parse_double(rest.substr(0, slash), where);
  if (slash != std::string_view::npos) t.cycle_s = parse_double(rest.substr(slash + 1), where);
  return t;
}

struct CapacityOptions {
  /// Timings of the approaches; an approach without one has no capacity (the cycle is still measured).
  std::vector<ApproachTiming> timings;
  /// Saturation flow of every lane (veh/h/lane), > 0; NaN (default): measured per lane, a lane
  /// without saturated headways taking the mean of its approach's measured lanes.
  double saturation_flow_vph = std::numeric_limits<double>::quiet_NaN();
};

/// @throws Error naming the field (the approach for a timing) and the value.
inline void validate(const CapacityOptions& o, const std::vector<Gate>& gates) {
  if (!std::isnan(o.saturation_flow_vph) && !(o.saturation_flow_vph > 0 && std::isfinite(o.saturation_flow_vph)))
    throw make_error({"", 0, "saturation_flow_vph"}, "must be > 0 veh/h/lane (or NaN: measured)",
                     value_text(o.saturation_flow_vph));
  for (const ApproachTiming& t : o.timings) {
    const SourceLocation at{"", 0, "timing " + t.approach};
    if (std::none_of(gates.begin(), gates.end(), [&](const Gate& g) { return g.name == t.approach; }))
      throw make_error(at, "no gate has this name", t.approach);
    if (!(t.effective_green_s > 0 && std::isfinite(t.effective_green_s)))
      throw make_error(at, "the effective green must be > 0 s", value_text(t.effective_green_s));
    if (!std::isnan(t.cycle_s) && !(t.cycle_s >= t.effective_green_s && std::isfinite(t.cycle_s)))
      throw make_error(at, "the cycle must be >= the effective green", value_text(t.cycle_s));
  }
}

/// One approach's capacity over the recording.
struct ApproachCapacity {
  int gate = -1;            ///< the entry gate
  std::size_t entries = 0;  ///< journeys that entered through it (complete and entry-only)
  double volume_vph = 0;    ///< entries * 3600 / the recording's duration
  std::size_t lanes = 0;    ///< lanes with a queue at some green (signals.hpp)
  double saturation_flow_vph = std::numeric_limits<double>::quiet_NaN();  ///< sum over its lanes (veh/h)
  bool saturation_given = false;
  std::size_t cycles = 0;  ///< intervals between green starts used for the measured cycle
  double cycle_s = std::numeric_limits<double>::quiet_NaN();
  bool cycle_given = false;
  double effective_green_s = std::numeric_limits<double>::quiet_NaN();  ///< given; NaN without a timing
  double capacity_vph = std::numeric_limits<double>::quiet_NaN();       ///< saturation flow * g / C
  double v_c = std::numeric_limits<double>::quiet_NaN();                ///< volume / capacity
};

/// The cycle of a fixed-time signal from one approach's green starts (s, any order): the median
/// interval m between successive starts, then the mean of every interval divided by its whole
/// number of cycles (a cycle without a queue doubles an interval) among those within 20 % of m.
/// NaN with fewer than two starts. `used` receives the intervals kept.
[[nodiscard]] inline double cycle_from_greens(std::vector<double> starts, std::size_t* used = nullptr) {
  std::sort(starts.begin(), starts.end());
  std::vector<double> d;
  for (std::size_t k = 1; k < starts.size(); ++k) d.push_back(starts[k] - starts[k - 1]);
  if (used) *used = 0;
  if (d.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double m = percentile_linear(d, 50);
  double sum = 0;
  std::size_t n = 0;
  for (double x : d) {
    const double k = std::max(1.0, std::round(x / m)), c = x / k;
    if (std::abs(c - m) <= 0.2 * m) sum += c, ++n;
  }
  if (used) *used = n;
  return n ? sum / static_cast<double>(n) : m;
}

/// Capacity and v/c of every approach that has greens (signal_timings), in gate order: the volume
/// over `recording_s`, the saturation flow over its lanes, the cycle (measured unless given), the
/// capacity where a timing gives the effective green.
/// @throws Error for invalid options (CapacityOptions), recording_s <= 0.
[[nodiscard]] inline std::vector<ApproachCapacity> approach_capacities(const std::vector<Gate>& gates,
                                                                       const JourneySet& js, const SignalTimings& st,
                                                                       double recording_s,
                                                                       const CapacityOptions& o = {}) {
  validate(o, gates);
  if (!(recording_s > 0) || !std::isfinite(recording_s))
    throw make_error({"", 0, "recording_s"}, "must be > 0", value_text(recording_s));
  std::vector<ApproachCapacity> out;
  for (std::size_t gi = 0; gi < gates.size(); ++gi) {
    const int g = static_cast<int>(gi);
    std::vector<double> starts;
    for (const GreenStart& x : st.greens)
      if (x.gate == g && std::isfinite(x.start_s)) starts.push_back(x.start_s);
    if (starts.empty()) continue;
    ApproachCapacity a;
    a.gate = g;
    for (const Journey& j : js.journeys) a.entries += j.entry_gate == g;
    a.volume_vph = static_cast<double>(a.entries) * 3600 / recording_s;
    double measured = 0;
    std::size_t with = 0;
    for (const LaneSaturation& l : st.lanes)
      if (l.gate == g) {
        ++a.lanes;
        if (std::isfinite(l.saturation_flow_vph)) measured += l.saturation_flow_vph, ++with;
      }
    a.saturation_given = !std::isnan(o.saturation_flow_vph);
    if (a.saturation_given)
      a.saturation_flow_vph = o.saturation_flow_vph * static_cast<double>(a.lanes);
    else if (with > 0)
      a.saturation_flow_vph = measured / static_cast<double>(with) * static_cast<double>(a.lanes);
    a.cycle_s = cycle_from_greens(starts, &a.cycles);
    const auto t = std::find_if(o.timings.begin(), o.timings.end(),
                                [&](const ApproachTiming& x) { return x.approach == gates[gi].name; });
    if (t != o.timings.end()) {
      if (!std::isnan(t->cycle_s)) a.cycle_s = t->cycle_s, a.cycle_given = true;
      a.effective_green_s = t->effective_green_s;
      if (std::isfinite(a.cycle_s) && a.effective_green_s > a.cycle_s)
        throw make_error(
            {"", 0, "timing " + t->approach},
            "the effective green is longer than the measured cycle (" + value_text(a.cycle_s) + " s): give the cycle",
            value_text(a.effective_green_s));
      a.capacity_vph = a.saturation_flow_vph * a.effective_green_s / a.cycle_s;
      a.v_c = a.capacity_vph > 0 ? a.volume_vph / a.capacity_vph : std::numeric_limits<double>::quiet_NaN();
    }
    out.push_back(a);
  }
  return out;
}

}  // namespace geotrack::measures
