"""The openEASE-like HTTP service: query protocol, episode reads and writes, console.

``create_app(settings)`` builds the FastAPI application; ``kb serve`` runs it.
Every Prolog call goes through the engine's one Prolog thread and is awaited,
so the event loop never blocks on Prolog.
"""
from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, AsyncIterator, Optional

import yaml
from fastapi import FastAPI, File, Form, Query, Request, UploadFile
from fastapi.responses import FileResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field

from kb.errors import KBError
from kb.inspect import as_dict, episode_events, episode_objects, episode_scene
from kb.memory import EpisodeInfo, Memory
from kb.settings import Settings
from ontology import short_name
from queries.params import PARAMETERS, SOURCES, amotion_parameter
from server.auth import TokenGuard, load_or_create_token
from server.errors import ApiError, install_error_handlers

__all__ = ["create_app", "QueryRegistry"]

HERE = Path(__file__).resolve().parent
STATIC = HERE / "static"
QUESTIONS = HERE / "questions.yaml"


class QueryBody(BaseModel):
    """A query to open."""

    query: str = Field(..., min_length=1, max_length=20_000, description="A Prolog goal, e.g. `episode(E)`.")
    limit: int = Field(10, ge=1, le=1000, description="Solutions in the first page.")


class NextBody(BaseModel):
    """A request for the next page of an open query."""

    limit: int = Field(10, ge=1, le=1000, description="Solutions in this page.")


@dataclass
class _Open:
    client: str
    last_used: float


class QueryRegistry:
    """Open queries by id, with their client and last use (for the cap and idle closing)."""

    def __init__(self, cap: int, idle: float) -> None:
        self.cap, self.idle = cap, idle
        self.open: dict[int, _Open] = {}

    def count(self, client: str) -> int:
        return sum(1 for q in self.open.values() if q.client == client)

    def expired(self, now: float) -> list[int]:
        return [qid for qid, q in self.open.items() if now - q.last_used > self.idle]


def _labels(values: Any, out: dict[str, str]) -> None:
    if isinstance(values, str):
        if values.startswith(("http://", "https://")):
            out[values] = short_name(values)
    elif isinstance(values, list):
        for v in values:
            _labels(v, out)
    elif isinstance(values, dict):
        for v in values.values():
            _labels(v, out)


def _page_json(page: Any) -> dict[str, Any]:
    labels: dict[str, str] = {}
    _labels(page.solutions, labels)
    return {"id": page.id, "vars": page.vars, "solutions": page.solutions, "more": page.more, "labels": labels}


def _episode_json(info: EpisodeInfo) -> dict[str, Any]:
    return {
        "id": info.id, "iri": info.iri, "short": short_name(info.iri), "generation": info.generation,
        "start": info.start, "end": info.end, "duration": info.duration, "events": info.events,
        "event_types": info.event_types, "triples": info.triples, "samples": info.samples,
        "tracks": info.tracks, "convention": info.convention, "ingested_at": info.ingested_at,
    }


