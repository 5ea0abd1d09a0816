// SPDX-License-Identifier: MIT
/// @file OC-SORT (Cao et al., "Observation-Centric SORT", CVPR 2023) as its public release
/// behaves (github.com/noahcao/OC_SORT), and Deep OC-SORT (Maggiolino et al., ICIP 2023) on the same
/// template: + camera-motion compensation through any `CameraMotion` policy (the registrar's
/// homography included), dynamic appearance (EMA of embeddings with a confidence-dependent
/// alpha) and adaptive weighting of the appearance cost, embeddings from an `Embedder`.
/// `OcSort` = no GMC, no appearance; `DeepOcSort<Gmc, E>`; without embeddings Deep OC-SORT is
/// OC-SORT + CMC. docs/tracking.md, "OC-SORT and Deep OC-SORT".
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/detail/appearance_updates.hpp"
#include "geotrack/tracking/detail/assign.hpp"
#include "geotrack/tracking/detail/state_archive.hpp"
#include "geotrack/tracking/embedding.hpp"
#include "geotrack/tracking/gmc.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

/// Options of OC-SORT and Deep OC-SORT. Defaults: the OC-SORT paper and release
/// (github.com/noahcao/OC_SORT) and, for the appearance, the Deep OC-SORT paper (§3.2-3.3).
struct OcSortOptions {
  double det_thresh = 0.6;      ///< high detections: score > this, [0, 1] (YAML track_high_thresh)
  double low_thresh = 0.1;      ///< BYTE second association: low < score < det_thresh, [0, 1] (track_low_thresh)
  double new_track_thresh = 0;  ///< a new track also needs score >= this, [0, 1]; 0 = every unmatched high detection
  int max_age = 30;             ///< frames a track survives without a match, >= 0 (track_buffer)
  int min_hits = 3;             ///< consecutive matches before a track is reported, >= 0
  double iou_threshold = 0.3;   ///< minimum IoU of a match, (0, 1] (YAML: 1 - match_thresh)
  int delta_t = 3;              ///< frames back for the velocity direction (momentum), >= 1
  double inertia = 0.2;         ///< weight of the direction-consistency term, [0, 1]
  bool use_byte = false;        ///< BYTE-style association of low-score detections
  bool fuse_score = false;      ///< first association gain IoU * score instead of IoU (geo-trax key)
  // Deep OC-SORT: appearance (used only when embeddings are given).
  double alpha_fixed_emb = 0.95;    ///< EMA factor of a track's embedding at the detection threshold, [0, 1]
  double appearance_weight = 0.75;  ///< base weight of the cosine similarity in the gain, >= 0
  double aw_epsilon = 0.5;          ///< adaptive weighting: cap of the top-1 minus top-2 similarity, >= 0; 0 = off
  double proximity_thresh = 0;      ///< appearance counts only for pairs with IoU >= this, [0, 1]
  double appearance_thresh = -1;    ///< appearance counts only for similarities >= this, [-1, 1]
};

/// @throws Error naming the field and value when an option is out of range.
inline void validate(const OcSortOptions& o) {
  const auto in = [](double v, double lo, double hi, const char* name) {
    if (!std::isfinite(v) || v < lo || v > hi)
      throw make_error({"", 0, name}, "must be in [" + value_text(lo) + ", " + value_text(hi) + "]", value_text(v));
  };
  in(o.det_thresh, 0, 1, "det_thresh");
  in(o.low_thresh, 0, 1, "low_thresh");
  in(o.new_track_thresh, 0, 1, "new_track_thresh");
  in(o.inertia, 0, 1, "inertia");
  in(o.alpha_fixed_emb, 0, 1, "alpha_fixed_emb");
  in(o.proximity_thresh, 0, 1, "proximity_thresh");
  in(o.appearance_thresh, -1, 1, "appearance_thresh");
  if (!std::isfinite(o.iou_threshold) || o.iou_threshold <= 0 || o.iou_threshold > 1)
    throw make_error({"", 0, "iou_threshold"}, "must be in (0, 1]", value_text(o.iou_threshold));
  if (o.low_thresh > o.det_thresh)
    throw make_error({"", 0, "low_thresh"}, "must not exceed det_thresh", value_text(o.low_thresh));
  if (o.max_age < 0) throw make_error({"", 0, "max_age"}, "must be >= 0", value_text(o.max_age));
  if (o.min_hits < 0) throw make_error({"", 0, "min_hits"}, "must be >= 0", value_text(o.min_hits));
  if (o.delta_t < 1) throw make_error({"", 0, "delta_t"}, "must be >= 1", value_text(o.delta_t));
  if (!std::isfinite(o.appearance_weight) || o.appearance_weight < 0)
    throw make_error({"", 0, "appearance_weight"}, "must be >= 0", value_text(o.appearance_weight));
  if (!std::isfinite(o.aw_epsilon) || o.aw_epsilon < 0)
    throw make_error({"", 0, "aw_epsilon"}, "must be >= 0", value_text(o.aw_epsilon));
}

