#!/usr/bin/env bash
# Accuracy of `--detect-every N` against N = 1 on synthetic flights with exact truth: for each seed,
# `geotrack synth` makes a flight over the embedded Songdo scene, `geotrack batch` runs the whole
# pipeline on it (replayed detections, the paper's mode) once per N, and `geotrack evaluate --json`
# scores each run. Prints one Markdown table (IDF1, HOTA, ID switches, MOTA, position deviation d_P,
# speed difference, batch wall time) to stdout; the runs stay in the work folder.
# Usage: benchmarks/pipeline/detect_every.sh [--seeds "1 2"] [--every "1 2 3 5"] [--seconds S]
#        [--size WxH] [--tracker NAME] [--work DIR] [--geotrack BIN]
# --tracker: the tracker of every run (--tracker of extract; default the configuration's, botsort).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seeds="1 2" every="1 2 3 5" seconds=8 size=1920x1080 work="$root/build/detect-every" gt="$root/build/bin/geotrack" tracker=""
while (($#)); do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --every) every="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --size) size="$2"; shift 2 ;;
    --tracker) tracker="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --geotrack) gt="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "detect_every.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -x $gt ]] || { echo "detect_every.sh: $gt not built (cmake --build build --target geotrack_cli)" >&2; exit 1; }
mkdir -p "$work"
rows=()
for seed in $seeds; do
  flight="$work/flight-seed$seed-${seconds}s-$size"
  if [[ ! -f $flight/synth.json ]]; then
    rm -rf "$flight.tmp"
    "$gt" -q synth --scene "$root/examples/data/00003.jpg" --boxes "$root/examples/data/00003.txt" \
      --out "$flight.tmp" --seconds "$seconds" --size "$size" --seed "$seed"
    mv "$flight.tmp" "$flight"
  fi
  for n in $every; do
    run="$work/run-seed$seed-every$n${tracker:+-$tracker}"
    start=$(date +%s.%N)
    "$gt" -q batch "$flight" --overwrite -o "$run" --extract-arg="--detect-every=$n" \
      ${tracker:+--extract-arg=--tracker=$tracker} >/dev/null
    end=$(date +%s.%N)
    "$gt" -q evaluate --run "$run" --truth "$flight" --json --out "$run/accuracy.json" >/dev/null
    rows+=("$(/usr/bin/python3 - "$run/accuracy.json" "$seed" "$n" "$start" "$end" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
seed, n, wall = sys.argv[2], int(sys.argv[3]), float(sys.argv[5]) - float(sys.argv[4])
print(f"| {seed} | {n} | {j['idf1']:.4f} | {j['hota']:.4f} | {j['id_switches']} | {j['mota']:.4f} | "
      f"{j['position_dev_m_mean']:.4f} +- {j['position_dev_m_sd']:.4f} | "
      f"{j['speed_diff_kmh_mean']:+.3f} +- {j['speed_diff_kmh_sd']:.3f} | {wall:.1f} |")
EOF
)")
  done
done
[[ -n $tracker ]] && echo "tracker: $tracker"
echo "| seed | N | IDF1 | HOTA | ID switches | MOTA | d_P (m) | speed difference (km/h) | batch wall (s) |"
echo "|---|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
