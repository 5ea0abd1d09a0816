// SPDX-License-Identifier: MIT
/// @file Column-oriented, frame- and track-indexed tables: detections and tracks (the geo-trax
/// track file). Row-order rules of geo-trax: frame-major in tracker output
/// order; (id, frame) once gap interpolation is on.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <span>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack {

/// One object detection in one frame.
struct Detection {
  Box box;               ///< pixel box (centre, size)
  ClassId class_id = 0;  ///< detector class
  double score = 0;      ///< confidence in [0, 1]
  friend bool operator==(const Detection&, const Detection&) = default;
};
using Detections = std::vector<Detection>;

/// Detections of many frames, one column per field, rows grouped by frame in input order.
struct DetectionTable {
  std::vector<FrameIndex> frame;
  std::vector<double> cx, cy, w, h, score;
  std::vector<ClassId> class_id;

  [[nodiscard]] std::size_t size() const noexcept { return frame.size(); }
  [[nodiscard]] bool empty() const noexcept { return frame.empty(); }
  void reserve(std::size_t n) {
    frame.reserve(n), cx.reserve(n), cy.reserve(n), w.reserve(n), h.reserve(n);
    score.reserve(n), class_id.reserve(n);
  }
  void push_back(FrameIndex k, const Detection& d) {
    frame.push_back(k), cx.push_back(d.box.cx), cy.push_back(d.box.cy), w.push_back(d.box.w);
    h.push_back(d.box.h), score.push_back(d.score), class_id.push_back(d.class_id);
  }
  [[nodiscard]] Detection at(std::size_t i) const { return {Box{cx[i], cy[i], w[i], h[i]}, class_id[i], score[i]}; }
  /// The detections of frame k in input order (linear scan; use `by_frame` for many frames).
  [[nodiscard]] Detections of_frame(FrameIndex k) const {
    Detections out;
    for (std::size_t i = 0; i < size(); ++i)
      if (frame[i] == k) out.push_back(at(i));
    return out;
  }
  /// Frame -> detections in input order, for all frames at once (O(n log F)).
  [[nodiscard]] std::map<FrameIndex, Detections> by_frame() const {
    std::map<FrameIndex, Detections> out;
    for (std::size_t i = 0; i < size(); ++i) out[frame[i]].push_back(at(i));
    return out;
  }
};

/// One row of the track table: a track's box in one frame (columns of the geo-trax track file).
struct TrackRow {
  FrameIndex frame = 0;
  TrackId id = 0;
  Box box;         ///< unstabilised box (px, current frame)
  Box stabilized;  ///< box in reference-frame pixels (paper §3.4)
  ClassId class_id = 0;
  double score = 0;                                             ///< detection confidence
  double length_px = std::numeric_limits<double>::quiet_NaN();  ///< per-track estimate (Appendix A)
  double width_px = std::numeric_limits<double>::quiet_NaN();
  bool interpolated = false;  ///< row filled by gap interpolation
};

/// Track rows of a whole video, column-oriented.
struct TrackTable {
  std::vector<FrameIndex> frame;
  std::vector<TrackId> id;
  std::vector<double> cx, cy, w, h;          ///< unstabilised box
  std::vector<double> cx_s, cy_s, w_s, h_s;  ///< stabilised box
  std::vector<ClassId> class_id;
  std::vector<double> score, length_px, width_px;
  std::vector<std::uint8_t> interpolated;
  bool has_interpolated_column = false;  ///< the file has the 15th column (is_interp)

  [[nodiscard]] std::size_t size() const noexcept { return frame.size(); }
  [[nodiscard]] bool empty() const noexcept { return frame.empty(); }

  void reserve(std::size_t n) {
    for_each_column([n](auto& c) { c.reserve(n); });
  }
  void push_back(const TrackRow& r) {
    frame.push_back(r.frame), id.push_back(r.id);
    cx.push_back(r.box.cx), cy.push_back(r.box.cy), w.push_back(r.box.w), h.push_back(r.box.h);
    cx_s.push_back(r.stabilized.cx), cy_s.push_back(r.stabilized.cy);
    w_s.push_back(r.stabilized.w), h_s.push_back(r.stabilized.h);
    class_id.push_back(r.class_id), score.push_back(r.score);
    length_px.push_back(r.length_px), width_px.push_back(r.width_px);
    interpolated.push_back(r.interpolated ? 1 : 0);
  }
  [[nodiscard]] Box box(std::size_t i) const { return {cx[i], cy[i], w[i], h[i]}; }
  [[nodiscard]] Box stabilized_box(std::size_t i) const { return {cx_s[i], cy_s[i], w_s[i], h_s[i]}; }
  [[nodiscard]] TrackRow row(std::size_t i) const {
    return {frame[i], id[i],        box(i),      stabilized_box(i),   class_id[i],
            score[i], length_px[i], width_px[i], interpolated[i] != 0};
  }

  /// Calls f on every column vector (to reserve, permute or filter all of them alike).
  template <class F>
  void for_each_column(F&& f) {
    f(frame), f(id), f(cx), f(cy), f(w), f(h), f(cx_s), f(cy_s), f(w_s), f(h_s);
    f(class_id), f(score), f(length_px), f(width_px), f(interpolated);
  }

  /// Reorders the rows: row i of the result is row order[i] of this table.
  void permute(std::span<const std::size_t> order) {
    GEOTRACK_ASSERT(order.size() == size(), "permutation size must equal the row count");
    for_each_column([&](auto& col) {
      auto copy = col;
      for (std::size_t i = 0; i < order.size(); ++i) col[i] = copy[order[i]];
    });
  }
  /// Keeps the rows for which keep(i) is true, in order.
  template <class Pred>
  void filter(Pred&& keep) {
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < size(); ++i)
      if (keep(i)) rows.push_back(i);
    for_each_column([&](auto& col) {
      auto copy = col;
      col.resize(rows.size());
      for (std::size_t i = 0; i < rows.size(); ++i) col[i] = copy[rows[i]];
    });
  }
  /// Stable sort by frame: frame-major, tracker output order within a frame.
  void sort_frame_major() {
    sort_stable_by([this](std::size_t a, std::size_t b) { return frame[a] < frame[b]; });
  }
  /// Stable sort by (id, frame): the order once gap interpolation is on.
  void sort_id_frame() {
    sort_stable_by(
        [this](std::size_t a, std::size_t b) { return id[a] != id[b] ? id[a] < id[b] : frame[a] < frame[b]; });
  }
  /// Track id -> its row indices in table order (ids ascending).
  [[nodiscard]] std::map<TrackId, std::vector<std::size_t>> index_by_id() const {
    std::map<TrackId, std::vector<std::size_t>> out;
    for (std::size_t i = 0; i < size(); ++i) out[id[i]].push_back(i);
    return out;
  }

 private:
  template <class Less>
  void sort_stable_by(Less less) {
    std::vector<std::size_t> order(size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), less);
    permute(order);
  }
};

}  // namespace geotrack
