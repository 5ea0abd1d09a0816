// SPDX-License-Identifier: MIT
/// @file TrackTrack (Shim et al., "Focusing on Tracks for Online Multi-Object Tracking", CVPR
/// 2025): track-perspective-based association - a multi-cue cost (height-modulated IoU,
/// appearance when given, confidence, corner angle) over high, low and NMS-suppressed detections
/// with penalties, solved by iterative mutual-best assignment under a gate that tightens each
/// round - and track-aware initialisation (a new track must not overlap the existing tracks or
/// the other new ones). Parameters: geo-trax 1.1's `tracktrack` keys; the details the paper
/// leaves open are documented in docs/tracking.md, "TrackTrack".
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/detail/appearance_updates.hpp"
#include "geotrack/tracking/detail/state_archive.hpp"
#include "geotrack/tracking/embedding.hpp"
#include "geotrack/tracking/gmc.hpp"
#include "geotrack/tracking/kalman.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

/// Options of TrackTrack; defaults are geo-trax 1.1's `tracktrack` block (+ the choices below).
struct TrackTrackOptions {
  double track_high_thresh = 0.6;  ///< high detections: score >= this, [0, 1]
  double track_low_thresh = 0.25;  ///< low detections: low <= score < high (penalty p), [0, 1]
  double new_track_thresh = 0.7;   ///< track-aware initialisation needs score >= this, [0, 1]
  int track_buffer = 30;           ///< frames a lost track is kept (at 30 fps), >= 0
  double frame_rate = 30;          ///< fps > 0
  double match_thresh = 0.7;       ///< initial cost gate of the iterative assignment, (0, 2]
  double lost_match_thr = 0.0;     ///< relaxed gate of a second pass for still-lost tracks; 0 = no second pass
  double iou_weight = 0.5;         ///< weight of 1 - HMIoU, >= 0
  double reid_weight = 0.5;        ///< weight of the cosine distance (1 - HMIoU without embeddings), >= 0
  double conf_weight = 0.1;        ///< weight of |predicted track confidence - detection score|, >= 0
  double angle_weight = 0.05;      ///< weight of the corner-angle distance, >= 0
  double penalty_p = 0.2;          ///< added cost of a low-score detection, >= 0
  double penalty_q = 0.4;          ///< added cost of an NMS-suppressed detection, >= 0
  double reduce_step = 0.05;       ///< gate reduction per assignment round, > 0
  double tai_thr = 0.55;           ///< track-aware initialisation: max IoU with tracks and other new tracks, (0, 1]
  int min_track_len = 3;           ///< matches before a track is confirmed (reported), >= 1
  double nms_iou = 0.55;   ///< detections overlapping a higher-scored one above this IoU count as suppressed, (0, 1]
  int angle_delta = 3;     ///< observations back for the corner velocity, >= 1
  double alpha_emb = 0.9;  ///< EMA factor of a track's embedding, [0, 1]
};

/// @throws Error naming the field and value when an option is out of range.
inline void validate(const TrackTrackOptions& o) {
  const auto in = [](double v, double lo, double hi, const char* name) {
    if (!std::isfinite(v) || v < lo || v > hi)
      throw make_error({"", 0, name}, "must be in [" + value_text(lo) + ", " + value_text(hi) + "]", value_text(v));
  };
  in(o.track_high_thresh, 0, 1, "track_high_thresh");
  in(o.track_low_thresh, 0, 1, "track_low_thresh");
  in(o.new_track_thresh, 0, 1, "new_track_thresh");
  in(o.match_thresh, 1e-9, 2, "match_thresh");
  in(o.lost_match_thr, 0, 2, "lost_match_thr");
  in(o.iou_weight, 0, 10, "iou_weight");
  in(o.reid_weight, 0, 10, "reid_weight");
  in(o.conf_weight, 0, 10, "conf_weight");
  in(o.angle_weight, 0, 10, "angle_weight");
  in(o.penalty_p, 0, 10, "penalty_p");
  in(o.penalty_q, 0, 10, "penalty_q");
  in(o.reduce_step, 1e-9, 1, "reduce_step");
  in(o.tai_thr, 1e-9, 1, "tai_thr");
  in(o.nms_iou, 1e-9, 1, "nms_iou");
  in(o.alpha_emb, 0, 1, "alpha_emb");
  if (o.track_low_thresh > o.track_high_thresh)
    throw make_error({"", 0, "track_low_thresh"}, "must not exceed track_high_thresh", value_text(o.track_low_thresh));
  if (o.track_buffer < 0) throw make_error({"", 0, "track_buffer"}, "must be >= 0", value_text(o.track_buffer));
  if (!std::isfinite(o.frame_rate) || o.frame_rate <= 0)
    throw make_error({"", 0, "frame_rate"}, "must be > 0", value_text(o.frame_rate));
  if (o.min_track_len < 1) throw make_error({"", 0, "min_track_len"}, "must be >= 1", value_text(o.min_track_len));
  if (o.angle_delta < 1) throw make_error({"", 0, "angle_delta"}, "must be >= 1", value_text(o.angle_delta));
}

