// SPDX-License-Identifier: MIT
/// @file The six trackers of the program (BoT-SORT, ByteTrack, OC-SORT, Deep OC-SORT,
/// FastTracker, TrackTrack): the `tracker:` section of the configuration with geo-trax 1.1's key
/// names (read and printed), and `AnyTracker`, one run-time choice among them that the pipeline
/// and `geotrack track` drive (a single Pipeline instantiation for every tracker).
#pragma once

#include <yaml-cpp/yaml.h>

#include <memory>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "geotrack/app/yaml_values.hpp"
#include "geotrack/core/archive.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/pipeline/concepts.hpp"
#include "geotrack/tracking/embedding.hpp"
#include "geotrack/tracking/fasttracker.hpp"
#include "geotrack/tracking/ocsort.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "geotrack/tracking/tracktrack.hpp"

namespace geotrack::app {

/// The six trackers (`tracker.active`, `--tracker`; geo-trax 1.1's names).
enum class TrackerKind : std::uint8_t { botsort, bytetrack, ocsort, deepocsort, fasttrack, tracktrack };
/// A tracker's camera-motion compensation (`gmc_method`): sparse_opt_flow, BoT-SORT's GMC of the
/// paper (OpenCV's corners + pyramidal LK, "sparseOptFlow"); none; registrar, the stabilisation's
/// registration reused (one registration per frame).
enum class GmcMethod : std::uint8_t { sparse_opt_flow, none, registrar };

/// The tracker names, in TrackerKind's order.
inline constexpr const char* kTrackerNames[] = {"botsort",    "bytetrack", "ocsort",
                                                "deepocsort", "fasttrack", "tracktrack"};
/// The camera-motion names of the files and the command line, in GmcMethod's order.
inline constexpr const char* kGmcNames[] = {"sparseOptFlow", "none", "registrar"};

[[nodiscard]] constexpr std::string_view to_string(TrackerKind k) noexcept {
  return kTrackerNames[static_cast<int>(k)];
}
[[nodiscard]] constexpr std::string_view to_string(GmcMethod g) noexcept { return kGmcNames[static_cast<int>(g)]; }
/// @throws Error naming `where` and the value for a name that is not a tracker's.
[[nodiscard]] inline TrackerKind parse_tracker_kind(std::string_view s,
                                                    const SourceLocation& where = {"", 0, "tracker.active"}) {
  for (int i = 0; i < static_cast<int>(std::size(kTrackerNames)); ++i)
    if (s == kTrackerNames[i]) return static_cast<TrackerKind>(i);
  throw make_error(where, "must be botsort, bytetrack, ocsort, deepocsort, fasttrack or tracktrack", std::string(s));
}
/// @throws Error naming `where` and the value for a name that is not a camera-motion method.
[[nodiscard]] inline GmcMethod parse_gmc_method(std::string_view s,
                                                const SourceLocation& where = {"", 0, "gmc_method"}) {
  for (int i = 0; i < static_cast<int>(std::size(kGmcNames)); ++i)
    if (s == kGmcNames[i]) return static_cast<GmcMethod>(i);
  throw make_error(where, "geotrack implements sparseOptFlow, none and registrar", std::string(s));
}

/// Tracking settings (`tracker:`): the active tracker and every tracker's parameters. Defaults:
/// each method's paper (BoT-SORT/ByteTrack as the paper ran them, OC-SORT's release); FastTracker
/// and TrackTrack take geo-trax 1.1's values (their papers do not list every parameter).
struct TrackerConfig {
  TrackerKind active = TrackerKind::botsort;  ///< the tracker that runs; default BoT-SORT (the paper)
  tracking::TrackerOptions botsort{};         ///< paper defaults (Ultralytics 8.0.x)
  tracking::TrackerOptions bytetrack{};
  GmcMethod gmc_method = GmcMethod::sparse_opt_flow;  ///< BoT-SORT's camera motion; default sparseOptFlow (paper)
  tracking::OcSortOptions ocsort{};
  tracking::OcSortOptions deepocsort{};
  GmcMethod deepocsort_gmc = GmcMethod::registrar;  ///< Deep OC-SORT's CMC; default registrar (the stabilisation)
  bool deepocsort_reid = false;                     ///< with_reid: embeddings required (--embeddings)
  tracking::FastTrackerOptions fasttrack{};
  tracking::TrackTrackOptions tracktrack{};
  GmcMethod tracktrack_gmc = GmcMethod::sparse_opt_flow;  ///< TrackTrack's CMC; default sparseOptFlow (geo-trax's)
  bool tracktrack_reid = false;

