// SPDX-License-Identifier: MIT
/// @file ByteTrack and BoT-SORT as Ultralytics 8.0.x runs them (paper §3.3, eq. 2;
/// the per-frame cascade of Ultralytics 8.0.x): one tracker template over a Kalman motion model
/// and a camera-motion-compensation policy. `BotSort<Gmc>` = XYWH filter + GMC, `ByteTrack` =
/// XYAH filter, no GMC.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "geotrack/core/archive.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/lapjv.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/detail/overlap.hpp"
#include "geotrack/tracking/gmc.hpp"
#include "geotrack/tracking/kalman.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

/// Options of ByteTrack and BoT-SORT; defaults are the paper's (§3.3) = Ultralytics 8.0.x.
struct TrackerOptions {
  double track_high_thresh = 0.5;         ///< first-association detections: score > this, in [0, 1]
  double track_low_thresh = 0.1;          ///< second-association detections: low < score < high, in [0, 1]
  double new_track_thresh = 0.6;          ///< a new track needs score >= this, in [0, 1]
  double match_thresh = 0.8;              ///< cost limit of the first association (1 - IoU*score), (0, 1]
  double second_match_thresh = 0.5;       ///< cost limit of the second association (1 - IoU), (0, 1]
  double unconfirmed_match_thresh = 0.7;  ///< cost limit for unconfirmed tracks (fused), (0, 1]
  double duplicate_iou_distance = 0.15;   ///< tracked/lost pairs with 1 - IoU below this are duplicates, [0, 1]
  int track_buffer = 30;                  ///< frames a lost track is kept (at 30 fps), >= 0
  double frame_rate = 30;                 ///< video rate (fps), (0, 1e6]; max_time_lost = int(rate / 30 * buffer)
  bool fuse_score = true;                 ///< first/unconfirmed costs 1 - IoU*score (8.0.x: always on)
  /// false (8.0.x): a frame without any detection skips the update entirely (no frame count, no
  /// ageing, no GMC). true (Ultralytics since mid-2025): the update runs on the empty frame.
  bool update_on_empty_frame = false;
};

/// @throws Error naming the field and value when an option is out of range.
inline void validate(const TrackerOptions& o) {
  const auto unit = [](double v, const char* name, bool open_zero) {
    if (!std::isfinite(v) || v < 0 || v > 1 || (open_zero && v == 0))
      throw make_error({"", 0, name}, open_zero ? "must be in (0, 1]" : "must be in [0, 1]", value_text(v));
  };
  unit(o.track_high_thresh, "track_high_thresh", false);
  unit(o.track_low_thresh, "track_low_thresh", false);
  unit(o.new_track_thresh, "new_track_thresh", false);
  unit(o.match_thresh, "match_thresh", true);
  unit(o.second_match_thresh, "second_match_thresh", true);
  unit(o.unconfirmed_match_thresh, "unconfirmed_match_thresh", true);
  unit(o.duplicate_iou_distance, "duplicate_iou_distance", false);
  if (o.track_low_thresh > o.track_high_thresh)
    throw make_error({"", 0, "track_low_thresh"}, "must not exceed track_high_thresh", value_text(o.track_low_thresh));
  if (o.track_buffer < 0) throw make_error({"", 0, "track_buffer"}, "must be >= 0", value_text(o.track_buffer));
  if (!std::isfinite(o.frame_rate) || o.frame_rate <= 0 || o.frame_rate > 1e6)
    throw make_error({"", 0, "frame_rate"}, "must be in (0, 1e6] frames/s", value_text(o.frame_rate));
}

/// The tracker. Not thread-safe; one instance per video. After warm-up an update does not
/// allocate unless the numbers of tracks or detections grow past what was seen.
/// @tparam TMotion the Kalman filter (`KalmanXywh` for BoT-SORT, `KalmanXyah` for ByteTrack).
/// @tparam TGmc the camera-motion compensation (`NoGmc`, `ExternalWarps`, `RegistrarGmc`,
///         `SparseOptFlowGmc`); its `Input` is what `update` takes per frame.
template <MotionModel TMotion, CameraMotion TGmc = NoGmc>
class BasicTracker {
 public:
  using Motion = TMotion;
  using Gmc = TGmc;
  using Input = typename TGmc::Input;
  using Options = TrackerOptions;

