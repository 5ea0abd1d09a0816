# SPDX-License-Identifier: MIT
"""geotrack.measures on the geo-trax sample: count lines at the lanes derived from its trajectories,
the tables byte-identical to `geotrack measures`', the DataFrames with the CSV files' columns,
the typed enumerations by name, and clear errors for a bad gate file."""
import json

import pandas as pd
import pytest

import geotrack
from conftest import data_path, run_cli


@pytest.fixture(scope="module")
def csv():
    return data_path("geotrax-U/results-full/U_video_cut.csv")


def test_measures_match_the_program(csv, tmp_path):
    got = geotrack.measures(csv, min_vehicles=2, interval_min=1, out=tmp_path / "py")
    run_cli("measures", csv, "--min-vehicles", "2", "--interval", "1", "-o", tmp_path / "cli")
    for name in ("crossings.csv", "journeys.csv", "counts.csv", "turning_movements.csv", "od_matrix.csv",
                 "stops.csv", "queues.csv", "queue_summary.csv", "greens.csv", "discharges.csv", "saturation.csv",
                 "capacity.csv", "delays.csv", "delay_summary.csv", "conflicts.csv", "conflicts.geojson",
                 "edie_lanes.csv", "edie_sections.csv", "gates.geojson", "summary.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    journeys = got["journeys"]
    assert isinstance(journeys, pd.DataFrame)
    assert list(journeys.columns) == (tmp_path / "py" / "journeys.csv").read_text().splitlines()[0].split(",")
    assert set(journeys.Status) <= {"complete", "entry_only", "exit_only", "no_gate"}
    assert (journeys.Status == "complete").sum() == got["summary"]["journeys"]["complete"]
    assert len(got["crossings"]) > 0 and {"Gate", "Frame", "Direction"} <= set(got["crossings"])
    assert {"Flow_veh_h", "Density_veh_km", "Speed_kmh"} <= set(got["edie_sections"])
    for key in ("queues", "queue_summary", "greens", "discharges", "saturation", "delays", "delay_summary",
                "conflicts"):
        header = (tmp_path / "py" / f"{key}.csv").read_text().splitlines()[0].split(",")
        assert isinstance(got[key], pd.DataFrame) and (got[key].empty or list(got[key].columns) == header), key
    assert len(got["queue_summary"]) == len(summary_approaches(got))
    assert (got["queues"].Vehicles >= 0).all() and len(got["queues"]) > 0
    assert len(got["gates"]) >= 3 and all(g["kind"] == "line" for g in got["gates"])
    summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert summary == got["summary"]


def test_capacity_with_a_known_timing(tmp_path):
    """A constructed approach: two lanes of queues released at greens 60 s apart, a 20-s effective
    green given; the cycle, the volume and v/c from the same library call as the program's."""
    rows = ["Vehicle_ID,Frame_Number,Ortho_X,Ortho_Y,Local_X,Local_Y,Latitude,Longitude,Vehicle_Length,"
            "Vehicle_Width,Vehicle_Class,Vehicle_Speed,Vehicle_Acceleration,Visibility"]
    vid = 0
    for green in (10, 70, 130, 190):
        for lane, x in enumerate((0.0, 3.5)):
            for pos in range(6):
                vid += 1
                y0 = -3 - 7 * pos  # standing before the line at y = 0, leaving at the green
                for f in range(max(0, (green - 8) * 10), (green + 20) * 10):
                    t = f / 10
                    go = max(0.0, t - green - 1.2 * pos)
                    y = y0 + go * go  # 2 m/s^2 from rest
                    if y > 30:
                        break
                    v = 2 * go * 3.6
                    rows.append(f"{vid},{f},{x * 10:.4f},{-y * 10:.4f},{x:.6f},{y:.6f},{37 + y * 1e-5:.9f},"
                                f"{127 + x * 1e-5:.9f},4.5,1.8,0,{v:.3f},0,1")
    csv = tmp_path / "queues.csv"
    csv.write_text("\n".join(rows) + "\n")
    gates = tmp_path / "gates.geojson"
    gates.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "S", "role": "entry", "inward": "left"},
         "geometry": {"type": "LineString", "coordinates": [[-2, 0], [6, 0]]}}]}))
    got = geotrack.measures(csv, gates=gates, gate_coordinates="local", fps=10, edie=False, conflicts=False,
                            delay=False, figures=False, signal_timing={"S": 20}, out=tmp_path / "py")
    run_cli("measures", csv, "--gates", gates, "--gate-coordinates", "local", "--fps", "10", "--no-edie",
            "--no-conflicts", "--no-delay", "--no-figures", "--signal-timing", "S=20", "-o", tmp_path / "cli")
    assert (tmp_path / "py" / "capacity.csv").read_bytes() == (tmp_path / "cli" / "capacity.csv").read_bytes()
    cap = got["capacity"]
    assert list(cap.columns) == (tmp_path / "py" / "capacity.csv").read_text().splitlines()[0].split(",")
    row = cap.iloc[0]
    assert row.Approach == "S" and row.Lanes == 2 and row.Entries == 48
    assert row.Cycle_s == pytest.approx(60, abs=0.05)
    assert row.Capacity_vph == pytest.approx(row.Saturation_Flow_vph * 20 / row.Cycle_s)
    assert row.V_C == pytest.approx(row.Volume_vph / row.Capacity_vph)
    given = geotrack.measures(csv, gates=gates, gate_coordinates="local", fps=10, edie=False, conflicts=False,
                              delay=False, figures=False, signal_timing={"S": (20, 90)}, saturation_flow_vph=1800)
    assert given["capacity"].iloc[0].Capacity_vph == pytest.approx(2 * 1800 * 20 / 90)
    with pytest.raises(geotrack.Error, match="no gate has this name"):
        geotrack.measures(csv, gates=gates, gate_coordinates="local", fps=10, edie=False, conflicts=False,
                          figures=False, signal_timing={"W": 20})


