# SPDX-License-Identifier: MIT
"""A whole run in Python through the typed options, on a synthetic flight over the embedded
Songdo scene: synth -> extract -> georeference (orthophoto tier, lanes) -> the dataset CSV, with
the bytes the program's `extract` and `georeference` write (the twin of tests/consumers/app)."""
from __future__ import annotations

from conftest import ROOT, run_cli

import geotrack


def test_synth_extract_georeference_write_the_programs_bytes(tmp_path):
    flight, program, python = tmp_path / "flight", tmp_path / "program", tmp_path / "python"
    geotrack.synth(ROOT / "examples" / "data" / "00003.jpg", flight, progress=False,
                   config=geotrack.SynthConfig(seconds=1, size="960x540", seed=3))
    ortho = ["--geo-transf", flight / "geo_transf.txt", "--ortho-params", flight / "ortho_affine.txt",
             "--segmentation", flight / "segmentation.csv", "--frame-size", "960x540", "--fps", "29.97002997"]
    run_cli("extract", flight / "video.mp4", "--detections", flight / "detections", "--detections-format", "yolo",
            "-o", program)
    run_cli("georeference", program / "video.txt", "--vid-transf", program / "video_vid_transf.txt", *ortho,
            "-o", program / "video.csv")

    tracks = geotrack.extract(flight / "video.mp4", detections=flight / "detections", detections_format="yolo",
                              output=python, progress=False)
    assert len(tracks) > 0
    df = geotrack.georeference(python / "video.txt", vid_transf=python / "video_vid_transf.txt",
                               geo_transf=flight / "geo_transf.txt", ortho_params=flight / "ortho_affine.txt",
                               segmentation=flight / "segmentation.csv", frame_size="960x540", fps=29.97002997)
    geotrack.write_dataset_csv(df, python / "video.csv")
    for name in ("video.txt", "video_vid_transf.txt", "video_registration.csv", "video.csv"):
        assert (python / name).read_bytes() == (program / name).read_bytes(), name
    assert len(df) > 0 and "Lane_Number" in df.columns
