// SPDX-License-Identifier: MIT
/// @file Shared helpers of the Python bindings: numpy views of images (no copy) and owning numpy
/// results, box and detection arrays, typed keyword options, configuration from a path or a
/// mapping, JSON to Python, and the progress and Ctrl-C hook of long calls.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/tables.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/tracking/types.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/app/overrides.hpp"
#include "geotrack/app/progress.hpp"

namespace geotrack::python {

namespace py = pybind11;

/// Registration of each stage's bindings (one function per stage, called from the module).
void bind_core(py::module_& m);
void bind_registration(py::module_& m);
void bind_tracking(py::module_& m);
void bind_extract(py::module_& m);
void bind_georeference(py::module_& m);
void bind_metrics(py::module_& m);
void bind_synth(py::module_& m);
void bind_batch(py::module_& m);
void bind_layout(py::module_& m);
void bind_measures(py::module_& m);

// ---- type names and paths ------------------------------------------------------------------

/// `type(obj).__name__`.
std::string type_name(py::handle obj);
/// "(3, 4)" for an array's shape.
std::string shape_text(const py::array& a);
/// True for str and os.PathLike objects.
bool is_path(py::handle obj);
/// The text of a str or os.PathLike. @throws TypeError naming `arg` for anything else.
std::string path_text(py::handle obj, const char* arg);

// ---- images ----------------------------------------------------------------------------------

/// A cv::Mat header over a numpy image, without copying: C-contiguous uint8 (H, W) grey or
/// (H, W, 3) BGR. The array must outlive the Mat (it is the caller's argument).
/// @throws TypeError (not an ndarray, wrong dtype) or ValueError (shape, not C-contiguous, empty)
/// naming `arg` and what is expected.
cv::Mat image_view(py::handle obj, const char* arg);
/// A read-only numpy view of a frame that keeps the frame's buffer alive (cv::Mat reference
/// count); a copy when the Mat does not own its memory.
py::array frame_view(const cv::Mat& m);
/// An owning numpy copy of a Mat (uint8 images; (H, W) or (H, W, C)).
py::array image_copy(const cv::Mat& m);

// ---- numeric arrays ---------------------------------------------------------------------------

/// A C-contiguous float64 copy/view of an array-like with `ndim` dimensions.
/// @throws TypeError (not numeric) or ValueError (dimensions) naming `arg`.
py::array_t<double, py::array::c_style> float_array(py::handle obj, const char* arg);
/// (N, 4) x1, y1, x2, y2 pixels -> boxes (None -> none). @throws TypeError/ValueError naming `arg`.
std::vector<Box> boxes_from(py::handle obj, const char* arg);
/// (N, 6) x1, y1, x2, y2, score, class -> detections. `what` names the value in errors
/// ("dets", "detector(frame, 3) returned"). @throws TypeError/ValueError.
Detections detections_from(py::handle obj, const std::string& what);
/// (M, 6+) MOT rows frame (1-based), id, x, y, w, h[, score[, class[, extra]]] -> the table
/// io::read_mot would give for the same rows; or a path, read by io::read_mot.
io::MotTable mot_from(py::handle obj, const char* arg);
/// A homography from a (3, 3) array-like. @throws ValueError naming `arg`.
Homography homography_from(py::handle obj, const char* arg);
/// A warp from a (2, 3) or (3, 3) array-like (the affine part). @throws ValueError naming `arg`.
tracking::Affine2 warp_from(py::handle obj, const char* arg);
/// An owning (3, 3) float64 array.
py::array_t<double> matrix_array(const Homography& h);

/// A 1-D owning numpy array copied from a vector (converting the element type to `T`).
template <class T, class V>
py::array_t<T> column(const std::vector<V>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto* p = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) p[i] = static_cast<T>(v[i]);
  return a;
}

// ---- options and configuration ---------------------------------------------------------------

/// Python keyword options as typed values of the application layer's overrides
/// (app::config_overrides), converted by each override's type: a TypeError names an unknown
/// keyword (with the valid ones) or a value of the wrong type; None means "not given".
std::vector<std::pair<std::string, app::OverrideValue>> override_values(const py::dict& kwargs,
                                                                        const std::string& function);
