"""The import structure of ``tyrefit/``: no import circle, and arrows point down.

Every import is counted, at module level and inside functions (an import inside a
function is still an arrow, and a circle through one is still a circle), except those
for annotations only (``if TYPE_CHECKING:``), which run nothing. The layers,
top to bottom (a module may import its own layer or lower):

cli → validation → report → (fit, rig) → (conditioning, tyre) → io → models → core →
(params, units, conventions) → errors → _version
"""

from __future__ import annotations

import ast
from pathlib import Path

import tyrefit

ROOT = Path(tyrefit.__file__).resolve().parent

#: layer of each module prefix, 0 = top; the longest matching prefix wins
LAYERS = {
    "tyrefit": 0,               # the package face imports tyre: it sits on top
    "tyrefit.__main__": 0,
    "tyrefit.cli": 0,
    "tyrefit.validation": 1,
    "tyrefit.report": 2,
    "tyrefit.fit": 3,
    "tyrefit.rig": 3,
    "tyrefit.kpi": 3,           # tyre characteristics: evaluates tyres, reads rig ranges
    "tyrefit.conditioning": 4,
    "tyrefit.tyre": 4,
    "tyrefit.io": 5,
    "tyrefit.models": 6,
    "tyrefit.core": 7,
    "tyrefit.params": 8,
    "tyrefit.units": 8,
    "tyrefit.conventions": 8,
    "tyrefit.resources": 8,     # bundled-file locations; imports only errors
    "tyrefit.errors": 9,
    "tyrefit._version": 10,
}

#: import circles that remain, each as the modules of one strongly connected component
#: (a known debt, not a rule); none remain
KNOWN_CIRCLES: set[frozenset[str]] = set()


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = ("tyrefit", *path.relative_to(ROOT).with_suffix("").parts)
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """tyrefit modules imported anywhere in ``path`` (``from package import module``
    counts as the module; a parent package run implicitly does not count)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {id(n) for block in ast.walk(tree) if _type_checking(block)
                   for stmt in block.body for n in ast.walk(stmt)}
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue  # imports for annotations only (if TYPE_CHECKING:) run nothing
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "tyrefit")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join([*base, *([node.module] if node.module else [])])
            else:
                module = node.module or ""
            if module.split(".")[0] != "tyrefit":
                continue
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                found.add(sub if sub in MODULES else module)
    found.discard(name)
    return found


def _type_checking(node: ast.AST) -> bool:
    """``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``) blocks."""
    if not isinstance(node, ast.If):
        return False
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def layer(name: str) -> int:
    """The layer of module ``name`` (the longest prefix in :data:`LAYERS`)."""
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        prefix = ".".join(parts[:n])
        if prefix in LAYERS:
            return LAYERS[prefix]
    raise KeyError(name)


def _components(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[frozenset[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(frozenset(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_module_has_a_layer():
    missing = [name for name in MODULES if not any(
        name == p or name.startswith(p + ".") for p in LAYERS)]
    assert missing == []


def test_every_import_points_to_a_known_module():
    unknown = {(name, target) for name, targets in GRAPH.items() for target in targets
               if target not in MODULES}
    assert unknown == set()


def test_no_import_circle_beyond_the_known_ones():
    circles = set(_components(GRAPH))
    assert circles - KNOWN_CIRCLES == set()


def test_the_known_circles_are_still_there():
    """An entry of KNOWN_CIRCLES that is gone must leave the list."""
    assert KNOWN_CIRCLES - set(_components(GRAPH)) == set()


def test_arrows_point_down():
    upward = sorted((name, target) for name, targets in GRAPH.items()
                    for target in targets if layer(target) < layer(name))
    assert upward == []


def test_the_walk_sees_function_level_and_relative_imports(tmp_path):
    """The walker itself: an import inside a function and a relative import count."""
    source = tmp_path / "probe.py"
    source.write_text("from .errors import InputError\n\n"
                      "def f():\n    from tyrefit.io import formats\n")
    assert _imports("tyrefit.probe", source) == {"tyrefit.errors", "tyrefit.io.formats"}


def test_the_version_sits_on_the_ground_floor():
    assert GRAPH["tyrefit._version"] == set()
    assert not any("tyrefit" in targets for name, targets in GRAPH.items()
                   if name != "tyrefit" and layer(name) > 0)
