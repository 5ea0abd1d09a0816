# SPDX-License-Identifier: MIT
"""Fixtures of the Python package's tests: the real data folder, the built geotrack program, a
short synthetic clip made once per session with ``geotrack.synth`` (docs/synthetic.md), and a
detector callback that replays YOLO label files. Run by ctest (label python) with
PYTHONPATH=build/python; a session whose tests all skip prints GEOTRACK-SKIPPED."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import geotrack

ROOT = Path(__file__).resolve().parents[2]
BINARY_DIR = Path(os.environ.get("GEOTRACK_BINARY_DIR", ROOT / "build"))
DATA_DIR = Path(os.environ.get("GEOTRACK_DATA_DIR") or (ROOT.parent / "shared" / "data"))
GEOTRACK_EXE = BINARY_DIR / "bin" / "geotrack"


def data_path(rel: str) -> Path:
    """A path in the real data folder; skips the test when it is missing."""
    p = DATA_DIR / rel
    if not p.exists():
        pytest.skip(f"real data not found: {p} (set GEOTRACK_DATA_DIR)")
    return p


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the built ``geotrack`` program; skips the test when it was not built."""
    if not GEOTRACK_EXE.exists():
        pytest.skip(f"the geotrack program is not built ({GEOTRACK_EXE}; target geotrack_cli)")
    r = subprocess.run([str(GEOTRACK_EXE), "-q", *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"geotrack {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


class YoloReplay:
    """A detector callback replaying per-frame YOLO label files (``<folder>/video_<k+1>.txt``,
    ``class xc yc w h conf`` normalised), the way an Ultralytics model's boxes would arrive:
    (N, 6) x1, y1, x2, y2, score, class in pixels."""

    def __init__(self, folder: Path, stem: str = "video"):
        self.folder, self.stem = Path(folder), stem
        self.calls = 0
        self.frames: list = []

    def boxes(self, k: int, width: int, height: int) -> np.ndarray:
        p = self.folder / f"{self.stem}_{k + 1}.txt"
        if not p.exists():
            return np.empty((0, 6))
        rows = np.loadtxt(p, ndmin=2)
        if rows.size == 0:
            return np.empty((0, 6))
        cx, cy, w, h = rows[:, 1] * width, rows[:, 2] * height, rows[:, 3] * width, rows[:, 4] * height
        conf = rows[:, 5] if rows.shape[1] > 5 else np.ones(len(rows))
        return np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, conf, rows[:, 0]])

    def __call__(self, frame: np.ndarray, k: int) -> np.ndarray:
        self.calls += 1
        return self.boxes(k, frame.shape[1], frame.shape[0])


CLIP_FRAMES = 29  #: frames of the session's clip (1 s at 29.97 frames/s)


@pytest.fixture(scope="session")
def clip(tmp_path_factory) -> Path:
    """A 1-second 960x540 synthetic flight over the real Songdo scene 00003 (29 frames; video,
    YOLO detections, truth, georeferencing inputs), made with geotrack.synth."""
    scene = data_path("songdo-scenes/00003.jpg")
    out = tmp_path_factory.mktemp("clip") / "flight"
    summary = geotrack.synth(scene, out, seconds=1, size="960x540", seed=3, progress=False)
    assert summary["frames"] == CLIP_FRAMES
    return out


def pytest_sessionfinish(session, exitstatus):
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is None:
        return
    passed = len(reporter.stats.get("passed", []))
    skipped = len(reporter.stats.get("skipped", []))
    if skipped > 0 and passed == 0 and not reporter.stats.get("failed"):
        print("\nGEOTRACK-SKIPPED: every test skipped (missing real data or program)")


def gil_free_steps(call) -> int:
    """How far a Python thread counts while `call()` runs. The switch interval is raised to 5 s
    and the counting thread yields the GIL at every step, so it can count only while the main
    thread has released the GIL: a call that holds it gives (nearly) 0."""
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1
            time.sleep(0)

    old = sys.getswitchinterval()
    sys.setswitchinterval(5.0)
    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.02)
        before = counter[0]
        call()
        return counter[0] - before
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)


def interrupted(call, started: threading.Event, done: list, timeout: float = 30) -> int:
    """Runs `call()` while another thread sends SIGINT to this process once `started` is set;
    asserts that the KeyboardInterrupt leaves the call. @returns len(done) when the signal was
    sent (the work done by then, for a bound on the work done after it)."""
    sent = []

    def interrupt():
        started.wait(timeout)
        sent.append(len(done))
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        t.join()
    assert sent, "the call ended before the interrupt was sent"
    return sent[0]
