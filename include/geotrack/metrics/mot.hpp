// SPDX-License-Identifier: MIT
/// @file Multi-object tracking metrics: CLEAR-MOT (MOTA, MOTP, FP, FN, ID switches,
/// fragmentations, MT/PT/ML) and Identity (IDF1, IDP, IDR) as py-motmetrics computes them, and
/// HOTA (DetA, AssA, LocA) as TrackEval computes it. Boxes are compared by IoU; ground truth and tracker output are
/// MOTChallenge tables.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <span>
#include <unordered_map>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/lapjv.hpp"
#include "geotrack/io/mot.hpp"

namespace geotrack::metrics {

/// Options of the MOT evaluation.
struct MotEvalOptions {
  double iou_threshold = 0.5;  ///< CLEAR-MOT / Identity match if IoU >= this, in (0, 1]
};

/// CLEAR-MOT counts and scores (py-motmetrics semantics).
struct ClearMot {
  std::int64_t num_frames = 0, num_objects = 0, num_predictions = 0, num_matches = 0;
  std::int64_t false_positives = 0, misses = 0, id_switches = 0, fragmentations = 0;
  std::int64_t num_unique_objects = 0, mostly_tracked = 0, partially_tracked = 0, mostly_lost = 0;
  double sum_distance = 0;  ///< sum of 1 - IoU over matches (for MOTP)
  double mota = 0, motp = 0, recall = 0, precision = 0;
  void finalize() noexcept;
};

/// Identity scores (Ristani et al. 2016, the global ID assignment of py-motmetrics).
struct IdentityScores {
  double idtp = 0, idfp = 0, idfn = 0;
  std::int64_t num_objects = 0, num_predictions = 0;
  double idf1 = 0, idp = 0, idr = 0;
  void finalize() noexcept;
};

/// HOTA over alpha = 0.05, 0.10, ..., 0.95 (TrackEval semantics); the headline values are the
/// means over alpha of the per-alpha values.
struct Hota {
  static constexpr int kAlphas = 19;
  std::array<double, kAlphas> tp{}, fn{}, fp{};  ///< detection counts per alpha
  std::array<double, kAlphas> ass_a{}, ass_re{}, ass_pr{}, loc_a{};
  std::array<double, kAlphas> hota_a{}, det_a_a{}, det_re_a{}, det_pr_a{};
  double hota = 0, det_a = 0, ass_a_mean = 0, loc_a_mean = 0, det_re = 0, det_pr = 0, ass_re_mean = 0, ass_pr_mean = 0;
  void finalize() noexcept;
  [[nodiscard]] static constexpr double alpha(int a) noexcept { return 0.05 * (a + 1); }
};

/// All metrics of one sequence (or a combination of sequences).
struct [[nodiscard]] MotEvaluation {
  ClearMot clear;
  IdentityScores identity;
  Hota hota;
};

namespace detail {

/// IoU of two top-left boxes in float64 (x2 = x + w), 0 for an empty union.
[[nodiscard]] inline double iou_tlwh(double ax, double ay, double aw, double ah, double bx, double by, double bw,
                                     double bh) noexcept {
  const double iw = std::max(std::min(ax + aw, bx + bw) - std::max(ax, bx), 0.0);
  const double ih = std::max(std::min(ay + ah, by + bh) - std::max(ay, by), 0.0);
  const double inter = iw * ih, uni = aw * ah + bw * bh - inter;
  return uni > 0 ? inter / uni : 0.0;
}

/// TrackEval's box IoU: zero for boxes of non-positive area or a non-positive union.
[[nodiscard]] inline double iou_trackeval(const io::MotTable& g, std::size_t i, const io::MotTable& t,
                                          std::size_t j) noexcept {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double gx2 = g.x[i] + g.w[i], gy2 = g.y[i] + g.h[i], tx2 = t.x[j] + t.w[j], ty2 = t.y[j] + t.h[j];
  const double a1 = (gx2 - g.x[i]) * (gy2 - g.y[i]), a2 = (tx2 - t.x[j]) * (ty2 - t.y[j]);
  double inter = std::max(std::min(gx2, tx2) - std::max(g.x[i], t.x[j]), 0.0) *
                 std::max(std::min(gy2, ty2) - std::max(g.y[i], t.y[j]), 0.0);
  double uni = a1 + a2 - inter;
  if (a1 <= eps || a2 <= eps || uni <= eps) inter = 0;
  if (uni <= eps) uni = 1;
  return inter / uni;
}

/// Linear assignment where NaN marks a forbidden pair (py-motmetrics `add_expensive_edges`):
/// forbidden pairs cost 2 r c + 1 so that the most valid pairs are chosen, then dropped.
inline std::vector<std::pair<int, int>> assign_with_nan(std::vector<double> cost, int rows, int cols) {
  std::vector<std::pair<int, int>> out;
  if (rows == 0 || cols == 0) return out;
  double cmax = 0;
  bool any = false;
  for (const double c : cost)
    if (std::isfinite(c)) cmax = std::max(cmax, std::abs(c)), any = true;
  if (!any) return out;
  const double large = 2.0 * std::min(rows, cols) * (cmax + 1) + 1;
  std::vector<unsigned char> valid(cost.size());
  for (std::size_t k = 0; k < cost.size(); ++k) {
    valid[k] = std::isfinite(cost[k]);
    if (!valid[k]) cost[k] = large;
  }
  const tracking::Assignment a = tracking::solve_rectangular(cost, rows, cols);
  for (int i = 0; i < rows; ++i) {
    const int j = a.row_to_col[static_cast<std::size_t>(i)];
    if (j >= 0 && valid[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)])
      out.emplace_back(i, j);
  }
  return out;
}

struct FrameRows {
  std::vector<std::size_t> gt, trk;
};

}  // namespace detail

