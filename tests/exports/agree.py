# SPDX-License-Identifier: MIT
"""Checks that an export agrees with its dataset CSV on positions, times and IDs, reading the
export with its real consumer: sumolib (SUMO FCD), pandas (LevelX/highD), json (kepler.gl), the CSV
that GDAL's ogr2ogr wrote from a GeoPackage / GeoJSON / FlatGeobuf layer, or the MOT file against
the track file. Prints one summary line; exits 1 on the first disagreement.

usage: agree.py FORMAT EXPORT DATASET.csv [key=value ...]
  sumo      EXPORT = fcd.xml          fps=..
  levelx    EXPORT = folder (01_*)    fps=..
  kepler    EXPORT = trips.geojson    time=unix_ms|seconds fps=.. utc_offset_h=..
  ogrcsv    EXPORT = ogr2ogr CSV of the points layer (GEOMETRY=AS_XY)  crs=wgs84|local
  ogrtraj   EXPORT = ogr2ogr CSV of the trajectories layer (GEOMETRY=AS_WKT)
  mot       EXPORT = MOT file, DATASET = the geo-trax track file
"""
import csv
import datetime
import json
import math
import sys


def fail(msg):
    print("DISAGREE: " + msg)
    sys.exit(1)


def read_dataset(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def close(a, b, tol, what):
    if abs(float(a) - float(b)) > tol:
        fail(f"{what}: {a} != {b} (tolerance {tol})")


def unix_ms(stamp, utc_offset_h):
    d = datetime.datetime.strptime(stamp, "%Y-%m-%d %H:%M:%S.%f").replace(tzinfo=datetime.timezone.utc)
    return round(d.timestamp() * 1000 - utc_offset_h * 3600 * 1000)


def main():
    fmt, export, dataset = sys.argv[1], sys.argv[2], sys.argv[3]
    opt = dict(a.split("=", 1) for a in sys.argv[4:])
    fps = float(opt.get("fps", "29.97002997"))
    if fmt == "mot":
        tracks = [l.strip().split(",") for l in open(dataset) if l.strip()]
        want = sorted((int(float(r[0])) + 1, int(float(r[1])), float(r[2]), float(r[3]), float(r[4]), float(r[5])) for r in tracks)
        got = sorted((int(r[0]), int(r[1]), float(r[2]) + float(r[4]) / 2, float(r[3]) + float(r[5]) / 2, float(r[4]), float(r[5]))
                     for r in (l.strip().split(",") for l in open(export) if l.strip()))
        if len(want) != len(got):
            fail(f"{len(got)} MOT rows for {len(want)} track rows")
        for w, g in zip(want, got):
            if w[:2] != g[:2]:
                fail(f"frame/id {g[:2]} != {w[:2]}")
            for k in range(2, 6):
                close(g[k], w[k], 0.011, f"box of frame {w[0]} id {w[1]}")
        print(f"agree: mot {len(got)} rows")
        return
    rows = read_dataset(dataset)
    by_key = {(int(r["Vehicle_ID"]), int(r["Frame_Number"])): r for r in rows}
    frames_of = {}
    for vid, f in sorted(by_key):
        frames_of.setdefault(vid, []).append(f)
    if fmt == "sumo":
        import sumolib
        text = open(export).read()
        off = text.split("x = Local_X - ", 1)[1]
        ox = float(off.split(",", 1)[0])
        oy = float(off.split("y = Local_Y - ", 1)[1].split(" ", 1)[0])
        n = 0
        for ts, v in sumolib.xml.parse_fast_nested(export, "timestep", ["time"], "vehicle", ["id", "x", "y", "angle"]):
            frame = round(float(ts.time) * fps)
            close(float(ts.time), frame / fps, 0.0006, "timestep time")
            if True:
                r = by_key.get((int(v.id), frame))
                if r is None:
                    fail(f"vehicle {v.id} at frame {frame} is not in the CSV")
                close(float(v.x) + ox, r["Local_X"], 0.006, f"x of {v.id}@{frame}")
                close(float(v.y) + oy, r["Local_Y"], 0.006, f"y of {v.id}@{frame}")
                if not 0 <= float(v.angle) < 360:
                    fail(f"angle {v.angle} outside [0, 360)")
                n += 1
        if n != len(rows):
            fail(f"{n} FCD vehicles for {len(rows)} CSV rows")
        print(f"agree: sumo {n} vehicle states (sumolib)")
    elif fmt == "levelx":
        import glob
        import pandas as pd
        tr = pd.read_csv(glob.glob(export + "/*_tracks.csv")[0])
        meta = pd.read_csv(glob.glob(export + "/*_tracksMeta.csv")[0])
        rec = pd.read_csv(glob.glob(export + "/*_recordingMeta.csv")[0])
        x0, y0 = float(rec["xLocalOrigin"][0]), float(rec["yLocalOrigin"][0])
        close(rec["frameRate"][0], fps, 0.006, "frameRate")
        if len(tr) != len(rows):
            fail(f"{len(tr)} track rows for {len(rows)} CSV rows")
        if int(rec["numVehicles"][0]) != len(meta) or len(meta) != len({r['Vehicle_ID'] for r in rows}):
            fail("numVehicles / tracksMeta rows differ from the CSV's vehicles")
        for t in tr.itertuples():
            r = by_key.get((int(t.id), int(t.frame) - 1))
            if r is None:
                fail(f"track row {t.id}@{t.frame} is not in the CSV")
            close(x0 + t.x + t.width / 2, r["Local_X"], 0.011, f"x of {t.id}@{t.frame}")
            close(y0 - (t.y + t.height / 2), r["Local_Y"], 0.011, f"y of {t.id}@{t.frame}")
        for m in meta.itertuples():
            frames = frames_of[int(m.id)]
            if int(m.initialFrame) != min(frames) + 1 or int(m.finalFrame) != max(frames) + 1 or int(m.numFrames) != len(frames):
                fail(f"tracksMeta frames of {m.id}")
        print(f"agree: levelx {len(tr)} rows, {len(meta)} vehicles (pandas)")
    elif fmt == "kepler":
        fc = json.load(open(export))
        unix = opt.get("time", "unix_ms") == "unix_ms"
        off = float(opt.get("utc_offset_h", "0"))
        n = 0
        for feat in fc["features"]:
            vid = int(feat["properties"]["vehicle_id"])
            coords = feat["geometry"]["coordinates"]
            frames = frames_of[vid]
            if len(frames) != len(coords):
                fail(f"vehicle {vid}: {len(coords)} positions for {len(frames)} rows")
            for f, c in zip(frames, coords):
                r = by_key[(vid, f)]
                close(c[0], r["Longitude"], 6e-8, f"lon of {vid}@{f}")
                close(c[1], r["Latitude"], 6e-8, f"lat of {vid}@{f}")
                if unix:
                    if not isinstance(c[3], int) or c[3] != unix_ms(r["Timestamp"], off):
                        fail(f"time of {vid}@{f}: {c[3]} != {unix_ms(r['Timestamp'], off)}")
                else:
                    close(c[3], f / fps, 0.0006, f"time of {vid}@{f}")
                n += 1
        print(f"agree: kepler {n} positions in {len(fc['features'])} trips")
    elif fmt == "ogrcsv":
        local = opt.get("crs", "wgs84") == "local"
        with open(export, newline="") as f:
            got = list(csv.DictReader(f))
        if len(got) != len(rows):
            fail(f"{len(got)} features for {len(rows)} CSV rows")
        for g in got:
            r = by_key.get((int(g["Vehicle_ID"]), int(g["Frame_Number"])))
            if r is None:
                fail(f"feature {g['Vehicle_ID']}@{g['Frame_Number']} is not in the CSV")
            close(g["X"], r["Local_X" if local else "Longitude"], 1e-6 if local else 6e-9, "X")
            close(g["Y"], r["Local_Y" if local else "Latitude"], 1e-6 if local else 6e-9, "Y")
            for c in ("Ortho_X", "Local_X", "Vehicle_Length", "Vehicle_Speed"):
                if c in r and (r[c] != "" or g[c] != ""):
                    close(g[c], r[c], 1e-9, c)
            if "Timestamp" in r and r["Timestamp"][:4] != "0000":
                digits = "".join(ch for ch in g["Timestamp"] if ch.isdigit())[:17]
                want = "".join(ch for ch in r["Timestamp"] if ch.isdigit())
                if digits != want:
                    fail(f"Timestamp {g['Timestamp']} != {r['Timestamp']}")
        print(f"agree: ogr points {len(got)} features")
    elif fmt == "ogrtraj":
        with open(export, newline="") as f:
            got = list(csv.DictReader(f))
        ids = sorted({int(r["Vehicle_ID"]) for r in rows})
        n = 0
        for g in got:
            vid = int(g["Vehicle_ID"])
            pts = [p.strip().split(" ") for p in g["WKT"].split("(", 1)[1].rstrip(")").split(",")]
            frames = frames_of[vid]
            if len(pts) != len(frames) or int(g["Num_Points"]) != len(frames):
                fail(f"vehicle {vid}: {len(pts)} points for {len(frames)} rows")
            if int(g["First_Frame"]) != frames[0] or int(g["Last_Frame"]) != frames[-1]:
                fail(f"vehicle {vid}: first/last frame")
            for f, p in zip(frames, pts):
                close(p[0], by_key[(vid, f)]["Longitude"], 6e-9, f"lon of {vid}@{f}")
                close(p[1], by_key[(vid, f)]["Latitude"], 6e-9, f"lat of {vid}@{f}")
            n += 1
        single = sum(1 for v in ids if len(frames_of[v]) < 2)
        if n + single != len(ids):
            fail(f"{n} trajectories for {len(ids)} vehicles ({single} with one row)")
        print(f"agree: ogr trajectories {n}")
    else:
        fail("unknown format " + fmt)


main()
