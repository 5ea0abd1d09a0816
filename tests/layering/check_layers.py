#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The layering check: every #include of include/geotrack/** against the layer order written in
docs/architecture.md (the fenced block whose info string is `layers`), so the drawing and the test
cannot disagree (LLVM's layering check, Chromium's DEPS).

The block, one statement a line, `#` starts a comment:
    <layer>: <entry> <entry> ...          layers from bottom to top; an entry is a folder of
                                          include/geotrack/, a top-level header there (`version.hpp`)
                                          or, ending in '/', a folder of the repository (the shells)
    uses: <folder> -> <folder> <folder>   an edge allowed inside one layer (a sub-layer order); the
                                          edges must form a DAG and are followed transitively
A header may include headers of its own folder, of any folder of a lower layer, and of the folders
of its own layer that its `uses` lines reach. `include/geotrack/<folder>.hpp` (an umbrella) belongs
to <folder>. Nothing in include/ may include a shell (examples/, python/): only `geotrack/...`
headers are included with quotes or `<geotrack/...>`. A folder under include/geotrack/ that is in
no layer, an unknown top-level header, a missing block and an include of a header that does not
exist are errors too. A folder of the block that does not exist (yet) is fine.

Usage: check_layers.py [--root DIR] [--generated DIR] [--expect TEXT] [--self-test]
  --root DIR     the tree to check (default: the repository holding this script)
  --generated DIR  an include folder of headers the build generates (the app's preset texts):
                 an include of one of them exists
  --expect TEXT  invert: succeed only when the check fails with an error containing TEXT (the
                 ctest on tests/layering/fixtures/upward_edge uses it)
  --self-test    run the check on small generated trees, each broken in one way (an upward edge
                 under the real order of --root's docs/architecture.md, an unlisted sideways edge, a
                 missing block, a folder in no layer, a shell include, a cycle, a missing header),
                 and on one good tree; succeed only if each bad tree fails with its own message
"""

import argparse
import os
import re
import sys
import tempfile

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')


class LayerOrder:
    def __init__(self):
        self.layers = []  # [(name, [entries])], bottom first
        self.rank = {}  # entry -> layer index
        self.uses = {}  # folder -> set of folders it may use inside its layer (transitive)
        self.shells = []  # repository folders ("examples/")


def parse_order(doc_path):
    """Reads the ```layers block of `doc_path`. Returns (LayerOrder, [errors])."""
    errors = []
    try:
        text = open(doc_path, encoding="utf-8").read()
    except OSError as e:
        return None, [f"{doc_path}: cannot read the layer order ({e.strerror})"]
    blocks = re.findall(r"^```layers[ \t]*\n(.*?)^```", text, re.S | re.M)
    if len(blocks) != 1:
        what = "no" if not blocks else f"{len(blocks)}"
        return None, [f"{doc_path}: {what} ```layers block (exactly one is needed: the layer order)"]
    order = LayerOrder()
    direct = {}
    first_line = text[: text.index("```layers")].count("\n") + 2
    for n, raw in enumerate(blocks[0].split("\n"), first_line):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"uses:\s*(\S+)\s*->\s*(.+)", line)
        if m:
            direct.setdefault(m.group(1), set()).update(m.group(2).split())
            continue
        m = re.fullmatch(r"([a-z][a-z_]*):\s*(.*)", line)
        if not m or not m.group(2).split():
            errors.append(f"{doc_path}:{n}: not '<layer>: <folders...>' nor 'uses: <folder> -> <folders...>': {raw!r}")
            continue
        entries = m.group(2).split()
        for e in entries:
            if e in order.rank:
                errors.append(f"{doc_path}:{n}: '{e}' is in two layers")
            order.rank[e] = len(order.layers)
            if e.endswith("/"):
                order.shells.append(e)
        order.layers.append((m.group(1), entries))
    if not order.layers:
        errors.append(f"{doc_path}: the ```layers block names no layer")
    for src, dsts in direct.items():
        for f in [src, *dsts]:
            if f not in order.rank:
                errors.append(f"{doc_path}: 'uses' names '{f}', which is in no layer")
        for d in dsts:
            if d in order.rank and src in order.rank and order.rank[d] != order.rank[src]:
                errors.append(f"{doc_path}: 'uses: {src} -> {d}' crosses layers (only edges inside a layer are listed)")
    # Transitive closure; a folder reaching itself is a cycle.
    for src in direct:
        seen, stack = set(), list(direct[src])
        while stack:
            f = stack.pop()
            if f in seen:
                continue
            seen.add(f)
            stack.extend(direct.get(f, ()))
        if src in seen:
            errors.append(f"{doc_path}: the 'uses' edges have a cycle through '{src}'")
        order.uses[src] = seen
    return order, errors


