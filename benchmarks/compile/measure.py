#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Measures what geotrack's headers cost a translation unit, and the build time of the CLI.

For every umbrella header <geotrack/STAGE.hpp> it compiles two files with the same compiler and
flags (GCC, -std=c++20 -O2, as a downstream application would):
  - `#include <geotrack/STAGE.hpp>` and an empty `main`;
  - the headers from outside geotrack (standard library, OpenCV, Eigen, ...) that geotrack's
    headers include directly, found with `g++ -H`, and an empty `main` (the "third-party" cost);
and reports the compiler's CPU time (user + system, median of --repeat runs: it barely moves when
other work shares the machine, unlike wall time, which is reported too), its peak memory, and the
ratio of the two CPU times (the target: <= 2x).

With --cli it also builds the `geotrack` program from a clean build folder (compiler cache off)
and reports wall time and the largest compiler process's peak memory.

With --baseline REF the same measurements run on a temporary `git worktree` of REF too, one
header at a time, interleaved with the checkout's, so both columns come from the same run.

Writes a Markdown table to stdout and JSON to --json (default build/bench/compile.json).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def include_flags() -> list[str]:
    """The include folders of geotrack's dependencies, from pkg-config where it knows them."""
    flags = []
    for pkg in ("opencv4", "eigen3", "libavformat", "libavcodec", "libavutil"):
        try:
            out = subprocess.run(["pkg-config", "--cflags-only-I", pkg], capture_output=True, text=True, check=True).stdout
            flags += out.split()
        except (OSError, subprocess.CalledProcessError):
            pass
    return list(dict.fromkeys(flags))


