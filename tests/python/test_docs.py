# SPDX-License-Identifier: MIT
"""The walkthrough of docs/python.md runs as written (its ```python blocks between the
walkthrough markers, in order, in one namespace, from a scratch folder with examples/ beside it)
and leaves what it says: the program's files, the dataset CSV, the speed plot."""
import os
import re
from pathlib import Path

import geotrack
from conftest import ROOT


def walkthrough_blocks() -> list:
    text = (ROOT / "docs" / "python.md").read_text()
    section = text.split("<!-- walkthrough:begin -->")[1].split("<!-- walkthrough:end -->")[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_walkthrough_runs(tmp_path, monkeypatch):
    blocks = walkthrough_blocks()
    assert len(blocks) >= 5
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"docs/python.md walkthrough block {i + 1}", "exec"), namespace)
    assert sorted(os.listdir("run")) == ["speeds.png", "video.csv", "video.txt", "video_config.yaml", "video_reg_sigma.txt", "video_registration.csv", "video_vid_transf.txt"]
    assert Path("run/speeds.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    df = namespace["df"]
    assert len(df) > 100 and df.Vehicle_Speed.notna().any()
    assert geotrack.read_dataset_csv("run/video.csv").shape == df.shape
