# SPDX-License-Identifier: MIT
"""geotrack.synth and geotrack.sweep over the typed calls app::synthesize and app::run_sweep: their
summaries as dicts, the configurations as classes with the commands' option names, no partial
output when interrupted, results equal to the program's."""
import csv
import json
import math
import os

import pytest

import geotrack
from conftest import CLIP_FRAMES, data_path, interrupted, run_cli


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
    import threading

    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"N": [20], "seed": [0], "detector_name": ["orb"], "max_features": [500]}))
    done, first = [], threading.Event()

    def progress(k, total):  # called from the sweep's worker threads, with the GIL
        done.append(k)
        first.set()

    sent = interrupted(lambda: geotrack.sweep(spec, data_path("songdo-scenes"), tmp_path / "out", threads=2,
                                              no_plot=True, progress=progress), first, done, timeout=60)
    assert max(done) < 60, "the sweep went to the end"
    # Promptly: each of the 2 workers finishes at most the trial it is running.
    assert len(done) - sent <= 2, f"{len(done) - sent} trials finished after the interrupt"
    assert not (tmp_path / "out" / "summary.csv").exists()


def test_synth_config_class_and_the_programs_bytes(tmp_path):
    scene = data_path("songdo-scenes/00003.jpg")
    c = geotrack.SynthConfig(seconds=1, size=(320, 180), seed=5)
    assert c.size == geotrack.FrameSize("320x180") and str(c.size) == "320x180" and c.fps == pytest.approx(29.97, abs=1e-2)
    with pytest.raises(TypeError, match="SynthConfig.seconds: expected float, got str"):
        geotrack.SynthConfig(seconds="long")
    with pytest.raises(ValueError, match="12by7"):
        geotrack.FrameSize("12by7")
    with pytest.raises(TypeError, match="SynthConfig.size: expected FrameSize"):
        geotrack.SynthConfig(size="12by7")
    with pytest.raises(geotrack.Error, match="codec"):
        geotrack.synth(scene, tmp_path / "bad", config=c, codec="h264x", progress=False)
    assert not (tmp_path / "bad").exists()
    got = geotrack.synth(scene, tmp_path / "py", config=c, det_miss=0.05, no_video=True, progress=False)
    assert got["frame_w"] == 320 and got["seed"] == 5 and c.seed == 5 and c.det_miss == 0.01  # config not changed
    run_cli("synth", "--scene", scene, "--out", tmp_path / "cli", "--seconds", "1", "--size", "320x180", "--seed", "5",
            "--det-miss", "0.05", "--no-video")
    files = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    assert files and files == sorted(p.relative_to(tmp_path / "py") for p in (tmp_path / "py").rglob("*") if p.is_file())
    for f in files:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f


def test_sweep_config_class_enums_plot_and_compare(tmp_path):
    c = geotrack.SweepConfig(policies="opencv", trial_images="colour", hea_eps=[1, 3], runs="2")
    assert c.policies == geotrack.CampaignPolicies.opencv and str(c.policies) == "opencv"
    assert c.trial_images == geotrack.TrialImage.colour and c.hea_eps == [1.0, 3.0] and c.seed is None
    assert str(geotrack.SweepConfig().policies) == "exact-fast"
    with pytest.raises(ValueError, match="expected one of exact-fast, opencv, got 'fast'"):
        geotrack.SweepConfig(policies="fast")
    with pytest.raises(TypeError, match="unexpected keyword argument 'trails'"):
        geotrack.sweep(tmp_path / "spec.json", tmp_path, tmp_path / "out", trails=2)
    assert set(geotrack.sweep_options()) == set(geotrack.SweepConfig().to_dict())
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"N": [1], "seed": [0], "detector_name": ["orb"], "max_features": [300, 600]}))
    with pytest.raises(geotrack.Error, match="selects no run"):
        geotrack.sweep(spec, data_path("songdo-scenes"), tmp_path / "none", threads=1, runs="9", progress=False)
    got = geotrack.sweep(spec, data_path("songdo-scenes"), tmp_path / "out", threads=1, config=c, no_plot=True,
                         progress=False)
    assert got["computed"] == 1 and len(got["summary"]) == 1 and got["summary"][0]["max_features"] == 600
    assert "hea_3.0px" in got["summary"][0] and not got["plotted"]
    table = geotrack.compare_sweeps(tmp_path / "out", tmp_path / "out", hea_eps=[1])
    assert "3/3; 3/3" in table
    import shutil
    if shutil.which("gnuplot") is None:  # last: the checks above have run
        pytest.skip("gnuplot not installed (Debian gnuplot-nox, scripts/install-deps): plot_sweep not checked")
    geotrack.plot_sweep(tmp_path / "out", tmp_path / "fig.png")
    assert (tmp_path / "fig.png").stat().st_size > 0