def _pose_arg(name: str, text: Optional[str]) -> Optional[list[float]]:
    """A pose given as ``x,y,z,qx,qy,qz,qw`` in a query string."""
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"expected {name} as 7 comma-separated numbers, got {text!r}") from None


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def create_app(settings: Settings, *, engine: Any = None, announce: Any = print) -> FastAPI:
    """Build the service over the memory in ``settings.data_dir``.

    ``engine`` may be given (tests share one); otherwise one is created at start-up.
    ``announce`` receives the one-time message with a newly generated API token.
    """
    state: dict[str, Any] = {}

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        from queries.engine import Engine

        memory = engine.memory if engine is not None else Memory(settings)
        eng = engine if engine is not None else Engine(memory, settings)
        if eng.learned is None:  # the learned and auto sources answer from `kb learn`'s models
            from learners.answer import LearnedAnswers

            eng.learned = LearnedAnswers(settings.models_path)
        token, created = load_or_create_token(Path(settings.data_dir), settings.api_token)
        if created:
            announce(f"Generated API token (stored in {Path(settings.data_dir) / 'api_token'}): {token}")
        state.update(memory=memory, engine=eng, guard=TokenGuard(token, not _is_loopback(settings.host)),
                     queries=QueryRegistry(settings.max_open_queries_per_client, settings.query_idle_timeout))
        sweeper = asyncio.create_task(_sweep())
        try:
            yield
        finally:
            sweeper.cancel()
            for qid in list(state["queries"].open):
                await eng.aclose_query(qid)
            if engine is None:
                eng.close()

    async def _sweep() -> None:
        while True:
            await asyncio.sleep(min(30.0, settings.query_idle_timeout / 2))
            try:
                await close_idle()
            except Exception as e:  # keep sweeping; one failed close must not end the task
                announce(f"closing idle queries failed: {e}")

    async def close_idle() -> None:
        reg: QueryRegistry = state["queries"]
        for qid in reg.expired(time.monotonic()):
            reg.open.pop(qid, None)
            await state["engine"].aclose_query(qid)

    app = FastAPI(title="episodic-kb", version="0.1.0", lifespan=lifespan,
                  description="An openEASE-like service over an episodic memory of VR demonstrations and robot runs.")
    install_error_handlers(app)
    app.state.kb = state
    app.state.close_idle = close_idle

    def client_of(request: Request) -> str:
        return request.client.host if request.client else "unknown"

    def read_access(request: Request) -> None:
        guard: TokenGuard = state["guard"]
        if guard.reads_need_token:
            guard.check(request)

    def write_access(request: Request) -> None:
        state["guard"].check(request)

    # -- query protocol ----------------------------------------------------------------------
    @app.post("/api/query", tags=["query"])
    async def open_query(body: QueryBody, request: Request) -> dict[str, Any]:
        """Open a query: returns its id, the first `limit` solutions and whether more remain.

        Goals are checked by the sandbox first (403 when rejected) and run under the
        time and inference limits (408 when exceeded). A query without more solutions
        is closed at once.
        """
        read_access(request)
        reg: QueryRegistry = state["queries"]
        client = client_of(request)
        if reg.count(client) >= reg.cap:
            raise ApiError(429, "too_many_queries",
                           f"expected at most {reg.cap} open queries per client, got {reg.count(client) + 1}; "
                           "close one with DELETE /api/query/{id}")
        reg.open[-id(body)] = _Open(client, time.monotonic())  # holds the client's place while Prolog works
        task = asyncio.ensure_future(state["engine"].aopen_query(body.query, body.limit, sandboxed=True))
        try:
            page = await asyncio.shield(task)
        except asyncio.CancelledError:
            # The client went away while Prolog worked: close what it opened once it is done.
            task.add_done_callback(lambda t: t.cancelled() or t.exception() is not None
                                   or not t.result().more or state["engine"].close_query_nowait(t.result().id))
            raise
        finally:
            reg.open.pop(-id(body), None)
        if page.more:
            reg.open[page.id] = _Open(client, time.monotonic())
        return _page_json(page)

    @app.post("/api/query/{qid}/next", tags=["query"])
    async def next_solutions(qid: int, request: Request, body: Optional[NextBody] = None) -> dict[str, Any]:
        """The next page of solutions of an open query."""
        read_access(request)
        reg: QueryRegistry = state["queries"]
        entry = reg.open.get(qid)
        if entry is None or entry.client != client_of(request):
            raise ApiError(404, "unknown_query", f"expected an open query id, got {qid!r}")
        entry.last_used = time.monotonic()
        try:
            page = await state["engine"].anext_solutions(qid, (body or NextBody()).limit)
        except KBError:
            reg.open.pop(qid, None)
            raise
        if not page.more:
            reg.open.pop(qid, None)
        return _page_json(page)

    @app.delete("/api/query/{qid}", tags=["query"], status_code=204)
    async def finish_query(qid: int, request: Request) -> Response:
        """Close an open query and free its resources."""
        read_access(request)
        reg: QueryRegistry = state["queries"]
        entry = reg.open.get(qid)
        if entry is None or entry.client != client_of(request):
            raise ApiError(404, "unknown_query", f"expected an open query id, got {qid!r}")
        reg.open.pop(qid, None)
        await state["engine"].aclose_query(qid)
        return Response(status_code=204)

    # -- episodes ----------------------------------------------------------------------------
    @app.get("/api/episodes", tags=["episodes"])
    async def list_episodes(request: Request) -> list[dict[str, Any]]:
        """All stored episodes with duration and event counts."""
        read_access(request)
        memory: Memory = state["memory"]
        memory.refresh()
        return [_episode_json(i) for i in memory.episodes()]

    @app.get("/api/episodes/{episode}", tags=["episodes"])
    async def get_episode(episode: str, request: Request) -> dict[str, Any]:
        """One episode with its objects (types, dimensions, meshes)."""
        read_access(request)
        memory: Memory = state["memory"]
        info = memory.info(episode)
        objects = await asyncio.to_thread(lambda: episode_objects(memory.graph(info.id), info.iri))
        return {**_episode_json(info), "objects": [as_dict(o) for o in objects]}

    @app.get("/api/episodes/{episode}/events", tags=["episodes"])
    async def get_events(episode: str, request: Request) -> list[dict[str, Any]]:
        """The episode's events for a timeline, by start time."""
        read_access(request)
        memory: Memory = state["memory"]
        info = memory.info(episode)
        events = await asyncio.to_thread(lambda: episode_events(memory.graph(info.id), info.iri))
        return [as_dict(e) for e in events]

    @app.get("/api/episodes/{episode}/scene", tags=["episodes"])
    async def get_scene(episode: str, request: Request,
                        t: float = Query(0.0, description="Seconds since the episode's start.")) -> dict[str, Any]:
        """Every actor's pose at time t (latest sample at or before t) with dimensions and mesh."""
        read_access(request)
        return await asyncio.to_thread(episode_scene, state["memory"], episode, t)

    @app.post("/api/episodes", tags=["episodes"], status_code=201)
    async def upload_episodes(request: Request, files: list[UploadFile] = File(...),
                              convention: str = Form("ros")) -> dict[str, Any]:
        """Upload VR log files (EventData OWL, SemanticMap, RawData JSON) and ingest them. Needs the token."""
        write_access(request)
        from kb.readers import discover, read_episode

        tmp = Path(tempfile.mkdtemp(prefix="kb-upload-"))
        try:
            total = 0
            for f in files:
                name = Path(f.filename or "upload").name
                if not name or name.startswith("."):
                    raise ApiError(422, "validation", f"expected a plain file name, got {f.filename!r}")
                with open(tmp / name, "wb") as out:
                    while chunk := await f.read(1 << 20):
                        total += len(chunk)
                        if total > settings.max_upload_bytes:
                            raise ApiError(413, "too_large", f"expected at most {settings.max_upload_bytes} bytes, got more")
                        out.write(chunk)

            def work() -> list[EpisodeInfo]:
                return [state["memory"].ingest(read_episode(src, convention=convention)) for src in discover([tmp])]

            infos = await asyncio.to_thread(work)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return {"ingested": [_episode_json(i) for i in infos]}

    @app.delete("/api/episodes/{episode}", tags=["episodes"])
    async def delete_episode(episode: str, request: Request) -> dict[str, Any]:
        """Remove an episode. Needs the token."""
        write_access(request)
        info = await asyncio.to_thread(state["memory"].delete, episode)
        return {"deleted": info.id}

    # -- motion parameters -------------------------------------------------------------------
    @app.get("/api/params", tags=["params"])
    async def list_parameters(request: Request) -> dict[str, Any]:
        """The seven motion parameters and the sources they can be answered from."""
        read_access(request)
        return {"parameters": list(PARAMETERS), "sources": list(SOURCES)}

    @app.get("/api/params/{parameter}", tags=["params"])
    async def get_parameter(
        parameter: str, request: Request,
        object_type: str = Query(..., min_length=1, max_length=200, description="Object class, e.g. `bowl` (subclasses included)."),
        environment: str = Query(..., min_length=1, max_length=200, description="The robot's environment (semantic map id), e.g. `robot_similar`."),
        robot: str = Query("pr2", max_length=50, description="Robot body: `pr2` or `boxy`."),
        source: str = Query("vr", description="`vr`, `heuristics`, `learned` or `auto`."),
        batch: Optional[str] = Query(None, max_length=100, description="Only VR episodes of this batch (tag prefix), e.g. `LikeReal`."),
        object_pose: Optional[str] = Query(None, description="The object's pose `x,y,z,qx,qy,qz,qw` (fetching)."),
        target_pose: Optional[str] = Query(None, description="Where the object goes `x,y,z,qx,qy,qz,qw` (placing)."),
        reference_pose: Optional[str] = Query(None, description="Where the reference object (bowl) was put."),
        side: Optional[str] = Query(None, description="Table side the person sits at: `+x`, `-x`, `+y`, `-y`."),
        seed: int = Query(0, description="Seed of the heuristics' sampling."),
        samples: int = Query(10, ge=1, le=1000, description="Number of heuristic samples."),
        base_pose: Optional[str] = Query(None, description="Where the robot stands now `x,y,z,qx,qy,qz,qw` (learned models)."),
        arm: Optional[str] = Query(None, description="The arm to be used or holding the object: `left` or `right` (learned models)."),
        grasp: Optional[str] = Query(None, max_length=50, description="The grasp to be used or held with, e.g. `top` (learned models)."),
    ) -> dict[str, Any]:
        """Ranked candidates for one of the seven motion parameters, poses as `[x,y,z,qx,qy,qz,qw]` in the robot's map."""
        read_access(request)
        try:
            poses = {k: _pose_arg(k, v) for k, v in
                     (("object_pose", object_pose), ("target_pose", target_pose), ("reference_pose", reference_pose),
                      ("base_pose", base_pose))}
            cands = await amotion_parameter(state["engine"], parameter, object_type, environment, robot=robot,
                                            source=source, batch=batch, side=side, seed=seed, samples=samples,
                                            arm=arm, grasp=grasp, **poses)
        except KBError:
            raise
        except ValueError as e:
            raise ApiError(422, "validation", str(e)) from None
        return {"parameter": parameter, "object_type": object_type, "environment": environment, "robot": robot,
                "source": source, "candidates": [c.as_json() for c in cands]}

    # -- documentation -----------------------------------------------------------------------
    @app.get("/api/predicates", tags=["docs"])
    async def predicates(request: Request) -> list[dict[str, str]]:
        """The memory's predicates with modes and summaries."""
        read_access(request)
        rows = await state["engine"].aquery(
            "(kb_predicate(Name/Arity, Modes, Summary) ; kb_parameter(Name/Arity, Modes, Summary)), "
            "format(atom(PI), '~w/~w', [Name, Arity])")
        return [{"name": r["PI"], "modes": r["Modes"], "summary": r["Summary"]} for r in rows]

    @app.get("/api/questions", tags=["docs"])
    async def questions(request: Request) -> list[dict[str, Any]]:
        """The natural-language question library with the Prolog of each question."""
        read_access(request)
        return yaml.safe_load(QUESTIONS.read_text())["questions"]

    @app.get("/api/health", tags=["docs"])
    async def health() -> dict[str, Any]:
        """Liveness: the number of episodes loaded."""
        return {"status": "ok", "episodes": len(state["memory"].episodes())}

    # -- console -----------------------------------------------------------------------------
    @app.get("/", include_in_schema=False)
    async def console() -> FileResponse:
        return FileResponse(STATIC / "index.html")

    app.mount("/static", StaticFiles(directory=STATIC, check_dir=False), name="static")
    return app
