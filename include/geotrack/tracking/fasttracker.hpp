// SPDX-License-Identifier: MIT
/// @file FastTracker (Hashempoor and Hwang, "FastTracker: Real-Time and Accurate Visual
/// Tracking", arXiv 2508.14370, 2025): ByteTrack's two-stage association plus occlusion-aware
/// re-identification without appearance - a track that goes unmatched while another track covers
/// it is declared occluded, its Kalman state is rolled back to before the occlusion, its motion
/// dampened and its box enlarged, and it stays active (and, once lost, re-findable for a longer
/// window); new tracks are suppressed where they overlap an active one. The paper's road-structure
/// refinement (lane priors) is not implemented. Parameters: geo-trax 1.1's `fasttrack` keys;
/// the choices the paper leaves open are listed in docs/tracking.md, "FastTracker".
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <string>
#include <span>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/lapjv.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/detail/overlap.hpp"
#include "geotrack/tracking/detail/state_archive.hpp"
#include "geotrack/tracking/gmc.hpp"
#include "geotrack/tracking/kalman.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

/// Options of FastTracker; defaults are geo-trax 1.1's `fasttrack` block.
struct FastTrackerOptions {
  double track_high_thresh = 0.25;        ///< first association: score > this, [0, 1]
  double track_low_thresh = 0.1;          ///< second association: low < score <= high, [0, 1]
  double new_track_thresh = 0.25;         ///< a new track needs score >= this, [0, 1]
  int track_buffer = 30;                  ///< frames a lost track is kept (at 30 fps), >= 0
  double frame_rate = 30;                 ///< fps > 0; max_time_lost = int(rate / 30 * buffer)
  double match_thresh = 0.8;              ///< cost limit of the first association (1 - IoU [* score]), (0, 1]
  double second_match_thresh = 0.5;       ///< cost limit of the low-score association (1 - IoU), (0, 1]
  double unconfirmed_match_thresh = 0.7;  ///< cost limit for unconfirmed tracks, (0, 1]
  bool fuse_score = true;                 ///< first/unconfirmed costs 1 - IoU * score
  int reset_velocity_offset_occ = 5;  ///< at occlusion onset the velocity is restored from this many updates back, >= 0
  int reset_pos_offset_occ = 3;       ///< ... and the position from this many updates back (extrapolated to now), >= 0
  double enlarge_bbox_occ = 1.1;      ///< one-shot height scale at occlusion onset, >= 1
  double dampen_motion_occ = 0.5;     ///< velocity factor per frame while occluded, [0, 1]
  int active_occ_to_lost_thresh = 10;    ///< occluded frames before the track is lost, >= 1
  double occ_cover_thresh = 0.7;         ///< fraction of a track's area covered by a matched track = occluded, (0, 1]
  int occ_reappear_window = 40;          ///< frames a lost track that was occluded stays re-findable, >= 1
  double init_iou_suppress = 0.7;        ///< no new track at IoU >= this with an active track, (0, 1]; 1 = off
  double duplicate_iou_distance = 0.15;  ///< tracked/lost pairs closer than this (1 - IoU) are duplicates, [0, 1]
};