def entry_of(rel, order):
    """`rel`'s entry in the order: its folder, an umbrella's folder, or a listed top-level header."""
    if "/" in rel:
        return rel.split("/", 1)[0]
    if rel in order.rank:
        return rel
    return rel[: -len(".hpp")] if rel.endswith(".hpp") else rel


def allowed(src, dst, order):
    if src == dst:
        return True
    rs, rd = order.rank[src], order.rank[dst]
    return rd < rs or (rd == rs and dst in order.uses.get(src, ()))


def check(root, generated=()):
    """Returns the list of errors of the tree at `root` (empty: the layering holds). Headers the
    build generates (`generated`: include folders, e.g. <build>/generated/include) count as
    existing."""
    doc = os.path.join(root, "docs", "architecture.md")
    inc_root = os.path.join(root, "include", "geotrack")
    order, errors = parse_order(doc)
    if order is None:
        return errors
    if not os.path.isdir(inc_root):
        return errors + [f"{inc_root}: no such folder"]
    names = {e for _, es in order.layers for e in es}
    for name in sorted(os.listdir(inc_root)):
        path = os.path.join(inc_root, name)
        if os.path.isdir(path) and name not in names:
            errors.append(f"include/geotrack/{name}/: the folder is in no layer of docs/architecture.md's ```layers block")
        elif os.path.isfile(path) and entry_of(name, order) not in names:
            errors.append(f"include/geotrack/{name}: a top-level header that is in no layer (list it, or name it after a folder)")
    shells = [s.rstrip("/") for s in order.shells]
    checked = 0
    for dirpath, _, files in os.walk(inc_root):
        for f in sorted(files):
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, inc_root).replace(os.sep, "/")
            src = entry_of(rel, order)
            if src not in names:
                continue  # reported above
            checked += 1
            with open(path, encoding="utf-8", errors="replace") as fh:
                for n, line in enumerate(fh, 1):
                    m = INCLUDE_RE.match(line)
                    if not m:
                        continue
                    delim, target = m.groups()
                    where = f"include/geotrack/{rel}:{n}"
                    parts = target.replace("\\", "/").split("/")
                    if any(p in shells for p in parts) or (delim == '"' and not target.startswith("geotrack/")):
                        errors.append(f"{where}: includes \"{target}\": include/ may include only geotrack/... "
                                      f"headers, never a shell ({', '.join(order.shells)})")
                        continue
                    if not target.startswith("geotrack/"):
                        continue  # a system or third-party header
                    trel = target[len("geotrack/"):]
                    if ".." in trel.split("/"):
                        errors.append(f"{where}: includes \"{target}\": no '..' in a geotrack/ include")
                        continue
                    dst = entry_of(trel, order)
                    if dst not in names:
                        errors.append(f"{where}: includes \"{target}\", whose folder '{dst}' is in no layer")
                        continue
                    if not any(os.path.isfile(os.path.join(d, trel))
                               for d in (inc_root, *(os.path.join(g, "geotrack") for g in generated))):
                        errors.append(f"{where}: includes \"{target}\", which does not exist")
                        continue
                    if not allowed(src, dst, order):
                        ls, ld = order.layers[order.rank[src]][0], order.layers[order.rank[dst]][0]
                        how = "upward" if order.rank[dst] > order.rank[src] else "sideways, not in a 'uses' line"
                        errors.append(f"{where}: forbidden edge {src} ({ls}) -> {dst} ({ld}), {how}: #include \"{target}\"")
    if checked == 0:
        errors.append(f"{inc_root}: no header checked (the check would be vacuous)")
    return errors


GOOD_DOC = """# a fixture

```layers
core: core
io: io
algorithms: low high
top: top
shells: examples/
uses: high -> low
```
"""


