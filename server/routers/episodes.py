"""Episodes: list, read (objects, events, scene at a time), upload and ingest, delete."""
from __future__ import annotations

import asyncio
from pathlib import Path
from typing import Any

from fastapi import APIRouter, File, Form, Query, Request, UploadFile
from fastapi.responses import Response

from kb.inspect import as_dict, episode_events, episode_objects, episode_scene
from kb.memory import EpisodeInfo
from ontology import short_name
from server.dependencies import negotiate, service_of
from server.errors import ApiError

__all__ = ["router"]

router = APIRouter(prefix="/api/episodes", tags=["episodes"])


def _episode_json(info: EpisodeInfo) -> dict[str, Any]:
    return {
        "id": info.id, "iri": info.iri, "short": short_name(info.iri), "generation": info.generation,
        "start": info.start, "end": info.end, "duration": info.duration, "events": info.events,
        "event_types": info.event_types, "triples": info.triples, "samples": info.samples,
        "tracks": info.tracks, "convention": info.convention, "ingested_at": info.ingested_at,
    }


@router.get("")
async def list_episodes(request: Request) -> list[dict[str, Any]]:
    """All stored episodes with duration and event counts."""
    service = service_of(request)
    service.check_read()
    service.memory.refresh()
    return [_episode_json(i) for i in service.memory.episodes()]


@router.get("/{episode}")
async def get_episode(episode: str, request: Request) -> dict[str, Any]:
    """One episode with its objects (types, dimensions, meshes)."""
    service = service_of(request)
    service.check_read()
    memory = service.memory
    info = memory.info(episode)
    objects = await asyncio.to_thread(lambda: episode_objects(memory.graph(info.id), info.iri))
    return {**_episode_json(info), "objects": [as_dict(o) for o in objects]}


@router.get("/{episode}/events")
async def get_events(episode: str, request: Request) -> list[dict[str, Any]]:
    """The episode's events for a timeline, by start time."""
    service = service_of(request)
    service.check_read()
    memory = service.memory
    info = memory.info(episode)
    events = await asyncio.to_thread(lambda: episode_events(memory.graph(info.id), info.iri))
    return [as_dict(e) for e in events]


@router.get("/{episode}/scene")
async def get_scene(episode: str, request: Request,
                    t: float = Query(0.0, description="Seconds since the episode's start.")) -> dict[str, Any]:
    """Every actor's pose at time t (latest sample at or before t) with dimensions and mesh."""
    service = service_of(request)
    service.check_read()
    return await asyncio.to_thread(episode_scene, service.memory, episode, t)


@router.get("/{episode}/graph")
async def get_graph(episode: str, request: Request) -> Response:
    """The episode's graph, by `Accept`: text/turtle (default), application/trig, application/n-quads
    or application/ld+json; 406 for anything else."""
    from kb.export import GRAPH_EXPORTS, export_graph

    service = service_of(request)
    service.check_read()
    offered = dict(GRAPH_EXPORTS)
    accept = request.headers.get("accept")
    fmt = negotiate(accept, offered, aliases={m: n for n, m in offered.items()})
    if fmt is None:
        raise ApiError(406, "not_acceptable", f"expected an Accept header among {sorted(offered.values())!r}, "
                                              f"got {accept!r}")
    info = service.memory.info(episode)
    body = await asyncio.to_thread(export_graph, service.memory, info.id, fmt)
    return Response(body, media_type=offered[fmt], headers={"Vary": "Accept"})


#: Folders a relative upload name may have (a NEEM is ``<neem>/<collection>/roslog/<file>``).
MAX_UPLOAD_DEPTH = 8


def _upload_path(filename: str | None, into: Path) -> Path:
    """Where upload ``filename`` goes below ``into``: a plain name, or a relative path of plain names
    (``neem/tf/roslog/tf.bson``, so a NEEM's or an exported directory's layout survives); 422 otherwise."""
    parts = (filename or "upload").replace("\\", "/").split("/")
    if (len(parts) > MAX_UPLOAD_DEPTH + 1 or filename is None
            or any(not part or part.startswith(".") for part in parts)):
        raise ApiError(422, "validation", "expected a plain file name or a relative path of plain names "
                       f"(at most {MAX_UPLOAD_DEPTH} folders, none empty or starting with '.'), got {filename!r}")
    return into.joinpath(*parts)


async def _save_uploads(files: list[UploadFile], into: Path, max_bytes: int) -> None:
    """Write the uploaded files into ``into`` (relative paths kept); 422 for a name that is not a plain
    file name or relative path, or a name given twice; 413 once they exceed ``max_bytes`` together."""
    total = 0
    for f in files:
        path = _upload_path(f.filename, into)
        if path.exists():
            raise ApiError(422, "validation", f"expected each file once, got {f.filename!r} twice")
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "wb") as out:
            while chunk := await f.read(1 << 20):
                total += len(chunk)
                if total > max_bytes:
                    raise ApiError(413, "too_large", f"expected at most {max_bytes} bytes, got more")
                out.write(chunk)


@router.post("", status_code=201)
async def upload_episodes(request: Request, files: list[UploadFile] = File(...),
                          convention: str = Form("ros")) -> dict[str, Any]:
    """Upload log files and ingest them. Needs the token.

    The files are VR logs (EventData OWL, SemanticMap, RawData JSON), a KnowRob-2 NEEM (its
    mongodump files, each named by its relative path: `neem/tf/roslog/tf.bson`) or an
    exported episode directory (`graph.trig`, `episode.json`, `poses.csv`). A malformed
    file is a 422 `invalid_log` naming the file and the position.
    """
    service = service_of(request)
    service.check_write()
    memory = service.memory
    from kb.readers import discover, read_episode

    # Staged inside the data dir: a kill leaves it to the memory's next open, which removes it.
    with memory.staging() as tmp:
        await _save_uploads(files, tmp, service.settings.max_upload_bytes)

        def work() -> list[EpisodeInfo]:
            return [memory.ingest(read_episode(src, convention=convention)) for src in discover([tmp])]

        infos = await asyncio.to_thread(work)
    return {"ingested": [_episode_json(i) for i in infos]}


@router.delete("/{episode}")
async def delete_episode(episode: str, request: Request) -> dict[str, Any]:
    """Remove an episode. Needs the token."""
    service = service_of(request)
    service.check_write()
    info = await asyncio.to_thread(service.memory.delete, episode)
    return {"deleted": info.id}
