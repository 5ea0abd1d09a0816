// SPDX-License-Identifier: MIT
/// @file The shared helpers of the Python bindings (common.hpp).
#include "common.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <sstream>
#include <thread>

namespace geotrack::python {

std::string type_name(py::handle obj) { return py::str(py::type::handle_of(obj).attr("__name__")); }

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

bool is_path(py::handle obj) {
  if (py::isinstance<py::str>(obj)) return true;
  // Never destroyed: a Python object must not outlive the interpreter in a static destructor.
  static const auto* path_like = new py::object(py::module_::import("os").attr("PathLike"));
  return py::isinstance(obj, *path_like);
}

std::string path_text(py::handle obj, const char* arg) {
  if (!is_path(obj))
    throw py::type_error(std::string(arg) + ": expected a path (str or os.PathLike), got " + type_name(obj));
  return py::str(py::module_::import("os").attr("fspath")(obj));
}

// ---- images ----------------------------------------------------------------------------------

cv::Mat image_view(py::handle obj, const char* arg) {
  const std::string expect = "a C-contiguous numpy uint8 array (H, W) grey or (H, W, 3) BGR";
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(std::string(arg) + ": expected " + expect + ", got " + type_name(obj));
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (a.dtype().kind() != 'u' || a.itemsize() != 1)
    throw py::type_error(std::string(arg) + ": expected " + expect + ", got dtype " + std::string(py::str(a.dtype())) +
                         " (convert with .astype(np.uint8))");
  if (!(a.ndim() == 2 || (a.ndim() == 3 && a.shape(2) == 3)))
    throw py::value_error(std::string(arg) + ": expected " + expect + ", got shape " + shape_text(a));
  if (a.shape(0) == 0 || a.shape(1) == 0)
    throw py::value_error(std::string(arg) + ": the image is empty, shape " + shape_text(a));
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(std::string(arg) + ": expected " + expect +
                          ", got a non-contiguous view (np.ascontiguousarray(" + arg + ") makes a contiguous copy)");
  const int type = a.ndim() == 2 ? CV_8UC1 : CV_8UC3;
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type, const_cast<void*>(a.data()));
}

