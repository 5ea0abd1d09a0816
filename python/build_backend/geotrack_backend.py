# SPDX-License-Identifier: MIT
"""The PEP 517 build backend of the geotrack Python package (pyproject.toml), standard library
only: ``pip install .`` and ``pip wheel .`` need nothing from a package index.

build_wheel configures the project's own CMake (Ninja, Release, GEOTRACK_BUILD_PYTHON=ON, tests,
examples and benchmarks off), builds the one target geotrack_python and writes the wheel:
``geotrack/`` (the compiled module, the pure-Python files, ``_geotrack.pyi``, ``py.typed``) and
``geotrack-<version>.dist-info/`` (METADATA, WHEEL, LICENSE, RECORD). The build folder is kept
(``build/wheel`` by default) and the compiler cache of scripts/build-env.sh is used, so a second
build recompiles nothing. build_sdist writes the source archive (the files git tracks, or the tree
without its build folders outside git).

Settings (``pip install --config-settings KEY=VALUE``; ``-C KEY=VALUE`` from pip 23.1 on):

* ``build-dir``   the CMake build folder, relative to the source tree (default ``build/wheel``)
* ``jobs``        parallel compile jobs (default: ``GEOTRACK_JOBS``, else Ninja's own default)
* ``build-type``  CMAKE_BUILD_TYPE (default ``Release``)
* ``cmake-args``  more configure arguments, split like a shell line (``-DGEOTRACK_BUILD_EXAMPLES=ON``)
* ``ccache``      ``off`` builds without ccache (default: used when found)

The version is GEOTRACK_VERSION_STRING of include/geotrack/version.hpp; the rest of the metadata
is the [project] table of pyproject.toml.
"""
from __future__ import annotations

import base64
import csv
import hashlib
import io
import os
import re
import shlex
import shutil
import stat
import subprocess
import sys
import sysconfig
import tarfile
import tempfile
import time
import zipfile
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Tuple, Union

NAME = "geotrack"
PACKAGE_DIR = Path("python") / "geotrack"  #: the pure-Python files, relative to the source tree
MODULE_TARGET = "geotrack_python"  #: the CMake target of the compiled module geotrack._geotrack
DEFAULT_BUILD_DIR = Path("build") / "wheel"
ConfigSettings = Optional[Mapping[str, Union[str, List[str]]]]


# ---- the source tree ------------------------------------------------------------------------

def _root() -> Path:
    """The source tree: PEP 517 runs every hook from it."""
    root = Path.cwd().resolve()
    if not (root / "pyproject.toml").is_file() or not (root / "CMakeLists.txt").is_file():
        raise RuntimeError(f"geotrack_backend: {root} is not the geotrack source tree (no pyproject.toml/CMakeLists.txt)")
    return root


def _version(root: Path) -> str:
    text = (root / "include" / "geotrack" / "version.hpp").read_text(encoding="utf-8")
    m = re.search(r'GEOTRACK_VERSION_STRING "([0-9]+\.[0-9]+\.[0-9]+)"', text)
    if not m:
        raise RuntimeError("geotrack_backend: no GEOTRACK_VERSION_STRING in include/geotrack/version.hpp")
    return m.group(1)


