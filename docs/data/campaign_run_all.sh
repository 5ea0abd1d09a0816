#!/bin/sh
# The whole simple benchmark, cheap detectors first, resumable (finished runs are skipped).
set -e
cd /work/campaign-out
start=$(date +%s)
for r in 1-10 31-40 51-60 11-20 21-30 41-50; do
  echo "== runs $r start $(date -u +%H:%M:%S)"
  ./geotrack-bin --quiet sweep /work/shared/data/stabilo-optimize-results/simple_benchmark.json \
    --scenes /work/shared/data/songdo-scenes --out /work/campaign-out/simple --runs $r --threads 2
  echo "== runs $r done $(date -u +%H:%M:%S) elapsed $(( $(date +%s) - start )) s"
done
echo "== all done, wall $(( $(date +%s) - start )) s"
