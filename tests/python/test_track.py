# SPDX-License-Identifier: MIT
"""geotrack.track, geotrack.BotSort and geotrack.ByteTrack: on the tracker golden scene and on the
geo-trax sample's boxes, track() gives the rows `geotrack track` writes (the same file bytes, and
the same values in the array)."""
import numpy as np
import pytest

import geotrack
from conftest import data_path, run_cli

ROW = "{:d},{:d},{:.4f},{:.4f},{:.4f},{:.4f},{:.6f},{:d}\n"


def as_text(rows: np.ndarray) -> str:
    """The array printed as `geotrack track` prints its rows."""
    return "".join(ROW.format(int(r[0]), int(r[1]), r[2], r[3], r[4], r[5], r[6], int(r[7])) for r in rows)


@pytest.mark.parametrize("tracker,gmc", [("botsort", "none"), ("botsort", "warps"), ("bytetrack", "none")])
def test_golden_scene_equals_the_program(tmp_path, tracker, gmc):
    det = data_path("tracker-golden-synth/det.txt")
    warps = data_path("tracker-golden-synth/true_warps.txt")
    args = ["track", "--tracker", tracker, "--dets", det, "--out", tmp_path / "cli.txt"]
    if gmc == "warps":
        args += ["--gmc", "warps", "--warps", warps]
    run_cli(*args)
    expected = (tmp_path / "cli.txt").read_text()
    dets = np.loadtxt(det, delimiter=",")
    rows = geotrack.track(dets, tracker, warps=warps if gmc == "warps" else None, out=tmp_path / "py.txt")
    assert rows.shape[1] == 8 and rows.dtype == np.float64 and rows.flags.owndata
    assert len(rows) > 100
    assert as_text(rows) == expected
    assert (tmp_path / "py.txt").read_text() == expected
    if gmc == "warps":  # warps as an (F, 2, 3) array indexed by 0-based frame
        w = np.loadtxt(warps)
        table = np.tile(np.eye(3)[:2], (int(w[:, 0].max()), 1, 1))
        table[w[:, 0].astype(int) - 1] = w[:, 1:].reshape(-1, 2, 3)
        assert as_text(geotrack.track(dets, tracker, warps=table)) == expected


def test_geotrax_sample_boxes_equal_the_program(tmp_path):
    t = np.loadtxt(data_path("geotrax-U/results-full/U_video_cut.txt"), delimiter=",")
    # MOT detections from the sample's raw boxes: frame (1-based), -1, x, y, w, h, score, class.
    dets = np.column_stack([t[:, 0] + 1, -np.ones(len(t)), t[:, 2] - t[:, 4] / 2, t[:, 3] - t[:, 5] / 2, t[:, 4], t[:, 5],
                            t[:, 11], t[:, 10]])
    with open(tmp_path / "det.txt", "w") as f:
        for r in dets.tolist():
            f.write(f"{int(r[0])},-1,{r[2]!r},{r[3]!r},{r[4]!r},{r[5]!r},{r[6]!r},{int(r[7])}\n")
    run_cli("track", "--dets", tmp_path / "det.txt", "--out", tmp_path / "cli.txt", "--track-buffer", "60")
    rows = geotrack.track(dets, track_buffer=60)
    assert as_text(rows) == (tmp_path / "cli.txt").read_text()
    assert len(np.unique(rows[:, 1])) > 100


def test_frame_by_frame_trackers():
    det = np.loadtxt(data_path("tracker-golden-synth/det.txt"), delimiter=",")
    whole = geotrack.track(det, "bytetrack")
    trk = geotrack.ByteTrack()
    got = []
    for k in range(int(det[:, 0].max())):
        d = det[det[:, 0] == k + 1]
        xyxy = np.column_stack([d[:, 2], d[:, 3], d[:, 2] + d[:, 4], d[:, 3] + d[:, 5], d[:, 6], d[:, 7]])
        out = trk.update(xyxy, k)
        assert out.shape[1] == 8
        for r in out:  # x1, y1, x2, y2, id, score, class, det_index
            got.append([k + 1, r[4], r[0], r[1], r[2] - r[0], r[3] - r[1], r[5], r[6]])
    got = np.array(got)
    assert got.shape == whole.shape
    assert np.array_equal(got[:, [0, 1, 7]], whole[:, [0, 1, 7]])
    assert np.allclose(got[:, 2:7], whole[:, 2:7], rtol=0, atol=1e-6)
    assert trk.frames_processed > 0
    trk.reset()
    assert trk.frames_processed == 0


