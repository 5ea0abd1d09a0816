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