namespace detail {
/// Height-modulated IoU (Hybrid-SORT, used by TrackTrack): IoU x (overlap of the vertical
/// extents / their union).
[[nodiscard]] inline double hm_iou(const Box& a, const Box& b) noexcept {
  const double i = iou(a, b);
  if (!(i > 0)) return 0.0;
  const double y1 = std::max(a.cy - a.h / 2, b.cy - b.h / 2), y2 = std::min(a.cy + a.h / 2, b.cy + b.h / 2);
  const double Y1 = std::min(a.cy - a.h / 2, b.cy - b.h / 2), Y2 = std::max(a.cy + a.h / 2, b.cy + b.h / 2);
  return Y2 > Y1 ? i * std::max(0.0, y2 - y1) / (Y2 - Y1) : 0.0;
}
}  // namespace detail

/// TrackTrack over the XYWH Kalman filter with camera-motion compensation `TGmc` and appearance
/// from `TEmbedder`. Not thread-safe; one instance per video; every frame is processed.
template <CameraMotion TGmc = NoGmc, Embedder TEmbedder = NoEmbedder>
class TrackTrack : public detail::AppearanceUpdates<TrackTrack<TGmc, TEmbedder>, TGmc, TEmbedder>,
                   public detail::CheckpointedState<TrackTrack<TGmc, TEmbedder>> {
 public:
  using Gmc = TGmc;
  using Input = typename TGmc::Input;
  using EmbedderType = TEmbedder;
  using EmbedderInput = typename TEmbedder::Input;
  using Options = TrackTrackOptions;
  using Motion = KalmanXywh;

  /// @throws Error when the options are invalid.
  explicit TrackTrack(Options options = {}, TGmc gmc = TGmc{}, TEmbedder embedder = TEmbedder{})
      : opt_(options), gmc_(std::move(gmc)), embedder_(std::move(embedder)) {
    validate(opt_);
    max_time_lost_ = static_cast<std::int64_t>(opt_.frame_rate / 30.0 * opt_.track_buffer);
  }

  // update(dets, input*), update(dets, input*, embedder input*), update(dets, warp),
  // update(dets, warp, embeddings), coast(input*): detail::AppearanceUpdates. On a coasted frame
  // (one the detector did not see) every track is predicted and warped as in `update` and nothing
  // is associated: no track is matched, lost, created or removed; lost tracks age by the frames
  // elapsed at the next `update`. The rows are the confirmed tracks matched on the last detected
  // frame, with their predicted boxes and det_index = kNoDetection.

  void reset() {
    tracks_.clear(), out_.clear();
    frame_id_ = 0, next_id_ = 1;
    gmc_.reset();
  }
  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] const TEmbedder& embedder() const noexcept { return embedder_; }
  [[nodiscard]] std::int64_t frames_processed() const noexcept { return frame_id_; }
  [[nodiscard]] std::size_t num_tracks() const noexcept { return tracks_.size(); }

  /// Detection categories of the association (high, low score, suppressed by NMS).
  enum class Kind : unsigned char { high, low, suppressed };
  /// The association cost of a track box against a detection, as `step` computes it (tests).
  [[nodiscard]] double pair_cost(const Box& track_box, const Box& det, double det_score, Kind kind) const {
    Track t;
    t.mean << track_box.cx, track_box.cy, track_box.w, track_box.h, 0, 0, 0, 0;
    t.score = t.prev_score = det_score;
    return cost(t, Cand{det, det_score, 0, 0, kind}, nullptr);
  }

 private:
  struct Track {
    Motion::State mean;
    Motion::Covariance cov;
    std::vector<Box> obs;  ///< last observations (<= angle_delta + 1), newest last
    TrackId id = 0;
    TrackState state = TrackState::tracked;
    bool confirmed = false;
    int hits = 0;
    std::int64_t frame_id = 0;
    double score = 0, prev_score = 0;
    ClassId cls = 0;
    std::size_t det_index = 0;
    std::vector<float> emb;
  };
  struct Cand {
    Box box;
    double score;
    ClassId cls;
    std::size_t idx;
    Kind kind;
  };

  friend class detail::AppearanceUpdates<TrackTrack, TGmc, TEmbedder>;
  friend class detail::CheckpointedState<TrackTrack>;
  static constexpr std::string_view kStateName = "tracktrack";
  static constexpr std::uint32_t kStateVersion = 1;
  /// Every option and every member that survives a frame (checkpoints: detail::CheckpointedState).
  template <class V, class Self>
  static void visit_state(V& v, Self& self) {
    const Options& o = self.opt_;
    v.option(o.track_high_thresh, "track_high_thresh"), v.option(o.track_low_thresh, "track_low_thresh");
    v.option(o.new_track_thresh, "new_track_thresh"), v.option(o.track_buffer, "track_buffer"),
        v.option(o.frame_rate, "frame_rate");
    v.option(o.match_thresh, "match_thresh"), v.option(o.lost_match_thr, "lost_match_thr"),
        v.option(o.iou_weight, "iou_weight");
    v.option(o.reid_weight, "reid_weight"), v.option(o.conf_weight, "conf_weight"),
        v.option(o.angle_weight, "angle_weight");
    v.option(o.penalty_p, "penalty_p"), v.option(o.penalty_q, "penalty_q"), v.option(o.reduce_step, "reduce_step");
    v.option(o.tai_thr, "tai_thr"), v.option(o.min_track_len, "min_track_len"), v.option(o.nms_iou, "nms_iou");
    v.option(o.angle_delta, "angle_delta"), v.option(o.alpha_emb, "alpha_emb");
    v(self.frame_id_, "frame_id"), v(self.next_id_, "next_id");
    v.items(self.tracks_, "tracks", [&v](auto& t) {
      v(t.mean, "track.mean"), v(t.cov, "track.covariance");
      v.items(t.obs, "track.observations", [&v](auto& b) {
        v(b.cx, "track.obs.cx"), v(b.cy, "track.obs.cy"), v(b.w, "track.obs.w"), v(b.h, "track.obs.h");
      });
      v(t.id, "track.id"), v(t.state, "track.state"), v(t.confirmed, "track.confirmed"), v(t.hits, "track.hits");
      v(t.frame_id, "track.frame_id"), v(t.score, "track.score"), v(t.prev_score, "track.prev_score"),
          v(t.cls, "track.class");
      v(t.det_index, "track.det_index"), v(t.emb, "track.embedding");
    });
  }

  /// Linear prediction of the track's confidence from its last two scores, in [0, 1].
  [[nodiscard]] static double predicted_conf(const Track& t) noexcept {
    return std::clamp(2 * t.score - t.prev_score, 0.0, 1.0);
  }
  /// Mean over the 4 corners of the angle (/ pi) between the track's corner motion over the last
  /// `angle_delta` observations and the motion from its last observation to the detection; 0
  /// when the track has not moved by 1 px.
  [[nodiscard]] double angle_distance(const Track& t, const Box& det) const noexcept {
    if (t.obs.size() < 2) return 0.0;
    const auto a = corners(t.obs.front()), b = corners(t.obs.back()), d = corners(det);
    double sum = 0;
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      const double vx = b[k][0] - a[k][0], vy = b[k][1] - a[k][1], ux = d[k][0] - b[k][0], uy = d[k][1] - b[k][1];
      const double nv = std::hypot(vx, vy), nu = std::hypot(ux, uy);
      if (nv < 1.0 || nu < 1e-9) continue;
      sum += std::acos(std::clamp((vx * ux + vy * uy) / (nv * nu), -1.0, 1.0)) / std::numbers::pi, ++n;
    }
    return n > 0 ? sum / n : 0.0;
  }
  [[nodiscard]] double cost(const Track& t, const Cand& c, const Embeddings* emb) const {
    const double d_iou = 1.0 - detail::hm_iou(Motion::box(t.mean), c.box);
    double d_reid = d_iou;
    if (emb != nullptr && !emb->empty() && !t.emb.empty()) d_reid = 1.0 - cosine_similarity(t.emb, emb->row(c.idx));
    double v = opt_.iou_weight * d_iou + opt_.reid_weight * d_reid +
               opt_.conf_weight * std::abs(predicted_conf(t) - c.score) + opt_.angle_weight * angle_distance(t, c.box);
    if (c.kind == Kind::low) v += opt_.penalty_p;
    if (c.kind == Kind::suppressed) v += opt_.penalty_q;
    return v;
  }
  /// Iterative mutual-best assignment of `rows` (track indices) to `cols` (candidate indices)
  /// over the cost entries; each round matches every unmatched pair that is the best of its
  /// row and of its column with cost < gate, then lowers the gate by reduce_step.
  void iterate(std::span<const int> rows, std::span<const int> cols, double gate, const Embeddings* emb);
  void update_track(Track& t, const Cand& c, const Embeddings* emb);
  std::span<const TrackOutput> step(std::span<const Detection> dets, const Affine2* warp, const Embeddings* emb);
  std::span<const TrackOutput> coast_step(const Affine2* warp);
  /// Predicts every track (lost ones at a frozen size), then compensates camera motion (the
  /// observations kept for the angle cost too).
  void predict_tracks(const Affine2* warp);

  Options opt_;
  [[no_unique_address]] TGmc gmc_;
  [[no_unique_address]] TEmbedder embedder_;
  Embeddings emb_;
  std::int64_t max_time_lost_ = 30, frame_id_ = 0;
  TrackId next_id_ = 1;
  std::vector<Track> tracks_;
  std::vector<Cand> cands_;
  std::vector<int> trk_match_, det_match_, rows_, cols_, order_;
  std::vector<double> cost_;
  std::vector<TrackOutput> out_;
};

