#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
## @file Memory on long flights: peak resident memory (VmHWM) of `geotrack extract` on synthetic
## flights of 1, 10 and 30 minutes (480 x 270, replayed YOLO detections, paper pipeline), from each
## run's --summary-json, and the growth per frame and per track row between the flights
## (docs/performance.md, "Checkpoints and memory"). The flights are cached in the output folder.
## Usage: benchmarks/memory/long_flights.sh [OUT_DIR=build/bench/memory] [MINUTES...=1 10 30]
## Extra extract options in GEOTRACK_EXTRACT_ARGS (e.g. "--fast": the same tables in a tenth of the time).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
exe="${GEOTRACK:-$root/build/bin/geotrack}"
out="${1:-$root/build/bench/memory}"
shift || true
minutes=("$@")
((${#minutes[@]})) || minutes=(1 10 30)
mkdir -p "$out"
for m in "${minutes[@]}"; do
  flight="$out/flight_${m}min"
  if [[ ! -f $flight/synth.json ]]; then
    echo "== synth ${m} min"
    "$exe" -q synth --scene "$root/examples/data/00003.jpg" --out "$flight" --seconds $((m * 60)) --size 480x270 --seed 3
  fi
  echo "== extract ${m} min"
  "$exe" -q extract "$flight/video.mp4" --detections "$flight/detections" \
    --detections-format yolo -o "$out/results_${m}min" --checkpoint-every 300 --summary-json "$out/extract_${m}min.json" ${GEOTRACK_EXTRACT_ARGS:-}
done
/usr/bin/python3 - "$out" "${minutes[@]}" <<'PY'
import json, sys
out, minutes = sys.argv[1], sys.argv[2:]
runs = [json.load(open(f"{out}/extract_{m}min.json")) for m in minutes]
print(f"{'flight':>8} {'frames':>7} {'rows':>9} {'peak RSS MiB':>13} {'frames/s':>9}")
for m, r in zip(minutes, runs):
    print(f"{m+' min':>8} {r['frames_total']:>7} {r['rows_tracked']:>9} {r['peak_rss_mib']:>13.1f} {r['frames_per_s']:>9.1f}")
a, b = runs[0], runs[-1]
d_mib = b['peak_rss_mib'] - a['peak_rss_mib']
d_frames = b['frames_total'] - a['frames_total']
d_rows = b['rows_tracked'] - a['rows_tracked']
print(f"growth {minutes[0]} -> {minutes[-1]} min: {d_mib:.1f} MiB = {d_mib * 2**20 / d_frames:.0f} bytes/frame"
      f" = {d_mib * 2**20 / max(1, d_rows):.0f} bytes/track row ({d_rows / d_frames:.1f} rows/frame)")
# What the track table itself needs (TrackTable: 15 columns, 109 bytes a row; the homographies of
# _vid_transf.txt: a std::map node of 72 + 48 bytes a frame), and the post-processing copies.
print("track table: 109 bytes/row in memory (+ vector growth), homographies ~120 bytes/frame")
PY