/// @throws Error naming the field and value when an option is out of range.
inline void validate(const FastTrackerOptions& o) {
  const auto in = [](double v, double lo, double hi, bool open_lo, const char* name) {
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo))
      throw make_error(
          {"", 0, name},
          std::string("must be in ") + (open_lo ? "(" : "[") + value_text(lo) + ", " + value_text(hi) + "]",
          value_text(v));
  };
  in(o.track_high_thresh, 0, 1, false, "track_high_thresh");
  in(o.track_low_thresh, 0, 1, false, "track_low_thresh");
  in(o.new_track_thresh, 0, 1, false, "new_track_thresh");
  in(o.match_thresh, 0, 1, true, "match_thresh");
  in(o.second_match_thresh, 0, 1, true, "second_match_thresh");
  in(o.unconfirmed_match_thresh, 0, 1, true, "unconfirmed_match_thresh");
  in(o.dampen_motion_occ, 0, 1, false, "dampen_motion_occ");
  in(o.occ_cover_thresh, 0, 1, true, "occ_cover_thresh");
  in(o.init_iou_suppress, 0, 1, true, "init_iou_suppress");
  in(o.duplicate_iou_distance, 0, 1, false, "duplicate_iou_distance");
  if (o.track_low_thresh > o.track_high_thresh)
    throw make_error({"", 0, "track_low_thresh"}, "must not exceed track_high_thresh", value_text(o.track_low_thresh));
  if (o.track_buffer < 0) throw make_error({"", 0, "track_buffer"}, "must be >= 0", value_text(o.track_buffer));
  if (!std::isfinite(o.frame_rate) || o.frame_rate <= 0)
    throw make_error({"", 0, "frame_rate"}, "must be > 0", value_text(o.frame_rate));
  if (o.reset_velocity_offset_occ < 0)
    throw make_error({"", 0, "reset_velocity_offset_occ"}, "must be >= 0", value_text(o.reset_velocity_offset_occ));
  if (o.reset_pos_offset_occ < 0)
    throw make_error({"", 0, "reset_pos_offset_occ"}, "must be >= 0", value_text(o.reset_pos_offset_occ));
  if (!std::isfinite(o.enlarge_bbox_occ) || o.enlarge_bbox_occ < 1)
    throw make_error({"", 0, "enlarge_bbox_occ"}, "must be >= 1", value_text(o.enlarge_bbox_occ));
  if (o.active_occ_to_lost_thresh < 1)
    throw make_error({"", 0, "active_occ_to_lost_thresh"}, "must be >= 1", value_text(o.active_occ_to_lost_thresh));
  if (o.occ_reappear_window < 1)
    throw make_error({"", 0, "occ_reappear_window"}, "must be >= 1", value_text(o.occ_reappear_window));
}

/// FastTracker over ByteTrack's XYAH Kalman filter with camera-motion compensation `TGmc`. Not
/// thread-safe; one instance per video. Every frame is processed (also without detections).
template <CameraMotion TGmc = NoGmc>
class FastTracker : public detail::CheckpointedState<FastTracker<TGmc>> {
 public:
  using Gmc = TGmc;
  using Input = typename TGmc::Input;
  using Options = FastTrackerOptions;
  using Motion = KalmanXyah;

  /// @throws Error when the options are invalid.
  explicit FastTracker(Options options = {}, TGmc gmc = TGmc{}) : opt_(options), gmc_(std::move(gmc)) {
    validate(opt_);
    max_time_lost_ = static_cast<std::int64_t>(opt_.frame_rate / 30.0 * opt_.track_buffer);
  }

  /// One frame; @param input the GMC input or nullptr. @returns the tracks matched this frame.
  std::span<const TrackOutput> update(std::span<const Detection> dets, const Input* input = nullptr) {
    if (input == nullptr) return step(dets, nullptr);
    const Affine2 w = gmc_.estimate(*input);
    return step(dets, &w);
  }
  /// One frame with an external warp (previous frame -> this frame).
  std::span<const TrackOutput> update(std::span<const Detection> dets, const Affine2& warp) {
    return step(dets, &warp);
  }
  /// A frame the detector did not see (the pipeline's detect-every-N mode): the GMC policy
  /// estimates its warp as in `update`, every track is predicted and warped as there (occluded ones
  /// with dampened motion, whose occlusion count goes on in frames), and nothing is associated: no
  /// track is matched, occluded, lost, created or removed. Lost windows count the frames elapsed
  /// at the next `update`. @returns the activated tracks matched on the last detected frame, with
  /// their predicted boxes and det_index = kNoDetection, valid until the next call.
  std::span<const TrackOutput> coast(const Input* input = nullptr) {
    ++frame_id_;
    if (input == nullptr) {
      predict_tracks(nullptr);
    } else {
      const Affine2 w = gmc_.estimate(*input);
      predict_tracks(&w);
    }
    out_.clear();
    for (Track& t : tracks_) {
      if (t.state == State::occluded) ++t.occ_count;
      if (t.activated && t.state == State::tracked)
        out_.push_back({t.id, Motion::box(t.mean), t.score, t.cls, kNoDetection});
    }
    return out_;
  }

