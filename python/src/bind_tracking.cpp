// SPDX-License-Identifier: MIT
/// @file Bindings of multi-object tracking (paper §3.3): geotrack.TrackerConfig (the six trackers'
/// typed options, TrackerKind, GmcMethod), geotrack.BotSort and geotrack.ByteTrack frame by frame
/// (with BoT-SORT's own sparse optical flow), geotrack.Tracker (any of the six trackers, frame by
/// frame) and geotrack.track over a whole sequence (the rows of `geotrack track`, through the
/// application layer's geotrack/app/track.hpp).
#include <mutex>
#include <variant>

#include "common.hpp"
#include "config_class.hpp"
#include "geotrack/app/track.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/tracking/embedding_file.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"

namespace geotrack::python {

namespace {

using app::SharedTrackerOptions;
using app::TrackerConfig;

/// The tracker settings of a call: `config` (None, a TrackerConfig, a preset name, a YAML path,
/// or a mapping: a pipeline configuration's `tracker:` section or an Ultralytics-style tracker
/// mapping), then the keyword arguments: the options shared by the trackers (track_buffer,
/// match_thresh, ...: SharedTrackerOptions, set in every tracker that has them), then the fields
/// of TrackerConfig (botsort=..., gmc_method=...). `tracker` (unset = the configuration's) picks
/// the tracker.
app::TrackSettings tracker_settings(const py::object& config, const py::kwargs& kwargs, const std::string& fn,
                                    std::optional<app::TrackerKind> tracker, bool allow_tracker) {
  py::dict shared, own;
  for (const auto& [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (key == "tracker" || key == "gmc")
      throw py::type_error(fn + "() got an unexpected keyword argument '" + key + "'" +
                           (allow_tracker ? " (the tracker is the tracker argument)" : ""));
    if (ConfigClass<SharedTrackerOptions>::has_field(key)) {
      shared[k] = v;
    } else if (ConfigClass<TrackerConfig>::has_field(key)) {
      own[k] = v;
    } else {
      std::string valid;
      for (const auto& n : ConfigClass<SharedTrackerOptions>::field_names()) valid += (valid.empty() ? "" : ", ") + n;
      for (const auto& n : ConfigClass<TrackerConfig>::field_names())
        if (n != "tracker") valid += ", " + n;
      throw py::type_error(fn + "() got an unexpected keyword argument '" + key + "' (options: " + valid + ")");
    }
  }
  SharedTrackerOptions o;
  ConfigClass<SharedTrackerOptions>::set_fields(o, py::reinterpret_borrow<py::kwargs>(shared), fn);
  o.tracker = tracker;
  app::TrackSettings a;
  if (py::isinstance<TrackerConfig>(config)) {
    a.cfg = config.cast<TrackerConfig>();
    app::apply_shared_tracker_options(a.cfg, o);
  } else {
    if (is_path(config)) {
      a.config = path_text(config, "config");
      app::apply_tracker_config_file(a.config, a, o);
    } else if (!config.is_none()) {
      if (!py::isinstance<py::dict>(config) && !py::hasattr(config, "items"))
        throw py::type_error("config: expected None, a TrackerConfig, a preset name, a YAML path or a mapping, got " +
                             type_name(config));
      app::apply_tracker_yaml(to_yaml(config), "<config dict>", a, o);
    }
    app::apply_tracker_overrides(a, o);
  }
  ConfigClass<TrackerConfig>::set_fields(a.cfg, py::reinterpret_borrow<py::kwargs>(own), fn);
  app::validate(a.cfg, a.config);
  return a;
}

/// The tracker argument: None (the configuration's), a TrackerKind or its name.
std::optional<app::TrackerKind> tracker_argument(const py::object& tracker) {
  if (tracker.is_none()) return std::nullopt;
  return enum_argument<app::TrackerKind>(tracker, "tracker");
}

/// (K, 8) x1, y1, x2, y2, id, score, class, det_index: the Ultralytics tracker's columns.
py::array_t<double> track_rows(std::span<const tracking::TrackOutput> rows) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), py::ssize_t{8}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto b = rows[i].box.xyxy();
    const auto r = static_cast<py::ssize_t>(i);
    m(r, 0) = b.x1, m(r, 1) = b.y1, m(r, 2) = b.x2, m(r, 3) = b.y2;
    m(r, 4) = static_cast<double>(rows[i].id), m(r, 5) = rows[i].score, m(r, 6) = rows[i].class_id;
    m(r, 7) = static_cast<double>(rows[i].det_index);
  }
  return a;
}

