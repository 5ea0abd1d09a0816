#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The wall time of making the registration campaign's trial images the way the authors' tool
does, in Python with Debian's OpenCV 4.6 and NumPy, on this machine.

The authors' stabilo-optimize times only its registrations (`Computation_time` in its result
files; `run9_opencv46_this_machine.json` holds run 9 recomputed on this machine kind). Its wall
time also includes making every trial's distorted image, which this script measures from the
behaviour of stabilo-optimize (github.com/rfonod/stabilo-optimize), written without its code:
NumPy's legacy generator seeded once per run, per trial the draws in the specified order, then
convertScaleAbs, the HSV saturation change (float product, clip, truncation), GaussianBlur k x k,
fog addWeighted with an all-255 image, warpPerspective, and the boxes mapped with
perspectiveTransform. OpenCV's threads are left at their default, as a user runs the tool.

    /usr/bin/python3 benchmarks/campaign/authors_trial_generation.py SCENES_DIR [--trials N]
        [--seed S] [--json OUT.json]

Prints the per-scene and total generation wall time, the checksums of the first trials' images
(to compare with geotrack's trials: `geotrack sweep` makes the same images), and with --results
the summed registration time of a stabilo-optimize result file, so that generation +
registration estimates the authors' whole run.
"""
import argparse
import glob
import json
import os
import sys
import time

import cv2
import numpy as np


def read_boxes(path, w, h):
    """The scene's YOLO labels (class cx cy w h, normalised) as pixel boxes cx cy w h."""
    boxes = []
    if not os.path.exists(path):
        return np.zeros((0, 4))
    with open(path) as f:
        for line in f:
            v = line.split()
            if len(v) >= 5:
                boxes.append([float(v[1]) * w, float(v[2]) * h, float(v[3]) * w, float(v[4]) * h])
    return np.array(boxes, dtype=np.float64).reshape(-1, 4)


def trial(img, boxes, w, h):
    tx = np.random.uniform(-w / 10, w / 10)
    ty = np.random.uniform(-h / 10, h / 10)
    angle = np.random.uniform(-15, 15)
    s = np.random.uniform(0.95, 1.05)
    p1 = np.random.uniform(-5e-5, 5e-5)
    p2 = np.random.uniform(-5e-5, 5e-5)
    T = np.array([[1, 0, tx], [0, 1, ty], [0, 0, 1]], dtype=np.float64)
    R = np.vstack([cv2.getRotationMatrix2D((w / 2, h / 2), angle, 1), [0, 0, 1]])
    S = np.array([[s, 0, 0], [0, s, 0], [0, 0, 1]], dtype=np.float64)
    P = np.array([[1, 0, 0], [0, 1, 0], [p1, p2, 1]], dtype=np.float64)
    H = T @ R @ S @ P
    alpha = np.random.uniform(0.75, 1.25)
    out = cv2.convertScaleAbs(img, alpha=alpha)
    sat = np.random.uniform(0.95, 1.05)
    hsv = cv2.cvtColor(out, cv2.COLOR_BGR2HSV)
    hsv[..., 1] = np.clip(hsv[..., 1] * sat, 0, 255).astype(np.uint8)
    out = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)
    b = np.random.randint(0, 5)
    k = 2 * (b // 2) + 1
    out = cv2.GaussianBlur(out, (k, k), 0)
    a = np.random.uniform(0, 0.1)
    fog = np.full_like(out, 255)
    out = cv2.addWeighted(out, 1 - a, fog, a, 0)
    warped = cv2.warpPerspective(out, H, (w, h))
    if len(boxes):
        cx, cy, bw, bh = boxes.T
        corners = np.stack([np.stack([cx - bw / 2, cy - bh / 2], 1), np.stack([cx + bw / 2, cy - bh / 2], 1),
                            np.stack([cx + bw / 2, cy + bh / 2], 1), np.stack([cx - bw / 2, cy + bh / 2], 1)], 1)
        mapped = cv2.perspectiveTransform(corners.reshape(-1, 1, 2), H).reshape(-1, 4, 2)
        x0, y0 = mapped[..., 0].min(1), mapped[..., 1].min(1)
        x1, y1 = mapped[..., 0].max(1), mapped[..., 1].max(1)
        np.clip(np.stack([(x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0], 1), 0, [w, h, w, h])
    return warped, (tx, ty, angle, s, p1, p2, alpha, sat, b, a)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", help="folder of scene images (*.jpg) with their box files (*.txt)")
    ap.add_argument("--trials", type=int, default=100, help="trials per scene (default 100, the campaign's N)")
    ap.add_argument("--seed", type=int, default=0, help="the run's seed (default 0)")
    ap.add_argument("--results", help="a stabilo-optimize result file: its summed Computation_time is reported")
    ap.add_argument("--json", help="write the timings here")
    args = ap.parse_args()
    scenes = sorted(glob.glob(os.path.join(args.scenes, "*.jpg")))
    if not scenes:
        sys.exit(f"{args.scenes}: no *.jpg scenes")
    np.random.seed(args.seed)
    cv2.setRNGSeed(args.seed)
    report = {"opencv": cv2.__version__, "numpy": np.__version__, "threads": cv2.getNumThreads(),
              "trials_per_scene": args.trials, "scenes": {}, "first_trials": []}
    t_all = time.perf_counter()
    for path in scenes:
        img = cv2.imread(path)
        h, w = img.shape[:2]
        boxes = read_boxes(os.path.splitext(path)[0] + ".txt", w, h)
        t0 = time.perf_counter()
        for t in range(args.trials):
            warped, draws = trial(img, boxes, w, h)
            if len(report["first_trials"]) < 3:
                report["first_trials"].append({"scene": os.path.basename(path), "trial": t, "draws": list(map(float, draws)),
                                               "grey_sum": int(cv2.cvtColor(warped, cv2.COLOR_BGR2GRAY).sum(dtype=np.int64))})
        report["scenes"][os.path.basename(path)] = time.perf_counter() - t0
        print(f"{os.path.basename(path)}: {args.trials} trials in {report['scenes'][os.path.basename(path)]:.2f} s",
              flush=True)
    report["generation_wall_s"] = time.perf_counter() - t_all
    print(f"generation: {report['generation_wall_s']:.2f} s wall for {args.trials * len(scenes)} trials "
          f"({1000 * report['generation_wall_s'] / (args.trials * len(scenes)):.1f} ms each, OpenCV {cv2.__version__}, "
          f"{cv2.getNumThreads()} threads)")
    if args.results:
        with open(args.results) as f:
            res = json.load(f)["results"]
        reg = sum(sum(v["Computation_time"]) for v in res.values())
        report["registration_s"] = reg
        print(f"registration (summed Computation_time of {os.path.basename(args.results)}): {reg:.2f} s; "
              f"generation + registration: {reg + report['generation_wall_s']:.2f} s")
    for ft in report["first_trials"]:
        print(f"  {ft['scene']} trial {ft['trial']}: grey sum {ft['grey_sum']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