def timed(cmd: list[str], env: dict | None = None) -> tuple[float, float, int, subprocess.CompletedProcess]:
    """Runs `cmd` under GNU time: (wall s, CPU s = user + system of it and its children, peak
    resident KiB of the largest process, the completed process)."""
    t0 = time.perf_counter()
    proc = subprocess.run(["/usr/bin/time", "-f", "%U %S %M", *cmd], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    user, system, peak = proc.stderr.strip().splitlines()[-1].split()
    return wall, float(user) + float(system), int(peak), proc


def timed_compile(cxx: str, flags: list[str], source: Path) -> tuple[float, float, int]:
    """Compiles `source` to nothing; returns (wall s, CPU s, peak resident KiB of the compiler)."""
    wall, cpu, peak, proc = timed([cxx, *flags, "-c", str(source), "-o", os.devnull])
    if proc.returncode != 0:
        sys.exit(f"measure.py: compiling {source} failed:\n{proc.stderr[-4000:]}")
    return wall, cpu, peak


def outside_includes(cxx: str, flags: list[str], header: str, include_dirs: list[Path]) -> list[str]:
    """The headers outside `include_dirs` (folders or files) that headers inside them include
    directly (`g++ -H` tree): with the geotrack include folders, the third-party headers; with a
    stage's own folder and umbrella, what the stage must include."""
    with tempfile.NamedTemporaryFile("w", suffix=".cpp", delete=False) as f:
        f.write(f"#include <{header}>\n")
        src = f.name
    proc = subprocess.run([cxx, *flags, "-H", "-E", src, "-o", os.devnull], capture_output=True, text=True)
    os.unlink(src)
    if proc.returncode != 0:
        sys.exit(f"measure.py: preprocessing {header} failed:\n{proc.stderr[-4000:]}")
    ours = tuple(str(d.resolve()) for d in include_dirs)
    stack: list[str] = []  # stack[d - 1] = the header at depth d
    found: list[str] = []
    for line in proc.stderr.splitlines():
        m = re.match(r"^(\.+) (.*)$", line)
        if not m:
            continue
        depth, path = len(m.group(1)), os.path.realpath(m.group(2))
        del stack[depth - 1:]
        stack.append(path)
        parent_is_ours = depth == 1 or stack[depth - 2].startswith(ours)
        if parent_is_ours and not path.startswith(ours) and path not in found:
            found.append(path)
    return found


def umbrella_headers(include_dir: Path) -> list[str]:
    return sorted(f"geotrack/{p.name}" for p in (include_dir / "geotrack").glob("*.hpp") if p.name != "version.hpp")


def generated_headers(tree: Path, work: Path) -> list[Path]:
    """The generated include folder of `tree` (the application layer's preset header and the
    report's page assets), made with the tree's own CMake functions in script mode; [] for a tree
    without them."""
    generators = [("GeotrackPresets.cmake", "geotrack_generate_presets_header"),
                  ("GeotrackReportAssets.cmake", "geotrack_generate_report_assets_header")]
    lines = [f'include("{tree / "cmake" / f}")\n{fn}()\n' for f, fn in generators if (tree / "cmake" / f).exists()]
    if not lines:
        return []
    binary = work / f"generated-{tree.name}"
    script = work / f"generate-{tree.name}.cmake"
    script.write_text("".join(lines))
    subprocess.run(["cmake", f"-DPROJECT_BINARY_DIR={binary}", "-P", str(script)], check=True, capture_output=True)
    return [binary / "generated" / "include"]


def measure_headers(tree: Path, cxx: str, base_flags: list[str], repeat: int, work: Path, only: list[str]) -> dict:
    include_dir = tree / "include"
    ours = [include_dir, *generated_headers(tree, work)]
    flags = [*base_flags, *(f"-I{d}" for d in ours)]
    results = {}
    for header in umbrella_headers(include_dir):
        stage = Path(header).stem
        if only and stage not in only:
            continue
        tp = outside_includes(cxx, flags, header, ours)
        own_src = work / f"{tree.name}_{stage}.cpp"
        tp_src = work / f"{tree.name}_{stage}_third_party.cpp"
        own_src.write_text(f"#include <{header}>\nint main() {{ return 0; }}\n")
        tp_src.write_text("".join(f"#include \"{p}\"\n" for p in tp) + "int main() { return 0; }\n")
        # What the stage must include: the headers (geotrack's other stages and third-party ones)
        # that its own folder and umbrella include directly.
        stage_own = [include_dir / header, include_dir / "geotrack" / stage,
                     *(d / "geotrack" / stage for d in ours[1:])]
        deps = outside_includes(cxx, flags, header, stage_own)
        deps_src = work / f"{tree.name}_{stage}_dependencies.cpp"
        deps_src.write_text("".join(f"#include \"{p}\"\n" for p in deps) + "int main() { return 0; }\n")
        own = [timed_compile(cxx, flags, own_src) for _ in range(repeat)]
        third = [timed_compile(cxx, flags, tp_src) for _ in range(repeat)]
        dep = [timed_compile(cxx, flags, deps_src) for _ in range(repeat)]
        results[stage] = {
            "header": header,
            "seconds": statistics.median(c for _, c, _ in own),
            "wall_seconds": statistics.median(w for w, _, _ in own),
            "peak_mib": max(m for _, _, m in own) / 1024,
            "third_party_seconds": statistics.median(c for _, c, _ in third),
            "third_party_wall_seconds": statistics.median(w for w, _, _ in third),
            "third_party_peak_mib": max(m for _, _, m in third) / 1024,
            "third_party_headers": len(tp),
            "dependencies_seconds": statistics.median(c for _, c, _ in dep),
            "dependency_headers": len(deps),
        }
        r = results[stage]
        r["ratio"] = r["seconds"] / r["third_party_seconds"]
        r["dependencies_ratio"] = r["seconds"] / r["dependencies_seconds"]
        print(f"  {header}: {r['seconds']:.2f} s CPU ({r['peak_mib']:.0f} MiB), third-party "
              f"{r['third_party_seconds']:.2f} s, ratio {r['ratio']:.2f}; what it includes "
              f"{r['dependencies_seconds']:.2f} s, ratio {r['dependencies_ratio']:.2f}", file=sys.stderr)
    return results


def measure_cli(tree: Path, jobs: int, work: Path) -> dict:
    """Clean build of the geotrack program (compiler cache disabled), as the test command builds it."""
    build = work / f"cli-{tree.name}"
    shutil.rmtree(build, ignore_errors=True)
    env = dict(os.environ, CCACHE_DISABLE="1")
    subprocess.run(["cmake", "-S", str(tree), "-B", str(build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                    "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG", "-DGEOTRACK_BUILD_TESTS=OFF",
                    "-DGEOTRACK_BUILD_EXAMPLES=ON"], check=True, env=env, capture_output=True)
    wall, cpu, peak, proc = timed(["cmake", "--build", str(build), "--target", "geotrack_cli", "-j", str(jobs)], env)
    if proc.returncode != 0:
        sys.exit(f"measure.py: building the CLI in {build} failed:\n{proc.stdout[-4000:]}{proc.stderr[-4000:]}")
    objects = 0
    log = build / ".ninja_log"
    slowest = []
    if log.exists():
        for line in log.read_text().splitlines()[1:]:
            start, end, _, out, _ = line.split("\t")
            if out.endswith(".o"):
                objects += 1
                slowest.append(((int(end) - int(start)) / 1000, Path(out).name))
    slowest.sort(reverse=True)
    shutil.rmtree(build, ignore_errors=True)
    return {"seconds": wall, "cpu_seconds": cpu, "peak_mib": peak / 1024, "jobs": jobs,
            "objects": objects, "slowest_objects": slowest[:8]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", metavar="REF", help="also measure this git revision (side by side)")
    ap.add_argument("--cli", action="store_true", help="also measure a clean build of the geotrack program")
    ap.add_argument("--repeat", type=int, default=3, help="compilations per header (median), default 3")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="parallel jobs of the CLI build")
    ap.add_argument("--only", nargs="*", default=[], metavar="STAGE", help="only these umbrella headers")
    ap.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    ap.add_argument("--json", type=Path, default=ROOT / "build" / "bench" / "compile.json")
    args = ap.parse_args()

    flags = ["-std=c++20", "-O2", "-w", *include_flags()]
    work = Path(tempfile.mkdtemp(prefix="geotrack-compile-"))
    trees = {"current": ROOT}
    if args.baseline:
        base = work / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), args.baseline],
                       check=True, capture_output=True)
        trees = {"baseline": base, "current": ROOT}
    try:
        out: dict = {"compiler": subprocess.run([args.cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0],
                     "flags": flags, "repeat": args.repeat, "trees": {}}
        for name, tree in trees.items():
            print(f"== headers: {name} ({tree})", file=sys.stderr)
            out["trees"][name] = {"headers": measure_headers(tree, args.cxx, flags, args.repeat, work, args.only)}
        if args.cli:
            for name, tree in trees.items():
                print(f"== CLI clean build: {name}", file=sys.stderr)
                out["trees"][name]["cli"] = measure_cli(tree, args.jobs, work)
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1))
        print_table(out)
    finally:
        if args.baseline:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(work / "baseline")],
                           capture_output=True)
        shutil.rmtree(work, ignore_errors=True)


