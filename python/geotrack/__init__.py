# SPDX-License-Identifier: MIT
"""geotrack: georeferenced vehicle trajectories from high-altitude drone video.

The method of Fonod et al., "Advanced computer vision for extracting georeferenced vehicle
trajectories from drone imagery" (TR-C 2025), at the speed of geotrack's C++ engine and number
for number the results of the ``geotrack`` program: detection (your detector, as a Python
callable) -> tracking (BoT-SORT, ByteTrack, OC-SORT, Deep OC-SORT, FastTracker, TrackTrack) -> stabilisation (registration to a reference
frame) -> georeferencing -> traffic metadata -> the dataset CSV. See docs/python.md.

    >>> import geotrack
    >>> tracks = geotrack.extract("flight.mp4", detector=my_detector)   # a TrackTable
    >>> df = geotrack.georeference(tracks, geo_transf="flight_geo_transf.txt",
    ...                            ortho_params="ortho.txt", flight_log="flight.csv")
    >>> geotrack.write_dataset_csv(df, "flight.csv")

Images are numpy uint8 arrays (H, W) or (H, W, 3) BGR, viewed without a copy; results are numpy
arrays that own their memory, dicts, or pandas DataFrames (numpy dicts without pandas). Every
call that computes releases the GIL; a Python callback (detector, progress) reacquires it.
Ctrl-C stops a long call between frames and leaves no partial file. Bad input raises
geotrack.Error (a ValueError) with the program's message (file, line, field, value).
"""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _geotrack
from ._geotrack import (BotSort, BotSortOptions, BoxFormat, ByteTrack, DetectionEvalConfig, DetectionSetFormat,
                        DetectorKind, Error, EstimatorKind, FastTrackerOptions, FilterKind, GmcMethod, MatcherImpl,
                        MatcherKind, ModelKind, OcSortOptions, OrbImpl, PrTail, Registrar, RegistrationConfig,
                        SharedTrackerOptions, Tracker, TrackerConfig, TrackerKind, TrackTable, TrackTrackOptions,
                        extract, read_image, register, track, write_image)
from ._geotrack import CampaignPolicies, FrameSize, SweepConfig, SynthConfig, TrialImage
from ._geotrack import (Boundary, GcpModel, GcpOptions, GeoreferenceConfig, GeoTier, OrthoFormat, SpeedSmoother,
                        TelemetryTolerances, UncertaintyOptions)
from ._geotrack import batch
from ._geotrack import LaneOptions, SumoSignals
from ._geotrack import GateCoordinates, IntersectionControl, MovementRule
from . import metrics

__version__: str = _geotrack.__version__

__all__ = [
    "BotSort", "BotSortOptions", "BoxFormat", "ByteTrack", "DetectionEvalConfig", "DetectionSetFormat", "DetectorKind",
    "Error", "EstimatorKind", "FastTrackerOptions", "FilterKind", "GmcMethod", "MatcherImpl", "MatcherKind", "ModelKind",
    "OcSortOptions", "OrbImpl", "PrTail", "Registrar", "RegistrationConfig", "SharedTrackerOptions", "Tracker",
    "TrackerConfig", "TrackerKind", "TrackTable", "TrackTrackOptions", "extract", "georeference", "metrics",
    "read_dataset_csv", "read_image", "register", "sweep", "synth", "track", "write_dataset_csv", "write_image",
    "CampaignPolicies", "FrameSize", "SweepConfig", "SynthConfig", "TrialImage", "compare_sweeps", "plot_sweep",
    "Boundary", "GcpModel", "GcpOptions", "GeoreferenceConfig", "GeoTier", "OrthoFormat", "SpeedSmoother",
    "TelemetryTolerances", "UncertaintyOptions", "batch", "LaneOptions", "layout_from_dataset", "SumoSignals", "sumo_scenario",
    "GateCoordinates", "IntersectionControl", "MovementRule", "measures",
]

PathLike = Union[str, "os.PathLike[str]"]

# ---- TrackTable: pandas -----------------------------------------------------------------------


def _to_pandas(self: TrackTable) -> "Any":
    """The track table as a pandas DataFrame (the columns of ``columns()``)."""
    try:
        import pandas as pd
    except ImportError as e:
        raise ImportError("TrackTable.to_pandas() needs pandas (Debian: python3-pandas); columns() gives numpy arrays") from e
    return pd.DataFrame(self.columns())


