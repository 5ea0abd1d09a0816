// SPDX-License-Identifier: MIT
/// @file Sliced inference (SAHI, Akyon et al., ICIP 2022) for any `ObjectDetector`: the frame is
/// cut into overlapping tiles, the detector runs on each (and optionally on the whole frame),
/// the boxes are mapped back to the frame, boxes cut by an interior tile edge are dropped when a
/// neighbouring tile holds the object whole, and the rest are merged across tiles by NMS or by
/// SAHI's greedy non-maximum merging (NMM). Small vehicles at high altitude, which a detector
/// running at its fixed input size shrinks below what it sees, become large in a tile.
/// docs/sliced_inference.md.
#pragma once

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/detection/concepts.hpp"

namespace geotrack::detection {

/// How the boxes of different tiles are merged.
enum class SliceMerge : unsigned char {
  nms,  ///< greedy NMS: the best-scored box of an overlapping group survives
  nmm,  ///< SAHI's greedy NMM: overlapping boxes are merged into their union (best score, its class)
};
/// The overlap measure of the merge.
enum class SliceMatch : unsigned char {
  iou,  ///< intersection over union
  ios,  ///< intersection over the smaller box's area (SAHI's default for merging)
};

/// Options of sliced inference; defaults are SAHI's (640 px tiles, 0.2 overlap, standard
/// prediction on, greedy NMM on IoS 0.5).
struct SliceOptions {
  int slice_size = 640;  ///< tile width and height (px), >= 16; tiles at the right/bottom are shifted inside the frame
  double overlap = 0.2;  ///< fraction of a tile shared with its neighbour, [0, 0.9]
  bool full_frame = true;  ///< also run the detector on the whole frame (large vehicles)
  SliceMerge merge = SliceMerge::nmm;
  SliceMatch match = SliceMatch::ios;
  double match_threshold = 0.5;  ///< boxes overlapping more than this are merged/suppressed, (0, 1]
  bool class_agnostic = true;    ///< merge across classes (the paper's class-agnostic NMS)
  double edge_margin_px = 2;     ///< a box within this of an interior tile edge counts as cut (px), >= 0
};

/// @throws Error naming the option for a value out of range.
inline void validate(const SliceOptions& o) {
  if (o.slice_size < 16) throw make_error({"", 0, "slice_size"}, "must be >= 16 px", value_text(o.slice_size));
  if (!(o.overlap >= 0 && o.overlap <= 0.9))
    throw make_error({"", 0, "slice_overlap"}, "must be in [0, 0.9]", value_text(o.overlap));
  if (!(o.match_threshold > 0 && o.match_threshold <= 1))
    throw make_error({"", 0, "match_threshold"}, "must be in (0, 1]", value_text(o.match_threshold));
  if (!(o.edge_margin_px >= 0) || !std::isfinite(o.edge_margin_px))
    throw make_error({"", 0, "edge_margin_px"}, "must be >= 0", value_text(o.edge_margin_px));
}

/// The tiles of a frame: origins every size * (1 - overlap) px, the last row and column shifted
/// to end at the frame edge; one tile (the frame, clipped) when the frame is smaller than a tile.
[[nodiscard]] inline std::vector<cv::Rect> slice_tiles(int frame_w, int frame_h, const SliceOptions& o) {
  validate(o);
  const auto starts = [&](int extent) {
    std::vector<int> s;
    const int size = std::min(o.slice_size, extent);
    const int step = std::max(1, static_cast<int>(std::floor(o.slice_size * (1 - o.overlap))));
    for (int x = 0;; x += step) {
      if (x + size >= extent) {
        s.push_back(std::max(0, extent - size));
        break;
      }
      s.push_back(x);
    }
    return std::pair{s, size};
  };
  const auto [xs, w] = starts(frame_w);
  const auto [ys, h] = starts(frame_h);
  std::vector<cv::Rect> out;
  for (const int y : ys)
    for (const int x : xs) out.emplace_back(x, y, w, h);
  return out;
}

namespace detail {
[[nodiscard]] inline double slice_overlap(const Box& a, const Box& b, SliceMatch m) noexcept {
  const double inter = intersection_area(a, b);
  if (!(inter > 0)) return 0.0;
  if (m == SliceMatch::iou) return inter / (a.area() + b.area() - inter);
  return inter / std::min(a.area(), b.area());
}
}  // namespace detail

/// Merges detections from overlapping tiles: greedy by decreasing score (ties: the larger box
/// first, so a whole box wins over the pieces of it that tiles saw; then input order);
/// NMS drops a box overlapping a kept one (same class unless class-agnostic) by more than the
/// threshold, NMM grows the kept box to the union of the boxes it absorbs.
/// @returns the merged detections by decreasing score.
[[nodiscard]] inline Detections merge_slices(std::span<const Detection> dets, const SliceOptions& o) {
  std::vector<std::size_t> order(dets.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return dets[a].score != dets[b].score ? dets[a].score > dets[b].score : dets[a].box.area() > dets[b].box.area();
  });
  std::vector<unsigned char> used(dets.size(), 0);
  Detections out;
  for (std::size_t a = 0; a < order.size(); ++a) {
    const std::size_t i = order[a];
    if (used[i] != 0 || !dets[i].box.is_valid()) continue;
    used[i] = 1;
    Detection keep = dets[i];
    BoxXyxy u = keep.box.xyxy();
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const std::size_t j = order[b];
      if (used[j] != 0 || !dets[j].box.is_valid()) continue;
      if (!o.class_agnostic && dets[j].class_id != keep.class_id) continue;
      if (!(detail::slice_overlap(dets[i].box, dets[j].box, o.match) > o.match_threshold)) continue;
      used[j] = 1;
      if (o.merge == SliceMerge::nmm) {
        const BoxXyxy q = dets[j].box.xyxy();
        u = {std::min(u.x1, q.x1), std::min(u.y1, q.y1), std::max(u.x2, q.x2), std::max(u.y2, q.y2)};
      }
    }
    keep.box = Box::from_xyxy(u);
    out.push_back(keep);
  }
  return out;
}