namespace detail {

/// x1, y1, x2, y2 (px), double: OC-SORT's box form.
using BoxD = std::array<double, 4>;

[[nodiscard]] inline double iou_xyxy(const BoxD& a, const BoxD& b) noexcept {
  const double iw = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double ih = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  if (!(iw > 0) || !(ih > 0)) return 0.0;
  const double inter = iw * ih;
  const double uni = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
  return uni > 0 ? inter / uni : 0.0;
}
[[nodiscard]] inline BoxD to_xyxy(const Box& b) noexcept {
  const BoxXyxy q = b.xyxy();
  return {q.x1, q.y1, q.x2, q.y2};
}
[[nodiscard]] inline Box to_box(const BoxD& b) noexcept { return Box::from_xyxy({b[0], b[1], b[2], b[3]}); }
/// A box under a 2x3 warp: corners as points, then their bounding box (exact for a similarity
/// without rotation, the axis-aligned hull otherwise).
[[nodiscard]] inline BoxD warp_box(const BoxD& b, const Affine2& w) noexcept {
  BoxD out{1e300, 1e300, -1e300, -1e300};
  for (const auto& [x, y] :
       std::array<std::pair<double, double>, 4>{{{b[0], b[1]}, {b[2], b[1]}, {b[2], b[3]}, {b[0], b[3]}}}) {
    const double u = w(0, 0) * x + w(0, 1) * y + w(0, 2), v = w(1, 0) * x + w(1, 1) * y + w(1, 2);
    out[0] = std::min(out[0], u), out[1] = std::min(out[1], v), out[2] = std::max(out[2], u),
    out[3] = std::max(out[3], v);
  }
  return out;
}

/// SORT's constant-velocity Kalman filter over (cx, cy, s = w h, r = w / h, vcx, vcy, vs), the
/// noise model of the OC-SORT release. Functions are deferred templates (compile cost).
struct SortKalman {
  using State = Eigen::Matrix<double, 7, 1>;
  using Covariance = Eigen::Matrix<double, 7, 7>;
  using Measurement = Eigen::Matrix<double, 4, 1>;

  /// z = (cx, cy, s, r) of an x1y1x2y2 box; r = w / (h + 1e-6).
  [[nodiscard]] static Measurement measure(const BoxD& b) noexcept {
    const double w = b[2] - b[0], h = b[3] - b[1];
    return {b[0] + w / 2, b[1] + h / 2, w * h, w / (h + 1e-6)};
  }
  /// The box of a state: w = sqrt(s r), h = s / w (NaN when s r < 0).
  [[nodiscard]] static BoxD box(const State& x) noexcept {
    const double w = std::sqrt(x[2] * x[3]), h = x[2] / w;
    return {x[0] - w / 2, x[1] - h / 2, x[0] + w / 2, x[1] + h / 2};
  }
  template <class = void>
  static void initiate(const Measurement& z, State& x, Covariance& P) noexcept {
    x.setZero();
    x.head<4>() = z;
    P = Covariance::Identity() * 10.0;
    P.bottomRightCorner<3, 3>() *= 1000.0;
  }
  template <class = void>
  static void predict(State& x, Covariance& P) noexcept {
    x.head<3>() += x.tail<3>();
    Covariance F = Covariance::Identity();
    F(0, 4) = F(1, 5) = F(2, 6) = 1.0;
    P = F * P * F.transpose();
    P.diagonal() += (State() << 1, 1, 1, 1, 0.01, 0.01, 1e-4).finished();
  }
  /// Standard update, Joseph form (as the filterpy filter the release uses).
  template <class = void>
  static void update(State& x, Covariance& P, const Measurement& z) noexcept {
    Eigen::Matrix4d S = P.topLeftCorner<4, 4>();
    S.diagonal() += Eigen::Vector4d(1, 1, 10, 10);
    const Eigen::Matrix<double, 7, 4> K = P.leftCols<4>() * S.inverse();
    x += K * (z - x.head<4>());
    Covariance IKH = Covariance::Identity();
    IKH.leftCols<4>() -= K;
    P = IKH * P * IKH.transpose();
    P.noalias() += K * Eigen::Vector4d(1, 1, 10, 10).asDiagonal() * K.transpose();
  }
  /// Camera-motion compensation (Deep OC-SORT): the centre maps as a point and its velocity as a
  /// vector by R; the area s and its velocity scale by |det R|; the aspect r is kept.
  template <class = void>
  static void apply_warp(State& x, Covariance& P, const Affine2& w) noexcept {
    const Eigen::Matrix2d R = w.leftCols<2>();
    const double a = std::abs(R.determinant());
    Covariance J = Covariance::Zero();
    J.block<2, 2>(0, 0) = R, J(2, 2) = a, J(3, 3) = 1, J.block<2, 2>(4, 4) = R, J(6, 6) = a;
    x = J * x;
    x.head<2>() += w.col(2);
    P = J * P * J.transpose();
  }
};

}  // namespace detail

