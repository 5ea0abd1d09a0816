#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plain NumPy/SciPy (no pandas) implementation of the post-processing steps that
geotrack::traffic::postprocess runs on the geo-trax sample (read the track file -> dataset CSV
text), timed, and compared with the C++ benchmark run from this script.

    /usr/bin/python3 benchmarks/traffic/postprocess_numpy.py [--cpp build/benchmarks/geotrack_postprocess_bench]

Steps (geo-trax's post-processing, github.com/rfonod/geo-trax): ortho = H_ref->ortho (stabilised
centre), 6-parameter affine -> lat/lon, EPSG:5186 transverse Mercator (6th-order Krueger series, as GeographicLib),
metric dimensions by the three-point construction, visibility, Gaussian-smoothed speed and
acceleration per track, min_traj_length filter, flight-log timestamps, np.round + repr printing."""
import argparse, json, os, subprocess, sys, time
import numpy as np
from scipy.ndimage import gaussian_filter1d

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
D = os.path.join(ROOT, '..', 'shared', 'data', 'geotrax-U')
W, H = 3840, 2160
FPS = 29.97002997

def tm_5186(lat, lon):
    a = 6378137.0; f = 1 / 298.257222101; n = f / (2 - f)
    A = a / (1 + n) * (1 + n**2 / 4 + n**4 / 64 + n**6 / 256)
    al = [n/2 - 2*n**2/3 + 5*n**3/16 + 41*n**4/180 - 127*n**5/288 + 7891*n**6/37800,
          13*n**2/48 - 3*n**3/5 + 557*n**4/1440 + 281*n**5/630 - 1983433*n**6/1935360,
          61*n**3/240 - 103*n**4/140 + 15061*n**5/26880 + 167603*n**6/181440,
          49561*n**4/161280 - 179*n**5/168 + 6601661*n**6/7257600,
          34729*n**5/80640 - 3418889*n**6/1995840,
          212378941*n**6/319334400]
    e = np.sqrt(f * (2 - f))
    def proj(lat, lon):
        phi = np.radians(lat); lam = np.radians(lon - 127.0)
        tau = np.tan(phi); s = np.sinh(e * np.arctanh(e * tau / np.sqrt(1 + tau**2)))
        taup = tau * np.sqrt(1 + s**2) - s * np.sqrt(1 + tau**2)
        xip = np.arctan2(taup, np.cos(lam)); etap = np.arcsinh(np.sin(lam) / np.sqrt(taup**2 + np.cos(lam)**2))
        xi = xip.copy(); eta = etap.copy()
        for j in range(1, 7):
            xi = xi + al[j-1] * np.sin(2*j*xip) * np.cosh(2*j*etap)
            eta = eta + al[j-1] * np.cos(2*j*xip) * np.sinh(2*j*etap)
        return A * eta, A * xi
    E, N = proj(lat, lon)
    _, N0 = proj(np.array(38.0), np.array(127.0))
    return E + 200000.0, N - N0 + 600000.0

def fmt(v, d):
    v = np.round(v, d)
    return ['' if x != x else repr(x) for x in v.tolist()]

def postprocess(track_path, geo_path, affine_path, log_path):
    t = np.loadtxt(track_path, delimiter=',')
    Hm = np.loadtxt(geo_path, delimiter=',').reshape(3, 3)
    lng0, lat0, dlng, dlat, skx, sky = np.loadtxt(affine_path)
    log = np.genfromtxt(log_path, delimiter=',', names=True, dtype=None, encoding='utf-8')
    stamps = dict(zip(log['frame'].tolist(), log['timestamp'].tolist()))
    ids = t[:, 1]
    uid, inv, cnt = np.unique(ids, return_inverse=True, return_counts=True)
    keep = cnt[inv] >= 15
    t = t[keep]; ids = t[:, 1]
    def ortho(x, y):
        w = 1.0 / (x * Hm[2, 0] + y * Hm[2, 1] + Hm[2, 2])
        return (x * Hm[0, 0] + y * Hm[0, 1] + Hm[0, 2]) * w, (x * Hm[1, 0] + y * Hm[1, 1] + Hm[1, 2]) * w
    def local(ox, oy):
        lon = lng0 + dlng * ox + skx * oy; lat = lat0 + dlat * oy + sky * ox
        return lat, lon, tm_5186(lat, lon)
    ox, oy = ortho(t[:, 6], t[:, 7])
    lat, lon, (E, N) = local(ox, oy)
    x, y, w, h = t[:, 2], t[:, 3], t[:, 4], t[:, 5]
    vis = (x - w / 2 > 4) & (x + w / 2 < W - 4 - 1) & (y - h / 2 > 4) & (y + h / 2 < H - 4 - 1)
    L = np.full(len(t), np.nan); Wd = np.full(len(t), np.nan)
    sp = np.full(len(t), np.nan); ac = np.full(len(t), np.nan)
    order = np.lexsort((t[:, 0], ids))
    bounds = np.flatnonzero(np.diff(ids[order])) + 1
    _, _, (pE, pN) = local(*ortho(np.array([W / 2]), np.array([H / 2])))
    for rows in np.split(order, bounds):
        lp, wp = t[rows[0], 12], t[rows[0], 13]
        if lp == lp:
            _, _, (e3, n3) = local(*ortho(np.array([W / 2 + lp / 2]), np.array([H / 2])))
            _, _, (e2, n2) = local(*ortho(np.array([W / 2]), np.array([H / 2 + wp / 2])))
            L[rows] = 2 * np.hypot(e3 - pE, n3 - pN)[0]; Wd[rows] = 2 * np.hypot(e2 - pE, n2 - pN)[0]
        m = rows[vis[rows]]
        if len(m) < 3:
            continue
        f = t[m, 0]; fr = np.arange(f[0], f[-1] + 1)
        v = np.hypot(np.diff(np.interp(fr, f, E[m])), np.diff(np.interp(fr, f, N[m]))) * FPS
        vs = gaussian_filter1d(v, 14, mode='reflect', truncate=3.0)
        pos = (f - f[0]).astype(int)
        sp[m] = np.concatenate([[np.nan], vs])[pos] * 3.6
        ac[m] = np.concatenate([[np.nan, np.nan], np.diff(vs) * FPS])[pos]
    cols = [[str(int(i)) for i in ids], [stamps.get(int(k), '0000-00-00 00:00:00.000') for k in t[:, 0]],
            [str(int(k)) for k in t[:, 0]], fmt(ox, 1), fmt(oy, 1), fmt(E, 2), fmt(N, 2), fmt(lat, 7), fmt(lon, 7),
            fmt(L, 2), fmt(Wd, 2), [str(int(c)) for c in t[:, 10]], fmt(sp, 1), fmt(ac, 2), [str(int(b)) for b in vis]]
    head = ('Vehicle_ID,Timestamp,Frame_Number,Ortho_X,Ortho_Y,Local_X,Local_Y,Latitude,Longitude,Vehicle_Length,'
            'Vehicle_Width,Vehicle_Class,Vehicle_Speed,Vehicle_Acceleration,Visibility\n')
    return head + ''.join(','.join(r) + '\n' for r in zip(*cols)), len(keep)

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--cpp', help='path of geotrack_postprocess_bench to run for the ratio')
    ap.add_argument('--repeats', type=int, default=5)
    args = ap.parse_args()
    paths = (os.path.join(D, 'results-full/U_video_cut.txt'), os.path.join(D, 'results-full/U_video_cut_geo_transf.txt'),
             os.path.join(D, 'U_ortho_affine_refit.txt'), os.path.join(D, 'U_video_cut_flightlog.csv'))
    best = float('inf')
    for _ in range(args.repeats):
        # CPU time, like Google Benchmark's items_per_second: the build machine is shared, so
        # wall-clock time would mostly measure the other processes.
        t0 = time.process_time(); csv, rows = postprocess(*paths); best = min(best, time.process_time() - t0)
    # Sanity: the same steps -> the published CSV (less Road_Section/Lane_Number) on ~every row.
    ref = [l.split(',') for l in open(os.path.join(D, 'results-full/U_video_cut.csv')).read().splitlines()]
    ref = [','.join(r[:14] + r[16:]) for r in ref]
    mine = csv.splitlines()
    same = sum(a == b for a, b in zip(mine, ref)) / len(ref)
    py_rate = rows / best
    print(f'numpy/scipy: {rows} track rows in {best * 1e3:.1f} ms CPU (best of {args.repeats}) = {py_rate / 1e6:.3f} M rows/s; '
          f'{100 * same:.2f} % of CSV lines identical to the published file')
    if args.cpp:
        out = subprocess.run([args.cpp, '--benchmark_format=json', '--benchmark_filter=Postprocess/in_memory',
                              '--benchmark_repetitions=3', '--benchmark_report_aggregates_only=true'],
                             check=True, capture_output=True, text=True).stdout
        js = json.loads(out)
        cpp = [b for b in js['benchmarks'] if b.get('aggregate_name') == 'median'][0]
        cpp_rate = cpp['items_per_second']
        print(f'geotrack C++: {cpp_rate / 1e6:.3f} M rows/s (median of 3, one core) -> {cpp_rate / py_rate:.1f}x numpy/scipy')

if __name__ == '__main__':
    sys.exit(main())
