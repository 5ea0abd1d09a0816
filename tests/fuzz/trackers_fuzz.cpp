// SPDX-License-Identifier: MIT
/// @file Property fuzz harness of the trackers (tracking/tracker.hpp): the input is decoded into a
/// stream of frames of detections, with absurd values mixed in (NaN, inf, negative, zero and huge
/// sizes, boxes far outside the frame, scores outside [0, 1], unknown classes, repeated boxes,
/// empty frames) and optional camera warps, and run through ByteTrack and BoT-SORT. Invariants per
/// frame: the output's IDs are unique and positive, every output box and score is finite, every
/// output row points at one of the frame's detections, IDs never go backwards.
#include <fuzzer/FuzzedDataProvider.h>

#include <set>

#include "fuzz_support.hpp"
#include "geotrack/tracking/tracker.hpp"

namespace {
using namespace geotrack;

double value(FuzzedDataProvider& p, double lo, double hi) {
  static constexpr double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(),
                                        std::numeric_limits<double>::infinity(),
                                        -std::numeric_limits<double>::infinity(),
                                        0.0,
                                        -1.0,
                                        1e-300,
                                        1e300,
                                        -1e300,
                                        3.5e38,
                                        1e38,
                                        1e15,
                                        -1e15,
                                        std::numeric_limits<double>::denorm_min()};
  const unsigned k = p.ConsumeIntegralInRange<unsigned>(0, 15);
  if (k < std::size(kSpecial)) return kSpecial[k];
  return p.ConsumeFloatingPointInRange<double>(lo, hi);
}

Detection detection(FuzzedDataProvider& p, const Detection* previous) {
  if (previous != nullptr && p.ConsumeBool()) return *previous;  // the same box again
  Detection d;
  const bool absurd = p.ConsumeIntegralInRange<int>(0, 3) == 0;
  if (absurd) {
    d.box = {value(p, -1e6, 1e6), value(p, -1e6, 1e6), value(p, -1e4, 1e4), value(p, -1e4, 1e4)};
    d.score = value(p, -2, 2);
    d.class_id = p.ConsumeIntegral<ClassId>();
  } else {
    d.box = {p.ConsumeFloatingPointInRange<double>(0, 3840), p.ConsumeFloatingPointInRange<double>(0, 2160),
             p.ConsumeFloatingPointInRange<double>(1, 200), p.ConsumeFloatingPointInRange<double>(1, 200)};
    d.score = p.ConsumeProbability<double>();
    d.class_id = p.ConsumeIntegralInRange<ClassId>(0, 5);
  }
  return d;
}

template <class T>
void check_frame(std::span<const tracking::TrackOutput> out, std::size_t n_dets, TrackId& max_id, const T& tracker) {
  std::set<TrackId> ids;
  for (const auto& o : out) {
    GEOTRACK_FUZZ_CHECK(o.id >= 1 && o.id < tracker.next_id(), std::to_string(o.id));
    GEOTRACK_FUZZ_CHECK(ids.insert(o.id).second, "ID " + std::to_string(o.id) + " output twice in one frame");
    GEOTRACK_FUZZ_CHECK(
        std::isfinite(o.box.cx) && std::isfinite(o.box.cy) && std::isfinite(o.box.w) && std::isfinite(o.box.h),
        "non-finite output box of ID " + std::to_string(o.id));
    GEOTRACK_FUZZ_CHECK(std::isfinite(o.score), "non-finite output score");
    GEOTRACK_FUZZ_CHECK(o.det_index < n_dets, "");
  }
  GEOTRACK_FUZZ_CHECK(tracker.next_id() >= max_id, "");
  max_id = tracker.next_id();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider p(data, size);
  tracking::TrackerOptions opt;
  opt.update_on_empty_frame = p.ConsumeBool();
  opt.track_buffer = p.ConsumeIntegralInRange<int>(0, 60);
  tracking::ByteTrack byte(opt);
  tracking::BotSort<tracking::NoGmc> bot(opt);
  TrackId max_byte = 1, max_bot = 1;
  std::vector<Detection> dets;
  for (int frame = 0; frame < 300 && p.remaining_bytes() > 0; ++frame) {
    dets.clear();
    const int n = p.ConsumeIntegralInRange<int>(0, p.ConsumeBool() ? 4 : 64);
    for (int i = 0; i < n; ++i) dets.push_back(detection(p, dets.empty() ? nullptr : &dets.back()));
    check_frame(byte.update(dets), dets.size(), max_byte, byte);
    if (p.ConsumeIntegralInRange<int>(0, 7) == 0) {
      tracking::Affine2 w = tracking::identity_warp();
      for (int k = 0; k < 6; ++k) w(k / 3, k % 3) = value(p, -2, 2);
      check_frame(bot.update(dets, w), dets.size(), max_bot, bot);
    } else {
      check_frame(bot.update(dets), dets.size(), max_bot, bot);
    }
  }
  return 0;
}
