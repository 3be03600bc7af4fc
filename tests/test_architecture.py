"""The floor plan holds: layers, no cycles, no reaching into other packages' privates, small rooms.

Read from the source with ``ast`` (imports inside functions included), so a
lazy import counts like any other.
"""

from __future__ import annotations

import ast
import pathlib

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "fcgrasp"

#: Layers from the bottom up (the most specific prefix wins). A module may import
#: modules of a lower layer, or of its own package; never a higher layer.
LAYERS = {
    "fcgrasp.checks": 0,
    "fcgrasp.version": 0,
    "fcgrasp.lazy": 0,          # names of a package loaded on first use
    "fcgrasp._kernels": 1,
    "fcgrasp.io": 1,            # files: whole writes, frames, video, progress, image reading
    "fcgrasp.plots": 2,         # drawing plain values (results delegate .plot() here)
    "fcgrasp.geometry": 3,
    "fcgrasp.closure": 4,
    "fcgrasp.gripper": 4,       # the hand a grasp must fit, and what it can execute
    "fcgrasp.images": 4,
    "fcgrasp.synthesis": 5,
    "fcgrasp.io.inputs": 5,     # an input file or image to a contour
    "fcgrasp.tracking": 6,
    "fcgrasp.manipulator": 7,
    "fcgrasp.evaluation": 7,
    "fcgrasp.batch": 8,         # the per-item job of synth, run over data sets on Dask
    "fcgrasp.cli": 9,
    "fcgrasp": 10,              # the package namespace, fcgrasp.shapes, __main__
}
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 150


def _modules() -> dict:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_pkg)
    return out


MODULES = _modules()


def _resolve(module: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    if node.level:
        base = base[:len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))
    return node.module or ""


def _imports(module: str) -> list:
    """``(target module, imported names, line)`` for every fcgrasp import of ``module``."""
    path, is_pkg = MODULES[module]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(module, is_pkg, node)
            if not target.startswith("fcgrasp"):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in MODULES:  # from package import submodule
                    out.append((sub, (), node.lineno))
                else:
                    out.append((target, (alias.name,), node.lineno))
        elif isinstance(node, ast.Import):
            out += [(a.name, (), node.lineno) for a in node.names if a.name.startswith("fcgrasp")]
    return out


def _layer(module: str) -> int:
    best = max((p for p in LAYERS if module == p or module.startswith(p + ".")), key=len)
    return LAYERS[best]


def _package(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else parts[0]


def _edges():
    return [(m, t, names, line) for m in MODULES for t, names, line in _imports(m)
            if t in MODULES]


def test_no_module_imports_a_private_name_of_another_package():
    bad = [f"{m}:{line} imports {n} from {t}" for m, t, names, line in _edges()
           for n in names if n.startswith("_") and not n.startswith("__")
           and _package(t) != _package(m)]
    assert not bad, "\n".join(bad)


def test_imports_run_downhill():
    bad = []
    for m, t, _, line in _edges():
        if _package(t) == _package(m) or "fcgrasp" in (m, t):
            continue
        if _layer(t) >= _layer(m):
            bad.append(f"{m}:{line} (layer {_layer(m)}) imports {t} (layer {_layer(t)})")
    assert not bad, "\n".join(bad)


def test_the_import_graph_has_no_cycle():
    graph = {m: set() for m in MODULES}
    for m, t, _, _ in _edges():
        if t != m and t != "fcgrasp":  # the package namespace re-exports; nothing imports it
            graph[m].add(t)
    state = {}
    cycle = []

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])
    assert not cycle, "\n".join(" -> ".join(c) for c in cycle)


def test_nothing_imports_the_package_namespace():
    bad = [f"{m}:{line} imports {names or 'fcgrasp'} from the package namespace"
           for m, t, names, line in _edges() if t == "fcgrasp" and m != "fcgrasp"
           and not all(f"fcgrasp.{n}" in MODULES for n in names)]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_rooms_are_small(module):
    path, _ = MODULES[module]
    text = path.read_text()
    assert len(text.splitlines()) <= MAX_MODULE_LINES, f"{module}: {len(text.splitlines())} lines"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            n = node.end_lineno - node.lineno + 1
            assert n <= MAX_FUNCTION_LINES, f"{module}.{node.name}: {n} lines"


def test_compiled_kernels_live_in_one_layer():
    outside = [m for m, (path, _) in MODULES.items()
               if not m.startswith("fcgrasp._kernels") and "numba" in path.read_text().lower()]
    assert not outside, f"numba used outside fcgrasp._kernels: {outside}"


def test_modules_using_the_kernels_cite_the_conventions():
    users = {m for m, t, _, _ in _edges() if t.startswith("fcgrasp._kernels")}
    users |= {m for m in MODULES if m.startswith("fcgrasp._kernels.")}
    missing = sorted(m for m in users if "docs/conventions.md" not in MODULES[m][0].read_text())
    assert not missing, f"do not cite docs/conventions.md: {missing}"


def test_one_progress_bar():
    owners = []
    for m, (path, _) in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef) and "progress" in node.name.lower():
                owners.append(f"{m}.{node.name}")
    assert len(owners) == 1, owners
