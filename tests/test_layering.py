"""Imports run one way between the project's rooms (DESIGN.md, "Rooms"), and no room has an
import cycle inside it.

Every module under each room is read with :mod:`ast`: module-level imports, imports under
``if TYPE_CHECKING:`` and imports inside functions all count for the room rule. The cycle
test uses the module-level graph (``TYPE_CHECKING`` blocks included, function-local imports
not: deferring an import into a function is how a lower module reaches a higher one lazily
inside one room). ``bench/`` and ``tests/`` are not checked.
"""
from __future__ import annotations

import ast
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Room -> the other project rooms its modules may import (its own room is always allowed).
RULES: dict[str, frozenset[str]] = {
    "ontology": frozenset(),
    "kb": frozenset({"ontology"}),
    "queries": frozenset({"kb", "ontology"}),
    "learners": frozenset({"kb", "queries", "ontology"}),
    "server": frozenset({"ontology", "kb", "queries", "learners", "sim"}),
    "sim": frozenset(),
}

#: Room -> single project modules it may import although their room is not allowed:
#: the robot side reaches the memory over HTTP and shares only the pure pose maths.
ALLOWED_MODULES: dict[str, frozenset[str]] = {
    "sim": frozenset({"kb.pose"}),
}

#: Room -> outside packages it must not import: the robot side talks HTTP, it serves nothing
#: and runs no Prolog.
FORBIDDEN_PACKAGES: dict[str, frozenset[str]] = {
    "sim": frozenset({"fastapi", "starlette", "uvicorn", "pyswip"}),
}

ROOMS = tuple(RULES)


@dataclass(frozen=True)
class Import:
    """One import statement's target module, as seen from the importing module."""

    target: str
    line: int
    module_level: bool


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def project_modules() -> dict[str, Path]:
    """Every module of every room, by dotted name."""
    modules = {}
    for room in ROOMS:
        for path in sorted((ROOT / room).rglob("*.py")):
            if "node_modules" not in path.parts:
                modules[_module_name(path)] = path
    return modules


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _module_level_nodes(tree: ast.Module) -> set[int]:
    """Ids of the import nodes that run when the module is imported (or type-checked)."""
    found: set[int] = set()

    def visit(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                found.add(id(node))
            elif isinstance(node, ast.If):
                visit(node.body)
                visit(node.orelse)
            elif isinstance(node, ast.Try):
                visit(node.body)
                for handler in node.handlers:
                    visit(handler.body)
                visit(node.orelse)
                visit(node.finalbody)
            elif isinstance(node, ast.With):
                visit(node.body)

    visit(tree.body)
    return found


def _base(module: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    package = package[: len(package) - (node.level - 1)]
    return ".".join(package + ([node.module] if node.module else []))


@cache
def imports_of(module: str) -> tuple[Import, ...]:
    """The modules ``module`` imports (project and outside ones), anywhere in its source."""
    path = project_modules()[module]
    tree = ast.parse(path.read_text(), filename=str(path))
    top = _module_level_nodes(tree)
    known = project_modules()
    found: dict[tuple[str, int], Import] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _base(module, path, node)
            # `from kb import pose` imports the module kb.pose; `from kb.model import X` kb.model.
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for target in targets:
            if target:
                found.setdefault((target, node.lineno), Import(target, node.lineno, id(node) in top))
    return tuple(found.values())


def _room(module: str) -> str:
    return module.split(".")[0]


def _allowed(room: str, target: str) -> bool:
    if _room(target) == room or _room(target) in RULES[room]:
        return True
    return any(target == m or target.startswith(m + ".") for m in ALLOWED_MODULES.get(room, ()))


def violations(module: str) -> list[str]:
    """``module:line imports target`` for each import the room table forbids."""
    room = _room(module)
    forbidden = FORBIDDEN_PACKAGES.get(room, frozenset())
    return [
        f"{module}:{imp.line} imports {imp.target}"
        for imp in imports_of(module)
        if (_room(imp.target) in RULES and not _allowed(room, imp.target)) or _room(imp.target) in forbidden
    ]


@pytest.mark.parametrize("room", ROOMS)
def test_a_room_imports_only_the_rooms_below_it(room: str) -> None:
    modules = [m for m in project_modules() if _room(m) == room]
    assert modules, f"expected modules in {room!r}, got none"
    found = [v for module in modules for v in violations(module)]
    assert found == [], "\n".join(found)


def cycles(room: str) -> list[list[str]]:
    """The import cycles (strongly connected components) of a room's module-level graph."""
    modules = [m for m in project_modules() if _room(m) == room]
    graph = {
        m: sorted({i.target for i in imports_of(m) if i.module_level and i.target in modules and i.target != m})
        for m in modules
    }
    # Tarjan's algorithm; recursion is fine, a room has fewer than a hundred modules.
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in modules:
        if v not in index:
            connect(v)
    return sorted(found)


@pytest.mark.parametrize("room", ROOMS)
def test_a_room_has_no_import_cycles(room: str) -> None:
    assert cycles(room) == []


def test_the_checker_sees_every_kind_of_import() -> None:
    """A relative, a TYPE_CHECKING and a function-local import are all found."""
    tree = ast.parse(
        "from typing import TYPE_CHECKING\n"
        "from . import pose\n"
        "if TYPE_CHECKING:\n"
        "    from queries.engine import Engine\n"
        "def f():\n"
        "    import server.app\n"
    )
    top = _module_level_nodes(tree)
    nodes = [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert [id(n) in top for n in nodes] == [True, True, True, False]
    relative = nodes[1]
    assert isinstance(relative, ast.ImportFrom)
    assert _base("kb.memory", ROOT / "kb" / "memory.py", relative) == "kb"
    assert _base("kb", ROOT / "kb" / "__init__.py", relative) == "kb"
    assert not _allowed("sim", "kb.model") and _allowed("sim", "kb.pose")
    assert not _allowed("kb", "queries.engine") and _allowed("learners", "queries.engine")


def test_the_robot_side_reaches_the_memory_only_over_http() -> None:
    """sim/ imports no project room but kb.pose, and no web framework or Prolog."""
    reached = {i.target for m in project_modules() if _room(m) == "sim" for i in imports_of(m)}
    assert "httpx" in reached
    assert {_room(t) for t in reached} & (set(RULES) - {"sim", "kb"} | FORBIDDEN_PACKAGES["sim"]) == set()
    assert {t for t in reached if _room(t) == "kb"} <= {"kb.pose"}
