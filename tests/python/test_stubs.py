# SPDX-License-Identifier: MIT
"""The type stubs of the compiled module (python/geotrack/_geotrack.pyi) name exactly what it
defines, with the parameters its functions take; the package's public names exist."""
import ast
import re
from pathlib import Path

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
            # fields of configuration classes and enum members, written as annotated attributes
            methods |= {m.target.id for m in node.body if isinstance(m, ast.AnnAssign) and isinstance(m.target, ast.Name)}
            # enum members whose names are not identifiers ("exact-fast") cannot be written in a stub
            public = {n for n in dir(cls) if not n.startswith("_") and n.isidentifier()}
            public |= {"__init__", "__len__"} & set(dir(cls))
            assert {m for m in methods if not m.startswith("_") or m in ("__init__", "__len__")} == public, node.name
            for m in node.body:
                if isinstance(m, ast.FunctionDef) and not any(isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list):
                    if m.name == "to_pandas":  # added by the pure-Python layer
                        continue
                    assert params_of_stub(m) == params_of_runtime(getattr(cls, m.name)), f"{node.name}.{m.name}"


def test_public_names():
    for name in geotrack.__all__:
        assert hasattr(geotrack, name), name
    assert geotrack.__version__ == _geotrack.__version__