  [[nodiscard]] const tracking::TrackerOptions& active_options() const {
    return active == TrackerKind::bytetrack ? bytetrack : botsort;
  }
  /// The active tracker's lost-track buffer (frames): the gap limit of the interpolation.
  [[nodiscard]] int active_buffer() const {
    switch (active) {
      case TrackerKind::ocsort:
        return ocsort.max_age;
      case TrackerKind::deepocsort:
        return deepocsort.max_age;
      case TrackerKind::fasttrack:
        return fasttrack.track_buffer;
      case TrackerKind::tracktrack:
        return tracktrack.track_buffer;
      default:
        return active_options().track_buffer;
    }
  }
  /// The camera-motion method of the active tracker (none for those without).
  [[nodiscard]] GmcMethod active_gmc() const {
    switch (active) {
      case TrackerKind::botsort:
        return gmc_method;
      case TrackerKind::deepocsort:
        return deepocsort_gmc;
      case TrackerKind::tracktrack:
        return tracktrack_gmc;
      default:
        return GmcMethod::none;
    }
  }
  /// The active tracker's camera motion, for the trackers that have one (`--gmc`); the others ignore it.
  void set_active_gmc(GmcMethod g) {
    if (active == TrackerKind::deepocsort)
      deepocsort_gmc = g;
    else if (active == TrackerKind::tracktrack)
      tracktrack_gmc = g;
    else
      gmc_method = g;
  }
  /// True when the active tracker reads appearance embeddings.
  [[nodiscard]] bool active_uses_reid() const {
    return (active == TrackerKind::deepocsort && deepocsort_reid) ||
           (active == TrackerKind::tracktrack && tracktrack_reid);
  }
};

/// @throws Error naming the key for out-of-range values.
inline void validate(const TrackerConfig& t, const std::string& /*file*/) {
  tracking::validate(t.botsort), tracking::validate(t.bytetrack), tracking::validate(t.ocsort);
  tracking::validate(t.deepocsort), tracking::validate(t.fasttrack), tracking::validate(t.tracktrack);
}

namespace detail {
/// OC-SORT keys: geo-trax names onto the paper's parameters (match_thresh is a 1 - IoU cost).
inline void read_ocsort(const YAML::Node& n, tracking::OcSortOptions& o, const std::string& w, const std::string& f) {
  read(n, "track_high_thresh", o.det_thresh, w, f);
  read(n, "track_low_thresh", o.low_thresh, w, f);
  read(n, "new_track_thresh", o.new_track_thresh, w, f);
  read(n, "track_buffer", o.max_age, w, f);
  if (n["match_thresh"] && !n["match_thresh"].IsNull()) {
    double m = 0;
    read(n, "match_thresh", m, w, f);
    o.iou_threshold = 1 - m;
  }
  read(n, "fuse_score", o.fuse_score, w, f);
  read(n, "delta_t", o.delta_t, w, f);
  read(n, "inertia", o.inertia, w, f);
  read(n, "use_byte", o.use_byte, w, f);
  read(n, "min_hits", o.min_hits, w, f);
  read(n, "alpha_fixed_emb", o.alpha_fixed_emb, w, f);
  read(n, "proximity_thresh", o.proximity_thresh, w, f);
  read(n, "appearance_thresh", o.appearance_thresh, w, f);
}
}  // namespace detail

/// Reads the `tracker:` section (keys already checked against the schema).
/// @throws Error naming file, line and key for a wrong type.
inline void read_tracking_yaml(const YAML::Node& n, TrackerConfig& t, const std::string& file) {
  using detail::read;
  const std::string s = "tracker";
  detail::read_enum(n, "active", t.active, s, file, parse_tracker_kind);
  // The five thresholds BoT-SORT, ByteTrack, FastTracker and TrackTrack share (geo-trax's names).
  const auto thresholds = [&](const YAML::Node& b, auto& o, const std::string& w) {
    read(b, "track_high_thresh", o.track_high_thresh, w, file);
    read(b, "track_low_thresh", o.track_low_thresh, w, file);
    read(b, "new_track_thresh", o.new_track_thresh, w, file);
    read(b, "track_buffer", o.track_buffer, w, file);
    read(b, "match_thresh", o.match_thresh, w, file);
  };
  const auto basic = [&](const YAML::Node& b, tracking::TrackerOptions& o, const std::string& w) {
    if (!b || !b.IsMap()) return;
    thresholds(b, o, w);
    read(b, "fuse_score", o.fuse_score, w, file);
  };
  const auto no_reid = [&](const YAML::Node& b, const std::string& w) {
    bool reid = false;
    read(b, "with_reid", reid, w, file);
    if (reid)
      throw make_error({file, b["with_reid"].Mark().line + 1, w + ".with_reid"},
                       "ReID is not supported by this tracker in geotrack", "true");
  };
  if (const auto b = n["botsort"]; b && b.IsMap()) {
    basic(b, t.botsort, s + ".botsort");
    detail::read_enum(b, "gmc_method", t.gmc_method, s + ".botsort", file, parse_gmc_method);
    no_reid(b, s + ".botsort");
  }
  if (const auto b = n["bytetrack"]; b && b.IsMap()) basic(b, t.bytetrack, s + ".bytetrack");
  if (const auto b = n["ocsort"]; b && b.IsMap()) detail::read_ocsort(b, t.ocsort, s + ".ocsort", file);
  if (const auto b = n["deepocsort"]; b && b.IsMap()) {
    detail::read_ocsort(b, t.deepocsort, s + ".deepocsort", file);
    detail::read_enum(b, "gmc_method", t.deepocsort_gmc, s + ".deepocsort", file, parse_gmc_method);
    read(b, "with_reid", t.deepocsort_reid, s + ".deepocsort", file);
  }
  if (const auto b = n["fasttrack"]; b && b.IsMap()) {
    const std::string w = s + ".fasttrack";
    auto& o = t.fasttrack;
    thresholds(b, o, w);
    read(b, "fuse_score", o.fuse_score, w, file);
    read(b, "reset_velocity_offset_occ", o.reset_velocity_offset_occ, w, file);
    read(b, "reset_pos_offset_occ", o.reset_pos_offset_occ, w, file);
    read(b, "enlarge_bbox_occ", o.enlarge_bbox_occ, w, file);
    read(b, "dampen_motion_occ", o.dampen_motion_occ, w, file);
    read(b, "active_occ_to_lost_thresh", o.active_occ_to_lost_thresh, w, file);
    read(b, "occ_cover_thresh", o.occ_cover_thresh, w, file);
    read(b, "occ_reappear_window", o.occ_reappear_window, w, file);
    read(b, "init_iou_suppress", o.init_iou_suppress, w, file);
  }
  if (const auto b = n["tracktrack"]; b && b.IsMap()) {
    const std::string w = s + ".tracktrack";
    auto& o = t.tracktrack;
    thresholds(b, o, w);
    read(b, "lost_match_thr", o.lost_match_thr, w, file);
    read(b, "iou_weight", o.iou_weight, w, file);
    read(b, "reid_weight", o.reid_weight, w, file);
    read(b, "conf_weight", o.conf_weight, w, file);
    read(b, "angle_weight", o.angle_weight, w, file);
    read(b, "penalty_p", o.penalty_p, w, file);
    read(b, "penalty_q", o.penalty_q, w, file);
    read(b, "reduce_step", o.reduce_step, w, file);
    read(b, "tai_thr", o.tai_thr, w, file);
    read(b, "min_track_len", o.min_track_len, w, file);
    detail::read_enum(b, "gmc_method", t.tracktrack_gmc, w, file, parse_gmc_method);
    read(b, "with_reid", t.tracktrack_reid, w, file);
  }
}

/// Prints the `tracker:` section with geo-trax's key names.
inline void emit_tracking_yaml(YAML::Emitter& y, const TrackerConfig& c) {
  const auto kv = [&y](const char* k, const auto& v) { y << YAML::Key << k << YAML::Value << v; };
  const auto basic = [&](const char* name, const tracking::TrackerOptions& o) {
    kv("tracker_type", std::string(name));
    kv("track_high_thresh", o.track_high_thresh), kv("track_low_thresh", o.track_low_thresh);
    kv("new_track_thresh", o.new_track_thresh), kv("track_buffer", o.track_buffer);
    kv("match_thresh", o.match_thresh), kv("fuse_score", o.fuse_score);
  };
  const auto ocsort = [&](const char* name, const tracking::OcSortOptions& o) {
    kv("tracker_type", std::string(name));
    kv("track_high_thresh", o.det_thresh), kv("track_low_thresh", o.low_thresh),
        kv("new_track_thresh", o.new_track_thresh);
    kv("track_buffer", o.max_age), kv("match_thresh", 1 - o.iou_threshold), kv("fuse_score", o.fuse_score);
    kv("delta_t", o.delta_t), kv("inertia", o.inertia), kv("use_byte", o.use_byte), kv("min_hits", o.min_hits);
  };
  y << YAML::Key << "tracker" << YAML::Value << YAML::BeginMap;
  kv("active", std::string(to_string(c.active)));
  y << YAML::Key << "botsort" << YAML::Value << YAML::BeginMap;
  basic("botsort", c.botsort);
  kv("gmc_method", std::string(to_string(c.gmc_method))), kv("with_reid", false);
  y << YAML::EndMap << YAML::Key << "bytetrack" << YAML::Value << YAML::BeginMap;
  basic("bytetrack", c.bytetrack);
  y << YAML::EndMap << YAML::Key << "ocsort" << YAML::Value << YAML::BeginMap;
  ocsort("ocsort", c.ocsort);
  y << YAML::EndMap << YAML::Key << "deepocsort" << YAML::Value << YAML::BeginMap;
  ocsort("deepocsort", c.deepocsort);
  kv("gmc_method", std::string(to_string(c.deepocsort_gmc))), kv("with_reid", c.deepocsort_reid);
  kv("proximity_thresh", c.deepocsort.proximity_thresh), kv("appearance_thresh", c.deepocsort.appearance_thresh);
  kv("alpha_fixed_emb", c.deepocsort.alpha_fixed_emb);
  const auto& f = c.fasttrack;
  y << YAML::EndMap << YAML::Key << "fasttrack" << YAML::Value << YAML::BeginMap;
  kv("tracker_type", std::string("fasttrack"));
  kv("track_high_thresh", f.track_high_thresh), kv("track_low_thresh", f.track_low_thresh),
      kv("new_track_thresh", f.new_track_thresh);
  kv("track_buffer", f.track_buffer), kv("match_thresh", f.match_thresh), kv("fuse_score", f.fuse_score);
  kv("reset_velocity_offset_occ", f.reset_velocity_offset_occ), kv("reset_pos_offset_occ", f.reset_pos_offset_occ);
  kv("enlarge_bbox_occ", f.enlarge_bbox_occ), kv("dampen_motion_occ", f.dampen_motion_occ);
  kv("active_occ_to_lost_thresh", f.active_occ_to_lost_thresh), kv("occ_cover_thresh", f.occ_cover_thresh);
  kv("occ_reappear_window", f.occ_reappear_window), kv("init_iou_suppress", f.init_iou_suppress);
  const auto& t = c.tracktrack;
  y << YAML::EndMap << YAML::Key << "tracktrack" << YAML::Value << YAML::BeginMap;
  kv("tracker_type", std::string("tracktrack"));
  kv("track_high_thresh", t.track_high_thresh), kv("track_low_thresh", t.track_low_thresh),
      kv("new_track_thresh", t.new_track_thresh);
  kv("track_buffer", t.track_buffer), kv("match_thresh", t.match_thresh), kv("lost_match_thr", t.lost_match_thr);
  kv("iou_weight", t.iou_weight), kv("reid_weight", t.reid_weight), kv("conf_weight", t.conf_weight),
      kv("angle_weight", t.angle_weight);
  kv("penalty_p", t.penalty_p), kv("penalty_q", t.penalty_q), kv("reduce_step", t.reduce_step);
  kv("tai_thr", t.tai_thr), kv("min_track_len", t.min_track_len);
  kv("gmc_method", std::string(to_string(c.tracktrack_gmc))), kv("with_reid", c.tracktrack_reid);
  y << YAML::EndMap << YAML::EndMap;
}

/// What the pipeline knows of a frame, for a tracker chosen at run time.
struct TrackerInput {
  const cv::Mat* image = nullptr;
  FrameIndex frame = 0;
  Homography ref_from_cur = Homography::Identity();
  TrackerInput() = default;
  explicit TrackerInput(const pipeline::GmcFrame& f) : image(&f.image), frame(f.frame), ref_from_cur(f.ref_from_cur) {}
};

/// One of the six trackers, chosen at run time (tracking::Tracker; the pipeline feeds it the
/// frame, its index and its registration, and it passes each policy what it reads). Embeddings,
/// when given, are looked up by the 0-based frame index.
class AnyTracker {
 public:
  using Input = TrackerInput;
  using Options = TrackerConfig;

