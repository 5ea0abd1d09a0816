// SPDX-License-Identifier: MIT
/// @file Bindings of the core types: geotrack.Error, image files, the TrackTable, the track file
/// and the dataset CSV (io/tracks.hpp, io/dataset_csv.hpp).
#include <opencv2/imgcodecs.hpp>

#include "common.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/tracks.hpp"
#include "track_table.hpp"

namespace geotrack::python {

namespace {

/// The columns of a track table by the track file's names, as owning arrays.
py::dict track_columns(const TrackTable& t) {
  py::dict d;
  d["frame"] = column<std::int64_t>(t.frame);
  d["id"] = column<std::int64_t>(t.id);
  d["xc"] = column<double>(t.cx), d["yc"] = column<double>(t.cy), d["w"] = column<double>(t.w),
  d["h"] = column<double>(t.h);
  d["xc_s"] = column<double>(t.cx_s), d["yc_s"] = column<double>(t.cy_s), d["w_s"] = column<double>(t.w_s);
  d["h_s"] = column<double>(t.h_s);
  d["class"] = column<std::int64_t>(t.class_id);
  d["conf"] = column<double>(t.score);
  d["len_px"] = column<double>(t.length_px), d["wid_px"] = column<double>(t.width_px);
  if (t.has_interpolated_column) d["is_interp"] = column<bool>(t.interpolated);
  return d;
}

/// The inverse of track_columns. @throws KeyError/ValueError naming the column.
TrackTable table_from_columns(const py::handle& cols) {
  if (!py::hasattr(cols, "__getitem__"))
    throw py::type_error("columns: expected a mapping of column name -> array, got " + type_name(cols));
  const auto has = [&](const char* k) { return py::bool_(cols.attr("__contains__")(k)).cast<bool>(); };
  std::size_t n = 0;
  bool first = true;
  const auto get = [&](const char* k) {
    if (!has(k)) throw py::key_error(std::string("columns: missing the column '") + k + "'");
    auto a = float_array(cols[py::str(k)], k);
    if (a.ndim() != 1)
      throw py::value_error(std::string("columns['") + k + "']: expected a 1-D array, got shape " + shape_text(a));
    if (first) n = static_cast<std::size_t>(a.shape(0)), first = false;
    if (static_cast<std::size_t>(a.shape(0)) != n)
      throw py::value_error(std::string("columns['") + k + "']: " + std::to_string(a.shape(0)) +
                            " rows, the others have " + std::to_string(n));
    return a;
  };
  TrackTable t;
  const auto fill = [&](const char* k, auto& col, bool integral) {
    const auto a = get(k);
    const auto r = a.unchecked<1>();
    col.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = r(static_cast<py::ssize_t>(i));
      if (integral && (!std::isfinite(v) || v != std::floor(v)))
        throw py::value_error(std::string("columns['") + k + "'][" + std::to_string(i) +
                              "]: expected an integer, got " + std::string(py::repr(py::float_(v))));
      col[i] = static_cast<std::remove_reference_t<decltype(col[0])>>(v);
    }
  };
  fill("frame", t.frame, true), fill("id", t.id, true);
  fill("xc", t.cx, false), fill("yc", t.cy, false), fill("w", t.w, false), fill("h", t.h, false);
  fill("xc_s", t.cx_s, false), fill("yc_s", t.cy_s, false), fill("w_s", t.w_s, false), fill("h_s", t.h_s, false);
  fill("class", t.class_id, true), fill("conf", t.score, false), fill("len_px", t.length_px, false),
      fill("wid_px", t.width_px, false);
  t.has_interpolated_column = has("is_interp");
  if (t.has_interpolated_column)
    fill("is_interp", t.interpolated, true);
  else
    t.interpolated.assign(n, 0);
  return t;
}

}  // namespace

