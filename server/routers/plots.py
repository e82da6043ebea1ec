"""Plots: an episode's statistics drawn on request, and the committed experiment figures under ``results/``."""
from __future__ import annotations

import asyncio
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import FileResponse, Response

from kb.inspect import actor_kind, as_dict, episode_events, episode_objects
from kb.memory import Memory
from server.dependencies import service_of
from server.errors import ApiError

__all__ = ["router", "RESULTS", "PNG_HEADERS", "result_figures"]

#: The repository's results directory (absent in an installed package: then nothing is listed).
RESULTS = Path(__file__).resolve().parents[2] / "results"
#: Headers of every image: nothing in it runs, and browsers do not guess another type.
PNG_HEADERS = {"X-Content-Type-Options": "nosniff", "Content-Security-Policy": "default-src 'none'",
               "Cache-Control": "no-cache"}

router = APIRouter(prefix="/api/plots", tags=["plots"])

_EPISODE_PLOTS = {
    "events": "Events by type over time",
    "hand-speed": "Hand speed",
}


def _hand_tracks(memory: Memory, episode: str) -> dict[str, Any]:
    """The hands' sample times and positions (metres, map frame) by track name."""
    info = memory.info(episode)
    table = memory.poses(info.id)
    objects = {o.name: o for o in episode_objects(memory.graph(info.id), info.iri)}
    hands = {}
    for name in table.actors():
        obj = objects.get(name)
        if actor_kind(name, obj.types if obj else []) == "hand":
            times, poses = table.samples(name)
            if len(times) > 1:
                hands[name] = (times, poses[:, :3])
    return hands


#: pyplot is not thread-safe: one figure is drawn at a time; the last few PNGs are kept.
_DRAWING = threading.Lock()
_CACHE: OrderedDict[tuple[str, float, str], bytes] = OrderedDict()
_CACHE_SIZE = 16


def _render(memory: Memory, episode: str, name: str) -> bytes:
    """The PNG of plot ``name`` of ``episode``, drawn once per ingested version of the episode."""
    info = memory.info(episode)
    key = (info.id, info.ingested_at, name)
    with _DRAWING:
        if key not in _CACHE:
            _CACHE[key] = _draw(memory, info.id, name)
            while len(_CACHE) > _CACHE_SIZE:
                _CACHE.popitem(last=False)
        _CACHE.move_to_end(key)
        return _CACHE[key]


def _draw(memory: Memory, episode: str, name: str) -> bytes:
    from server import plots  # matplotlib is imported when a figure is first drawn

    info = memory.info(episode)
    if name == "events":
        events = [as_dict(e) for e in episode_events(memory.graph(info.id), info.iri)]
        return plots.events_over_time_png(events, 0.0, info.duration, f"{info.id}: {len(events)} events by type")
    hands = _hand_tracks(memory, episode)
    if not hands:
        raise ApiError(404, "no_hand_poses", f"expected pose samples of a hand in episode {info.id!r}, got none")
    return plots.hand_speed_png(hands, f"{info.id}: speed of the hands")


@router.get("/episodes/{episode}")
async def episode_plots(episode: str, request: Request) -> dict[str, Any]:
    """The plots of one episode: name, title, image URL and whether the episode has the data for it."""
    service = service_of(request)
    service.check_read()
    info = service.memory.info(episode)
    has_hands = bool(await asyncio.to_thread(_hand_tracks, service.memory, info.id)) if info.samples else False
    available = {"events": info.events > 0, "hand-speed": has_hands}
    return {"episode": info.id, "plots": [
        {"name": name, "title": title, "url": f"/api/plots/episodes/{info.id}/{name}.png", "available": available[name]}
        for name, title in _EPISODE_PLOTS.items()]}


@router.get("/episodes/{episode}/{name}.png")
async def episode_plot(episode: str, name: str, request: Request) -> Response:
    """One plot of an episode as a PNG (`events`, `hand-speed`)."""
    service = service_of(request)
    service.check_read()
    if name not in _EPISODE_PLOTS:
        raise ApiError(404, "unknown_plot", f"expected one of {sorted(_EPISODE_PLOTS)}, got {name!r}")
    png = await asyncio.to_thread(_render, service.memory, episode, name)
    return Response(png, media_type="image/png", headers=PNG_HEADERS)


def result_figures(root: Path = RESULTS) -> list[str]:
    """The PNG files under ``root`` as paths relative to it, sorted (symbolic links are left out)."""
    if not root.is_dir():
        return []
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*.png")
                  if p.is_file() and not p.is_symlink() and root in p.resolve().parents)


@router.get("/results")
async def results(request: Request) -> list[dict[str, str]]:
    """The experiment figures committed under `results/`: path, title and image URL."""
    service = service_of(request)
    service.check_read()
    return [{"path": p, "title": Path(p).stem, "url": f"/api/plots/results/{p}"}
            for p in await asyncio.to_thread(result_figures)]


@router.get("/results/{path:path}")
async def result_figure(path: str, request: Request) -> FileResponse:
    """One figure under `results/`; only the listed PNG files are served."""
    service = service_of(request)
    service.check_read()
    if path not in await asyncio.to_thread(result_figures):
        raise ApiError(404, "unknown_figure", f"expected a PNG listed by GET /api/plots/results, got {path!r}")
    return FileResponse(RESULTS / path, media_type="image/png", headers=PNG_HEADERS)