  /// @param external_warps true: no camera-motion policy (the caller passes warps to update).
  /// @throws Error for an invalid configuration, or ReID without embeddings.
  /// A deferred template (docs/architecture.md, "Compile cost"): the six trackers are instantiated
  /// only where a tracker is made.
  template <class = void>
  explicit AnyTracker(const TrackerConfig& cfg, tracking::EmbeddingTable embeddings = {}, bool external_warps = false)
      : kind_(cfg.active), name_(to_string(cfg.active)) {
    validate(cfg, "");
    const GmcMethod gmc = external_warps ? GmcMethod::none : cfg.active_gmc();
    if (cfg.active_uses_reid() && embeddings.frames().empty())
      throw make_error({"", 0, "tracker." + name_ + ".with_reid"}, "needs appearance embeddings (--embeddings FILE)",
                       "true");
    using namespace tracking;
    switch (cfg.active) {
      case TrackerKind::botsort:
        if (gmc == GmcMethod::sparse_opt_flow)
          impl_ = make<BotSort<SparseOptFlowGmc>>(cfg.botsort);
        else if (gmc == GmcMethod::registrar)
          impl_ = make<BotSort<RegistrarGmc>>(cfg.botsort);
        else
          impl_ = make<BotSort<NoGmc>>(cfg.botsort);
        break;
      case TrackerKind::bytetrack:
        impl_ = make<ByteTrack>(cfg.bytetrack);
        break;
      case TrackerKind::ocsort:
        impl_ = make<OcSort>(cfg.ocsort);
        break;
      case TrackerKind::deepocsort:
        impl_ = make_appearance<DeepOcSort>(gmc, cfg.deepocsort, embeddings);
        break;
      case TrackerKind::fasttrack:
        impl_ = make<FastTracker<NoGmc>>(cfg.fasttrack);
        break;
      case TrackerKind::tracktrack:
        impl_ = make_appearance<TrackTrack>(gmc, cfg.tracktrack, embeddings);
        break;
    }
  }