py::array frame_view(const cv::Mat& m) {
  auto* keep = new cv::Mat(m.u != nullptr && m.isContinuous() ? m : m.clone());
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<py::ssize_t> shape{keep->rows, keep->cols},
      strides{static_cast<py::ssize_t>(keep->step[0]), static_cast<py::ssize_t>(keep->elemSize())};
  if (keep->channels() > 1) shape.push_back(keep->channels()), strides.push_back(1);
  py::array a(py::dtype::of<std::uint8_t>(), shape, strides, keep->data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array image_copy(const cv::Mat& m) {
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  std::vector<py::ssize_t> shape{c.rows, c.cols};
  if (c.channels() > 1) shape.push_back(c.channels());
  py::array_t<std::uint8_t> a(shape);
  std::memcpy(a.mutable_data(), c.data, c.total() * c.elemSize());
  return a;
}

// ---- numeric arrays ---------------------------------------------------------------------------

py::array_t<double, py::array::c_style> float_array(py::handle obj, const char* arg) {
  if (obj.is_none()) throw py::type_error(std::string(arg) + ": expected an array, got None");
  py::object a;
  try {
    a = py::module_::import("numpy").attr("asarray")(obj);
  } catch (const py::error_already_set&) {
    throw py::type_error(std::string(arg) + ": expected a numeric array, got " + type_name(obj));
  }
  const auto arr = py::reinterpret_borrow<py::array>(a);
  const char k = arr.dtype().kind();
  if (k != 'f' && k != 'i' && k != 'u' && k != 'b')
    throw py::type_error(std::string(arg) + ": expected a numeric array, got dtype " +
                         std::string(py::str(arr.dtype())));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

namespace {
/// Checks a 2-D array with `cols` columns (`cols_min` .. no upper bound when open); an empty
/// 1-D array counts as (0, cols).
py::array_t<double, py::array::c_style> table(py::handle obj, const std::string& what, py::ssize_t cols, bool at_least,
                                              const char* layout) {
  auto a = float_array(obj, what.c_str());
  if (a.ndim() == 1 && a.shape(0) == 0)
    return py::array_t<double, py::array::c_style>(std::vector<py::ssize_t>{0, cols});
  if (a.ndim() != 2 || (at_least ? a.shape(1) < cols : a.shape(1) != cols))
    throw py::value_error(what + ": expected an (N, " + std::to_string(cols) + (at_least ? "+" : "") + ") array " +
                          layout + ", got shape " + shape_text(a));
  return a;
}
}  // namespace

std::vector<Box> boxes_from(py::handle obj, const char* arg) {
  if (obj.is_none()) return {};
  const auto a = table(obj, arg, 4, false, "x1, y1, x2, y2 (pixels)");
  const auto r = a.unchecked<2>();
  std::vector<Box> out;
  out.reserve(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.push_back(Box::from_xyxy({r(i, 0), r(i, 1), r(i, 2), r(i, 3)}));
  return out;
}

Detections detections_from(py::handle obj, const std::string& what) {
  if (obj.is_none())
    throw py::type_error(what +
                         " None: expected an (N, 6) array x1, y1, x2, y2, score, class (np.empty((0, 6)) for none)");
  const auto a = table(obj, what, 6, false, "x1, y1, x2, y2, score, class (pixels)");
  const auto r = a.unchecked<2>();
  Detections out;
  out.reserve(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const double c = r(i, 5);
    if (!std::isfinite(c) || c != std::floor(c) || std::abs(c) > 2e9)
      throw py::value_error(what + ": row " + std::to_string(i) + ": the class (column 5) must be an integer, got " +
                            std::string(py::repr(py::float_(c))));
    out.push_back({Box::from_xyxy({r(i, 0), r(i, 1), r(i, 2), r(i, 3)}), static_cast<ClassId>(c), r(i, 4)});
  }
  return out;
}

io::MotTable mot_from(py::handle obj, const char* arg) {
  if (is_path(obj)) return io::read_mot(path_text(obj, arg));
  const auto a = table(obj, arg, 6, true, "of MOT rows frame (1-based), id, x, y, w, h[, score[, class]]");
  const auto r = a.unchecked<2>();
  const py::ssize_t n = a.shape(1);
  io::MotTable t;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const double f = r(i, 0);
    if (!(f >= 1) || f != std::floor(f))
      throw py::value_error(std::string(arg) + ": row " + std::to_string(i) +
                            ": frame numbers are integers from 1 (MOT), got " + std::string(py::repr(py::float_(f))));
    const double score = n > 6 ? r(i, 6) : 1.0;
    ClassId cls = 0;
    if (n > 7 && std::isfinite(r(i, 7)) && r(i, 7) == std::floor(r(i, 7))) cls = static_cast<ClassId>(r(i, 7));
    const std::int64_t extra = n > 8 ? static_cast<std::int64_t>(r(i, 8)) : -1;
    t.push_back(static_cast<FrameIndex>(f) - 1, static_cast<TrackId>(r(i, 1)),
                BoxTlwh{r(i, 2), r(i, 3), r(i, 4), r(i, 5)}, score, cls, extra);
  }
  return t;
}

Homography homography_from(py::handle obj, const char* arg) {
  const auto a = float_array(obj, arg);
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw py::value_error(std::string(arg) + ": expected a (3, 3) homography, got shape " + shape_text(a));
  const auto r = a.unchecked<2>();
  Homography h;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h(i, j) = r(i, j);
  return h;
}

tracking::Affine2 warp_from(py::handle obj, const char* arg) {
  const auto a = float_array(obj, arg);
  if (a.ndim() != 2 || a.shape(1) != 3 || (a.shape(0) != 2 && a.shape(0) != 3))
    throw py::value_error(std::string(arg) + ": expected a (2, 3) or (3, 3) warp, got shape " + shape_text(a));
  const auto r = a.unchecked<2>();
  tracking::Affine2 w;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) w(i, j) = r(i, j);
  return w;
}

py::array_t<double> matrix_array(const Homography& h) {
  py::array_t<double> a({3, 3});
  auto m = a.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = h(i, j);
  return a;
}

// ---- options and configuration ---------------------------------------------------------------

std::string option_text(py::handle v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (PyFloat_Check(v.ptr())) return py::repr(v);
  if (PyIndex_Check(v.ptr())) return py::str(py::int_(py::reinterpret_borrow<py::object>(v)));
  if (is_path(v)) return path_text(v, "option");
  return py::str(v);
}

std::string keyword_signature(const std::string& name, const std::string& fixed,
                              const std::vector<std::vector<std::string>>& keyword_groups, const std::string& ret) {
  std::string s = name + "(" + fixed;
  bool star = fixed.find('*') != std::string::npos;
  for (const auto& group : keyword_groups)
    for (const auto& k : group) {
      if (!star) s += (s.back() == '(' ? "" : ", ") + std::string("*"), star = true;
      s += ", " + k + "=...";
    }
  return s + ") -> " + ret;
}

void rename_keyword(py::dict& kwargs, const char* alias, const char* name, const std::string& function) {
  if (!kwargs.contains(alias)) return;
  if (kwargs.contains(name)) throw py::type_error(function + "(): give " + name + " or " + alias + ", not both");
  kwargs[name] = kwargs[alias];
  PyDict_DelItemString(kwargs.ptr(), alias);
}

void apply_keyword_overrides(app::PipelineConfig& cfg, const py::dict& kwargs, bool fast, const std::string& function) {
  if (kwargs.contains("output_folder")) throw py::type_error(function + "(): give the output folder as output=...");
  auto given = override_values(kwargs, function);
  if (fast) given.emplace_back("fast", true);
  app::apply_overrides(cfg, given);
}

app::ExtractRunOptions run_options(std::size_t prefetch, int registration_threads, int decode_threads, bool restart) {
  if (prefetch < 1) throw py::value_error("prefetch: expected >= 1 frames, got " + std::to_string(prefetch));
  if (registration_threads < 0)
    throw py::value_error("registration_threads: expected >= 0, got " + std::to_string(registration_threads));
  if (decode_threads < 0) throw py::value_error("decode_threads: expected >= 0, got " + std::to_string(decode_threads));
  app::ExtractRunOptions run;
  run.prefetch = prefetch;
  run.registration_threads = registration_threads;
  run.decode_threads = decode_threads;
  run.restart = restart;
  return run;
}

std::vector<std::pair<std::string, app::OverrideValue>> override_values(const py::dict& kwargs,
                                                                        const std::string& function) {
  std::vector<std::pair<std::string, app::OverrideValue>> out;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const app::ConfigOverride* o = app::find_override(name);
    if (o == nullptr) {
      std::string valid;
      for (const auto& x : app::config_overrides())
        if (std::string_view(x.name) != "output_folder") valid += (valid.empty() ? "" : ", ") + std::string(x.name);
      throw py::type_error(function + "() got an unexpected keyword argument '" + name + "' (options: " + valid + ")");
    }
    if (value.is_none()) continue;
    const auto wrong = [&](const char* expected) {
      return py::type_error(function + "(): " + name + ": expected " + expected + ", got " + type_name(value));
    };
    const bool is_bool = py::isinstance<py::bool_>(value);
    const bool is_int = !is_bool && PyIndex_Check(value.ptr());
    app::OverrideValue v;
    switch (o->type) {
      case app::OverrideType::flag:
        if (!is_bool)
          throw py::type_error(function + "(): " + name + " is a flag: expected True or False, got " +
                               type_name(value));
        v = value.cast<bool>();
        break;
      case app::OverrideType::integer:
        if (!is_int) throw wrong("an integer");
        v = value.cast<std::int64_t>();
        break;
      case app::OverrideType::real:
        if (is_bool || !(is_int || PyFloat_Check(value.ptr()))) throw wrong("a number");
        v = value.cast<double>();
        break;
      case app::OverrideType::text:
        if (!py::isinstance<py::str>(value) && !is_path(value)) throw wrong("a string");
        v = option_text(value);
        break;
      case app::OverrideType::integer_list: {
        std::vector<std::int64_t> l;
        if (is_int) {
          l.push_back(value.cast<std::int64_t>());
        } else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
          for (const auto& e : value) {
            if (py::isinstance<py::bool_>(e) || !PyIndex_Check(e.ptr())) throw wrong("a list of integers");
            l.push_back(e.cast<std::int64_t>());
          }
        } else {
          throw wrong("a list of integers");
        }
        v = std::move(l);
        break;
      }
    }
    try {
      app::check_override(*o, v);
    } catch (const Error& e) {
      throw py::value_error(function + "(): " + e.what());
    }
    out.emplace_back(name, std::move(v));
  }
  return out;
}