  /// @throws Error when the options are invalid.
  explicit BasicTracker(Options options = {}, TGmc gmc = TGmc{}) : opt_(options), gmc_(std::move(gmc)) {
    validate(opt_);
    max_time_lost_ = static_cast<std::int64_t>(opt_.frame_rate / 30.0 * opt_.track_buffer);
  }

  /// Processes one frame. @param dets this frame's detections (boxes in px; boxes that are not
  /// finite, have w <= 0 or h <= 0 or a corner beyond +-1e15 px, and scores that are NaN, infinite
  /// or beyond the float range, are ignored; other scores are used as given, also outside [0, 1]).
  /// @param input the GMC policy's input for this frame (image, frame index, homography), or
  /// nullptr for no compensation in this frame. @returns the rows of the tracks matched in this
  /// frame (plus new tracks on the first frame), valid until the next call.
  std::span<const TrackOutput> update(std::span<const Detection> dets, const Input* input = nullptr) {
    if (dets.empty() && !opt_.update_on_empty_frame) return clear_output();
    if (input == nullptr) return step(dets, nullptr);
    const Affine2 warp = gmc_.estimate(*input);
    return step(dets, &warp);
  }
  /// Processes one frame with an externally computed warp (previous processed frame -> this one),
  /// bypassing the GMC policy.
  std::span<const TrackOutput> update(std::span<const Detection> dets, const Affine2& warp) {
    if (dets.empty() && !opt_.update_on_empty_frame) return clear_output();
    return step(dets, &warp);
  }

  /// Carries the tracks through a frame the detector did not see (the pipeline's detect-every-N
  /// mode): the camera motion of `input` is estimated as in `update` (so the GMC policy follows
  /// every frame), every track is predicted and warped as `update` does before associating, and
  /// nothing else changes: no track is matched, lost, created or removed (the next `update` ages
  /// the lost tracks by the frames elapsed). The frame counts as processed. @returns the confirmed
  /// tracked tracks with their predicted boxes, the score and class of their last detection and
  /// `det_index` = kNoDetection, valid until the next call.
  std::span<const TrackOutput> coast(const Input* input = nullptr) {
    ++frame_id_;
    if (input == nullptr) {
      predict_pool(nullptr);
    } else {
      const Affine2 warp = gmc_.estimate(*input);
      predict_pool(&warp);
    }
    return write_output(true);
  }

