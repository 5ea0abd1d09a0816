// SPDX-License-Identifier: MIT
/// @file Lossless video wrangling with FFmpeg's libraries (libavformat/libavcodec, no re-encoding,
/// no shell-out): probing frames and key frames, concatenating the per-file videos of one flight
/// session, and cutting a clip whose start is moved forward to the next key frame (paper §3.1).
///
/// Frame numbers are 0-based display indices (packets ordered by presentation time). The copied
/// packets are byte-identical to the source's. For streams with B-frames the clip keeps the packets
/// whose display index lies in [start, end]; frames after `end` that an included B-frame references
/// are not added, so such a clip's last frames may not decode (drone footage without B-frames, and
/// the DJI defaults, are exact).
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
}

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>
#include <unistd.h>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::wrangling {

namespace detail {
inline std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof buf);
  return buf;
}
struct InputCloser {
  void operator()(AVFormatContext* c) const noexcept { avformat_close_input(&c); }
};
struct PacketFree {
  void operator()(AVPacket* p) const noexcept { av_packet_free(&p); }
};
using InputPtr = std::unique_ptr<AVFormatContext, InputCloser>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;

inline InputPtr open_input(const std::filesystem::path& path, int& video_stream) {
  AVFormatContext* ic = nullptr;
  if (const int rc = avformat_open_input(&ic, path.c_str(), nullptr, nullptr); rc < 0)
    throw make_error({path.string()}, "cannot open video: " + av_error(rc));
  InputPtr in(ic);
  if (const int rc = avformat_find_stream_info(ic, nullptr); rc < 0)
    throw make_error({path.string()}, "cannot read stream info: " + av_error(rc));
  video_stream = av_find_best_stream(ic, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (video_stream < 0) throw make_error({path.string()}, "no video stream");
  return in;
}

/// One video packet as read, in decode order.
struct PacketInfo {
  std::int64_t pts = 0, dts = 0;
  bool key = false;
  FrameIndex display = 0;  ///< 0-based presentation index
};

/// Reads every video packet's timestamps and key flag (no decoding) and numbers them in
/// presentation order.
inline std::vector<PacketInfo> scan_packets(AVFormatContext* ic, int vs) {
  std::vector<PacketInfo> pk;
  PacketPtr p(av_packet_alloc());
  while (av_read_frame(ic, p.get()) >= 0) {
    if (p->stream_index == vs) {
      const std::int64_t pts = p->pts != AV_NOPTS_VALUE ? p->pts : p->dts;
      pk.push_back({pts, p->dts != AV_NOPTS_VALUE ? p->dts : pts, (p->flags & AV_PKT_FLAG_KEY) != 0, 0});
    }
    av_packet_unref(p.get());
  }
  std::vector<std::size_t> order(pk.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return pk[a].pts < pk[b].pts; });
  for (std::size_t i = 0; i < order.size(); ++i) pk[order[i]].display = static_cast<FrameIndex>(i);
  return pk;
}