  /// Forgets every track; IDs restart at 1.
  void reset() {
    tracks_.clear(), out_.clear();
    frame_id_ = 0, next_id_ = 1;
    gmc_.reset();
  }

  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] std::int64_t frames_processed() const noexcept { return frame_id_; }

  /// Life-cycle of a FastTracker track: occluded = unmatched but covered by another, still active.
  enum class State : unsigned char { tracked, occluded, lost };
  /// A read-only view of one track (tests and diagnostics).
  struct TrackView {
    TrackId id;
    State state;
    Box box;                         ///< current Kalman box
    int occluded_for;                ///< consecutive occluded frames
    bool was_occluded;               ///< lost after an occlusion (re-findable for occ_reappear_window frames)
    std::array<double, 2> velocity;  ///< Kalman centre velocity (px/frame)
  };
  [[nodiscard]] std::vector<TrackView> tracks() const {
    std::vector<TrackView> v;
    for (const Track& t : tracks_)
      v.push_back({t.id, t.state, Motion::box(t.mean), t.occ_count, t.was_occluded, {t.mean[4], t.mean[5]}});
    return v;
  }

 private:
  using BoxF = detail::BoxF;
  struct Track {
    Motion::State mean;
    Motion::Covariance cov;
    std::deque<Motion::State> history;  ///< posterior means after the last updates, newest last
    BoxF tlbr{};
    TrackId id = 0;
    State state = State::tracked;
    bool activated = false, was_occluded = false;
    int occ_count = 0;
    std::int64_t frame_id = 0, start_frame = 0;
    double score = 0;
    ClassId cls = 0;
    std::size_t det_index = 0;
  };
  friend class detail::CheckpointedState<FastTracker>;
  static constexpr std::string_view kStateName = "fasttracker";
  static constexpr std::uint32_t kStateVersion = 1;
  /// Every option and every member that survives a frame (checkpoints: detail::CheckpointedState).
  template <class V, class Self>
  static void visit_state(V& v, Self& self) {
    const Options& o = self.opt_;
    v.option(o.track_high_thresh, "track_high_thresh"), v.option(o.track_low_thresh, "track_low_thresh");
    v.option(o.new_track_thresh, "new_track_thresh"), v.option(o.track_buffer, "track_buffer"),
        v.option(o.frame_rate, "frame_rate");
    v.option(o.match_thresh, "match_thresh"), v.option(o.second_match_thresh, "second_match_thresh");
    v.option(o.unconfirmed_match_thresh, "unconfirmed_match_thresh"), v.option(o.fuse_score, "fuse_score");
    v.option(o.reset_velocity_offset_occ, "reset_velocity_offset_occ"),
        v.option(o.reset_pos_offset_occ, "reset_pos_offset_occ");
    v.option(o.enlarge_bbox_occ, "enlarge_bbox_occ"), v.option(o.dampen_motion_occ, "dampen_motion_occ");
    v.option(o.active_occ_to_lost_thresh, "active_occ_to_lost_thresh"),
        v.option(o.occ_cover_thresh, "occ_cover_thresh");
    v.option(o.occ_reappear_window, "occ_reappear_window"), v.option(o.init_iou_suppress, "init_iou_suppress");
    v.option(o.duplicate_iou_distance, "duplicate_iou_distance");
    v(self.frame_id_, "frame_id"), v(self.next_id_, "next_id");
    v.items(self.tracks_, "tracks", [&v](auto& t) {
      v(t.mean, "track.mean"), v(t.cov, "track.covariance"), v(t.history, "track.history"), v(t.tlbr, "track.tlbr");
      v(t.id, "track.id"), v(t.state, "track.state"), v(t.activated, "track.activated"),
          v(t.was_occluded, "track.was_occluded");
      v(t.occ_count, "track.occ_count"), v(t.frame_id, "track.frame_id"), v(t.start_frame, "track.start_frame");
      v(t.score, "track.score"), v(t.cls, "track.class"), v(t.det_index, "track.det_index");
    });
  }
  struct Cand {
    std::array<float, 4> tlwh;
    BoxF tlbr;
    float score;
    ClassId cls;
    std::size_t idx;
  };
  static constexpr std::size_t kHistory = 16;

  static BoxF box_f(const Motion::State& x) noexcept {
    const Box b = Motion::box(x);
    const double x1 = b.cx - b.w / 2, y1 = b.cy - b.h / 2;
    return {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x1 + b.w), static_cast<float>(y1 + b.h)};
  }
  /// Sparse thresholded assignment of tracks `tr` (indices into tracks_) to candidates `cs`.
  void associate(std::span<const int> tr, std::span<const Cand> cs, bool fuse, double limit) {
    abox_.clear(), bbox_.clear(), edges_.clear();
    for (const int i : tr) abox_.push_back(tracks_[static_cast<std::size_t>(i)].tlbr);
    for (const Cand& c : cs) bbox_.push_back(c.tlbr);
    detail::for_each_overlap(abox_, bbox_, order_, [&](int i, int j, float iou) {
      const double cost = fuse ? 1.0 - iou * cs[static_cast<std::size_t>(j)].score : 1.0 - iou;
      if (cost < limit) edges_.push_back({i, j, cost});
    });
    assigner_.solve(static_cast<int>(tr.size()), static_cast<int>(cs.size()), edges_, limit, match_);
  }
  void update_track(Track& t, const Cand& c) {
    Motion::update(t.mean, t.cov, Motion::measure(c.tlwh));
    t.history.push_back(t.mean);
    if (t.history.size() > kHistory) t.history.pop_front();
    t.state = State::tracked, t.activated = true, t.frame_id = frame_id_, t.occ_count = 0, t.was_occluded = false;
    t.score = c.score, t.cls = c.cls, t.det_index = c.idx;
    t.tlbr = box_f(t.mean);
  }
  /// Occlusion onset: position from `reset_pos_offset_occ` updates back extrapolated with the
  /// velocity from `reset_velocity_offset_occ` updates back; the height enlarged once.
  void start_occlusion(Track& t) const {
    const auto back = [&](int k) -> const Motion::State& {
      const std::size_t n = t.history.size();
      return t.history[n - 1 - std::min<std::size_t>(static_cast<std::size_t>(k), n - 1)];
    };
    if (!t.history.empty()) {
      const Motion::State& pv = back(opt_.reset_velocity_offset_occ);
      const Motion::State& pp = back(opt_.reset_pos_offset_occ);
      const auto steps = static_cast<double>(frame_id_ - t.frame_id) +
                         static_cast<double>(std::min<std::size_t>(static_cast<std::size_t>(opt_.reset_pos_offset_occ),
                                                                   t.history.size() - 1));
      t.mean.template segment<4>(4) = pv.template segment<4>(4);
      t.mean.template head<2>() = pp.template head<2>() + steps * pv.template segment<2>(4);
    }
    t.mean[3] *= opt_.enlarge_bbox_occ;
    t.state = State::occluded, t.occ_count = 1;
    t.tlbr = box_f(t.mean);
  }

  std::span<const TrackOutput> step(std::span<const Detection> dets, const Affine2* warp);
  /// Predicts every track (occluded ones with dampened motion), then compensates camera motion.
  void predict_tracks(const Affine2* warp) {
    for (Track& t : tracks_) {
      if (t.state == State::lost) Motion::freeze_size(t.mean);
      if (t.state == State::occluded) t.mean.template tail<4>() *= opt_.dampen_motion_occ;
      Motion::predict(t.mean, t.cov);
      if (warp != nullptr && *warp != identity_warp()) Motion::apply_warp(t.mean, t.cov, *warp);
      t.tlbr = box_f(t.mean);
    }
  }

  Options opt_;
  [[no_unique_address]] TGmc gmc_;
  std::int64_t max_time_lost_ = 30, frame_id_ = 0;
  TrackId next_id_ = 1;
  std::vector<Track> tracks_;
  std::vector<Cand> high_, low_, rem_high_;
  std::vector<int> pool_, unconfirmed_, rem_active_, matched_;
  std::vector<BoxF> abox_, bbox_;
  std::vector<Edge> edges_;
  std::vector<int> order_;
  std::vector<unsigned char> hit_, remove_;
  SparseAssigner assigner_;
  MatchResult match_;
  std::vector<TrackOutput> out_;
};