  /// One frame from the pipeline (nullptr: no camera-motion input, no embeddings).
  std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const Input* in) {
    return impl_->update(d, in);
  }
  /// One frame with an external warp; embeddings of `frame` when >= 0.
  std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const tracking::Affine2& warp,
                                                FrameIndex frame = -1) {
    return impl_->update_warp(d, warp, frame);
  }
  /// A frame without detections (extraction.detect_every): the tracker coasts (each tracker's
  /// `coast`, docs/tracking.md).
  std::span<const tracking::TrackOutput> coast(const Input* in) { return impl_->coast(in); }
  void reset() { impl_->reset(); }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] TrackerKind kind() const noexcept { return kind_; }
  /// The tracker's whole state (a checkpoint; every tracker of the program has one).
  void save_state(ArchiveWriter& a) const { impl_->save_state(a); }
  /// Restores what save_state wrote. @throws Error for a truncated or foreign archive.
  void load_state(ArchiveReader& a) { impl_->load_state(a); }

 private:
  /// Trackers whose appearance comes from a file of embeddings (keyed by frame index).
  template <class T>
  static constexpr bool kFileEmbeddings = [] {
    if constexpr (tracking::AppearanceTracker<T>)
      return std::is_same_v<typename T::EmbedderInput, FrameIndex>;
    else
      return false;
  }();
  struct Base {
    virtual ~Base() = default;
    virtual std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const Input* in) = 0;
    virtual std::span<const tracking::TrackOutput> update_warp(std::span<const Detection> d, const tracking::Affine2& w,
                                                               FrameIndex k) = 0;
    virtual std::span<const tracking::TrackOutput> coast(const Input* in) = 0;
    virtual void reset() = 0;
    virtual void save_state(ArchiveWriter& a) const = 0;
    virtual void load_state(ArchiveReader& a) = 0;
  };
  template <class T>
  struct Impl final : Base {
    T t;
    tracking::EmbeddingTable emb;
    template <class... A>
    explicit Impl(A&&... a) : t(std::forward<A>(a)...) {}
    /// The tracker's own camera-motion input within the pipeline's.
    static const typename T::Input* gmc_input(const Input* in) {
      using G = typename T::Input;
      if (in == nullptr) return nullptr;
      if constexpr (std::is_same_v<G, cv::Mat>)
        return in->image;
      else if constexpr (std::is_same_v<G, FrameIndex>)
        return &in->frame;
      else if constexpr (std::is_same_v<G, Homography>)
        return &in->ref_from_cur;
      else
        return nullptr;
    }
    std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const Input* in) override {
      if constexpr (kFileEmbeddings<T>) {
        if (in != nullptr) return t.update(d, gmc_input(in), &in->frame);
      }
      return t.update(d, gmc_input(in));
    }
    std::span<const tracking::TrackOutput> coast(const Input* in) override { return t.coast(gmc_input(in)); }
    std::span<const tracking::TrackOutput> update_warp(std::span<const Detection> d, const tracking::Affine2& w,
                                                       FrameIndex k) override {
      if constexpr (kFileEmbeddings<T>) {
        if (k >= 0) {
          tracking::Embeddings e;
          t.embedder().embed(k, d, e);
          return t.update(d, w, e);
        }
      }
      (void)k;
      return t.update(d, w);
    }
    void reset() override { t.reset(); }
    static_assert(
        requires(const T& c, T& m, ArchiveWriter& w, ArchiveReader& r) {
          c.save_state(w);
          m.load_state(r);
        },
        "every tracker of the program can be checkpointed (extract --checkpoint-every)");
    void save_state(ArchiveWriter& a) const override { t.save_state(a); }
    void load_state(ArchiveReader& a) override { t.load_state(a); }
  };
  template <class T, class... A>
  static std::unique_ptr<Base> make(A&&... a) {
    return std::make_unique<Impl<T>>(std::forward<A>(a)...);
  }
  /// Deep OC-SORT or TrackTrack with the camera-motion policy `gmc` and embeddings from a file.
  template <template <class, class> class TTracker, class TOptions>
  static std::unique_ptr<Base> make_appearance(GmcMethod gmc, const TOptions& o, const tracking::EmbeddingTable& e) {
    using tracking::EmbeddingTable;
    switch (gmc) {
      case GmcMethod::sparse_opt_flow:
        return make<TTracker<tracking::SparseOptFlowGmc, EmbeddingTable>>(o, tracking::SparseOptFlowGmc{}, e);
      case GmcMethod::registrar:
        return make<TTracker<tracking::RegistrarGmc, EmbeddingTable>>(o, tracking::RegistrarGmc{}, e);
      default:
        return make<TTracker<tracking::NoGmc, EmbeddingTable>>(o, tracking::NoGmc{}, e);
    }
  }

  TrackerKind kind_;
  std::string name_;
  std::unique_ptr<Base> impl_;
};

/// The tracker `cfg` names (the run-time choice, beside registration::make_registrar).
/// @throws Error for an invalid configuration, or ReID without embeddings.
template <class = void>  // deferred (docs/architecture.md, "Compile cost")
[[nodiscard]] AnyTracker make_tracker(const TrackerConfig& cfg, tracking::EmbeddingTable embeddings = {}) {
  return AnyTracker(cfg, std::move(embeddings));
}

}  // namespace geotrack::app
