"""One grasp trial: perceive, ask the memory for a plan over HTTP, execute it, lift and hold.

Steps (simulated time; physics at 120 Hz, see :mod:`sim.robot.grasplab.world`):

1. the object settles on the table at the trial's yaw; the wrist camera takes three captures
   (:func:`capture_object`); the arm returns to ``HOME`` and settles there under its motors (0.3 s);
2. ``POST /api/grasps/plan`` with the merged cloud, the three 64 x 64 crops (base64 PNG) and the
   tool frame's current pose as ``start`` (:class:`PlanClient`);
3. orientation and pre-shape first: at the start position the hand turns to the plan's grasp
   orientation and takes the plan's pre-shape (1.0 s);
4. the tool frame follows the plan's trajectory positions (at most :data:`WAYPOINTS` of them,
   orientation held) with IK and position-controlled joints, over the plan's duration clamped to 1.5-3 s, then settles 0.3 s
   at the grasp pose;
5. the fingers close to the plan's closure over 0.8 s, then squeeze (0.3 s): the flexion joints
   driven further by the plan's ``squeeze`` (the demonstration's tracked squeeze depth per joint;
   without one the shared 1.0 / 0.5 / 0.3 rad, proximal to distal);
6. the tool frame lifts 0.15 m straight up over 1.5 s and holds there.

Success: at every check (each 0.25 s) of the 10 s hold after lifting, the object is more than
5 cm above where it rested AND in contact with the hand's palm or finger links (PyBullet contact
points; an object caught on the arm or the camera, or balanced on something else, is not held).
Only contacts hold the object.
"""
from __future__ import annotations

import base64
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from kb.pose import quaternion_from_yaw
from sim.robot.grasplab.camera import png_bytes
from sim.robot.grasplab.hand import squeezed
from sim.robot.grasplab.perception import capture_object
from sim.robot.grasplab.world import TIME_STEP, GraspLab, settle

__all__ = ["PlanClient", "PlanError", "TrialResult", "run_trial", "execute_plan", "held_now", "HOLD_SECONDS", "OBJECT_POSITION"]

HOLD_SECONDS = 10.0
LIFT = 0.15
OBJECT_POSITION = (0.50, 0.0)
#: How long the squeeze lasts before the lift, s.
SQUEEZE_SECONDS = 0.3
#: The most trajectory points the arm is steered through by IK (the motors interpolate between).
WAYPOINTS = 25
#: How long the arm stands at ``HOME`` under its motors after the captures before the plan's start is read, s.
SETTLE_ARM_SECONDS = 0.3


class PlanError(RuntimeError):
    """The plan service answered with an error; carries the status and the body."""

    def __init__(self, status: int, body: str) -> None:
        super().__init__(f"expected a grasp plan (HTTP 200), got HTTP {status}: {body[:300]!r}")
        self.status, self.body = status, body


class PlanClient:
    """Asks ``POST <url>/api/grasps/plan`` over httpx (one connection kept open)."""

    def __init__(self, url: str = "", token: str | None = None, timeout: float = 60.0, client: Any = None) -> None:
        import httpx

        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self._client = client if client is not None else httpx.Client(base_url=url.rstrip("/"), headers=headers,
                                                                      timeout=timeout)
        self.seconds = 0.0

    def plan(self, points: np.ndarray, crops: Sequence[np.ndarray], start: Sequence[float],
             registration: str = "clusters", motion: str = "dmp", steps: int = 100,
             cls: str | None = None, upright: bool = True, experience: bool = True) -> dict[str, Any]:
        """The plan for the cloud ``points`` (N, 3, map) seen in ``crops``, the hand at ``start``.

        ``upright``: the object stands on the table (the table prior, for every method alike);
        ``experience``: the robot's own grasp episodes rank near-tied demonstrations.
        """
        body: dict[str, Any] = {
            "points": np.round(np.asarray(points, float), 5).tolist(),
            "images": [base64.b64encode(png_bytes(c)).decode("ascii") for c in crops],
            "start": [float(v) for v in start], "registration": registration, "motion": motion, "steps": steps,
            "upright": upright, "experience": experience}
        if cls is not None:
            body["class"] = cls
        t0 = time.perf_counter()
        r = self._client.post("/api/grasps/plan", json=body)
        self.seconds = time.perf_counter() - t0
        if r.status_code != 200:
            raise PlanError(r.status_code, r.text)
        out: dict[str, Any] = r.json()
        return out

    def close(self) -> None:
        """Close the connection."""
        self._client.close()


@dataclass
class TrialResult:
    """One trial's outcome and what it measured (times in seconds; poses ``[x, y, z, qx, qy, qz, qw]``, map:
    the tool frame and the object at the trial's start and end)."""

    success: bool
    held_seconds: float
    lifted_m: float
    plan: dict[str, Any] = field(default_factory=dict)
    approach_error_m: float = 0.0
    sim_seconds: float = 0.0
    error: str = ""
    tool_start: list[float] = field(default_factory=list)
    tool_end: list[float] = field(default_factory=list)
    object_start: list[float] = field(default_factory=list)
    object_end: list[float] = field(default_factory=list)