/// A tracker for frame-by-frame use from Python.
template <class... TTrackers>
class PyTracker {
 public:
  template <class T>
  explicit PyTracker(T t) : impl_(std::move(t)) {}

  py::array_t<double> update(const py::object& dets, const py::object& frame, const py::object& warp) {
    const Detections d = detections_from(dets, "dets");
    const bool image = py::isinstance<py::array>(frame) && py::reinterpret_borrow<py::array>(frame).ndim() >= 2;
    if (!image && !PyIndex_Check(frame.ptr()))
      throw py::type_error("frame: expected the 0-based frame index (int) or the frame image (uint8 array), got " +
                           type_name(frame));
    const cv::Mat img = image ? image_view(frame, "frame") : cv::Mat();
    const std::optional<tracking::Affine2> w = warp.is_none() ? std::nullopt : std::optional(warp_from(warp, "warp"));
    std::span<const tracking::TrackOutput> out;
    std::vector<tracking::TrackOutput> copy;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      std::visit(
          [&](auto& t) {
            using T = std::decay_t<decltype(t)>;
            if constexpr (std::is_same_v<T, app::AnyTracker>) {
              out = t.update(d, w ? *w : tracking::identity_warp());
            } else if (w) {
              out = t.update(d, *w);
            } else if constexpr (std::is_same_v<typename T::Input, cv::Mat>) {
              if (img.empty())
                throw make_error({"", 0, "frame"}, "BoT-SORT with gmc='sparseOptFlow' needs the frame image");
              out = t.update(d, &img);
            } else {
              out = t.update(d, nullptr);
            }
          },
          impl_);
      copy.assign(out.begin(), out.end());
    }
    return track_rows(copy);
  }
  void reset() {
    std::lock_guard lock(mutex_);
    std::visit([](auto& t) { t.reset(); }, impl_);
  }
  [[nodiscard]] std::int64_t frames_processed() {
    std::lock_guard lock(mutex_);
    return std::visit([](auto& t) { return t.frames_processed(); }, impl_);
  }

 private:
  std::variant<TTrackers...> impl_;
  std::mutex mutex_;
};

using PyBotSort = PyTracker<tracking::BotSort<tracking::NoGmc>, tracking::BotSort<tracking::SparseOptFlowGmc>>;
using PyByteTrack = PyTracker<tracking::ByteTrack>;
using PyAnyTracker = PyTracker<app::AnyTracker>;

/// Warps per 0-based frame from None, a warp file (1-based frames, as --warps), a mapping
/// {frame: (2, 3)} or an (F, 2, 3) / (F, 3, 3) array indexed by frame.
std::optional<tracking::ExternalWarps> warps_from(const py::object& warps) {
  if (warps.is_none()) return std::nullopt;
  if (is_path(warps)) return tracking::ExternalWarps(io::read_warps(path_text(warps, "warps")));
  std::map<FrameIndex, tracking::Affine2> out;
  if (py::isinstance<py::dict>(warps)) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(warps)) {
      if (!PyIndex_Check(k.ptr()))
        throw py::type_error("warps: keys must be 0-based frame indices (int), got " + type_name(k));
      out[k.cast<FrameIndex>()] = warp_from(v, ("warps[" + std::string(py::str(k)) + "]").c_str());
    }
    return tracking::ExternalWarps(std::move(out));
  }
  const auto a = float_array(warps, "warps");
  if (a.ndim() != 3 || a.shape(2) != 3 || (a.shape(1) != 2 && a.shape(1) != 3))
    throw py::value_error("warps: expected an (F, 2, 3) or (F, 3, 3) array indexed by 0-based frame, got shape " +
                          shape_text(a));
  const auto r = a.unchecked<3>();
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    tracking::Affine2 w;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) w(i, j) = r(k, i, j);
    out[k] = w;
  }
  return tracking::ExternalWarps(std::move(out));
}

