"""What the robot asks the service and what it gets: one :class:`Decision` per asked
parameter, one :class:`RunResult` per transported object.

The robot asks for every motion parameter over HTTP only (``GET /api/params/{parameter}``);
each comes as a ranked list of candidates. Poses are ``[x, y, z, qx, qy, qz, qw]``, metres,
in the kitchen's map frame. The ``client`` is any ``httpx.Client``-like object with a base
URL (an ``httpx.Client(base_url=...)`` or a ``fastapi.testclient.TestClient``).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import httpx

from sim.robot.actions import FAILURE_KINDS

__all__ = ["FAILURE_KINDS", "MIXES", "PHASES", "Decision", "RunResult", "ask", "parameter_source"]

#: The phases of a transporting action, in order.
PHASES = ("search", "fetch", "deliver")

#: The per-parameter ablations: a source name that asks the VR demonstrations for the listed
#: parameters and the heuristics for all others (where to stand; which grasp and arm; where
#: to put the object).
MIXES: dict[str, tuple[str, ...]] = {
    "vr-bases": ("base_location_for_perceiving", "base_location_for_grasping", "base_location_for_placing"),
    "vr-grasps": ("grasp", "arm"),
    "vr-placements": ("object_placement_location",),
}


def parameter_source(source: str, parameter: str) -> str:
    """The source the service is asked for ``parameter``: ``source`` itself, or for a mix of
    :data:`MIXES` ``vr`` for its parameters and ``heuristics`` for the others."""
    mix = MIXES.get(source)
    if mix is None:
        return source
    return "vr" if parameter in mix else "heuristics"


@dataclass
class Decision:
    """One asked parameter: what was asked, the candidates received, which ones were tried.

    Attributes
    ----------
    parameter : e.g. ``"grasp"``.
    phase : ``"search"``, ``"fetch"`` or ``"deliver"``.
    query : the query-string options sent (poses as ``x,y,z,...`` text).
    candidates : the answer's candidates as received (``rank``, ``value``, ``score``, ``evidence``).
    tried : indices into ``candidates`` that were acted on, in order.
    chosen : index of the candidate that led to success, or None.
    error : the service's error text when it did not answer, else None.
    """

    parameter: str
    phase: str
    query: dict[str, Any]
    candidates: list[dict[str, Any]]
    tried: list[int] = field(default_factory=list)
    chosen: int | None = None
    error: str | None = None

    @property
    def chosen_value(self) -> Any:
        """The chosen candidate's value, or None."""
        return None if self.chosen is None else self.candidates[self.chosen]["value"]


@dataclass
class RunResult:
    """The outcome of transporting one object.

    Attributes
    ----------
    object_name, object_type : the world's name (``"bowl"``) and the type asked for (``"bowl"``).
    success : the object stands at its chosen placement.
    failures : recoverable failures by kind (``perception``, ``navigation``, ``manipulation``).
    failure_reasons : ``(kind, parameter, reason)`` of every recoverable failure, in order.
    non_recoverable : the phase that ran out of candidates (``search``/``fetch``/``deliver``), or None.
    reason : one sentence on why that phase failed, else None.
    retries : recoverable failures that were followed by another attempt (a next
        candidate or combination); equals the failure count on success, and is one
        less when the phase gave up right after a failure.
    wall_time : seconds of wall-clock time of the run.
    log : every asked parameter (:class:`Decision`), in order.
    final_pose : the object's pose at the end, metres, map.
    support : name of the furniture it stands on at the end, or None.
    phase_times : seconds per phase reached.
    warnings : things that went wrong after success (arms not parked).
    episode : the robot episode the run was logged in, or None.
    """

    object_name: str
    object_type: str
    success: bool = False
    failures: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FAILURE_KINDS, 0))
    failure_reasons: list[tuple[str, str, str]] = field(default_factory=list)
    non_recoverable: str | None = None
    reason: str | None = None
    retries: int = 0
    wall_time: float = 0.0
    log: list[Decision] = field(default_factory=list)
    final_pose: list[float] | None = None
    support: str | None = None
    phase_times: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    episode: str | None = None

    @property
    def failure_count(self) -> int:
        """All recoverable failures."""
        return sum(self.failures.values())

    def asked(self) -> list[str]:
        """The parameters asked, in order (with repeats)."""
        return [d.parameter for d in self.log]

    def summary(self) -> dict[str, Any]:
        """A JSON-friendly digest (no candidate lists)."""
        return {"object": self.object_name, "success": self.success, "failures": dict(self.failures),
                "non_recoverable": self.non_recoverable, "reason": self.reason, "retries": self.retries,
                "wall_time": round(self.wall_time, 3), "asked": len(self.log), "support": self.support}


def _pose_text(pose: Sequence[float]) -> str:
    return ",".join(repr(float(v)) for v in pose)


def ask(client: Any, parameter: str, *, object_type: str, environment: str, robot: str, source: str,
        fit: str = "robot", batch: str | None = None, seed: int = 0, object_pose: Sequence[float] | None = None,
        target_pose: Sequence[float] | None = None, reference_pose: Sequence[float] | None = None,
        base_pose: Sequence[float] | None = None, arm: str | None = None, grasp: str | None = None,
        phase: str = "") -> Decision:
    """Ask the service for one motion parameter; returns the :class:`Decision` with its candidates.

    ``base_pose`` (where the robot stands), ``arm`` and ``grasp`` are sent for the learned
    models, which condition on them. ``source`` may be a mix of :data:`MIXES`
    (:func:`parameter_source` gives what is sent); ``fit`` is ``robot`` or ``none``.

    An HTTP error or a malformed answer gives a Decision with no candidates and ``error`` set
    (the caller treats it as "no candidates").
    """
    query: dict[str, Any] = {"object_type": object_type, "environment": environment, "robot": robot,
                             "source": parameter_source(source, parameter), "fit": fit, "seed": seed}
    if batch is not None:
        query["batch"] = batch
    for key, pose in (("object_pose", object_pose), ("target_pose", target_pose), ("reference_pose", reference_pose),
                      ("base_pose", base_pose)):
        if pose is not None:
            query[key] = _pose_text(pose)
    for key, name in (("arm", arm), ("grasp", grasp)):
        if name is not None:
            query[key] = name
    try:
        resp = client.get(f"/api/params/{parameter}", params=query)
    except httpx.HTTPError as e:  # transport errors: the robot cannot get the parameter
        return Decision(parameter, phase, query, [], error=f"{type(e).__name__}: {e}")
    if resp.status_code != 200:
        return Decision(parameter, phase, query, [], error=f"HTTP {resp.status_code}: {resp.text[:300]}")
    try:
        cands = resp.json()["candidates"]
        if not isinstance(cands, list):
            raise TypeError("candidates is not a list")
    except (ValueError, KeyError, TypeError) as e:
        return Decision(parameter, phase, query, [], error=f"malformed answer: {e}")
    return Decision(parameter, phase, query, cands)
