#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# Independent NumPy computation of the detection metrics (docs/detection.md) on a random fixture; writes
# det_reference_fixture.txt (the boxes) and det_reference_expected.txt (the numbers) for
# tests/metrics/detection_test.cpp. Written from the metrics' definitions, not from any detector's code.
import numpy as np

rng = np.random.default_rng(7)
rows, gts, preds = [], [], []
for img in range(6):
    g, p = [], []
    for k in range(rng.integers(3, 9)):
        c = int(rng.integers(0, 3))
        w, h = rng.uniform(15, 60, 2)
        x, y = rng.uniform(50, 950, 2)
        g.append((c, x, y, w, h))
        if rng.uniform() < 0.85:  # detected, with a perturbation
            s = rng.uniform(0, 6)
            cp = c if rng.uniform() < 0.9 else int(rng.integers(0, 3))
            p.append((cp, x + rng.normal(0, s), y + rng.normal(0, s), w * (1 + rng.normal(0, 0.08)),
                      h * (1 + rng.normal(0, 0.08)), round(float(rng.uniform(0.05, 1)), 2)))
    for k in range(rng.integers(0, 4)):  # false positives
        p.append((int(rng.integers(0, 3)), *rng.uniform(50, 950, 2), *rng.uniform(15, 60, 2),
                  round(float(rng.uniform(0.05, 1)), 2)))
    gts.append(g), preds.append(p)

def iou(a, b):
    ax1, ay1, ax2, ay2 = a[1] - a[3] / 2, a[2] - a[4] / 2, a[1] + a[3] / 2, a[2] + a[4] / 2
    bx1, by1, bx2, by2 = b[1] - b[3] / 2, b[2] - b[4] / 2, b[1] + b[3] / 2, b[2] + b[4] / 2
    iw, ih = min(ax2, bx2) - max(ax1, bx1), min(ay2, by2) - max(ay1, by1)
    inter = iw * ih if iw > 0 and ih > 0 else 0.0
    return inter / (a[3] * a[4] + b[3] * b[4] - inter)

ts = np.linspace(0.5, 0.95, 10)
classes = sorted({g[0] for gi in gts for g in gi})
out = []
for c in classes:
    n_gt = sum(1 for gi in gts for g in gi if g[0] == c)
    recs = []  # (score, tp[10]) in image order, then descending score (stable)
    for gi, pi in zip(gts, preds):
        order = sorted(range(len(pi)), key=lambda i: -pi[i][5])
        tp = {i: np.zeros(10, bool) for i in order}
        for t, thr in enumerate(ts):
            taken = set()
            for i in order:
                best, bi = -1, -1.0
                for j, g in enumerate(gi):
                    if j in taken or g[0] != pi[i][0]:
                        continue
                    v = iou(pi[i], g)
                    if v >= thr and v > bi:
                        best, bi = j, v
                if best >= 0:
                    taken.add(best), tp[i].__setitem__(t, True)
        recs += [(pi[i][5], tp[i]) for i in order if pi[i][0] == c]
    recs.sort(key=lambda r: -r[0])  # stable
    ap = []
    for t in range(10):
        tpc = np.cumsum([r[1][t] for r in recs]); fpc = np.cumsum([not r[1][t] for r in recs])
        if len(recs) == 0:
            ap.append(0.0); continue
        rec = tpc / n_gt; prec = tpc / (tpc + fpc)
        mrec = np.concatenate(([0.0], rec, [1.0])); mpre = np.concatenate(([1.0], prec, [0.0]))
        mpre = np.flip(np.maximum.accumulate(np.flip(mpre)))
        x = np.linspace(0, 1, 101)
        ap.append(float(np.trapz(np.interp(x, mrec, mpre), x)))
    sel = [r for r in recs if r[0] >= 0.25]
    tpn = sum(r[1][0] for r in sel)
    out.append((c, len(sel) and tpn / len(sel), tpn / n_gt, ap[0], float(np.mean(ap))))

with open('det_reference_fixture.txt', 'w') as f:
    for k, (gi, pi) in enumerate(zip(gts, preds)):
        for g in gi: f.write('g %d %d %.17g %.17g %.17g %.17g\n' % (k, *g))
        for p in pi: f.write('p %d %d %.17g %.17g %.17g %.17g %.17g\n' % (k, *p))
with open('det_reference_expected.txt', 'w') as f:
    for o in out: f.write('%d %.17g %.17g %.17g %.17g\n' % o)
    f.write('all %.17g %.17g %.17g %.17g\n' % tuple(np.mean([o[i] for o in out]) for i in range(1, 5)))
print(open('det_reference_expected.txt').read())
