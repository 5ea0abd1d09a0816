# SPDX-License-Identifier: MIT
"""The type stubs of the compiled module (python/geotrack/_geotrack.pyi) name exactly what it
defines, with the parameters its functions take (the configuration classes' constructors: their
fields); mypy's stubtest agrees with the module; the package's public names exist."""
import ast
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import geotrack
from geotrack import _geotrack

STUB = Path(geotrack.__file__).with_name("_geotrack.pyi")


def stub_tree():
    return ast.parse(STUB.read_text())


def params_of_stub(fn: ast.FunctionDef) -> list:
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    if a.vararg:  # an overloaded pybind11 function: (*args, **kwargs)
        names.append("*" + a.vararg.arg)
    if a.kwarg:
        names.append("**")
    return [n for n in names if n != "self"]


def split_top(text: str) -> list:
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        parts.append(cur.strip())
    return parts


def params_of_runtime(obj) -> list:
    """Parameter names from pybind11's signature line (the first line of the docstring)."""
    first = (obj.__doc__ or "").strip().splitlines()[0]
    m = re.match(r"^\w+\((.*)\)(?: -> .*)?$", first)
    assert m, f"no signature in {first!r}"
    out = []
    for p in split_top(m.group(1)):
        if p == "*":
            continue
        if p.startswith("**"):
            out.append("**")
            continue
        out.append(p.split(":")[0].split("=")[0].strip())
    return [n for n in out if n != "self"]


def test_stub_names_match_the_module():
    tree = stub_tree()
    stub = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    stub |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)}
    runtime = {n for n in dir(_geotrack) if not (n.startswith("__") and n.endswith("__"))} | {"__version__"}
    assert stub == runtime


def test_stub_signatures_match_the_module():
    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            assert params_of_stub(node) == params_of_runtime(getattr(_geotrack, node.name)), node.name
        elif isinstance(node, ast.ClassDef) and node.name != "Error":
            cls = getattr(_geotrack, node.name)
            methods = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
            attributes = {m.target.id for m in node.body if isinstance(m, ast.AnnAssign) and isinstance(m.target, ast.Name)}
            public = {n for n in dir(cls) if not n.startswith("_")} | {"__init__", "__len__"} & set(dir(cls))
            named = {m for m in methods | attributes if not m.startswith("_") or m in ("__init__", "__len__")}
            assert named == public, node.name
            is_enum = hasattr(cls, "__members__")
            is_config = hasattr(cls, "to_dict") and hasattr(cls, "set_fields")
            for m in node.body:
                if isinstance(m, ast.FunctionDef) and not any(isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list):
                    if m.name == "to_pandas" or (is_enum and m.name.startswith("_")):  # the Python layer's; pybind11's
                        continue
                    if is_config and m.name == "__init__":  # keyword arguments: the fields, in their order
                        assert params_of_stub(m) == list(cls().to_dict()), f"{node.name}.__init__"
                        continue
                    if is_config and m.name.startswith("__"):
                        continue
                    assert params_of_stub(m) == params_of_runtime(getattr(cls, m.name)), f"{node.name}.{m.name}"
            if is_enum:
                assert attributes - {"__members__"} == set(cls.__members__), node.name
            if is_config:
                assert attributes == set(cls().to_dict()), node.name


def test_public_names():
    for name in geotrack.__all__:
        assert hasattr(geotrack, name), name
    assert geotrack.__version__ == _geotrack.__version__


def test_stubtest_agrees_with_the_module(tmp_path):
    """mypy's stubtest (Debian: python3-mypy) checks every name, class, field and signature it can see."""
    try:
        import mypy.stubtest  # noqa: F401
    except ImportError:
        pytest.skip("GEOTRACK-" "SKIPPED: mypy is not installed (Debian: apt-get install python3-mypy)")
    package_dir = str(Path(geotrack.__file__).parent.parent)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([package_dir, os.environ.get("PYTHONPATH", "")]))
    config = tmp_path / "mypy.ini"  # pandas has no type information in Debian
    config.write_text("[mypy]\nignore_missing_imports = True\ncache_dir = " + str(tmp_path / "cache") + "\n")
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "geotrack._geotrack", "--mypy-config-file", str(config)],
                       capture_output=True, text=True, env=env, cwd=package_dir, timeout=600)
    # pybind11's classes have its own metaclass, which the stubs cannot name: that one finding is expected.
    errors = [line for line in r.stdout.splitlines() if line.startswith("error:")]
    unexpected = [e for e in errors if not e.endswith("is inconsistent, metaclass differs")]
    assert not unexpected and (r.returncode == 0 or errors), r.stdout + r.stderr
