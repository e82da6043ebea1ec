"""Grasp motions predicted from teleoperation demonstrations: generate a motion or the next postures.

A frame is 147 numbers: the humanoid's 20 parts' poses, then the box's, each
`[x, y, z, qx, qy, qz, qw]` (metres, map), at `hz` frames per second (the answer says). Methods: `lstm` (the
predictive model in the model store, trained by `kb experiment run PredictiveGrasp`),
`replay` (the nearest training demonstration) and `dmp` (a DMP of it, moved to the box).
"""
from __future__ import annotations

import asyncio
import math
import threading
from pathlib import Path
from typing import Any, Literal, Optional

from fastapi import APIRouter, Request
from pydantic import BaseModel, ConfigDict, Field, field_validator

from server.dependencies import service_of
from server.errors import ApiError

__all__ = ["router", "GenerateRequest", "NextRequest"]

router = APIRouter(prefix="/api/motions", tags=["motions"])

_FRAME = 147
_lock = threading.Lock()
_cache: dict[tuple[str, Any], Any] = {}


def _finite(values: list[float], name: str) -> list[float]:
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"expected {name} of finite numbers, got {values!r}")
    return values


class GenerateRequest(BaseModel):
    """A whole motion for a box standing at `box_pose`."""

    model_config = ConfigDict(extra="forbid")
    box_pose: list[float] = Field(..., min_length=7, max_length=7, description="The box `[x,y,z,qx,qy,qz,qw]`, map.")
    approach: Literal["above", "above-right", "above-left"] = Field(..., description="The approach direction.")
    method: Literal["lstm", "replay", "dmp"] = Field("lstm", description="Which generator answers.")
    steps: Optional[int] = Field(None, ge=1, le=400, description="Frames after the start (lstm; default the model's length).")

    @field_validator("box_pose")
    @classmethod
    def _pose(cls, v: list[float]) -> list[float]:
        return _finite(v, "box_pose")


class NextRequest(BaseModel):
    """The next postures from the current frame (the lstm model, closed loop)."""

    model_config = ConfigDict(extra="forbid")
    frame: list[float] = Field(..., min_length=_FRAME, max_length=_FRAME, description="The current 147-value frame.")
    approach: Literal["above", "above-right", "above-left"]
    steps: int = Field(1, ge=1, le=400, description="How many frames to predict.")
    time: float = Field(0.0, ge=0.0, le=60.0, description="Seconds since the motion started (the model's clock).")

    @field_validator("frame")
    @classmethod
    def _frame(cls, v: list[float]) -> list[float]:
        return _finite(v, "frame")


def _model(models: Path) -> Any:
    from learners.motion.store import DEFAULT_KEY, load_motion_model
    from learners.store import MOTION_KIND, ModelStore

    store = ModelStore(models)
    path = store.path(MOTION_KIND, DEFAULT_KEY)
    stamp = path.stat().st_mtime_ns if path.exists() else None
    with _lock:
        key = ("model", (str(path), stamp))
        if key not in _cache:
            _cache[key] = load_motion_model(store)
        return _cache[key]


def _demos(engine: Any, episodes: tuple[str, ...]) -> Any:
    from learners.motion.dataset import read_demonstrations

    with _lock:
        key = ("demos", (id(engine), engine.memory.generation if hasattr(engine.memory, "generation") else None))
        if key not in _cache:
            _cache[key] = read_demonstrations(engine)
        demos = _cache[key]
    return [d for d in demos if d.tag in set(episodes)] if episodes else demos


def _generate(models: Path, engine: Any, body: GenerateRequest) -> tuple[int, list[list[float]]]:
    from learners.motion import baselines
    from learners.motion.dataset import FRAME_HZ

    model = _model(models)
    if body.method == "lstm":
        frames = model.generate(body.box_pose, body.approach, steps=body.steps)
        hz = FRAME_HZ // model.config.stride
    else:
        fn = baselines.replay if body.method == "replay" else baselines.dmp
        frames, hz = fn(_demos(engine, model.episodes), body.box_pose, body.approach), FRAME_HZ
    return hz, [[float(v) for v in row] for row in frames]


def _errors(fn: Any, *args: Any) -> Any:
    from learners.errors import NoModel

    try:
        return fn(*args)
    except NoModel as e:
        raise ApiError(404, "no_model", f"expected a trained motion model, got none: {e}") from None
    except ValueError as e:
        raise ApiError(422, "validation", str(e)) from None


@router.post("/generate")
async def generate(body: GenerateRequest, request: Request) -> dict[str, Any]:
    """A whole grasp motion for the box at `box_pose`: frames at 20 Hz, the first one the start posture."""
    service = service_of(request)
    service.check_read()
    hz, frames = await asyncio.to_thread(_errors, _generate, service.settings.models_path, service.engine, body)
    return {"method": body.method, "approach": body.approach, "hz": hz, "frames": frames}


@router.post("/next")
async def next_postures(body: NextRequest, request: Request) -> dict[str, Any]:
    """The next `steps` frames predicted from `frame` (closed loop), for a simulator that asks as it goes."""
    service = service_of(request)
    service.check_read()

    def run() -> tuple[int, list[list[float]]]:
        from learners.motion.dataset import FRAME_HZ

        model = _model(service.settings.models_path)
        box = body.frame[_FRAME - 7:]
        out = model.generate(box, body.approach, start=body.frame, steps=body.steps, time=body.time)
        return FRAME_HZ // model.config.stride, [[float(v) for v in row] for row in out[1:]]

    hz, frames = await asyncio.to_thread(_errors, run)
    return {"approach": body.approach, "hz": hz, "frames": frames}


@router.get("/models")
async def list_models(request: Request) -> dict[str, Any]:
    """The stored motion models with their metadata."""
    from learners.store import MOTION_KIND, ModelStore

    service = service_of(request)
    service.check_read()
    infos = ModelStore(service.settings.models_path).list(MOTION_KIND)
    return {"models": [{"kind": i.kind, "key": i.key, "version": i.version, "trained_at": i.trained_at,
                        "episodes": len(i.episodes), "counts": i.counts} for i in infos]}