TrackTable.to_pandas = _to_pandas  # type: ignore  # a method added by the pure-Python layer

# ---- the dataset table -----------------------------------------------------------------------

#: The dataset CSV's columns in order (the optional ones only when present).
DATASET_COLUMNS = (
    "Vehicle_ID", "Timestamp", "Frame_Number", "Ortho_X", "Ortho_Y", "Local_X", "Local_Y", "Latitude", "Longitude",
    "Vehicle_Length", "Vehicle_Width", "Vehicle_Class", "Vehicle_Speed", "Vehicle_Acceleration", "Road_Section",
    "Lane_Number", "Visibility", "Is_Interpolated",
)


def _dataset_table(cols: "list[tuple[str, Any]]") -> "Any":
    """[(name, values)] from the compiled module -> a DataFrame (or a dict of numpy arrays)."""
    try:
        import pandas as pd
    except ImportError:
        pd = None
    data: Dict[str, Any] = {}
    for name, values in cols:
        if name in ("Timestamp", "Road_Section"):
            data[name] = np.array(values, dtype=object)
        elif name == "Lane_Number" and pd is not None:
            data[name] = pd.array([None if math.isnan(v) else int(v) for v in values.tolist()], dtype="Int64")
        else:
            data[name] = values
    return pd.DataFrame(data) if pd is not None else data


