// SPDX-License-Identifier: MIT
/// @file `geotrack labels convert|inspect`: training-label conversions (YOLO <-> COCO JSON with a
/// class map, horizontal <-> oriented boxes, image paths relative to a root) and inspection (files
/// ranked by box count, per-class counts, box sizes, overlays).
#include <cstdio>
#include <memory>
#include <set>

#include "command.hpp"
#include "geotrack/io/labels.hpp"
#include "training_data.hpp"

namespace cmd_labels {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

/// The label files of a folder (`*.txt` but `classes.txt`, sorted) or the one file given.
std::vector<fs::path> label_files(const fs::path& in) {
  if (fs::is_regular_file(in)) return {in};
  if (!fs::is_directory(in)) throw make_error({in.string()}, "not a label file or a folder of label files");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(in))
    if (e.is_regular_file() && e.path().extension() == ".txt" && e.path().filename() != "classes.txt")
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// `WxH` -> size. @throws Error naming the option.
std::pair<double, double> parse_size(const std::string& s) {
  const auto [w, h] = io::parse_wxh(s, {"", 0, "--size"}, "expected WxH, e.g. 3840x2160");
  if (!(w > 0 && h > 0)) throw make_error({"", 0, "--size"}, "width and height must be positive", s);
  return {w, h};
}

struct ConvertArgs {
  std::string input, output, to, classes, images, root, size, image_ext = ".jpg";
  int first_category_id = 1;
  bool no_score = false;
};

void convert(const ConvertArgs& a) {
  const fs::path in(a.input), out(a.output);
  const bool in_coco = fs::is_regular_file(in) && in.extension() == ".json";
  const auto classes = io::parse_class_map(a.classes);
  std::size_t files = 0, boxes = 0;
  if (a.to == "coco") {
    if (in_coco) throw make_error({in.string()}, "already COCO: --to coco needs a YOLO label folder or file");
    const fs::path images = a.images.empty() ? (fs::is_directory(in) ? in : in.parent_path()) : fs::path(a.images);
    const fs::path root = a.root.empty() ? images : fs::path(a.root);
    std::optional<std::pair<double, double>> size;
    if (!a.size.empty()) size = parse_size(a.size);
    std::vector<io::CocoImageEntry> entries;
    for (const auto& f : label_files(in)) {
      io::CocoImageEntry e;
      const auto img = cli::find_image(images, f.stem().string());
      if (!img.empty()) {
        e.file_name = io::relative_forward_path(img, root);
        if (size)
          e.width = size->first, e.height = size->second;
        else {
          const cv::Mat m = cli::read_image(img);
          e.width = m.cols, e.height = m.rows;
        }
      } else if (size) {
        e.file_name = io::relative_forward_path(images / (f.stem().string() + a.image_ext), root);
        e.width = size->first, e.height = size->second;
      } else {
        throw make_error({f.string(), 0, "--images"}, "no image " + f.stem().string() + ".<jpg|png|...> in " +
                                                          images.string() +
                                                          " to give the size (give --images DIR or --size WxH)");
      }
      e.labels = io::read_training_labels(f);
      boxes += e.labels.size(), ++files;
      entries.push_back(std::move(e));
    }
    io::write_coco_dataset(out, entries, classes, a.first_category_id);
  } else if (a.to == "yolo" || a.to == "yolo-obb") {
    const bool obb = a.to == "yolo-obb";
    auto put = [&](const fs::path& dst, io::TrainingLabels labels) {
      for (auto& t : labels) t = obb ? t.to_obb() : t.to_hbb();
      io::write_training_labels(dst, labels, !a.no_score);
      boxes += labels.size(), ++files;
    };
    if (in_coco) {
      const auto set = io::read_coco_training_set(in, a.first_category_id, obb);
      std::set<std::string> seen;
      for (const auto& im : set.images) {
        const std::string stem = fs::path(im.file_name).stem().string();
        if (!seen.insert(stem).second)
          throw make_error({in.string(), 0, "images.file_name"}, "two images share the label name " + stem + ".txt",
                           im.file_name);
        put(out / (stem + ".txt"), im.labels);
      }
      if (a.classes.empty() && !set.classes.names.empty()) {  // keep the data set's names beside the labels
        io::AtomicWriter w(out / "classes.txt");
        ClassId next = 0;
        for (const auto& [c, n] : set.classes.names) {
          for (; next < c; ++next) w.stream() << next << '\n';
          w.stream() << n << '\n', next = c + 1;
        }
        w.commit();
      }
    } else {
      const auto list = label_files(in);
      for (const auto& f : list) put(fs::is_directory(in) ? out / f.filename() : out, io::read_training_labels(f));
    }
  } else {
    throw make_error({"", 0, "--to"}, "expected coco, yolo or yolo-obb", a.to);
  }
  if (!cli::global_options().quiet)
    std::printf("%zu files, %zu boxes -> %s (%s)\n", files, boxes, out.string().c_str(), a.to.c_str());
}

struct InspectArgs {
  std::string input, images, overlay, csv, classes, size;
  std::size_t top = 20;
};

void inspect(const InspectArgs& a) {
  const auto files = label_files(a.input);
  const auto classes = io::parse_class_map(a.classes);
  const fs::path images = a.images.empty()
                              ? (fs::is_directory(a.input) ? fs::path(a.input) : fs::path(a.input).parent_path())
                              : fs::path(a.images);
  std::optional<std::pair<double, double>> size;
  if (!a.size.empty()) size = parse_size(a.size);
  const bool need_images = !a.overlay.empty() || (!size && !a.images.empty());
  std::vector<io::LabelFileCount> counts;
  std::map<ClassId, std::size_t> per_class;
  std::map<ClassId, std::vector<double>> widths, heights;
  bool pixels = size.has_value();
  std::size_t overlays = 0, total = 0;
  for (const auto& f : files) {
    const auto labels = io::read_training_labels(f);
    io::LabelFileCount c{f, labels.size(), {}};
    for (const auto& t : labels) ++c.per_class[t.cls], ++per_class[t.cls];
    total += labels.size();
    double W = size ? size->first : 1, H = size ? size->second : 1;
    cv::Mat img;
    if (need_images) {
      const auto p = cli::find_image(images, f.stem().string());
      if (!p.empty()) {
        img = cli::read_image(p);
        if (!size) W = img.cols, H = img.rows, pixels = true;
      } else if (!a.overlay.empty()) {
        throw make_error({f.string(), 0, "--images"}, "no image " + f.stem().string() + ".<jpg|png|...> in " +
                                                          images.string() + " to draw the overlay on");
      }
    }
    for (const auto& t : labels) {
      const auto h = t.hbb();
      widths[t.cls].push_back(h[2] * W), heights[t.cls].push_back(h[3] * H);
    }
    if (!a.overlay.empty()) {
      cli::draw_labels(img, labels, &classes);
      cli::write_image(fs::path(a.overlay) / (f.stem().string() + ".jpg"), img);
      ++overlays;
    }
    counts.push_back(std::move(c));
  }
  io::rank_by_box_count(counts);
  std::printf("%zu label files, %zu boxes\n\n%4s  %-40s %6s  per class\n", files.size(), total, "rank", "file",
              "boxes");
  for (std::size_t i = 0; i < counts.size() && i < a.top; ++i) {
    std::string pc;
    for (const auto& [k, n] : counts[i].per_class)
      pc += (pc.empty() ? "" : ", ") + classes.name(k) + " " + std::to_string(n);
    std::printf("%4zu  %-40s %6zu  %s\n", i + 1, counts[i].file.filename().string().c_str(), counts[i].boxes,
                pc.c_str());
  }
  if (counts.size() > a.top) std::printf("  ... %zu more (--top)\n", counts.size() - a.top);
  const char* unit = pixels ? "px" : "normalised";
  std::printf("\n%-12s %7s  %-34s %-34s\n", "class", "boxes",
              (std::string("width ") + unit + " min/median/mean/max").c_str(),
              (std::string("height ") + unit + " min/median/mean/max").c_str());
  auto fmt = [pixels](const io::ValueStats& s) {
    char b[96];
    if (pixels)
      std::snprintf(b, sizeof b, "%.1f/%.1f/%.1f/%.1f", s.min, s.p50, s.mean, s.max);
    else
      std::snprintf(b, sizeof b, "%.4f/%.4f/%.4f/%.4f", s.min, s.p50, s.mean, s.max);
    return std::string(b);
  };
  for (const auto& [k, n] : per_class)
    std::printf("%-12s %7zu  %-34s %-34s\n", classes.name(k).c_str(), n, fmt(io::value_stats(widths[k])).c_str(),
                fmt(io::value_stats(heights[k])).c_str());
  if (!a.csv.empty()) {
    io::AtomicWriter w(a.csv);
    w.stream() << "rank,file,boxes";
    for (const auto& [k, n] : per_class) w.stream() << ",n_" << classes.name(k);
    w.stream() << '\n';
    for (std::size_t i = 0; i < counts.size(); ++i) {
      w.stream() << i + 1 << ',' << counts[i].file.filename().string() << ',' << counts[i].boxes;
      for (const auto& [k, n] : per_class) {
        const auto it = counts[i].per_class.find(k);
        w.stream() << ',' << (it == counts[i].per_class.end() ? 0 : it->second);
      }
      w.stream() << '\n';
    }
    w.commit();
  }
  if (overlays > 0 && !cli::global_options().quiet) std::printf("\n%zu overlays -> %s\n", overlays, a.overlay.c_str());
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("labels",
                                 "Training labels: convert (YOLO <-> COCO, horizontal <-> oriented boxes) and inspect "
                                 "(files ranked by box count, per-class counts, box sizes, overlays)");
  cmd->require_subcommand(1);
  auto c = std::make_shared<ConvertArgs>();
  auto* conv = cmd->add_subcommand(
      "convert", "Convert labels: a YOLO/YOLO-OBB folder (or file) or a COCO .json to --to coco|yolo|yolo-obb");
  conv->add_option("INPUT", c->input, "YOLO label folder or file, or a COCO data-set .json")
      ->required()
      ->check(CLI::ExistingPath);
  conv->add_option("-o,--output", c->output,
                   "Output: a .json file for --to coco, else a folder (a file for one input file)")
      ->required();
  conv->add_option("--to", c->to,
                   "Target format: coco, yolo (horizontal boxes; OBB -> enclosing box) or yolo-obb (4 corners)")
      ->required()
      ->check(CLI::IsMember({"coco", "yolo", "yolo-obb"}));
  conv->add_option("--classes", c->classes,
                   "Class names: a names file (one a line) or 0=car,1=bus; default: the paper's six classes "
                   "(a COCO input's own names are kept in classes.txt)");
  conv->add_option("--images", c->images,
                   "Folder of the images (for COCO's sizes and file names); default: the label folder");
  conv->add_option("--root", c->root,
                   "COCO file_name is the image path relative to this folder, forward slashes; default: --images");
  conv->add_option("--size", c->size, "Image size WxH for every image (no image read); default: read from each image");
  conv->add_option("--image-ext", c->image_ext,
                   "Extension of the file names written with --size when the image is absent; default .jpg");
  conv->add_option("--first-category-id", c->first_category_id, "COCO category id of class 0; default 1")
      ->check(CLI::Range(0, 1000000));
  conv->add_flag("--no-score", c->no_score, "Drop confidences (a 6th YOLO field / COCO score) from YOLO output");
  conv->callback([c] { convert(*c); });

  auto i = std::make_shared<InspectArgs>();
  auto* ins = cmd->add_subcommand(
      "inspect", "Inspect labels: files ranked by box count, per-class counts and box sizes; overlays");
  ins->add_option("LABELS", i->input, "YOLO/YOLO-OBB label folder, or one label file")
      ->required()
      ->check(CLI::ExistingPath);
  ins->add_option("--images", i->images, "Folder of the images (sizes in px, overlays); default: the label folder");
  ins->add_option("--overlay", i->overlay,
                  "Write each image with its boxes drawn to this folder (<stem>.jpg); default: none");
  ins->add_option("--csv", i->csv, "Write the ranking (rank, file, boxes, boxes per class) to this CSV; default: none");
  ins->add_option("--classes", i->classes,
                  "Class names: a names file or 0=car,1=bus; default: the paper's six classes");
  ins->add_option("--size", i->size,
                  "Image size WxH for box sizes in px without reading images; default: none (normalised)");
  ins->add_option("--top", i->top, "Rows of the ranking printed; default 20");
  ins->callback([i] { inspect(*i); });
}

GEOTRACK_REGISTER_COMMAND("labels", setup);

}  // namespace cmd_labels
