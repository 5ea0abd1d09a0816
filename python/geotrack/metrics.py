# SPDX-License-Identifier: MIT
"""Metrics of geotrack's stages, with the program's definitions and key names.

- ``mot(gt, ts)``: CLEAR-MOT, Identity and HOTA scores (``geotrack mot-eval --json``),
- ``detection(pred, gt)``: precision, recall, mAP@50, mAP@50-95 per class and the box-centre
  error (``geotrack det-eval --json``; paper §3.2, Table 3),
- ``corner_error(H_est, H_true, width, height)``: the registration's mean corner error (px),
- ``hea(errors, threshold)``: homography estimation accuracy (paper eq. 6).
"""
from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

from . import _geotrack

__all__ = ["corner_error", "detection", "hea", "mot"]

PathLike = Union[str, "os.PathLike[str]"]


def mot(gt: Union[PathLike, Any], ts: Union[PathLike, Any], *, iou: float = 0.5) -> Dict[str, Any]:
    """MOT metrics of tracker output ``ts`` against ground truth ``gt``: MOTChallenge files or
    (M, 6+) arrays of rows frame (1-based), id, x, y, w, h (top-left, px)[, ...]. iou: the IoU
    threshold of the CLEAR-MOT and Identity matches (HOTA averages 0.05..0.95). Returns the dict
    of ``geotrack mot-eval --json`` (IDF1, IDP, IDR, Recall, Precision, GT, MT, PT, ML, FP, FN,
    IDSW, FM, MOTA, MOTP, HOTA, DetA, AssA, LocA, DetRe, DetPr, AssRe, AssPr, frames, gt_boxes,
    tracker_boxes). The GIL is released."""
    return _geotrack._mot(gt, ts, iou)


def detection(pred: Union[PathLike, Sequence[Any], Mapping[str, Any]], gt: Union[PathLike, Sequence[Any], Mapping[str, Any]],
              *, config: Optional[_geotrack.DetectionEvalConfig] = None,
              format: Union[None, _geotrack.DetectionSetFormat, str] = None,
              gt_format: Union[None, _geotrack.DetectionSetFormat, str] = None,
              pred_format: Union[None, _geotrack.DetectionSetFormat, str] = None, classes: Optional[Sequence[int]] = None,
              names: Union[None, str, Sequence[str]] = None, conf: Optional[float] = None,
              image_size: Union[None, str, Tuple[float, float]] = None, gsd_cm: Optional[float] = None,
              tail: Union[None, _geotrack.PrTail, str] = None, group_ties: Optional[bool] = None,
              coco_zero_based: Optional[bool] = None, gsd: Optional[float] = None) -> Dict[str, Any]:
    """Detection metrics of predictions against ground truth (paper §3.2, Table 3).

    pred, gt: both paths (a YOLO label folder, a Pascal VOC folder or a COCO JSON file, as
    ``geotrack det-eval GT PRED``), or both per-image arrays, as lists (paired by position) or
    dicts (paired by name): pred (N, 6) x1, y1, x2, y2, score, class and gt (N, 5) x1, y1, x2,
    y2, class in pixels. config: a ``DetectionEvalConfig`` (default: its defaults); the keyword
    arguments are its fields, set over it (conf=0.25, classes=[...], tail='ramp', group_ties=False,
    gsd_cm=0 (cm/px; gsd is accepted too), format, gt_format, pred_format, image_size ((W, H) or
    'WxH'), names (a list or 'a,b,c'), coco_zero_based; None leaves the field as it is). Returns the dict of ``geotrack det-eval --json``: all and classes (each
    precision, recall, ap50, ap50_95), center_error_px_mean, center_error_px_sd (None for NaN)."""
    given: Dict[str, Any] = dict(format=format, gt_format=gt_format, pred_format=pred_format, classes=classes, names=names, conf=conf,
                 image_size=image_size, gsd_cm=gsd_cm, tail=tail, group_ties=group_ties, coco_zero_based=coco_zero_based,
                 gsd=gsd)
    return _geotrack._detection(pred, gt, config=config, **{k: v for k, v in given.items() if v is not None})


def corner_error(H_est: Any, H_true: Any, width: float, height: float) -> float:
    """Mean corner error in pixels: the mean over the corners c of the width x height image of
    |c - H_est(H_true(c))|, where H_true is the homography applied to the image and H_est the
    registration's estimate of its inverse (ref_from_cur). +inf when a corner maps to infinity."""
    return _geotrack.corner_error(H_est, H_true, width, height)


def hea(errors: Any, threshold: float = 1.0) -> float:
    """Homography estimation accuracy (paper eq. 6): the fraction of mean corner errors (px)
    strictly below ``threshold`` (px). NaN for no errors."""
    return _geotrack.hea(errors, threshold)
