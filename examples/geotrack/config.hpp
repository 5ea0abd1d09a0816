// SPDX-License-Identifier: MIT
/// @file The geotrack program's configuration: the reference's YAML (`geotrax_default.yaml` key
/// names) mapped onto one struct per stage. Every key of the reference file is known; a key that
/// is not is an error naming the file, line and dotted key path. Sections are added by extending
/// `Config` with a member and registering its keys in `Config::schema()` (one `KeyTable` node per
/// YAML mapping), so stages can grow the file without touching each other's parts.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "geotrack/core/error.hpp"
#include "geotrack/traffic/dimensions.hpp"
#include "geotrack/traffic/postprocess.hpp"

namespace geotrack::cli {

/// `processing:` (frame range shared by extraction and visualisation).
struct ProcessingSection {
  std::int64_t cut_frame_left = 0;                 ///< first frame processed (frames); the reference frame
  std::optional<std::int64_t> cut_frame_right;     ///< last frame (frames); none = the whole video
};

/// `extraction:` (the keys the traffic stage uses; detection keys are kept as given).
struct ExtractionSection {
  std::int64_t min_track_length = 3;  ///< drop tracks with fewer rows (rows)
  bool interpolate = false;           ///< fill gaps by linear interpolation
  traffic::AzimuthFilterEstimator::Options dimension_estimation{};  ///< gsd, eps, r0, theta_bar, tau_c
  std::string model;                  ///< detection model reference (not used by post-processing)
  bool stabilize = true, save_stab = true;
};

/// `georef:` (transformation, filtering, processing; matching belongs to registration).
struct GeorefSection {
  std::string source_crs = "epsg:4326";       ///< CRS of the orthophoto affine; only WGS84 is supported
  std::string target_crs = "epsg:5186";       ///< local CRS (geo::crs_from_name)
  std::optional<double> cutout_width_px = 15000;  ///< original cut-out width for the centre-file source (px)
  std::string filter_type = "gaussian";       ///< speed smoother: gaussian or savgol
  double kernel_size = 14;                    ///< Gaussian sigma or Savitzky-Golay window (frames)
  std::int64_t min_traj_length = 15;          ///< output filter (non-interpolated rows)
  double visibility_margin = 4;               ///< visibility flag margin (px)
  std::int64_t ref_frame = 0;                 ///< reference frame of the stabilisation
  bool use_master = true, recompute = false;  ///< master-frame registration options
  std::optional<std::string> geo_source;      ///< metadata-tif, text-file, center-text-file; none = auto
};

/// A YAML mapping's known keys: each key runs a handler (a scalar setter or a nested table).
class KeyTable {
 public:
  using Handler = std::function<void(const YAML::Node&, const std::string& path)>;
  KeyTable& on(std::string key, Handler h) {
    handlers_[std::move(key)] = std::move(h);
    return *this;
  }
  /// Accepts the key and whatever it holds (sections another stage reads).
  KeyTable& ignore(std::string key) {
    return on(std::move(key), [](const YAML::Node&, const std::string&) {});
  }
  /// Parses `node` (a mapping or null). @throws Error naming `file`, line and the dotted key.
  void parse(const YAML::Node& node, const std::string& path, const std::string& file) const {
    if (!node || node.IsNull()) return;
    if (!node.IsMap()) throw make_error({file, node.Mark().line + 1, path}, "expected a mapping");
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      const std::string full = path.empty() ? key : path + "." + key;
      const auto it = handlers_.find(key);
      if (it == handlers_.end()) throw make_error({file, kv.first.Mark().line + 1, full}, "unknown configuration key");
      try {
        it->second(kv.second, full);
      } catch (const YAML::Exception& e) {
        throw make_error({file, kv.second.Mark().line + 1, full}, std::string("bad value: ") + e.what());
      }
    }
  }
  /// A nested table parsed from the same file.
  static Handler nested(std::shared_ptr<KeyTable> t, std::shared_ptr<std::string> file) {
    return [t, file](const YAML::Node& n, const std::string& p) { t->parse(n, p, *file); };
  }

 private:
  std::map<std::string, Handler> handlers_;
};

/// The whole configuration, defaults = geotrax_default.yaml.
struct Config {
  ProcessingSection processing;
  ExtractionSection extraction;
  GeorefSection georef;
  // Stages that read more sections add their members here and their keys in schema().