def _steps(seconds: float) -> int:
    return max(1, int(round(seconds / TIME_STEP)))


def _move(lab: GraspLab, poses: Sequence[Sequence[float]], seconds: float) -> None:
    """The tool frame through ``poses`` (map) in ``seconds``: IK per pose (seeded with the last
    answer), joint position control."""
    n = _steps(seconds / max(1, len(poses)))
    q = lab.arm_angles()
    for pose in poses:
        q = lab.ik(pose, seeds=[q], refine=3)
        lab.set_arm(q)
        lab.step(n)


def _turn(lab: GraspLab, pose: Sequence[float], seconds: float) -> None:
    """Joint-space motion to the IK answer for ``pose`` (every seed tried): the orientation first."""
    start, goal = np.asarray(lab.arm_angles()), np.asarray(lab.ik(pose))
    n = 20
    for s in np.linspace(1.0 / n, 1.0, n):
        lab.set_arm((start + (3 * s * s - 2 * s ** 3) * (goal - start)).tolist())
        lab.step(_steps(seconds / n))


def _waypoints(traj: np.ndarray, most: int = WAYPOINTS) -> np.ndarray:
    """At most ``most`` rows of ``traj`` evenly spaced by index, the first and the last kept."""
    if len(traj) <= most:
        return traj
    return traj[np.unique(np.round(np.linspace(0, len(traj) - 1, most)).astype(int))]


def held_now(lab: GraspLab, body: int, rest_z: float) -> bool:
    """Whether the object is more than 5 cm above ``rest_z`` and touches the hand's palm or finger links."""
    return lab.object_pose(body)[2] - rest_z > 0.05 and lab.hand_contacts(body) > 0


def _hold(lab: GraspLab, body: int, rest_z: float) -> float:
    """Seconds the object stays held (:func:`held_now`) during the hold (checked every 0.25 s)."""
    held = 0.0
    while held < HOLD_SECONDS:
        lab.step(_steps(0.25))
        if not held_now(lab, body, rest_z):
            return held
        held += 0.25
    return held


def execute_plan(lab: GraspLab, body: int, plan: dict[str, Any], rest_z: float) -> TrialResult:
    """Steps 3-6 of a trial for a plan already received; the hand starts at ``HOME``."""
    grasp = [float(v) for v in plan["grasp_pose"]]
    orientation = grasp[3:]
    start = lab.tool_pose()
    lab.set_fingers([float(v) for v in plan["preshape"]])
    _turn(lab, [*start[:3], *orientation], 1.0)
    traj = np.asarray(plan["trajectory"], dtype=float)
    duration = float(np.clip(traj[-1, 0] - traj[0, 0], 1.5, 3.0)) if len(traj) > 1 else 1.5
    _move(lab, [[*row[1:4], *orientation] for row in _waypoints(traj)], duration)
    _move(lab, [grasp], 0.3)
    error = float(np.linalg.norm(np.asarray(lab.tool_pose()[:3]) - grasp[:3]))
    closure = [float(v) for v in plan["closure"]]
    now = np.asarray(lab.finger_angles())
    for s in np.linspace(0.1, 1.0, 10):
        lab.set_fingers((now + s * (np.asarray(closure) - now)).tolist())
        lab.step(_steps(0.08))
    depths = plan.get("squeeze")
    lab.set_fingers(squeezed(lab.hand, closure, None if depths is None else [float(v) for v in depths]))
    lab.step(_steps(SQUEEZE_SECONDS))
    lift = [[grasp[0], grasp[1], grasp[2] + LIFT * (3 * s * s - 2 * s ** 3), *orientation] for s in np.linspace(0, 1, 30)[1:]]
    _move(lab, lift, 1.5)
    held = _hold(lab, body, rest_z)
    lifted = float(lab.object_pose(body)[2] - rest_z)
    return TrialResult(held >= HOLD_SECONDS, held, lifted, plan, error, lab.time, tool_start=list(start),
                       tool_end=list(lab.tool_pose()), object_end=list(lab.object_pose(body)))


def run_trial(name: str, yaw: float, client: PlanClient, registration: str = "clusters",
              motion: str = "dmp", experience: bool = True) -> TrialResult:
    """A whole trial of object ``name`` at ``yaw`` (rad about +z) with a plan from ``client``."""
    with GraspLab(robot=True) as lab:
        body = lab.add_object(name, [*OBJECT_POSITION, 0.002, *quaternion_from_yaw(yaw).tolist()])
        rest = settle(lab, body)
        cap = capture_object(lab, body, with_arm=True)
        lab.step(_steps(SETTLE_ARM_SECONDS))
        try:
            plan = client.plan(cap.points, cap.crops, lab.tool_pose(), registration=registration, motion=motion,
                               experience=experience)
        except PlanError as e:
            tool = list(lab.tool_pose())
            return TrialResult(False, 0.0, 0.0, {}, 0.0, lab.time, str(e), tool, tool, list(rest), list(rest))
        result = execute_plan(lab, body, plan, rest[2])
        result.object_start = list(rest)
        return result
