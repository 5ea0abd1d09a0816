// SPDX-License-Identifier: MIT
/// @file `geotrack visualize VIDEO`: an annotated video (class colours, IDs, speed labels, fading
/// trails; original or stabilised view, axis-aligned or oriented boxes) and/or a PNG of all
/// trajectories over the orthophoto or the reference frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli_overrides.hpp"
#include "command.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/pipeline/video.hpp"
#include "geotrack/traffic/oriented_boxes.hpp"
#include "geotrack/app/outputs.hpp"
#include "geotrack/app/progress.hpp"

namespace geotrack::cli {
namespace cmd_visualize {  // not anonymous: the program is a unity build (CMakeLists.txt)

/// BGR colour per class (0 car, 1 bus, 2 truck, 3 motorcycle; others grey).
cv::Scalar class_colour(ClassId c) {
  switch (c) {
    case 0:
      return {65, 176, 118};  // green
    case 1:
      return {217, 116, 50};  // blue
    case 2:
      return {0, 157, 255};  // orange
    case 3:
      return {180, 97, 255};  // pink
    default:
      return {160, 160, 160};
  }
}
const char* class_name(ClassId c) {
  static const char* names[] = {"car", "bus", "truck", "moto"};
  return c >= 0 && c < 4 ? names[c] : "obj";
}

struct VisArgs {
  std::string video, tracks, vid_transf, csv, out, png, ortho, config;
  int mode = -1;                                                                 // -1: from the configuration
  int tail = -1;                                                                 // -1: from the configuration
  double heading_smoothing = -1, heading_min_speed = -1, edge_clip_margin = -1;  // -1: from the configuration
  ConfigOverrides overrides;
};

cv::Mat to_cv(const Homography& H) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = H(r, c);
  return m;
}

/// Speeds (km/h) by (id, frame) from a dataset CSV.
std::map<std::pair<TrackId, FrameIndex>, double> read_speeds(const std::string& csv) {
  std::map<std::pair<TrackId, FrameIndex>, double> out;
  if (csv.empty()) return out;
  const auto d = io::read_dataset(csv);
  for (std::size_t i = 0; i < d.vehicle_id.size(); ++i) out[{d.vehicle_id[i], d.frame[i]}] = d.speed_kmh[i];
  return out;
}

void draw_label(cv::Mat& img, const std::string& text, cv::Point at, const cv::Scalar& colour, double scale) {
  int base = 0;
  const cv::Size s = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::rectangle(img, cv::Rect(at.x, at.y - s.height - 4, s.width + 4, s.height + 6), colour, cv::FILLED);
  cv::putText(img, text, {at.x + 2, at.y - 2}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

void run(const VisArgs& a) {
  PipelineConfig cfg = load_pipeline_config(a.config);
  a.overrides.apply(cfg);
  if (a.heading_smoothing >= 0) cfg.visualization.heading_smoothing = a.heading_smoothing;
  if (a.heading_min_speed >= 0) cfg.visualization.heading_min_speed = a.heading_min_speed;
  if (a.edge_clip_margin >= 0) cfg.visualization.edge_clip_margin = a.edge_clip_margin;
  validate(cfg);
  const auto& v = cfg.visualization;
  const OutputPaths outp = output_paths(a.video, cfg.output);
  const std::filesystem::path tracks_path = a.tracks.empty() ? outp.tracks : std::filesystem::path(a.tracks);
  const TrackTable t = io::read_tracks(tracks_path);
  const int mode = a.mode >= 0 ? a.mode : (v.viz_mode.empty() ? 0 : v.viz_mode.front());
  if (mode < 0 || mode > 4)
    throw make_error(
        {"", 0, "--mode"},
        "geotrack draws modes 0 (original), 1 (stabilised), 2 (reference frame), 3 (oriented boxes, original), "
        "4 (oriented boxes, stabilised)",
        value_text(mode));
  const bool oriented = mode >= 3;
  const bool stabilised_view = mode == 1 || mode == 2 || mode == 4;
  traffic::OrientedBoxes obox;
  if (oriented)
    obox = traffic::oriented_boxes(
        t, {.heading_smoothing = v.heading_smoothing, .heading_min_speed = v.heading_min_speed});
  io::FrameHomographies hs;
  const std::filesystem::path vt = a.vid_transf.empty() ? outp.vid_transf : std::filesystem::path(a.vid_transf);
  if (std::filesystem::exists(vt))
    hs = io::read_vid_transf(vt);
  else if (mode != 0 || !a.png.empty())
    throw make_error({vt.string()}, "the stabilised view needs the _vid_transf.txt file");
  const auto speeds = read_speeds(a.csv);
  pipeline::VideoFileSource src(a.video, cfg.processing);
  const auto info = src.info();
  const double fps = info.fps > 0 ? info.fps : 30.0;
  const int tail = a.tail > 0 ? a.tail : (v.tail_length > 0 ? v.tail_length : static_cast<int>(std::lround(fps)));
  const auto ref_from = [&](FrameIndex k) {
    const auto it = hs.find(k);
    return it == hs.end() ? Homography::Identity() : it->second;
  };

  // Rows by frame; each track's stabilised centres by frame (trails live in the reference frame).
  std::map<FrameIndex, std::vector<std::size_t>> by_frame;
  std::map<TrackId, std::map<FrameIndex, cv::Point2d>> centres;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::find(v.class_filter.begin(), v.class_filter.end(), t.class_id[i]) != v.class_filter.end()) continue;
    by_frame[t.frame[i]].push_back(i);
    centres[t.id[i]][t.frame[i]] = {t.cx_s[i], t.cy_s[i]};
  }

  if (!a.png.empty()) {
    // All trajectories over the orthophoto (CSV Ortho_X/Y) or over the reference frame.
    cv::Mat bg;
    std::map<TrackId, std::vector<cv::Point>> lines;
    std::map<TrackId, ClassId> cls;
    if (!a.ortho.empty()) {
      bg = cv::imread(a.ortho, cv::IMREAD_COLOR);
      if (bg.empty()) throw make_error({a.ortho}, "cannot read the orthophoto image");
      if (a.csv.empty())
        throw make_error({"", 0, "--ortho"}, "trajectories over the orthophoto need --csv (Ortho_X/Y)");
      const auto d = io::read_dataset(a.csv);
      for (std::size_t i = 0; i < d.vehicle_id.size(); ++i) {
        lines[d.vehicle_id[i]].emplace_back(cvRound(d.ortho_x[i]), cvRound(d.ortho_y[i]));
        cls[d.vehicle_id[i]] = d.vehicle_class[i];
      }
    } else {
      pipeline::VideoFileSource first(
          a.video, {.cut_frame_left = cfg.processing.cut_frame_left, .cut_frame_right = cfg.processing.cut_frame_left});
      pipeline::VideoFrame f;
      if (!first.next(f)) throw make_error({a.video}, "cannot decode the reference frame");
      bg = f.image;
      for (std::size_t i = 0; i < t.size(); ++i) {
        lines[t.id[i]].emplace_back(cvRound(t.cx_s[i]), cvRound(t.cy_s[i]));
        cls[t.id[i]] = t.class_id[i];
      }
    }
    for (const auto& [id, pts] : lines)
      cv::polylines(bg, pts, false, class_colour(cls[id]), std::max(1, v.line_width), cv::LINE_AA);
    if (!cv::imwrite(a.png, bg)) throw make_error({a.png}, "cannot write the PNG");
    if (a.out.empty()) return;
  }

  const std::filesystem::path out =
      a.out.empty() ? outp.visualization(mode, "mp4", cfg.output.visualization_postfix) : std::filesystem::path(a.out);
  std::filesystem::create_directories(out.parent_path().empty() ? "." : out.parent_path());
  const std::string ext = out.extension().string();
  const int fourcc =
      ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  const std::filesystem::path tmp =
      out.parent_path() / (out.stem().string() + ".partial" + ext);  // renamed when complete
  cv::VideoWriter w(tmp.string(), fourcc, fps, cv::Size(info.width, info.height));
  if (!w.isOpened()) throw make_error({out.string()}, "cannot open the video writer");
  cv::Mat reference;
  const double font = std::max(0.4, info.height / 2160.0 * 0.9);
  Progress progress("visualize", info.frame_count > 0 ? info.frame_count : 0, "frames");
  pipeline::VideoFrame f;
  while (src.next(f)) {
    const FrameIndex k = f.index;
    const Homography H = ref_from(k);          // current -> reference
    const Homography Hinv = invert(H).matrix;  // identity when singular
    cv::Mat canvas;
    if (mode == 0 || mode == 3)
      canvas = f.image.clone();
    else if (mode == 1 || mode == 4)
      cv::warpPerspective(f.image, canvas, to_cv(H), f.image.size());
    else {
      if (reference.empty()) reference = f.image.clone();
      canvas = reference.clone();
    }
    const auto to_view = [&](const cv::Point2d& ref_pt) -> cv::Point {
      if (stabilised_view) return {cvRound(ref_pt.x), cvRound(ref_pt.y)};
      const auto m = apply(Hinv, Vec2(ref_pt.x, ref_pt.y));
      return {cvRound(m.point.x()), cvRound(m.point.y())};
    };
    const auto rows_it = by_frame.find(k);
    if (rows_it != by_frame.end()) {
      // Fading trails: segments of the last `tail` frames, in 4 age buckets of rising opacity.
      if (!v.hide_tracks) {
        constexpr int kBuckets = 4;
        for (int b = kBuckets - 1; b >= 0; --b) {
          cv::Mat overlay = canvas.clone();
          bool any = false;
          for (const std::size_t i : rows_it->second) {
            const auto& c = centres[t.id[i]];
            auto it = c.lower_bound(k - tail);
            if (it == c.end()) continue;
            cv::Point prev = to_view(it->second);
            FrameIndex prev_k = it->first;
            for (++it; it != c.end() && it->first <= k; ++it) {
              const int age_bucket = static_cast<int>((k - it->first) * kBuckets / std::max(1, tail));
              const cv::Point p = to_view(it->second);
              if (kBuckets - 1 - std::min(age_bucket, kBuckets - 1) == b && it->first - prev_k <= tail) {
                cv::line(overlay, prev, p, class_colour(t.class_id[i]), std::max(1, v.line_width), cv::LINE_AA);
                any = true;
              }
              prev = p, prev_k = it->first;
            }
          }
          if (any) cv::addWeighted(overlay, (b + 1.0) / kBuckets, canvas, 1.0 - (b + 1.0) / kBuckets, 0, canvas);
        }
      }
      for (const std::size_t i : rows_it->second) {
        const cv::Scalar col = class_colour(t.class_id[i]);
        cv::Point label_at;
        if (oriented) {
          // The oriented box: projected to the original frame, cut to what is visible there (a
          // vehicle leaving the frame), then drawn in the original or the stabilised view.
          const auto q = traffic::to_original_frame(obox.stabilized[i], H);
          if (!q) continue;
          std::vector<Vec2> poly =
              traffic::visible_part(q.corners, t.box(i), info.width, info.height, v.edge_clip_margin);
          if (poly.size() < 3) continue;
          std::vector<cv::Point> pts;
          for (const Vec2& p : poly) {
            const auto m = mode == 4 ? apply(H, p) : MappedPoint{Status::ok, p};
            if (m) pts.emplace_back(cvRound(m.point.x()), cvRound(m.point.y()));
          }
          cv::polylines(canvas, pts, true, col, v.line_width, cv::LINE_AA);
          // The front edge (corners 0 and 1) thicker: the heading at a glance.
          const auto front0 = mode == 4 ? apply(H, q.corners[0]) : MappedPoint{Status::ok, q.corners[0]};
          const auto front1 = mode == 4 ? apply(H, q.corners[1]) : MappedPoint{Status::ok, q.corners[1]};
          if (poly.size() == 4 && front0 && front1)
            cv::line(canvas, cv::Point(cvRound(front0.point.x()), cvRound(front0.point.y())),
                     cv::Point(cvRound(front1.point.x()), cvRound(front1.point.y())), col, 2 * v.line_width,
                     cv::LINE_AA);
          label_at = *std::min_element(pts.begin(), pts.end(),
                                       [](const cv::Point& a, const cv::Point& b) { return a.y < b.y; });
        } else if (mode == 0) {
          const Box b = t.box(i);
          cv::rectangle(canvas, cv::Point(cvRound(b.cx - b.w / 2), cvRound(b.cy - b.h / 2)),
                        cv::Point(cvRound(b.cx + b.w / 2), cvRound(b.cy + b.h / 2)), col, v.line_width);
        } else {
          const Box b = t.stabilized_box(i);
          cv::rectangle(canvas, cv::Point(cvRound(b.cx - b.w / 2), cvRound(b.cy - b.h / 2)),
                        cv::Point(cvRound(b.cx + b.w / 2), cvRound(b.cy + b.h / 2)), col, v.line_width);
        }
        if (v.hide_labels) continue;
        std::string label = std::to_string(t.id[i]);
        if (v.show_class_names) label += std::string(" ") + class_name(t.class_id[i]);
        if (v.show_conf) {
          char s[16];
          std::snprintf(s, sizeof s, " %.2f", t.score[i]);
          label += s;
        }
        if (!v.hide_speed) {
          const auto sp = speeds.find({t.id[i], k});
          if (sp != speeds.end() && std::isfinite(sp->second)) {
            double val = v.speed_unit == "mi/h" ? sp->second / 1.609344 : sp->second;
            if (val <= v.speed_deadzone) val = 0;
            char s[32];
            std::snprintf(s, sizeof s, " %.0f %s", val, v.speed_unit.c_str());
            label += s;
          }
        }
        if (!oriented) {
          const Box b = mode == 0 ? t.box(i) : t.stabilized_box(i);
          label_at = {cvRound(b.cx - b.w / 2), cvRound(b.cy - b.h / 2)};
        }
        draw_label(canvas, label, label_at, col, font);
      }
    }
    w.write(canvas);
    progress.advance();
  }
  progress.finish();
  w.release();
  std::filesystem::rename(tmp, out);
  if (!global_options().quiet) std::fprintf(stderr, "visualize: wrote %s\n", out.string().c_str());
}

void setup(CLI::App& app) {
  auto a = std::make_shared<VisArgs>();
  auto* cmd = app.add_subcommand(
      "visualize",
      "Draw the tracks of one video: an annotated video (boxes in class colours, IDs, speeds from the dataset CSV,\n"
      "fading trails of the last tail_length frames) in the original view (mode 0), the stabilised view (mode 1:\n"
      "each frame warped into the reference frame) or on the reference frame (mode 2); oriented boxes (length and\n"
      "width from the dimension estimate, turned to the heading of the stabilised trajectory) on the original view\n"
      "in mode 3 or the stabilised view in mode 4; and/or (--png) all trajectories over the orthophoto (--ortho\n"
      "with --csv) or over the reference frame.");
  cmd->add_option("video", a->video, "The input video")->required()->check(CLI::ExistingFile);
  cmd->add_option(
      "-c,--config", a->config,
      "YAML configuration (visualization:, output:, processing: sections) or preset name; default built-in");
  cmd->add_option("--tracks", a->tracks, "Track file; default <output folder>/<stem>.txt");
  cmd->add_option(
      "--vid-transf", a->vid_transf,
      "Per-frame homographies (needed by modes 1 and 2 and for trails); default <output folder>/<stem>_vid_transf.txt");
  cmd->add_option("--csv", a->csv,
                  "Dataset CSV from georeference, for speed labels (km/h) and --ortho; default none (no speeds)");
  cmd->add_option(
         "--mode", a->mode,
         "View: 0 original, 1 stabilised, 2 reference frame, 3 oriented boxes on the original, 4 oriented boxes on "
         "the stabilised view; default 0 (visualization.viz_mode)")
      ->check(CLI::Range(0, 4));
  cmd->add_option("--heading-smoothing", a->heading_smoothing,
                  "Modes 3, 4: Gaussian sigma of the velocity the heading follows (frames, > 0); default 15 "
                  "(visualization.heading_smoothing)");
  cmd->add_option("--heading-min-speed", a->heading_min_speed,
                  "Modes 3, 4: below this smoothed speed the heading is held (px/frame); default 0.5 "
                  "(visualization.heading_min_speed)");
  cmd->add_option(
      "--edge-clip-margin", a->edge_clip_margin,
      "Modes 3, 4: a detection this close to a frame edge (px) has its oriented box cut to the detection box; "
      "default 3 (visualization.edge_clip_margin)");
  cmd->add_option("--tail-length", a->tail,
                  "Trail length (frames); default 30 = 1 s at 29.97 fps (visualization.tail_length)")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
      "--out", a->out,
      "Annotated video (.mp4 mp4v or .avi MJPG); default <output folder>/<stem>_mode_<X>.mp4 (none when only --png)");
  cmd->add_option("--png", a->png, "Also (or only) write a PNG of all trajectories; default none");
  cmd->add_option("--ortho", a->ortho,
                  "Orthophoto image as the PNG background (with --csv); default: the reference frame");
  a->overrides.add(cmd);
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("visualize", setup);

}  // namespace cmd_visualize
}  // namespace geotrack::cli
