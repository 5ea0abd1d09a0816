#!/usr/bin/env bash
# ctest driver of the report's browser test (label `report`): makes a short synthetic flight
# (geotrack synth, 4 s at 960x540), runs `geotrack batch` on it (extract, georeference, report),
# opens the report in headless Chromium (report_browser_test.js), then does the same for the real
# geo-trax sample's run folder (geotrack measures, then geotrack report with its Measures view) when
# ../shared/data is there.
# Usage: run_report_test.sh GEOTRACK_EXE SOURCE_DIR OUT_DIR DATA_DIR
set -euo pipefail
gt="$1" src="$2" out="$3" data="$4"
if ! command -v node >/dev/null || [[ ! -x /usr/bin/chromium ]]; then
  echo "GEOTRACK-SKIPPED: node or /usr/bin/chromium missing (scripts/install-deps installs them)"
  exit 0
fi
"$src/scripts/install-npm-deps" >/dev/null  # idempotent: a no-op when the pinned packages are there
rm -rf "$out"
mkdir -p "$out"
flight="$out/flight"
"$gt" -q synth --scene "$src/examples/data/00003.jpg" --boxes "$src/examples/data/00003.txt" --out "$flight" \
  --seconds 4 --size 960x540 --seed 3
"$gt" -q batch "$flight" -o "$flight/run"
for f in "$flight/run/video_report.html" "$flight/run/batch_report.html" "$flight/run/video_run.json" "$flight/run/video_registration.csv"; do
  [[ -f $f ]] || { echo "FAIL: batch did not write $f"; exit 1; }
done
grep -q '"report": {' "$flight/run/video_run.json" || { echo "FAIL: video_run.json lacks the report summary"; exit 1; }
node "$src/tests/report/report_browser_test.js" "$flight/run/video_report.html" "$flight/run/video.csv" "$out/synthetic" --expect-raw \
  --batch-index "$flight/run/batch_report.html"
u="$data/geotrax-U/results-full"
if [[ -f $u/U_video_cut.csv ]]; then
  # the Measures view: the sample's measures at the derived lanes, with thresholds that find a few
  # conflicts in its 5 s
  "$gt" -q measures "$u/U_video_cut.csv" --ttc 3 --pet 3 --no-figures -o "$out/geotrax-U/measures" >/dev/null
  "$gt" -q report "$u" -o "$out/geotrax-U/U_video_cut_report.html" --frame-size 3840x2160 --measures "$out/geotrax-U/measures"
  node "$src/tests/report/report_browser_test.js" "$out/geotrax-U/U_video_cut_report.html" "$u/U_video_cut.csv" "$out/geotrax-U" --expect-log --expect-raw \
    --measures "$out/geotrax-U/measures"
else
  echo "real data not found: $u (the geo-trax sample's report is not checked)"
fi
echo "report browser test: screenshots in $out/synthetic and $out/geotrax-U"
