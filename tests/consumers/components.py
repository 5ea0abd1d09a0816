#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks that each installed component of geotrack declares what its headers include.

For every component it configures a consumer project on the installed tree with
`find_package(geotrack COMPONENTS <component>)`, compiles one translation unit that includes the
component's headers, linking only `geotrack::<component>`, and reads the headers the compiler
opened (`ninja -t deps`). Each header outside geotrack and the C/C++ runtime belongs to a
dependency (by its folder; an unknown one is named with its Debian package by `dpkg -S`), and
that dependency must be in the component's link closure, i.e. found by the component's own
`find_dependency` calls. Headers found in /usr/include compile whether declared or not, so the
compile alone could not tell; this is what fails when a header starts to include a library its
component does not declare.

Usage: components.py --build BUILD_DIR [--work DIR] [--self-test]
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

# What each component is for: the headers a user of that component alone includes.
COMPONENT_HEADERS = {
    "core": ["geotrack/core.hpp"],
    "vision": ["geotrack/features.hpp", "geotrack/matching.hpp", "geotrack/robust.hpp", "geotrack/registration.hpp",
               "geotrack/detection.hpp", "geotrack/tracking.hpp"],
    "geo": ["geotrack/geo/crs.hpp", "geotrack/geo/chain.hpp", "geotrack/geo/planar.hpp", "geotrack/geo/gcp.hpp"],
    "media": ["geotrack/wrangling/remux.hpp"],
    "geotrack": None,  # every installed header but those of the components above it (ABOVE_GEOTRACK)
    "app": ["geotrack/app.hpp"],
    "report": ["geotrack/report/write.hpp"],
    "instances": ["geotrack/registration.hpp", "geotrack/tracking.hpp"],
    "gis": ["geotrack/exports/gdal.hpp", "geotrack/exports/ortho_cutout.hpp"],
    "xlsx": ["geotrack/measures/workbook.hpp"],
}

# The headers of the components that build on geotrack::geotrack (left out of its own list).
ABOVE_GEOTRACK = ("geotrack/app", "geotrack/report", "geotrack/exports/gdal.hpp", "geotrack/exports/ortho_cutout.hpp",
                  "geotrack/measures/workbook.hpp")

# Header folders (or files) of each dependency, and the imported targets that bring it.
DEPENDENCIES = {
    "Eigen3": (["/usr/include/eigen3/"], [r"^Eigen3::"]),
    "OpenCV": (["/usr/include/opencv4/"], [r"^opencv_"]),
    "GeographicLib": (["/usr/include/GeographicLib/"], [r"^GeographicLib::"]),
    "FFmpeg": ([r"/usr/include/x86_64-linux-gnu/libav", r"/usr/include/x86_64-linux-gnu/libsw",
                "/usr/include/libav", "/usr/include/libsw"], [r"^PkgConfig::GEOTRACK_LIBAV$"]),
    "pugixml": (["/usr/include/pugixml.hpp", "/usr/include/pugiconfig.hpp"], [r"^pugixml"]),
    "nlohmann_json": (["/usr/include/nlohmann/"], [r"^nlohmann_json::"]),
    "yaml-cpp": (["/usr/include/yaml-cpp/"], [r"^yaml-cpp"]),
    "GDAL": (["/usr/include/gdal/"], [r"^GDAL::"]),
    "libxlsxwriter": (["/usr/include/xlsxwriter.h", "/usr/include/xlsxwriter/"], [r"^PkgConfig::GEOTRACK_XLSX$"]),
}

# The C and C++ runtime's packages (what every translation unit may include).
RUNTIME_PACKAGES = re.compile(r"^(libc6-dev|linux-libc-dev|libstdc\+\+-\d+-dev|libgcc-\d+-dev|gcc-\d+|g\+\+-\d+|"
                              r"libc-dev-bin|libcrypt-dev|libtirpc-dev)(:|$)")

