#!/usr/bin/env bash
# The rendering measurement of a 30-minute flight's report (docs/report.md, not a test):
# a synthetic 30-minute flight at low resolution (geotrack synth, 480x270: the report's size does
# not depend on the resolution, only on the vehicles and frames), the whole pipeline on it
# (geotrack batch: extract, georeference, report), then measure_report.js in headless Chromium:
# file size, load time, time-slider frame rate, layer redraw. The flight is kept in OUT/flight.
# Usage: benchmarks/report/long_flight.sh OUT_DIR [SECONDS (default 1800)]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$1" seconds="${2:-1800}"
gt="$root/build/bin/geotrack"
mkdir -p "$out"
flight="$out/flight"
if [[ ! -f $flight/synth.json ]]; then
  rm -rf "$flight"
  /usr/bin/time -f "synth: %e s wall, %U s user" "$gt" -q synth --scene "$root/examples/data/00003.jpg" \
    --boxes "$root/examples/data/00003.txt" --out "$flight" --seconds "$seconds" --size 480x270 --seed 7
fi
/usr/bin/time -f "batch (extract + georeference + report): %e s wall, %U s user" "$gt" batch "$flight" -o "$flight/run"
/usr/bin/time -f "report alone: %e s wall, %U s user, %M KB max RSS" "$gt" report "$flight/run" -o "$out/report.html"
"$root/scripts/install-npm-deps" >/dev/null
node "$root/benchmarks/report/measure_report.js" "$out/report.html" --runs 3 --steps 600 | tee "$out/measure.json"
