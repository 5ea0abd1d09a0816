# SPDX-License-Identifier: MIT
"""geotrack.sumo_scenario on the geo-trax sample (real trajectories, 5 s): the scenario that
`geotrack sumo` builds, byte for byte, compiled by netconvert and run by sumo without teleports or
collisions; SumoSignals or its name; clear errors."""
import json
import shutil

import pytest

import geotrack
from conftest import data_path, run_cli

pytestmark = pytest.mark.skipif(not (shutil.which("netconvert") and shutil.which("sumo")),
                                reason="netconvert and sumo not installed (Debian's sumo package)")


@pytest.fixture(scope="module")
def sample():
    return data_path("geotrax-U") / "results-full/U_video_cut.csv"


def test_the_scenario_of_the_geotrax_sample_matches_the_program_and_runs(sample, tmp_path):
    got = geotrack.sumo_scenario(sample, tmp_path / "py", min_vehicles=2)
    assert got["lanes"] >= 12 and got["vehicles"] > 90
    assert got["run"]["teleports"] == 0 and got["run"]["collisions"] == 0
    assert got["run"]["inserted"] == got["vehicles"]
    assert got["fcd_simulated_share_on_lanes"] > 0.8
    run_cli("sumo", sample, "--min-vehicles", "2", "-o", tmp_path / "cli")
    for name in ("site.nod.xml", "site.edg.xml", "site.con.xml", "site.rou.xml", "site.sumocfg",
                 "site.observed.fcd.xml", "site.summary.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert json.loads((tmp_path / "py/site.summary.json").read_text())["vehicles"] == got["vehicles"]
    assert got["files"]["net"].endswith("site.net.xml")
    # the enum or its name; without the run, no comparison
    again = geotrack.sumo_scenario(sample, tmp_path / "again", min_vehicles=2, signals=geotrack.SumoSignals.none,
                                   run=False)
    assert not again["signalised"] and "run" not in again


def test_bad_input_is_a_clear_error(sample, tmp_path):
    with pytest.raises(geotrack.Error, match="no lane found"):
        geotrack.sumo_scenario(sample, tmp_path / "x", min_vehicles=400)
    with pytest.raises(ValueError, match="auto, fixed, none"):
        geotrack.sumo_scenario(sample, tmp_path / "x", signals="actuated")
    with pytest.raises(geotrack.Error, match="yellow_s"):
        geotrack.sumo_scenario(sample, tmp_path / "x", yellow_s=-1)
    with pytest.raises(geotrack.Error, match="cannot start"):
        geotrack.sumo_scenario(sample, tmp_path / "x", min_vehicles=2, netconvert="no-such-netconvert")
    # a tool that fails: its exit status and log named, nothing half-written left behind
    with pytest.raises(geotrack.Error, match=r"site\.log.*false failed \(exit status 1\)"):
        geotrack.sumo_scenario(sample, tmp_path / "y", min_vehicles=2, netconvert="false")
    assert not (tmp_path / "y/site.net.xml").exists()
    with pytest.raises(geotrack.Error, match=r"false failed \(exit status 1\)"):
        geotrack.sumo_scenario(sample, tmp_path / "z", min_vehicles=2, sumo="false")
    assert (tmp_path / "z/site.net.xml").exists() and not (tmp_path / "z/site.stats.xml").exists()