PROJECT = """cmake_minimum_required(VERSION 3.25)
project(geotrack_component_{name} LANGUAGES CXX)
find_package(geotrack 0.1 CONFIG REQUIRED COMPONENTS {name})
add_library(consumer OBJECT main.cpp)
target_link_libraries(consumer PRIVATE geotrack::{name})
# The component's link closure: every target it brings, transitively.
set(seen "")
set(todo geotrack::{name})
while(todo)
  list(POP_FRONT todo t)
  if(t IN_LIST seen OR NOT TARGET ${{t}})
    continue()
  endif()
  list(APPEND seen ${{t}})
  get_target_property(libs ${{t}} INTERFACE_LINK_LIBRARIES)
  if(libs)
    foreach(l ${{libs}})
      string(REGEX REPLACE "^\\\\$<LINK_ONLY:(.*)>$" "\\\\1" l "${{l}}")
      list(APPEND todo ${{l}})
    endforeach()
  endif()
endwhile()
list(JOIN seen "\\n" seen_text)
file(WRITE ${{CMAKE_BINARY_DIR}}/closure.txt "${{seen_text}}\\n")
"""


def run(cmd: list[str], what: str) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"components.py: {what} failed ({proc.returncode}):\n{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
    return proc.stdout


def dependency_of(path: str) -> str | None:
    """The dependency a header belongs to by its folder, or None."""
    for dep, (prefixes, _) in DEPENDENCIES.items():
        if any(path.startswith(p) for p in prefixes):
            return dep
    return None


def is_runtime_path(path: str) -> bool:
    """The compiler's and the C library's own headers (no dpkg lookup needed)."""
    return (path.startswith(("/usr/include/c++/", "/usr/lib/gcc/", "/usr/include/x86_64-linux-gnu/c++/",
                             "/usr/include/x86_64-linux-gnu/bits/", "/usr/include/x86_64-linux-gnu/sys/",
                             "/usr/include/x86_64-linux-gnu/gnu/", "/usr/include/x86_64-linux-gnu/asm/",
                             "/usr/include/linux/", "/usr/include/asm-generic/"))
            or re.fullmatch(r"/usr/include/[^/]+\.h", path) is not None)


def debian_packages(paths: list[str]) -> dict[str, str]:
    """The Debian package of each path (dpkg -S), '?' when none owns it."""
    if not paths or shutil.which("dpkg") is None:
        return {p: "?" for p in paths}
    proc = subprocess.run(["dpkg", "-S", *paths], capture_output=True, text=True)
    owner = {}
    for line in proc.stdout.splitlines():
        pkg, _, path = line.partition(": ")
        owner[path.strip()] = pkg.split(",")[0].strip()
    return {p: owner.get(p, "?") for p in paths}


def classify(deps: list[str], prefix: Path, source: Path | None = None) -> tuple[set[str], list[str]]:
    """(the dependencies the headers use, the headers of no known dependency, each with its package);
    the installed geotrack headers and the consumer's own `source` folder left out."""
    ours = (str(prefix.resolve() / "include"), *([str(source.resolve())] if source else []))
    used: set[str] = set()
    unknown: list[str] = []
    for p in deps:
        if p.startswith(ours) or not p.startswith("/"):
            continue
        dep = dependency_of(p)
        if dep:
            used.add(dep)
        elif not is_runtime_path(p):
            unknown.append(p)
    packages = debian_packages(unknown)
    return used, [f"{p} (Debian package {packages[p]})" for p in unknown if not RUNTIME_PACKAGES.match(packages[p])]


def declared(closure: list[str]) -> set[str]:
    """The dependencies whose targets are in a component's link closure."""
    return {dep for dep, (_, targets) in DEPENDENCIES.items() for t in closure
            if any(re.search(r, t) for r in targets)}