def georeference(tracks: Union[TrackTable, PathLike], *, geo_source: Union[None, GeoTier, str] = None,
                 vid_transf: Union[None, PathLike, Mapping[int, Any]] = None,
                 geo_transf: Union[None, PathLike, Any] = None, ortho_params: Optional[PathLike] = None,
                 flight_log: Optional[PathLike] = None, segmentation: Optional[PathLike] = None,
                 config: Union[None, PathLike, Mapping[str, Any]] = None, options: Optional[GeoreferenceConfig] = None,
                 crs: Optional[str] = None, min_traj_length: Optional[int] = None,
                 smoother: Union[None, SpeedSmoother, str] = None, boundary: Union[None, Boundary, str] = None,
                 interpolate: Optional[bool] = None, zero_standing: Optional[bool] = None,
                 recompute: Optional[bool] = None,
                 naive_dimensions: Optional[bool] = None, inclusive_min_traj: Optional[bool] = None,
                 frame_width_px: Optional[int] = None, frame_height_px: Optional[int] = None,
                 fps: Optional[float] = None, ortho_format: Union[None, OrthoFormat, str] = None,
                 ortho_center: Optional[PathLike] = None, ortho_width_px: Optional[float] = None,
                 pixel_is_area: Optional[bool] = None, ortho_sigma_px: Optional[float] = None,
                 ortho_abs_sigma_m: Optional[float] = None, camera: Optional[str] = None,
                 sensor_w_mm: Optional[float] = None, sensor_h_mm: Optional[float] = None,
                 focal_mm: Optional[float] = None, focal_35mm: Optional[float] = None,
                 focal_is_real: Optional[bool] = None, video_fraction: Optional[float] = None,
                 altitude_m: Optional[float] = None, ground_height_m: Optional[float] = None,
                 yaw_deg: Optional[float] = None, pitch_deg: Optional[float] = None,
                 roll_deg: Optional[float] = None, telemetry_frame: Optional[int] = None,
                 telemetry_sigma: Optional[TelemetryTolerances] = None, gcp: Optional[PathLike] = None,
                 gcp_options: Optional[GcpOptions] = None, scale_m_per_px: Optional[float] = None,
                 scale_sigma_rel: Optional[float] = None, uncertainty: Optional[bool] = None,
                 reg_sigma_file: Optional[PathLike] = None, reg_sigma_px: Optional[float] = None,
                 uncertainty_options: Optional[UncertaintyOptions] = None,
                 frame_size: Union[None, str, Tuple[int, int], FrameSize] = None,
                 ortho_width: Optional[float] = None, ortho_abs_sigma: Optional[float] = None,
                 sensor_mm: Union[None, str, Tuple[float, float]] = None, altitude: Optional[float] = None,
                 ground_height: Optional[float] = None, yaw: Optional[float] = None, pitch: Optional[float] = None,
                 roll: Optional[float] = None, altitude_sigma: Optional[float] = None,
                 focal_sigma: Optional[float] = None, yaw_sigma: Optional[float] = None,
                 tilt_sigma: Optional[float] = None, position_sigma: Optional[float] = None,
                 gcp_model: Union[None, GcpModel, str] = None, gcp_sigma_px: Optional[float] = None,
                 gcp_sigma_m: Optional[float] = None, scale: Optional[float] = None,
                 scale_sigma: Optional[float] = None, reg_sigma: Optional[PathLike] = None,
                 detector_sigma: Optional[float] = None, detector_correlation: Optional[float] = None,
                 error_draws: Optional[int] = None, error_draw_seed: Optional[int] = None) -> "Any":
    """The dataset table of a track table, as ``geotrack georeference`` computes it.

    The post-processing chain of the paper (§3.5-3.6) through one of four tiers
    (docs/georeferencing.md), chosen by ``geo_source``:

    - ``"ortho"``: stabilised box centre -> orthophoto (``geo_transf``, H_ref->ortho: a file or a
      (3, 3) array) -> WGS84 by the orthophoto affine (``ortho_params``: a text file, a centre
      file with ortho_format='center', or a GeoTIFF) -> the local CRS (EPSG:5186 by default);
    - ``"telemetry"``: the flight log's camera (``flight_log``, a CSV or a DJI .srt; altitude=,
      focal_35mm=, camera=, yaw=, ... override it) over a flat ground;
    - ``"gcp"``: ground control points or known distances (gcp= a CSV file);
    - ``"scale"``: metres per pixel (scale=);
    - ``"auto"`` (default): ortho when geo_transf and ortho_params are given, else gcp, else
      telemetry with a flight log, else scale.

    Then vehicle dimensions in metres, Gaussian-smoothed speed (km/h) and acceleration (m/s^2),
    visibility, the min_traj_length filter; Timestamp from the ``flight_log``,
    Road_Section/Lane_Number from the ``segmentation`` (ortho tier).

    tracks: a TrackTable (from ``extract``: without ``options``, its video's frame size and rate
    are then the defaults of frame_size and fps) or a track file. vid_transf: the _vid_transf.txt
    (or {frame: H}), checked against the track frames (a UserWarning names a frame without a
    homography). config: a YAML path or a mapping with the reference's keys.

    The other keywords are the fields of ``GeoreferenceConfig`` (fps=29.97, crs="epsg:5186",
    smoother="savgol", min_traj_length=15, altitude_m=140, scale_m_per_px=0.056,
    uncertainty=True, ...) or the program's option names for them (frame_size=(3840, 2160) or
    "3840x2160", altitude=140, yaw=-52, sensor_mm="17.3x13", scale=0.056, gcp_model="affine",
    ...); see ``georeference_options``. None means "not given"; they apply on top of ``options``
    (a GeoreferenceConfig; None: the defaults). Enum fields take the enum or its name. A value of
    the wrong type is a TypeError, a bad value a ValueError, each naming the keyword.

    Returns a pandas DataFrame with the dataset CSV's columns (Vehicle_ID int64, Timestamp str,
    Frame_Number int64, Ortho_X/Y px, Local_X/Y m, Latitude/Longitude deg, Vehicle_Length/Width m,
    Vehicle_Class int64, Vehicle_Speed km/h, Vehicle_Acceleration m/s^2, Road_Section str,
    Lane_Number Int64, Visibility 0/1, Is_Interpolated 0/1, and with uncertainty=True the sigma
    columns), unrounded (``write_dataset_csv`` rounds like the program); the tier's provenance
    (the ``.georef.json`` keys: geo_source, chosen_because, ...) is in ``df.attrs["georeference"]``.
    With ``error_draws=N``, ``df.attrs["error_draws"]`` holds N realisations of the errors,
    {"Local_X", "Local_Y", "Vehicle_Speed"}: arrays of shape (N, rows), the table's values plus a
    draw (the georeferencing one draw per clip, the registration per frame, the detector per
    vehicle): compute a derived quantity (a travel time, a gap, a TTC) on each draw for its spread
    (docs/uncertainty.md). A dict of numpy arrays without pandas. The GIL is released.
    """
    fields = {k: v for k, v in locals().items() if k in _GEOREFERENCE_KEYWORDS and v is not None}
    if isinstance(tracks, TrackTable) and tracks.video is not None and options is None:
        video = tracks.video
        if not {"frame_size", "frame_width_px", "frame_height_px"} & fields.keys() and video["width"] > 0:
            fields["frame_size"] = (video["width"], video["height"])
        if "fps" not in fields and video["fps"] > 0:
            fields["fps"] = video["fps"]
    cfg = _geotrack._georeference_config(options, fields)
    cols, provenance, draws = _geotrack._georeference(tracks, vid_transf=vid_transf, geo_transf=geo_transf,
                                               ortho_params=ortho_params, flight_log=flight_log,
                                               segmentation=segmentation, config=config, options=cfg)
    table = _dataset_table(cols)
    if hasattr(table, "attrs"):
        table.attrs["georeference"] = provenance
        if draws is not None:
            table.attrs["error_draws"] = draws
    return table