/// The rows of `geotrack track`: (M, 8) frame (1-based), id, x, y, w, h (top-left, size; the
/// Kalman box, px), score, class.
py::array_t<double> mot_rows(const std::vector<io::MotTrackRow>& rows) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), py::ssize_t{8}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const BoxTlwh b = rows[i].box.tlwh();
    const auto r = static_cast<py::ssize_t>(i);
    m(r, 0) = static_cast<double>(rows[i].frame + 1), m(r, 1) = static_cast<double>(rows[i].id);
    m(r, 2) = b.x, m(r, 3) = b.y, m(r, 4) = b.w, m(r, 5) = b.h, m(r, 6) = rows[i].score, m(r, 7) = rows[i].class_id;
  }
  return a;
}

}  // namespace

void bind_tracker_config(py::module_& m) {
  using app::TrackerKind, app::GmcMethod;
  bind_enum<TrackerKind>(m, "TrackerKind",
                         {TrackerKind::botsort, TrackerKind::bytetrack, TrackerKind::ocsort, TrackerKind::deepocsort,
                          TrackerKind::fasttrack, TrackerKind::tracktrack},
                         "The tracker: botsort, bytetrack, ocsort, deepocsort, fasttrack or tracktrack "
                         "(docs/tracking.md).");
  bind_enum<GmcMethod>(m, "GmcMethod", {GmcMethod::sparse_opt_flow, GmcMethod::none, GmcMethod::registrar},
                       "A tracker's camera-motion compensation: sparseOptFlow (sparse optical flow on the frames), "
                       "none, or registrar (the registration's homographies).");

  using T = tracking::TrackerOptions;
  ConfigClass<T>(m, "BotSortOptions",
                 "The options of BoT-SORT and ByteTrack (Ultralytics 8.0.x; defaults: the paper's). Also "
                 "TrackerConfig.bytetrack.")
      .field("track_high_thresh", &T::track_high_thresh,
             "First-association detections: score > this, in [0, 1]; default 0.5.")
      .field("track_low_thresh", &T::track_low_thresh,
             "Second-association detections: low < score < high, in [0, 1]; default 0.1.")
      .field("new_track_thresh", &T::new_track_thresh, "A new track needs score >= this, in [0, 1]; default 0.6.")
      .field("match_thresh", &T::match_thresh,
             "Cost limit of the first association (1 - IoU*score), (0, 1]; default 0.8.")
      .field("second_match_thresh", &T::second_match_thresh,
             "Cost limit of the second association (1 - IoU), (0, 1]; default 0.5.")
      .field("unconfirmed_match_thresh", &T::unconfirmed_match_thresh,
             "Cost limit for unconfirmed tracks (fused), (0, 1]; default 0.7.")
      .field("duplicate_iou_distance", &T::duplicate_iou_distance,
             "Tracked/lost pairs with 1 - IoU below this are duplicates, [0, 1]; default 0.15.")
      .field("track_buffer", &T::track_buffer, "Frames a lost track is kept (at 30 fps), >= 0; default 30.")
      .field("frame_rate", &T::frame_rate,
             "Video rate (fps), (0, 1e6]; max_time_lost = int(rate / 30 * buffer); default 30.")
      .field("fuse_score", &T::fuse_score, "First/unconfirmed costs 1 - IoU*score (8.0.x: always on); default True.")
      .field("update_on_empty_frame", &T::update_on_empty_frame,
             "Run the update on frames without detections (Ultralytics >= mid-2025; default False = 8.0.x).");

  using O = tracking::OcSortOptions;
  ConfigClass<O>(m, "OcSortOptions", "The options of OC-SORT and Deep OC-SORT (defaults: OC-SORT's release).")
      .field("det_thresh", &O::det_thresh,
             "High detections: score > this, [0, 1] (YAML track_high_thresh); default 0.6.")
      .field("low_thresh", &O::low_thresh,
             "BYTE second association: low < score < det_thresh, [0, 1] (track_low_thresh); default 0.1.")
      .field("new_track_thresh", &O::new_track_thresh,
             "A new track also needs score >= this, [0, 1]; 0 = every unmatched high detection; default 0.")
      .field("max_age", &O::max_age, "Frames a track survives without a match, >= 0 (track_buffer); default 30.")
      .field("min_hits", &O::min_hits, "Consecutive matches before a track is reported, >= 0; default 3.")
      .field("iou_threshold", &O::iou_threshold,
             "Minimum IoU of a match, (0, 1] (YAML: 1 - match_thresh); default 0.3.")
      .field("delta_t", &O::delta_t, "Frames back for the velocity direction (momentum), >= 1; default 3.")
      .field("inertia", &O::inertia, "Weight of the direction-consistency term, [0, 1]; default 0.2.")
      .field("use_byte", &O::use_byte, "BYTE-style association of low-score detections; default False.")
      .field("fuse_score", &O::fuse_score,
             "First association gain IoU * score instead of IoU (geo-trax key); default False.")
      .field("alpha_fixed_emb", &O::alpha_fixed_emb,
             "Deep OC-SORT: EMA factor of a track's embedding at the detection threshold, [0, 1]; default 0.95.")
      .field("appearance_weight", &O::appearance_weight,
             "Deep OC-SORT: base weight of the cosine similarity in the gain, >= 0; default 0.75.")
      .field("aw_epsilon", &O::aw_epsilon,
             "Deep OC-SORT: adaptive weighting, cap of the top-1 minus top-2 similarity, >= 0; 0 = off; default 0.5.")
      .field("proximity_thresh", &O::proximity_thresh,
             "Deep OC-SORT: appearance counts only for pairs with IoU >= this, [0, 1]; default 0.")
      .field("appearance_thresh", &O::appearance_thresh,
             "Deep OC-SORT: appearance counts only for similarities >= this, [-1, 1]; default -1.");

  using F = tracking::FastTrackerOptions;
  ConfigClass<F>(m, "FastTrackerOptions", "The options of FastTracker (defaults: geo-trax 1.1's).")
      .field("track_high_thresh", &F::track_high_thresh, "First association: score > this, [0, 1]; default 0.25.")
      .field("track_low_thresh", &F::track_low_thresh, "Second association: low < score <= high, [0, 1]; default 0.1.")
      .field("new_track_thresh", &F::new_track_thresh, "A new track needs score >= this, [0, 1]; default 0.25.")
      .field("track_buffer", &F::track_buffer, "Frames a lost track is kept (at 30 fps), >= 0; default 30.")
      .field("frame_rate", &F::frame_rate, "fps > 0; max_time_lost = int(rate / 30 * buffer); default 30.")
      .field("match_thresh", &F::match_thresh,
             "Cost limit of the first association (1 - IoU [* score]), (0, 1]; default 0.8.")
      .field("second_match_thresh", &F::second_match_thresh,
             "Cost limit of the low-score association (1 - IoU), (0, 1]; default 0.5.")
      .field("unconfirmed_match_thresh", &F::unconfirmed_match_thresh,
             "Cost limit for unconfirmed tracks, (0, 1]; default 0.7.")
      .field("fuse_score", &F::fuse_score, "First/unconfirmed costs 1 - IoU * score; default True.")
      .field("reset_velocity_offset_occ", &F::reset_velocity_offset_occ,
             "At occlusion onset the velocity is restored from this many updates back, >= 0; default 5.")
      .field("reset_pos_offset_occ", &F::reset_pos_offset_occ,
             "... and the position from this many updates back (extrapolated to now), >= 0; default 3.")
      .field("enlarge_bbox_occ", &F::enlarge_bbox_occ, "One-shot height scale at occlusion onset, >= 1; default 1.1.")
      .field("dampen_motion_occ", &F::dampen_motion_occ,
             "Velocity factor per frame while occluded, [0, 1]; default 0.5.")
      .field("active_occ_to_lost_thresh", &F::active_occ_to_lost_thresh,
             "Occluded frames before the track is lost, >= 1; default 10.")
      .field("occ_cover_thresh", &F::occ_cover_thresh,
             "Fraction of a track's area covered by a matched track = occluded, (0, 1]; default 0.7.")
      .field("occ_reappear_window", &F::occ_reappear_window,
             "Frames a lost track that was occluded stays re-findable, >= 1; default 40.")
      .field("init_iou_suppress", &F::init_iou_suppress,
             "No new track at IoU >= this with an active track, (0, 1]; 1 = off; default 0.7.")
      .field("duplicate_iou_distance", &F::duplicate_iou_distance,
             "Tracked/lost pairs closer than this (1 - IoU) are duplicates, [0, 1]; default 0.15.");

  using K = tracking::TrackTrackOptions;
  ConfigClass<K>(m, "TrackTrackOptions", "The options of TrackTrack (defaults: geo-trax 1.1's).")
      .field("track_high_thresh", &K::track_high_thresh, "High detections: score >= this, [0, 1]; default 0.6.")
      .field("track_low_thresh", &K::track_low_thresh,
             "Low detections: low <= score < high (penalty p), [0, 1]; default 0.25.")
      .field("new_track_thresh", &K::new_track_thresh,
             "Track-aware initialisation needs score >= this, [0, 1]; default 0.7.")
      .field("track_buffer", &K::track_buffer, "Frames a lost track is kept (at 30 fps), >= 0; default 30.")
      .field("frame_rate", &K::frame_rate, "fps > 0; default 30.")
      .field("match_thresh", &K::match_thresh, "Initial cost gate of the iterative assignment, (0, 2]; default 0.7.")
      .field("lost_match_thr", &K::lost_match_thr,
             "Relaxed gate of a second pass for still-lost tracks; 0 = no second pass; default 0.")
      .field("iou_weight", &K::iou_weight, "Weight of 1 - HMIoU, >= 0; default 0.5.")
      .field("reid_weight", &K::reid_weight,
             "Weight of the cosine distance (1 - HMIoU without embeddings), >= 0; default 0.5.")
      .field("conf_weight", &K::conf_weight,
             "Weight of |predicted track confidence - detection score|, >= 0; default 0.1.")
      .field("angle_weight", &K::angle_weight, "Weight of the corner-angle distance, >= 0; default 0.05.")
      .field("penalty_p", &K::penalty_p, "Added cost of a low-score detection, >= 0; default 0.2.")
      .field("penalty_q", &K::penalty_q, "Added cost of an NMS-suppressed detection, >= 0; default 0.4.")
      .field("reduce_step", &K::reduce_step, "Gate reduction per assignment round, > 0; default 0.05.")
      .field("tai_thr", &K::tai_thr,
             "Track-aware initialisation: max IoU with tracks and other new tracks, (0, 1]; default 0.55.")
      .field("min_track_len", &K::min_track_len, "Matches before a track is confirmed (reported), >= 1; default 3.")
      .field("nms_iou", &K::nms_iou,
             "Detections overlapping a higher-scored one above this IoU count as suppressed, (0, 1]; default 0.55.")
      .field("angle_delta", &K::angle_delta, "Observations back for the corner velocity, >= 1; default 3.")
      .field("alpha_emb", &K::alpha_emb, "EMA factor of a track's embedding, [0, 1]; default 0.9.");

  using C = TrackerConfig;
  ConfigClass<C>(m, "TrackerConfig",
                 "Tracking settings (the pipeline configuration's tracker: section): the active tracker and every "
                 "tracker's options. Defaults: each method's paper (BoT-SORT/ByteTrack as the paper ran them, "
                 "OC-SORT's release); FastTracker and TrackTrack take geo-trax 1.1's values.")
      .field("tracker", &C::active, "The tracker that runs; default botsort (the paper).")
      .field("botsort", &C::botsort, "BoT-SORT's options (paper defaults, Ultralytics 8.0.x).")
      .field("bytetrack", &C::bytetrack, "ByteTrack's options.")
      .field("gmc_method", &C::gmc_method, "BoT-SORT's camera motion; default sparseOptFlow (the paper).")
      .field("ocsort", &C::ocsort, "OC-SORT's options.")
      .field("deepocsort", &C::deepocsort, "Deep OC-SORT's options.")
      .field("deepocsort_gmc", &C::deepocsort_gmc,
             "Deep OC-SORT's camera motion; default registrar (the stabilisation).")
      .field("deepocsort_reid", &C::deepocsort_reid,
             "Deep OC-SORT with_reid: appearance embeddings required; default False.")
      .field("fasttrack", &C::fasttrack, "FastTracker's options.")
      .field("tracktrack", &C::tracktrack, "TrackTrack's options.")
      .field("tracktrack_gmc", &C::tracktrack_gmc, "TrackTrack's camera motion; default sparseOptFlow (geo-trax's).")
      .field("tracktrack_reid", &C::tracktrack_reid, "TrackTrack with appearance embeddings; default False.");

  using S = SharedTrackerOptions;
  ConfigClass<S>(m, "SharedTrackerOptions",
                 "Values that set one option in every tracker that has it (the program's --track-buffer, ...), "
                 "applied after the configuration; None = the configuration's. Their names are keyword arguments "
                 "of geotrack.track, Tracker, BotSort and ByteTrack.")
      .field("track_high_thresh", &S::track_high_thresh,
             "High-detection score threshold, [0, 1] (OC-SORT: det_thresh).")
      .field("track_low_thresh", &S::track_low_thresh, "Low-detection score threshold, [0, 1] (OC-SORT: low_thresh).")
      .field("new_track_thresh", &S::new_track_thresh, "Score to start a track, [0, 1].")
      .field("match_thresh", &S::match_thresh,
             "First-association cost limit (1 - IoU*score), (0, 1] (OC-SORT: iou_threshold = 1 - this).")
      .field("track_buffer", &S::track_buffer, "Frames a lost track is kept at 30 fps (OC-SORT: max_age), >= 0.")
      .field("frame_rate", &S::frame_rate, "Video rate (fps), > 0; scales the buffers (default 30).")
      .field("delta_t", &S::delta_t, "OC-SORT/Deep OC-SORT: frames back for the velocity direction.")
      .field("inertia", &S::inertia, "OC-SORT/Deep OC-SORT: weight of the direction-consistency term, [0, 1].")
      .field("min_hits", &S::min_hits, "OC-SORT/Deep OC-SORT: consecutive matches before a track is reported.")
      .field("use_byte", &S::use_byte, "OC-SORT/Deep OC-SORT: BYTE association of low-score detections.")
      .field("update_on_empty_frame", &S::update_on_empty_frame,
             "BoT-SORT/ByteTrack: run the update on frames without detections (default False = Ultralytics 8.0.x).");
}

