// SPDX-License-Identifier: MIT
/// @file `geotrack overlay-segmentation`: the lane and road-section polygons of a segmentation CSV
/// drawn on the orthophoto, labelled `section/lane`, for checking a segmentation
/// (io/segmentation_overlay.hpp).
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <unistd.h>

#include "command.hpp"
#include "geotrack/io/segmentation.hpp"
#include "geotrack/io/segmentation_overlay.hpp"

namespace cmd_overlay_segmentation {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string ortho, segmentation, out = "segmentation_overlay.png";
  geotrack::io::SegmentationOverlayOptions opt{.max_side_px = 4000};
  bool no_labels = false;
};

void run(Args a) {
  using namespace geotrack;
  a.opt.labels = !a.no_labels;
  a.opt.validate();
  const auto seg = io::read_segmentation(a.segmentation);
  const cv::Mat img = cv::imread(a.ortho, cv::IMREAD_COLOR);
  if (img.empty())
    throw make_error({a.ortho}, "cannot read the orthophoto image (a format OpenCV reads: PNG, JPEG, TIFF)");
  const auto ov = io::draw_segmentation(img, seg, a.opt);
  if (ov.status != Status::ok) throw make_error({a.segmentation}, "the segmentation has no lane polygon");
  const std::filesystem::path out(a.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  auto tmp = out;
  tmp.replace_filename("." + out.stem().string() + ".tmp" + std::to_string(::getpid()) + out.extension().string());
  if (!cv::imwrite(tmp.string(), ov.image))
    throw make_error({out.string()}, "cannot write the image (extension .png or .jpg)");
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) throw make_error({out.string()}, "cannot rename the image into place: " + ec.message());
  if (ov.outside > 0)
    std::fprintf(stderr,
                 "geotrack: warning: %zu of %zu lanes lie entirely outside the %dx%d orthophoto (%s): a segmentation "
                 "of another image?\n",
                 ov.outside, seg.lanes.size(), img.cols, img.rows, a.ortho.c_str());
  if (!cli::global_options().quiet)
    std::printf("%zu lanes drawn (%zu outside the image), scale %.3f\n%s\n", ov.drawn, ov.outside, ov.scale,
                out.string().c_str());
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "overlay-segmentation",
      "Draw the lane and road-section polygons of a segmentation CSV on the orthophoto, labelled, to check it");
  c->add_option("ORTHO", a->ortho, "Orthophoto image whose pixels the segmentation uses (PNG, JPEG, TIFF)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--segmentation", a->segmentation,
                "Segmentation CSV: Section, Lane, tlx, tly, blx, bly, brx, bry, trx, try (orthophoto px; required)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("-o,--out", a->out, "Output image (default segmentation_overlay.png)");
  c->add_option("--alpha", a->opt.alpha, "Opacity of the lane fill (0..1; default 0.35)");
  c->add_option("--line-width", a->opt.line_px, "Outline width (px; default 3)");
  c->add_option("--font-scale", a->opt.font_scale, "Label size (OpenCV font scale; default 1)");
  c->add_option("--max-side", a->opt.max_side_px,
                "Downscale so that the long side is at most this (px; 0 = full size; default 4000)");
  c->add_flag("--no-labels", a->no_labels, "Do not write the section/lane labels (default: labels on)");
  c->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("overlay-segmentation", setup);

}  // namespace cmd_overlay_segmentation