  /// Forgets all tracks; IDs restart at 1; the GMC policy is reset.
  void reset() {
    slots_.clear(), free_.clear(), tracked_.clear(), lost_.clear(), removed_ids_.clear();
    removed_count_.clear(), out_.clear();
    frame_id_ = 0, next_id_ = 1;
    gmc_.reset();
  }

  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] TGmc& gmc() noexcept { return gmc_; }
  /// Frames processed so far (the reference's frame_id; skipped empty frames do not count).
  [[nodiscard]] std::int64_t frames_processed() const noexcept { return frame_id_; }
  /// Number of tracks in the tracked (incl. unconfirmed) and lost lists.
  [[nodiscard]] std::size_t num_tracked() const noexcept { return tracked_.size(); }
  [[nodiscard]] std::size_t num_lost() const noexcept { return lost_.size(); }
  /// The next ID a new track would take.
  [[nodiscard]] TrackId next_id() const noexcept { return next_id_; }

  /// Checkpoints: writes the whole tracking state (every track with its Kalman mean and
  /// covariance, the tracked, lost and free lists, the removed-ID history, the ID and frame
  /// counters, and the camera-motion policy's state when it has one) so that `load_state` on a
  /// tracker with the same options, in another process, continues exactly as this one would.
  void save_state(ArchiveWriter& a) const;
  /// Restores what save_state wrote. @throws Error when the archive is truncated or foreign, or
  /// was written by a tracker with other options; the tracker is then reset.
  void load_state(ArchiveReader& a);

 private:
  using BoxF = detail::BoxF;
  struct Track {
    typename Motion::State mean;
    typename Motion::Covariance cov;
    BoxF tlbr{};
    TrackId id = 0;
    TrackState state = TrackState::tracked;
    bool activated = false;
    std::int64_t frame_id = 0, start_frame = 0;
    float score = 0;
    ClassId cls = 0;
    std::size_t det_index = 0;
  };
  struct Cand {
    std::array<float, 4> tlwh;
    BoxF tlbr;
    float score;
    ClassId cls;
    std::size_t idx;
  };

  std::span<const TrackOutput> clear_output() {
    out_.clear();
    return out_;
  }

  static BoxF track_box(const typename Motion::State& x) noexcept {
    const Box b = Motion::box(x);
    const double x1 = b.cx - b.w / 2, y1 = b.cy - b.h / 2;
    // to_float32: a state pushed beyond the float range (absurd camera warps) gives +-inf, not UB.
    return {to_float32(x1), to_float32(y1), to_float32(x1 + b.w), to_float32(y1 + b.h)};
  }
  /// Corners within +-1e15 px and a finite score within the float range (docs/security.md).
  static bool plausible(const Detection& d) noexcept {
    constexpr double kMaxPx = 1e15, kMaxScore = std::numeric_limits<float>::max();
    const BoxXyxy q = d.box.xyxy();
    return std::abs(q.x1) <= kMaxPx && std::abs(q.y1) <= kMaxPx && std::abs(q.x2) <= kMaxPx &&
           std::abs(q.y2) <= kMaxPx && std::abs(d.score) <= kMaxScore;
  }
  static Cand make_cand(const Detection& d, std::size_t idx) noexcept {
    const BoxXyxy q = d.box.xyxy();
    const float x1 = static_cast<float>(q.x1), y1 = static_cast<float>(q.y1);
    const float x2 = static_cast<float>(q.x2), y2 = static_cast<float>(q.y2);
    Cand c{{x1, y1, x2 - x1, y2 - y1}, {}, static_cast<float>(d.score), d.class_id, idx};
    c.tlbr = {c.tlwh[0], c.tlwh[1], c.tlwh[0] + c.tlwh[2], c.tlwh[1] + c.tlwh[3]};
    return c;
  }

  /// Builds the edges (cost < limit) between tracks `tr` and candidates `cs` and solves.
  void associate(std::span<const int> tr, std::span<const Cand> cs, bool fuse, double limit);

  void update_track(int slot, const Cand& d) {
    Track& t = slots_[static_cast<std::size_t>(slot)];
    Motion::update(t.mean, t.cov, Motion::measure(d.tlwh));
    t.state = TrackState::tracked, t.activated = true, t.frame_id = frame_id_;
    t.score = d.score, t.cls = d.cls, t.det_index = d.idx;
    t.tlbr = track_box(t.mean);
  }

  void apply_warp(Track& t, const Affine2& w) const {
    Motion::apply_warp(t.mean, t.cov, w);  // each filter warps its own parametrisation
    t.tlbr = track_box(t.mean);
  }

  int new_slot() {
    if (!free_.empty()) {
      const int s = free_.back();
      free_.pop_back();
      return s;
    }
    slots_.emplace_back();
    return static_cast<int>(slots_.size() - 1);
  }
  std::vector<unsigned>& stamps() {
    stamp_.resize(slots_.size(), 0);
    return stamp_;
  }

  std::span<const TrackOutput> step(std::span<const Detection> dets, const Affine2* warp);
  /// Splits the tracked list into the pool (confirmed tracked + lost) and the unconfirmed tracks,
  /// predicts the pool and applies `warp` to both (the first part of a step).
  void predict_pool(const Affine2* warp);
  /// The output rows: the confirmed tracked tracks with finite boxes, in list order.
  std::span<const TrackOutput> write_output(bool coasted);

  void remove_duplicates();

  [[nodiscard]] unsigned removed_count(TrackId id) const noexcept {
    const auto i = static_cast<std::size_t>(id);
    return i < removed_count_.size() ? removed_count_[i] : 0U;
  }
  void push_removed(TrackId id);

  static constexpr std::size_t kRemovedHistory = 1000;

  Options opt_;
  [[no_unique_address]] TGmc gmc_;
  std::int64_t max_time_lost_ = 30;
  std::int64_t frame_id_ = 0;
  TrackId next_id_ = 1;
  std::vector<Track> slots_;
  std::vector<int> free_, tracked_, lost_, pool_, unconfirmed_, r_tracked_;
  std::vector<int> activated_, refind_, lost_new_, removed_new_, created_, old_, next_tracked_, next_lost_;
  std::vector<TrackId> removed_ids_;
  std::vector<unsigned> removed_count_, stamp_;
  unsigned stamp_value_ = 0;
  std::vector<Cand> high_, low_, rem_high_;
  std::vector<BoxF> abox_, bbox_;
  std::vector<float> bscore_;
  std::vector<Edge> edges_;
  std::vector<int> order_;
  std::vector<unsigned char> dup_a_, dup_b_;
  SparseAssigner assigner_;
  MatchResult match_;
  std::vector<TrackOutput> out_;
};

