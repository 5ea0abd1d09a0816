// SPDX-License-Identifier: MIT
/// @file Bindings of the metrics: MOT (CLEAR-MOT, Identity, HOTA: `geotrack mot-eval --json`),
/// detection (precision, recall, mAP: `geotrack det-eval --json`; geotrack.DetectionEvalConfig),
/// the registration's mean corner error and HEA (paper eq. 6), through the application layer
/// (geotrack/app/evaluate.hpp).
#include "common.hpp"
#include "config_class.hpp"
#include "geotrack/app/evaluate.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/metrics/mot.hpp"
#include "geotrack/metrics/registration.hpp"

namespace geotrack::python {

namespace {

/// Per-image boxes for the detection metrics: a list (paired by position) or a mapping (paired by
/// key) of (N, cols) arrays x1, y1, x2, y2[, score], class.
std::map<std::string, Detections> image_boxes(const py::object& obj, const char* arg, bool with_score) {
  std::map<std::string, Detections> out;
  const auto one = [&](const py::handle& v, const std::string& key) {
    const std::string what = std::string(arg) + "[" + key + "]";
    if (with_score) {
      out[key] = detections_from(v, what);
      return;
    }
    const auto a = float_array(v, what.c_str());
    if (!(a.ndim() == 1 && a.shape(0) == 0) && (a.ndim() != 2 || a.shape(1) != 5))
      throw py::value_error(what + ": expected an (N, 5) array x1, y1, x2, y2, class (pixels), got shape " +
                            shape_text(a));
    Detections d;
    if (a.ndim() == 2) {
      const auto r = a.unchecked<2>();
      for (py::ssize_t i = 0; i < a.shape(0); ++i)
        d.push_back({Box::from_xyxy({r(i, 0), r(i, 1), r(i, 2), r(i, 3)}), static_cast<ClassId>(r(i, 4)), 1.0});
    }
    out[key] = std::move(d);
  };
  if (py::isinstance<py::dict>(obj)) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(obj)) one(v, py::str(k));
  } else if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    std::size_t i = 0;
    char key[32];
    for (const auto& v : obj) {
      std::snprintf(key, sizeof key, "%012zu", i++);  // keeps the list order in the map
      one(v, key);
    }
  } else {
    throw py::type_error(std::string(arg) + ": expected a path, a list or a dict of per-image arrays, got " +
                         type_name(obj));
  }
  return out;
}

using app::DetectionEvalConfig;
using EvalConfig = ConfigClass<DetectionEvalConfig>;

void bind_detection_config(py::module_& m) {
  using app::DetectionSetFormat;
  bind_enum<DetectionSetFormat>(
      m, "DetectionSetFormat",
      {DetectionSetFormat::automatic, DetectionSetFormat::yolo, DetectionSetFormat::coco, DetectionSetFormat::voc},
      "The form of a detection set: auto (a .json file is COCO, a folder of .xml VOC, of .txt YOLO), yolo, coco "
      "or voc.");
  bind_enum<metrics::PrTail>(m, "PrTail", {metrics::PrTail::ramp_to_zero, metrics::PrTail::step_to_zero},
                             "PR curve beyond the last recall: ramp (to (1, 0), the YOLO validators') or step "
                             "(precision 0, COCO-style).");
  using D = DetectionEvalConfig;
  EvalConfig(m, "DetectionEvalConfig",
             "The options of a detection evaluation (geotrack.metrics.detection; defaults: the YOLO validators' "
             "conventions, paper Table 3).")
      .field("format", &D::format, "Format of both sets; default auto.")
      .field("gt_format", &D::gt_format, "Format of the ground truth only; None = format.")
      .field("pred_format", &D::pred_format, "Format of the predictions only; None = format.")
      .field("classes", &D::classes, "Evaluate only these class ids; empty = all.")
      .field("names", &D::names,
             "Class names by id, for VOC names and the table (a list, or a comma-separated string); empty = car, "
             "bus, truck, motorcycle, pedestrian, bicycle (COCO: its categories).")
      .field("conf", &D::conf,
             "Confidence threshold of precision, recall, confusion matrix and centre error (unitless), [0, 1]; AP "
             "uses every prediction; default 0.25.")
      .field("image_size", &D::image_size,
             "Image size (width, height) in px for YOLO labels (or 'WxH'); None = the image beside each label file, "
             "or the ground truth's size.")
      .field("gsd_cm", &D::gsd_cm,
             "Ground sampling distance (cm/px) for the centre error in cm, >= 0; 0 = none (gsd is accepted too).")
      .field("tail", &D::tail, "PR curve beyond the last recall: ramp (default) or step.")
      .field("group_ties", &D::group_ties, "One PR point per distinct confidence; default False: one per prediction.")
      .field("coco_zero_based", &D::coco_zero_based,
             "Map COCO categories to 0..K-1 in id order; default False: class = category_id.");
}