/// OC-SORT / Deep OC-SORT. Not thread-safe; one instance per video. Called once per frame,
/// also with no detections (every track then ages).
/// @tparam TGmc camera-motion compensation (`NoGmc` for OC-SORT); its `Input` is what `update` takes.
/// @tparam TEmbedder appearance vectors per detection (`NoEmbedder`: motion only).
template <CameraMotion TGmc = NoGmc, Embedder TEmbedder = NoEmbedder>
class BasicOcSort : public detail::AppearanceUpdates<BasicOcSort<TGmc, TEmbedder>, TGmc, TEmbedder>,
                    public detail::CheckpointedState<BasicOcSort<TGmc, TEmbedder>> {
 public:
  using Gmc = TGmc;
  using Input = typename TGmc::Input;
  using EmbedderType = TEmbedder;
  using EmbedderInput = typename TEmbedder::Input;
  using Options = OcSortOptions;

  /// @throws Error when the options are invalid.
  explicit BasicOcSort(Options options = {}, TGmc gmc = TGmc{}, TEmbedder embedder = TEmbedder{})
      : opt_(options), gmc_(std::move(gmc)), embedder_(std::move(embedder)) {
    validate(opt_);
  }

  // update(dets, input*), update(dets, input*, embedder input*), update(dets, warp),
  // update(dets, warp, embeddings), coast(input*): detail::AppearanceUpdates. On a coasted frame
  // (one the detector did not see) every track is predicted and warped as in `update` and nothing
  // is associated: no track is matched, created or removed. The filter treats it as a frame
  // whose observation is missing (frozen, so the next match replays the observation-centric
  // re-update over the gap), and the next `update` counts the frames since each track's last
  // match (max_age is in frames, coasted ones included). The rows are the tracks matched on the
  // last detected frame that `update` reported there, with their predicted boxes and
  // det_index = kNoDetection.

  /// Forgets every track; IDs restart at 1; the GMC policy is reset.
  void reset() {
    tracks_.clear(), out_.clear();
    frame_count_ = 0, next_id_ = 1;
    gmc_.reset();
  }

  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] const TEmbedder& embedder() const noexcept { return embedder_; }
  [[nodiscard]] TGmc& gmc() noexcept { return gmc_; }
  [[nodiscard]] std::int64_t frames_processed() const noexcept { return frame_count_; }
  [[nodiscard]] std::size_t num_tracks() const noexcept { return tracks_.size(); }
  [[nodiscard]] TrackId next_id() const noexcept { return next_id_; }

  /// A read-only view of one track's internals (for tests and diagnostics).
  struct TrackView {
    TrackId id;
    Box kalman_box;        ///< the filter's current box
    Box last_observation;  ///< the last matched detection (zero box when never observed)
    bool observed;
    std::array<double, 2> velocity;  ///< unit direction (dy, dx) of the observations; (0, 0) when none
    int time_since_update, hit_streak;
    std::array<double, 7> state;   ///< Kalman state (cx, cy, s, r, vcx, vcy, vs)
    std::vector<float> embedding;  ///< appearance (unit length; empty without embeddings)
  };
  [[nodiscard]] std::vector<TrackView> tracks() const {
    std::vector<TrackView> v;
    for (const Track& t : tracks_)
      v.push_back({t.id,
                   detail::to_box(detail::SortKalman::box(t.x)),
                   t.has_obs ? detail::to_box(t.last_obs) : Box{},
                   t.has_obs,
                   t.has_vel ? t.vel : std::array<double, 2>{0, 0},
                   t.time_since_update,
                   t.hit_streak,
                   {t.x[0], t.x[1], t.x[2], t.x[3], t.x[4], t.x[5], t.x[6]},
                   t.emb});
    return v;
  }

 private:
  using BoxD = detail::BoxD;
  using KF = detail::SortKalman;
  struct Track {
    KF::State x, x_saved = KF::State::Zero();  // x_saved: set when frozen (zero: GCC 12 warns of a copy otherwise)
    KF::Covariance P, P_saved = KF::Covariance::Zero();
    bool frozen = false, kf_observed = false;
    BoxD last_obs{-1, -1, -1, -1};
    bool has_obs = false;
    std::int64_t last_obs_age = 0;
    std::vector<std::pair<std::int64_t, BoxD>> recent;  ///< (age, box) of the last delta_t observations
    std::array<double, 2> vel{0, 0};                    ///< (dy, dx)
    bool has_vel = false;
    std::int64_t age = 0;
    int time_since_update = 0, hits = 0, hit_streak = 0;
    TrackId id = 0;
    ClassId cls = 0;
    double score = 0;
    std::size_t det_index = 0;
    std::vector<float> emb;
  };
  struct Cand {
    BoxD b;
    double score;
    ClassId cls;
    std::size_t idx;
  };

  friend class detail::AppearanceUpdates<BasicOcSort, TGmc, TEmbedder>;
  friend class detail::CheckpointedState<BasicOcSort>;
  static constexpr std::string_view kStateName = "ocsort";
  static constexpr std::uint32_t kStateVersion = 1;
  /// Every option and every member that survives a frame (checkpoints: detail::CheckpointedState).
  template <class V, class Self>
  static void visit_state(V& v, Self& self) {
    const Options& o = self.opt_;
    v.option(o.det_thresh, "det_thresh"), v.option(o.low_thresh, "low_thresh"),
        v.option(o.new_track_thresh, "new_track_thresh");
    v.option(o.max_age, "max_age"), v.option(o.min_hits, "min_hits"), v.option(o.iou_threshold, "iou_threshold");
    v.option(o.delta_t, "delta_t"), v.option(o.inertia, "inertia"), v.option(o.use_byte, "use_byte");
    v.option(o.fuse_score, "fuse_score"), v.option(o.alpha_fixed_emb, "alpha_fixed_emb");
    v.option(o.appearance_weight, "appearance_weight"), v.option(o.aw_epsilon, "aw_epsilon");
    v.option(o.proximity_thresh, "proximity_thresh"), v.option(o.appearance_thresh, "appearance_thresh");
    v(self.frame_count_, "frame_count"), v(self.next_id_, "next_id");
    v.items(self.tracks_, "tracks", [&v](auto& t) {
      v(t.x, "track.x"), v(t.x_saved, "track.x_saved"), v(t.P, "track.P"), v(t.P_saved, "track.P_saved");
      v(t.frozen, "track.frozen"), v(t.kf_observed, "track.kf_observed"), v(t.last_obs, "track.last_obs");
      v(t.has_obs, "track.has_obs"), v(t.last_obs_age, "track.last_obs_age"), v(t.recent, "track.recent");
      v(t.vel, "track.vel"), v(t.has_vel, "track.has_vel"), v(t.age, "track.age");
      v(t.time_since_update, "track.time_since_update"), v(t.hits, "track.hits"), v(t.hit_streak, "track.hit_streak");
      v(t.id, "track.id"), v(t.cls, "track.class"), v(t.score, "track.score"), v(t.det_index, "track.det_index");
      v(t.emb, "track.embedding");
    });
  }
  std::span<const TrackOutput> step(std::span<const Detection> dets, const Affine2* warp, const Embeddings* emb);
  std::span<const TrackOutput> coast_step(const Affine2* warp);
  /// One frame's prediction of every track (age + 1), the removal of those whose box is no longer
  /// finite, then the camera motion.
  void predict_tracks(const Affine2* warp);
  /// Whether a track matched on the last detected frame is reported (min_hits).
  [[nodiscard]] bool reported(const Track& t) const noexcept {
    return t.hit_streak >= opt_.min_hits || frame_count_ <= opt_.min_hits;
  }
  void associate_first(std::span<const Cand> cands, const Embeddings* emb);
  void match_iou(std::span<const int> trk, std::span<const int> det, std::span<const BoxD> trk_boxes,
                 std::span<const Cand> cands, std::vector<std::pair<int, int>>& out);
  void update_track(Track& t, const Cand& c, const Embeddings* emb);
  void warp_track(Track& t, const Affine2& w) const;
  /// OC-SORT's k_previous_obs: the observation delta_t (else delta_t - 1, ... 1) ages back, else the last.
  [[nodiscard]] const BoxD* previous_obs(const Track& t) const noexcept {
    for (int dt = opt_.delta_t; dt >= 1; --dt)
      for (const auto& [a, b] : t.recent)
        if (a == t.age - dt) return &b;
    return t.has_obs ? &t.last_obs : nullptr;
  }

  Options opt_;
  [[no_unique_address]] TGmc gmc_;
  [[no_unique_address]] TEmbedder embedder_;
  Embeddings emb_;
  std::int64_t frame_count_ = 0;
  TrackId next_id_ = 1;
  std::vector<Track> tracks_;
  std::vector<Cand> high_, low_;
  std::vector<BoxD> pred_, last_;
  std::vector<int> det_match_, trk_match_, left_det_, left_trk_;
  std::vector<detail::GainEdge> edges_;
  std::vector<std::pair<int, int>> pairs_, second_;
  std::vector<double> sim_, iou_, cost_;
  detail::GainAssigner assigner_;
  std::vector<TrackOutput> out_;
};