template <MotionModel TMotion, CameraMotion TGmc>
void BasicTracker<TMotion, TGmc>::associate(std::span<const int> tr, std::span<const Cand> cs, bool fuse,
                                            double limit) {
  abox_.clear(), bbox_.clear(), edges_.clear(), bscore_.clear();
  for (const int s : tr) abox_.push_back(slots_[static_cast<std::size_t>(s)].tlbr);
  for (const Cand& c : cs) bbox_.push_back(c.tlbr), bscore_.push_back(c.score);
  detail::for_each_overlap(abox_, bbox_, order_, [&](int i, int j, float iou) {
    const float dist = 1.0f - iou;
    const float cost = fuse ? 1.0f - (1.0f - dist) * bscore_[static_cast<std::size_t>(j)] : dist;
    if (static_cast<double>(cost) < limit) edges_.push_back({i, j, static_cast<double>(cost)});
  });
  assigner_.solve(static_cast<int>(tr.size()), static_cast<int>(cs.size()), edges_, limit, match_);
}

template <MotionModel TMotion, CameraMotion TGmc>
std::span<const TrackOutput> BasicTracker<TMotion, TGmc>::step(std::span<const Detection> dets, const Affine2* warp) {
  ++frame_id_;
  const float hi = static_cast<float>(opt_.track_high_thresh), lo = static_cast<float>(opt_.track_low_thresh);
  high_.clear(), low_.clear();
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    if (!d.box.is_valid() || std::isnan(d.score)) continue;
    if (!plausible(d)) continue;  // the tracker's float boxes and Kalman states stay finite
    const Cand c = make_cand(d, i);
    if (!(c.tlwh[2] > 0) || !(c.tlwh[3] > 0) || !std::isfinite(c.tlbr[2]) || !std::isfinite(c.tlbr[3])) continue;
    if (c.score > hi)
      high_.push_back(c);
    else if (c.score > lo && c.score < hi)
      low_.push_back(c);
  }
  predict_pool(warp);
  activated_.clear(), refind_.clear(), lost_new_.clear(), removed_new_.clear();
  // 1. pool vs high detections, fused cost.
  associate(pool_, high_, opt_.fuse_score, opt_.match_thresh);
  for (const auto& [it, id] : match_.matches) {
    const int s = pool_[static_cast<std::size_t>(it)];
    const bool was_tracked = slots_[static_cast<std::size_t>(s)].state == TrackState::tracked;
    update_track(s, high_[static_cast<std::size_t>(id)]);
    (was_tracked ? activated_ : refind_).push_back(s);
  }
  rem_high_.clear();
  for (const int j : match_.unmatched_cols) rem_high_.push_back(high_[static_cast<std::size_t>(j)]);
  r_tracked_.clear();
  for (const int i : match_.unmatched_rows) {
    const int s = pool_[static_cast<std::size_t>(i)];
    if (slots_[static_cast<std::size_t>(s)].state == TrackState::tracked) r_tracked_.push_back(s);
  }
  // 2. remaining tracked tracks vs low detections, plain IoU cost.
  associate(r_tracked_, low_, false, opt_.second_match_thresh);
  for (const auto& [it, id] : match_.matches) {
    const int s = r_tracked_[static_cast<std::size_t>(it)];
    const bool was_tracked = slots_[static_cast<std::size_t>(s)].state == TrackState::tracked;
    update_track(s, low_[static_cast<std::size_t>(id)]);
    (was_tracked ? activated_ : refind_).push_back(s);
  }
  for (const int i : match_.unmatched_rows) {
    Track& t = slots_[static_cast<std::size_t>(r_tracked_[static_cast<std::size_t>(i)])];
    if (t.state != TrackState::lost)
      t.state = TrackState::lost, lost_new_.push_back(r_tracked_[static_cast<std::size_t>(i)]);
  }
  // 3. unconfirmed tracks vs the remaining high detections, fused cost.
  associate(unconfirmed_, rem_high_, opt_.fuse_score, opt_.unconfirmed_match_thresh);
  for (const auto& [it, id] : match_.matches) {
    const int s = unconfirmed_[static_cast<std::size_t>(it)];
    update_track(s, rem_high_[static_cast<std::size_t>(id)]);
    activated_.push_back(s);
  }
  for (const int i : match_.unmatched_rows) {
    const int s = unconfirmed_[static_cast<std::size_t>(i)];
    slots_[static_cast<std::size_t>(s)].state = TrackState::removed;
    removed_new_.push_back(s);
  }
  // 4. new tracks.
  created_.clear();
  const auto new_thresh = static_cast<float>(opt_.new_track_thresh);
  for (const int j : match_.unmatched_cols) {
    const Cand& d = rem_high_[static_cast<std::size_t>(j)];
    if (d.score < new_thresh) continue;
    const int s = new_slot();
    Track& t = slots_[static_cast<std::size_t>(s)];
    Motion::initiate(Motion::measure(d.tlwh), t.mean, t.cov);
    t.id = next_id_++;
    t.state = TrackState::tracked, t.activated = frame_id_ == 1;
    t.frame_id = t.start_frame = frame_id_;
    t.score = d.score, t.cls = d.cls, t.det_index = d.idx;
    t.tlbr = track_box(t.mean);
    activated_.push_back(s), created_.push_back(s);
  }
  // 5. ageing of the lost list (before this frame's additions).
  for (const int s : lost_) {
    Track& t = slots_[static_cast<std::size_t>(s)];
    if (frame_id_ - t.frame_id > max_time_lost_) t.state = TrackState::removed, removed_new_.push_back(s);
  }
  // 6. list bookkeeping, in the reference's order (incl. the one-frame removal quirk).
  old_.assign(tracked_.begin(), tracked_.end());
  old_.insert(old_.end(), lost_.begin(), lost_.end());
  auto& st = stamps();
  ++stamp_value_;
  next_tracked_.clear();
  for (const int s : tracked_)
    if (slots_[static_cast<std::size_t>(s)].state == TrackState::tracked)
      next_tracked_.push_back(s), st[static_cast<std::size_t>(s)] = stamp_value_;
  for (const auto* list : {&activated_, &refind_})
    for (const int s : *list)
      if (st[static_cast<std::size_t>(s)] != stamp_value_)
        next_tracked_.push_back(s), st[static_cast<std::size_t>(s)] = stamp_value_;
  next_lost_.clear();
  for (const int s : lost_)
    if (st[static_cast<std::size_t>(s)] != stamp_value_) next_lost_.push_back(s);
  next_lost_.insert(next_lost_.end(), lost_new_.begin(), lost_new_.end());
  std::erase_if(next_lost_, [&](int s) { return removed_count(slots_[static_cast<std::size_t>(s)].id) > 0; });
  remove_duplicates();
  for (const int s : removed_new_) push_removed(slots_[static_cast<std::size_t>(s)].id);
  tracked_.swap(next_tracked_), lost_.swap(next_lost_);
  // Free the slots of tracks in no list.
  ++stamp_value_;
  for (const int s : tracked_) st[static_cast<std::size_t>(s)] = stamp_value_;
  for (const int s : lost_) st[static_cast<std::size_t>(s)] = stamp_value_;
  for (const auto* list : {&old_, &created_})
    for (const int s : *list)
      if (st[static_cast<std::size_t>(s)] != stamp_value_)
        free_.push_back(s), st[static_cast<std::size_t>(s)] = stamp_value_;
  return write_output(false);
}