#: The keywords of ``georeference`` that fill its GeoreferenceConfig (the fields and the program's names).
_GEOREFERENCE_KEYWORDS = frozenset(dict(_geotrack._options_georeference()))


def read_dataset_csv(path: PathLike) -> "Any":
    """Reads a dataset CSV (geotrack's or geo-trax's) into the table ``georeference`` returns."""
    return _dataset_table(_geotrack._dataset_columns(path))


def write_dataset_csv(table: "Any", path: PathLike) -> None:
    """Writes the dataset CSV of a table from ``georeference`` (a DataFrame or a dict of arrays):
    the same bytes as ``geotrack georeference`` (values rounded half to even to 1, 2, 7, 2, 1, 2
    decimals, printed like Python's repr; NaN as an empty field), atomically."""
    names = list(table.columns) if hasattr(table, "columns") and not isinstance(table, dict) else list(table.keys())
    cols: Dict[str, Any] = {}
    for name in names:
        values = table[name]
        if name in ("Timestamp", "Road_Section"):
            cols[name] = ["" if v is None or _is_na(v) else str(v) for v in list(values)]
        elif name == "Lane_Number":
            cols[name] = np.array([math.nan if v is None or _is_na(v) else float(v) for v in list(values)])
        elif hasattr(values, "to_numpy"):
            cols[name] = values.to_numpy()
        else:
            cols[name] = np.asarray(values)
    _geotrack._write_dataset_csv(cols, path)


def _is_na(v: Any) -> bool:
    """A missing value: NaN, pandas' NA or NaT (without pandas: a float NaN)."""
    if isinstance(v, float):
        return v != v
    try:
        import pandas as pd
    except ImportError:
        return False
    return bool(pd.isna(v)) if np.ndim(v) == 0 else False

# ---- whole commands --------------------------------------------------------------------------