template <CameraMotion TGmc, Embedder TEmbedder>
void TrackTrack<TGmc, TEmbedder>::iterate(std::span<const int> rows, std::span<const int> cols, double gate,
                                          const Embeddings* emb) {
  const std::size_t R = rows.size(), C = cols.size();
  if (R == 0 || C == 0) return;
  constexpr double kInf = 1e300;
  cost_.assign(R * C, kInf);
  for (std::size_t a = 0; a < R; ++a) {
    const Track& t = tracks_[static_cast<std::size_t>(rows[a])];
    const Box tb = Motion::box(t.mean);
    for (std::size_t b = 0; b < C; ++b) {
      const Cand& c = cands_[static_cast<std::size_t>(cols[b])];
      if (!(iou(tb, c.box) > 0)) continue;  // no overlap: never associated
      cost_[a * C + b] = cost(t, c, emb);
    }
  }
  std::vector<unsigned char> row_done(R, 0), col_done(C, 0);
  std::vector<std::size_t> col_best(C), row_best(R);
  for (; gate > 0; gate -= opt_.reduce_step) {
    // The best open row of every open column and the best open column of every open row, both
    // as the round starts (a column matched earlier in the round still counts as a row's best,
    // so the matches of a round do not depend on the order of the tracks).
    for (std::size_t b = 0; b < C; ++b) {
      col_best[b] = R;
      if (col_done[b] != 0) continue;
      for (std::size_t a = 0; a < R; ++a)
        if (row_done[a] == 0 && cost_[a * C + b] < kInf &&
            (col_best[b] == R || cost_[a * C + b] < cost_[col_best[b] * C + b]))
          col_best[b] = a;
    }
    for (std::size_t a = 0; a < R; ++a) {
      row_best[a] = C;
      if (row_done[a] != 0) continue;
      for (std::size_t b = 0; b < C; ++b)
        if (col_done[b] == 0 && cost_[a * C + b] < kInf &&
            (row_best[a] == C || cost_[a * C + b] < cost_[a * C + row_best[a]]))
          row_best[a] = b;
    }
    bool any = false;
    for (std::size_t a = 0; a < R; ++a) {
      if (row_done[a] != 0) continue;
      const std::size_t best = row_best[a];
      if (best == C || col_best[best] != a || !(cost_[a * C + best] < gate)) continue;
      row_done[a] = col_done[best] = 1, any = true;
      trk_match_[static_cast<std::size_t>(rows[a])] = cols[best],
      det_match_[static_cast<std::size_t>(cols[best])] = rows[a];
    }
    if (!any) break;
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
void TrackTrack<TGmc, TEmbedder>::update_track(Track& t, const Cand& c, const Embeddings* emb) {
  Motion::update(
      t.mean, t.cov,
      Motion::measure({static_cast<float>(c.box.cx - c.box.w / 2), static_cast<float>(c.box.cy - c.box.h / 2),
                       static_cast<float>(c.box.w), static_cast<float>(c.box.h)}));
  t.obs.push_back(c.box);
  if (t.obs.size() > static_cast<std::size_t>(opt_.angle_delta) + 1) t.obs.erase(t.obs.begin());
  t.prev_score = t.score, t.score = c.score, t.cls = c.cls, t.det_index = c.idx;
  t.state = TrackState::tracked, t.frame_id = frame_id_;
  if (++t.hits >= opt_.min_track_len) t.confirmed = true;
  if (emb != nullptr && !emb->empty()) {
    const auto e = emb->row(c.idx);
    if (t.emb.size() != e.size())
      t.emb.assign(e.begin(), e.end());
    else
      for (std::size_t k = 0; k < e.size(); ++k)
        t.emb[k] = static_cast<float>(opt_.alpha_emb * t.emb[k] + (1 - opt_.alpha_emb) * e[k]);
    normalize(t.emb);
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
void TrackTrack<TGmc, TEmbedder>::predict_tracks(const Affine2* warp) {
  for (Track& t : tracks_) {
    if (t.state != TrackState::tracked) Motion::freeze_size(t.mean);
    Motion::predict(t.mean, t.cov);
    if (warp != nullptr && *warp != identity_warp()) {
      Motion::apply_warp(t.mean, t.cov, *warp);
      for (Box& b : t.obs) {
        const double x = (*warp)(0, 0) * b.cx + (*warp)(0, 1) * b.cy + (*warp)(0, 2);
        const double y = (*warp)(1, 0) * b.cx + (*warp)(1, 1) * b.cy + (*warp)(1, 2);
        const double s = std::sqrt(std::abs(warp->template leftCols<2>().determinant()));
        b = {x, y, b.w * s, b.h * s};
      }
    }
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
std::span<const TrackOutput> TrackTrack<TGmc, TEmbedder>::coast_step(const Affine2* warp) {
  ++frame_id_;
  predict_tracks(warp);
  out_.clear();
  for (const Track& t : tracks_)
    if (t.confirmed && t.state == TrackState::tracked)
      out_.push_back({t.id, Motion::box(t.mean), t.score, t.cls, kNoDetection});
  return out_;
}

template <CameraMotion TGmc, Embedder TEmbedder>
std::span<const TrackOutput> TrackTrack<TGmc, TEmbedder>::step(std::span<const Detection> dets, const Affine2* warp,
                                                               const Embeddings* emb) {
  if (emb != nullptr && !emb->empty() && emb->rows() != dets.size())
    throw make_error({"", 0, "embeddings"}, "one embedding per detection expected: " + std::to_string(emb->rows()) +
                                                " for " + std::to_string(dets.size()) + " detections");
  ++frame_id_;
  // Candidates: score >= low; those overlapping a higher-scored candidate above nms_iou are
  // "suppressed" (kept, with penalty q), the other high ones high, the rest low (penalty p).
  cands_.clear();
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    if (!d.box.is_valid() || !std::isfinite(d.score) || d.score < opt_.track_low_thresh) continue;
    cands_.push_back({d.box, d.score, d.class_id, i, d.score >= opt_.track_high_thresh ? Kind::high : Kind::low});
  }
  order_.resize(cands_.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
    return cands_[static_cast<std::size_t>(a)].score > cands_[static_cast<std::size_t>(b)].score;
  });
  for (std::size_t a = 0; a < order_.size(); ++a)
    for (std::size_t b = 0; b < a; ++b) {
      Cand& c = cands_[static_cast<std::size_t>(order_[a])];
      const Cand& p = cands_[static_cast<std::size_t>(order_[b])];
      if (p.kind != Kind::suppressed && iou(p.box, c.box) > opt_.nms_iou) {
        c.kind = Kind::suppressed;
        break;
      }
    }
  predict_tracks(warp);
  trk_match_.assign(tracks_.size(), -1), det_match_.assign(cands_.size(), -1);
  // Track-perspective association: every track (tracked and lost) vs every candidate.
  rows_.resize(tracks_.size()), cols_.resize(cands_.size());
  std::iota(rows_.begin(), rows_.end(), 0), std::iota(cols_.begin(), cols_.end(), 0);
  iterate(rows_, cols_, opt_.match_thresh, emb);
  if (opt_.lost_match_thr > 0) {  // second pass with a relaxed gate for tracks still lost
    rows_.clear(), cols_.clear();
    for (std::size_t i = 0; i < tracks_.size(); ++i)
      if (trk_match_[i] < 0 && tracks_[i].state == TrackState::lost) rows_.push_back(static_cast<int>(i));
    for (std::size_t j = 0; j < cands_.size(); ++j)
      if (det_match_[j] < 0) cols_.push_back(static_cast<int>(j));
    iterate(rows_, cols_, opt_.lost_match_thr, emb);
  }
  std::vector<unsigned char> hit(tracks_.size(), 0), remove(tracks_.size(), 0);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    if (trk_match_[i] >= 0) {
      update_track(t, cands_[static_cast<std::size_t>(trk_match_[i])], emb), hit[i] = 1;
    } else if (!t.confirmed) {
      remove[i] = 1;  // a tentative track missed: dropped
    } else {
      t.state = TrackState::lost;
      if (frame_id_ - t.frame_id > max_time_lost_) remove[i] = 1;
    }
  }
  // Track-aware initialisation: unmatched confident detections, by score, that overlap neither
  // a live track nor an earlier new track by more than tai_thr.
  std::vector<Box> taken;
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (remove[i] == 0 && tracks_[i].state == TrackState::tracked) taken.push_back(Motion::box(tracks_[i].mean));
  for (const int j : order_) {
    const Cand& c = cands_[static_cast<std::size_t>(j)];
    if (det_match_[static_cast<std::size_t>(j)] >= 0 || c.score < opt_.new_track_thresh) continue;
    if (std::any_of(taken.begin(), taken.end(), [&](const Box& b) { return iou(b, c.box) > opt_.tai_thr; })) continue;
    taken.push_back(c.box);
    Track t;
    Motion::initiate(
        Motion::measure({static_cast<float>(c.box.cx - c.box.w / 2), static_cast<float>(c.box.cy - c.box.h / 2),
                         static_cast<float>(c.box.w), static_cast<float>(c.box.h)}),
        t.mean, t.cov);
    t.id = next_id_++, t.frame_id = frame_id_, t.hits = 1, t.confirmed = frame_id_ == 1 || opt_.min_track_len <= 1;
    t.score = t.prev_score = c.score, t.cls = c.cls, t.det_index = c.idx;
    t.obs.push_back(c.box);
    if (emb != nullptr && !emb->empty()) {
      const auto e = emb->row(c.idx);
      t.emb.assign(e.begin(), e.end());
      normalize(t.emb);
    }
    tracks_.push_back(std::move(t));
    hit.push_back(1), remove.push_back(0);
  }
  out_.clear();
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    if (remove[i] == 0 && hit[i] != 0 && t.confirmed)
      out_.push_back({t.id, Motion::box(t.mean), t.score, t.cls, t.det_index});
  }
  std::size_t k = 0;
  std::erase_if(tracks_, [&](const Track&) { return remove[k++] != 0; });
  return out_;
}

#ifdef GEOTRACK_INSTANCES
extern template class TrackTrack<NoGmc, NoEmbedder>;
extern template class TrackTrack<ExternalWarps, NoEmbedder>;
extern template class TrackTrack<RegistrarGmc, NoEmbedder>;
extern template class TrackTrack<NoGmc, EmbeddingTable>;
extern template class TrackTrack<RegistrarGmc, EmbeddingTable>;
#endif

}  // namespace geotrack::tracking
