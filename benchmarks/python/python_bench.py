#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The Python package against its baselines, each pair measured in the same run, alternating:

(a) extract on a 4K synthetic flight (geotrack synth over the Songdo scene 00003): driven from
    Python with a Python detector callback (returning the flight's detections, preloaded; and
    reading them per frame with numpy) against `geotrack extract --detections` on the same clip
    and detections. The overhead of the callback, the frame views and the conversions, as a
    ratio of wall and CPU time (target <= 5 %). The outputs are checked identical.
(b) georeference of the geo-trax sample (track file -> dataset CSV text) from Python against
    benchmarks/traffic/postprocess_numpy.py's NumPy/SciPy implementation of the same steps.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python/python_bench.py [--build build]
        [--seconds 6] [--size 3840x2160] [--repeats 3] [--paper] [--out build/bench/python_bench.json]

By default every extract uses the throughput setting of docs/performance.md Part B
(--fast-registration --gmc registrar), the fastest pipeline and so the hardest test of the
overhead; --paper uses the paper's policies (ORB/BF/OpenCV MAGSAC++, sparse-optical-flow GMC).

CPU times: the process's (Python) and the child's (the program), all threads; the machine may be
shared, so both wall and CPU ratios are reported, each the median over the repeats."""
import argparse
import importlib.util
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("GEOTRACK_DATA_DIR") or ROOT.parent / "shared" / "data")


def child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def self_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


class Preloaded:
    """The flight's detections as (N, 6) pixel arrays, read before the run: the callback's cost is
    then geotrack's (the call, the frame view, the conversion), not the detector's."""

    def __init__(self, folder: Path, width: int, height: int, frames: int):
        self.boxes = [read_yolo(folder / f"video_{k + 1}.txt", width, height) for k in range(frames)]

    def __call__(self, frame, k):
        return self.boxes[k]


def read_yolo(path: Path, width: int, height: int) -> np.ndarray:
    if not path.exists():
        return np.empty((0, 6))
    r = np.loadtxt(path, ndmin=2)
    cx, cy, w, h = r[:, 1] * width, r[:, 2] * height, r[:, 3] * width, r[:, 4] * height
    return np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, r[:, 5], r[:, 0]])


def reading(folder: Path):
    """A callback that reads each frame's label file with numpy (a detector that costs ~1 ms)."""
    def detector(frame, k):
        return read_yolo(folder / f"video_{k + 1}.txt", frame.shape[1], frame.shape[0])
    return detector


def bench_extract(geotrack, exe: Path, args) -> dict:
    cache = Path(args.build) / "bench" / f"python-clip-{args.seconds}s-{args.size}"
    if not (cache / "synth.json").exists():
        print(f"== making the clip ({args.seconds} s, {args.size}) in {cache}", flush=True)
        geotrack.synth(DATA / "songdo-scenes" / "00003.jpg", cache, seconds=args.seconds, size=args.size, overwrite=True,
                       progress=False)
    info = json.loads((cache / "synth.json").read_text())
    video, dets = cache / "video.mp4", cache / "detections"
    policy = [] if args.paper else ["--fast-registration", "--gmc", "registrar"]
    py_policy = {} if args.paper else {"fast_registration": True, "gmc": "registrar"}
    pre = Preloaded(dets, info["frame_w"], info["frame_h"], info["frames"])
    work = Path(tempfile.mkdtemp(prefix="geotrack-pybench-"))
    runs = {"cli": [], "python_preloaded": [], "python_reading": [], "python_replay": []}
    try:
        for rep in range(args.repeats):
            for name in runs:
                out = work / f"{name}-{rep}"
                c0, t0 = (child_cpu() if name == "cli" else self_cpu()), time.perf_counter()
                if name == "cli":
                    subprocess.run([str(exe), "-q", "extract", str(video), "--detections", str(dets), "-o", str(out), *policy,
                                    "--summary-json", str(work / "summary.json")], check=True)
                    summary = json.loads((work / "summary.json").read_text())
                else:
                    kw = {"detections": dets} if name == "python_replay" else {
                        "detector": pre if name == "python_preloaded" else reading(dets)}
                    summary = geotrack.extract(video, output=out, progress=False, **py_policy, **kw).summary
                wall = time.perf_counter() - t0
                cpu = (child_cpu() if name == "cli" else self_cpu()) - c0
                # The detection step of each frame (the callback, its frame view and the conversion
                # of its boxes; the replay's file reading for the program), ms per frame.
                detect = summary["ms_total"]["detect"] / summary["frames"]
                runs[name].append({"wall_s": wall, "cpu_s": cpu, "detect_ms_per_frame": detect})
                print(f"   {name:17s} repeat {rep + 1}: {wall:6.2f} s wall, {cpu:6.2f} s CPU, "
                      f"{info['frames'] / wall:5.1f} frames/s, detect step {detect:.3f} ms/frame", flush=True)
            ref = (work / f"cli-{rep}" / "video.txt").read_bytes()
            for name in runs:
                if name != "cli":
                    assert (work / f"{name}-{rep}" / "video.txt").read_bytes() == ref, f"{name}: not the program's tracks"
    finally:
        shutil.rmtree(work, ignore_errors=True)
    res = {"clip": {"frames": info["frames"], "size": args.size, "seconds": args.seconds},
           "policies": "paper" if args.paper else "--fast-registration --gmc registrar"}
    for name, rs in runs.items():
        res[name] = {k: [r[k] for r in rs] for k in ("wall_s", "cpu_s", "detect_ms_per_frame")}
        res[name]["detect_ms_per_frame_median"] = statistics.median(r["detect_ms_per_frame"] for r in rs)
        if name != "cli":
            res[name]["wall_ratio_median"] = statistics.median(r["wall_s"] / c["wall_s"] for r, c in zip(rs, runs["cli"]))
            res[name]["cpu_ratio_median"] = statistics.median(r["cpu_s"] / c["cpu_s"] for r, c in zip(rs, runs["cli"]))
    return res