  /// Loads a YAML file over the defaults. @throws Error naming file, line and key.
  static Config from_yaml_file(const std::filesystem::path& path) {
    Config c;
    c.merge_yaml_file(path);
    return c;
  }
  void merge_yaml_file(const std::filesystem::path& path) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(path.string());
    } catch (const YAML::BadFile&) {
      throw make_error({path.string()}, "cannot open configuration file");
    } catch (const YAML::Exception& e) {
      throw make_error({path.string(), e.mark.line + 1}, std::string("YAML syntax error: ") + e.msg);
    }
    auto file = std::make_shared<std::string>(path.string());
    schema(file)->parse(root, "", *file);
  }

  /// The key tree. Setters write into *this, so the Config must outlive the returned table.
  std::shared_ptr<KeyTable> schema(const std::shared_ptr<std::string>& file) {
    auto set = [](auto& field) {
      return [&field](const YAML::Node& n, const std::string&) {
        using T = std::decay_t<decltype(field)>;
        if constexpr (std::is_same_v<T, std::optional<std::int64_t>> || std::is_same_v<T, std::optional<double>> ||
                      std::is_same_v<T, std::optional<std::string>>) {
          if (n.IsNull()) field.reset();
          else field = n.as<typename T::value_type>();
        } else {
          field = n.as<T>();
        }
      };
    };
    auto table = [&](auto&& fill) {
      auto t = std::make_shared<KeyTable>();
      fill(*t);
      return KeyTable::nested(t, file);
    };
    auto root = std::make_shared<KeyTable>();
    root->ignore("input").ignore("output").ignore("batch").ignore("stabilo").ignore("visualization");
    root->ignore("plotting").ignore("ultralytics").ignore("tracker");
    root->on("processing", table([&](KeyTable& t) {
      t.on("cut_frame_left", set(processing.cut_frame_left)).on("cut_frame_right", set(processing.cut_frame_right));
    }));
    auto& de = extraction.dimension_estimation;
    root->on("extraction", table([&](KeyTable& t) {
      t.on("model", set(extraction.model)).ignore("class_rename").on("stabilize", set(extraction.stabilize));
      t.on("save_stab", set(extraction.save_stab)).on("min_track_length", set(extraction.min_track_length));
      t.on("interpolate", set(extraction.interpolate));
      t.on("dimension_estimation", table([&](KeyTable& d) {
        d.on("gsd", set(de.gsd_m_per_px)).on("eps", set(de.visibility.margin_px)).on("r0", set(de.r_m));
        d.on("theta_bar", set(de.theta_bar_deg));
        d.on("tau_c", [&de, file](const YAML::Node& n, const std::string& p) {
          if (!n.IsMap()) throw make_error({*file, n.Mark().line + 1, p}, "expected a mapping class id -> ratio");
          for (const auto& kv : n) {
            const int c = kv.first.as<int>();
            if (c == -1) de.kappa_unknown = kv.second.as<double>();
            else if (c >= 0) de.kappa[c] = kv.second.as<double>();
            else throw make_error({*file, kv.first.Mark().line + 1, p + "." + kv.first.as<std::string>()}, "unknown class id");
          }
        });
      }));
    }));
    root->on("georef", table([&](KeyTable& t) {
      t.on("transformation", table([&](KeyTable& x) {
        x.on("source_crs", set(georef.source_crs)).on("target_crs", set(georef.target_crs));
        x.on("cutout_width_px", set(georef.cutout_width_px));
      }));
      t.ignore("matching");  // registration's keys (master frame / orthophoto matching)
      t.on("filtering", table([&](KeyTable& f) {
        f.on("filter_type", set(georef.filter_type)).on("kernel_size", set(georef.kernel_size));
        f.on("min_traj_length", set(georef.min_traj_length)).on("visibility_margin", set(georef.visibility_margin));
      }));
      t.on("processing", table([&](KeyTable& p) {
        p.on("ref_frame", set(georef.ref_frame)).on("use_master", set(georef.use_master));
        p.on("recompute", set(georef.recompute)).on("geo_source", set(georef.geo_source));
      }));
    }));
    return root;
  }

  /// The post-processing options these settings give (frame size and fps come from the caller).
  /// @throws Error for values outside their ranges (naming the YAML key).
  [[nodiscard]] traffic::PostprocessOptions postprocess_options(double width_px, double height_px, double fps) const {
    traffic::PostprocessOptions o;
    o.visibility = {width_px, height_px, georef.visibility_margin};
    o.kinematics.fps = fps;
    if (georef.min_traj_length < 0) throw make_error({"", 0, "georef.filtering.min_traj_length"}, "must be >= 0", std::to_string(georef.min_traj_length));
    o.output_filter.min_rows = georef.min_traj_length;
    if (extraction.min_track_length < 1) throw make_error({"", 0, "extraction.min_track_length"}, "must be >= 1", std::to_string(extraction.min_track_length));
    o.min_track.min_rows = extraction.min_track_length;
    o.interpolate = extraction.interpolate;
    if (georef.filter_type != "gaussian" && georef.filter_type != "savgol")
      throw make_error({"", 0, "georef.filtering.filter_type"}, "must be gaussian or savgol", georef.filter_type);
    if (!(georef.kernel_size >= 1)) throw make_error({"", 0, "georef.filtering.kernel_size"}, "must be >= 1", std::to_string(georef.kernel_size));
    if (georef.source_crs != "epsg:4326" && georef.source_crs != "EPSG:4326")
      throw make_error({"", 0, "georef.transformation.source_crs"}, "only epsg:4326 (WGS84) is supported", georef.source_crs);
    validate(o);
    return o;
  }
  /// The dimension estimator options with the frame size filled in.
  [[nodiscard]] traffic::AzimuthFilterEstimator::Options dimension_options(double width_px, double height_px) const {
    auto d = extraction.dimension_estimation;
    d.visibility.frame_width_px = width_px, d.visibility.frame_height_px = height_px;
    return d;
  }
  /// Savitzky-Golay window from kernel_size: the odd number at or above it.
  [[nodiscard]] int savgol_window() const {
    const int k = static_cast<int>(std::lround(georef.kernel_size));
    return k % 2 == 1 ? k : k + 1;
  }
};

}  // namespace geotrack::cli
