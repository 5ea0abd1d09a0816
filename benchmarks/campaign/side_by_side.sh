#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The registration campaign side by side on this machine, one run each, one after the other:
#   - the authors' stabilo-optimize, estimated as the summed registration time it records on this
#     machine kind (run9_opencv46_this_machine.json, its Computation_time) plus its trial-image
#     generation re-created from the behavioural spec in Python + Debian OpenCV 4.6
#     (authors_trial_generation.py; the tool regenerates every trial for every run);
#   - `geotrack sweep` with the given binaries (e.g. this build and an older one), wall and CPU.
#
#   benchmarks/campaign/side_by_side.sh OUT RUNS GEOTRACK [GEOTRACK_OLD ...]
#     RUNS: a --runs selection of simple_benchmark.json (9 = the paper's ORB setting; 1-10 = ORB)
# Writes OUT/times.tsv (label, wall s, user s, sys s) and prints it; the sweeps' outputs stay in OUT.
set -euo pipefail
out=${1:?OUT folder}; runs=${2:?RUNS}; shift 2
[ $# -ge 1 ] || { echo "usage: $0 OUT RUNS GEOTRACK [GEOTRACK_OLD ...]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
data=${GEOTRACK_DATA_DIR:-$here/../../../shared/data}
spec=$data/stabilo-optimize-results/simple_benchmark.json
scenes=$data/songdo-scenes
[ -f "$spec" ] || { echo "$spec: missing (../shared/data)" >&2; exit 1; }
mkdir -p "$out"
times=$out/times.tsv
printf 'label\twall_s\tuser_s\tsys_s\n' > "$times"
timed() {  # label command...
  local label=$1; shift
  /usr/bin/time -f "%e %U %S" -o "$out/.t" "$@" > "$out/$label.log" 2>&1
  read -r w u s < "$out/.t"
  printf '%s\t%s\t%s\t%s\n' "$label" "$w" "$u" "$s" >> "$times"
  echo "$label: wall $w s, user $u s, sys $s s" >&2
}
# The authors' generation of one run's 300 trials (3 scenes x N = 100, seed 0).
timed authors_generation_one_run /usr/bin/python3 "$here/authors_trial_generation.py" "$scenes" \
  --results "$data/stabilo-optimize-results/run9_opencv46_this_machine.json" --json "$out/authors_generation.json"
k=0
for bin in "$@"; do
  modes=default  # a binary without --trial-images (before it existed)
  if "$bin" sweep --help 2>/dev/null | grep -q -- --trial-images; then modes="grey colour"; fi
  for ti in $modes; do
    label=geotrack_$k
    extra=()
    if [ "$ti" != default ]; then label+=_$ti; extra=(--trial-images "$ti"); fi
    rm -rf "${out:?}/$label"
    timed "$label" "$bin" -q sweep "$spec" --scenes "$scenes" --out "$out/$label" --runs "$runs" --threads 2 \
      --no-plot "${extra[@]}"
  done
  k=$((k + 1))
done
column -t "$times"
