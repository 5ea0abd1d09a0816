# SPDX-License-Identifier: MIT
"""geotrack.register and geotrack.Registrar on real Songdo scenes: the homography is the one
`geotrack register --json` prints, bit for bit, with the paper's policies and the fast ones;
images are viewed without a copy; the GIL is released while registering."""
import json

import numpy as np
import pytest

import geotrack
from conftest import data_path, gil_free_steps, run_cli


def warped(img: np.ndarray, angle_deg: float, tx: float, ty: float) -> np.ndarray:
    """The image rotated about its centre and shifted (nearest neighbour, black outside)."""
    h, w = img.shape[:2]
    a = np.deg2rad(angle_deg)
    c, s = np.cos(a), np.sin(a)
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    dx, dy = xs - w / 2 - tx, ys - h / 2 - ty
    sx = np.rint(c * dx + s * dy + w / 2).astype(np.intp)
    sy = np.rint(-s * dx + c * dy + h / 2).astype(np.intp)
    inside = (sx >= 0) & (sx < w) & (sy >= 0) & (sy < h)
    out = np.zeros_like(img)
    out[inside] = img[sy[inside], sx[inside]]
    return out


def yolo_xyxy(path, width, height) -> np.ndarray:
    rows = np.loadtxt(path, ndmin=2)
    cx, cy, w, h = rows[:, 1] * width, rows[:, 2] * height, rows[:, 3] * width, rows[:, 4] * height
    return np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])


@pytest.fixture(scope="module", params=["00003", "00972"])
def pair(request, tmp_path_factory):
    """A real scene and the scene rotated by 1.5 degrees and shifted (37, -21) px, as PNG files
    (lossless: the program reads the same pixels), with the scene's boxes."""
    scene = data_path(f"songdo-scenes/{request.param}.jpg")
    ref = geotrack.read_image(scene)
    cur = warped(ref, 1.5, 37.0, -21.0)
    d = tmp_path_factory.mktemp(f"pair{request.param}")
    geotrack.write_image(d / "ref.png", ref)
    geotrack.write_image(d / "cur.png", cur)
    boxes = scene.with_suffix(".txt")
    # The current image's boxes, moved with the image, as a pixel box file (xc yc w h).
    xyxy = yolo_xyxy(boxes, ref.shape[1], ref.shape[0])
    centre = np.column_stack([(xyxy[:, 0] + xyxy[:, 2]) / 2, (xyxy[:, 1] + xyxy[:, 3]) / 2])
    a = np.deg2rad(1.5)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    moved = (centre - [ref.shape[1] / 2, ref.shape[0] / 2]) @ R.T + [ref.shape[1] / 2 + 37.0, ref.shape[0] / 2 - 21.0]
    size = np.column_stack([xyxy[:, 2] - xyxy[:, 0], xyxy[:, 3] - xyxy[:, 1]])
    (d / "cur.csv").write_text("".join(f"{x!r} {y!r} {w!r} {h!r}\n" for (x, y), (w, h) in zip(moved.tolist(), size.tolist())))
    return {"dir": d, "ref": ref, "cur": cur, "ref_boxes": boxes, "cur_boxes": d / "cur.csv", "ref_xyxy": xyxy}


@pytest.mark.parametrize("fast", [False, True], ids=["paper", "fast"])
def test_register_equals_the_program_bit_for_bit(pair, fast):
    d = pair["dir"]
    policy = ["--matcher", "simd", "--estimator", "geotrack"] if fast else []
    cli = json.loads(run_cli("register", d / "ref.png", d / "cur.png", "--ref-boxes", pair["ref_boxes"], "--cur-boxes",
                             pair["cur_boxes"], "--json", *policy).stdout)
    H, info = geotrack.register(pair["ref"], pair["cur"], ref_boxes=pair["ref_boxes"], cur_boxes=pair["cur_boxes"], fast=fast)
    assert H.shape == (3, 3) and H.dtype == np.float64 and H.flags.owndata
    assert H.tobytes() == np.array(cli["H"], dtype=np.float64).reshape(3, 3).tobytes()
    for k in ("status", "fallback", "keypoints_ref", "keypoints_cur", "good_matches", "inliers"):
        assert info[k] == cli[k], k
    assert info["status"] == "ok" and info["inliers"] > 100
    assert set(info["ms_steps"]) == set(cli["ms_steps"])
    # The recovered motion is the one applied: H maps cur onto ref, so the image centre of cur
    # goes back by the shift.
    c = H @ [pair["ref"].shape[1] / 2 + 37.0, pair["ref"].shape[0] / 2 - 21.0, 1.0]
    assert np.allclose(c[:2] / c[2], [pair["ref"].shape[1] / 2, pair["ref"].shape[0] / 2], atol=1.5)


def test_boxes_as_arrays_and_the_registrar(pair):
    d = pair["dir"]
    cli = json.loads(run_cli("register", d / "ref.png", d / "cur.png", "--ref-boxes", pair["ref_boxes"], "--json").stdout)
    # Boxes as an (N, 4) x1, y1, x2, y2 array, as a detector gives them.
    H, info = geotrack.register(pair["ref"], pair["cur"], ref_boxes=pair["ref_xyxy"])
    assert H.tobytes() == np.array(cli["H"]).reshape(3, 3).tobytes()
    # A Registrar: the reference once, then frames; the same homography.
    reg = geotrack.Registrar()
    ref_info = reg.set_reference(pair["ref"], pair["ref_xyxy"])
    assert ref_info["status"] == "ok" and ref_info["keypoints_ref"] == cli["keypoints_ref"]
    H2, info2 = reg.register(pair["cur"])
    assert H2.tobytes() == H.tobytes() and info2["inliers"] == info["inliers"]
    # Options by the program's names, and config as a mapping with the reference's keys.
    H3, _ = geotrack.register(pair["ref"], pair["cur"], ref_boxes=pair["ref_xyxy"], max_features=1000)
    cli3 = json.loads(run_cli("register", d / "ref.png", d / "cur.png", "--ref-boxes", pair["ref_boxes"], "--json",
                              "--max-features", "1000").stdout)
    assert H3.tobytes() == np.array(cli3["H"]).reshape(3, 3).tobytes()
    H4, _ = geotrack.register(pair["ref"], pair["cur"], ref_boxes=pair["ref_xyxy"], config={"stabilo": {"max_features": 1000}})
    assert H4.tobytes() == H3.tobytes()


def test_images_are_viewed_without_a_copy(pair):
    img = pair["ref"]
    view = geotrack._geotrack._mat_view(img)
    assert view["data"] == img.__array_interface__["data"][0]
    assert (view["rows"], view["cols"], view["channels"]) == img.shape
    grey = np.ascontiguousarray(img[:, :, 1])
    g = geotrack._geotrack._mat_view(grey)
    assert g["data"] == grey.__array_interface__["data"][0] and g["channels"] == 1
    # read-only arrays are viewed too
    ro = img.copy()
    ro.setflags(write=False)
    assert geotrack._geotrack._mat_view(ro)["data"] == ro.__array_interface__["data"][0]


def test_the_gil_is_released_while_registering(pair):
    assert gil_free_steps(lambda: geotrack.register(pair["ref"], pair["cur"])) > 100