def _pyproject(root: Path) -> dict:
    try:
        import tomllib  # Python >= 3.11
    except ImportError:  # pragma: no cover - older interpreters
        try:
            import tomli as tomllib  # type: ignore[no-redef]
        except ImportError as e:
            raise RuntimeError("geotrack_backend: reading pyproject.toml needs Python >= 3.11 (tomllib) or tomli") from e
    with open(root / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


# ---- metadata -------------------------------------------------------------------------------

_KNOWN_PROJECT_KEYS = {"name", "dynamic", "description", "readme", "license", "requires-python", "dependencies",
                       "optional-dependencies", "classifiers", "urls", "keywords"}


def _metadata(root: Path) -> str:
    """The core metadata (METADATA of the wheel, PKG-INFO of the sdist), version 2.1."""
    project = _pyproject(root).get("project", {})
    unknown = set(project) - _KNOWN_PROJECT_KEYS
    if unknown:  # a key this backend would silently drop
        raise RuntimeError(f"geotrack_backend: pyproject.toml [project] keys not supported: {sorted(unknown)}")
    if project.get("name") != NAME:
        raise RuntimeError(f"geotrack_backend: pyproject.toml names the project {project.get('name')!r}, not {NAME!r}")
    lines = [("Metadata-Version", "2.1"), ("Name", NAME), ("Version", _version(root))]
    if "description" in project:
        lines.append(("Summary", project["description"]))
    if "keywords" in project:
        lines.append(("Keywords", ",".join(project["keywords"])))
    lic = project.get("license")
    if isinstance(lic, dict) and "text" in lic:
        lines.append(("License", lic["text"]))
    elif isinstance(lic, dict) and "file" in lic:
        lines.append(("License", (root / lic["file"]).read_text(encoding="utf-8")))
    for c in project.get("classifiers", []):
        lines.append(("Classifier", c))
    for label, url in project.get("urls", {}).items():
        lines.append(("Project-URL", f"{label}, {url}"))
    if "requires-python" in project:
        lines.append(("Requires-Python", project["requires-python"]))
    for d in project.get("dependencies", []):
        lines.append(("Requires-Dist", d))
    for extra, deps in project.get("optional-dependencies", {}).items():
        lines.append(("Provides-Extra", extra))
        for d in deps:
            marker = f'extra == "{extra}"'
            lines.append(("Requires-Dist", f"{d}; {marker}" if ";" not in d else f"{d} and {marker}"))
    body = ""
    readme = project.get("readme")
    if isinstance(readme, str):
        readme = {"file": readme}
    if isinstance(readme, dict):
        if "file" in readme:
            path = root / readme["file"]
            body = path.read_text(encoding="utf-8")
            kind = readme.get("content-type") or {".md": "text/markdown", ".rst": "text/x-rst"}.get(path.suffix, "text/plain")
        else:
            body, kind = readme.get("text", ""), readme.get("content-type", "text/plain")
        lines.append(("Description-Content-Type", kind))
    out = []
    for key, value in lines:
        # A multi-line value continues on lines that start with whitespace (RFC 822).
        out.append(f"{key}: " + "\n       ".join(str(value).splitlines() or [""]))
    return "\n".join(out) + "\n\n" + body


def _dist_info_name(root: Path) -> str:
    return f"{NAME}-{_version(root)}.dist-info"


# ---- the wheel tag --------------------------------------------------------------------------

def _wheel_tag() -> str:
    """interpreter-abi-platform of the running interpreter, the tag pip accepts for a module built
    for it (the rules of the `packaging` library, for CPython and PyPy on Linux and the like)."""
    impl = sys.implementation.name
    ver = f"{sys.version_info[0]}{sys.version_info[1]}"
    short = {"cpython": "cp", "pypy": "pp"}.get(impl, impl)
    interpreter = f"{short}{ver}"
    if impl == "cpython":
        abi = f"cp{ver}"
        if sysconfig.get_config_var("Py_GIL_DISABLED"):
            abi += "t"
        if sysconfig.get_config_var("Py_DEBUG"):
            abi += "d"
    else:
        soabi = sysconfig.get_config_var("SOABI") or "none"
        abi = re.sub(r"[-.]", "_", soabi)
    platform = re.sub(r"[-.]", "_", sysconfig.get_platform())
    if sys.maxsize <= 2 ** 32:  # a 32-bit interpreter on a 64-bit kernel
        platform = {"linux_x86_64": "linux_i686", "linux_aarch64": "linux_armv7l"}.get(platform, platform)
    return f"{interpreter}-{abi}-{platform}"


def _wheel_file_text(tag: str) -> str:
    return ("Wheel-Version: 1.0\n"
            "Generator: geotrack_backend (python/build_backend)\n"
            "Root-Is-Purelib: false\n"
            f"Tag: {tag}\n")


# ---- settings -------------------------------------------------------------------------------

def _setting(config_settings: ConfigSettings, key: str) -> Optional[str]:
    if not config_settings or key not in config_settings:
        return None
    value = config_settings[key]
    if isinstance(value, list):  # a key given several times: the lines joined
        return " ".join(value)
    return str(value)


def _build_env(root: Path) -> Dict[str, str]:
    """The environment of CMake and the compiler: scripts/build-env.sh's compiler cache settings
    (one cache for every checkout on the machine, paths relative to the checkout)."""
    env = dict(os.environ)
    cache_home = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    for key, value in (("CCACHE_DIR", os.path.join(cache_home, "geotrack-ccache")),
                       ("CCACHE_BASEDIR", str(root)),
                       ("CCACHE_SLOPPINESS", "pch_defines,time_macros,include_file_mtime,include_file_ctime"),
                       ("CCACHE_MAXSIZE", "8G")):
        if not env.get(key):
            env[key] = value
    return env


def _python_executable() -> str:
    """The interpreter the module is built for: the running one (in a virtual environment, the
    interpreter it was made from, so every environment of one Python shares the build)."""
    base = getattr(sys, "_base_executable", None)
    if base and os.path.isfile(base) and os.access(base, os.X_OK):
        return base
    return sys.executable


def _run(cmd: List[str], env: Mapping[str, str], cwd: Path) -> None:
    print("geotrack_backend: " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    r = subprocess.run(cmd, env=env, cwd=str(cwd))
    if r.returncode != 0:
        raise RuntimeError(f"geotrack_backend: {cmd[0]} failed with exit status {r.returncode}")


def _forget_foreign_cache(build_dir: Path, root: Path) -> None:
    """A build folder configured for another source tree (a moved clone) or generator cannot be
    configured again: its cache is dropped (the compiler cache keeps the build fast)."""
    cache = build_dir / "CMakeCache.txt"
    if not cache.exists():
        return
    values = {}
    for line in cache.read_text(encoding="utf-8", errors="replace").splitlines():
        m = re.match(r"^(CMAKE_HOME_DIRECTORY|CMAKE_GENERATOR):[A-Z]+=(.*)$", line)
        if m:
            values[m.group(1)] = m.group(2)
    home = values.get("CMAKE_HOME_DIRECTORY")
    same_home = home is not None and Path(home).resolve() == root
    if not same_home or values.get("CMAKE_GENERATOR") != "Ninja":
        print(f"geotrack_backend: {build_dir} was configured for {home} ({values.get('CMAKE_GENERATOR')}); configuring it afresh",
              flush=True)
        cache.unlink()
        shutil.rmtree(build_dir / "CMakeFiles", ignore_errors=True)


def _build_module(root: Path, config_settings: ConfigSettings) -> Path:
    """Configures and builds geotrack_python; returns the compiled module's path."""
    for tool, package in (("cmake", "cmake"), ("ninja", "ninja-build")):
        if shutil.which(tool) is None:
            raise RuntimeError(f"geotrack_backend: {tool} not found (Debian: {package}; scripts/install-deps installs it)")
    build_dir = Path(_setting(config_settings, "build-dir") or DEFAULT_BUILD_DIR)
    if not build_dir.is_absolute():
        build_dir = root / build_dir
    build_dir.mkdir(parents=True, exist_ok=True)
    _forget_foreign_cache(build_dir, root)
    env = _build_env(root)
    configure = ["cmake", "-S", str(root), "-B", str(build_dir), "-G", "Ninja",
                 f"-DCMAKE_BUILD_TYPE={_setting(config_settings, 'build-type') or 'Release'}",
                 "-DGEOTRACK_BUILD_PYTHON=ON", "-DGEOTRACK_BUILD_TESTS=OFF", "-DGEOTRACK_BUILD_EXAMPLES=OFF",
                 "-DGEOTRACK_BUILD_BENCHMARKS=OFF", "-DGEOTRACK_BUILD_FUZZERS=OFF", "-DGEOTRACK_SANITIZE=OFF",
                 f"-DPython_EXECUTABLE={_python_executable()}"]
    ccache = shutil.which("ccache")
    if ccache and (_setting(config_settings, "ccache") or "auto").lower() not in ("off", "0", "false", "no"):
        configure.append(f"-DCMAKE_CXX_COMPILER_LAUNCHER={ccache}")
    configure += shlex.split(_setting(config_settings, "cmake-args") or "")
    _run(configure, env, root)
    build = ["cmake", "--build", str(build_dir), "--target", MODULE_TARGET]
    jobs = _setting(config_settings, "jobs") or env.get("GEOTRACK_JOBS")
    if jobs:
        build += ["-j", str(int(jobs))]
    _run(build, env, root)
    module = build_dir / "python" / "geotrack" / f"_geotrack{sysconfig.get_config_var('EXT_SUFFIX')}"
    if not module.is_file():
        found = sorted(p.name for p in (build_dir / "python" / "geotrack").glob("_geotrack*"))
        raise RuntimeError(f"geotrack_backend: the build made no {module.name} for {sys.executable} (found: {found})")
    return module


def _package_files(root: Path) -> List[Path]:
    """The pure-Python files of the package: what python/CMakeLists.txt copies beside the module."""
    src = root / PACKAGE_DIR
    files = sorted(set(src.glob("*.py")) | set(src.glob("*.pyi")) | ({src / "py.typed"} if (src / "py.typed").exists() else set()))
    if not (src / "__init__.py") in files:
        raise RuntimeError(f"geotrack_backend: no {PACKAGE_DIR}/__init__.py")
    return files


# ---- archives -------------------------------------------------------------------------------

def _epoch() -> int:
    """The archives' file times: SOURCE_DATE_EPOCH when set (reproducible builds), else 1980-01-01."""
    try:
        return max(int(os.environ["SOURCE_DATE_EPOCH"]), 315532800)
    except (KeyError, ValueError):
        return 315532800


def _record_hash(data: bytes) -> str:
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode("ascii")


def _publish(tmp: Path, target: Path) -> None:
    """Moves a finished archive into place, readable as a file created normally would be."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(tmp, 0o666 & ~mask)
    os.replace(tmp, target)


def _write_wheel(path: Path, entries: Iterable[Tuple[str, bytes, int]], dist_info: str) -> None:
    """A wheel: the entries (archive name, bytes, mode), then RECORD with their hashes and sizes."""
    date_time = time.gmtime(_epoch())[:6]
    rows = []
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        def add(name: str, data: bytes, mode: int) -> None:
            info = zipfile.ZipInfo(name, date_time=date_time)
            info.external_attr = (stat.S_IFREG | mode) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
        for name, data, mode in entries:
            add(name, data, mode)
            rows.append((name, _record_hash(data), str(len(data))))
        record = f"{dist_info}/RECORD"
        rows.append((record, "", ""))
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(rows)
        add(record, buf.getvalue().encode("utf-8"), 0o644)


def _dist_info_entries(root: Path, dist_info: str, tag: str) -> List[Tuple[str, bytes, int]]:
    entries = [(f"{dist_info}/METADATA", _metadata(root).encode("utf-8"), 0o644),
               (f"{dist_info}/WHEEL", _wheel_file_text(tag).encode("utf-8"), 0o644)]
    if (root / "LICENSE").is_file():
        entries.append((f"{dist_info}/LICENSE", (root / "LICENSE").read_bytes(), 0o644))
    entries.append((f"{dist_info}/top_level.txt", f"{NAME}\n".encode("utf-8"), 0o644))
    return entries


def _sdist_files(root: Path) -> List[str]:
    """The files of the source archive, relative to the tree: git's (tracked and not ignored) when
    the tree is a git checkout, else every file outside the build folders and caches."""
    try:
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel"], capture_output=True, text=True)
        if top.returncode == 0 and Path(top.stdout.strip()).resolve() == root:
            listed = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                                    capture_output=True, check=True).stdout.decode("utf-8").split("\0")
            return sorted({f for f in listed if f and os.path.lexists(root / f)})
    except (OSError, subprocess.CalledProcessError):
        pass
    out = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel = Path(dirpath).relative_to(root)
        dirnames[:] = sorted(d for d in dirnames if not (d in (".git", "__pycache__", "node_modules", ".ccache")
                                                          or (rel == Path(".") and d.startswith("build"))))
        out += [str(rel / f) if rel != Path(".") else f for f in filenames if f != "PKG-INFO" or rel != Path(".")]
    return sorted(out)


# ---- PEP 517 hooks --------------------------------------------------------------------------

def get_requires_for_build_wheel(config_settings: ConfigSettings = None) -> List[str]:
    return []


def get_requires_for_build_sdist(config_settings: ConfigSettings = None) -> List[str]:
    return []


def prepare_metadata_for_build_wheel(metadata_directory: str, config_settings: ConfigSettings = None) -> str:
    root = _root()
    dist_info = _dist_info_name(root)
    for name, data, _ in _dist_info_entries(root, dist_info, _wheel_tag()):
        target = Path(metadata_directory) / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    return dist_info


def build_wheel(wheel_directory: str, config_settings: ConfigSettings = None,
                metadata_directory: Optional[str] = None) -> str:
    root = _root()
    tag = _wheel_tag()
    module = _build_module(root, config_settings)
    dist_info = _dist_info_name(root)
    entries = [(f"{NAME}/{p.name}", p.read_bytes(), 0o644) for p in _package_files(root)]
    entries.append((f"{NAME}/{module.name}", module.read_bytes(), 0o755))
    entries += _dist_info_entries(root, dist_info, tag)
    name = f"{NAME}-{_version(root)}-{tag}.whl"
    out = Path(wheel_directory)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=out, prefix=".geotrack-", suffix=".whl.part", delete=False) as tmp:
        tmp_path = Path(tmp.name)
    try:
        _write_wheel(tmp_path, entries, dist_info)
        _publish(tmp_path, out / name)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
    print(f"geotrack_backend: wrote {out / name}", flush=True)
    return name


def build_sdist(sdist_directory: str, config_settings: ConfigSettings = None) -> str:
    root = _root()
    base = f"{NAME}-{_version(root)}"
    name = f"{base}.tar.gz"
    epoch = _epoch()

    def normalise(info: tarfile.TarInfo) -> tarfile.TarInfo:
        info.uid = info.gid = 0
        info.uname = info.gname = ""
        info.mtime = epoch
        if info.isfile():
            info.mode = 0o755 if info.mode & 0o111 else 0o644
        elif info.isdir():
            info.mode = 0o755
        return info

    out = Path(sdist_directory)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=out, prefix=".geotrack-", suffix=".tar.gz.part", delete=False) as tmp:
        tmp_path = Path(tmp.name)
    try:
        with tarfile.open(tmp_path, "w:gz", format=tarfile.PAX_FORMAT) as tar:
            for rel in _sdist_files(root):
                tar.add(str(root / rel), arcname=f"{base}/{rel}", recursive=False, filter=normalise)
            pkg_info = _metadata(root).encode("utf-8")
            info = normalise(tarfile.TarInfo(f"{base}/PKG-INFO"))
            info.size = len(pkg_info)
            info.mode = 0o644
            tar.addfile(info, io.BytesIO(pkg_info))
        _publish(tmp_path, out / name)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
    return name