inline void ClearMot::finalize() noexcept {
  mota = num_objects > 0
             ? 1.0 - static_cast<double>(misses + id_switches + false_positives) / static_cast<double>(num_objects)
             : 0.0;
  motp = num_matches > 0 ? sum_distance / static_cast<double>(num_matches) : 0.0;
  recall = num_objects > 0 ? static_cast<double>(num_matches) / static_cast<double>(num_objects) : 0.0;
  precision = num_matches + false_positives > 0
                  ? static_cast<double>(num_matches) / static_cast<double>(num_matches + false_positives)
                  : 0.0;
}

inline void IdentityScores::finalize() noexcept {
  idp = idtp + idfp > 0 ? idtp / (idtp + idfp) : 0.0;
  idr = idtp + idfn > 0 ? idtp / (idtp + idfn) : 0.0;
  idf1 = num_objects + num_predictions > 0 ? 2 * idtp / static_cast<double>(num_objects + num_predictions) : 0.0;
}

inline void Hota::finalize() noexcept {
  double s_h = 0, s_da = 0, s_aa = 0, s_la = 0, s_dr = 0, s_dp = 0, s_ar = 0, s_ap = 0;
  for (int a = 0; a < kAlphas; ++a) {
    const auto A = static_cast<std::size_t>(a);
    det_re_a[A] = tp[A] / std::max(1.0, tp[A] + fn[A]);
    det_pr_a[A] = tp[A] / std::max(1.0, tp[A] + fp[A]);
    det_a_a[A] = tp[A] / std::max(1.0, tp[A] + fn[A] + fp[A]);
    hota_a[A] = std::sqrt(det_a_a[A] * ass_a[A]);
    s_h += hota_a[A], s_da += det_a_a[A], s_aa += ass_a[A], s_la += loc_a[A];
    s_dr += det_re_a[A], s_dp += det_pr_a[A], s_ar += ass_re[A], s_ap += ass_pr[A];
  }
  hota = s_h / kAlphas, det_a = s_da / kAlphas, ass_a_mean = s_aa / kAlphas, loc_a_mean = s_la / kAlphas;
  det_re = s_dr / kAlphas, det_pr = s_dp / kAlphas, ass_re_mean = s_ar / kAlphas, ass_pr_mean = s_ap / kAlphas;
}

