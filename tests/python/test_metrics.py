# SPDX-License-Identifier: MIT
"""geotrack.metrics: mot() gives `geotrack mot-eval --json` on the TUD sequences, detection()
gives `geotrack det-eval --json` on boxes of the real Songdo scenes; corner_error and hea follow
their definitions (paper eq. 6)."""
import json

import numpy as np
import pytest

import geotrack
from conftest import data_path, run_cli


@pytest.mark.parametrize("seq", ["TUD-Campus", "TUD-Stadtmitte"])
def test_mot_equals_the_program(seq):
    gt = data_path(f"tud-motmetrics/{seq}/gt.txt")
    ts = data_path(f"tud-motmetrics/{seq}/test.txt")
    cli = json.loads(run_cli("mot-eval", gt, ts, "--json").stdout)
    got = geotrack.metrics.mot(gt, ts)
    assert list(got) == list(cli) and got == cli
    # arrays of MOT rows give the same numbers
    assert geotrack.metrics.mot(np.loadtxt(gt, delimiter=","), np.loadtxt(ts, delimiter=",")) == cli
    assert geotrack.metrics.mot(gt, ts, iou=0.7)["MOTA"] != cli["MOTA"]


@pytest.fixture(scope="module")
def detection_sets(tmp_path_factory):
    """Ground truth: the YOLO boxes of the three Songdo scenes; predictions: the boxes moved by a
    seeded few pixels with confidences, one missed, one false positive per image."""
    d = tmp_path_factory.mktemp("det")
    (d / "gt").mkdir()
    (d / "pred").mkdir()
    rng = np.random.default_rng(5)
    W, H = 3840, 2160
    gt_arrays, pred_arrays = {}, {}
    for name in ("00003", "00972", "03936"):
        rows = np.loadtxt(data_path(f"songdo-scenes/{name}.txt"), ndmin=2)
        (d / "gt" / f"{name}.txt").write_text(data_path(f"songdo-scenes/{name}.txt").read_text())
        pred = rows[1:].copy()
        pred[:, 1:3] += rng.normal(0, 3, (len(pred), 2)) / [W, H]
        conf = rng.uniform(0.2, 0.99, len(pred))
        fp = [[0, 0.5, 0.5, 0.01, 0.01]]
        lines = [f"{int(r[0])} {r[1]:.6f} {r[2]:.6f} {r[3]:.6f} {r[4]:.6f} {c:.6f}" for r, c in zip(pred, conf)]
        lines.append(f"{fp[0][0]} {fp[0][1]:.6f} {fp[0][2]:.6f} {fp[0][3]:.6f} {fp[0][4]:.6f} 0.300000")
        (d / "pred" / f"{name}.txt").write_text("\n".join(lines) + "\n")
        # the same sets as arrays, from the files' text
        def xyxy(r):
            cx, cy, w, h = r[:, 1] * W, r[:, 2] * H, r[:, 3] * W, r[:, 4] * H
            return np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])
        g = np.loadtxt(d / "gt" / f"{name}.txt", ndmin=2)
        p = np.loadtxt(d / "pred" / f"{name}.txt", ndmin=2)
        gt_arrays[name] = np.column_stack([xyxy(g), g[:, 0]])
        pred_arrays[name] = np.column_stack([xyxy(p), p[:, 5], p[:, 0]])
    return d, gt_arrays, pred_arrays


def test_detection_equals_the_program(detection_sets):
    d, gt_arrays, pred_arrays = detection_sets
    cli = json.loads(run_cli("det-eval", d / "gt", d / "pred", "--json", "--no-plots", "--image-size", "3840x2160").stdout)
    got = geotrack.metrics.detection(d / "pred", d / "gt", image_size="3840x2160")
    assert got == cli
    assert 0.5 < got["all"]["recall"] < 1 and got["all"]["ap50"] > 0.5
    # per-image arrays (by name, or by position) give the same metrics
    by_name = geotrack.metrics.detection(pred_arrays, gt_arrays)
    by_position = geotrack.metrics.detection(list(pred_arrays.values()), list(gt_arrays.values()))
    assert by_name == by_position
    for k in ("precision", "recall", "ap50", "ap50_95"):
        assert by_name["all"][k] == pytest.approx(cli["all"][k], abs=1e-9)
    cli_conf = json.loads(run_cli("det-eval", d / "gt", d / "pred", "--json", "--no-plots", "--image-size", "3840x2160",
                                  "--conf", "0.5", "--classes", "0", "1").stdout)
    assert geotrack.metrics.detection(d / "pred", d / "gt", image_size="3840x2160", conf=0.5, classes=[0, 1]) == cli_conf
    with pytest.raises(TypeError, match="both as paths or both as arrays"):
        geotrack.metrics.detection(d / "pred", gt_arrays)
    # the typed options: a DetectionEvalConfig gives what its fields as keywords give
    cfg = geotrack.DetectionEvalConfig(image_size=(3840, 2160), conf=0.5, classes=[0, 1])
    assert geotrack.metrics.detection(d / "pred", d / "gt", config=cfg) == cli_conf
    assert geotrack.metrics.detection(d / "pred", d / "gt", config=cfg, conf=0.25, classes=[]) == cli
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'cnf'"):
        geotrack.metrics.detection(d / "pred", d / "gt", cnf=0.5)
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'cnf' \(fields: format, .*conf"):
        geotrack._geotrack._detection(d / "pred", d / "gt", cnf=0.5)
    with pytest.raises(geotrack.Error, match="conf.*1.5"):
        geotrack.metrics.detection(d / "pred", d / "gt", conf=1.5)


def test_corner_error_and_hea():
    I = np.eye(3)
    assert geotrack.metrics.corner_error(I, I, 3840, 2160) == 0.0
    shift = np.array([[1.0, 0, 2.5], [0, 1, 0], [0, 0, 1]])
    assert geotrack.metrics.corner_error(I, shift, 100, 50) == pytest.approx(2.5)
    assert geotrack.metrics.corner_error(np.linalg.inv(shift), shift, 100, 50) == pytest.approx(0.0, abs=1e-12)
    assert geotrack.metrics.hea([0.5, 1.5, 0.2, 1.0], 1.0) == 0.5
    assert np.isnan(geotrack.metrics.hea([]))
    with pytest.raises(ValueError, match=r"H_est: expected a \(3, 3\) homography"):
        geotrack.metrics.corner_error(np.eye(2), I, 10, 10)