template <CameraMotion TGmc, Embedder TEmbedder>
void BasicOcSort<TGmc, TEmbedder>::predict_tracks(const Affine2* warp) {
  for (Track& t : tracks_) {
    if (t.x[6] + t.x[2] <= 0) t.x[6] = 0;
    KF::predict(t.x, t.P);
    ++t.age;
  }
  std::erase_if(tracks_, [](const Track& t) {
    const BoxD b = KF::box(t.x);
    return !(std::isfinite(b[0]) && std::isfinite(b[1]) && std::isfinite(b[2]) && std::isfinite(b[3]));
  });
  if (warp != nullptr && *warp != identity_warp())
    for (Track& t : tracks_) warp_track(t, *warp);
}

template <CameraMotion TGmc, Embedder TEmbedder>
std::span<const TrackOutput> BasicOcSort<TGmc, TEmbedder>::coast_step(const Affine2* warp) {
  ++frame_count_;
  predict_tracks(warp);
  out_.clear();
  for (Track& t : tracks_) {
    // The filter sees a frame without an observation, as on a missed one: frozen for the
    // observation-centric re-update that the next match replays over the gap.
    if (t.kf_observed && !t.frozen) t.x_saved = t.x, t.P_saved = t.P, t.frozen = true;
    if (t.time_since_update == 0 && reported(t))
      out_.push_back({t.id, detail::to_box(KF::box(t.x)), t.score, t.cls, kNoDetection});
  }
  return out_;
}