namespace detail {

/// One sequence's rows by frame and its dense ids (0..G-1 for ground truth, 0..T-1 for the tracker,
/// in id order).
struct MotSequence {
  std::map<FrameIndex, FrameRows> frames;
  std::map<TrackId, int> gid, tid;
  std::size_t G = 0, T = 0;
};

/// Groups the rows by frame, numbers the ids densely and checks that no id repeats in a frame.
/// @throws Error when an id repeats within a frame.
inline MotSequence index_sequence(const io::MotTable& gt, const io::MotTable& trk) {
  MotSequence q;
  for (std::size_t i = 0; i < gt.size(); ++i) q.frames[gt.frame[i]].gt.push_back(i);
  for (std::size_t j = 0; j < trk.size(); ++j) q.frames[trk.frame[j]].trk.push_back(j);
  // Dense ids.
  for (const TrackId g : gt.id) q.gid.emplace(g, 0);
  for (const TrackId t : trk.id) q.tid.emplace(t, 0);
  int n = 0;
  for (auto& [k, v] : q.gid) v = n++;
  n = 0;
  for (auto& [k, v] : q.tid) v = n++;
  q.G = q.gid.size(), q.T = q.tid.size();
  for (const auto& [k, f] : q.frames) {
    std::vector<TrackId> seen;
    for (const std::size_t i : f.gt) seen.push_back(gt.id[i]);
    std::sort(seen.begin(), seen.end());
    if (std::adjacent_find(seen.begin(), seen.end()) != seen.end())
      throw make_error({"", 0, "id"}, "ground-truth id repeated within frame " + value_text(k + 1));
    seen.clear();
    for (const std::size_t j : f.trk) seen.push_back(trk.id[j]);
    std::sort(seen.begin(), seen.end());
    if (std::adjacent_find(seen.begin(), seen.end()) != seen.end())
      throw make_error({"", 0, "id"}, "tracker id repeated within frame " + value_text(k + 1));
  }
  return q;
}

/// What the Identity measures need from the CLEAR-MOT pass: frames per ground-truth id and per
/// tracker id, and per (gt, tracker) pair the frames where they are within the IoU threshold.
struct IdPairCounts {
  std::vector<std::int64_t> present;    ///< per gt id: frames present
  std::vector<std::int64_t> hyp_count;  ///< per tracker id: frames present
  std::vector<double> pair_count;       ///< G x T: frames within the threshold
};

/// One frame's IoU distances (gt rows x tracker rows; NaN beyond the threshold, 1 - IoU else),
/// counting the frame for every (gt, tracker) pair within it.
inline std::vector<double> frame_distances(const io::MotTable& gt, const io::MotTable& trk, const MotSequence& q,
                                           const FrameRows& f, double max_dist, IdPairCounts& ids) {
  const std::size_t no = f.gt.size(), nh = f.trk.size();
  std::vector<double> dist(no * nh);
  for (std::size_t a = 0; a < no; ++a)
    for (std::size_t b = 0; b < nh; ++b) {
      const std::size_t i = f.gt[a], j = f.trk[b];
      const double d = 1.0 - iou_tlwh(gt.x[i], gt.y[i], gt.w[i], gt.h[i], trk.x[j], trk.y[j], trk.w[j], trk.h[j]);
      dist[a * nh + b] = d <= max_dist ? d : std::numeric_limits<double>::quiet_NaN();
      if (d <= max_dist)
        ids.pair_count[static_cast<std::size_t>(q.gid.at(gt.id[i])) * q.T +
                       static_cast<std::size_t>(q.tid.at(trk.id[j]))] += 1;
    }
  return dist;
}

/// One frame's matches as MOTAccumulator makes them: the previous correspondences that are still
/// valid kept, the rest assigned by the minimum-cost assignment (an id switch when a gt id changes
/// its tracker id). `og`, `ht`: the rows' dense ids; `last_match`: per gt id its last tracker id.
/// @return per gt row the matched tracker row (-1: missed); `h_taken` marks the matched tracker rows.
inline std::vector<int> match_frame(const std::vector<double>& dist, const std::vector<int>& og,
                                    const std::vector<int>& ht, std::vector<int>& last_match, std::vector<int>& h_taken,
                                    ClearMot& cm) {
  const std::size_t no = og.size(), nh = ht.size();
  std::vector<int> o_match(no, -1);
  h_taken.assign(nh, 0);
  // 1. Keep previous correspondences that are still valid.
  for (std::size_t a = 0; a < no; ++a) {
    const int prev = last_match[static_cast<std::size_t>(og[a])];
    if (prev < 0) continue;
    for (std::size_t b = 0; b < nh; ++b)
      if (!h_taken[b] && ht[b] == prev && std::isfinite(dist[a * nh + b])) {
        o_match[a] = static_cast<int>(b), h_taken[b] = 1;
        ++cm.num_matches, cm.sum_distance += dist[a * nh + b];
        break;
      }
  }
  // 2. Assign the rest.
  std::vector<std::size_t> ra, cb;
  for (std::size_t a = 0; a < no; ++a)
    if (o_match[a] < 0) ra.push_back(a);
  for (std::size_t b = 0; b < nh; ++b)
    if (!h_taken[b]) cb.push_back(b);
  std::vector<double> sub(ra.size() * cb.size());
  for (std::size_t r = 0; r < ra.size(); ++r)
    for (std::size_t c = 0; c < cb.size(); ++c) sub[r * cb.size() + c] = dist[ra[r] * nh + cb[c]];
  for (const auto& [r, c] : assign_with_nan(sub, static_cast<int>(ra.size()), static_cast<int>(cb.size()))) {
    const std::size_t a = ra[static_cast<std::size_t>(r)], b = cb[static_cast<std::size_t>(c)];
    const int o = og[a], h = ht[b];
    if (last_match[static_cast<std::size_t>(o)] >= 0 && last_match[static_cast<std::size_t>(o)] != h) ++cm.id_switches;
    last_match[static_cast<std::size_t>(o)] = h;
    o_match[a] = static_cast<int>(b), h_taken[b] = 1;
    ++cm.num_matches, cm.sum_distance += dist[a * nh + b];
  }
  return o_match;
}

/// Mostly tracked (>= 80 % of its frames), partially tracked (>= 20 %) or mostly lost, and the
/// fragmentations (a tracked run interrupted, between its first and last tracked frame), per gt id
/// from its frames present, frames tracked and per-appearance status (1 tracked, 0 missed).
inline void track_coverage(const std::vector<std::int64_t>& present, const std::vector<std::int64_t>& tracked,
                           const std::vector<std::vector<char>>& status, ClearMot& cm) {
  for (std::size_t o = 0; o < present.size(); ++o) {
    const double ratio = present[o] > 0 ? static_cast<double>(tracked[o]) / static_cast<double>(present[o]) : 0.0;
    if (ratio >= 0.8)
      ++cm.mostly_tracked;
    else if (ratio >= 0.2)
      ++cm.partially_tracked;
    else
      ++cm.mostly_lost;
    const auto& s = status[o];
    const auto first = std::find(s.begin(), s.end(), 1);
    if (first == s.end()) continue;
    const auto last = std::find(s.rbegin(), s.rend(), 1).base();
    for (auto it = first + 1; it < last; ++it)
      if (*it == 0 && *(it - 1) == 1) ++cm.fragmentations;
  }
}

/// CLEAR-MOT as py-motmetrics' MOTAccumulator computes it (previous correspondences kept while
/// valid, the rest assigned), finalized into `cm`; returns the pair counts of the ID measures.
inline IdPairCounts clear_mot(const io::MotTable& gt, const io::MotTable& trk, const MotSequence& q,
                              double iou_threshold, ClearMot& cm) {
  const std::size_t G = q.G, T = q.T;
  const double max_dist = 1.0 - iou_threshold;
  std::vector<int> last_match(G, -1);  // o -> h of the last match (self.m)
  std::vector<std::int64_t> tracked(G, 0);
  IdPairCounts ids{std::vector<std::int64_t>(G, 0), std::vector<std::int64_t>(T, 0), std::vector<double>(G * T, 0.0)};
  std::vector<std::vector<char>> status(G);  // per o, per appearance: 1 tracked, 0 missed
  std::vector<int> h_taken;
  for (const auto& [k, f] : q.frames) {
    ++cm.num_frames;
    const std::size_t no = f.gt.size(), nh = f.trk.size();
    cm.num_objects += static_cast<std::int64_t>(no), cm.num_predictions += static_cast<std::int64_t>(nh);
    const std::vector<double> dist = frame_distances(gt, trk, q, f, max_dist, ids);
    std::vector<int> og(no), ht(nh);
    for (std::size_t a = 0; a < no; ++a) og[a] = q.gid.at(gt.id[f.gt[a]]);
    for (std::size_t b = 0; b < nh; ++b) ht[b] = q.tid.at(trk.id[f.trk[b]]);
    for (const int h : ht) ++ids.hyp_count[static_cast<std::size_t>(h)];
    const std::vector<int> o_match = match_frame(dist, og, ht, last_match, h_taken, cm);
    for (std::size_t a = 0; a < no; ++a) {
      const auto o = static_cast<std::size_t>(og[a]);
      ++ids.present[o];
      status[o].push_back(o_match[a] >= 0 ? 1 : 0);
      if (o_match[a] >= 0)
        ++tracked[o];
      else
        ++cm.misses;
    }
    for (std::size_t b = 0; b < nh; ++b)
      if (!h_taken[b]) ++cm.false_positives;
  }
  cm.num_unique_objects = static_cast<std::int64_t>(G);
  track_coverage(ids.present, tracked, status, cm);
  cm.finalize();
  return ids;
}

/// Identity: the global min-cost assignment of (G + T) x (G + T) with FP/FN costs (py-motmetrics).
inline IdentityScores identity_scores(const IdPairCounts& ids, std::size_t G, std::size_t T, const ClearMot& cm) {
  IdentityScores id;
  id.num_objects = cm.num_objects, id.num_predictions = cm.num_predictions;
  const std::vector<std::int64_t>& present = ids.present;
  const std::vector<std::int64_t>& hyp_count = ids.hyp_count;
  const std::vector<double>& pair_count = ids.pair_count;
  const std::size_t N = G + T;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> fp(N * N, 0.0), fn(N * N, 0.0);
  for (std::size_t r = G; r < N; ++r)
    for (std::size_t c = 0; c < T; ++c) fp[r * N + c] = nan;
  for (std::size_t r = 0; r < G; ++r)
    for (std::size_t c = T; c < N; ++c) fn[r * N + c] = nan;
  for (std::size_t r = 0; r < G; ++r) {
    for (std::size_t c = 0; c < T; ++c) fn[r * N + c] = static_cast<double>(present[r]);
    fn[r * N + T + r] = static_cast<double>(present[r]);
  }
  for (std::size_t c = 0; c < T; ++c) {
    for (std::size_t r = 0; r < G; ++r) fp[r * N + c] = static_cast<double>(hyp_count[c]);
    fp[(c + G) * N + c] = static_cast<double>(hyp_count[c]);
  }
  for (std::size_t r = 0; r < G; ++r)
    for (std::size_t c = 0; c < T; ++c) fp[r * N + c] -= pair_count[r * T + c], fn[r * N + c] -= pair_count[r * T + c];
  std::vector<double> cost(N * N);
  for (std::size_t k = 0; k < N * N; ++k) cost[k] = fp[k] + fn[k];
  double idfn = 0, idfp = 0;
  for (const auto& [r, c] : assign_with_nan(cost, static_cast<int>(N), static_cast<int>(N))) {
    idfp += fp[static_cast<std::size_t>(r) * N + static_cast<std::size_t>(c)];
    idfn += fn[static_cast<std::size_t>(r) * N + static_cast<std::size_t>(c)];
  }
  id.idfp = idfp, id.idfn = idfn, id.idtp = static_cast<double>(cm.num_objects) - idfn;
  id.finalize();
  return id;
}

/// HOTA's similarities and global alignment (TrackEval): per frame the gt x tracker IoU, per
/// id its frame count, per (gt, tracker) pair the global alignment score.
struct HotaAlignment {
  std::vector<std::vector<double>> sims;  ///< per frame, gt x trk IoU
  std::vector<double> gt_count, trk_count;
  std::vector<double> global;  ///< G x T
};

inline HotaAlignment hota_alignment(const io::MotTable& gt, const io::MotTable& trk, const MotSequence& q) {
  const std::size_t G = q.G, T = q.T;
  HotaAlignment h{{}, std::vector<double>(G, 0.0), std::vector<double>(T, 0.0), std::vector<double>(G * T, 0.0)};
  std::vector<double> potential(G * T, 0.0);
  h.sims.reserve(q.frames.size());
  for (const auto& [k, f] : q.frames) {
    const std::size_t ng = f.gt.size(), nt = f.trk.size();
    std::vector<double> s(ng * nt);
    for (std::size_t a = 0; a < ng; ++a)
      for (std::size_t b = 0; b < nt; ++b) s[a * nt + b] = iou_trackeval(gt, f.gt[a], trk, f.trk[b]);
    std::vector<double> rs(ng, 0.0), cs(nt, 0.0);
    for (std::size_t a = 0; a < ng; ++a)
      for (std::size_t b = 0; b < nt; ++b) rs[a] += s[a * nt + b], cs[b] += s[a * nt + b];
    for (std::size_t a = 0; a < ng; ++a)
      for (std::size_t b = 0; b < nt; ++b) {
        const double den = rs[a] + cs[b] - s[a * nt + b];
        const double v = den > std::numeric_limits<double>::epsilon() ? s[a * nt + b] / den : 0.0;
        potential[static_cast<std::size_t>(q.gid.at(gt.id[f.gt[a]])) * T +
                  static_cast<std::size_t>(q.tid.at(trk.id[f.trk[b]]))] += v;
      }
    for (const std::size_t i : f.gt) h.gt_count[static_cast<std::size_t>(q.gid.at(gt.id[i]))] += 1;
    for (const std::size_t j : f.trk) h.trk_count[static_cast<std::size_t>(q.tid.at(trk.id[j]))] += 1;
    h.sims.push_back(std::move(s));
  }
  for (std::size_t g = 0; g < G; ++g)
    for (std::size_t t = 0; t < T; ++t) {
      const double p = potential[g * T + t];
      h.global[g * T + t] = p / (h.gt_count[g] + h.trk_count[t] - p);
    }
  return h;
}

/// HOTA (TrackEval): per frame the assignment maximising global alignment x IoU, counted per
/// alpha; then association, localisation and the means over alpha.
inline Hota hota(const io::MotTable& gt, const io::MotTable& trk, const MotSequence& q) {
  const std::size_t T = q.T;
  const HotaAlignment al = hota_alignment(gt, trk, q);
  const std::vector<double>&gt_count = al.gt_count, &trk_count = al.trk_count, &global = al.global;
  Hota ho;
  // Per (gt, tracker) pair ever matched: match counts per alpha (sparse: G x T x 19 can be large).
  std::unordered_map<std::uint64_t, std::array<double, Hota::kAlphas>> match_count;
  std::size_t fi = 0;
  tracking::SparseAssigner assigner;
  tracking::MatchResult mr;
  std::vector<tracking::Edge> edges;
  std::vector<int> asg;
  for (const auto& [k, f] : q.frames) {
    const std::vector<double>& s = al.sims[fi++];
    const std::size_t ng = f.gt.size(), nt = f.trk.size();
    if (ng == 0 || nt == 0) {
      for (int a = 0; a < Hota::kAlphas; ++a)
        ho.fn[static_cast<std::size_t>(a)] += static_cast<double>(ng),
            ho.fp[static_cast<std::size_t>(a)] += static_cast<double>(nt);
      continue;
    }
    // Maximise sum(global * IoU): only pairs of positive IoU have a positive score, so the
    // rectangular assignment equals the thresholded one with limit 0 on those pairs (zero-score
    // pairs never pass alpha >= 0.05), solved per connected component.
    edges.clear();
    for (std::size_t a = 0; a < ng; ++a)
      for (std::size_t b = 0; b < nt; ++b) {
        const double sc = global[static_cast<std::size_t>(q.gid.at(gt.id[f.gt[a]])) * T +
                                 static_cast<std::size_t>(q.tid.at(trk.id[f.trk[b]]))] *
                          s[a * nt + b];
        if (sc > 0) edges.push_back({static_cast<int>(a), static_cast<int>(b), -sc});
      }
    assigner.solve(static_cast<int>(ng), static_cast<int>(nt), edges, 0.0, mr);
    asg.assign(ng, -1);
    for (const auto& [r, c] : mr.matches) asg[static_cast<std::size_t>(r)] = c;
    for (int a = 0; a < Hota::kAlphas; ++a) {
      const auto A = static_cast<std::size_t>(a);
      double m = 0;
      for (std::size_t r = 0; r < ng; ++r) {
        const int c = asg[r];
        if (c < 0) continue;
        const double sim = s[r * nt + static_cast<std::size_t>(c)];
        if (!(sim >= Hota::alpha(a) - std::numeric_limits<double>::epsilon())) continue;
        m += 1, ho.loc_a[A] += sim;
        const std::uint64_t key = static_cast<std::uint64_t>(q.gid.at(gt.id[f.gt[r]])) * T +
                                  static_cast<std::uint64_t>(q.tid.at(trk.id[f.trk[static_cast<std::size_t>(c)]]));
        match_count.try_emplace(key).first->second[A] += 1;
      }
      ho.tp[A] += m, ho.fn[A] += static_cast<double>(ng) - m, ho.fp[A] += static_cast<double>(nt) - m;
    }
  }
  for (int a = 0; a < Hota::kAlphas; ++a) {
    const auto A = static_cast<std::size_t>(a);
    double sa = 0, sr = 0, sp = 0;
    for (const auto& [key, counts] : match_count) {
      const std::size_t g = static_cast<std::size_t>(key / T), t = static_cast<std::size_t>(key % T);
      const double m = counts[A];
      if (m == 0) continue;
      sa += m * m / std::max(1.0, gt_count[g] + trk_count[t] - m);
      sr += m * m / std::max(1.0, gt_count[g]);
      sp += m * m / std::max(1.0, trk_count[t]);
    }
    ho.ass_a[A] = sa / std::max(1.0, ho.tp[A]);
    ho.ass_re[A] = sr / std::max(1.0, ho.tp[A]);
    ho.ass_pr[A] = sp / std::max(1.0, ho.tp[A]);
    ho.loc_a[A] = std::max(1e-10, ho.loc_a[A]) / std::max(1e-10, ho.tp[A]);
  }
  ho.finalize();
  return ho;
}

}  // namespace detail