template <MotionModel TMotion, CameraMotion TGmc>
void BasicTracker<TMotion, TGmc>::predict_pool(const Affine2* warp) {
  // Split the tracked list; the pool is tracked (confirmed) + lost.
  unconfirmed_.clear(), pool_.clear();
  for (const int s : tracked_) (slots_[static_cast<std::size_t>(s)].activated ? pool_ : unconfirmed_).push_back(s);
  {
    auto& st = stamps();
    ++stamp_value_;
    for (const int s : pool_) st[static_cast<std::size_t>(s)] = stamp_value_;
    for (const int s : lost_)
      if (st[static_cast<std::size_t>(s)] != stamp_value_)
        pool_.push_back(s), st[static_cast<std::size_t>(s)] = stamp_value_;
  }
  for (const int s : pool_) {
    Track& t = slots_[static_cast<std::size_t>(s)];
    if (t.state != TrackState::tracked) Motion::freeze_size(t.mean);
    Motion::predict(t.mean, t.cov);
    t.tlbr = track_box(t.mean);
  }
  if (warp != nullptr && *warp != identity_warp()) {
    for (const int s : pool_) apply_warp(slots_[static_cast<std::size_t>(s)], *warp);
    for (const int s : unconfirmed_) apply_warp(slots_[static_cast<std::size_t>(s)], *warp);
  }
}

