# SPDX-License-Identifier: MIT
"""Bad inputs raise clear exceptions: TypeError/ValueError naming the argument and what was
expected, geotrack.Error (a ValueError) with the program's message for bad files and
configuration; nothing is written."""
import numpy as np
import pytest

import geotrack
from conftest import data_path


@pytest.fixture(scope="module")
def image():
    return geotrack.read_image(data_path("songdo-scenes/03936.jpg"))


def test_error_type():
    assert issubclass(geotrack.Error, ValueError)
    assert geotrack.Error.__module__ == "geotrack"


def test_images(image):
    with pytest.raises(TypeError, match=r"ref: expected a C-contiguous numpy uint8 array .* got dtype float32"):
        geotrack.register(image.astype(np.float32), image)
    with pytest.raises(TypeError, match=r"cur: expected .* got list"):
        geotrack.register(image, [[1, 2], [3, 4]])
    with pytest.raises(ValueError, match=r"ref: expected .* got shape \(2160, 3840, 4\)"):
        geotrack.register(np.zeros((2160, 3840, 4), np.uint8), image)
    with pytest.raises(ValueError, match=r"cur: .* got a non-contiguous view \(np.ascontiguousarray\(cur\) makes a contiguous copy\)"):
        geotrack.register(image, image[:, ::2])
    with pytest.raises(ValueError, match=r"ref: the image is empty"):
        geotrack.register(np.zeros((0, 5), np.uint8), image)
    with pytest.raises(ValueError, match=r"ref_boxes: expected an \(N, 4\) array x1, y1, x2, y2"):
        geotrack.register(image, image, ref_boxes=np.zeros((3, 5)))
    with pytest.raises(TypeError, match=r"ref_boxes: expected a numeric array"):
        geotrack.register(image, image, ref_boxes=np.array([["a"] * 4]))


def test_files(tmp_path):
    with pytest.raises(geotrack.Error, match="missing.jpg: image file not found"):
        geotrack.read_image(tmp_path / "missing.jpg")
    (tmp_path / "broken.jpg").write_bytes(b"not an image")
    with pytest.raises(geotrack.Error, match="broken.jpg: cannot decode the image"):
        geotrack.read_image(tmp_path / "broken.jpg")
    with pytest.raises(TypeError, match="path: expected a path"):
        geotrack.read_image(3)
    (tmp_path / "bad.yaml").write_text("stabilo:\n  max_featurs: 10\n")
    with pytest.raises(geotrack.Error, match=r"bad.yaml:2: field 'stabilo.max_featurs': unknown configuration key"):
        geotrack.Registrar(config=tmp_path / "bad.yaml")
    with pytest.raises(geotrack.Error, match=r"nope.yaml.*configuration file not found"):
        geotrack.Registrar(config=tmp_path / "nope.yaml")


def test_options_and_config():
    with pytest.raises(TypeError, match=r"Registrar\(\) got an unexpected keyword argument 'detectr' \(fields: .*detector"):
        geotrack.Registrar(detectr="sift")
    with pytest.raises(ValueError, match=r"DetectorKind: expected one of orb, sift, .* got 'surf'"):
        geotrack.Registrar(detector="surf")
    with pytest.raises(TypeError, match=r"RegistrationConfig.clahe: expected bool, got str"):
        geotrack.Registrar(clahe="yes")
    with pytest.raises(geotrack.Error, match=r"<config dict>: field 'matcher': unknown matcher"):
        geotrack.Registrar(config={"matcher": "knn"})
    with pytest.raises(TypeError, match=r"config: expected None, a RegistrationConfig, a path or a mapping"):
        geotrack.Registrar(config=3)
    reg = geotrack.Registrar(detector="sift", max_features=500, clahe=True)
    with pytest.raises(geotrack.Error, match="call set_reference"):
        reg.register(np.zeros((10, 10), np.uint8))
