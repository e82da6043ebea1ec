"""An interactive toplevel over the memory, in the manner of SWI-Prolog's.

Type a goal ending in ``.``; after each solution press ``;`` (or space/n) for
the next one or Enter to stop. ``help.`` lists the memory's predicates.
Line editing and history come from GNU readline when available.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Callable, Optional, TextIO

from kb.errors import KBError
from server.format import format_solution

__all__ = ["run_repl", "Repl"]

BANNER = "episodic-kb toplevel: {n} episodes loaded. Goals end with '.'; 'help.' lists predicates; Ctrl-D quits."


class Repl:
    """The toplevel loop, with input and output injectable for tests."""

    def __init__(self, engine: Any, read: Callable[[str], str], write: TextIO) -> None:
        self.engine = engine
        self.read = read
        self.write = write

    def _print(self, text: str) -> None:
        self.write.write(text + "\n")
        self.write.flush()

    def help(self) -> None:
        rows = self.engine.raw("(kb:kb_predicate(PI, Modes, Summary) ; kb_params:kb_parameter(PI, Modes, Summary)), "
                               "with_output_to(string(S), print(PI))")
        width = max(len(_s(r["Modes"])) for r in rows)
        for r in rows:
            self._print(f"  {_s(r['Modes']).ljust(width)}  {_s(r['Summary'])}")

    def read_goal(self) -> Optional[str]:
        lines: list[str] = []
        while True:
            try:
                line = self.read("?- " if not lines else "|    ")
            except EOFError:
                return None
            lines.append(line)
            text = "\n".join(lines).strip()
            if text.endswith(".") and not text.endswith(".."):
                return text
            if not text:
                lines = []

    def run(self) -> None:
        self._print(BANNER.format(n=len(self.engine.memory.episodes())))
        while True:
            goal = self.read_goal()
            if goal is None:
                self._print("")
                return
            if goal.rstrip(". ") in ("halt", "quit", "exit"):
                return
            if goal.rstrip(". ") == "help":
                self.help()
                continue
            self.ask(goal)

    def ask(self, goal: str) -> None:
        try:
            page = self.engine.open_query(goal, 1)
        except KBError as e:
            self._print(f"ERROR: {e}")
            return
        while True:
            if not page.solutions:
                self._print("false.")
                return
            self.write.write(format_solution(page.solutions[0]))
            if not page.more:
                self._print(".")
                return
            try:
                answer = self.read(" ")
            except EOFError:
                answer = ""
            if answer.strip() not in (";", "n", "r", " "):
                self._print(".")
                self.engine.close_query(page.id)
                return
            self._print(" ;")
            try:
                page = self.engine.next_solutions(page.id, 1)
            except KBError as e:
                self._print(f"ERROR: {e}")
                return


def _s(v: Any) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def run_repl(engine: Any, history: Optional[Path] = None) -> None:
    """Run the toplevel on the terminal, with readline editing and a history file."""
    try:
        import readline
    except ImportError:  # pragma: no cover - readline exists on Linux
        readline = None  # type: ignore[assignment]
    if readline is not None and history is not None:
        try:
            readline.read_history_file(str(history))
        except OSError:
            pass
    try:
        Repl(engine, input, sys.stdout).run()
    finally:
        if readline is not None and history is not None:
            try:
                readline.set_history_length(1000)
                readline.write_history_file(str(history))
            except OSError:
                pass
