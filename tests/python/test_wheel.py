# SPDX-License-Identifier: MIT
"""`pip install .` with no package index: the in-tree build backend (pyproject.toml,
python/build_backend/) builds a wheel with the project's CMake under pip's build isolation; the
wheel installs with --no-index into a fresh virtual environment (Debian's numpy through
--system-site-packages), imports from outside the source tree with its build folder deleted,
its stubs pass mypy's stubtest, and `pip uninstall` leaves site-packages as it was.

The wheel is built with the compile flags of the build folder this test belongs to (its
CMakeCache.txt: build type, flags, compiler; the project's warning flags), in a sibling folder
of it, so that the compiler cache already holds every object and the build is a configure and a
link. GEOTRACK_WHEEL_TEST_CONFIG=default builds with the backend's own defaults instead (the
configuration of `pip install .`, whose objects in build/wheel it then reuses). Label packaging."""
from __future__ import annotations

import base64
import csv
import hashlib
import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import BINARY_DIR, ROOT

VERSION = re.search(r'GEOTRACK_VERSION_STRING "([^"]+)"', (ROOT / "include/geotrack/version.hpp").read_text()).group(1)
# mypy's stubtest compares a pybind11 class's metaclass (pybind11_type) with the stub's (none a
# stub can name): a limitation of stubtest with pybind11 modules, not a wrong stub.
STUBTEST_TOLERATED = re.compile(r"^geotrack\._geotrack\.\w+ is inconsistent, metaclass differs$")


def clean_env() -> dict:
    """The environment without the build tree on the import path, and pip without the machine's
    configuration (no extra package folders: --no-index means nothing to fetch from)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME") and not k.startswith("PIP_")}
    env["PIP_CONFIG_FILE"] = os.devnull
    return env


def run(cmd, **kw) -> subprocess.CompletedProcess:
    kw.setdefault("env", clean_env())
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise AssertionError(f"{shlex.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout[-6000:]}\n{r.stderr[-6000:]}")
    return r


def cache_values(build_dir: Path) -> dict:
    values = {}
    for line in (build_dir / "CMakeCache.txt").read_text().splitlines():
        m = re.match(r"^([A-Za-z_0-9]+):[A-Z]+=(.*)$", line)
        if m:
            values[m.group(1)] = m.group(2)
    return values


def mirror_args() -> list:
    """Configure arguments that give the module the compile command of the test's own build."""
    if os.environ.get("GEOTRACK_WHEEL_TEST_CONFIG") == "default":
        return []
    c = cache_values(BINARY_DIR)
    bt = c.get("CMAKE_BUILD_TYPE") or "Release"
    args = [f"-DCMAKE_BUILD_TYPE={bt}", f"-DCMAKE_CXX_FLAGS={c.get('CMAKE_CXX_FLAGS', '')}",
            f"-DCMAKE_CXX_FLAGS_{bt.upper()}={c.get('CMAKE_CXX_FLAGS_' + bt.upper(), '')}"]
    if c.get("CMAKE_CXX_COMPILER"):
        args.append(f"-DCMAKE_CXX_COMPILER={c['CMAKE_CXX_COMPILER']}")
    if c.get("GEOTRACK_BUILD_TESTS") == "ON" or c.get("GEOTRACK_BUILD_EXAMPLES") == "ON":
        args.append("-DGEOTRACK_BUILD_EXAMPLES=ON")  # the project's warning flags (GeotrackDevFlags)
    return args


def site_packages(python: Path) -> Path:
    r = run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['platlib'])"])
    return Path(r.stdout.strip())