/// Applies the keyword overrides of `function` (extract's options; `fast` the program's --fast)
/// onto `cfg`. @throws TypeError for output_folder (the functions take output=) or an unknown keyword.
void apply_keyword_overrides(app::PipelineConfig& cfg, const py::dict& kwargs, bool fast, const std::string& function);
/// How an extraction runs. @throws ValueError naming prefetch (< 1), registration_threads or
/// decode_threads (< 0).
app::ExtractRunOptions run_options(std::size_t prefetch, int registration_threads, int decode_threads, bool restart);
/// The text of one option value (repr for floats, true/false for booleans).
std::string option_text(py::handle v);
/// Converts a Python mapping/sequence/scalar into a YAML node (floats by their shortest repr).
YAML::Node to_yaml(py::handle obj);
/// The pipeline configuration of `config`: None (the paper's defaults), a YAML path (the
/// program's --config) or a mapping with the reference's keys (geotrax_default.yaml).
/// @throws Error naming the file or "<config dict>", line and key.
app::PipelineConfig pipeline_config(py::handle config);
/// nlohmann JSON -> Python (dict keeps the key order).
py::object to_python(const nlohmann::json& j);
py::object to_python(const nlohmann::ordered_json& j);

/// The first docstring line of a function whose keyword arguments are a configuration's fields:
/// `name(fixed, *, kw1=..., kw2=...)` (pybind11 cannot see the names behind **kwargs; the
/// functions are defined with py::options().disable_function_signatures()).
std::string keyword_signature(const std::string& name, const std::string& fixed,
                              const std::vector<std::vector<std::string>>& keyword_groups, const std::string& ret);
/// Moves `alias` to `name` in `kwargs` (an accepted older name). @throws TypeError when both are given.
void rename_keyword(py::dict& kwargs, const char* alias, const char* name, const std::string& function);

// ---- long calls: progress, Ctrl-C ------------------------------------------------------------

/// Thrown inside a long call that was cancelled from another thread (Ctrl-C during a call that
/// runs on a helper thread); the application layer lets it through (a batch stops).
using Cancelled = app::Cancelled;

/// The progress hook of one Python call: between units of work (frames, registrations) it
/// checks for Ctrl-C (PyErr_CheckSignals: the KeyboardInterrupt leaves the call), calls the
/// user's progress callback `(done, total)` if one was given, and draws the terminal bar when
/// `progress` is True. Construct with the GIL held; on_progress acquires it.
class CallHook final : public app::ProgressHook {
 public:
  explicit CallHook(py::handle progress);
  void on_progress(const std::string& label, long long done, long long total) override;
  /// Makes the next on_progress throw Cancelled (from any thread).
  void cancel() noexcept { cancelled_ = true; }

 private:
  py::object callback_;
  std::atomic<bool> cancelled_{false};
};

/// Calls that other threads hand to the thread waiting in `run_interruptible` (the caller's,
/// usually the interpreter's main thread) and wait for. A Python detector called from the
/// pipeline's detection thread (detect_ahead) so runs on the thread it was made and warmed on:
/// its memory allocator arena and thread-local state. On a thread of its own, PyTorch's large
/// tensors fault their pages in again on every call (glibc gives each new thread an arena whose
/// heaps are unmapped when they empty), which made the detector about 40 % slower there.
class MainThreadCalls {
 public:
  /// Runs `call` on the serving thread and waits for it. @throws what `call` threw; Cancelled once
  /// the serving thread has stopped serving (Ctrl-C).
  void run(const std::function<void()>& call);

 private:
  friend void run_interruptible(CallHook&, const std::function<void()>&, MainThreadCalls*);
  struct Request {
    const std::function<void()>* call;
    std::exception_ptr error;
    bool done = false;
  };
  /// Runs the queued calls, `lock` (on mutex_) held on entry and exit, released during each call.
  void serve(std::unique_lock<std::mutex>& lock);

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Request*> pending_;
  bool finished_ = false;  ///< the work is over (set by run_interruptible)
  bool cancelled_ = false;
};

/// Runs `work` on a helper thread while the calling thread waits with the GIL released and checks
/// for Ctrl-C every 50 ms: on a signal `hook` cancels the work at its next progress update (from
/// any of its threads) and the KeyboardInterrupt is raised once the work has stopped. `hook` is
/// the helper thread's progress hook. Meanwhile the calling thread runs the calls handed to it
/// through `calls` (when given), one at a time. Call with the GIL held.
void run_interruptible(CallHook& hook, const std::function<void()>& work, MainThreadCalls* calls = nullptr);

}  // namespace geotrack::python
