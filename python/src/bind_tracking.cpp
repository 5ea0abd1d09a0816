// SPDX-License-Identifier: MIT
/// @file Bindings of multi-object tracking (paper §3.3): geotrack.BotSort and geotrack.ByteTrack
/// frame by frame (with BoT-SORT's own sparse optical flow), geotrack.Tracker (any of the six
/// trackers, frame by frame) and geotrack.track over a whole sequence (the rows of `geotrack
/// track`, through the program's own code in track_app.hpp).
#include <mutex>
#include <variant>

#include "common.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/tracking/embedding_file.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "track_app.hpp"

namespace geotrack::python {

namespace {

/// Tracker options of a call: keyword options with the program's names (`geotrack track`'s), then
/// `config` (a preset name, a YAML path, or a mapping: a pipeline configuration's `tracker:`
/// section or an Ultralytics-style tracker mapping) for the options not given.
cli::TrackArgs tracker_args(const py::object& config, const py::kwargs& kwargs, const std::string& fn,
                            bool allow_tracker) {
  cli::TrackArgs a;
  CLI::App app;
  cli::add_tracker_options(&app, a);
  parse_options(app, kwargs, fn);
  const auto given = cli::given_options(&app);
  if (!allow_tracker && given.count("tracker"))
    throw py::type_error(fn + "() got an unexpected keyword argument 'tracker'");
  if (is_path(config)) {
    a.config = path_text(config, "config");
    cli::apply_tracker_config_file(a.config, a, given);
  } else if (!config.is_none()) {
    cli::apply_tracker_yaml(to_yaml(config), "<config dict>", a, given);
  }
  cli::apply_tracker_overrides(a, given);
  return a;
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

void bind_tracking(py::module_& m) {
  m.def("_options_tracker", [] {
    CLI::App app;
    cli::TrackArgs a;
    cli::add_tracker_options(&app, a);
    return option_table(app, {"config", "tracker"});
  });
  py::class_<PyBotSort>(
      m, "BotSort",
      "BotSort(*, gmc='none', config=None, **options): BoT-SORT as Ultralytics 8.0.x runs it (the paper's "
      "tracker, §3.3). gmc: 'none' (warps given per update, or none) or 'sparseOptFlow' (camera motion "
      "from the frame images, the paper's). Options: the `geotrack track` names (track_high_thresh 0.5, "
      "track_low_thresh 0.1, new_track_thresh 0.6, match_thresh 0.8, track_buffer 30, frame_rate 30, "
      "update_on_empty_frame False); config: an Ultralytics tracker YAML path or mapping.")
      .def(py::init([](const std::string& gmc, const py::object& config, const py::kwargs& kwargs) {
             const cli::TrackArgs a = tracker_args(config, kwargs, "BotSort", false);
             const tracking::TrackerOptions& o = a.cfg.botsort;
             if (gmc == "none") return std::make_unique<PyBotSort>(tracking::BotSort<tracking::NoGmc>(o));
             if (gmc == "sparseOptFlow")
               return std::make_unique<PyBotSort>(tracking::BotSort<tracking::SparseOptFlowGmc>(o));
             throw py::value_error("gmc: expected 'none' or 'sparseOptFlow', got '" + gmc + "'");
           }),
           py::kw_only(), py::arg("gmc") = "none", py::arg("config") = py::none())
      .def("update", &PyBotSort::update, py::arg("dets"), py::arg("frame"), py::arg("warp") = py::none(),
           "update(dets, frame, warp=None) -> (K, 8) array x1, y1, x2, y2, id, score, class, det_index.\n"
           "dets: (N, 6) x1, y1, x2, y2, score, class (pixels). frame: the 0-based frame index, or the frame image "
           "(uint8 BGR; needed by gmc='sparseOptFlow'). warp: None, or the (2, 3) / (3, 3) camera warp previous "
           "frame -> this one (overrides the GMC). Rows: the tracks matched in this frame (Kalman boxes).")
      .def("reset", &PyBotSort::reset, "Forgets all tracks (IDs restart at 1).")
      .def_property_readonly("frames_processed", &PyBotSort::frames_processed);
  py::class_<PyByteTrack>(
      m, "ByteTrack",
      "ByteTrack(*, config=None, **options): ByteTrack as Ultralytics 8.0.x runs it (no camera-motion "
      "compensation unless warps are given). Options as BotSort.")
      .def(py::init([](const py::object& config, const py::kwargs& kwargs) {
             return std::make_unique<PyByteTrack>(
                 tracking::ByteTrack(tracker_args(config, kwargs, "ByteTrack", false).cfg.bytetrack));
           }),
           py::kw_only(), py::arg("config") = py::none())
      .def("update", &PyByteTrack::update, py::arg("dets"), py::arg("frame"), py::arg("warp") = py::none(),
           "update(dets, frame, warp=None) -> (K, 8) array x1, y1, x2, y2, id, score, class, det_index (see "
           "BotSort.update).")
      .def("reset", &PyByteTrack::reset, "Forgets all tracks (IDs restart at 1).")
      .def_property_readonly("frames_processed", &PyByteTrack::frames_processed);

  py::class_<PyAnyTracker>(
      m, "Tracker",
      "Tracker(tracker='botsort', *, config=None, **options): any of the six trackers of `geotrack track` "
      "(botsort, bytetrack, ocsort, deepocsort, fasttrack, tracktrack; docs/tracking.md), frame by frame, with "
      "the camera motion given per update (warp) and no appearance embeddings (geotrack.track takes them). "
      "Options: the `geotrack track` names (track_high_thresh, track_low_thresh, new_track_thresh, "
      "match_thresh, track_buffer, frame_rate, delta_t, inertia, min_hits, use_byte, update_on_empty_frame); "
      "config: a preset name, a YAML path or a mapping.")
      .def(py::init([](const std::string& tracker, const py::object& config, const py::kwargs& kwargs) {
             py::dict all = kwargs.attr("copy")();
             all["tracker"] = tracker;
             const cli::TrackArgs a = tracker_args(config, all, "Tracker", true);
             return std::make_unique<PyAnyTracker>(app::AnyTracker(a.cfg, {}, /*external_warps=*/true));
           }),
           py::arg("tracker") = "botsort", py::kw_only(), py::arg("config") = py::none())
      .def("update", &PyAnyTracker::update, py::arg("dets"), py::arg("frame"), py::arg("warp") = py::none(),
           "update(dets, frame, warp=None) -> (K, 8) array x1, y1, x2, y2, id, score, class, det_index (see "
           "BotSort.update; "
           "frame: the 0-based frame index; warp: the (2, 3) / (3, 3) camera warp previous frame -> this one, None = "
           "none).")
      .def("reset", &PyAnyTracker::reset, "Forgets all tracks (IDs restart at 1).");

  m.def(
      "track",
      [](const py::object& dets, const std::string& tracker, const py::object& warps, const py::object& config,
         const py::object& embeddings, const py::object& out, const py::object& progress, const py::kwargs& kwargs) {
        py::dict all = kwargs.attr("copy")();
        all["tracker"] = tracker;
        const cli::TrackArgs a = tracker_args(config, all, "track", true);
        const io::MotTable table = mot_from(dets, "dets");
        std::optional<tracking::ExternalWarps> external = warps_from(warps);
        if (!external && a.gmc != "none")
          throw make_error({"", 0, "gmc_method"},
                           "track() takes camera motion as warps=...; BotSort(gmc='sparseOptFlow') "
                           "estimates it from the frames one by one",
                           a.gmc);
        tracking::EmbeddingTable emb;
        if (!embeddings.is_none()) {
          if (tracker != "deepocsort" && tracker != "tracktrack")
            throw py::value_error("embeddings: only deepocsort and tracktrack use appearance, not '" + tracker + "'");
          emb = tracking::EmbeddingTable(tracking::read_embeddings(path_text(embeddings, "embeddings")));
        }
        const bool with_embeddings = !emb.frames().empty();
        const std::string out_path = out.is_none() ? std::string() : path_text(out, "out");
        CallHook hook(progress);
        cli::TrackRun run;
        {
          py::gil_scoped_release nogil;
          app::ScopedProgressHook scoped(&hook);
          const auto frames = io::detections_by_frame(table);
          const std::function<tracking::Affine2(FrameIndex)> warp_of = [&](FrameIndex k) {
            return external ? external->estimate(k) : tracking::identity_warp();
          };
          app::AnyTracker t(a.cfg, std::move(emb), /*external_warps=*/true);
          run = cli::track_sequence(t, frames, warp_of, cli::skips_empty_frames(a), with_embeddings);
          if (!out_path.empty()) io::write_mot_tracks(out_path, run.rows);
        }
        return mot_rows(run.rows);
      },
      py::arg("dets"), py::arg("tracker") = "botsort", py::arg("warps") = py::none(), py::kw_only(),
      py::arg("config") = py::none(), py::arg("embeddings") = py::none(), py::arg("out") = py::none(),
      py::arg("progress") = false,
      "track(dets, tracker='botsort', warps=None, *, config=None, embeddings=None, out=None, progress=False, "
      "**options) -> (M, 8) array\n\n"
      "Tracks a whole sequence as `geotrack track` does, with any of its six trackers (botsort, bytetrack, ocsort, "
      "deepocsort, fasttrack, tracktrack; docs/tracking.md). dets: (M, 7+) MOT rows frame (1-based), id, x, y, w, h "
      "(top-left, px), score[, class], or a MOT file. warps: camera motion, None (none), a warp file (1-based frames, "
      "`--warps`), a mapping {0-based frame: (2, 3)} or an (F, 2, 3) / (F, 3, 3) array by 0-based frame. config: a "
      "preset "
      "name, a YAML path or a mapping (a pipeline configuration's tracker: section, or an Ultralytics-style tracker "
      "mapping). embeddings: deepocsort/tracktrack appearance, a file as `--embeddings`. Returns the rows `geotrack "
      "track` "
      "writes: frame (1-based), id, x, y, w, h (Kalman box; OC-SORT: the detection box; px), score, class; out: also "
      "write them (the same bytes), atomically. Options: the program's names (track_buffer=60, delta_t=3, ...). The "
      "GIL "
      "is released.");
}

}  // namespace geotrack::python