py::list dataset_columns(const traffic::DatasetTable& d) {
  py::list out;
  const auto add = [&](const char* name, py::object v) { out.append(py::make_tuple(name, std::move(v))); };
  add("Vehicle_ID", column<std::int64_t>(d.vehicle_id));
  if (d.has_timestamp) add("Timestamp", py::cast(d.timestamp));
  add("Frame_Number", column<std::int64_t>(d.frame));
  add("Ortho_X", column<double>(d.ortho_x)), add("Ortho_Y", column<double>(d.ortho_y));
  add("Local_X", column<double>(d.local_x)), add("Local_Y", column<double>(d.local_y));
  add("Latitude", column<double>(d.latitude)), add("Longitude", column<double>(d.longitude));
  add("Vehicle_Length", column<double>(d.length_m)), add("Vehicle_Width", column<double>(d.width_m));
  add("Vehicle_Class", column<std::int64_t>(d.vehicle_class));
  add("Vehicle_Speed", column<double>(d.speed_kmh)), add("Vehicle_Acceleration", column<double>(d.accel_mps2));
  if (d.has_road) {
    add("Road_Section", py::cast(d.road_section));
    py::array_t<double> lane(static_cast<py::ssize_t>(d.size()));
    for (std::size_t i = 0; i < d.size(); ++i)
      lane.mutable_data()[i] = d.lane[i] == traffic::kNoLane ? std::nan("") : static_cast<double>(d.lane[i]);
    add("Lane_Number", lane);
  }
  add("Visibility", column<std::int64_t>(d.visibility));
  if (d.has_interpolated) add("Is_Interpolated", column<std::int64_t>(d.interpolated));
  if (d.has_uncertainty) {
    add("Position_Sigma", column<double>(d.position_sigma_m)), add("Speed_Sigma", column<double>(d.speed_sigma_kmh));
    add("Length_Sigma", column<double>(d.length_sigma_m)), add("Width_Sigma", column<double>(d.width_sigma_m));
  }
  return out;
}

namespace {

/// A dataset table from named columns (the CSV's names; Timestamp, Road_Section/Lane_Number and
/// Is_Interpolated optional). @throws KeyError/ValueError naming the column.
traffic::DatasetTable dataset_from_columns(const py::dict& cols) {
  traffic::DatasetTable d;
  std::size_t n = 0;
  bool first = true;
  const auto length = [&](const char* k, std::size_t m) {
    if (first) n = m, first = false;
    if (m != n)
      throw py::value_error(std::string("column '") + k + "': " + std::to_string(m) + " rows, the others have " +
                            std::to_string(n));
  };
  const auto get = [&](const char* k) {
    if (!cols.contains(k)) throw py::key_error(std::string("the dataset lacks the column '") + k + "'");
    auto a = float_array(cols[k], k);
    if (a.ndim() != 1)
      throw py::value_error(std::string("column '") + k + "': expected 1-D, got shape " + shape_text(a));
    length(k, static_cast<std::size_t>(a.shape(0)));
    return a;
  };
  const auto floats = [&](const char* k, std::vector<double>& col) {
    const auto a = get(k);
    col.assign(a.data(), a.data() + a.shape(0));
  };
  const auto ints = [&](const char* k, auto& col) {
    const auto a = get(k);
    col.resize(static_cast<std::size_t>(a.shape(0)));
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      const double v = a.data()[i];
      if (!std::isfinite(v) || v != std::floor(v))
        throw py::value_error(std::string("column '") + k + "', row " + std::to_string(i) +
                              ": expected an integer, got " + std::string(py::repr(py::float_(v))));
      col[static_cast<std::size_t>(i)] = static_cast<std::remove_reference_t<decltype(col[0])>>(v);
    }
  };
  const auto strings = [&](const char* k, std::vector<std::string>& col) {
    col.clear();
    for (const auto& e : cols[k]) col.push_back(py::str(e));
    length(k, col.size());
  };
  ints("Vehicle_ID", d.vehicle_id);
  d.has_timestamp = cols.contains("Timestamp");
  if (d.has_timestamp) strings("Timestamp", d.timestamp);
  ints("Frame_Number", d.frame);
  floats("Ortho_X", d.ortho_x), floats("Ortho_Y", d.ortho_y), floats("Local_X", d.local_x),
      floats("Local_Y", d.local_y);
  floats("Latitude", d.latitude), floats("Longitude", d.longitude);
  floats("Vehicle_Length", d.length_m), floats("Vehicle_Width", d.width_m);
  ints("Vehicle_Class", d.vehicle_class);
  floats("Vehicle_Speed", d.speed_kmh), floats("Vehicle_Acceleration", d.accel_mps2);
  d.has_road = cols.contains("Road_Section") && cols.contains("Lane_Number");
  if (d.has_road) {
    strings("Road_Section", d.road_section);
    const auto a = get("Lane_Number");
    d.lane.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = a.data()[i];
      d.lane[i] = std::isnan(v) ? traffic::kNoLane : static_cast<std::int64_t>(v);
    }
  }
  ints("Visibility", d.visibility);
  d.has_interpolated = cols.contains("Is_Interpolated");
  if (d.has_interpolated) ints("Is_Interpolated", d.interpolated);
  d.has_uncertainty = cols.contains("Position_Sigma");
  if (d.has_uncertainty) {
    floats("Position_Sigma", d.position_sigma_m), floats("Speed_Sigma", d.speed_sigma_kmh);
    floats("Length_Sigma", d.length_sigma_m), floats("Width_Sigma", d.width_sigma_m);
  }
  // Absent optional columns still have one (unused) entry per row.
  if (!d.has_timestamp) d.timestamp.assign(n, {});
  if (!d.has_road) d.road_section.assign(n, {}), d.lane.assign(n, traffic::kNoLane);
  if (!d.has_interpolated) d.interpolated.assign(n, 0);
  return d;
}

}  // namespace

