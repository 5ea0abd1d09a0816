# SPDX-License-Identifier: MIT
"""geotrack.batch: the function `geotrack batch` calls, with typed options, on a folder of two
synthetic flights (each folder supplies its detections, orthophoto and lanes): the program's
files, a result that says what ran, a rerun that skips everything, a dry run, shards and the
errors of bad options."""
from __future__ import annotations

import json
import shutil

import pytest
from conftest import ROOT, run_cli

import geotrack


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    root = tmp_path_factory.mktemp("batch")
    for name, seed in (("a", 3), ("b", 4)):
        geotrack.synth(ROOT / "examples" / "data" / "00003.jpg", root / "videos" / name, progress=False,
                       config=geotrack.SynthConfig(seconds=1, size="480x270", seed=seed))
    return root


def test_batch_writes_the_programs_files_and_says_what_it_ran(flights):
    videos = flights / "videos"  # both flights' videos are video.mp4: outputs beside each (bare folder names)
    run_cli("-q", "batch", videos, "-o", "program", "--extract-arg=--tracker=ocsort",
            "--georeference-arg=--uncertainty")
    r = geotrack.batch(videos, output="python", tracker="ocsort",
                       georeference=geotrack.GeoreferenceConfig(uncertainty=True), progress=False)
    assert r["videos_found"] == 2 and r["shard"] == (1, 1)
    assert r["stages_run"] == 6 and r["outcome"] == {"ok": 2} and r["not_ok"] == 0
    assert r["index_html"] == str(videos / "batch_report.html")
    for flight in ("a", "b"):
        python, program = videos / flight / "python", videos / flight / "program"
        for name in ("video.txt", "video_vid_transf.txt", "video.csv"):
            assert (python / name).read_bytes() == (program / name).read_bytes(), (flight, name)
        header = (python / "video.csv").read_text().splitlines()[0]
        assert "Position_Sigma" in header  # the georeference options reached every video
    record = json.loads((videos / "a" / "python" / "video_run.json").read_text())
    assert [s["name"] for s in record["stages"]] == ["extract", "georeference", "report"]
    assert "ocsort" in record["configuration"]

    again = geotrack.batch(videos, output="python", tracker="ocsort",
                           georeference=geotrack.GeoreferenceConfig(uncertainty=True), progress=False)
    assert again["stages_run"] == 0 and again["stages_skipped"] == 6


def test_batch_dry_run_shards_and_bad_options(flights):
    plan = geotrack.batch(flights / "videos", output="dry", dry_run=True, shard=(2, 2), progress=False)
    assert plan["videos_in_shard"] == 1 and len(plan["plan"]) == 3
    assert all(line.startswith("run: ") for line in plan["plan"])
    assert "/b/" in plan["plan"][0]  # sorted: a, b -> shard 2 of 2 has b
    assert not (flights / "videos" / "b" / "dry").exists()  # a dry run writes nothing
    with pytest.raises(TypeError, match="no_such_option"):
        geotrack.batch(flights / "videos", no_such_option=1)
    with pytest.raises(ValueError, match="3/2"):
        geotrack.batch(flights / "videos", shard=(3, 2), dry_run=True, progress=False)
    with pytest.raises(ValueError, match="detections_format.*xml"):
        geotrack.batch(flights / "videos", detections_format="xml", dry_run=True, progress=False)
    with pytest.raises(TypeError, match="georeference"):
        geotrack.batch(flights / "videos", georeference={"uncertainty": True}, dry_run=True)


def test_batch_records_a_bad_video_and_goes_on(flights, tmp_path):
    videos = tmp_path / "videos"
    shutil.copytree(flights / "videos" / "a", videos / "a", ignore=shutil.ignore_patterns("program", "python"))
    (videos / "broken").mkdir()
    (videos / "broken" / "clip.mp4").write_bytes(b"not a video")
    r = geotrack.batch(videos, output="out", progress=False)
    assert r["outcome"] == {"ok": 1, "failed": 1} and r["not_ok"] == 1
    report = json.loads((videos / "out" / "batch_report.json").read_text())
    assert report["counts"]["failed"] == 1
