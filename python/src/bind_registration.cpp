// SPDX-License-Identifier: MIT
/// @file Bindings of frame registration (paper §3.4): geotrack.RegistrationConfig (the typed
/// registration configuration and its enums), geotrack.register (one pair, the homography of
/// `geotrack register --json`) and geotrack.Registrar (a reference and a sequence), through the
/// application layer (geotrack/app/register.hpp).
#include <mutex>

#include "common.hpp"
#include "config_class.hpp"
#include "geotrack/app/register.hpp"

namespace geotrack::python {

namespace {

using registration::RegistrationConfig;
using Config = ConfigClass<RegistrationConfig>;

/// The registration configuration of a call: `config` (None, a RegistrationConfig, a path: a
/// mapping of registration keys or a whole pipeline configuration, or an in-memory mapping), then
/// `fast` (the SIMD matcher and geotrack's MAGSAC++), then the keyword arguments (the fields of
/// RegistrationConfig; threshold and max_iters are accepted for threshold_px and max_iterations).
struct RegistrationSetup {
  RegistrationConfig config;
  app::BoxFormat box_format = app::BoxFormat::automatic;
  std::string label;  ///< the configuration's source, for errors
};

RegistrationSetup registration_setup(const py::object& config, bool fast, app::BoxFormat box_format,
                                     const py::kwargs& kwargs, const std::string& fn) {
  RegistrationSetup s;
  s.box_format = box_format;
  if (py::isinstance<RegistrationConfig>(config)) {
    s.config = config.cast<RegistrationConfig>();
  } else if (is_path(config)) {
    s.label = path_text(config, "config");
    app::apply_registration_config_file(s.config, s.label);
  } else if (!config.is_none()) {
    if (!py::isinstance<py::dict>(config) && !py::hasattr(config, "items"))
      throw py::type_error(
          "config: expected None, a RegistrationConfig, a path or a mapping of registration keys, got " +
          type_name(config));
    s.label = "<config dict>";
    app::apply_registration_yaml(s.config, to_yaml(config), s.label);
  }
  if (fast) {
    s.config.matcher = registration::MatcherKind::simd;
    s.config.estimator = registration::EstimatorKind::geotrack;
  }
  py::dict kw = py::dict(kwargs);
  rename_keyword(kw, "threshold", "threshold_px", fn);
  rename_keyword(kw, "max_iters", "max_iterations", fn);
  Config::set_fields(s.config, py::reinterpret_borrow<py::kwargs>(kw), fn);
  return s;
}

/// Boxes of an image: None, an (N, 4) xyxy array, or a box file (YOLO .txt / pixel .csv).
std::vector<Box> image_boxes(const py::object& boxes, const char* arg, app::BoxFormat format, const cv::Mat& image) {
  if (is_path(boxes)) return app::read_register_boxes(path_text(boxes, arg), format, image.size());
  return boxes_from(boxes, arg);
}

/// The report of a registration as a dict (the JSON keys of `geotrack register --json`, H aside).
py::dict info_of(const registration::RegistrationReport& rep, const registration::RegistrationReport& ref) {
  auto j = app::register_json(rep, ref);
  j.erase("H");
  return to_python(j).cast<py::dict>();
}

/// A registrar holding a reference frame, for sequences.
class PyRegistrar {
 public:
  PyRegistrar(const py::object& config, bool fast, const py::object& box_format, const py::kwargs& kwargs)
      : setup_(registration_setup(config, fast, enum_argument<app::BoxFormat>(box_format, "box_format"), kwargs,
                                  "Registrar")),
        reg_(app::make_registrar_for(setup_.config, setup_.label)) {}

