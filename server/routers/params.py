"""The motion parameters: which there are, and ranked candidates for one of them."""
from __future__ import annotations

from typing import Any, Optional

from fastapi import APIRouter, Query, Request

from kb.errors import KBError
from queries.params import FITS, PARAMETERS, SOURCES, amotion_parameter
from server.dependencies import service_of
from server.errors import ApiError

__all__ = ["router"]

router = APIRouter(prefix="/api/params", tags=["params"])


def _pose_arg(name: str, text: Optional[str]) -> Optional[list[float]]:
    """A pose given as ``x,y,z,qx,qy,qz,qw`` in a query string."""
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"expected {name} as 7 comma-separated numbers, got {text!r}") from None


@router.get("")
async def list_parameters(request: Request) -> dict[str, Any]:
    """The seven motion parameters, the sources they can be answered from and the fits."""
    service = service_of(request)
    service.check_read()
    return {"parameters": list(PARAMETERS), "sources": list(SOURCES), "fits": list(FITS)}


@router.get("/{parameter}")
async def get_parameter(
    parameter: str, request: Request,
    object_type: str = Query(..., min_length=1, max_length=200, description="Object class, e.g. `bowl` (subclasses included)."),
    environment: str = Query(..., min_length=1, max_length=200, description="The robot's environment (semantic map id), e.g. `robot_similar`."),
    robot: str = Query("pr2", max_length=50, description="Robot body: `pr2` or `boxy`."),
    source: str = Query("vr", description="`vr`, `heuristics`, `learned` or `auto`."),
    fit: str = Query("robot", description="`robot`: the robot's reach window, arm shift, footprint and reachable "
                                          "placements applied to the candidates; `none`: the source's own."),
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
    service = service_of(request)
    service.check_read()
    try:
        poses = {k: _pose_arg(k, v) for k, v in
                 (("object_pose", object_pose), ("target_pose", target_pose), ("reference_pose", reference_pose),
                  ("base_pose", base_pose))}
        cands = await amotion_parameter(service.engine, parameter, object_type, environment, robot=robot,
                                        source=source, fit=fit, batch=batch, side=side, seed=seed, samples=samples,
                                        arm=arm, grasp=grasp, **poses)
    except KBError:
        raise
    except ValueError as e:
        raise ApiError(422, "validation", str(e)) from None
    return {"parameter": parameter, "object_type": object_type, "environment": environment, "robot": robot,
            "source": source, "fit": fit, "candidates": [c.as_json() for c in cands]}
