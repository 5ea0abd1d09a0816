# SPDX-License-Identifier: MIT
"""geotrack.georeference and geotrack.write_dataset_csv on the geo-trax sample: the CSV written
from Python is byte-identical to `geotrack georeference`'s; the DataFrame has the dataset's
columns and types; bad inputs raise clear errors and write nothing; GeoreferenceConfig given as
options= or as keywords (its fields or the program's names) gives the same table."""
import numpy as np
import pandas as pd
import pytest

import geotrack
from conftest import data_path, run_cli


@pytest.fixture(scope="module")
def sample():
    d = data_path("geotrax-U")
    return {
        "tracks": d / "results-full/U_video_cut.txt",
        "vid_transf": d / "results-full/U_video_cut_vid_transf.txt",
        "geo_transf": d / "results-full/U_video_cut_geo_transf.txt",
        "ortho_params": d / "U_ortho_affine_refit.txt",
        "flight_log": d / "U_video_cut_flightlog.csv",
    }


def cli_csv(sample, out, *extra):
    run_cli("georeference", sample["tracks"], "--vid-transf", sample["vid_transf"], "--geo-transf", sample["geo_transf"],
            "--ortho-params", sample["ortho_params"], "--flight-log", sample["flight_log"], "--out", out, *extra)
    return out.read_bytes()