template <CameraMotion TGmc, Embedder TEmbedder>
void BasicOcSort<TGmc, TEmbedder>::warp_track(Track& t, const Affine2& w) const {
  KF::apply_warp(t.x, t.P, w);
  if (t.frozen) KF::apply_warp(t.x_saved, t.P_saved, w);
  if (t.has_obs) t.last_obs = detail::warp_box(t.last_obs, w);
  for (auto& r : t.recent) r.second = detail::warp_box(r.second, w);
  if (t.has_vel) {  // the direction is a vector: rotate it, renormalise
    const double dy = w(1, 0) * t.vel[1] + w(1, 1) * t.vel[0], dx = w(0, 0) * t.vel[1] + w(0, 1) * t.vel[0];
    const double n = std::sqrt(dx * dx + dy * dy) + 1e-6;
    t.vel = {dy / n, dx / n};
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
void BasicOcSort<TGmc, TEmbedder>::update_track(Track& t, const Cand& c, const Embeddings* emb) {
  const BoxD prev_obs = t.last_obs;
  const std::int64_t prev_age = t.last_obs_age;
  if (t.has_obs) {  // observation-centric velocity: from the observation delta_t back to this one
    const BoxD* p = previous_obs(t);
    const BoxD& q = p != nullptr ? *p : t.last_obs;
    const double dx = (c.b[0] + c.b[2]) / 2 - (q[0] + q[2]) / 2, dy = (c.b[1] + c.b[3]) / 2 - (q[1] + q[3]) / 2;
    const double n = std::sqrt(dx * dx + dy * dy) + 1e-6;
    t.vel = {dy / n, dx / n}, t.has_vel = true;
  }
  t.last_obs = c.b, t.has_obs = true, t.last_obs_age = t.age;
  t.recent.emplace_back(t.age, c.b);
  if (t.recent.size() > static_cast<std::size_t>(opt_.delta_t)) t.recent.erase(t.recent.begin());
  t.time_since_update = 0, ++t.hits, ++t.hit_streak;
  t.score = c.score, t.cls = c.cls, t.det_index = c.idx;
  const KF::Measurement z = KF::measure(c.b);
  if (t.frozen) {  // observation-centric re-update: replay a virtual trajectory over the gap
    t.x = t.x_saved, t.P = t.P_saved, t.frozen = false;
    const KF::Measurement z1 = KF::measure(prev_obs);
    const double w1 = std::sqrt(z1[2] * z1[3]), h1 = std::sqrt(z1[2] / z1[3]);
    const double w2 = std::sqrt(z[2] * z[3]), h2 = std::sqrt(z[2] / z[3]);
    const auto gap = static_cast<int>(t.age - prev_age);
    for (int i = 1; i <= gap; ++i) {
      const double f = static_cast<double>(i) / gap;
      const double x = z1[0] + (z[0] - z1[0]) * f, y = z1[1] + (z[1] - z1[1]) * f;
      const double w = w1 + (w2 - w1) * f, h = h1 + (h2 - h1) * f;
      KF::update(t.x, t.P, KF::Measurement(x, y, w * h, w / h));
      if (i < gap) KF::predict(t.x, t.P);
    }
  }
  KF::update(t.x, t.P, z);
  t.kf_observed = true;
  if (emb != nullptr && !emb->empty()) {  // dynamic appearance (Deep OC-SORT eq. 3)
    const auto e = emb->row(c.idx);
    if (t.emb.empty()) {
      t.emb.assign(e.begin(), e.end());
    } else if (t.emb.size() == e.size()) {
      const double trust =
          opt_.det_thresh < 1 ? std::clamp((c.score - opt_.det_thresh) / (1 - opt_.det_thresh), 0.0, 1.0) : 0.0;
      const double alpha = opt_.alpha_fixed_emb + (1 - opt_.alpha_fixed_emb) * (1 - trust);
      for (std::size_t k = 0; k < e.size(); ++k) t.emb[k] = static_cast<float>(alpha * t.emb[k] + (1 - alpha) * e[k]);
    }
    normalize(t.emb);
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
void BasicOcSort<TGmc, TEmbedder>::associate_first(std::span<const Cand> cands, const Embeddings* emb) {
  // Every track against every detection; gain = IoU (* score) + momentum + appearance.
  const auto T = tracks_.size(), D = cands.size();
  const bool app = emb != nullptr && !emb->empty();
  if (app) {  // cosine similarities, for the adaptive weights (top-1 minus top-2 per row and column)
    sim_.assign(T * D, 0.0);
    for (std::size_t i = 0; i < T; ++i)
      if (!tracks_[i].emb.empty())
        for (std::size_t j = 0; j < D; ++j) sim_[i * D + j] = cosine_similarity(tracks_[i].emb, emb->row(cands[j].idx));
  }
  const auto top_gap = [&](std::size_t first, std::size_t stride, std::size_t n) {
    double a = -2, b = -2;
    for (std::size_t k = 0; k < n; ++k) {
      const double s = sim_[first + k * stride];
      if (s > a)
        b = a, a = s;
      else if (s > b)
        b = s;
    }
    return n < 2 ? opt_.aw_epsilon : std::min(a - b, opt_.aw_epsilon);
  };
  std::vector<double> z_trk, z_det;
  if (app && opt_.aw_epsilon > 0) {
    z_trk.resize(T), z_det.resize(D);
    for (std::size_t i = 0; i < T; ++i) z_trk[i] = top_gap(i * D, 1, D);
    for (std::size_t j = 0; j < D; ++j) z_det[j] = top_gap(j, D, T);
  }
  int n_over = 0, n_at_least = 0;
  std::vector<int> row_count(T, 0), col_count(D, 0);
  iou_.resize(T * D);
  for (std::size_t i = 0; i < T; ++i)
    for (std::size_t j = 0; j < D; ++j) {
      const double iou = detail::iou_xyxy(cands[j].b, pred_[i]);
      iou_[i * D + j] = iou;
      if (iou >= opt_.iou_threshold) ++n_at_least;
      if (iou > opt_.iou_threshold) ++n_over, ++row_count[i], ++col_count[j];
    }
  pairs_.clear();
  const bool unique = n_over > 0 && *std::max_element(row_count.begin(), row_count.end()) == 1 &&
                      *std::max_element(col_count.begin(), col_count.end()) == 1;
  if (unique && !app) {  // the release's shortcut: one candidate per row and column
    for (std::size_t i = 0; i < T; ++i)
      for (std::size_t j = 0; j < D; ++j)
        if (iou_[i * D + j] > opt_.iou_threshold) pairs_.emplace_back(static_cast<int>(i), static_cast<int>(j));
  } else if (n_at_least > 0) {  // (without a pair at the threshold every match would be dropped)
    // The gain of every pair, overlapping or not, and one assignment over the whole matrix, as
    // the release solves it. A pair without overlap still has the momentum term, which the
    // detection's raw score scales (0.1 per unit of score at the default inertia; HOG scores
    // reach 6.8), so it can win a row and a column in the assignment; the IoU threshold drops it
    // afterwards and both stay unmatched. Solving only the overlapping pairs gives other matches
    // (docs/tracking.md).
    cost_.resize(T * D);
    for (std::size_t i = 0; i < T; ++i) {
      const Track& t = tracks_[i];
      const BoxD* prev = previous_obs(t);
      for (std::size_t j = 0; j < D; ++j) {
        const double iou = iou_[i * D + j];
        double gain = opt_.fuse_score ? iou * cands[j].score : iou;
        if (prev != nullptr && t.has_vel) {  // observation-centric momentum
          const BoxD& p = *prev;
          const double dx = (cands[j].b[0] + cands[j].b[2]) / 2 - (p[0] + p[2]) / 2;
          const double dy = (cands[j].b[1] + cands[j].b[3]) / 2 - (p[1] + p[3]) / 2;
          const double n = std::sqrt(dx * dx + dy * dy) + 1e-6;
          const double c = std::clamp(t.vel[1] * dx / n + t.vel[0] * dy / n, -1.0, 1.0);
          gain += (std::numbers::pi / 2 - std::abs(std::acos(c))) / std::numbers::pi * opt_.inertia * cands[j].score;
        }
        if (app && !t.emb.empty() && iou > 0 && iou >= opt_.proximity_thresh) {
          const double s = sim_[i * D + j];
          if (s >= opt_.appearance_thresh) {
            const double w = opt_.appearance_weight + (z_trk.empty() ? 0.0 : (z_trk[i] + z_det[j]) / 2);
            gain += w * s;
          }
        }
        cost_[i * D + j] = -gain;
      }
    }
    const Assignment a = solve_rectangular(cost_, static_cast<int>(T), static_cast<int>(D));
    for (std::size_t i = 0; i < T; ++i)
      if (a.row_to_col[i] >= 0) pairs_.emplace_back(static_cast<int>(i), a.row_to_col[i]);
  }
  for (const auto& [i, j] : pairs_) {
    if (iou_[static_cast<std::size_t>(i) * D + static_cast<std::size_t>(j)] < opt_.iou_threshold) continue;
    trk_match_[static_cast<std::size_t>(i)] = j, det_match_[static_cast<std::size_t>(j)] = i;
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
void BasicOcSort<TGmc, TEmbedder>::match_iou(std::span<const int> trk, std::span<const int> det,
                                             std::span<const BoxD> trk_boxes, std::span<const Cand> cands,
                                             std::vector<std::pair<int, int>>& out) {
  // IoU-only linear assignment when the largest IoU exceeds the threshold; pairs >= threshold kept.
  out.clear();
  edges_.clear();
  double best = 0;
  for (std::size_t a = 0; a < trk.size(); ++a)
    for (std::size_t b = 0; b < det.size(); ++b) {
      const double iou =
          detail::iou_xyxy(cands[static_cast<std::size_t>(det[b])].b, trk_boxes[static_cast<std::size_t>(trk[a])]);
      if (iou > 0) edges_.push_back({static_cast<int>(a), static_cast<int>(b), iou}), best = std::max(best, iou);
    }
  if (!(best > opt_.iou_threshold)) return;
  pairs_.clear();
  assigner_.solve(static_cast<int>(trk.size()), static_cast<int>(det.size()), edges_, pairs_);
  for (const auto& [a, b] : pairs_) {
    const double iou = detail::iou_xyxy(cands[static_cast<std::size_t>(det[static_cast<std::size_t>(b)])].b,
                                        trk_boxes[static_cast<std::size_t>(trk[static_cast<std::size_t>(a)])]);
    if (iou >= opt_.iou_threshold) out.emplace_back(trk[static_cast<std::size_t>(a)], det[static_cast<std::size_t>(b)]);
  }
}

template <CameraMotion TGmc, Embedder TEmbedder>
std::span<const TrackOutput> BasicOcSort<TGmc, TEmbedder>::step(std::span<const Detection> dets, const Affine2* warp,
                                                                const Embeddings* emb) {
  if (emb != nullptr && !emb->empty() && emb->rows() != dets.size())
    throw make_error({"", 0, "embeddings"}, "one embedding per detection expected: " + std::to_string(emb->rows()) +
                                                " for " + std::to_string(dets.size()) + " detections");
  ++frame_count_;
  // 1. Split the detections.
  high_.clear(), low_.clear();
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    if (!d.box.is_valid() || !std::isfinite(d.score)) continue;
    const Cand c{detail::to_xyxy(d.box), d.score, d.class_id, i};
    if (d.score > opt_.det_thresh)
      high_.push_back(c);
    else if (opt_.use_byte && d.score > opt_.low_thresh)
      low_.push_back(c);
  }
  // 2. Predict; a track whose predicted box is not finite is removed. The frames since the last
  //    match count coasted frames too (age - last_obs_age; without coasting, one more than before).
  for (Track& t : tracks_)
    if (t.time_since_update > 0) t.hit_streak = 0;
  predict_tracks(warp);
  for (Track& t : tracks_) t.time_since_update = static_cast<int>(t.age - t.last_obs_age);
  pred_.clear(), last_.clear();
  for (const Track& t : tracks_) pred_.push_back(KF::box(t.x)), last_.push_back(t.last_obs);
  trk_match_.assign(tracks_.size(), -1), det_match_.assign(high_.size(), -1);
  // 3. First association: IoU + observation-centric momentum (+ appearance).
  associate_first(high_, emb);
  // 4. BYTE (optional): unmatched tracks vs low-score detections, IoU with the predictions.
  std::vector<int> low_match;
  if (opt_.use_byte && !low_.empty()) {
    left_trk_.clear(), left_det_.clear();
    for (std::size_t i = 0; i < tracks_.size(); ++i)
      if (trk_match_[i] < 0) left_trk_.push_back(static_cast<int>(i));
    for (std::size_t j = 0; j < low_.size(); ++j) left_det_.push_back(static_cast<int>(j));
    match_iou(left_trk_, left_det_, pred_, low_, second_);
    low_match.assign(tracks_.size(), -1);
    for (const auto& [i, j] : second_) low_match[static_cast<std::size_t>(i)] = j;
  }
  // 5. Observation-centric recovery: unmatched high detections vs the last observations.
  left_trk_.clear(), left_det_.clear();
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (trk_match_[i] < 0 && (low_match.empty() || low_match[i] < 0)) left_trk_.push_back(static_cast<int>(i));
  for (std::size_t j = 0; j < high_.size(); ++j)
    if (det_match_[j] < 0) left_det_.push_back(static_cast<int>(j));
  if (!left_trk_.empty() && !left_det_.empty()) {
    match_iou(left_trk_, left_det_, last_, high_, second_);
    for (const auto& [i, j] : second_)
      trk_match_[static_cast<std::size_t>(i)] = j, det_match_[static_cast<std::size_t>(j)] = i;
  }
  // 6. Updates: matched tracks with their detection, the others with nothing (freeze for ORU).
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    if (trk_match_[i] >= 0)
      update_track(t, high_[static_cast<std::size_t>(trk_match_[i])], emb);
    else if (!low_match.empty() && low_match[i] >= 0)
      update_track(t, low_[static_cast<std::size_t>(low_match[i])], emb);
    else if (t.kf_observed && !t.frozen)
      t.x_saved = t.x, t.P_saved = t.P, t.frozen = true;
  }
  // 7. New tracks from the unmatched high detections.
  for (std::size_t j = 0; j < high_.size(); ++j) {
    if (det_match_[j] >= 0 || high_[j].score < opt_.new_track_thresh) continue;
    Track t;
    KF::initiate(KF::measure(high_[j].b), t.x, t.P);
    t.id = next_id_++, t.cls = high_[j].cls, t.score = high_[j].score, t.det_index = high_[j].idx;
    if (emb != nullptr && !emb->empty()) {
      const auto e = emb->row(high_[j].idx);
      t.emb.assign(e.begin(), e.end());
      normalize(t.emb);
    }
    tracks_.push_back(std::move(t));
  }
  // 8. Output, then removal of tracks unmatched for more than max_age frames.
  out_.clear();
  for (const Track& t : tracks_) {
    if (t.time_since_update < 1 && reported(t)) {
      const Box b = detail::to_box(t.has_obs ? t.last_obs : KF::box(t.x));
      out_.push_back({t.id, b, t.score, t.cls, t.det_index});
    }
  }
  std::erase_if(tracks_, [&](const Track& t) { return t.time_since_update > opt_.max_age; });
  return out_;
}

/// OC-SORT: no camera-motion compensation, no appearance.
using OcSort = BasicOcSort<NoGmc, NoEmbedder>;
/// Deep OC-SORT: OC-SORT + CMC through `TGmc` + appearance from `TEmbedder`.
template <CameraMotion TGmc = NoGmc, Embedder TEmbedder = NoEmbedder>
using DeepOcSort = BasicOcSort<TGmc, TEmbedder>;

#ifdef GEOTRACK_INSTANCES
extern template class BasicOcSort<NoGmc, NoEmbedder>;
extern template class BasicOcSort<ExternalWarps, NoEmbedder>;
extern template class BasicOcSort<RegistrarGmc, NoEmbedder>;
extern template class BasicOcSort<NoGmc, EmbeddingTable>;
extern template class BasicOcSort<RegistrarGmc, EmbeddingTable>;
#endif

}  // namespace geotrack::tracking