def summary_approaches(got):
    return got["summary"].get("approaches", [])


def test_enumerations_and_bad_input(csv, tmp_path):
    with pytest.raises(ValueError, match="IntersectionControl"):
        geotrack.measures(csv, min_vehicles=2, control="roundabout")
    with pytest.raises(ValueError, match="GateCoordinates"):
        geotrack.measures(csv, gates=tmp_path / "none.geojson", gate_coordinates="utm")
    bad = tmp_path / "bad.geojson"
    bad.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"role": "sideways"},
         "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}}]}))
    with pytest.raises(geotrack.Error, match="feature 1 properties.role"):
        geotrack.measures(csv, gates=bad, gate_coordinates=geotrack.GateCoordinates.local)
    with pytest.raises(geotrack.Error, match="no lane found"):
        geotrack.measures(csv, min_vehicles=400)


def test_conflicts_of_a_constructed_crossing(tmp_path):
    # vehicle 1 east at 10 m/s, at the origin at t = 5 s; vehicle 2 north at 10 m/s, there 1.35 s
    # later; both 4.5 m long: PET = 1.35 - 0.45 = 0.9 s (30 frames/s)
    rows = ["Vehicle_ID,Frame_Number,Ortho_X,Ortho_Y,Local_X,Local_Y,Latitude,Longitude,Vehicle_Length,"
            "Vehicle_Width,Vehicle_Class,Vehicle_Speed,Vehicle_Acceleration,Visibility"]
    for vid, start, (dx, dy) in ((1, 0, (1, 0)), (2, round(1.35 * 30), (0, 1))):
        for k in range(300):
            t = (start + k) / 30.0
            along = -50 + 10 * (t - (0 if vid == 1 else 1.35))
            x, y = along * dx, along * dy
            rows.append(f"{vid},{start + k},{x * 10:.4f},{-y * 10:.4f},{x:.6f},{y:.6f},{37 + y * 1e-5:.9f},"
                        f"{127 + x * 1e-5:.9f},4.5,1.8,0,36,0,1")
    csv = tmp_path / "crossing.csv"
    csv.write_text("\n".join(rows) + "\n")
    gates = tmp_path / "gates.geojson"
    gates.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "L"},
         "geometry": {"type": "LineString", "coordinates": [[-30, -5], [-30, 5]]}}]}))
    got = geotrack.measures(csv, gates=gates, gate_coordinates="local", fps=30, edie=False, signals=False,
                            delay=False, figures=False)
    conflicts = got["conflicts"]
    assert len(conflicts) == 1
    c = conflicts.iloc[0]
    assert (c.Type, c.Severity, c.Vehicle_A, c.Vehicle_B) == ("crossing", "medium", 1, 2)
    assert c.PET_s == pytest.approx(0.9, abs=1e-6)
    assert got["summary"]["conflicts"]["by_type"]["crossing"] == 1
    assert got["summary"]["conflicts"]["pet_s"] == 1.5
    assert geotrack.measures(csv, gates=gates, gate_coordinates="local", fps=30, edie=False, signals=False,
                             delay=False, figures=False, pet_s=0.8)["conflicts"].empty


def test_gap_acceptance_needs_its_gate(csv):
    got = geotrack.measures(csv, min_vehicles=2, figures=False)
    assert isinstance(got["gaps"], pd.DataFrame) and got["gaps"].empty
    with pytest.raises(geotrack.Error, match="gap acceptance needs a gate file"):
        geotrack.measures(csv, min_vehicles=2, gap_zone="Z", major=["E"], minor=["S"])
