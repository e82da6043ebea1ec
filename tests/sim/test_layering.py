"""The robot side reaches the memory over HTTP only: no sim module imports kb, queries, server
or learners (pure pose maths from kb.pose would be allowed, none of these needs it)."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

SIM = Path(__file__).resolve().parents[2] / "sim"


@pytest.mark.parametrize("module", ["executive", "experiments", "specialisation", "robotlog"])
def test_the_module_reaches_the_memory_only_over_http(module: str) -> None:
    roots = set()
    for node in ast.walk(ast.parse((SIM / f"{module}.py").read_text())):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            roots.add(node.module.split(".")[0])
    assert not roots & {"kb", "queries", "server", "learners", "fastapi"}, roots