def test_dataset_csv_is_byte_identical_to_the_program(sample, tmp_path):
    expected = cli_csv(sample, tmp_path / "cli.csv")
    df = geotrack.georeference(sample["tracks"], vid_transf=sample["vid_transf"], geo_transf=sample["geo_transf"],
                               ortho_params=sample["ortho_params"], flight_log=sample["flight_log"])
    assert isinstance(df, pd.DataFrame) and len(df) > 10000
    geotrack.write_dataset_csv(df, tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == expected
    # The columns and types of the dataset CSV.
    assert list(df.columns) == ["Vehicle_ID", "Timestamp", "Frame_Number", "Ortho_X", "Ortho_Y", "Local_X", "Local_Y",
                                "Latitude", "Longitude", "Vehicle_Length", "Vehicle_Width", "Vehicle_Class",
                                "Vehicle_Speed", "Vehicle_Acceleration", "Visibility"]
    assert df.Vehicle_ID.dtype == np.int64 and df.Frame_Number.dtype == np.int64 and df.Vehicle_Class.dtype == np.int64
    assert df.Vehicle_Speed.dtype == np.float64 and df.Latitude.dtype == np.float64
    assert isinstance(df.Timestamp.iloc[0], str) and df.Timestamp.iloc[0].startswith("20")
    assert set(df.Visibility.unique()) <= {0, 1}
    # Against the published file (less its road columns): the same dataset.
    published = pd.read_csv(data_path("geotrax-U/results-full/U_video_cut.csv"))
    assert len(published) == len(df)
    assert np.allclose(published.Local_X, df.Local_X, atol=0.006)


def test_inputs_in_memory_give_the_same_bytes(sample, tmp_path):
    expected = cli_csv(sample, tmp_path / "cli.csv", "--smoother", "savgol", "--min-traj-length", "30")
    table = geotrack.TrackTable.read(sample["tracks"])
    H = np.loadtxt(sample["geo_transf"], delimiter=",").reshape(3, 3)
    df = geotrack.georeference(table, vid_transf=sample["vid_transf"], geo_transf=H, ortho_params=sample["ortho_params"],
                               flight_log=sample["flight_log"], smoother="savgol", min_traj_length=30)
    geotrack.write_dataset_csv(df, tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == expected
    # a dict of columns writes the same bytes
    geotrack.write_dataset_csv({c: df[c].to_numpy() for c in df.columns}, tmp_path / "dict.csv")
    assert (tmp_path / "dict.csv").read_bytes() == expected


def test_zero_standing_equals_the_program_and_only_lowers_standing_speeds(sample, tmp_path):
    expected = cli_csv(sample, tmp_path / "cli.csv", "--zero-standing")
    df = geotrack.georeference(sample["tracks"], vid_transf=sample["vid_transf"], geo_transf=sample["geo_transf"],
                               ortho_params=sample["ortho_params"], flight_log=sample["flight_log"], zero_standing=True)
    geotrack.write_dataset_csv(df, tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == expected
    ref = geotrack.georeference(sample["tracks"], vid_transf=sample["vid_transf"], geo_transf=sample["geo_transf"],
                                ortho_params=sample["ortho_params"], flight_log=sample["flight_log"])
    changed = ref.Vehicle_Speed.ne(df.Vehicle_Speed) & ref.Vehicle_Speed.notna()
    assert changed.sum() > 1000  # the sample's queue stands
    assert (df.Vehicle_Speed[changed] == 0).all() and (ref.Vehicle_Speed[changed] < 15).all()


def test_read_dataset_csv_round_trip(sample, tmp_path):
    expected = cli_csv(sample, tmp_path / "cli.csv")
    df = geotrack.read_dataset_csv(tmp_path / "cli.csv")
    geotrack.write_dataset_csv(df, tmp_path / "again.csv")
    assert (tmp_path / "again.csv").read_bytes() == expected
    # the published file has road sections and lanes (optional columns)
    pub = geotrack.read_dataset_csv(data_path("geotrax-U/results-full/U_video_cut.csv"))
    assert "Road_Section" in pub.columns and str(pub.Lane_Number.dtype) == "Int64"
    geotrack.write_dataset_csv(pub, tmp_path / "pub.csv")
    assert (tmp_path / "pub.csv").read_bytes() == data_path("geotrax-U/results-full/U_video_cut.csv").read_bytes()


def test_track_table_columns_and_pandas(sample):
    table = geotrack.TrackTable.read(sample["tracks"])
    cols = table.columns()
    assert list(cols) == ["frame", "id", "xc", "yc", "w", "h", "xc_s", "yc_s", "w_s", "h_s", "class", "conf", "len_px",
                          "wid_px"]
    assert all(c.flags.owndata and len(c) == len(table) for c in cols.values())
    df = table.to_pandas()
    assert df.shape == (len(table), 14) and df["frame"].dtype == np.int64
    again = geotrack.TrackTable.from_columns(df)
    assert again.columns()["xc_s"].tobytes() == cols["xc_s"].tobytes()


def test_bad_inputs_raise_and_write_nothing(sample, tmp_path):
    with pytest.raises(geotrack.Error, match="nope.txt"):
        geotrack.georeference(tmp_path / "nope.txt", geo_transf=sample["geo_transf"], ortho_params=sample["ortho_params"])
    with pytest.raises(ValueError, match=r"geo_transf: expected a \(3, 3\) homography"):
        geotrack.georeference(sample["tracks"], geo_transf=np.eye(2), ortho_params=sample["ortho_params"])
    with pytest.raises(TypeError, match="smoothr"):
        geotrack.georeference(sample["tracks"], geo_transf=sample["geo_transf"], ortho_params=sample["ortho_params"],
                              smoothr="savgol")
    with pytest.raises(geotrack.Error, match="georef.filtering.kernel_sise"):
        geotrack.georeference(sample["tracks"], geo_transf=sample["geo_transf"], ortho_params=sample["ortho_params"],
                              config={"georef": {"filtering": {"kernel_sise": 3}}})
    df = geotrack.georeference(sample["tracks"], geo_transf=sample["geo_transf"], ortho_params=sample["ortho_params"])
    with pytest.raises(KeyError, match="Vehicle_Speed"):
        geotrack.write_dataset_csv(df.drop(columns=["Vehicle_Speed"]), tmp_path / "bad.csv")
    assert not any(tmp_path.iterdir())


def test_without_pandas_results_stay_numpy(sample):
    """pandas is optional: hidden from the interpreter, georeference gives a dict of numpy arrays."""
    code = (
        "import sys; sys.modules['pandas'] = None\n"
        "import numpy as np, geotrack\n"
        f"r = geotrack.georeference({str(sample['tracks'])!r}, geo_transf={str(sample['geo_transf'])!r}, "
        f"ortho_params={str(sample['ortho_params'])!r})\n"
        "assert isinstance(r, dict) and isinstance(r['Vehicle_Speed'], np.ndarray), type(r)\n"
        "geotrack.write_dataset_csv(r, sys.argv[1])\n"
        "try:\n"
        f"    geotrack.TrackTable.read({str(sample['tracks'])!r}).to_pandas()\n"
        "except ImportError as e:\n"
        "    assert 'python3-pandas' in str(e)\n"
        "else:\n"
        "    raise AssertionError('to_pandas without pandas')\n")
    import subprocess
    import sys
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([sys.executable, "-c", code, f"{d}/x.csv"], check=True)
        df = geotrack.georeference(sample["tracks"], geo_transf=sample["geo_transf"], ortho_params=sample["ortho_params"])
        geotrack.write_dataset_csv(df, f"{d}/y.csv")
        assert open(f"{d}/x.csv", "rb").read() == open(f"{d}/y.csv", "rb").read()


def test_georeference_config_class():
    """GeoreferenceConfig: its fields as attributes, keyword arguments onto them, enums by name."""
    c = geotrack.GeoreferenceConfig(geo_source="scale", scale_m_per_px=0.05)
    assert c.geo_source == geotrack.GeoTier.scale and c.scale_m_per_px == 0.05
    assert geotrack.GeoreferenceConfig(**c.to_dict()) == c and c.copy() == c and c != geotrack.GeoreferenceConfig()
    assert (c.frame_width_px, c.frame_height_px, c.smoother, c.gcp) == (3840, 2160, None, "")
    assert c.telemetry_sigma.yaw_deg == 2.0 and c.gcp_options.model == geotrack.GcpModel.auto
    c.set_fields(smoother="savgol", boundary=geotrack.Boundary.mirror, yaw_deg=-52, gcp=data_path("geotrax-U"))
    assert c.smoother == geotrack.SpeedSmoother.savgol and c.boundary == geotrack.Boundary.mirror
    assert c.yaw_deg == -52.0 and c.gcp == str(data_path("geotrax-U"))
    c.telemetry_sigma.yaw_deg = 3.5  # a nested configuration is the config's own
    assert c.telemetry_sigma.yaw_deg == 3.5
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'scale_m' \(fields: crs, min_traj_length"):
        geotrack.GeoreferenceConfig(scale_m=0.05)
    with pytest.raises(TypeError, match=r"GeoreferenceConfig.fps: expected float, got str \('fast'\)"):
        geotrack.GeoreferenceConfig(fps="fast")
    with pytest.raises(ValueError, match=r"GeoreferenceConfig.smoother: SpeedSmoother: expected one of gaussian, "
                                         r"savgol, got 'median'"):
        geotrack.GeoreferenceConfig(smoother="median")
    options = geotrack.georeference_options()
    assert list(options)[:2] == ["crs", "min_traj_length"]
    assert {"scale_m_per_px", "frame_size", "scale", "altitude", "yaw", "sensor_mm", "gcp_model"} <= options.keys()
    assert "metres per reference-frame pixel" in options["scale_m_per_px"] and "scale_m_per_px" in options["scale"]


def test_options_object_and_keywords_give_the_same_table(sample, tmp_path):
    """options= gives what the same fields as keywords give, and the program's option names too."""
    def csv(name, **kw):
        df = geotrack.georeference(sample["tracks"], **kw)
        geotrack.write_dataset_csv(df, tmp_path / name)
        return (tmp_path / name).read_bytes()

    run_cli("georeference", sample["tracks"], "--geo-source", "scale", "--scale", "0.05",
            "--frame-size", "3840x2160", "--smoother", "savgol", "--out", tmp_path / "cli.csv")
    expected = (tmp_path / "cli.csv").read_bytes()
    options = geotrack.GeoreferenceConfig(geo_source="scale", scale_m_per_px=0.05, smoother="savgol")
    assert csv("options.csv", options=options) == expected
    savgol = geotrack.SpeedSmoother.savgol
    assert csv("fields.csv", geo_source="scale", scale_m_per_px=0.05, smoother=savgol) == expected
    assert csv("names.csv", geo_source="scale", scale=0.05, smoother="savgol", frame_size=(3840, 2160)) == expected
    assert csv("mixed.csv", options=geotrack.GeoreferenceConfig(geo_source="scale"), scale=0.05,
               smoother="savgol") == expected
    assert options == geotrack.GeoreferenceConfig(geo_source="scale", scale_m_per_px=0.05, smoother=savgol)  # as given
    with pytest.raises(TypeError, match="give scale_m_per_px or scale, not both"):
        geotrack.georeference(sample["tracks"], scale_m_per_px=0.05, scale=0.05)
    with pytest.raises(ValueError, match="frame_size.*3840-2160"):
        geotrack.georeference(sample["tracks"], geo_source="scale", scale=0.05, frame_size="3840-2160")
    with pytest.raises(TypeError, match=r"altitude: GeoreferenceConfig.altitude_m: expected float, got str \('high'\)"):
        geotrack.georeference(sample["tracks"], flight_log=sample["flight_log"], altitude="high")
    with pytest.raises(TypeError, match="options: expected None or a GeoreferenceConfig, got dict"):
        geotrack.georeference(sample["tracks"], options={"geo_source": "scale"})