/// Sliced inference over any object detector. The inner detector sees each tile as a frame of
/// its own (a view of the frame's pixels, no copy) with the same frame index.
/// @tparam TDetector an `ObjectDetector`; not shared between threads.
template <ObjectDetector TDetector>
class SlicedDetector {
 public:
  using Options = SliceOptions;
  /// @throws Error for invalid options.
  explicit SlicedDetector(TDetector inner, Options o = {}) : inner_(std::move(inner)), opt_(o) { validate(opt_); }

  /// Detections of frame `k` in frame pixels (merged over tiles and the optional full pass).
  [[nodiscard]] Detections detect(const cv::Mat& frame, FrameIndex k) {
    Detections all;
    if (frame.empty()) return all;
    last_tiles_ = 0;
    const int W = frame.cols, H = frame.rows;
    const double overlap_px = opt_.slice_size * opt_.overlap;
    for (const cv::Rect& r : slice_tiles(W, H, opt_)) {
      ++last_tiles_;
      const cv::Mat tile = frame(r);
      for (Detection d : inner_.detect(tile, k)) {
        if (!d.box.is_valid()) continue;
        // A box at an interior tile edge is cut; when it is small enough to lie whole in the
        // neighbouring tile (which overlaps by overlap_px), that tile's box replaces it.
        const BoxXyxy b = d.box.xyxy();
        const double m = opt_.edge_margin_px;
        const bool cut_l = r.x > 0 && b.x1 <= m, cut_t = r.y > 0 && b.y1 <= m;
        const bool cut_r = r.x + r.width < W && b.x2 >= r.width - m, cut_b = r.y + r.height < H && b.y2 >= r.height - m;
        if (((cut_l || cut_r) && d.box.w < overlap_px - 2 * m) || ((cut_t || cut_b) && d.box.h < overlap_px - 2 * m)) {
          ++last_dropped_;
          continue;
        }
        d.box.cx += r.x, d.box.cy += r.y;
        all.push_back(d);
      }
    }
    if (opt_.full_frame && (W > opt_.slice_size || H > opt_.slice_size))
      for (const Detection& d : inner_.detect(frame, k)) all.push_back(d);
    return merge_slices(all, opt_);
  }

  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] TDetector& inner() noexcept { return inner_; }
  /// Tiles run on the last frame; cut boxes dropped so far (diagnostics).
  [[nodiscard]] std::size_t last_tiles() const noexcept { return last_tiles_; }
  [[nodiscard]] std::size_t dropped_cut_boxes() const noexcept { return last_dropped_; }

 private:
  TDetector inner_;
  Options opt_;
  std::size_t last_tiles_ = 0, last_dropped_ = 0;
};

}  // namespace geotrack::detection