template <MotionModel TMotion, CameraMotion TGmc>
std::span<const TrackOutput> BasicTracker<TMotion, TGmc>::write_output(bool coasted) {
  out_.clear();
  for (const int s : tracked_) {
    const Track& t = slots_[static_cast<std::size_t>(s)];
    if (!t.activated) continue;
    const Box b = Motion::box(t.mean);
    if (!b.is_finite()) continue;  // a state made non-finite by absurd camera warps is not output
    out_.push_back({t.id, b, static_cast<double>(t.score), t.cls, coasted ? kNoDetection : t.det_index});
  }
  return out_;
}

template <MotionModel TMotion, CameraMotion TGmc>
void BasicTracker<TMotion, TGmc>::remove_duplicates() {
  abox_.clear(), bbox_.clear();
  for (const int s : next_tracked_) abox_.push_back(slots_[static_cast<std::size_t>(s)].tlbr);
  for (const int s : next_lost_) bbox_.push_back(slots_[static_cast<std::size_t>(s)].tlbr);
  dup_a_.assign(next_tracked_.size(), 0), dup_b_.assign(next_lost_.size(), 0);
  const auto limit = static_cast<float>(opt_.duplicate_iou_distance);
  bool any = false;
  detail::for_each_overlap(abox_, bbox_, order_, [&](int p, int q, float iou) {
    if (!(1.0f - iou < limit)) return;
    const Track& a = slots_[static_cast<std::size_t>(next_tracked_[static_cast<std::size_t>(p)])];
    const Track& b = slots_[static_cast<std::size_t>(next_lost_[static_cast<std::size_t>(q)])];
    if (a.frame_id - a.start_frame > b.frame_id - b.start_frame)
      dup_b_[static_cast<std::size_t>(q)] = 1;
    else
      dup_a_[static_cast<std::size_t>(p)] = 1;
    any = true;
  });
  if (!any) return;
  std::size_t k = 0;
  std::erase_if(next_tracked_, [&](int) { return dup_a_[k++] != 0; });
  k = 0;
  std::erase_if(next_lost_, [&](int) { return dup_b_[k++] != 0; });
}

