"""What is not a resource: the predicate documentation, the question library, liveness, the console
page and the API's Swagger UI (served from the vendored copy, so /docs works offline)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from fastapi import APIRouter, Request
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse

from server.dependencies import service_of

__all__ = ["router", "STATIC", "QUESTIONS"]

HERE = Path(__file__).resolve().parent.parent
STATIC = HERE / "static"
QUESTIONS = HERE / "questions.yaml"

router = APIRouter()


@router.get("/api/predicates", tags=["docs"])
async def predicates(request: Request) -> list[dict[str, str]]:
    """The memory's predicates with modes and summaries."""
    service = service_of(request)
    service.check_read()
    rows = await service.engine.aquery(
        "(kb_predicate(Name/Arity, Modes, Summary) ; kb_parameter(Name/Arity, Modes, Summary)), "
        "format(atom(PI), '~w/~w', [Name, Arity])")
    return [{"name": r["PI"], "modes": r["Modes"], "summary": r["Summary"]} for r in rows]


@router.get("/api/questions", tags=["docs"])
async def questions(request: Request) -> list[dict[str, Any]]:
    """The natural-language question library with the Prolog of each question."""
    service = service_of(request)
    service.check_read()
    result: list[dict[str, Any]] = yaml.safe_load(QUESTIONS.read_text())["questions"]
    return result


@router.get("/api/health", tags=["docs"])
async def health(request: Request) -> dict[str, Any]:
    """Liveness: the number of episodes loaded."""
    service = service_of(request)
    return {"status": "ok", "episodes": len(service.memory.episodes())}


@router.get("/", include_in_schema=False)
async def console() -> FileResponse:
    """The browser console."""
    return FileResponse(STATIC / "index.html")


SWAGGER = "/static/vendor/swagger-ui"


@router.get("/docs", include_in_schema=False)
async def swagger_ui() -> HTMLResponse:
    """The API's interactive documentation, with Swagger UI from ``static/vendor`` (no CDN)."""
    return get_swagger_ui_html(
        openapi_url="/openapi.json", title="episodic-kb API", swagger_js_url=f"{SWAGGER}/swagger-ui-bundle.js",
        swagger_css_url=f"{SWAGGER}/swagger-ui.css", swagger_favicon_url=f"{SWAGGER}/favicon-32x32.png",
        swagger_ui_parameters={"validatorUrl": None, "deepLinking": True})
