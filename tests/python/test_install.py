# SPDX-License-Identifier: MIT
"""`cmake --install build --component python` installs a package that Debian's python3 imports
from the install prefix (and finds its compiled module there)."""
import os
import subprocess
import sys

import pytest

from conftest import BINARY_DIR


def test_install_component_python(tmp_path):
    if not (BINARY_DIR / "CMakeCache.txt").exists():
        pytest.skip(f"no build folder at {BINARY_DIR}")
    subprocess.run(["cmake", "--install", str(BINARY_DIR), "--component", "python", "--prefix", str(tmp_path)], check=True,
                   capture_output=True)
    site = tmp_path / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "dist-packages"
    assert (site / "geotrack" / "__init__.py").exists() and (site / "geotrack" / "_geotrack.pyi").exists()
    assert list((site / "geotrack").glob("_geotrack*.so"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    r = subprocess.run([sys.executable, "-c", "import geotrack, numpy as np; print(geotrack.__file__); "
                        "print(geotrack.metrics.hea(np.array([0.5, 2.0])))"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, check=True)
    assert r.stdout.splitlines()[0].startswith(str(site)) and r.stdout.splitlines()[1] == "0.5"