/// An output file written to a temporary sibling and renamed into place on `finish()`.
class Output {
 public:
  Output(const std::filesystem::path& path, const AVCodecParameters* par, AVRational time_base, AVRational frame_rate)
      : path_(path), tmp_(path.string() + ".tmp." + std::to_string(::getpid())) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    if (const int rc = avformat_alloc_output_context2(&oc_, nullptr, nullptr, path.c_str()); rc < 0 || !oc_)
      throw make_error({path.string()}, "cannot create an output for this file type: " + av_error(rc));
    st_ = avformat_new_stream(oc_, nullptr);
    if (!st_ || avcodec_parameters_copy(st_->codecpar, par) < 0)
      throw make_error({path.string()}, "cannot copy codec parameters");
    st_->codecpar->codec_tag = 0;
    st_->time_base = time_base;
    st_->avg_frame_rate = frame_rate;
    st_->r_frame_rate = frame_rate;
  }
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;
  ~Output() {
    if (oc_) {
      if (oc_->pb) avio_closep(&oc_->pb);
      avformat_free_context(oc_);
    }
    if (!done_) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  /// Sets the display rotation (degrees, counter-clockwise as FFmpeg's display matrix).
  void set_rotation(double degrees) {
    auto* m = reinterpret_cast<std::int32_t*>(
        av_stream_new_side_data(st_, AV_PKT_DATA_DISPLAYMATRIX, sizeof(std::int32_t) * 9));
    if (!m) throw make_error({path_.string()}, "cannot attach the rotation");
    av_display_rotation_set(m, degrees);
  }
  void open() {
    if (const int rc = avio_open(&oc_->pb, tmp_.c_str(), AVIO_FLAG_WRITE); rc < 0)
      throw make_error({tmp_}, "cannot open for writing: " + av_error(rc));
    if (const int rc = avformat_write_header(oc_, nullptr); rc < 0)
      throw make_error({path_.string()}, "cannot write the header: " + av_error(rc));
  }
  [[nodiscard]] AVRational time_base() const noexcept { return st_->time_base; }
  /// Writes a packet whose timestamps are in `tb`.
  void write(AVPacket* p, AVRational tb) {
    p->stream_index = 0;
    av_packet_rescale_ts(p, tb, st_->time_base);
    p->pos = -1;
    if (const int rc = av_interleaved_write_frame(oc_, p); rc < 0)
      throw make_error({path_.string()}, "cannot write a packet: " + av_error(rc));
  }
  void finish() {
    if (const int rc = av_write_trailer(oc_); rc < 0)
      throw make_error({path_.string()}, "cannot write the trailer: " + av_error(rc));
    avio_closep(&oc_->pb);
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw make_error({path_.string()}, "cannot rename the temporary file into place: " + ec.message());
    done_ = true;
  }

 private:
  std::filesystem::path path_;
  std::string tmp_;
  AVFormatContext* oc_ = nullptr;
  AVStream* st_ = nullptr;
  bool done_ = false;
};
}  // namespace detail

/// What a video holds, read from its packets (no decoding).
struct VideoInfo {
  std::int64_t frames = 0;             ///< video packets = frames
  double fps = 0;                      ///< average frame rate (frames/s)
  int width = 0, height = 0;           ///< pixels
  std::string codec;                   ///< e.g. "h264"
  std::vector<FrameIndex> key_frames;  ///< 0-based display indices of key frames, ascending
  bool has_b_frames = false;           ///< presentation order differs from decode order
};

/// @throws Error naming the file when it cannot be opened or has no video stream.
[[nodiscard]] inline VideoInfo probe_video(const std::filesystem::path& path) {
  int vs = -1;
  auto in = detail::open_input(path, vs);
  const AVStream* st = in->streams[vs];
  VideoInfo info;
  info.width = st->codecpar->width;
  info.height = st->codecpar->height;
  info.codec = avcodec_get_name(st->codecpar->codec_id);
  info.fps = st->avg_frame_rate.den ? av_q2d(st->avg_frame_rate) : av_q2d(st->r_frame_rate);
  const auto pk = detail::scan_packets(in.get(), vs);
  info.frames = static_cast<std::int64_t>(pk.size());
  for (std::size_t i = 0; i < pk.size(); ++i) {
    if (pk[i].key) info.key_frames.push_back(pk[i].display);
    if (pk[i].display != static_cast<FrameIndex>(i)) info.has_b_frames = true;
  }
  std::sort(info.key_frames.begin(), info.key_frames.end());
  return info;
}

/// Result of a cut: the frames actually in the clip (0-based, inclusive, source numbering).
struct CutReport {
  Status status = Status::ok;   ///< ok; empty_input when no key frame lies in [start, end]
  FrameIndex first_frame = -1;  ///< the first key frame at or after the requested start
  FrameIndex last_frame = -1;
  std::int64_t packets = 0;
};