void bind_tracking(py::module_& m) {
  bind_tracker_config(m);
  const std::vector<std::string> shared = ConfigClass<SharedTrackerOptions>::field_names();
  std::vector<std::string> own;
  for (const auto& n : ConfigClass<TrackerConfig>::field_names())
    if (n != "tracker") own.push_back(n);
  const std::string botsort_sig =
      keyword_signature("__init__", "self, *, gmc='none', config=None", {shared, own}, "None");
  const std::string bytetrack_sig = keyword_signature("__init__", "self, *, config=None", {shared, own}, "None");
  const std::string tracker_sig =
      keyword_signature("__init__", "self, tracker=None, *, config=None", {shared, own}, "None");
  const std::string track_sig = keyword_signature(
      "track", "dets, tracker=None, warps=None, *, config=None, embeddings=None, out=None, progress=False",
      {shared, own}, "numpy.ndarray");
  py::options options;
  options.disable_function_signatures();
  const char* update_doc =
      "update(self, dets, frame, warp=None) -> numpy.ndarray\n\n"
      "(K, 8) array x1, y1, x2, y2, id, score, class, det_index.\n"
      "dets: (N, 6) x1, y1, x2, y2, score, class (pixels). frame: the 0-based frame index, or the frame image "
      "(uint8 BGR; needed by gmc='sparseOptFlow'). warp: None, or the (2, 3) / (3, 3) camera warp previous "
      "frame -> this one (overrides the GMC). Rows: the tracks matched in this frame (Kalman boxes).";
  py::class_<PyBotSort>(
      m, "BotSort",
      "BotSort(*, gmc='none', config=None, **options): BoT-SORT as Ultralytics 8.0.x runs it (the paper's "
      "tracker, §3.3). gmc: 'none' (warps given per update, or none) or 'sparseOptFlow' (camera motion "
      "from the frame images, the paper's). config: a TrackerConfig, a preset name, an Ultralytics tracker YAML "
      "path or mapping. Keyword arguments: SharedTrackerOptions' names (track_high_thresh 0.5, track_low_thresh "
      "0.1, new_track_thresh 0.6, match_thresh 0.8, track_buffer 30, frame_rate 30, update_on_empty_frame False) "
      "and TrackerConfig's fields (botsort=BotSortOptions(...)).")
      .def(py::init([](const std::string& gmc, const py::object& config, const py::kwargs& kwargs) {
             const app::TrackSettings a = tracker_settings(config, kwargs, "BotSort", std::nullopt, false);
             const tracking::TrackerOptions& o = a.cfg.botsort;
             if (gmc == "none") return std::make_unique<PyBotSort>(tracking::BotSort<tracking::NoGmc>(o));
             if (gmc == "sparseOptFlow")
               return std::make_unique<PyBotSort>(tracking::BotSort<tracking::SparseOptFlowGmc>(o));
             throw py::value_error("gmc: expected 'none' or 'sparseOptFlow', got '" + gmc + "'");
           }),
           py::kw_only(), py::arg("gmc") = "none", py::arg("config") = py::none(), botsort_sig.c_str())
      .def("update", &PyBotSort::update, py::arg("dets"), py::arg("frame"), py::arg("warp") = py::none(), update_doc)
      .def("reset", &PyBotSort::reset, "reset(self) -> None\n\nForgets all tracks (IDs restart at 1).")
      .def_property_readonly("frames_processed", &PyBotSort::frames_processed);
  py::class_<PyByteTrack>(
      m, "ByteTrack",
      "ByteTrack(*, config=None, **options): ByteTrack as Ultralytics 8.0.x runs it (no camera-motion "
      "compensation unless warps are given). Configuration and options as BotSort (bytetrack=BotSortOptions(...)).")
      .def(py::init([](const py::object& config, const py::kwargs& kwargs) {
             return std::make_unique<PyByteTrack>(
                 tracking::ByteTrack(tracker_settings(config, kwargs, "ByteTrack", std::nullopt, false).cfg.bytetrack));
           }),
           py::kw_only(), py::arg("config") = py::none(), bytetrack_sig.c_str())
      .def("update", &PyByteTrack::update, py::arg("dets"), py::arg("frame"), py::arg("warp") = py::none(), update_doc)
      .def("reset", &PyByteTrack::reset, "reset(self) -> None\n\nForgets all tracks (IDs restart at 1).")
      .def_property_readonly("frames_processed", &PyByteTrack::frames_processed);

  py::class_<PyAnyTracker>(
      m, "Tracker",
      "Tracker(tracker=None, *, config=None, **options): any of the six trackers of `geotrack track` "
      "(botsort, bytetrack, ocsort, deepocsort, fasttrack, tracktrack; docs/tracking.md; None = the "
      "configuration's, botsort by default), frame by frame, with the camera motion given per update (warp) and "
      "no appearance embeddings (geotrack.track takes them). config: a TrackerConfig, a preset name, a YAML path "
      "or a mapping. Keyword arguments: SharedTrackerOptions' names (track_high_thresh, track_low_thresh, "
      "new_track_thresh, match_thresh, track_buffer, frame_rate, delta_t, inertia, min_hits, use_byte, "
      "update_on_empty_frame), set in every tracker that has them, then TrackerConfig's fields.")
      .def(py::init([](const py::object& tracker, const py::object& config, const py::kwargs& kwargs) {
             const app::TrackSettings a = tracker_settings(config, kwargs, "Tracker", tracker_argument(tracker), true);
             return std::make_unique<PyAnyTracker>(app::AnyTracker(a.cfg, {}, /*external_warps=*/true));
           }),
           py::arg("tracker") = py::none(), py::kw_only(), py::arg("config") = py::none(), tracker_sig.c_str())
      .def("update", &PyAnyTracker::update, py::arg("dets"), py::arg("frame"), py::arg("warp") = py::none(),
           "update(self, dets, frame, warp=None) -> numpy.ndarray\n\n"
           "(K, 8) array x1, y1, x2, y2, id, score, class, det_index (see BotSort.update; frame: the 0-based frame "
           "index; warp: the (2, 3) / (3, 3) camera warp previous frame -> this one, None = none).")
      .def("reset", &PyAnyTracker::reset, "reset(self) -> None\n\nForgets all tracks (IDs restart at 1).");

  m.def(
      "track",
      [](const py::object& dets, const py::object& tracker, const py::object& warps, const py::object& config,
         const py::object& embeddings, const py::object& out, const py::object& progress, const py::kwargs& kwargs) {
        const app::TrackSettings a = tracker_settings(config, kwargs, "track", tracker_argument(tracker), true);
        const io::MotTable table = mot_from(dets, "dets");
        std::optional<tracking::ExternalWarps> external = warps_from(warps);
        if (!external && a.gmc != app::TrackGmc::none)
          throw make_error({"", 0, "gmc_method"},
                           "track() takes camera motion as warps=...; BotSort(gmc='sparseOptFlow') "
                           "estimates it from the frames one by one",
                           std::string(app::to_string(a.gmc)));
        tracking::EmbeddingTable emb;
        if (!embeddings.is_none()) {
          if (a.cfg.active != app::TrackerKind::deepocsort && a.cfg.active != app::TrackerKind::tracktrack)
            throw py::value_error("embeddings: only deepocsort and tracktrack use appearance, not '" +
                                  std::string(app::to_string(a.cfg.active)) + "'");
          emb = tracking::EmbeddingTable(tracking::read_embeddings(path_text(embeddings, "embeddings")));
        }
        const bool with_embeddings = !emb.frames().empty();
        const std::string out_path = out.is_none() ? std::string() : path_text(out, "out");
        CallHook hook(progress);
        app::TrackRun run;
        {
          py::gil_scoped_release nogil;
          app::ScopedProgressHook scoped(&hook);
          const auto frames = io::detections_by_frame(table);
          const std::function<tracking::Affine2(FrameIndex)> warp_of = [&](FrameIndex k) {
            return external ? external->estimate(k) : tracking::identity_warp();
          };
          app::AnyTracker t(a.cfg, std::move(emb), /*external_warps=*/true);
          run = app::track_sequence(t, frames, warp_of, app::skips_empty_frames(a.cfg), with_embeddings);
          if (!out_path.empty()) io::write_mot_tracks(out_path, run.rows);
        }
        return mot_rows(run.rows);
      },
      py::arg("dets"), py::arg("tracker") = py::none(), py::arg("warps") = py::none(), py::kw_only(),
      py::arg("config") = py::none(), py::arg("embeddings") = py::none(), py::arg("out") = py::none(),
      py::arg("progress") = false,
      (track_sig +
       "\n\n"
       "Tracks a whole sequence as `geotrack track` does, with any of its six trackers (botsort, bytetrack, ocsort, "
       "deepocsort, fasttrack, tracktrack; docs/tracking.md; None = the configuration's, botsort by default). dets: "
       "(M, 7+) MOT rows frame (1-based), id, x, y, w, h (top-left, px), score[, class], or a MOT file. warps: "
       "camera motion, None (none), a warp file (1-based frames, `--warps`), a mapping {0-based frame: (2, 3)} or an "
       "(F, 2, 3) / (F, 3, 3) array by 0-based frame. config: a TrackerConfig, a preset name, a YAML path or a "
       "mapping (a pipeline configuration's tracker: section, or an Ultralytics-style tracker mapping). embeddings: "
       "deepocsort/tracktrack appearance, a file as `--embeddings`. Returns the rows `geotrack track` writes: frame "
       "(1-based), id, x, y, w, h (Kalman box; OC-SORT: the detection box; px), score, class; out: also write them "
       "(the same bytes), atomically. Keyword arguments: SharedTrackerOptions' names (track_buffer=60, delta_t=3, "
       "...), set in every tracker that has them, then TrackerConfig's fields. The GIL is released.")
          .c_str());
}

}  // namespace geotrack::python