def snapshot(site: Path) -> dict:
    return {str(p.relative_to(site)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(site.rglob("*"))}


def record_hash(data: bytes) -> str:
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """A fresh virtual environment and a wheel built by pip from the source tree (build folder
    deleted afterwards)."""
    if subprocess.run([sys.executable, "-c", "import ensurepip, venv, pip"], capture_output=True).returncode != 0:
        pytest.skip("needs python3-venv and python3-pip (scripts/install-deps)")
    if not (BINARY_DIR / "CMakeCache.txt").exists():
        pytest.skip(f"no build folder at {BINARY_DIR}")
    base = tmp_path_factory.mktemp("wheel")
    venv = base / "venv"
    run([sys.executable, "-m", "venv", "--system-site-packages", venv])
    python = venv / "bin" / "python"
    site = site_packages(python)
    before = snapshot(site)
    # The compiler cache keys on paths relative to the tree: a folder as deep as the one whose
    # objects it should reuse (this build folder's, or build/wheel's with the defaults).
    if os.environ.get("GEOTRACK_WHEEL_TEST_CONFIG") == "default":
        build_dir = ROOT / "build" / "wheel-test"
    else:
        build_dir = BINARY_DIR.parent / f"{BINARY_DIR.name}-wheel-test"
    shutil.rmtree(build_dir, ignore_errors=True)
    wheels = base / "wheels"
    cmd = [python, "-m", "pip", "wheel", "--no-index", "--no-deps", "--disable-pip-version-check", "-w", wheels,
           "--config-settings", f"build-dir={build_dir}"]
    extra = mirror_args()
    if extra:
        cmd += ["--config-settings", "cmake-args=" + shlex.join(extra)]
    try:
        run(cmd + [ROOT], cwd=base)
    finally:
        shutil.rmtree(build_dir, ignore_errors=True)
    built = list(wheels.glob("geotrack-*.whl"))
    assert len(built) == 1, built
    elsewhere = base / "elsewhere"
    elsewhere.mkdir()
    return {"venv": venv, "python": python, "site": site, "before": before, "wheel": built[0], "build_dir": build_dir,
            "elsewhere": elsewhere}


def test_the_wheel_is_complete(env):
    wheel = env["wheel"]
    tag = run([env["python"], "-c", "import sys; sys.path.insert(0, sys.argv[1]); import geotrack_backend as b; "
               "print(b._wheel_tag())", ROOT / "python" / "build_backend"]).stdout.strip()
    assert wheel.name == f"geotrack-{VERSION}-{tag}.whl"
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        ext = run([env["python"], "-c", "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))"]).stdout.strip()
        src = ROOT / "python" / "geotrack"
        package = {f"geotrack/{p.name}" for p in src.iterdir() if p.suffix in (".py", ".pyi") or p.name == "py.typed"}
        di = f"geotrack-{VERSION}.dist-info"
        assert {"geotrack/__init__.py", "geotrack/_geotrack.pyi", "geotrack/py.typed"} <= package
        assert names == package | {f"geotrack/_geotrack{ext}", f"{di}/METADATA", f"{di}/WHEEL", f"{di}/RECORD",
                                   f"{di}/LICENSE", f"{di}/top_level.txt"}
        wheel_file = z.read(f"{di}/WHEEL").decode()
        assert "Root-Is-Purelib: false" in wheel_file and f"Tag: {tag}\n" in wheel_file
        meta = z.read(f"{di}/METADATA").decode()
        assert f"Name: geotrack\nVersion: {VERSION}\n" in meta and "Requires-Dist: numpy\n" in meta
        rows = list(csv.reader(io.StringIO(z.read(f"{di}/RECORD").decode())))
        assert {r[0] for r in rows} == names
        for name, digest, size in rows:
            if name != f"{di}/RECORD":
                data = z.read(name)
                assert digest == record_hash(data) and int(size) == len(data), name


def test_pip_installs_it_offline_and_it_imports_from_elsewhere(env):
    assert not env["build_dir"].exists()
    run([env["python"], "-m", "pip", "install", "--no-index", "--disable-pip-version-check", env["wheel"]])
    r = run([env["python"], "-c", "import geotrack, numpy as np, importlib.metadata as m; print(geotrack.__file__); "
             "print(geotrack._geotrack.__file__); print(geotrack.__version__, m.version('geotrack')); "
             "print(geotrack.metrics.hea(np.array([0.5, 2.0])))"], cwd=env["elsewhere"])
    init, module, versions, hea = r.stdout.splitlines()
    site = env["site"]
    assert Path(init) == site / "geotrack" / "__init__.py" and Path(module).parent == site / "geotrack"
    assert versions == f"{VERSION} {VERSION}" and hea == "0.5"
    # Nothing installed points back into a build tree or the source tree (a .pth, an egg-link, a
    # run path of the module, a path in a text file).
    new = set(snapshot(site)) - set(env["before"])
    assert not [n for n in new if n.endswith((".pth", ".egg-link"))], new
    dyn = subprocess.run(["readelf", "-d", module], capture_output=True, text=True)
    if dyn.returncode == 0:
        assert not re.search(r"\((RPATH|RUNPATH)\).*(" + re.escape(str(env["build_dir"])) + "|" + re.escape(str(BINARY_DIR)) + ")",
                             dyn.stdout), dyn.stdout
    for n in new:
        p = site / n
        if p.is_file() and p.suffix in ("", ".py", ".pyi", ".txt", ".json", ".typed"):
            text = p.read_text(errors="replace")
            assert str(env["build_dir"]) not in text and str(BINARY_DIR) not in text, n


def test_the_stubs_pass_stubtest(env):
    if subprocess.run([env["python"], "-c", "import mypy.stubtest"], capture_output=True, env=clean_env()).returncode != 0:
        pytest.skip("mypy not found (Debian: python3-mypy; scripts/install-deps)")
    ini = env["elsewhere"] / "mypy.ini"
    ini.write_text(f"[mypy]\ncache_dir = {env['elsewhere'] / '.mypy_cache'}\nignore_missing_imports = True\n")
    r = subprocess.run([env["python"], "-m", "mypy.stubtest", "--concise", "--mypy-config-file", ini, "geotrack._geotrack"],
                       cwd=env["elsewhere"], env=clean_env(), capture_output=True, text=True)
    errors = [line for line in r.stdout.splitlines() if line.strip() and not STUBTEST_TOLERATED.match(line)]
    assert r.returncode in (0, 1) and not errors and not r.stderr.strip(), f"stubtest:\n{r.stdout}\n{r.stderr}"


def test_pip_uninstall_leaves_site_packages_as_before(env):
    run([env["python"], "-m", "pip", "uninstall", "-y", "--disable-pip-version-check", "geotrack"], cwd=env["elsewhere"])
    assert snapshot(env["site"]) == env["before"]
    # (a geotrack installed for the system interpreter may still be found, not the venv's)
    r = run([env["python"], "-c", "import importlib.util as u; s = u.find_spec('geotrack'); print(s and s.origin)"],
            cwd=env["elsewhere"])
    assert not r.stdout.strip().startswith(str(env["venv"])), r.stdout
