"""Grasp plans for complex-shaped objects from the VR demonstrations in the memory."""
from __future__ import annotations

import asyncio
import base64
import binascii
import math
from typing import Annotated, Any, Literal, Optional

import numpy as np
from fastapi import APIRouter, Request
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from kb.errors import InvalidLog
from kb.readers.perception import check_png
from server.dependencies import service_of
from server.errors import ApiError

__all__ = ["router", "PlanRequest", "MAX_BODY_BYTES", "MAX_POINTS", "MAX_IMAGES"]

router = APIRouter(prefix="/api/grasps", tags=["grasps"])

#: Largest request body, bytes (20,000 points as text and a few views fit with room to spare).
MAX_BODY_BYTES = 4 << 20
#: Most points of a request's cloud.
MAX_POINTS = 20_000
#: Most views of a request.
MAX_IMAGES = 8
#: Longest base64 text of one view.
MAX_IMAGE_TEXT = 1 << 20

Finite = Annotated[float, Field(allow_inf_nan=False, ge=-1e4, le=1e4)]


class PlanRequest(BaseModel):
    """The body of ``POST /api/grasps/plan``."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)

    points: list[tuple[Finite, Finite, Finite]] = Field(
        ..., min_length=10, max_length=MAX_POINTS,
        description="The object's segmented cloud `[[x, y, z], ...]`, metres, map frame.")
    images: list[Annotated[str, Field(max_length=MAX_IMAGE_TEXT)]] = Field(
        default_factory=list, max_length=MAX_IMAGES,
        description="Base64 PNG views of the object (64 x 64 crops); the class is recognised from them.")
    cls: Optional[Annotated[str, Field(min_length=1, max_length=100, pattern=r"^[A-Za-z][A-Za-z0-9_]*$")]] = Field(
        None, alias="class", description="The object's class (e.g. `Hammer`); overrides the recognition.")
    start: tuple[Finite, Finite, Finite, Finite, Finite, Finite, Finite] = Field(
        ..., description="The hand's tool frame now `[x, y, z, qx, qy, qz, qw]`, map frame.")
    clusters: int = Field(8, ge=1, le=64, description="K-means clusters per cloud.")
    registration: Literal["clusters", "whole"] = Field("clusters", description="`whole`: the ablation without clusters.")
    motion: Literal["dmp", "line"] = Field("dmp", description="`line`: the straight-line ablation.")
    steps: int = Field(100, ge=2, le=2000, description="Rows of the trajectory.")
    upright: bool = Field(False, description="The object stands on a table (normal map +z) as the demonstrated "
                                             "ones did: registrations that turn it over rank behind upright ones.")
    experience: bool = Field(True, description="The robot's own grasp episodes rank near-tied demonstrations: one "
                                               "whose carried grasps failed more often than they held ranks behind.")


async def _body(request: Request) -> bytes:
    """The request body, refused once it grows past :data:`MAX_BODY_BYTES`."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > MAX_BODY_BYTES:
        raise ApiError(422, "validation", f"expected a body of at most {MAX_BODY_BYTES} bytes, got {int(declared)}")
    chunks, total = [], 0
    async for chunk in request.stream():
        total += len(chunk)
        if total > MAX_BODY_BYTES:
            raise ApiError(422, "validation", f"expected a body of at most {MAX_BODY_BYTES} bytes, got more")
        chunks.append(chunk)
    return b"".join(chunks)


def _parse(body: bytes) -> PlanRequest:
    try:
        return PlanRequest.model_validate_json(body)
    except ValidationError as e:
        errs = e.errors(include_url=False)
        first = errs[0] if errs else {"loc": (), "msg": "invalid body"}
        where = ".".join(str(p) for p in first.get("loc", ()))
        details = [{"loc": list(err.get("loc", ())), "msg": err.get("msg", "")} for err in errs[:20]]
        raise ApiError(422, "validation", f"expected a valid grasp-plan request, got {first['msg']} at {where or 'body'}",
                       details=details) from None


def _views(texts: list[str]) -> list[bytes]:
    out = []
    for k, text in enumerate(texts):
        try:
            data = base64.b64decode(text, validate=True)
        except (binascii.Error, ValueError):
            raise ApiError(422, "validation", f"expected images.{k} as base64, got text that is not") from None
        try:
            check_png(f"images.{k}", data)
        except InvalidLog as e:
            raise ApiError(422, "validation", f"expected images.{k} as a PNG: {e.detail}") from None
        out.append(data)
    return out


# The body is read (size-limited) and validated in the route; its schema is documented here.
@router.post("/plan", openapi_extra={"requestBody": {"required": True, "content": {
    "application/json": {"schema": PlanRequest.model_json_schema(by_alias=True)}}}})
async def plan_grasp(request: Request) -> dict[str, Any]:
    """Plan a grasp of a segmented object cloud from the VR demonstrations in the memory.

    The class comes from `class` or is recognised from `images`; the demonstrations of that class
    are registered onto the cloud (K-means cluster pairs, or `whole`), the best one's grasp pose,
    hand pre-shape and closure are returned with an approach trajectory (`dmp`, or `line`) from
    `start`; among demonstrations that fit near-equally, one whose grasps failed more often than
    they held in the robot's own episodes ranks behind (`experience`). Poses are `[x, y, z, qx, qy, qz, qw]` of the hand's tool frame, map frame; trajectory rows
    `[t, x, y, z, qx, qy, qz, qw]`, t in seconds. Errors are 422 with the usual JSON body.
    """
    service = service_of(request)
    service.check_read()
    req = _parse(await _body(request))
    q = np.asarray(req.start[3:])
    if not math.isfinite(float(np.linalg.norm(q))) or float(np.linalg.norm(q)) < 1e-6:
        raise ApiError(422, "validation", f"expected start with a non-zero quaternion, got {list(req.start[3:])!r}")
    views = _views(req.images)
    if req.cls is None and not views:
        raise ApiError(422, "validation", "expected images to recognise the class from or a class, got neither")
    answers = getattr(service.engine, "shape_grasp", None)
    if answers is None:
        raise ApiError(422, "validation", "expected the shape-grasp learner to be set up, it is not")
    try:
        plan = await asyncio.to_thread(answers.plan, np.asarray(req.points, dtype=float), list(req.start), views,
                                       req.cls, req.clusters, req.registration, req.motion, req.steps, req.upright,
                                       req.experience)
    except ValueError as e:
        raise ApiError(422, "validation", str(e)) from None
    out: dict[str, Any] = plan.as_json()
    return out