def bench_georeference(geotrack, args) -> dict:
    d = DATA / "geotrax-U"
    paths = (d / "results-full/U_video_cut.txt", d / "results-full/U_video_cut_geo_transf.txt", d / "U_ortho_affine_refit.txt",
             d / "U_video_cut_flightlog.csv")
    spec = importlib.util.spec_from_file_location("postprocess_numpy", ROOT / "benchmarks" / "traffic" / "postprocess_numpy.py")
    numpy_impl = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(numpy_impl)
    out = Path(tempfile.mkdtemp(prefix="geotrack-pybench-")) / "U.csv"
    best = {"geotrack": float("inf"), "numpy": float("inf")}
    rows = 0
    for _ in range(args.repeats * 2):
        t0 = time.process_time()
        df = geotrack.georeference(paths[0], geo_transf=paths[1], ortho_params=paths[2], flight_log=paths[3])
        geotrack.write_dataset_csv(df, out)
        best["geotrack"] = min(best["geotrack"], time.process_time() - t0)
        t0 = time.process_time()
        _, rows = numpy_impl.postprocess(*paths)
        best["numpy"] = min(best["numpy"], time.process_time() - t0)
    shutil.rmtree(out.parent, ignore_errors=True)
    return {"track_rows": rows, "geotrack_cpu_s": best["geotrack"], "numpy_cpu_s": best["numpy"],
            "speedup": best["numpy"] / best["geotrack"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=str(ROOT / "build"), help="build folder with bin/geotrack and python/ (default build)")
    ap.add_argument("--seconds", type=float, default=6, help="clip length in seconds (default 6)")
    ap.add_argument("--size", default="3840x2160", help="frame size WxH in px (default 3840x2160)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats of each measurement (default 3)")
    ap.add_argument("--paper", action="store_true",
                    help="the paper's policies in every extract (default: --fast-registration --gmc registrar)")
    ap.add_argument("--skip-extract", action="store_true", help="only the georeference comparison")
    ap.add_argument("--out", default=None, help="JSON results file (default <build>/bench/python_bench.json)")
    args = ap.parse_args()
    sys.path.insert(0, str(Path(args.build) / "python"))
    import geotrack
    exe = Path(args.build) / "bin" / "geotrack"
    res = {"geotrack": geotrack.__version__, "cpus": os.cpu_count()}
    if not args.skip_extract:
        print(f"== (a) extract: Python detector callback vs `geotrack extract --detections` ({exe})", flush=True)
        res["extract"] = bench_extract(geotrack, exe, args)
        cli = res["extract"]["cli"]
        frame_ms = 1e3 * statistics.median(cli["wall_s"]) / res["extract"]["clip"]["frames"]
        for name in ("python_preloaded", "python_reading", "python_replay"):
            r = res["extract"][name]
            extra = r["detect_ms_per_frame_median"] - cli["detect_ms_per_frame_median"]
            r["detect_overhead_of_frame_time"] = extra / frame_ms
            print(f"   {name:17s} / cli: wall x{r['wall_ratio_median']:.3f}, CPU x{r['cpu_ratio_median']:.3f} (median of "
                  f"{args.repeats}); detect step {r['detect_ms_per_frame_median']:.3f} vs {cli['detect_ms_per_frame_median']:.3f} "
                  f"ms/frame = {100 * extra / frame_ms:+.2f} % of the program's {frame_ms:.0f} ms frame")
    print("== (b) georeference of the geo-trax sample: geotrack (Python) vs NumPy/SciPy", flush=True)
    res["georeference"] = g = bench_georeference(geotrack, args)
    print(f"   {g['track_rows']} track rows: geotrack {g['geotrack_cpu_s'] * 1e3:.1f} ms CPU, numpy/scipy "
          f"{g['numpy_cpu_s'] * 1e3:.1f} ms CPU (best of {args.repeats * 2}) -> {g['speedup']:.1f}x")
    out = Path(args.out or Path(args.build) / "bench" / "python_bench.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"== results in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