template <CameraMotion TGmc>
std::span<const TrackOutput> FastTracker<TGmc>::step(std::span<const Detection> dets, const Affine2* warp) {
  ++frame_id_;
  const auto hi = static_cast<float>(opt_.track_high_thresh), lo = static_cast<float>(opt_.track_low_thresh);
  high_.clear(), low_.clear();
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    if (!d.box.is_valid() || !std::isfinite(d.score)) continue;
    const BoxXyxy q = d.box.xyxy();
    Cand c{{static_cast<float>(q.x1), static_cast<float>(q.y1), static_cast<float>(q.x2 - q.x1),
            static_cast<float>(q.y2 - q.y1)},
           {static_cast<float>(q.x1), static_cast<float>(q.y1), static_cast<float>(q.x2), static_cast<float>(q.y2)},
           static_cast<float>(d.score),
           d.class_id,
           i};
    if (!(c.tlwh[2] > 0) || !(c.tlwh[3] > 0)) continue;
    if (c.score > hi)
      high_.push_back(c);
    else if (c.score > lo)
      low_.push_back(c);
  }
  predict_tracks(warp);
  pool_.clear(), unconfirmed_.clear();
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    (tracks_[i].activated ? pool_ : unconfirmed_).push_back(static_cast<int>(i));
  hit_.assign(tracks_.size(), 0), remove_.assign(tracks_.size(), 0);
  // 1. Active + lost tracks vs high detections.
  associate(pool_, high_, opt_.fuse_score, opt_.match_thresh);
  for (const auto& [a, j] : match_.matches) {
    const int i = pool_[static_cast<std::size_t>(a)];
    update_track(tracks_[static_cast<std::size_t>(i)], high_[static_cast<std::size_t>(j)]);
    hit_[static_cast<std::size_t>(i)] = 1;
  }
  rem_high_.clear();
  for (const int j : match_.unmatched_cols) rem_high_.push_back(high_[static_cast<std::size_t>(j)]);
  // 2. Remaining active (tracked or occluded) tracks vs low detections.
  rem_active_.clear();
  for (const int a : match_.unmatched_rows) {
    const int i = pool_[static_cast<std::size_t>(a)];
    if (tracks_[static_cast<std::size_t>(i)].state != State::lost) rem_active_.push_back(i);
  }
  associate(rem_active_, low_, false, opt_.second_match_thresh);
  for (const auto& [a, j] : match_.matches) {
    const int i = rem_active_[static_cast<std::size_t>(a)];
    update_track(tracks_[static_cast<std::size_t>(i)], low_[static_cast<std::size_t>(j)]);
    hit_[static_cast<std::size_t>(i)] = 1;
  }
  // 3. Occlusion-aware handling of the active tracks left unmatched: covered by a matched track
  //    -> occluded (state rolled back, still active); otherwise lost.
  matched_.clear();
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (hit_[i] != 0) matched_.push_back(static_cast<int>(i));
  for (const int a : match_.unmatched_rows) {
    Track& t = tracks_[static_cast<std::size_t>(rem_active_[static_cast<std::size_t>(a)])];
    const Box tb = Motion::box(t.mean);
    double cover = 0;
    for (const int m : matched_)
      cover = std::max(cover, intersection_area(tb, Motion::box(tracks_[static_cast<std::size_t>(m)].mean)));
    cover = tb.area() > 0 ? cover / tb.area() : 0.0;
    if (cover >= opt_.occ_cover_thresh) {
      if (t.state != State::occluded)
        start_occlusion(t);
      else if (++t.occ_count > opt_.active_occ_to_lost_thresh)
        t.state = State::lost, t.was_occluded = true;
    } else {
      if (t.state == State::occluded) t.was_occluded = true;
      t.state = State::lost;
    }
  }
  // 4. Unconfirmed tracks vs the remaining high detections; unmatched ones are removed.
  associate(unconfirmed_, rem_high_, opt_.fuse_score, opt_.unconfirmed_match_thresh);
  for (const auto& [a, j] : match_.matches) {
    const int i = unconfirmed_[static_cast<std::size_t>(a)];
    update_track(tracks_[static_cast<std::size_t>(i)], rem_high_[static_cast<std::size_t>(j)]);
    hit_[static_cast<std::size_t>(i)] = 1;
  }
  for (const int a : match_.unmatched_rows)
    remove_[static_cast<std::size_t>(unconfirmed_[static_cast<std::size_t>(a)])] = 1;
  std::vector<unsigned char> used(rem_high_.size(), 0);
  for (const auto& [a, j] : match_.matches) used[static_cast<std::size_t>(j)] = 1;
  // 5. Lost tracks beyond their window are removed; tracked/lost duplicates resolved (ByteTrack).
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    if (t.state != State::lost) continue;
    const std::int64_t window =
        t.was_occluded ? std::max<std::int64_t>(opt_.occ_reappear_window, max_time_lost_) : max_time_lost_;
    if (frame_id_ - t.frame_id > window) remove_[i] = 1;
  }
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (remove_[i] != 0 || tracks_[i].state != State::tracked) continue;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      if (remove_[k] != 0 || tracks_[k].state != State::lost) continue;
      const float iou = detail::iou_f32(tracks_[i].tlbr, tracks_[k].tlbr);
      if (!(1.0f - iou < static_cast<float>(opt_.duplicate_iou_distance))) continue;
      const auto age_i = tracks_[i].frame_id - tracks_[i].start_frame,
                 age_k = tracks_[k].frame_id - tracks_[k].start_frame;
      remove_[age_i > age_k ? k : i] = 1;
    }
  }
  // 6. New tracks, unless they overlap an active track (init-IoU suppression).
  const std::size_t n_old = tracks_.size();
  for (std::size_t j = 0; j < rem_high_.size(); ++j) {
    const Cand& c = rem_high_[j];
    if (used[j] != 0 || c.score < static_cast<float>(opt_.new_track_thresh)) continue;
    bool suppressed = false;
    for (std::size_t i = 0; i < n_old && !suppressed; ++i)
      if (remove_[i] == 0 && tracks_[i].state != State::lost && tracks_[i].activated)
        suppressed = detail::iou_f32(tracks_[i].tlbr, c.tlbr) >= static_cast<float>(opt_.init_iou_suppress);
    if (suppressed) continue;
    Track t;
    Motion::initiate(Motion::measure(c.tlwh), t.mean, t.cov);
    t.history.push_back(t.mean);
    t.id = next_id_++, t.activated = frame_id_ == 1, t.frame_id = t.start_frame = frame_id_;
    t.score = c.score, t.cls = c.cls, t.det_index = c.idx, t.tlbr = box_f(t.mean);
    tracks_.push_back(std::move(t));
    hit_.push_back(1), remove_.push_back(0);
  }
  // Output: tracks matched (or started on the first frame) this frame, then drop the removed.
  out_.clear();
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    if (remove_[i] == 0 && hit_[i] != 0 && t.activated && t.state == State::tracked)
      out_.push_back({t.id, Motion::box(t.mean), t.score, t.cls, t.det_index});
  }
  std::size_t k = 0;
  std::erase_if(tracks_, [&](const Track&) { return remove_[k++] != 0; });
  return out_;
}

#ifdef GEOTRACK_INSTANCES
extern template class FastTracker<NoGmc>;
extern template class FastTracker<ExternalWarps>;
extern template class FastTracker<RegistrarGmc>;
#endif

}  // namespace geotrack::tracking