def check_component(name: str, headers: list[str], prefix: Path, work: Path, generator: str) -> list[str]:
    src = work / name
    shutil.rmtree(src, ignore_errors=True)
    src.mkdir(parents=True)
    (src / "CMakeLists.txt").write_text(PROJECT.format(name=name))
    (src / "main.cpp").write_text("".join(f"#include <{h}>\n" for h in headers))
    build = src / "build"
    run(["cmake", "-S", str(src), "-B", str(build), "-G", generator, f"-DCMAKE_PREFIX_PATH={prefix}",
         "-DCMAKE_BUILD_TYPE=Release"], f"configuring the {name} consumer")
    run(["cmake", "--build", str(build)], f"building the {name} consumer")
    deps = [line.strip() for line in run(["ninja", "-C", str(build), "-t", "deps"], "ninja -t deps").splitlines()
            if line.startswith("    ")]
    deps = sorted({os.path.realpath(d) if os.path.exists(d) else d for d in deps})
    used, unknown = classify(deps, prefix, src)
    have = declared((build / "closure.txt").read_text().split())
    problems = [f"{name}: its headers include {d} (e.g. {next(p for p in deps if dependency_of(p) == d)}), which "
                f"find_package(geotrack COMPONENTS {name}) does not declare" for d in sorted(used - have)]
    problems += [f"{name}: its headers include {u}, a dependency this check does not know" for u in unknown]
    print(f"  {name}: {len(headers)} headers, uses {', '.join(sorted(used)) or 'the standard library only'}; "
          f"declares {', '.join(sorted(have)) or 'nothing'}", file=sys.stderr)
    return problems


def self_test() -> None:
    """The classification on known paths (a check that cannot pass by accident)."""
    assert dependency_of("/usr/include/nlohmann/json.hpp") == "nlohmann_json"
    assert dependency_of("/usr/include/x86_64-linux-gnu/libavformat/avformat.h") == "FFmpeg"
    assert dependency_of("/usr/include/opencv4/opencv2/core.hpp") == "OpenCV"
    assert dependency_of("/usr/include/stdio.h") is None and is_runtime_path("/usr/include/stdio.h")
    assert not is_runtime_path("/usr/include/nlohmann/json.hpp")
    assert declared(["geotrack::core", "Eigen3::Eigen", "opencv_core"]) == {"Eigen3", "OpenCV"}
    assert declared(["geotrack::geotrack", "nlohmann_json::nlohmann_json"]) == {"nlohmann_json"}
    used, unknown = classify(["/usr/include/nlohmann/json.hpp", "/usr/include/c++/12/vector"], Path("/nonexistent"))
    assert used == {"nlohmann_json"} and unknown == []
    print("components.py: self-test passed", file=sys.stderr)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", type=Path, help="the geotrack build folder to install")
    ap.add_argument("--work", type=Path, help="scratch folder (default BUILD/consumer-components)")
    ap.add_argument("--generator", default="Ninja")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    self_test()
    if a.self_test:
        return 0
    if a.build is None:
        ap.error("--build is required")
    work = (a.work or a.build / "consumer-components").resolve()
    shutil.rmtree(work, ignore_errors=True)
    prefix = work / "prefix"
    run(["cmake", "--install", str(a.build), "--prefix", str(prefix)], "cmake --install")
    config = next(prefix.glob("*/cmake/geotrack/geotrackConfig.cmake"), None) or next(
        prefix.glob("**/geotrackConfig.cmake"), None)
    if config is None:
        sys.exit(f"components.py: no geotrackConfig.cmake under {prefix}")
    installed = re.search(r"set\(_geotrack_installed ([^)]*)\)", config.read_text()).group(1).replace(";", " ").split()
    problems = []
    for name in installed:
        if name not in COMPONENT_HEADERS:
            problems.append(f"{name}: an installed component this check has no headers for (COMPONENT_HEADERS)")
            continue
        headers = COMPONENT_HEADERS[name]
        if headers is None:
            include = prefix / "include"
            headers = sorted(str(h.relative_to(include)) for h in (include / "geotrack").rglob("*.hpp")
                             if not str(h.relative_to(include)).startswith(ABOVE_GEOTRACK))
        problems += check_component(name, headers, prefix, work, a.generator)
    if problems:
        print("components.py: FAILED\n  " + "\n  ".join(problems), file=sys.stderr)
        return 1
    print(f"components.py: every component ({', '.join(installed)}) declares what its headers include", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
