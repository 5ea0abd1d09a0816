#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Head-to-head of geotrack's six trackers (docs/tracking.md, "Six trackers head to head").

Runs `geotrack track --tracker T` on the real sequences of ../shared/data (PETS2009 S2L1 with its
HOG detections, TUD-Campus with its public detections, TUD-Stadtmitte with a tracker's boxes as
detections, the tracker-golden-synth scene) and on a synthetic flight made by `geotrack synth`,
scores every output with `geotrack mot-eval --json` and prints a Markdown table (HOTA, IDF1,
MOTA, ID switches, tracker ms/frame as `geotrack track` reports it).

Usage: head_to_head.py --geotrack build/bin/geotrack --data ../shared/data [--work DIR] [--json OUT]
"""
import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

TRACKERS = ["botsort", "bytetrack", "ocsort", "deepocsort", "fasttrack", "tracktrack"]


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit(f"head_to_head: {' '.join(cmd)} failed:\n{p.stdout}\n{p.stderr}")
    return p.stdout, p.stderr


def yolo_folder_to_mot(folder, stem, width, height, out):
    """The synthetic detector's per-frame YOLO files (class xc yc w h conf) -> one MOT file."""
    rows = []
    for path in glob.glob(os.path.join(folder, f"{stem}_*.txt")):
        frame = int(re.search(r"_(\d+)\.txt$", path).group(1))  # 1-based (Ultralytics naming)
        with open(path) as f:
            for line in f:
                v = line.split()
                if len(v) < 6:
                    continue
                c, xc, yc, w, h, conf = int(v[0]), *map(float, v[1:6])
                rows.append((frame, (xc - w / 2) * width, (yc - h / 2) * height, w * width, h * height, conf, c))
    rows.sort(key=lambda r: r[0])
    with open(out, "w") as f:
        for r in rows:
            f.write(f"{r[0]},-1,{r[1]:.3f},{r[2]:.3f},{r[3]:.3f},{r[4]:.3f},{r[5]:.4f},{r[6]}\n")


def sequences(data, work, exe):
    seqs = []
    pets = os.path.join(data, "pets2009-s2l1")
    if os.path.exists(pets):
        seqs.append(dict(name="PETS2009 S2L1", dets=f"{pets}/det_hog_x2.txt", gt=f"{pets}/gt_mot_from_xml.txt",
                         extra=["--score-map", "sigmoid"]))
    tud = os.path.join(data, "tud-motmetrics")
    if os.path.exists(tud):
        seqs.append(dict(name="TUD-Campus", dets=f"{tud}/TUD-Campus/det/det.txt", gt=f"{tud}/TUD-Campus/gt.txt",
                         extra=["--score-map", "minmax"]))
        seqs.append(dict(name="TUD-Stadtmitte", dets=f"{tud}/TUD-Stadtmitte/test.txt", gt=f"{tud}/TUD-Stadtmitte/gt.txt",
                         extra=["--score-map", "minmax"]))
    golden = os.path.join(data, "tracker-golden-synth")
    if os.path.exists(golden):
        seqs.append(dict(name="tracker-golden-synth", dets=f"{golden}/det.txt", gt=f"{golden}/gt.txt",
                         extra=["--gmc", "warps", "--warps", f"{golden}/true_warps.txt"]))
    scene = os.path.join(data, "songdo-scenes", "00003.jpg")
    if os.path.exists(scene):
        synth = os.path.join(work, "synth")
        if not os.path.exists(os.path.join(synth, "truth", "tracks_mot.txt")):
            run([exe, "-q", "synth", "--scene", scene, "--out", synth, "--seconds", "30", "--size", "1920x1080", "--seed", "7",
                 "--no-video"])
        mot = os.path.join(work, "synth_dets.txt")
        yolo_folder_to_mot(os.path.join(synth, "detections"), "video", 1920, 1080, mot)
        seqs.append(dict(name="synthetic flight (00003, 30 s)", dets=mot, gt=os.path.join(synth, "truth", "tracks_mot.txt"),
                         extra=["--gmc", "registrar", "--homographies", os.path.join(synth, "truth", "vid_transf.txt")]))
    return seqs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--geotrack", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--work", default=None)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="geotrack-h2h-")
    os.makedirs(work, exist_ok=True)
    results = []
    for s in sequences(a.data, work, a.geotrack):
        for t in TRACKERS:
            out = os.path.join(work, f"{re.sub(r'[^A-Za-z0-9]+', '_', s['name'])}_{t}.txt")
            _, err = run([a.geotrack, "track", "--tracker", t, "--dets", s["dets"], "--out", out, *s["extra"]])
            ms = float(re.search(r"tracker ([0-9.]+) ms/frame", err).group(1))
            ev, _ = run([a.geotrack, "mot-eval", s["gt"], out, "--json"])
            m = json.loads(ev)
            results.append(dict(sequence=s["name"], tracker=t, HOTA=m["HOTA"], IDF1=m["IDF1"], MOTA=m["MOTA"], IDSW=m["IDSW"],
                                ms_per_frame=ms, frames=m["frames"]))
    print("| sequence | tracker | HOTA | IDF1 | MOTA | ID switches | ms/frame |")
    print("|---|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r['sequence']} | {r['tracker']} | {r['HOTA']:.3f} | {r['IDF1']:.3f} | {r['MOTA']:.3f} | {r['IDSW']} | "
              f"{r['ms_per_frame']:.3f} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