void bind_core(py::module_& m) {
  // Never destroyed: the type lives as long as the interpreter.
  static auto* error = new py::exception<Error>(m, "Error", PyExc_ValueError);
  error->attr("__module__") = "geotrack";
  error->attr("__doc__") =
      "Bad configuration or malformed input (geotrack::Error): the message names the file, line, field and value.\n"
      "A subclass of ValueError.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error->ptr(), e.what());
    } catch (const Cancelled&) {
      PyErr_SetString(PyExc_KeyboardInterrupt, "");
    }
  });

  m.def(
      "read_image",
      [](const py::object& path, bool grey) {
        const std::string p = path_text(path, "path");
        cv::Mat img;
        {
          py::gil_scoped_release nogil;
          if (!std::filesystem::exists(p)) throw make_error({p}, "image file not found");
          img = cv::imread(p, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
          if (img.empty()) throw make_error({p}, "cannot decode the image");
        }
        return image_copy(img);
      },
      py::arg("path"), py::arg("grey") = false,
      "Reads an image as the geotrack program does (cv::imread): a uint8 (H, W, 3) BGR array, or (H, W) with "
      "grey=True.");
  m.def(
      "write_image",
      [](const py::object& path, const py::object& image) {
        const std::string p = path_text(path, "path");
        const cv::Mat img = image_view(image, "image");
        py::gil_scoped_release nogil;
        const std::filesystem::path target(p);
        const std::filesystem::path tmp =
            target.parent_path() / (target.stem().string() + ".tmp" + target.extension().string());
        if (!cv::imwrite(tmp.string(), img))
          throw make_error({p}, "cannot write the image (unknown extension or unwritable folder)");
        std::filesystem::rename(tmp, target);
      },
      py::arg("path"), py::arg("image"),
      "Writes a uint8 (H, W) or (H, W, 3) BGR image (format from the extension, cv::imwrite), atomically.");
  m.def(
      "_mat_view",
      [](const py::object& image) {
        const cv::Mat v = image_view(image, "image");
        py::dict d;
        d["data"] = reinterpret_cast<std::uintptr_t>(v.data);
        d["rows"] = v.rows, d["cols"] = v.cols, d["channels"] = v.channels(), d["step"] = v.step[0];
        return d;
      },
      py::arg("image"),
      "Diagnostic: the cv::Mat view geotrack makes of an image argument (data pointer, rows, cols, channels, step).");

  py::class_<PyTrackTable>(m, "TrackTable",
                           "The geo-trax track table: one row per (frame, track), columns frame, id, xc, yc, w, h "
                           "(raw box, px), xc_s, yc_s, w_s, h_s (stabilised box, reference-frame px), class, conf, "
                           "len_px, wid_px (pixel dimensions) [, is_interp].")
      .def(py::init<>())
      .def_static(
          "read",
          [](const py::object& path) {
            const std::string p = path_text(path, "path");
            PyTrackTable t;
            py::gil_scoped_release nogil;
            t.table = io::read_tracks(p);
            return t;
          },
          py::arg("path"), "Reads a geo-trax track file (<video>.txt, 14 or 15 columns).")
      .def_static(
          "from_columns",
          [](const py::object& cols) {
            PyTrackTable t;
            t.table = table_from_columns(cols);
            return t;
          },
          py::arg("columns"), "A table from a mapping (dict, DataFrame) of the track file's column names to arrays.")
      .def("__len__", [](const PyTrackTable& t) { return t.table.size(); })
      .def("__repr__",
           [](const PyTrackTable& t) {
             return "<geotrack.TrackTable: " + std::to_string(t.table.size()) + " rows, " +
                    std::to_string(t.table.index_by_id().size()) + " tracks>";
           })
      .def(
          "columns", [](const PyTrackTable& t) { return track_columns(t.table); },
          "The columns as a dict of owning numpy arrays (frame, id, class: int64; is_interp: bool; others float64).")
      .def(
          "write",
          [](const PyTrackTable& t, const py::object& path) {
            const std::string p = path_text(path, "path");
            py::gil_scoped_release nogil;
            io::write_tracks(p, t.table);
          },
          py::arg("path"), "Writes the geo-trax track file (the bytes geotrack extract writes), atomically.")
      .def_property_readonly(
          "homographies",
          [](const PyTrackTable& t) -> py::object {
            if (!t.ref_from_cur) return py::none();
            py::dict d;
            for (const auto& [k, h] : *t.ref_from_cur) d[py::int_(k)] = matrix_array(h);
            return d;
          },
          "The stabilisation homographies ref_from_cur by 0-based frame ((3, 3) arrays; _vid_transf.txt), or None.")
      .def(
          "write_vid_transf",
          [](const PyTrackTable& t, const py::object& path) {
            if (!t.ref_from_cur)
              throw py::value_error("write_vid_transf: this table has no homographies (it was not extracted)");
            const std::string p = path_text(path, "path");
            py::gil_scoped_release nogil;
            io::write_vid_transf(p, *t.ref_from_cur);
          },
          py::arg("path"),
          "Writes the homographies as <video>_vid_transf.txt (the bytes geotrack extract writes), atomically.")
      .def_property_readonly(
          "video",
          [](const PyTrackTable& t) -> py::object {
            if (!t.video) return py::none();
            py::dict d;
            d["width"] = t.video->width, d["height"] = t.video->height, d["fps"] = t.video->fps;
            return d;
          },
          "The extracted video's frame size (px) and rate (frames/s) as a dict, or None.")
      .def_property_readonly(
          "summary", [](const PyTrackTable& t) { return to_python(t.summary); },
          "The extraction's run summary (frames, timings per stage in ms: the keys of geotrack extract "
          "--summary-json), or None.");

  m.def(
      "_dataset_columns",
      [](const py::object& path) {
        const std::string p = path_text(path, "path");
        traffic::DatasetTable d;
        {
          py::gil_scoped_release nogil;
          d = io::read_dataset(p);
        }
        return dataset_columns(d);
      },
      py::arg("path"), "Reads a dataset CSV: [(column, values)] in the file's column order.");
  m.def(
      "_write_dataset_csv",
      [](const py::dict& cols, const py::object& path) {
        const traffic::DatasetTable d = dataset_from_columns(cols);
        const std::string p = path_text(path, "path");
        py::gil_scoped_release nogil;
        io::write_dataset(p, d);
      },
      py::arg("columns"), py::arg("path"), "Writes the dataset CSV from named columns, atomically.");
}

}  // namespace geotrack::python