def write_tree(base, files):
    for rel, text in files.items():
        path = os.path.join(base, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)


def self_test(root):
    """Each case: (name, files, expected error text or None for a tree that must pass)."""
    good = {
        "docs/architecture.md": GOOD_DOC,
        "include/geotrack/core/a.hpp": "#pragma once\n#include <vector>\n",
        "include/geotrack/io/b.hpp": '#include "geotrack/core/a.hpp"\n',
        "include/geotrack/low/c.hpp": '#include "geotrack/io/b.hpp"\n',
        "include/geotrack/high/d.hpp": '#include "geotrack/low/c.hpp"\n#include <geotrack/core/a.hpp>\n',
        "include/geotrack/top/e.hpp": '#include "geotrack/high/d.hpp"\n',
        "include/geotrack/top.hpp": '#include "geotrack/top/e.hpp"\n',
    }
    with open(os.path.join(root, "docs", "architecture.md"), encoding="utf-8") as f:
        real_doc = f.read()
    cases = [
        ("a good tree", good, None),
        ("an upward edge under the real order of docs/architecture.md",
         {"docs/architecture.md": real_doc,
          "include/geotrack/core/bad.hpp": '#include "geotrack/pipeline/p.hpp"\n',
          "include/geotrack/pipeline/p.hpp": "#pragma once\n"},
         "include/geotrack/core/bad.hpp:1: forbidden edge core (core) -> pipeline (composition), upward"),
        ("a sideways edge that no 'uses' line allows",
         {**good, "include/geotrack/low/bad.hpp": '\n#include <geotrack/high/d.hpp>\n'},
         "include/geotrack/low/bad.hpp:2: forbidden edge low (algorithms) -> high (algorithms), sideways"),
        ("an edge from an umbrella header upwards",
         {**good, "include/geotrack/io.hpp": '#include "geotrack/top/e.hpp"\n'},
         "include/geotrack/io.hpp:1: forbidden edge io (io) -> top (top), upward"),
        ("no layers block", {**good, "docs/architecture.md": "# no block\n\n```\ncore: core\n```\n"},
         "no ```layers block"),
        ("a folder in no layer", {**good, "include/geotrack/extra/x.hpp": "#pragma once\n"},
         "include/geotrack/extra/: the folder is in no layer"),
        ("a shell included from include/",
         {**good, "include/geotrack/core/shell.hpp": '#include "../../examples/geotrack/command.hpp"\n'},
         "never a shell"),
        ("a cycle of 'uses' edges", {**good, "docs/architecture.md": GOOD_DOC.replace(
            "uses: high -> low", "uses: high -> low\nuses: low -> high")}, "cycle through"),
        ("an include of a header that does not exist",
         {**good, "include/geotrack/top/f.hpp": '#include "geotrack/core/gone.hpp"\n'}, "does not exist"),
    ]
    failures = 0
    for name, files, expected in cases:
        with tempfile.TemporaryDirectory(prefix="geotrack-layering-") as base:
            write_tree(base, files)
            errors = check(base)
        if expected is None:
            ok = not errors
        else:
            ok = any(expected in e for e in errors)
        print(f"{'ok  ' if ok else 'FAIL'} {name}: " + ("; ".join(errors) if errors else "no error"))
        failures += not ok
    if failures:
        print(f"{failures} self-check(s) failed: the layering check does not catch what it should")
        return 1
    print("ok: every broken tree fails, the good one passes")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("--expect")
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--generated", action="append", default=[], metavar="DIR",
                    help="an include folder of generated headers (e.g. <build>/generated/include)")
    a = ap.parse_args()
    if a.self_test:
        return self_test(a.root)
    errors = check(a.root, a.generated)
    for e in errors:
        print(e)
    if a.expect is not None:
        if any(a.expect in e for e in errors):
            print(f"ok: the check failed as expected ({a.expect!r})")
            return 0
        print(f"FAIL: expected an error containing {a.expect!r}, got {len(errors)} error(s)")
        return 1
    if errors:
        print(f"{len(errors)} layering error(s); the order is docs/architecture.md's ```layers block")
        return 1
    print("ok: include/geotrack obeys docs/architecture.md's layer order")
    return 0


if __name__ == "__main__":
    sys.exit(main())