/// Evaluates one sequence. Frames are those present in either table; rows of one frame with the
/// same id are an error in the input (IDs must be unique per frame).
/// @throws Error when an id repeats within a frame or the options are invalid.
inline MotEvaluation evaluate_mot(const io::MotTable& gt, const io::MotTable& trk, const MotEvalOptions& opt = {}) {
  if (!(opt.iou_threshold > 0 && opt.iou_threshold <= 1))
    throw make_error({"", 0, "iou_threshold"}, "must be in (0, 1]", value_text(opt.iou_threshold));
  MotEvaluation ev;
  const detail::MotSequence q = detail::index_sequence(gt, trk);
  // CLEAR-MOT (py-motmetrics MOTAccumulator) and the pair counts of the ID measures.
  const detail::IdPairCounts ids = detail::clear_mot(gt, trk, q, opt.iou_threshold, ev.clear);
  ev.identity = detail::identity_scores(ids, q.G, q.T, ev.clear);
  ev.hota = detail::hota(gt, trk, q);
  return ev;
}

/// Combines per-sequence evaluations as py-motmetrics (sums of counts) and TrackEval (HOTA:
/// summed detection counts, association and localisation weighted by true positives) do.
[[nodiscard]] inline MotEvaluation combine(std::span<const MotEvaluation> parts) {
  MotEvaluation out;
  ClearMot& c = out.clear;
  IdentityScores& i = out.identity;
  Hota& h = out.hota;
  std::array<double, Hota::kAlphas> wa{}, wr{}, wp{}, wl{};
  for (const MotEvaluation& e : parts) {
    const ClearMot& p = e.clear;
    c.num_frames += p.num_frames, c.num_objects += p.num_objects, c.num_predictions += p.num_predictions;
    c.num_matches += p.num_matches, c.false_positives += p.false_positives, c.misses += p.misses;
    c.id_switches += p.id_switches, c.fragmentations += p.fragmentations, c.num_unique_objects += p.num_unique_objects;
    c.mostly_tracked += p.mostly_tracked, c.partially_tracked += p.partially_tracked, c.mostly_lost += p.mostly_lost;
    c.sum_distance += p.sum_distance;
    i.idtp += e.identity.idtp, i.idfp += e.identity.idfp, i.idfn += e.identity.idfn;
    i.num_objects += e.identity.num_objects, i.num_predictions += e.identity.num_predictions;
    for (std::size_t a = 0; a < static_cast<std::size_t>(Hota::kAlphas); ++a) {
      h.tp[a] += e.hota.tp[a], h.fn[a] += e.hota.fn[a], h.fp[a] += e.hota.fp[a];
      wa[a] += e.hota.ass_a[a] * e.hota.tp[a], wr[a] += e.hota.ass_re[a] * e.hota.tp[a];
      wp[a] += e.hota.ass_pr[a] * e.hota.tp[a], wl[a] += e.hota.loc_a[a] * e.hota.tp[a];
    }
  }
  for (std::size_t a = 0; a < static_cast<std::size_t>(Hota::kAlphas); ++a) {
    h.ass_a[a] = wa[a] / std::max(1.0, h.tp[a]), h.ass_re[a] = wr[a] / std::max(1.0, h.tp[a]);
    h.ass_pr[a] = wp[a] / std::max(1.0, h.tp[a]);
    h.loc_a[a] = std::max(1e-10, wl[a]) / std::max(1e-10, h.tp[a]);
  }
  c.finalize(), i.finalize(), h.finalize();
  return out;
}

}  // namespace geotrack::metrics