template <MotionModel TMotion, CameraMotion TGmc>
void BasicTracker<TMotion, TGmc>::push_removed(TrackId id) {
  const auto i = static_cast<std::size_t>(id);
  if (i >= removed_count_.size()) removed_count_.resize(static_cast<std::size_t>(next_id_) + 64, 0);
  ++removed_count_[i];
  removed_ids_.push_back(id);
  if (removed_ids_.size() > kRemovedHistory) {  // the reference keeps the last 999 of > 1000
    const std::size_t drop = removed_ids_.size() - (kRemovedHistory - 1);
    for (std::size_t j = 0; j < drop; ++j) --removed_count_[static_cast<std::size_t>(removed_ids_[j])];
    removed_ids_.erase(removed_ids_.begin(), removed_ids_.begin() + static_cast<std::ptrdiff_t>(drop));
  }
}

namespace detail {
/// The motion model's name in a checkpoint (a state of one filter is not one of the other).
template <class TMotion>
constexpr const char* motion_name() noexcept {
  if constexpr (std::is_same_v<TMotion, KalmanXywh>)
    return "KalmanXywh";
  else if constexpr (std::is_same_v<TMotion, KalmanXyah>)
    return "KalmanXyah";
  else
    return "custom";
}
}  // namespace detail

template <MotionModel TMotion, CameraMotion TGmc>
void BasicTracker<TMotion, TGmc>::save_state(ArchiveWriter& a) const {
  a.section("tracker");
  a.put<std::uint32_t>(1);  // layout version
  a.put_string(detail::motion_name<TMotion>());
  a.put(opt_.track_high_thresh), a.put(opt_.track_low_thresh), a.put(opt_.new_track_thresh), a.put(opt_.match_thresh);
  a.put(opt_.second_match_thresh), a.put(opt_.unconfirmed_match_thresh), a.put(opt_.duplicate_iou_distance);
  a.put(opt_.track_buffer), a.put(opt_.frame_rate), a.put_bool(opt_.fuse_score), a.put_bool(opt_.update_on_empty_frame);
  a.put(frame_id_), a.put(next_id_), a.put(stamp_value_);
  a.put<std::uint64_t>(slots_.size());
  for (const Track& t : slots_) {
    for (int i = 0; i < t.mean.size(); ++i) a.put(t.mean.data()[i]);
    for (int i = 0; i < t.cov.size(); ++i) a.put(t.cov.data()[i]);
    for (const float v : t.tlbr) a.put(v);
    a.put(t.id), a.put(t.state), a.put_bool(t.activated), a.put(t.frame_id), a.put(t.start_frame);
    a.put(t.score), a.put(t.cls), a.put<std::uint64_t>(t.det_index);
  }
  a.put_vector(free_), a.put_vector(tracked_), a.put_vector(lost_);
  a.put_vector(removed_ids_), a.put_vector(removed_count_);
  if constexpr (requires(const TGmc& g) { g.save_state(a); }) gmc_.save_state(a);
  a.section("tracker end");
}

