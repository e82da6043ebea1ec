"""The humanoid upper body at a desk with a box: its data, its PyBullet world, IK and read-outs.

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map frame (right-handed, Z up, x forward
from the robot), quaternion x-y-z-w (:mod:`kb.pose`; PyBullet uses the same order). The
robot's pelvis stands at ``base_position`` on a seat; the desk's top is in front of it, the
box stands on the desk. Physics is real: the box is a dynamic body that the fingers must
squeeze and lift (no constraint glues it to the hand).

:class:`HumanoidSpec` holds the body's constants, read from its data file
``ontology/robots/upper_body/humanoid.json`` by path (``sim`` does not import ``ontology``);
``sim/models/make_humanoid_urdf.py`` writes the URDF from the same file.
"""
from __future__ import annotations

import json
import math
from collections.abc import Sequence

from numpy.typing import ArrayLike
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from kb.pose import quaternion_rotate
from sim._common.bullet import require_pybullet

__all__ = ["BODY_FILE", "HumanoidSpec", "HumanoidWorld", "TIME_STEP", "load_spec"]

BODY_FILE = Path(__file__).resolve().parents[3] / "ontology" / "robots" / "upper_body" / "humanoid.json"
MODELS = Path(__file__).resolve().parents[2] / "models"
#: Physics time step, seconds.
TIME_STEP = 1.0 / 240.0
_ARM = ("clavicle", "shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch",
        "wrist_yaw")
FINGERS = ("thumb", "index", "middle", "ring", "pinky")


