// SPDX-License-Identifier: MIT
/// @file Bindings of the metrics: MOT (CLEAR-MOT, Identity, HOTA: `geotrack mot-eval --json`),
/// detection (precision, recall, mAP: `geotrack det-eval --json`), the registration's mean corner
/// error and HEA (paper eq. 6).
#include "common.hpp"
#include "det_eval.hpp"
#include "geotrack/metrics/mot.hpp"
#include "geotrack/metrics/registration.hpp"
#include "mot_eval.hpp"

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

}  // namespace

void bind_metrics(py::module_& m) {
  m.def("_options_detection", [] {
    CLI::App app;
    cli::DetEvalArgs a;
    cli::add_det_eval_options(&app, a);
    return option_table(app);
  });
  m.def(
      "_mot",
      [](const py::object& gt, const py::object& ts, double iou) {
        const io::MotTable g = mot_from(gt, "gt"), t = mot_from(ts, "ts");
        metrics::MotEvaluation e;
        {
          py::gil_scoped_release nogil;
          e = metrics::evaluate_mot(g, t, {.iou_threshold = iou});
        }
        return to_python(cli::mot_eval_json(e));
      },
      py::arg("gt"), py::arg("ts"), py::arg("iou") = metrics::MotEvalOptions{}.iou_threshold);
  m.def(
      "_detection",
      [](const py::object& pred, const py::object& gt, const py::kwargs& kwargs) {
        cli::DetEvalArgs a;
        CLI::App app;
        cli::add_det_eval_options(&app, a);
        parse_options(app, kwargs, "detection");
        if (is_path(pred) != is_path(gt))
          throw py::type_error("detection(): give pred and gt both as paths or both as arrays");
        metrics::DetectionReport rep;
        if (is_path(pred)) {
          a.pred = path_text(pred, "pred"), a.gt = path_text(gt, "gt");
          py::gil_scoped_release nogil;
          rep = cli::evaluate_detection_files(a).report;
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
          rep = metrics::DetectionEvaluator(cli::detection_eval_options(a)).evaluate(images);
        }
        return to_python(cli::detection_json(rep));
      },
      py::arg("pred"), py::arg("gt"));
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