YAML::Node to_yaml(py::handle obj) {
  if (obj.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::dict>(obj) || py::hasattr(obj, "items")) {
    YAML::Node n(YAML::NodeType::Map);
    for (const auto& kv : py::reinterpret_borrow<py::object>(obj).attr("items")()) {
      const auto t = py::reinterpret_borrow<py::tuple>(kv);
      n[YAML::Node(option_text(t[0]))] = to_yaml(t[1]);
    }
    return n;
  }
  if ((py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj))) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const auto& e : obj) n.push_back(to_yaml(e));
    return n;
  }
  return YAML::Node(option_text(obj));
}

app::PipelineConfig pipeline_config(py::handle config) {
  if (config.is_none()) return {};
  if (is_path(config)) return app::load_pipeline_config(path_text(config, "config"));
  if (!py::isinstance<py::dict>(config) && !py::hasattr(config, "items"))
    throw py::type_error("config: expected None, a YAML path or a mapping with the reference's keys, got " +
                         type_name(config));
  app::PipelineConfig cfg;
  const std::string label = "<config dict>";
  app::apply_yaml(cfg, to_yaml(config), label);
  cfg.source = label;
  app::validate(cfg);
  return cfg;
}

namespace {
template <class J>
py::object json_to_python(const J& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.template get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.template get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.template get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.template get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.template get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(json_to_python(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = json_to_python(v);
      return d;
    }
    default:
      return py::none();
  }
}
}  // namespace

