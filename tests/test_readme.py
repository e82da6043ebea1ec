"""The README's example runs as written and prints what it shows."""
from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.prolog


def _example_commands() -> list[tuple[str, list[str]]]:
    """(command, lines it is shown to print) for each `$ kb …` line of the README's Example."""
    text = (ROOT / "README.md").read_text()
    block = text.split("## Example", 1)[1].split("```console", 1)[1].split("```", 1)[0]
    out: list[tuple[str, list[str]]] = []
    for line in block.strip().splitlines():
        if line.startswith("$ "):
            out.append((line[2:].split("  #")[0].strip(), []))
        elif out and line.strip() and line.strip() != "...":
            out[-1][1].append(line)
    return out


def test_readme_example(tmp_path: Path) -> None:
    commands = _example_commands()
    assert [c.split()[3] for c, _ in commands] == ["ingest", "episodes", "query", "query", "compact", "repl"]
    kb = Path(sys.executable).with_name("kb")
    for command, shown in commands:
        argv = shlex.split(command.replace("kb-data", str(tmp_path / "kb-data")))
        assert argv[0] == "kb"
        proc = subprocess.run([str(kb), *argv[1:]], cwd=ROOT, capture_output=True, text=True,
                              input="help.\nhalt.\n", timeout=120)
        assert proc.returncode == 0, (command, proc.stderr)
        for line in shown:
            if line.startswith("["):  # JSON shown shortened with "..."
                assert proc.stdout.startswith(line.split("...")[0]), (command, proc.stdout[:300])
            else:
                assert line in proc.stdout, (command, line, proc.stdout[:500])
    assert re.search(r"actor_pose\(\+Episode, \+Actor, \+Time, -Pose\)", proc.stdout)
