# SPDX-License-Identifier: MIT
"""geotrack.georeference reaches every tier of `geotrack georeference` (app::georeference): on
the geo-trax sample, the CSV written from Python is byte-identical to the program's for the
orthophoto, telemetry, gcp (known distances) and scale tiers, and the tier's provenance is the
program's `.georef.json` less the run's own keys."""
import json

import pytest

import geotrack
from conftest import data_path, run_cli

RUN_KEYS = ("generator", "tracks", "dataset", "rows", "ortho_xy", "uncertainty")


@pytest.fixture(scope="module")
def sample():
    d = data_path("geotrax-U")
    return {
        "tracks": d / "results-full/U_video_cut.txt",
        "vid_transf": d / "results-full/U_video_cut_vid_transf.txt",
        "geo_transf": d / "results-full/U_video_cut_geo_transf.txt",
        "ortho_params": d / "U_ortho_affine_refit.txt",
        "flight_log": d / "U_video_cut_flightlog.csv",
        "srt": data_path("dji-srt/U_video_cut.srt"),
    }


def program(sample, out, *args):
    """The program's CSV bytes and its provenance (without the run's keys)."""
    run_cli("georeference", sample["tracks"], *args, "--out", out)
    prov = json.loads(out.with_suffix(".georef.json").read_text())
    return out.read_bytes(), {k: v for k, v in prov.items() if k not in RUN_KEYS}


def python_csv(df, out):
    geotrack.write_dataset_csv(df, out)
    return out.read_bytes()


def test_ortho_tier_is_byte_identical(sample, tmp_path):
    expected, prov = program(sample, tmp_path / "cli.csv", "--geo-source", "ortho", "--geo-transf",
                             sample["geo_transf"], "--ortho-params", sample["ortho_params"], "--flight-log",
                             sample["flight_log"], "--smoother", "savgol", "--boundary", "mirror")
    df = geotrack.georeference(sample["tracks"], geo_source="ortho", geo_transf=sample["geo_transf"],
                               ortho_params=sample["ortho_params"], flight_log=sample["flight_log"],
                               smoother="savgol", boundary="mirror")
    assert python_csv(df, tmp_path / "py.csv") == expected
    assert df.attrs["georeference"] == prov and prov["geo_source"] == "ortho"


def test_telemetry_tier_is_byte_identical(sample, tmp_path):
    expected, prov = program(sample, tmp_path / "cli.csv", "--geo-source", "telemetry", "--flight-log", sample["srt"])
    df = geotrack.georeference(sample["tracks"], geo_source="telemetry", flight_log=sample["srt"])
    assert python_csv(df, tmp_path / "py.csv") == expected
    assert df.attrs["georeference"] == prov and prov["camera"]["name"] == "mavic3"
    # with the yaw, an altitude and the uncertainty columns: still the program's bytes
    expected, prov = program(sample, tmp_path / "cli2.csv", "--flight-log", sample["srt"], "--yaw", "-52",
                             "--altitude", "150", "--uncertainty")
    df = geotrack.georeference(sample["tracks"], flight_log=sample["srt"], yaw=-52, altitude=150, uncertainty=True)
    assert python_csv(df, tmp_path / "py2.csv") == expected
    assert df.attrs["georeference"]["chosen_because"].startswith("auto")
    assert "Position_Sigma" in df.columns


def test_gcp_and_scale_tiers_are_byte_identical(sample, tmp_path):
    dist = tmp_path / "dist.csv"
    dist.write_text("x1_px,y1_px,x2_px,y2_px,distance_m\n100,100,1100,100,56.0\n200,900,200,1900,55.9\n")
    expected, prov = program(sample, tmp_path / "gcp.csv", "--gcp", dist)
    df = geotrack.georeference(sample["tracks"], gcp=dist)
    assert python_csv(df, tmp_path / "py_gcp.csv") == expected
    assert df.attrs["georeference"] == prov and prov["geo_source"] == "gcp"
    expected, prov = program(sample, tmp_path / "scale.csv", "--geo-source", "scale", "--scale", "0.05605")
    df = geotrack.georeference(sample["tracks"], geo_source="scale", scale=0.05605)
    assert python_csv(df, tmp_path / "py_scale.csv") == expected
    assert df.attrs["georeference"] == prov


def test_bad_tier_options_raise(sample):
    with pytest.raises(TypeError, match="altitud"):
        geotrack.georeference(sample["tracks"], geo_source="telemetry", flight_log=sample["srt"], altitud=150)
    with pytest.raises(geotrack.Error, match="--scale"):
        geotrack.georeference(sample["tracks"], geo_source="scale")
    with pytest.raises(ValueError, match="geo_source.*telemetri"):
        geotrack.georeference(sample["tracks"], geo_source="telemetri")
    with pytest.raises(geotrack.Error, match="nothing to georeference with"):
        geotrack.georeference(sample["tracks"])


def test_error_draws_are_the_programs(sample, tmp_path):
    """error_draws=N: the program's <out>.draws.csv values as (N, rows) arrays in df.attrs."""
    run_cli("georeference", sample["tracks"], "--flight-log", sample["srt"], "--yaw", "-52", "--error-draws", "4",
            "--error-draw-seed", "9", "--out", tmp_path / "cli.csv")
    df = geotrack.georeference(sample["tracks"], flight_log=sample["srt"], yaw=-52, error_draws=4, error_draw_seed=9)
    draws = df.attrs["error_draws"]
    assert set(draws) == {"Local_X", "Local_Y", "Vehicle_Speed"}
    assert draws["Local_X"].shape == (4, len(df)) and "Position_Sigma" in df.columns
    lines = (tmp_path / "cli.draws.csv").read_text().splitlines()
    assert lines[0] == "Draw,Vehicle_ID,Frame_Number,Local_X,Local_Y,Vehicle_Speed" and len(lines) == 4 * len(df) + 1
    # the file's values are the arrays' rounded to 3 decimals
    for line in lines[1::997]:
        r, v, k, x, y, s = line.split(",")
        row = df.index[(df["Vehicle_ID"] == int(v)) & (df["Frame_Number"] == int(k))][0]
        assert abs(draws["Local_X"][int(r), row] - float(x)) <= 0.0005 + 1e-9
        assert abs(draws["Local_Y"][int(r), row] - float(y)) <= 0.0005 + 1e-9
        assert (s == "") == (draws["Vehicle_Speed"][int(r), row] != draws["Vehicle_Speed"][int(r), row])
    # a draw moves the rows of the clip together (the tier's GNSS and yaw), by about the reported sd
    shift = (draws["Local_X"] - df["Local_X"].to_numpy()[None, :]).mean(axis=1)
    assert (abs(shift) > 0.05).any()