def test_tracker_options_and_config():
    det = np.loadtxt(data_path("tracker-golden-synth/det.txt"), delimiter=",")
    a = geotrack.track(det, track_buffer=5, match_thresh=0.7)
    b = geotrack.track(det, config={"track_buffer": 5, "match_thresh": 0.7})
    assert np.array_equal(a, b)
    c = geotrack.track(det, config={"track_buffer": 90}, track_buffer=5, match_thresh=0.7)  # options win
    assert np.array_equal(a, c)
    with pytest.raises(TypeError, match="track_bufer"):
        geotrack.track(det, track_bufer=5)
    # a TrackerConfig object as the configuration, and its fields as keywords
    cfg = geotrack.TrackerConfig(botsort=geotrack.BotSortOptions(track_buffer=5, match_thresh=0.7))
    assert np.array_equal(geotrack.track(det, config=cfg), a)
    assert np.array_equal(geotrack.track(det, botsort=cfg.botsort), a)
    assert np.array_equal(geotrack.track(det, config=geotrack.TrackerConfig(tracker="bytetrack"), track_buffer=5,
                                         match_thresh=0.7), geotrack.track(det, "bytetrack", track_buffer=5, match_thresh=0.7))
    with pytest.raises(TypeError, match=r"BotSortOptions.track_buffer: expected int, got str"):
        geotrack.BotSortOptions(track_buffer="5")
    with pytest.raises(TypeError, match="unexpected keyword argument 'tracker'"):
        geotrack.BotSort(tracker="ocsort")
    with pytest.raises(geotrack.Error, match="match_thresh"):
        geotrack.track(det, match_thresh=1.5)
    with pytest.raises(ValueError, match=r"dets: expected an \(N, 6\+\) array"):
        geotrack.track(det[:, :5])


@pytest.mark.parametrize("tracker", ["ocsort", "deepocsort", "fasttrack", "tracktrack"])
def test_every_tracker_equals_the_program(tmp_path, tracker):
    """The newer trackers through track() and Tracker give `geotrack track`'s rows (a preset's
    values and a program option too)."""
    det = data_path("tracker-golden-synth/det.txt")
    warps = data_path("tracker-golden-synth/true_warps.txt")
    run_cli("track", "--tracker", tracker, "--dets", det, "--out", tmp_path / "cli.txt", "--gmc", "warps", "--warps", warps,
            "-c", "lenient", "--track-buffer", "12")
    expected = (tmp_path / "cli.txt").read_text()
    dets = np.loadtxt(det, delimiter=",")
    rows = geotrack.track(dets, tracker, warps=warps, config="lenient", track_buffer=12)
    assert len(rows) > 100
    assert as_text(rows) == expected
    # Frame by frame: the same rows (every frame is updated by these trackers).
    w = {int(r[0]) - 1: r[1:].reshape(2, 3) for r in np.loadtxt(warps)}
    trk = geotrack.Tracker(tracker, config="lenient", track_buffer=12)
    got = []
    for k in range(int(dets[:, 0].max())):
        d = dets[dets[:, 0] == k + 1]
        xyxy = np.column_stack([d[:, 2], d[:, 3], d[:, 2] + d[:, 4], d[:, 3] + d[:, 5], d[:, 6], d[:, 7]])
        for r in trk.update(xyxy, k, w.get(k, np.eye(3)[:2])):
            got.append([k + 1, r[4], r[0], r[1], r[2] - r[0], r[3] - r[1], r[5], r[6]])
    got = np.array(got)
    assert np.array_equal(got[:, [0, 1, 7]], rows[:, [0, 1, 7]])
    assert np.allclose(got[:, 2:7], rows[:, 2:7], rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="embeddings: only deepocsort and tracktrack"):
        geotrack.track(dets, "ocsort", embeddings=det)