/// Copies frames [start, end] (0-based, inclusive; end < 0 = to the end) of the video stream into
/// `out` without re-encoding, moving the start forward to the first key frame at or after `start`.
/// The clip's timestamps start at 0. `rotation_deg` != 0 sets the display rotation.
/// @throws Error naming the file on I/O or format errors; the output is written atomically.
[[nodiscard]] inline CutReport cut_video(const std::filesystem::path& in_path, const std::filesystem::path& out_path,
                                         FrameIndex start, FrameIndex end, double rotation_deg = 0) {
  if (start < 0) throw make_error({in_path.string(), 0, "start"}, "negative start frame", value_text(start));
  int vs = -1;
  auto in = detail::open_input(in_path, vs);
  const auto pk = detail::scan_packets(in.get(), vs);
  const FrameIndex last = pk.empty() ? -1 : static_cast<FrameIndex>(pk.size()) - 1;
  const FrameIndex stop = end < 0 ? last : std::min(end, last);
  CutReport rep;
  std::size_t first_packet = pk.size();
  FrameIndex kf = -1;
  for (std::size_t i = 0; i < pk.size(); ++i)
    if (pk[i].key && pk[i].display >= start && (kf < 0 || pk[i].display < kf)) kf = pk[i].display, first_packet = i;
  if (kf < 0 || kf > stop) {
    rep.status = Status::empty_input;
    return rep;
  }
  rep.first_frame = kf;
  rep.last_frame = stop;
  AVStream* ist = in->streams[vs];
  detail::Output out(out_path, ist->codecpar, ist->time_base, ist->avg_frame_rate);
  if (rotation_deg != 0) out.set_rotation(rotation_deg);
  out.open();
  // Second pass from the beginning (reopened: not every demuxer can rewind), copying the selection.
  int vs2 = -1;
  auto in2 = detail::open_input(in_path, vs2);
  in.reset();
  in = std::move(in2);
  vs = vs2;
  ist = in->streams[vs];
  const std::int64_t t0_pts = pk[first_packet].pts, t0_dts = pk[first_packet].dts;
  detail::PacketPtr p(av_packet_alloc());
  std::size_t idx = 0;
  while (av_read_frame(in.get(), p.get()) >= 0) {
    if (p->stream_index == vs) {
      const auto& info = pk[idx++];
      if (idx - 1 >= first_packet && info.display >= kf && info.display <= stop) {
        if (p->pts != AV_NOPTS_VALUE) p->pts -= t0_pts;
        if (p->dts != AV_NOPTS_VALUE) p->dts -= t0_dts;
        out.write(p.get(), ist->time_base);
        ++rep.packets;
      }
    }
    av_packet_unref(p.get());
  }
  out.finish();
  return rep;
}

/// Concatenates videos of identical codec parameters (the per-file parts of one flight session)
/// into `out` without re-encoding; timestamps continue across files. Returns the frame count.
/// @throws Error when the inputs differ in codec or size, or on I/O errors.
inline std::int64_t concat_videos(const std::vector<std::filesystem::path>& inputs,
                                  const std::filesystem::path& out_path) {
  if (inputs.empty()) throw make_error({out_path.string()}, "no input videos to merge");
  std::unique_ptr<detail::Output> out;
  AVRational tb{1, 1};
  const AVCodecParameters* first_par = nullptr;
  detail::InputPtr first_in;
  std::int64_t offset = 0, frames = 0;
  for (const auto& path : inputs) {
    int vs = -1;
    auto in = detail::open_input(path, vs);
    AVStream* ist = in->streams[vs];
    if (!out) {
      tb = ist->time_base;
      out = std::make_unique<detail::Output>(out_path, ist->codecpar, ist->time_base, ist->avg_frame_rate);
      out->open();
      first_par = ist->codecpar;
    } else if (ist->codecpar->codec_id != first_par->codec_id || ist->codecpar->width != first_par->width ||
               ist->codecpar->height != first_par->height) {
      throw make_error({path.string()},
                       "codec or frame size differs from the first video; cannot merge without re-encoding");
    }
    detail::PacketPtr p(av_packet_alloc());
    std::int64_t max_end = offset, first_dts = AV_NOPTS_VALUE;
    while (av_read_frame(in.get(), p.get()) >= 0) {
      if (p->stream_index == vs) {
        av_packet_rescale_ts(p.get(), ist->time_base, tb);
        if (first_dts == AV_NOPTS_VALUE) first_dts = p->dts != AV_NOPTS_VALUE ? p->dts : p->pts;
        if (p->pts != AV_NOPTS_VALUE) p->pts += offset - first_dts;
        if (p->dts != AV_NOPTS_VALUE) p->dts += offset - first_dts;
        const std::int64_t dur = p->duration > 0 ? p->duration : 1;
        max_end = std::max(max_end, (p->pts != AV_NOPTS_VALUE ? p->pts : p->dts) + dur);
        out->write(p.get(), tb);
        ++frames;
      }
      av_packet_unref(p.get());
    }
    offset = max_end;
    if (!first_in) first_in = std::move(in);  // keeps first_par alive
  }
  out->finish();
  return frames;
}

}  // namespace geotrack::wrangling