  py::dict set_reference(const py::object& image, const py::object& boxes) {
    const cv::Mat img = image_view(image, "image");
    const std::vector<Box> b = image_boxes(boxes, "boxes", setup_.box_format, img);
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
    const std::vector<Box> b = image_boxes(boxes, "boxes", setup_.box_format, img);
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

  [[nodiscard]] RegistrationConfig config() const { return setup_.config; }

 private:
  RegistrationSetup setup_;
  registration::AnyRegistrar reg_;
  registration::RegistrationReport ref_;
  bool has_reference_ = false;
  std::mutex mutex_;
};

void bind_registration_config(py::module_& m) {
  using registration::DetectorKind, registration::MatcherKind, registration::EstimatorKind, registration::OrbImpl,
      registration::MatcherImpl;
  bind_enum<DetectorKind>(m, "DetectorKind",
                          {DetectorKind::orb, DetectorKind::sift, DetectorKind::rsift, DetectorKind::brisk,
                           DetectorKind::kaze, DetectorKind::akaze},
                          "Feature detector of the registration: orb, sift, rsift (RootSIFT), brisk, kaze, akaze.");
  bind_enum<MatcherKind>(m, "MatcherKind", {MatcherKind::bf, MatcherKind::flann, MatcherKind::simd},
                         "Descriptor matcher: bf (brute force, run as RegistrationConfig.matcher_impl says), flann "
                         "(OpenCV FLANN) or simd (geotrack's exact SIMD k-NN, the same matches as bf, faster).");
  bind_enum<EstimatorKind>(m, "EstimatorKind", {EstimatorKind::opencv, EstimatorKind::geotrack},
                           "Robust fitter: opencv (cv::findHomography / estimateAffine*) or geotrack (geotrack's own "
                           "MAGSAC++).");
  bind_enum<OrbImpl>(m, "OrbImpl", {OrbImpl::opencv, OrbImpl::geotrack, OrbImpl::automatic},
                     "ORB implementation: opencv (cv::ORB), geotrack (the same keypoints and descriptors, less "
                     "CPU) or automatic (geotrack on CPUs with AVX2, else opencv).");
  bind_enum<MatcherImpl>(m, "MatcherImpl", {MatcherImpl::opencv, MatcherImpl::geotrack, MatcherImpl::automatic},
                         "Brute-force matcher implementation: opencv (cv::BFMatcher), geotrack (geotrack's exact "
                         "SIMD k-NN: the same matches, less CPU) or automatic (geotrack on CPUs with AVX2, else "
                         "opencv).");
  bind_enum<matching::FilterKind>(
      m, "FilterKind", {matching::FilterKind::ratio, matching::FilterKind::none, matching::FilterKind::distance},
      "Match filter: ratio (best < ratio * second), none (cross-checked matches) or distance (cross-checked, "
      "distance <= min + (max - min) * ratio).");
  bind_enum<robust::ModelKind>(
      m, "ModelKind", {robust::ModelKind::projective, robust::ModelKind::affine, robust::ModelKind::similarity},
      "Transformation family: projective (8-DoF homography), affine (6 DoF) or similarity (4 DoF).");
  bind_enum<app::BoxFormat>(m, "BoxFormat", {app::BoxFormat::automatic, app::BoxFormat::yolo, app::BoxFormat::pixel},
                            "Box file format: auto (.txt = yolo, .csv/.boxes/.pix = pixel), yolo (class xc yc w h, "
                            "normalised) or pixel (xc yc w h, px).");
  using R = RegistrationConfig;
  Config(m, "RegistrationConfig",
         "The registration configuration (paper §3.4.2; defaults: the paper's optimum, ORB 2000 / K_ref 4000, BF, "
         "ratio 0.9, USAC_MAGSAC 38, 2 px, 0.999999, 5000 iterations, downsample 0.5, masks on with margin 0.15). "
         "The fields are keyword arguments of the constructor, of geotrack.register and of geotrack.Registrar.")
      .field("detector", &R::detector, "Feature detector; default orb (the paper).")
      .field("matcher", &R::matcher, "Descriptor matcher; default bf.")
      .field("estimator", &R::estimator, "Robust fitter implementation; default opencv.")
      .field("orb", &R::orb,
             "ORB implementation (identical output, so every choice gives the same estimates); default automatic.")
      .field("matcher_impl", &R::matcher_impl,
             "Brute-force matcher implementation (identical matches, so every choice gives the same estimates); "
             "default automatic.")
      .field("filter", &R::filter, "Match filter; default the ratio test.")
      .field("ratio", &R::ratio, "Ratio test / distance fraction (unitless), (0, 1]; default 0.9.")
      .field("model", &R::model, "Transformation family; default projective.")
      .field("method", &R::method,
             "OpenCV legacy robust-method code (4 LMEDS, 8 RANSAC, 16 RHO, 32 USAC_DEFAULT, 33 USAC_PARALLEL, 35 "
             "USAC_FAST, 36 USAC_ACCURATE, 37 USAC_PROSAC, 38 USAC_MAGSAC); default 38.")
      .field("threshold_px", &R::threshold_px, "Reprojection (inlier) threshold (px), > 0; default 2.")
      .field("confidence", &R::confidence,
             "Probability that the robust fit draws at least one all-inlier sample (unitless), in (0, 1); it sets "
             "the adaptive number of iterations; default 0.999999.")
      .field("max_iterations", &R::max_iterations, "Cap on the robust fit's samples (iterations), > 0; default 5000.")
      .field("max_features", &R::max_features, "K: features detected per frame (count), > 0; default 2000.")
      .field("ref_multiplier", &R::ref_multiplier,
             "K_ref = round(ref_multiplier * K) for the reference frame; default 2.")
      .field("downsample", &R::downsample, "Image resize ratio before detection, (0, 1]; default 0.5.")
      .field("clahe", &R::clahe,
             "Contrast-limited adaptive histogram equalisation of the grey frame before detection (clip limit 1, "
             "8 x 8 tiles); default False.")
      .field("mask", &R::mask,
             "Exclude the vehicle boxes (grown by mask_margin) from feature detection, so features lie on the "
             "static scene (paper §3.4); default True.")
      .field("mask_margin", &R::mask_margin,
             "Growth of each masked box: its width and height enlarged by this fraction of themselves (unitless), "
             ">= 0; default 0.15.")
      .field("benchmark_mode", &R::benchmark_mode, "Failure -> identity (the campaign's policy); default False.")
      .field("sift_precise_upscale", &R::sift_precise_upscale,
             "SIFT's precise upscale; needs OpenCV >= 4.8; default False.")
      .field("detector_threshold", &R::detector_threshold,
             "Fixed BRISK/KAZE/AKAZE threshold (else the model's); default None.");
}

}  // namespace

void bind_registration(py::module_& m) {
  bind_registration_config(m);
  const std::vector<std::string> fields = Config::field_names();
  const std::string reg_sig = keyword_signature(
      "register", "ref, cur, *, ref_boxes=None, cur_boxes=None, config=None, fast=False, box_format='auto'", {fields},
      "tuple");
  const std::string init_sig =
      keyword_signature("__init__", "self, config=None, fast=False, box_format='auto'", {fields}, "None");
  py::options options;
  options.disable_function_signatures();
  m.def(
      "register",
      [](const py::object& ref, const py::object& cur, const py::object& ref_boxes, const py::object& cur_boxes,
         const py::object& config, bool fast, const py::object& box_format, const py::kwargs& kwargs) {
        const RegistrationSetup s = registration_setup(
            config, fast, enum_argument<app::BoxFormat>(box_format, "box_format"), kwargs, "register");
        const cv::Mat r = image_view(ref, "ref"), c = image_view(cur, "cur");
        const std::vector<Box> rb = image_boxes(ref_boxes, "ref_boxes", s.box_format, r);
        const std::vector<Box> cb = image_boxes(cur_boxes, "cur_boxes", s.box_format, c);
        registration::RegistrationReport ref_rep, rep;
        {
          py::gil_scoped_release nogil;
          registration::AnyRegistrar reg = app::make_registrar_for(s.config, s.label);
          ref_rep = reg.set_reference(r, rb);
          rep = reg.register_frame(c, cb);
        }
        return py::make_tuple(matrix_array(rep.ref_from_cur), info_of(rep, ref_rep));
      },
      py::arg("ref"), py::arg("cur"), py::kw_only(), py::arg("ref_boxes") = py::none(),
      py::arg("cur_boxes") = py::none(), py::arg("config") = py::none(), py::arg("fast") = false,
      py::arg("box_format") = "auto",
      (reg_sig +
       "\n\n"
       "The homography H (3, 3) float64 that maps `cur` onto `ref` (pixels; paper §3.4), identical to\n"
       "`geotrack register --json`. Images: uint8 (H, W, 3) BGR or (H, W) grey, C-contiguous (viewed, not copied).\n"
       "Boxes (masked out of the features): (N, 4) x1, y1, x2, y2 in pixels, or a box file (YOLO .txt, pixel .csv;\n"
       "box_format: auto, yolo or pixel).\n"
       "config: a RegistrationConfig, a path or a mapping of registration keys (or a pipeline configuration's\n"
       "stabilo section). fast: geotrack's SIMD matcher and MAGSAC++ (`--matcher simd --estimator geotrack`).\n"
       "Keyword arguments: the fields of RegistrationConfig (detector='sift', max_features=500, mask=False, ...;\n"
       "threshold and max_iters are accepted for threshold_px and max_iterations), applied after config and fast.\n"
       "info: status, fallback, keypoints_ref, keypoints_cur, good_matches, inliers, ms, ms_steps (milliseconds).\n"
       "The GIL is released while registering.")
          .c_str());

  py::class_<PyRegistrar>(m, "Registrar",
                          "Registrar(config=None, fast=False, box_format='auto', **fields): registers a sequence of "
                          "frames onto one reference frame (the stabilisation of paper §3.4). Configuration and "
                          "fields as geotrack.register. Calls from several threads are serialised.")
      .def(py::init<const py::object&, bool, const py::object&, const py::kwargs&>(), py::arg("config") = py::none(),
           py::arg("fast") = false, py::arg("box_format") = "auto", init_sig.c_str())
      .def("set_reference", &PyRegistrar::set_reference, py::arg("image"), py::arg("boxes") = py::none(),
           "set_reference(self, image, boxes=None) -> dict\n\n"
           "Makes `image` the reference (its features computed once; `boxes` masked out). Returns {status, "
           "keypoints_ref, ms}.")
      .def("register", &PyRegistrar::register_image, py::arg("image"), py::arg("boxes") = py::none(),
           "register(self, image, boxes=None) -> tuple\n\n"
           "Registers `image` onto the reference: (H ref_from_cur (3, 3), info). The failure policy of the "
           "program applies (last good homography on failure; identity with benchmark_mode).")
      .def_property_readonly("config", &PyRegistrar::config, "The registration configuration in use (a copy).");
}

}  // namespace geotrack::python
