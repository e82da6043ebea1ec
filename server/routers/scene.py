"""What the console's 3D view draws: an episode's trajectories, the project's meshes and robot bodies."""
from __future__ import annotations

import asyncio
from typing import Any, Optional

from fastapi import APIRouter, Query, Request
from fastapi.responses import FileResponse

from server.dependencies import service_of
from server.errors import ApiError
from server.trajectories import MODEL_FILES, episode_trajectories, model_file, robot_body

__all__ = ["router"]

router = APIRouter(tags=["scene"])
_MEDIA = {".obj": "model/obj", ".urdf": "application/xml"}


@router.get("/api/episodes/{episode}/trajectories")
async def get_trajectories(
    episode: str, request: Request,
    start: Optional[float] = Query(None, description="Seconds since the episode's start; default its first sample."),
    end: Optional[float] = Query(None, description="Seconds since the episode's start; default its last sample."),
) -> dict[str, Any]:
    """Every actor's pose samples in [start, end] (and the one before start), with its kind, dimensions
    and mesh; the kitchen the episode names (`knowrob:performedInMap`) and the robots' bodies. Samples are
    flat: `t` n times, `p` 7·n numbers `[x,y,z,qx,qy,qz,qw]`, metres, map frame."""
    service = service_of(request)
    service.check_read()
    if start is not None and end is not None and end < start:
        raise ApiError(422, "validation", f"expected start <= end, got start={start!r}, end={end!r}")
    return await asyncio.to_thread(episode_trajectories, service.memory, episode, start, end)


@router.get("/api/models/{name}")
async def get_model(name: str, request: Request) -> FileResponse:
    """A mesh (`.obj`, unit bounding box) or robot body (`.urdf`) of the project, by file name."""
    service_of(request).check_read()
    path = model_file(name)
    if path is None:
        raise ApiError(404, "not_found", f"expected one of the model files {sorted(MODEL_FILES)!r}, got {name!r}")
    return FileResponse(path, media_type=_MEDIA[path.suffix], headers={"Cache-Control": "max-age=3600"})


@router.get("/api/robots/{name}")
async def get_robot(name: str, request: Request) -> dict[str, Any]:
    """A robot body's data (`ontology/robots/<name>.json`: footprint, reach ring, torso, …) with its URDF's URL."""
    service_of(request).check_read()
    body = robot_body(name)
    if body is None:
        raise ApiError(404, "not_found", f"expected a robot body such as 'pr2' or 'boxy', got {name!r}")
    return body
