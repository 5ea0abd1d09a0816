// SPDX-License-Identifier: MIT
/// @file Bindings of frame registration (paper §3.4): geotrack.register (one pair, the homography
/// of `geotrack register --json`) and geotrack.Registrar (a reference and a sequence).
#include <mutex>

#include "common.hpp"
#include "register_app.hpp"

namespace geotrack::python {

namespace {

/// The registration configuration of a call: `config` (None, a path: a mapping of registration
/// keys or a whole pipeline configuration, or an in-memory mapping), then `fast` (the SIMD
/// matcher and geotrack's MAGSAC++), then the keyword options (the program's names).
struct RegistrationSetup {
  registration::RegistrationConfig config;
  cli::RegisterOptions options;
  std::string label;  ///< the configuration's source, for errors
};

RegistrationSetup registration_setup(const py::object& config, bool fast, const py::kwargs& kwargs,
                                     const std::string& fn) {
  RegistrationSetup s;
  if (is_path(config)) {
    s.label = path_text(config, "config");
    cli::apply_registration_config_file(s.config, s.label);
  } else if (!config.is_none()) {
    if (!py::isinstance<py::dict>(config) && !py::hasattr(config, "items"))
      throw py::type_error("config: expected None, a path or a mapping of registration keys, got " + type_name(config));
    s.label = "<config dict>";
    cli::apply_registration_yaml(s.config, to_yaml(config), s.label);
  }
  if (fast) {
    s.config.matcher = registration::MatcherKind::simd;
    s.config.estimator = registration::EstimatorKind::geotrack;
  }
  CLI::App app;
  cli::add_register_options(&app, s.options);
  parse_options(app, kwargs, fn);
  s.config = cli::registration_config(s.options, &app, s.config);
  return s;
}

/// Boxes of an image: None, an (N, 4) xyxy array, or a box file (YOLO .txt / pixel .csv).
std::vector<Box> image_boxes(const py::object& boxes, const char* arg, const std::string& format,
                             const cv::Mat& image) {
  if (is_path(boxes)) return cli::read_register_boxes(path_text(boxes, arg), format, image.size());
  return boxes_from(boxes, arg);
}

/// The report of a registration as a dict (the JSON keys of `geotrack register --json`, H aside).
py::dict info_of(const registration::RegistrationReport& rep, const registration::RegistrationReport& ref) {
  auto j = cli::register_json(rep, ref);
  j.erase("H");
  return to_python(j).cast<py::dict>();
}

/// A registrar holding a reference frame, for sequences.
class PyRegistrar {
 public:
  PyRegistrar(const py::object& config, bool fast, const py::kwargs& kwargs)
      : setup_(registration_setup(config, fast, kwargs, "Registrar")),
        reg_(cli::make_registrar_for(setup_.config, setup_.label)) {}

  py::dict set_reference(const py::object& image, const py::object& boxes) {
    const cv::Mat img = image_view(image, "image");
    const std::vector<Box> b = image_boxes(boxes, "boxes", setup_.options.box_format, img);
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      ref_ = reg_.set_reference(img, b);
      has_reference_ = true;
    }
    py::dict d;
    d["status"] = std::string(to_string(ref_.status));
    d["keypoints_ref"] = ref_.keypoints_ref;
    d["ms"] = ref_.ms.total_ms;
    return d;
  }

  py::tuple register_image(const py::object& image, const py::object& boxes) {
    const cv::Mat img = image_view(image, "image");
    const std::vector<Box> b = image_boxes(boxes, "boxes", setup_.options.box_format, img);
    registration::RegistrationReport rep;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      if (!has_reference_)
        throw make_error({"", 0, "reference"}, "Registrar.register: call set_reference(image) first");
      rep = reg_.register_frame(img, b);
    }
    return py::make_tuple(matrix_array(rep.ref_from_cur), info_of(rep, ref_));
  }

 private:
  RegistrationSetup setup_;
  registration::AnyRegistrar reg_;
  registration::RegistrationReport ref_;
  bool has_reference_ = false;
  std::mutex mutex_;
};

}  // namespace

void bind_registration(py::module_& m) {
  m.def("_options_register", [] {
    CLI::App app;
    cli::RegisterOptions o;
    cli::add_register_options(&app, o);
    return option_table(app, {"config"});
  });
  m.def(
      "register",
      [](const py::object& ref, const py::object& cur, const py::object& ref_boxes, const py::object& cur_boxes,
         const py::object& config, bool fast, const py::kwargs& kwargs) {
        const RegistrationSetup s = registration_setup(config, fast, kwargs, "register");
        const cv::Mat r = image_view(ref, "ref"), c = image_view(cur, "cur");
        const std::vector<Box> rb = image_boxes(ref_boxes, "ref_boxes", s.options.box_format, r);
        const std::vector<Box> cb = image_boxes(cur_boxes, "cur_boxes", s.options.box_format, c);
        registration::RegistrationReport ref_rep, rep;
        {
          py::gil_scoped_release nogil;
          registration::AnyRegistrar reg = cli::make_registrar_for(s.config, s.label);
          ref_rep = reg.set_reference(r, rb);
          rep = reg.register_frame(c, cb);
        }
        return py::make_tuple(matrix_array(rep.ref_from_cur), info_of(rep, ref_rep));
      },
      py::arg("ref"), py::arg("cur"), py::kw_only(), py::arg("ref_boxes") = py::none(),
      py::arg("cur_boxes") = py::none(), py::arg("config") = py::none(), py::arg("fast") = false,
      "register(ref, cur, *, ref_boxes=None, cur_boxes=None, config=None, fast=False, **options) -> (H, info)\n\n"
      "The homography H (3, 3) float64 that maps `cur` onto `ref` (pixels; paper §3.4), identical to\n"
      "`geotrack register --json`. Images: uint8 (H, W, 3) BGR or (H, W) grey, C-contiguous (viewed, not copied).\n"
      "Boxes (masked out of the features): (N, 4) x1, y1, x2, y2 in pixels, or a box file (YOLO .txt, pixel .csv).\n"
      "config: a path or a mapping of registration keys (or a pipeline configuration's stabilo section).\n"
      "fast: geotrack's SIMD matcher and MAGSAC++ (`--matcher simd --estimator geotrack`).\n"
      "info: status, fallback, keypoints_ref, keypoints_cur, good_matches, inliers, ms, ms_steps (milliseconds).\n"
      "The GIL is released while registering.");

  py::class_<PyRegistrar>(
      m, "Registrar",
      "Registrar(config=None, fast=False, **options): registers a sequence of frames onto one reference "
      "frame (the stabilisation of paper §3.4). Options as geotrack.register. Calls from several "
      "threads are serialised.")
      .def(py::init<const py::object&, bool, const py::kwargs&>(), py::arg("config") = py::none(),
           py::arg("fast") = false)
      .def("set_reference", &PyRegistrar::set_reference, py::arg("image"), py::arg("boxes") = py::none(),
           "Makes `image` the reference (its features computed once; `boxes` masked out). Returns {status, "
           "keypoints_ref, ms}.")
      .def("register", &PyRegistrar::register_image, py::arg("image"), py::arg("boxes") = py::none(),
           "Registers `image` onto the reference: (H ref_from_cur (3, 3), info). The failure policy of the "
           "program applies (last good homography on failure; identity with benchmark_mode).");
}

}  // namespace geotrack::python
