#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# Writes perturbed copies of the Songdo scenes' boxes as YOLO predictions (`class xc yc w h conf`)
# into OUT_DIR: 5 % of boxes dropped, 5 % relabelled at random, centre noise SIGMA px, size noise
# 5 %, three false positives per image; seed 3. Used for docs/detection.md:
#   tests/metrics/data/perturb_songdo.py ../shared/data/songdo-scenes /tmp/pred 2
#   geotrack det-eval ../shared/data/songdo-scenes /tmp/pred --gsd 2.725
import sys
import numpy as np

src, out, sigma = sys.argv[1], sys.argv[2], float(sys.argv[3])
rng = np.random.default_rng(3)
import os
os.makedirs(out, exist_ok=True)
for s in ['00003', '00972', '03936']:
    rows = [l.split() for l in open('%s/%s.txt' % (src, s))]
    lines = []
    for r in rows:
        c = int(r[0]); x, y, w, h = map(float, r[1:5])
        if rng.uniform() < 0.05: continue
        if rng.uniform() < 0.05: c = int(rng.integers(0, 4))
        lines.append('%d %.6f %.6f %.6f %.6f %.4f' % (c, x + rng.normal(0, sigma / 3840), y + rng.normal(0, sigma / 2160),
                     w * (1 + rng.normal(0, 0.05)), h * (1 + rng.normal(0, 0.05)), rng.uniform(0.3, 1)))
    for k in range(3):
        lines.append('%d %.6f %.6f %.6f %.6f %.4f' % (0, *rng.uniform(0.1, 0.9, 2), 0.012, 0.02, rng.uniform(0.05, 0.6)))
    open('%s/%s.txt' % (out, s), 'w').write('\n'.join(lines) + '\n')
