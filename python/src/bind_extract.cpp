// SPDX-License-Identifier: MIT
/// @file Binding of the extract stage (paper §3.2-3.4): geotrack.extract runs the program's
/// extraction (extract.hpp: Pipeline, post-processing, the same files) with replayed detections,
/// an ONNX model, or a Python detector callback.
#include "common.hpp"
#include "geotrack/app/overrides.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/app/extract_summary.hpp"
#include "track_table.hpp"

namespace geotrack::python {

namespace {
/// One call of a batch detector callable `fn(frames, indices)`, with the GIL: a list of (N, 6)
/// arrays, one per frame. @throws TypeError / ValueError naming the call for another answer.
std::vector<Detections> call_batch_detector(py::handle fn, std::span<const cv::Mat> frames,
                                            std::span<const FrameIndex> ks) {
  py::gil_scoped_acquire gil;
  py::list images, indices;
  for (std::size_t i = 0; i < frames.size(); ++i) images.append(frame_view(frames[i])), indices.append(ks[i]);
  const std::string what = "detector(frames, [" + std::to_string(ks.front()) + ", ...])";
  const py::object out = fn(images, indices);
  if (!py::isinstance<py::sequence>(out) || py::isinstance<py::str>(out))
    throw py::type_error(what + " returned " + type_name(out) + ": expected a list of " +
                         std::to_string(frames.size()) + " (N, 6) arrays, one per frame");
  const auto seq = py::reinterpret_borrow<py::sequence>(out);
  if (seq.size() != frames.size())
    throw py::value_error(what + " returned " + std::to_string(seq.size()) + " results for " +
                          std::to_string(frames.size()) + " frames");
  std::vector<Detections> dets;
  for (std::size_t i = 0; i < frames.size(); ++i)
    dets.push_back(detections_from(
        seq[i], "detector(frames, ...)[" + std::to_string(i) + "] (frame " + std::to_string(ks[i]) + ") returned"));
  return dets;
}
}  // namespace

void bind_extract(py::module_& m) {
  m.def("_options_extract", [] {
    py::list out;
    for (const app::ConfigOverride& o : app::config_overrides())
      if (std::string_view(o.name) != "output_folder") out.append(py::make_tuple(o.name, o.help));
    return out;
  });
  const app::DetectionSource dsrc;
  const app::ExtractRunOptions drun;
  std::vector<std::string> overrides;
  for (const app::ConfigOverride& o : app::config_overrides()) {
    const std::string_view n = o.name;  // output_folder, fast and detector are named parameters of extract
    if (n != "output_folder" && n != "fast" && n != "detector") overrides.emplace_back(o.name);
  }
  const std::string sig = keyword_signature(
      "extract",
      "video, *, detections=None, detector=None, config=None, output=None, fast=False, restart=False, progress=True, "
      "detections_format='auto', yolo_pattern=None, yolo_offset=1, prefetch=3, registration_threads=0, "
      "decode_threads=0, "
      "batch_size=1, detect_ahead=-1",
      {overrides}, "TrackTable");
  py::options options;
  options.disable_function_signatures();
  m.def(
      "extract",
      [](const py::object& video, const py::object& detections, const py::object& detector, const py::object& config,
         const py::object& output, bool fast, bool restart, const py::object& progress,
         const std::string& detections_format, const py::object& yolo_pattern, std::int64_t yolo_offset,
         std::size_t prefetch, int registration_threads, int decode_threads, std::int64_t batch_size, int detect_ahead,
         const py::kwargs& kwargs) {
        const std::string path = path_text(video, "video");
        app::PipelineConfig cfg = pipeline_config(config);
        apply_keyword_overrides(cfg, kwargs, fast, "extract");  // the program's options, typed
        app::DetectionSource src;
        src.yolo_offset = yolo_offset;
        if (!yolo_pattern.is_none()) src.yolo_pattern = py::str(yolo_pattern);
        if (!detections.is_none()) src.detections = path_text(detections, "detections");
        MainThreadCalls calls_box;
        MainThreadCalls* calls = nullptr;  // set when the detection thread hands its calls here
        if (!detector.is_none()) {
          if (!PyCallable_Check(detector.ptr()))
            throw py::type_error("detector: expected a callable (frame, index) -> (N, 6) array, got " +
                                 type_name(detector));
          if (!detections.is_none()) throw py::value_error("extract(): give detections or detector, not both");
          // A borrowed handle: the caller's reference keeps the callable alive for the call, and
          // copies of the function need no GIL. With detect_ahead the pipeline's detection thread
          // hands each call to this thread (MainThreadCalls), which runs it with the GIL; without,
          // the pipeline runs on this thread and calls it here.
          const py::handle fn = detector;
          const auto on_caller = [&calls](const std::function<void()>& call) {  // calls: set with the run options
            if (calls)
              calls->run(call);
            else
              call();
          };
          if (batch_size > 1) {
            src.batch_size = static_cast<std::size_t>(batch_size);
            src.batch_function = [fn, on_caller](std::span<const cv::Mat> frames,
                                                 std::span<const FrameIndex> ks) -> std::vector<Detections> {
              std::vector<Detections> dets;
              on_caller([&] { dets = call_batch_detector(fn, frames, ks); });
              return dets;
            };
          } else {
            src.function = [fn, on_caller](const cv::Mat& frame, FrameIndex k) -> Detections {
              Detections d;
              on_caller([&] {
                py::gil_scoped_acquire gil;
                d = detections_from(fn(frame_view(frame), k), "detector(frame, " + std::to_string(k) + ") returned");
              });
              return d;
            };
          }
        }
        if (batch_size < 1)
          throw py::value_error("batch_size: expected >= 1 frames, got " + std::to_string(batch_size));
        if (batch_size > 1 && detector.is_none())
          throw py::value_error("batch_size: a batch size is for a detector callable (detector=...)");
        if (detect_ahead < -1)
          throw py::value_error("detect_ahead: expected >= 0 detector calls, or -1 (automatic), got " +
                                std::to_string(detect_ahead));
        if (std::find(std::begin(app::kDetectionFormatNames), std::end(app::kDetectionFormatNames),
                      detections_format) == std::end(app::kDetectionFormatNames))
          throw py::value_error("detections_format: expected 'auto', 'mot', 'yolo' or 'tracks', got '" +
                                detections_format + "'");
        src.format = app::parse_detection_format(detections_format);
        app::ExtractRunOptions run = run_options(prefetch, registration_threads, decode_threads, restart);
        run.detect_ahead = detect_ahead;
        if (!detector.is_none() && run.resolved_detect_ahead(false) > 0) calls = &calls_box;
        run.write_outputs = !output.is_none();
        if (cfg.extraction.checkpoint_every > 0 && !run.write_outputs)
          throw py::value_error(
              "extract(): checkpoint_every needs output=... (the checkpoint lives in the output folder)");
        if (run.write_outputs) cfg.output.folder = std::filesystem::absolute(path_text(output, "output")).string();
        app::validate(cfg);
        CallHook hook(progress);
        PyTrackTable t;
        const auto work = [&] {
          app::ExtractResult r = app::extract_video(path, cfg, src, run);
          t.summary = app::extract_summary_json(r, path, run.resolved_registration_threads());
          t.table = std::move(r.tracks);
          if (cfg.extraction.stabilize) t.ref_from_cur = std::move(r.ref_from_cur);
          t.video = r.info;
        };
        if (calls != nullptr) {  // the pipeline on a helper thread, the detector's calls on this one
          run_interruptible(hook, work, calls);
        } else {
          py::gil_scoped_release nogil;
          app::ScopedProgressHook scoped(&hook);
          work();
        }
        return t;
      },
      py::arg("video"), py::kw_only(), py::arg("detections") = py::none(), py::arg("detector") = py::none(),
      py::arg("config") = py::none(), py::arg("output") = py::none(), py::arg("fast") = false,
      py::arg("restart") = false, py::arg("progress") = true,
      py::arg("detections_format") = std::string(app::to_string(dsrc.format)), py::arg("yolo_pattern") = py::none(),
      py::arg("yolo_offset") = dsrc.yolo_offset, py::arg("prefetch") = drun.prefetch,
      py::arg("registration_threads") = drun.registration_threads, py::arg("decode_threads") = drun.decode_threads,
      py::arg("batch_size") = 1, py::arg("detect_ahead") = drun.detect_ahead,
      (sig +
       "\n\n"
       "Detects, tracks and stabilises the vehicles of one video as `geotrack extract` does (paper §3.2-3.4): per "
       "frame "
       "detect -> register to the reference frame (masks from the detections) -> BoT-SORT -> stabilise; then drop "
       "short "
       "tracks, vote classes, estimate pixel dimensions.\n"
       "detections: replayed detections (a MOT file, a folder of YOLO labels or a track file; detections_format, "
       "yolo_pattern, yolo_offset as the program's). detector: a callable (frame, index) -> (N, 6) array x1, y1, x2, "
       "y2, "
       "score, class in pixels; `frame` is a read-only uint8 (H, W, 3) BGR view of the decoded frame (valid during the "
       "call; copy it to keep it), `index` the 0-based frame index. It runs on the pipeline's detection thread, "
       "taking the GIL for each call, one call ahead of the registration and tracking of the frames before "
       "(detect_ahead: calls made ahead, 0 = in the loop; -1 = 1 for a detector or model, 0 for replayed files); the "
       "output does not depend on it. batch_size=N > 1: the detector is called with a list of up to N frames and the "
       "list of their indices, and returns a list of (N, 6) arrays, one per frame (the same boxes as frame by "
       "frame).\n"
       "config: a YAML path or a mapping with the reference's keys. output: a folder; also write <stem>.txt and "
       "<stem>_vid_transf.txt there (the program's files, atomically). fast: the program's --fast (every fast choice, "
       "docs/fast-mode.md). checkpoint_every=N (an option): a checkpoint in the output folder every N frames; the same "
       "call again resumes from it with identical outputs (restart=True ignores it; docs/cluster.md). progress: True "
       "(the "
       "terminal bar), False, or a callable (done, total) called after each frame. options: the program's overrides "
       "(cut_frame_left, tracker, gmc, max_features, ...). prefetch, registration_threads, decode_threads: as the "
       "program's. Ctrl-C "
       "stops the run between frames (KeyboardInterrupt) and writes nothing. The GIL is released while computing.")
          .c_str());
}

}  // namespace geotrack::python