template <MotionModel TMotion, CameraMotion TGmc>
void BasicTracker<TMotion, TGmc>::load_state(ArchiveReader& a) {
  reset();
  try {
    a.section("tracker");
    if (const auto v = a.get<std::uint32_t>("tracker.version"); v != 1)
      throw a.fail("tracker.version", "unknown tracker state layout", std::to_string(v));
    if (const auto m = a.get_string("tracker.motion"); m != detail::motion_name<TMotion>())
      throw a.fail("tracker.motion",
                   std::string("the checkpoint holds another tracker's state (this one uses ") +
                       detail::motion_name<TMotion>() + ")",
                   m);
    const auto same = [&](auto mine, const char* name) {
      const auto theirs = a.get<decltype(mine)>(name);
      if (!(theirs == mine))
        throw a.fail(
            name,
            "the checkpoint was written by a tracker with other options (this one has " + std::to_string(mine) + ")",
            std::to_string(theirs));
    };
    same(opt_.track_high_thresh, "track_high_thresh"), same(opt_.track_low_thresh, "track_low_thresh");
    same(opt_.new_track_thresh, "new_track_thresh"), same(opt_.match_thresh, "match_thresh");
    same(opt_.second_match_thresh, "second_match_thresh"),
        same(opt_.unconfirmed_match_thresh, "unconfirmed_match_thresh");
    same(opt_.duplicate_iou_distance, "duplicate_iou_distance"), same(opt_.track_buffer, "track_buffer");
    same(opt_.frame_rate, "frame_rate");
    if (a.get_bool("fuse_score") != opt_.fuse_score) throw a.fail("fuse_score", "differs from this tracker's option");
    if (a.get_bool("update_on_empty_frame") != opt_.update_on_empty_frame)
      throw a.fail("update_on_empty_frame", "differs from this tracker's option");
    frame_id_ = a.get<std::int64_t>("frame_id"), next_id_ = a.get<TrackId>("next_id");
    stamp_value_ = a.get<unsigned>("stamp");
    const auto n = a.get<std::uint64_t>("tracks");
    if (n > 100'000'000) throw a.fail("tracks", "implausible track count (corrupt checkpoint)", std::to_string(n));
    slots_.resize(static_cast<std::size_t>(n));
    for (Track& t : slots_) {
      for (int i = 0; i < t.mean.size(); ++i) t.mean.data()[i] = a.get<double>("track.mean");
      for (int i = 0; i < t.cov.size(); ++i) t.cov.data()[i] = a.get<double>("track.covariance");
      for (float& v : t.tlbr) v = a.get<float>("track.tlbr");
      t.id = a.get<TrackId>("track.id"), t.state = a.get<TrackState>("track.state");
      if (static_cast<unsigned>(t.state) > static_cast<unsigned>(TrackState::removed))
        throw a.fail("track.state", "not a track state (corrupt checkpoint)",
                     std::to_string(static_cast<unsigned>(t.state)));
      t.activated = a.get_bool("track.activated");
      t.frame_id = a.get<std::int64_t>("track.frame_id"), t.start_frame = a.get<std::int64_t>("track.start_frame");
      t.score = a.get<float>("track.score"), t.cls = a.get<ClassId>("track.class");
      t.det_index = static_cast<std::size_t>(a.get<std::uint64_t>("track.det_index"));
    }
    free_ = a.get_vector<int>("free"), tracked_ = a.get_vector<int>("tracked"), lost_ = a.get_vector<int>("lost");
    removed_ids_ = a.get_vector<TrackId>("removed_ids"), removed_count_ = a.get_vector<unsigned>("removed_count");
    for (const auto* list : {&free_, &tracked_, &lost_})
      for (const int s : *list)
        if (s < 0 || static_cast<std::size_t>(s) >= slots_.size())
          throw a.fail("tracker lists", "track slot out of range (corrupt checkpoint)", std::to_string(s));
    stamp_.assign(slots_.size(), 0);
    if (stamp_value_ == 0) stamp_value_ = 1;  // no stale stamp can equal the next value
    if constexpr (requires(TGmc & g) { g.load_state(a); }) gmc_.load_state(a);
    a.section("tracker end");
  } catch (...) {
    reset();
    throw;
  }
}

/// BoT-SORT (the paper's tracker): XYWH Kalman filter and camera-motion compensation `TGmc`.
template <CameraMotion TGmc = NoGmc>
using BotSort = BasicTracker<KalmanXywh, TGmc>;
/// ByteTrack: XYAH Kalman filter, no camera-motion compensation.
using ByteTrack = BasicTracker<KalmanXyah, NoGmc>;

// The standard trackers are compiled once in geotrack::instances when it is linked
// (docs/architecture.md, "Compile cost"); BoT-SORT with sparse optical flow: sparse_gmc.hpp.
#ifdef GEOTRACK_INSTANCES
extern template class BasicTracker<KalmanXywh, NoGmc>;
extern template class BasicTracker<KalmanXywh, ExternalWarps>;
extern template class BasicTracker<KalmanXywh, RegistrarGmc>;
extern template class BasicTracker<KalmanXyah, NoGmc>;
#endif

}  // namespace geotrack::tracking
