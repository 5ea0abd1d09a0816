#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regression guard of the uncertainty columns (docs/accuracy.md, "Coverage on all three scenes"):
# one short synthetic flight over the bundled scene 00003 (seed 1, 4 s), extracted and
# georeferenced with every tier by scripts/validate-uncertainty-all, whose coverage must stay in a
# loose band around the nominal 68 / 95 % (the full validation, eight 12-s flights, runs in
# scripts/run-benchmarks). Usage: run_guard.sh GEOTRACK ROOT WORK
set -euo pipefail
gt="$1" root="$2" work="$3"
rm -rf "$work"
mkdir -p "$work"
"$root/scripts/validate-uncertainty-all" "$work" --geotrack "$gt" --flights "00003:1" --seconds 4 --draws 2 \
  --telemetry-draws 6 --scale-draws 0 --jobs 2 > "$work/guard.log" 2>&1 || { cat "$work/guard.log"; exit 1; }
/usr/bin/python3 - "$work/coverage.json" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
# (tier, quantity): (1-sigma band, 2-sigma band); wide: one 4-s flight has ~25 vehicles
bands = {
    ("ortho", "position"): ((0.55, 0.85), (0.85, 1.0)),
    ("ortho", "speed_moving"): ((0.45, 0.85), (0.80, 1.0)),
    ("telemetry", "position"): ((0.35, 0.97), (0.75, 1.0)),
    ("telemetry", "speed_moving"): ((0.45, 0.90), (0.80, 1.0)),
    ("ortho", "speed_standing"): ((0.30, 1.0), (0.60, 1.0)),
}
bad = []
for (tier, q), ((l1, h1), (l2, h2)) in bands.items():
    s = doc["pooled"][tier][q]
    c1, c2 = s["within_1_sigma"], s["within_2_sigma"]
    ok = l1 <= c1 <= h1 and l2 <= c2 <= h2
    print(f"{tier:10s} {q:15s} within 1 / 2 sigma {c1:.3f} / {c2:.3f} (band [{l1}, {h1}] / [{l2}, {h2}], {s['rows']} values) {'ok' if ok else 'OUT OF BAND'}")
    if not ok:
        bad.append(f"{tier} {q}")
if bad:
    sys.exit("uncertainty guard: out of band: " + ", ".join(bad))
PY
