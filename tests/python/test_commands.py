# SPDX-License-Identifier: MIT
"""geotrack.synth and geotrack.sweep, thin wrappers of the commands: their summaries as dicts, the
commands' option names, no partial output when interrupted, results equal to the program's."""
import csv
import json
import math
import os

import pytest

import geotrack
from conftest import CLIP_FRAMES, data_path, run_cli


def test_synth_summary_and_files(clip):
    summary = json.loads((clip / "synth.json").read_text())
    assert summary["synthetic"] is True and summary["frame_w"] == 960 and summary["frames"] == CLIP_FRAMES
    for f in ("video.mp4", "geo_transf.txt", "ortho_affine.txt", "orthophoto.png", "truth/tracks_mot.txt"):
        assert (clip / f).exists(), f
    assert not [p for p in os.listdir(clip.parent) if ".partial-" in p]


def test_synth_refuses_to_overwrite_and_leaves_nothing_when_interrupted(clip, tmp_path):
    with pytest.raises(FileExistsError, match="overwrite=True"):
        geotrack.synth(data_path("songdo-scenes/00003.jpg"), clip)

    def stop(done, total):
        if done == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        geotrack.synth(data_path("songdo-scenes/00003.jpg"), tmp_path / "flight", seconds=1, size="640x360", progress=stop)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(TypeError, match="unexpected keyword argument 'secnds'"):
        geotrack.synth(data_path("songdo-scenes/00003.jpg"), tmp_path / "flight", secnds=1)
    assert "seconds" in geotrack.synth_options() and "default 60" in geotrack.synth_options()["seconds"]


def same(value, text: str) -> bool:
    """A summary value parsed by geotrack.sweep equals the program's text."""
    try:
        number = float(text)
    except ValueError:
        return str(value) == text
    if math.isnan(number):
        return isinstance(value, float) and math.isnan(value)
    return value == number


def test_sweep_equals_the_program(tmp_path):
    scenes = data_path("songdo-scenes")
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"N": [2], "seed": [0], "detector_name": ["orb"], "max_features": [500, 1000]}))
    run_cli("sweep", spec, "--scenes", scenes, "--out", tmp_path / "cli", "--threads", "1", "--no-plot")
    got = geotrack.sweep(spec, scenes, tmp_path / "py", threads=2, no_plot=True, progress=False)
    assert got["threads"] == 2 and len(got["summary"]) == 2
    with open(tmp_path / "cli" / "summary.csv", newline="") as f:
        cli = list(csv.DictReader(f))
    timing = {"mean_time_ms", "mean_cpu_ms"}
    for mine, theirs in zip(got["summary"], cli):
        for k, v in theirs.items():
            if k not in timing:
                assert same(mine[k], v), (k, mine[k], v)
    assert got["summary"][0]["max_features"] == 500 and got["summary"][0]["trials"] == 6
    # resumable: a second call computes nothing and gives the same summary
    again = geotrack.sweep(spec, scenes, tmp_path / "py", threads=1, no_plot=True, progress=False)
    assert again["summary"] == got["summary"]


def test_ctrl_c_stops_a_sweep_running_on_worker_threads(tmp_path):
    import signal
    import threading
    import time

    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"N": [20], "seed": [0], "detector_name": ["orb"], "max_features": [500]}))
    done, first = [], threading.Event()

    def progress(k, total):  # called from the sweep's worker threads, with the GIL
        done.append(k)
        first.set()

    sent = []

    def interrupt():
        first.wait(60)
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            geotrack.sweep(spec, data_path("songdo-scenes"), tmp_path / "out", threads=2, no_plot=True, progress=progress)
        stopped = time.perf_counter()
    finally:
        t.join()
    assert sent and max(done) < 60, "the sweep went to the end"
    assert stopped - sent[0] < 5.0
    assert not (tmp_path / "out" / "summary.csv").exists()