def print_table(out: dict) -> None:
    names = list(out["trees"])
    print(f"{out['compiler']}, {' '.join(f for f in out['flags'] if not f.startswith('-I'))}; compiler CPU "
          f"time (user + system), median of {out['repeat']}\n")
    head = "| header | third-party headers alone |" + "".join(
        f" {n} | {n} / third-party | {n} / what it includes | {n} memory |" for n in names)
    print(head)
    print("|" + "---|" * (2 + 4 * len(names)))
    stages = list(out["trees"][names[-1]]["headers"])
    for s in stages:
        ref = out["trees"][names[-1]]["headers"][s]
        row = f"| `<{ref['header']}>` | {ref['third_party_seconds']:.2f} s |"
        for n in names:
            r = out["trees"][n]["headers"].get(s)
            row += (f" {r['seconds']:.2f} s | {r['ratio']:.2f}x | {r.get('dependencies_ratio', float('nan')):.2f}x |"
                    f" {r['peak_mib']:.0f} MiB |" if r else " - | - | - | - |")
        print(row)
    if all("cli" in out["trees"][n] for n in names):
        print()
        for n in names:
            c = out["trees"][n]["cli"]
            print(f"- CLI clean build ({n}): {c['seconds']:.0f} s wall, {c['cpu_seconds']:.0f} s CPU on {c['jobs']} jobs, {c['objects']} objects, "
                  f"largest compiler {c['peak_mib']:.0f} MiB; slowest: "
                  + ", ".join(f"{name} {sec:.0f} s" for sec, name in c["slowest_objects"][:5]))


if __name__ == "__main__":
    main()