/// The detection evaluation options of a call: `config` (None or a DetectionEvalConfig), then the
/// keyword arguments (its fields; `gsd` for gsd_cm, image_size as 'WxH' and names as a
/// comma-separated string accepted).
DetectionEvalConfig detection_config(const py::object& config, const py::kwargs& kwargs) {
  DetectionEvalConfig c;
  if (py::isinstance<DetectionEvalConfig>(config))
    c = config.cast<DetectionEvalConfig>();
  else if (!config.is_none())
    throw py::type_error("config: expected None or a DetectionEvalConfig, got " + type_name(config));
  py::dict kw = py::dict(kwargs);
  rename_keyword(kw, "gsd", "gsd_cm", "detection");
  if (kw.contains("image_size") && py::isinstance<py::str>(kw["image_size"])) {
    const std::string text = py::str(kw["image_size"]);
    const auto [w, h] = parse_wxh(text, {"", 0, "image_size"});
    kw["image_size"] = py::make_tuple(w, h);
  }
  if (kw.contains("names") && py::isinstance<py::str>(kw["names"])) {
    py::list names;
    const std::string text = py::str(kw["names"]);
    for (const auto f : split(text, ',')) names.append(py::str(std::string(f)));
    kw["names"] = names;
  }
  EvalConfig::set_fields(c, py::reinterpret_borrow<py::kwargs>(kw), "detection");
  app::validate(c);
  return c;
}

}  // namespace

void bind_metrics(py::module_& m) {
  bind_detection_config(m);
  m.def(
      "_mot",
      [](const py::object& gt, const py::object& ts, double iou) {
        const io::MotTable g = mot_from(gt, "gt"), t = mot_from(ts, "ts");
        metrics::MotEvaluation e;
        {
          py::gil_scoped_release nogil;
          e = metrics::evaluate_mot(g, t, {.iou_threshold = iou});
        }
        return to_python(app::mot_eval_json(e));
      },
      py::arg("gt"), py::arg("ts"), py::arg("iou") = metrics::MotEvalOptions{}.iou_threshold);
  {
    py::options options;
    options.disable_function_signatures();
    const std::string sig =
        keyword_signature("_detection", "pred, gt, *, config=None", {EvalConfig::field_names(), {"gsd"}}, "dict");
    m.def(
        "_detection",
        [](const py::object& pred, const py::object& gt, const py::object& config, const py::kwargs& kwargs) {
          const DetectionEvalConfig c = detection_config(config, kwargs);
          if (is_path(pred) != is_path(gt))
            throw py::type_error("detection(): give pred and gt both as paths or both as arrays");
          metrics::DetectionReport rep;
          if (is_path(pred)) {
            const std::string p = path_text(pred, "pred"), g = path_text(gt, "gt");
            py::gil_scoped_release nogil;
            rep = app::evaluate_detection_files(g, p, c).report;
          } else {
            const auto p = image_boxes(pred, "pred", true);
            const auto g = image_boxes(gt, "gt", false);
            const bool by_position = !py::isinstance<py::dict>(pred);
            if (by_position && p.size() != g.size())
              throw py::value_error("detection(): pred has " + std::to_string(p.size()) + " images, gt " +
                                    std::to_string(g.size()));
            std::vector<metrics::EvalImage> images;
            for (const auto& [name, boxes] : g) {
              const auto it = p.find(name);
              images.push_back({boxes, it == p.end() ? Detections{} : it->second});
            }
            for (const auto& [name, boxes] : p)
              if (!g.count(name)) images.push_back({{}, boxes});
            py::gil_scoped_release nogil;
            rep = metrics::DetectionEvaluator(app::detection_eval_options(c)).evaluate(images);
          }
          return to_python(app::detection_json(rep));
        },
        py::arg("pred"), py::arg("gt"), py::kw_only(), py::arg("config") = py::none(),
        (sig + "\n\nThe metrics of geotrack.metrics.detection (see there).").c_str());
  }
  m.def(
      "corner_error",
      [](const py::object& h_est, const py::object& h_true, double width, double height) {
        return metrics::mean_corner_error(homography_from(h_true, "H_true"), homography_from(h_est, "H_est"), width,
                                          height);
      },
      py::arg("H_est"), py::arg("H_true"), py::arg("width"), py::arg("height"),
      "Mean corner error (px): the mean over the image corners (0, 0), (W, 0), (W, H), (0, H) of |c - "
      "H_est(H_true(c))|,\n"
      "H_true the homography applied to the image (distorted_from_original), H_est the registration's estimate\n"
      "(original_from_distorted). +inf when a corner maps to infinity.");
  m.def(
      "hea",
      [](const py::object& errors, double threshold) {
        const auto a = float_array(errors, "errors");
        if (a.ndim() != 1)
          throw py::value_error("errors: expected a 1-D array of mean corner errors (px), got shape " + shape_text(a));
        return metrics::hea(std::span<const double>(a.data(), static_cast<std::size_t>(a.shape(0))), threshold);
      },
      py::arg("errors"), py::arg("threshold") = 1.0,
      "Homography estimation accuracy (paper eq. 6): the fraction of mean corner errors strictly below threshold (px); "
      "NaN for none.");
}

}  // namespace geotrack::python