py::object to_python(const nlohmann::json& j) { return json_to_python(j); }
py::object to_python(const nlohmann::ordered_json& j) { return json_to_python(j); }

// ---- long calls --------------------------------------------------------------------------------

CallHook::CallHook(py::handle progress) {
  if (progress.is_none() || py::isinstance<py::bool_>(progress)) {
    draw_bar = !progress.is_none() && progress.cast<bool>();
  } else if (PyCallable_Check(progress.ptr())) {
    draw_bar = false;
    callback_ = py::reinterpret_borrow<py::object>(progress);
  } else {
    throw py::type_error("progress: expected True, False or a callable (done, total), got " + type_name(progress));
  }
}

void CallHook::on_progress(const std::string& /*label*/, long long done, long long total) {
  if (cancelled_) throw Cancelled();
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (callback_) callback_(done, total);
}

void MainThreadCalls::run(const std::function<void()>& call) {
  Request r{&call};
  std::unique_lock lock(mutex_);
  if (cancelled_) throw Cancelled();
  pending_.push_back(&r);
  cv_.notify_all();
  cv_.wait(lock, [&] { return r.done; });
  if (r.error) std::rethrow_exception(r.error);
}

void MainThreadCalls::serve(std::unique_lock<std::mutex>& lock) {
  while (!pending_.empty()) {
    Request* r = pending_.front();
    pending_.pop_front();
    if (cancelled_) {
      r->error = std::make_exception_ptr(Cancelled());
    } else {
      lock.unlock();
      try {
        (*r->call)();
      } catch (...) {
        r->error = std::current_exception();
      }
      lock.lock();
    }
    r->done = true;
    cv_.notify_all();
  }
}

void run_interruptible(CallHook& hook, const std::function<void()>& work, MainThreadCalls* calls) {
  std::exception_ptr failure;
  std::optional<py::error_already_set> interrupt;
  MainThreadCalls none;  // the mailbox when no call is handed over: only the end of the work
  MainThreadCalls& box = calls != nullptr ? *calls : none;
  {
    py::gil_scoped_release nogil;
    std::thread t([&] {
      app::ScopedProgressHook scoped(&hook);
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard lock(box.mutex_);
      box.finished_ = true;
      box.cv_.notify_all();
    });
    std::unique_lock lock(box.mutex_);
    while (true) {
      box.serve(lock);
      if (box.finished_) break;
      if (box.cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return box.finished_ || !box.pending_.empty(); }))
        continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (!interrupt && PyErr_CheckSignals() != 0) {
          interrupt.emplace();
          hook.cancel();
        }
      }
      lock.lock();
      if (interrupt) box.cancelled_ = true;  // calls from now on fail: the work stops
    }
    lock.unlock();
    t.join();
  }
  if (interrupt) throw *interrupt;
  if (failure) std::rethrow_exception(failure);
}

}  // namespace geotrack::python