def synth(scene: PathLike, out: PathLike, *, overwrite: bool = False, progress: Union[bool, Callable[[int, int], None]] = True,
          config: Optional[SynthConfig] = None, boxes: Optional[PathLike] = None, layout: Optional[str] = None,
          camera: Optional[str] = None, seconds: Optional[float] = None, fps: Optional[float] = None,
          size: Union[None, str, Tuple[int, int], FrameSize] = None, seed: Optional[int] = None,
          vehicles: Optional[int] = None, parked: Optional[int] = None, warmup: Optional[float] = None,
          gsd: Optional[float] = None, speed: Optional[float] = None, green: Optional[float] = None,
          lane_changes: Optional[float] = None,
          jitter_translation: Optional[float] = None, jitter_rotation: Optional[float] = None,
          jitter_scale: Optional[float] = None, jitter_perspective: Optional[float] = None,
          jitter_time: Optional[float] = None, view_zoom: Optional[float] = None,
          det_centre_sd: Optional[float] = None, det_size_sd: Optional[float] = None,
          det_correlation: Optional[float] = None, det_miss: Optional[float] = None, det_fp: Optional[float] = None,
          det_confusion: Optional[float] = None, photo_gain: Optional[float] = None,
          photo_offset: Optional[float] = None, codec: Optional[str] = None, no_video: Optional[bool] = None,
          no_detections: Optional[bool] = None) -> Dict[str, Any]:
    """A synthetic drone flight with exact ground truth, as ``geotrack synth`` makes it
    (docs/synthetic.md): video.mp4, detections/, truth/, geo_transf.txt, ortho_affine.txt,
    orthophoto.png, segmentation.csv and synth.json in the folder ``out``. The options are the
    fields of ``SynthConfig`` (the command's option names: seconds=60, size="3840x2160", seed=1,
    fps=29.97, ...; see ``synth_options``), given as keywords (None: the default) or as
    ``config``, which the keywords override. The flight is written into a temporary folder
    beside ``out`` and moved there when complete, so an interrupted call (Ctrl-C) leaves no
    partial flight; an existing ``out`` is replaced only with overwrite=True. Returns synth.json
    as a dict."""
    fields = {k: v for k, v in locals().items() if k in _SYNTH_FIELDS and v is not None}
    if "boxes" in fields:
        fields["boxes"] = os.fspath(fields["boxes"])
    out = Path(out)
    if out.exists() and not overwrite:
        raise FileExistsError(f"synth(): {out} exists (pass overwrite=True to replace it)")
    tmp = out.with_name(f"{out.name}.partial-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        summary = _geotrack._synth(os.fspath(scene), os.fspath(tmp), config=config, progress=progress, **fields)
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return summary


_SYNTH_FIELDS = frozenset(SynthConfig().to_dict())


def _number(text: str) -> Any:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def sweep(spec: PathLike, scenes: PathLike, out: PathLike, threads: int = 0, *,
          progress: Union[bool, Callable[[int, int], None]] = True, config: Optional[SweepConfig] = None,
          trials: Optional[int] = None, seed: Optional[int] = None, hea_eps: Optional[Sequence[float]] = None,
          batch: Optional[int] = None, runs: Optional[str] = None, opencv_threads: Optional[int] = None,
          policies: Union[None, str, CampaignPolicies] = None, trial_images: Union[None, str, TrialImage] = None,
          no_plot: Optional[bool] = None) -> Dict[str, Any]:
    """The registration campaign (paper §3.4.3), as ``geotrack sweep SPEC --scenes SCENES --out
    OUT`` runs it: resumable (combinations finished in ``out`` are skipped), one result file per
    combination, summary.csv and sweep.png. threads: worker threads over trials (0 = one per
    hardware thread; results do not depend on it). The options are the fields of ``SweepConfig``
    (the command's option names: trials=0, seed=..., hea_eps=[1, 2], runs="1-10", no_plot=True,
    policies="opencv"; see ``sweep_options``), given as keywords (None: the default) or as
    ``config``, which the keywords override. Ctrl-C stops the sweep (finished combinations stay).
    Returns {"out", "threads", "summary": the rows of summary.csv as dicts, "computed",
    "skipped", "registrations", "dropped", "wall_s", "plotted"}."""
    if threads < 0:
        raise ValueError(f"threads: expected >= 0 (0 = one per hardware thread), got {threads}")
    n = threads if threads > 0 else (os.cpu_count() or 1)
    fields = {k: v for k, v in locals().items() if k in _SWEEP_FIELDS and v is not None}
    fields["threads"] = n
    got = _geotrack._sweep(os.fspath(spec), os.fspath(scenes), os.fspath(out), config=config, progress=progress,
                           **fields)
    with open(Path(out) / "summary.csv", newline="") as f:
        rows = [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(f)]
    result: Dict[str, Any] = {"out": os.fspath(out), "threads": n, "summary": rows}
    result.update({k: got[k] for k in ("computed", "skipped", "registrations", "dropped", "wall_s", "plotted")})
    return result


_SWEEP_FIELDS = frozenset(SweepConfig().to_dict())


def plot_sweep(results: PathLike, png: PathLike, hea_eps: float = 1.0) -> None:
    """The figure of a sweep's result set (a folder or a result file), as ``geotrack sweep --plot
    RESULTS PNG`` draws it with gnuplot: HEA at ``hea_eps`` px and MIoU (top), registration time
    (bottom) against the varied parameter."""
    _geotrack._plot_sweep(os.fspath(results), os.fspath(png), hea_eps)


def compare_sweeps(ours: PathLike, reference: PathLike, hea_eps: Sequence[float] = (1.0, 2.0)) -> str:
    """The table ``geotrack sweep --compare OURS REFERENCE`` prints: per combination, HEA, MIoU
    and time next to the reference's combination with the same parameters."""
    return _geotrack._compare_sweeps(os.fspath(ours), os.fspath(reference), list(hea_eps))

# ---- option tables ---------------------------------------------------------------------------


def _options(kind: str) -> Dict[str, str]:
    return dict(getattr(_geotrack, f"_options_{kind}")())


def _fields(cls: type, skip: "tuple[str, ...]" = ()) -> Dict[str, str]:
    """{field: docstring} of a bound configuration class, in declaration order."""
    return {name: getattr(cls, name).__doc__ or "" for name in cls().to_dict() if name not in skip}


def register_options() -> Dict[str, str]:
    """The keyword arguments of ``register`` and ``Registrar`` (the fields of ``RegistrationConfig``
    and box_format) with their help."""
    out = _fields(RegistrationConfig)
    out["box_format"] = BoxFormat.__doc__ or ""
    return out


def tracker_options() -> Dict[str, str]:
    """The keyword arguments of ``track``, ``Tracker``, ``BotSort`` and ``ByteTrack`` with their help:
    the options shared by the trackers (``SharedTrackerOptions``), then the fields of
    ``TrackerConfig``."""
    return {**_fields(SharedTrackerOptions), **_fields(TrackerConfig, skip=("tracker",))}


def extract_options() -> Dict[str, str]:
    """The keyword options of ``extract`` (the program's overrides) with their help."""
    return _options("extract")


def detection_options() -> Dict[str, str]:
    """The keyword arguments of ``metrics.detection`` (the fields of ``DetectionEvalConfig``) with their help."""
    return _fields(DetectionEvalConfig)


def georeference_options() -> Dict[str, str]:
    """The keyword options of ``georeference`` with their help: the fields of ``GeoreferenceConfig``,
    then the program's option names that set them (frame_size, altitude, scale, ...)."""
    return _options("georeference")


def layout_from_dataset(dataset: PathLike, *, layout: Optional[PathLike] = None,
                        segmentation: Optional[PathLike] = None, geojson: Optional[PathLike] = None,
                        fps: float = 30000.0 / 1001.0, config: Optional[LaneOptions] = None,
                        **options: Any) -> Dict[str, Any]:
    """The lanes, sections, stop lines and turning movements of a site derived from a dataset's
    trajectories alone, as ``geotrack layout --from-dataset`` derives them (docs/layouts.md).

    Writes what is asked for, atomically: ``layout`` (a layout file for ``synth``), ``segmentation``
    (the road segmentation CSV that ``georeference(segmentation=...)`` reads), ``geojson`` (WGS84,
    for QGIS). The derivation's options are the fields of ``LaneOptions`` (min_vehicles=10,
    min_length_m=15, gsd_m_per_px=0, right_hand_traffic=True, ...; see ``lane_options``), as keywords
    or as ``config``, which the keywords override. fps: the dataset's frame rate, for the flows.
    Returns {"gsd_m_per_px", "vehicles", "vehicles_on_lanes", "lanes", "movements", "rejected",
    "intersection_px"}: ``lanes`` and ``movements`` as pandas DataFrames when pandas is installed
    (else lists of dicts), with each lane's section, lane number, inbound, width_m, length_m,
    vehicles, stop_line_m (arc length of the stop line, NaN = none) and centre_px (orthophoto px),
    each movement's from, to, turn, vehicles, share and path_px. Raises geotrack.Error for a dataset
    from several sites or without any lane (too few vehicles: lower min_vehicles)."""
    got = _geotrack._layout_from_dataset(os.fspath(dataset), None if layout is None else os.fspath(layout),
                                         None if segmentation is None else os.fspath(segmentation),
                                         None if geojson is None else os.fspath(geojson), fps, config, **options)
    try:
        import pandas as pd
    except ImportError:
        return got
    for key in ("lanes", "movements", "rejected"):
        got[key] = pd.DataFrame(got[key])
    return got


def sumo_scenario(dataset: PathLike, out: PathLike, *, stem: str = "site", fps: float = 30000.0 / 1001.0,
                  signals: Union[SumoSignals, str] = "auto", yellow_s: float = 3.0, all_red_s: float = 2.0,
                  phase_group_s: float = 3.0, speed_quantile: float = 0.95, tau_s: float = 0.0,
                  calibrate_headway: bool = True, min_gap_m: float = 2.0, drain_s: float = 120.0,
                  right_hand_traffic: bool = True, run: bool = True, netconvert: str = "netconvert",
                  sumo: str = "sumo", config: Optional[LaneOptions] = None, **options: Any) -> Dict[str, Any]:
    """A SUMO scenario of a site from its dataset, as ``geotrack sumo`` builds it (docs/layouts.md,
    "A SUMO scenario"): the lanes derived from the trajectories as a network compiled by SUMO's
    netconvert, a fixed-time programme fitted to the measured green starts (``signals``: "auto",
    "fixed" or "none"), one vehicle per observed vehicle, the observed FCD on the network's lanes;
    with ``run`` sumo runs it and the run is compared with the observation.

    Writes into ``out``: <stem>.nod/edg/con/tll.xml, .net.xml, .rou.xml, .add.xml, .sumocfg,
    .observed.fcd.xml, .summary.json (and SUMO's outputs with ``run``). yellow_s, all_red_s: the
    intergreen; phase_group_s: approaches starting within it share a phase; speed_quantile: a
    section's speed limit is this quantile of its speeds; tau_s: the drivers' time headway (0 = from
    the measured saturation headways when ``calibrate_headway``, else SUMO's 1 s); min_gap_m: the
    standstill gap; drain_s: simulated time after the recording. The lane derivation's options are
    the fields of ``LaneOptions`` (keywords or ``config``). Returns the summary (the JSON's content:
    lanes, edges, signals with the cycle and each approach's start, vehicles, the FCD's share on
    lanes and, with ``run``, the run's teleports, collisions, green starts and counts per movement)
    with "files" (the paths). Raises geotrack.Error for a dataset without lanes or a failed
    netconvert or sumo (the message quotes its log)."""
    import json
    text, files = _geotrack._sumo_scenario(
        os.fspath(dataset), os.fspath(out), stem, fps, signals, yellow_s, all_red_s, phase_group_s, speed_quantile,
        tau_s, calibrate_headway, min_gap_m, drain_s, right_hand_traffic, run, netconvert, sumo, config, **options)
    got = json.loads(text)
    got["files"] = files
    return got


def measures(dataset: PathLike, *, gates: Optional[PathLike] = None, out: Optional[PathLike] = None,
             gate_coordinates: Union[GateCoordinates, str] = "auto", fps: float = 30000.0 / 1001.0,
             interval_min: float = 15.0, pcu: Sequence[float] = (1.0, 2.0, 2.0, 1.0), debounce_s: float = 1.0,
             join: bool = True, join_gap_s: float = 2.0, join_distance_m: float = 4.0, straight_deg: float = 45.0,
             movement_rule: Union[MovementRule, str] = "gates", stop_kmh: float = 5.0, go_kmh: float = 10.0,
             signals: bool = True, queue_step_s: float = 1.0, spillback_m: Optional[float] = None,
             cycle_gap_s: float = 20.0, lane_split_m: float = 1.5,
             first_saturated: int = 5, reaction_s: float = 0.0,
             signal_timing: Optional[Mapping[str, Union[float, Tuple[float, float]]]] = None,
             saturation_flow_vph: Optional[float] = None, delay: bool = True,
             control: Union[IntersectionControl, str] = "signalized", upstream_m: float = 100.0,
             free_flow_percentile: float = 5.0, gap_zone: Optional[str] = None, major: Sequence[str] = (),
             minor: Sequence[str] = (), lags: bool = True, rejecters_only: bool = False,
             conflicts: bool = True, ttc_s: float = 1.5,
             pet_s: float = 1.5, min_closing_mps: float = 2.0, rear_end_deg: float = 30.0,
             crossing_deg: float = 85.0, severe_s: float = 0.5, moderate_s: float = 1.0, figures: bool = True,
             edie: bool = True, edie_interval_s: float = 60.0, min_vehicles: int = 10) -> Dict[str, Any]:
    """Gate crossings, journeys, turning-movement / OD counts, stops, queues, signal timings, control
    delay, Edie's flow, density and speed and the traffic conflicts of a dataset, as ``geotrack
    measures`` computes them (docs/measures.md), through the same library call.

    gates: a GeoJSON file of LineString count lines and Polygon zones (properties name, role,
    approach, inward); None = one cordon line per arm at the lanes derived from the trajectories
    (min_vehicles per lane). gate_coordinates: auto, wgs84, local or ortho. out: a folder for the
    CSV tables, gates.geojson and summary.json (written atomically), None = nothing written.
    interval_min: the count interval; pcu: car, bus, truck, motorcycle weights; debounce_s: a
    crossing undone within this time is dropped; join: join tracks broken by identity switches
    (join_gap_s, join_distance_m); straight_deg: turns up to this are through; movement_rule: gates
    (the lines' directions) or headings (each vehicle's own turn); stop_kmh / go_kmh: the stop
    detector's hysteresis; signals: the queues of every approach every queue_step_s (spillback_m: the
    distance from the entry line at which a queue spills back, None = the edge of the view) and the signal
    timings (greens: queue departures more than cycle_gap_s apart begin a new one; lanes split
    where entry crossings are more than lane_split_m apart; saturation headways from queue position
    first_saturated on; reaction_s taken from the first start of motion); signal_timing: the known
    effective green of approaches, {approach: green_s} or {approach: (green_s, cycle_s)}, for their
    capacity (saturation flow x green / cycle; the cycle measured from the green starts unless
    given) and v/c in the "capacity" table (saturation_flow_vph: the saturation flow of every lane,
    None = measured per lane); delay: the control delay
    of every complete journey from upstream_m before its entry line to its exit line against its
    movement's free-flow time (each 5-m piece's free_flow_percentile pace) and the HCM level of
    service for control (IntersectionControl or its name); gap_zone: gap acceptance at this gate
    of the gate file (a zone or a line) between the journeys entering at the gates named in major
    and minor: each minor driver's rejected and accepted gaps (lags too unless lags=False), the
    critical gap by maximum likelihood (every driver, or rejecters_only) and the follow-up time
    (the "gaps" table, summary "gap_acceptance"); conflicts: every pair of vehicles whose
    two-dimensional TTC (s) is at most ttc_s while their gap closes faster than min_closing_mps
    (m/s, on average until the predicted contact), and
    every crossing of two paths with a post-encroachment time of at most pet_s, typed by the angle
    between the headings (rear end below rear_end_deg, crossing above crossing_deg, else lane
    change) and graded high / medium / low at severe_s / moderate_s; figures: queues.png,
    discharge_headways.png, od_matrix.png, fundamental_diagram.png and conflicts.png in out
    (gnuplot); edie: Edie's measures per derived lane and section over edie_interval_s.
    Returns {"gates": list of dicts, "crossings", "journeys", "counts", "stops", "queues",
    "queue_summary", "greens", "discharges", "saturation", "capacity", "delays", "delay_summary", "conflicts", "gaps",
    "edie_lanes", "edie_sections": DataFrames when pandas is installed (else lists of dicts; the columns of the CSV
    files), "summary": dict, "written": the files}. Raises geotrack.Error for a bad gate file (naming the feature and field) or a dataset
    without lanes to place count lines on."""
    got = _geotrack._measures(os.fspath(dataset), None if gates is None else os.fspath(gates),
                              None if out is None else os.fspath(out), gate_coordinates, fps, interval_min, list(pcu),
                              debounce_s, join, join_gap_s, join_distance_m, straight_deg, movement_rule, stop_kmh,
                              go_kmh, signals, queue_step_s, spillback_m, cycle_gap_s, lane_split_m, first_saturated,
                              reaction_s, dict(signal_timing or {}), saturation_flow_vph, delay, control, upstream_m, free_flow_percentile, gap_zone, list(major),
                              list(minor), lags, rejecters_only, conflicts, ttc_s, pet_s,
                              min_closing_mps, rear_end_deg, crossing_deg, severe_s, moderate_s, figures, edie,
                              edie_interval_s, min_vehicles)
    try:
        import pandas as pd
    except ImportError:
        return got
    for key in ("crossings", "journeys", "counts", "stops", "queues", "queue_summary", "greens", "discharges",
                "saturation", "capacity", "delays", "delay_summary", "conflicts", "gaps", "edie_lanes", "edie_sections"):
        got[key] = pd.DataFrame(got[key])
    return got


def lane_options() -> Dict[str, str]:
    """The keyword options of ``layout_from_dataset`` (the fields of ``LaneOptions``) with their help."""
    return _fields(LaneOptions)


def synth_options() -> Dict[str, str]:
    """The keyword options of ``synth`` (the fields of ``SynthConfig``) with their help."""
    return _fields(SynthConfig)


def sweep_options() -> Dict[str, str]:
    """The keyword options of ``sweep`` (the fields of ``SweepConfig``) with their help."""
    return _fields(SweepConfig)