@dataclass(frozen=True)
class HumanoidSpec:
    """The humanoid's constants (the data file's keys; metres, radians, kg).

    Attributes
    ----------
    parts : the 20 moving parts (link and bone names), in the data file's order.
    base_position : (3,), the pelvis on the seat, map.
    rest : the left arm's 8 joint angles at rest, clavicle to wrist yaw.
    finger_open, finger_closed : a finger joint's angle when the hand is open / closed.
    desk_size : (depth, width, height); desk_centre : (x, y) of the desk on the floor.
    box_size : (depth, width, height); box_mass, box_friction.
    finger_friction : lateral friction of palm and fingers.
    data : the parsed data file.
    """

    parts: tuple[str, ...]
    base_position: tuple[float, float, float]
    rest: tuple[float, ...]
    finger_open: float
    finger_closed: float
    desk_size: tuple[float, float, float]
    desk_centre: tuple[float, float]
    box_size: tuple[float, float, float]
    box_mass: float
    box_friction: float
    finger_friction: float
    data: dict[str, Any]

    @property
    def desk_top(self) -> float:
        """Height of the desk's top, metres."""
        return self.desk_size[2]

    def part_centres(self) -> list[tuple[float, float, float]]:
        """Each part's centre in its link frame, metres (``parts`` order; as the URDF script places the boxes)."""
        arm, hand, d = self.data["arm"], self.data["hand"], self.data
        palm_z, finger_z = float(hand["palm"][2]), float(hand["finger"][2])
        cl = float(arm["clavicle_length"])
        centre = {"head": (0.01, 0.0, float(d["head"]["size"][2]) / 2), "neck": (0.0, 0.0, float(d["neck"]["size"][2]) / 2)}
        for side, sign in (("l", 1.0), ("r", -1.0)):
            centre[f"shoulder_{side}"] = (0.0, sign * cl / 2, 0.0)
            centre[f"upperarm_{side}"] = (0.0, 0.0, -float(arm["upper_arm"]) / 2)
            centre[f"elbow_{side}"] = (0.0, 0.0, -float(arm["forearm"]) / 2)
            centre[f"wrist_{side}"] = (0.0, 0.0, -0.01 - palm_z / 2)
            for f in ("thumb", "index", "middle", "ring", "pinky"):
                centre[f"{f}_{side}"] = (0.0, 0.0, -finger_z / 2)
        return [centre[p] for p in self.parts]

    def box_pose_at(self, x: float, y: float, yaw: float = 0.0) -> list[float]:
        """The pose of the box standing on the desk at (x, y) turned by ``yaw`` radians."""
        z = self.desk_top + self.box_size[2] / 2
        return [x, y, z, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def load_spec(path: Path = BODY_FILE) -> HumanoidSpec:
    """The humanoid's constants from its data file; ValueError naming a missing key."""
    data = json.loads(path.read_text(encoding="utf-8"))
    try:
        hand, desk, box = data["hand"], data["desk"], data["box"]
        return HumanoidSpec(
            parts=tuple(data["parts"]), base_position=tuple(float(v) for v in data["base_position"]),  # type: ignore[arg-type]
            rest=tuple(float(v) for v in data["arm"]["rest"]), finger_open=float(hand["open"]),
            finger_closed=float(hand["closed"]), desk_size=tuple(float(v) for v in desk["size"]),  # type: ignore[arg-type]
            desk_centre=tuple(float(v) for v in desk["centre"]),  # type: ignore[arg-type]
            box_size=tuple(float(v) for v in box["size"]), box_mass=float(box["mass"]),  # type: ignore[arg-type]
            box_friction=float(box["friction"]), finger_friction=float(hand["friction"]), data=data)
    except KeyError as e:
        raise ValueError(f"expected key {e.args[0]!r} in the humanoid's data file {str(path)!r}") from None


def _mirror_rest(rest: Sequence[float]) -> list[float]:
    """The right arm's rest angles: rolls and yaws (clavicle, shoulder roll/yaw, wrist roll/yaw) negated."""
    signs = (-1, 1, -1, -1, 1, -1, 1, -1)
    return [s * v for s, v in zip(signs, rest)]


class HumanoidWorld:
    """A physics client (DIRECT) with the floor, the desk, the box and the humanoid.

    A second, kinematic client holds a copy of the body for inverse kinematics, so that
    solving never disturbs the simulated one. :meth:`reset` puts everything back (the arms at
    rest, the hands open) and the box at a given pose.
    """

    def __init__(self, spec: HumanoidSpec | None = None) -> None:
        self.spec = spec or load_spec()
        p = self._p = require_pybullet()
        self.client = p.connect(p.DIRECT)
        self._ik_client = p.connect(p.DIRECT)
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setTimeStep(TIME_STEP, physicsClientId=self.client)
        urdf = str(MODELS / str(self.spec.data["urdf"]))
        self.body = p.loadURDF(urdf, list(self.spec.base_position), useFixedBase=True, physicsClientId=self.client)
        self._ik_body = p.loadURDF(urdf, list(self.spec.base_position), useFixedBase=True,
                                   physicsClientId=self._ik_client)
        self._joints: dict[str, int] = {}
        self._links: dict[str, int] = {}
        self._lower: list[float] = []
        self._upper: list[float] = []
        self._movable: list[int] = []
        for j in range(p.getNumJoints(self.body, physicsClientId=self.client)):
            info = p.getJointInfo(self.body, j, physicsClientId=self.client)
            self._joints[info[1].decode()] = j
            self._links[info[12].decode()] = j
            if info[2] != p.JOINT_FIXED:
                self._movable.append(j)
                self._lower.append(float(info[8]))
                self._upper.append(float(info[9]))
        self.left_arm = [self._joints[f"{n}_l"] for n in _ARM]
        self.right_arm = [self._joints[f"{n}_r"] for n in _ARM]
        self.fingers_l = [self._joints[f"{f}_joint_l"] for f in FINGERS]
        self.fingers_r = [self._joints[f"{f}_joint_r"] for f in FINGERS]
        self.neck, self.head = self._joints["neck_yaw"], self._joints["head_pitch"]
        self.grasp_l = self._links["grasp_l"]
        self.part_links = [self._links[name] for name in self.spec.parts]
        self._hand_links = [self._links[n] for n in ("wrist_l", *(f"{f}_l" for f in FINGERS))]
        for link in self._hand_links:
            p.changeDynamics(self.body, link, lateralFriction=self.spec.finger_friction, physicsClientId=self.client)
        self.desk, self.floor = self._static_boxes()
        half = [s / 2 for s in self.spec.box_size]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.85, 0.3, 0.2, 1],
                                     physicsClientId=self.client)
        self.box = p.createMultiBody(self.spec.box_mass, shape, visual, [0.4, 0.2, 1.0], physicsClientId=self.client)
        p.changeDynamics(self.box, -1, lateralFriction=self.spec.box_friction, physicsClientId=self.client)
        self.targets: dict[int, float] = {}
        #: Rounds of IK per solve (the demonstrations were recorded with 4).
        self.ik_rounds = 4
        self.reset(self.spec.box_pose_at(0.42, 0.16))

    def _static_boxes(self) -> tuple[int, int]:
        p, s = self._p, self.spec
        dx, dy, dz = s.desk_size
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[dx / 2, dy / 2, dz / 2], physicsClientId=self.client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=[dx / 2, dy / 2, dz / 2], rgbaColor=[0.55, 0.4, 0.25, 1],
                                     physicsClientId=self.client)
        desk = p.createMultiBody(0, shape, visual, [s.desk_centre[0], s.desk_centre[1], dz / 2],
                                 physicsClientId=self.client)
        p.changeDynamics(desk, -1, lateralFriction=0.6, physicsClientId=self.client)
        fshape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[3, 3, 0.01], physicsClientId=self.client)
        floor = p.createMultiBody(0, fshape, -1, [0, 0, -0.01], physicsClientId=self.client)
        return desk, floor

    # --- state -----------------------------------------------------------------------------

    def rest_targets(self) -> dict[int, float]:
        """Joint targets at rest: both arms at ``rest`` (mirrored), hands open, head level."""
        t = {j: 0.0 for j in self._movable}
        t.update(zip(self.left_arm, self.spec.rest))
        t.update(zip(self.right_arm, _mirror_rest(self.spec.rest)))
        for j in (*self.fingers_l, *self.fingers_r):
            t[j] = self.spec.finger_open
        return t

    def reset(self, box_pose: ArrayLike, targets: dict[int, float] | None = None) -> None:
        """Arms at rest (or at ``targets``), hands open, box at ``box_pose``, every velocity zero."""
        p = self._p
        box_pose = [float(v) for v in np.asarray(box_pose, dtype=float)]
        self.targets = dict(targets or self.rest_targets())
        for j, v in self.targets.items():
            p.resetJointState(self.body, j, v, 0.0, physicsClientId=self.client)
            p.resetJointState(self._ik_body, j, v, 0.0, physicsClientId=self._ik_client)
        p.resetBasePositionAndOrientation(self.box, list(box_pose[:3]), list(box_pose[3:]), physicsClientId=self.client)
        p.resetBaseVelocity(self.box, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        self.apply_targets()

    def apply_targets(self) -> None:
        """Drive every joint to its target with position motors (arm and finger efforts from the data)."""
        p, data = self._p, self.spec.data
        fingers = set(self.fingers_l) | set(self.fingers_r)
        for j, v in self.targets.items():
            finger = j in fingers
            force = float(data["hand"]["finger_effort"] if finger else data["arm"]["arm_effort"])
            vel = float(data["hand"]["finger_velocity"] if finger else data["arm"]["arm_velocity"])
            p.setJointMotorControl2(self.body, j, p.POSITION_CONTROL, targetPosition=v, force=force, maxVelocity=vel,
                                    positionGain=0.3 if finger else 0.2, physicsClientId=self.client)

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` time steps."""
        for _ in range(n):
            self._p.stepSimulation(physicsClientId=self.client)

    # --- commands --------------------------------------------------------------------------

    def solve_left(self, grasp2map: ArrayLike) -> list[float]:
        """Left-arm joint angles (8) that put the grasp frame at ``grasp2map``, from the current targets.

        PyBullet's null-space IK over the kinematic copy; every joint but the left arm's is
        held at its target by a 0.2 mrad window, and each of the ``ik_rounds`` rounds starts and
        rests at the previous round's solution.
        """
        p, c, body = self._p, self._ik_client, self._ik_body
        grasp2map = [float(v) for v in np.asarray(grasp2map, dtype=float)]
        arm = set(self.left_arm)
        held = {j: self.targets.get(j, 0.0) for j in self._movable}
        for j, v in held.items():
            p.resetJointState(body, j, v, physicsClientId=c)
        lower = [lo if j in arm else held[j] - 1e-4 for j, lo in zip(self._movable, self._lower)]
        upper = [hi if j in arm else held[j] + 1e-4 for j, hi in zip(self._movable, self._upper)]
        ranges = [max(hi - lo, 1e-3) for lo, hi in zip(lower, upper)]
        rest = list(held.values())
        for _ in range(self.ik_rounds):
            sol = p.calculateInverseKinematics(body, self.grasp_l, list(grasp2map[:3]), list(grasp2map[3:]),
                                               lowerLimits=lower, upperLimits=upper, jointRanges=ranges,
                                               restPoses=rest, maxNumIterations=40, residualThreshold=1e-5,
                                               physicsClientId=c)
            rest = [v if j in arm else held[j] for j, v in zip(self._movable, sol)]
            for j, v in zip(self._movable, rest):
                p.resetJointState(body, j, v, physicsClientId=c)
        values = dict(zip(self._movable, rest))
        return [float(np.clip(values[j], self._lower[k], self._upper[k]))
                for j, k in ((j, self._movable.index(j)) for j in self.left_arm)]

    def command_left(self, arm_angles: Sequence[float], closure: float, neck: float = 0.0, head: float = 0.0) -> None:
        """Set the left arm's, the left fingers' (``closure`` 0 open .. 1 closed), neck and head targets."""
        self.targets.update(zip(self.left_arm, arm_angles))
        s = self.spec
        c = float(np.clip(closure, 0.0, 1.0))
        for j in self.fingers_l:
            self.targets[j] = s.finger_open + c * (s.finger_closed - s.finger_open)
        self.targets[self.neck], self.targets[self.head] = neck, head
        self.apply_targets()

    # --- read-outs -------------------------------------------------------------------------

    def part_poses(self) -> np.ndarray:
        """The 20 parts' poses, shape (20, 7), map: each part's centre (its box's centre) with its link's
        orientation, so that a finger closing moves its logged position (the log writes positions)."""
        states = self._p.getLinkStates(self.body, self.part_links, computeForwardKinematics=True,
                                       physicsClientId=self.client)
        out = np.empty((len(states), 7))
        for k, (s, off) in enumerate(zip(states, self.spec.part_centres())):
            out[k, :3] = np.asarray(s[4]) + quaternion_rotate(s[5], off)
            out[k, 3:] = s[5]
        return out

    def grasp_pose(self) -> list[float]:
        """The left grasp frame's pose, map."""
        s = self._p.getLinkState(self.body, self.grasp_l, computeForwardKinematics=True, physicsClientId=self.client)
        return [*s[4], *s[5]]

    def box_pose(self) -> list[float]:
        """The box's pose, map."""
        pos, orn = self._p.getBasePositionAndOrientation(self.box, physicsClientId=self.client)
        return [*pos, *orn]

    def box_touches(self, other: str) -> bool:
        """Whether the box touches ``"desk"`` or the left ``"hand"`` (palm or a finger) now."""
        p = self._p
        if other == "desk":
            return bool(p.getContactPoints(self.box, self.desk, physicsClientId=self.client))
        points = p.getContactPoints(self.box, self.body, physicsClientId=self.client)
        return any(pt[4] in self._hand_links for pt in points)

    def close(self) -> None:
        """Disconnect both clients."""
        for c in (self.client, self._ik_client):
            try:
                self._p.disconnect(physicsClientId=c)
            except Exception:  # already gone
                pass

    def __enter__(self) -> HumanoidWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
