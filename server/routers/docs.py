"""What is not a resource: the predicate documentation, the question library, liveness, the console page."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from fastapi import APIRouter
from fastapi.responses import FileResponse

from server.dependencies import CallerDep, EngineDep, MemoryDep

__all__ = ["router", "STATIC", "QUESTIONS"]

HERE = Path(__file__).resolve().parent.parent
STATIC = HERE / "static"
QUESTIONS = HERE / "questions.yaml"

router = APIRouter()


@router.get("/api/predicates", tags=["docs"])
async def predicates(caller: CallerDep, engine: EngineDep) -> list[dict[str, str]]:
    """The memory's predicates with modes and summaries."""
    caller.check_read()
    rows = await engine.aquery(
        "(kb_predicate(Name/Arity, Modes, Summary) ; kb_parameter(Name/Arity, Modes, Summary)), "
        "format(atom(PI), '~w/~w', [Name, Arity])")
    return [{"name": r["PI"], "modes": r["Modes"], "summary": r["Summary"]} for r in rows]


@router.get("/api/questions", tags=["docs"])
async def questions(caller: CallerDep) -> list[dict[str, Any]]:
    """The natural-language question library with the Prolog of each question."""
    caller.check_read()
    result: list[dict[str, Any]] = yaml.safe_load(QUESTIONS.read_text())["questions"]
    return result


@router.get("/api/health", tags=["docs"])
async def health(memory: MemoryDep) -> dict[str, Any]:
    """Liveness: the number of episodes loaded."""
    return {"status": "ok", "episodes": len(memory.episodes())}


@router.get("/", include_in_schema=False)
async def console() -> FileResponse:
    """The browser console."""
    return FileResponse(STATIC / "index.html")
