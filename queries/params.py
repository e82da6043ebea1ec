"""The seven motion parameters from Python: one call of ``motion_parameter/4`` per question.

The answers are computed in Prolog (``queries/params.pl`` and the modules of
``queries/params/``); this module builds the goal from typed arguments (so no user text is ever
spliced into Prolog source) and turns the ranked ``candidate(Value, Score, Evidence)`` terms
into :class:`Candidate` objects. The list of the parameters is read from
``queries/params/parameters.json``, the file Prolog reads too.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Sequence, Union

from kb.errors import QueryError
from queries import _plterm as pt

if TYPE_CHECKING:  # the CLI imports this module for its help text: no engine (pyswip, numpy) then
    from queries.engine import Engine

__all__ = ["FITS", "GRASPS", "PARAMETERS", "PARAMETER_INFO", "SOURCES", "Candidate", "ParameterInfo",
           "motion_parameter", "amotion_parameter", "parameter_goal"]

#: The file that lists the parameters for Prolog, Python and the CLI.
PARAMETERS_FILE = Path(__file__).resolve().parent / "params" / "parameters.json"


@dataclass(frozen=True)
class ParameterInfo:
    """One motion parameter as ``queries/params/parameters.json`` describes it.

    Attributes
    ----------
    name : str
        The parameter, e.g. ``"base_location_for_grasping"``.
    phase : str
        The part of a transporting action that needs it: ``"search"``, ``"fetch"`` or
        ``"deliver"``.
    robot : bool
        Whether its predicate takes the robot (the base locations).
    summary : str
        One line for help texts.
    """

    name: str
    phase: str
    robot: bool
    summary: str


def _read_parameters(path: Path) -> tuple[ParameterInfo, ...]:
    rows = json.loads(path.read_text(encoding="utf-8"))
    return tuple(ParameterInfo(name=r["name"], phase=r["phase"], robot=bool(r["robot"]), summary=r["summary"])
                 for r in rows)


#: The seven parameters with their phase, robot flag and summary, in the order a transporting
#: action needs them.
PARAMETER_INFO = _read_parameters(PARAMETERS_FILE)
#: The seven parameters' names, in the same order.
PARAMETERS = tuple(p.name for p in PARAMETER_INFO)
#: Where answers come from.
SOURCES = ("vr", "heuristics", "learned", "auto")
#: Whether the robot's body is applied to the candidates (``queries/params/robot_fit.pl``):
#: ``robot`` (the default) or ``none``.
FITS = ("robot", "none")
#: Grasp names (the object's sides; ``handle`` is the cup's right side).
GRASPS = ("top", "bottom", "front", "back", "left-side", "right-side", "handle")

Value = Union[str, list[float]]


@dataclass(frozen=True)
class Candidate:
    """One ranked answer.

    Attributes
    ----------
    rank : int
        1 for the best.
    value : list of float or str
        A pose ``[x, y, z, qx, qy, qz, qw]`` (metres, the environment's map frame) or a
        name (``"top"``, ``"right"``).
    score : float
        In (0, 1]; higher is better.
    evidence : str or dict
        The episode tag a pose comes from, ``{"demonstrations": N}`` for counts, or
        ``"heuristic"``.
    """

    rank: int
    value: Value
    score: float
    evidence: Union[str, dict[str, int]]

    def as_json(self) -> dict[str, Any]:
        """The JSON object the HTTP API returns for this candidate."""
        return {"rank": self.rank, "value": self.value, "score": self.score, "evidence": self.evidence}


def _pose(name: str, pose: Optional[Sequence[float]]) -> str:
    if pose is None:
        return ""
    values = [float(v) for v in pose]
    if len(values) != 7 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"expected {name} as 7 finite numbers [x, y, z, qx, qy, qz, qw], got {list(pose)!r}")
    return f"{name}([{', '.join(pt.number(v) for v in values)}])"


def parameter_goal(parameter: str, object_type: str, environment: str, *, robot: str = "pr2",
                   source: str = "vr", fit: str = "robot", batch: Optional[str] = None, object_pose: Optional[Sequence[float]] = None,
                   target_pose: Optional[Sequence[float]] = None, reference_pose: Optional[Sequence[float]] = None,
                   side: Optional[str] = None, lookback: Optional[float] = None, seed: int = 0,
                   samples: int = 10, base_pose: Optional[Sequence[float]] = None, arm: Optional[str] = None,
                   grasp: Optional[str] = None) -> str:
    """The Prolog goal ``motion_parameter(P, Type, Options, Candidates)`` for typed arguments.

    Raises
    ------
    ValueError
        An unknown parameter, source or fit, a pose that is not 7 finite numbers, a bad side,
        arm or grasp name.

    ``base_pose`` is where the robot stands now, ``arm`` and ``grasp`` the ones it will use
    (or holds the object with); the learned models condition on them, the other sources
    ignore them. ``fit`` is ``robot`` (the robot's reach window, arm shift, footprint and
    reachable placements applied to the candidates) or ``none`` (the source's own).
    """
    if parameter not in PARAMETERS:
        raise ValueError(f"expected a parameter among {', '.join(PARAMETERS)}, got {parameter!r}")
    if source not in SOURCES:
        raise ValueError(f"expected a source among {', '.join(SOURCES)}, got {source!r}")
    if fit not in FITS:
        raise ValueError(f"expected fit among {', '.join(FITS)}, got {fit!r}")
    if side is not None and side not in ("+x", "-x", "+y", "-y"):
        raise ValueError(f"expected side among '+x', '-x', '+y', '-y', got {side!r}")
    if arm is not None and arm not in ("left", "right"):
        raise ValueError(f"expected arm 'left' or 'right', got {arm!r}")
    if grasp is not None and grasp not in GRASPS:
        raise ValueError(f"expected a grasp among {', '.join(GRASPS)}, got {grasp!r}")
    if lookback is not None and not (math.isfinite(lookback) and lookback >= 0):
        raise ValueError(f"expected lookback as seconds >= 0, got {lookback!r}")
    if not 1 <= samples <= 1000:
        raise ValueError(f"expected 1 <= samples <= 1000, got {samples!r}")
    opts = [f"environment({pt.atom(environment)})", f"robot({pt.atom(robot)})", f"source({source})", f"fit({fit})",
            f"seed({int(seed)})", f"samples({int(samples)})"]
    if batch:
        opts.append(f"batch({pt.atom(batch)})")
    if side:
        opts.append(f"side({pt.atom(side)})")
    if lookback is not None:
        opts.append(f"lookback({pt.number(float(lookback))})")
    if arm:
        opts.append(f"arm({arm})")
    if grasp:
        opts.append(f"grasp({pt.atom(grasp)})")
    opts += [o for o in (_pose("object_pose", object_pose), _pose("target_pose", target_pose),
                         _pose("reference_pose", reference_pose), _pose("base_pose", base_pose)) if o]
    return f"kb_params:motion_parameter({parameter}, {pt.atom(object_type)}, [{', '.join(opts)}], Candidates)"


def _evidence(e: Any) -> Union[str, dict[str, int]]:
    if isinstance(e, dict) and e.get("functor") == "demonstrations":
        return {"demonstrations": int(e["args"][0])}
    return str(e)


def _candidates(goal: str, rows: list[dict[str, Any]]) -> list[Candidate]:
    if not rows:
        raise QueryError(goal, "expected motion_parameter/4 to succeed, it failed")
    out = []
    for i, c in enumerate(rows[0]["Candidates"], start=1):
        value, score, evidence = c["args"]
        out.append(Candidate(rank=i, value=value, score=float(score), evidence=_evidence(evidence)))
    return out


def motion_parameter(engine: Engine, parameter: str, object_type: str, environment: str,
                     **options: Any) -> list[Candidate]:
    """Ranked candidates of one parameter (see :func:`parameter_goal` for the options).

    Raises
    ------
    ValueError
        Bad arguments (see :func:`parameter_goal`).
    QueryError
        Unknown names (environment, robot, class) or no model for the learned source.
    """
    goal = parameter_goal(parameter, object_type, environment, **options)
    return _candidates(goal, engine.query(goal, limit=1))


async def amotion_parameter(engine: Engine, parameter: str, object_type: str, environment: str,
                            **options: Any) -> list[Candidate]:
    """Awaitable :func:`motion_parameter`."""
    goal = parameter_goal(parameter, object_type, environment, **options)
    return _candidates(goal, await engine.aquery(goal, limit=1))
