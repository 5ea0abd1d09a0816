# SPDX-License-Identifier: MIT
"""The typed configurations (geotrack.RegistrationConfig, TrackerConfig, DetectionEvalConfig and
their enums): keyword construction, checks that name the field, copies and equality, and the
functions taking either a configuration object or its fields as keyword arguments, with the same
results; the *_options() tables come from the classes' fields."""
import copy

import numpy as np
import pytest

import geotrack
from conftest import data_path


def test_registration_config_fields_and_enums():
    c = geotrack.RegistrationConfig(detector="sift", max_features=500, mask=False)
    assert c.detector == geotrack.DetectorKind.sift and str(c.detector) == "sift"
    assert c.max_features == 500 and c.mask is False and c.threshold_px == 2.0
    assert c.matcher == geotrack.MatcherKind.bf and c.detector_threshold is None
    d = c.copy()
    assert d == c and copy.deepcopy(c) == c
    d.ratio = 0.8
    assert d != c and c.ratio == 0.9
    assert list(c.to_dict())[:3] == ["detector", "matcher", "estimator"]
    assert "detector=<DetectorKind.sift: 1>" in repr(c)
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'detectr' \(fields: detector, matcher"):
        geotrack.RegistrationConfig(detectr="sift")
    with pytest.raises(TypeError, match=r"RegistrationConfig.max_features: expected int, got str"):
        geotrack.RegistrationConfig(max_features="many")
    with pytest.raises(ValueError, match=r"DetectorKind: expected one of orb, sift, rsift, brisk, kaze, akaze, got 'surf'"):
        geotrack.RegistrationConfig(detector="surf")
    c.set_fields(model="similarity", confidence=0.99)
    assert c.model == geotrack.ModelKind.similarity and c.confidence == 0.99


def test_register_takes_a_config_object_or_its_fields():
    img = geotrack.read_image(data_path("songdo-scenes/00003.jpg"))
    cur = np.ascontiguousarray(np.roll(img, (7, -5), axis=(0, 1)))
    H1, i1 = geotrack.register(img, cur, detector="sift", max_features=800, threshold_px=3.0)
    cfg = geotrack.RegistrationConfig(detector="sift", max_features=800, threshold_px=3.0)
    H2, i2 = geotrack.register(img, cur, config=cfg)
    H3, _ = geotrack.register(img, cur, config=geotrack.RegistrationConfig(detector="sift"), max_features=800,
                              threshold=3.0)  # the program's name, accepted
    assert H1.tobytes() == H2.tobytes() == H3.tobytes() and i1["inliers"] == i2["inliers"]
    reg = geotrack.Registrar(config=cfg, max_iters=100)
    assert reg.config.max_iterations == 100 and reg.config.detector == geotrack.DetectorKind.sift
    with pytest.raises(TypeError, match="give threshold_px or threshold, not both"):
        geotrack.register(img, cur, threshold=1.0, threshold_px=2.0)
    with pytest.raises(ValueError, match=r"BoxFormat: expected one of auto, yolo, pixel, got 'xml'"):
        geotrack.register(img, cur, box_format="xml")


def test_tracker_config_nested_options():
    t = geotrack.TrackerConfig(tracker="ocsort")
    assert t.tracker == geotrack.TrackerKind.ocsort and t.gmc_method == geotrack.GmcMethod.sparseOptFlow
    t.ocsort.max_age = 12  # nested options are edited in place
    assert t.ocsort.max_age == 12 and t.deepocsort.max_age == 30
    assert t.botsort == geotrack.BotSortOptions() and t.botsort.track_high_thresh == 0.5
    assert geotrack.TrackTrackOptions().track_low_thresh == 0.25 and geotrack.FastTrackerOptions().track_high_thresh == 0.25
    with pytest.raises(TypeError, match=r"TrackerConfig.botsort: expected BotSortOptions, got dict"):
        geotrack.TrackerConfig(botsort={"track_buffer": 5})
    trk = geotrack.Tracker(config=t)
    assert trk.update(np.zeros((0, 6)), 0).shape == (0, 8)


def test_option_tables_are_the_fields():
    reg = geotrack.register_options()
    assert list(reg)[:2] == ["detector", "matcher"] and "box_format" in reg and "threshold_px" in reg
    assert "default 2" in reg["threshold_px"]
    trk = geotrack.tracker_options()
    assert {"track_buffer", "match_thresh", "delta_t", "botsort", "ocsort", "gmc_method"} <= set(trk)
    assert "tracker" not in trk
    det = geotrack.detection_options()
    assert list(det) == list(geotrack.DetectionEvalConfig().to_dict()) and "[0, 1]" in det["conf"]
