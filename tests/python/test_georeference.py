# SPDX-License-Identifier: MIT
"""geotrack.georeference and geotrack.write_dataset_csv on the geo-trax sample: the CSV written
from Python is byte-identical to `geotrack georeference`'s; the DataFrame has the dataset's
columns and types; bad inputs raise clear errors and write nothing."""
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
