"""The two robot bodies (PR2-like ``pr2``, Boxy-like ``boxy``), their constants and kinematic control.

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map frame, quaternion x-y-z-w
(:mod:`kb.pose`). A base pose on the floor is ``(x, y, yaw)``: the centre of the
footprint in metres and the heading in radians about +z.

The robots are kinematic: the base is placed (:meth:`Robot.set_base`) and joints are
set (:meth:`Robot.set_joints`), with position motors holding them during the few
physics steps the actions take. An object in a gripper hangs on a fixed constraint
and moves with the gripper by the constraint's frame whenever the robot moves.

:data:`ROBOTS` holds the robots' constants, read from their data files
``ontology/robots/<name>.json`` (:data:`ROBOTS_DIR`), which the knowledge base turns into
its Prolog facts too.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from kb.pose import matrix_from_pose, pose_from_matrix
from sim.robot._specs import ARM_JOINTS, ARMS, ROBOTS_DIR, InvalidRobotFile, RobotSpec, load_robot, load_robots
from sim.robot.world import MODELS, World
from sim.vr.kitchens import polygons_overlap

__all__ = ["ARMS", "ARM_JOINTS", "ROBOTS", "ROBOTS_DIR", "Held", "InvalidRobotFile", "Robot", "RobotSpec", "load_robot",
           "load_robots"]

#: Position tolerance of a solved IK pose, metres, and its orientation tolerance, radians.
IK_POSITION_TOLERANCE = 0.02
IK_ANGLE_TOLERANCE = math.radians(15)

#: The robots' constants by name, from ``ontology/robots/*.json``.
ROBOTS: dict[str, RobotSpec] = load_robots()


@dataclass
class Held:
    """An object in a gripper.

    Attributes
    ----------
    name, body : the object's name and body id.
    grasp : the grasp it was taken with (``"top"``, ``"handle"`` …).
    obj2tool : the object's pose in the tool frame, shape (4, 4), metres.
    constraint : the fixed constraint's id.
    """

    name: str
    body: int
    grasp: str
    obj2tool: np.ndarray
    constraint: int


@dataclass
class _Arm:
    joints: list[int]
    tool: int
    fingers: list[int]
    links: list[int] = field(default_factory=list)
    link_set: frozenset[int] = frozenset()
    lower: np.ndarray = field(default_factory=lambda: np.zeros(7))
    upper: np.ndarray = field(default_factory=lambda: np.zeros(7))


class Robot:
    """A robot body of :data:`ROBOTS` in a :class:`sim.robot.world.World`.

    It starts off the map (5 m beyond the room's corner) until it is placed with
    :meth:`set_base`; ``home`` (x, y, yaw) places it there on creation and on
    :meth:`reset` instead (without a collision check).
    """

    def __init__(self, world: World, name: str, home: tuple[float, float, float] | None = None) -> None:
        if name not in ROBOTS:
            raise ValueError(f"expected a robot among {sorted(ROBOTS)!r}, got {name!r}")
        if name in world.robots:
            raise ValueError(f"expected one {name} per world, got a second one")
        self.spec = ROBOTS[name]
        self.name = name
        self.world = world
        self.p, self.client = world.p, world.client
        x0, y0 = world.kitchen.room[:2]
        self.home = home or (x0 - 5.0, y0 - 5.0, 0.0)
        p, c = self.p, self.client
        self.body = p.loadURDF(str(MODELS / self.spec.urdf), useFixedBase=True,
                               flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        self.movable: list[int] = []
        lower, upper = [], []
        for j in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, j, physicsClientId=c)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
            if info[2] != p.JOINT_FIXED:
                self.movable.append(j)
                lower.append(info[8])
                upper.append(info[9])
        self.lower, self.upper = np.array(lower), np.array(upper)
        self._dof = {j: k for k, j in enumerate(self.movable)}
        self.arms: dict[str, _Arm] = {}
        for arm in self.spec.arms:
            s = arm[0]
            joints = [self.joint_index[f"{s}_{j}_joint"] for j in ARM_JOINTS]
            fingers = [self.joint_index[f"{s}_gripper_{f}_finger_joint"] for f in ("l", "r")]
            links = [j for n, j in self.link_index.items() if n.startswith(f"{s}_")]
            k = [self._dof[j] for j in joints]
            links = [j for j in sorted(links) if p.getCollisionShapeData(self.body, j, physicsClientId=c)]
            self.arms[arm] = _Arm(joints, self.link_index[f"{s}_tool_frame"], fingers, links, frozenset(links),
                                  self.lower[k], self.upper[k])
        self.torso = self.joint_index.get("torso_lift_joint")
        self.head_pan = self.joint_index["head_pan_joint"]
        self.head_tilt = self.joint_index["head_tilt_joint"]
        self.camera = self.link_index["camera"]
        self.held: dict[str, Held] = {}
        self.base = self.home
        world.robots[name] = self
        self.reset()

    @classmethod
    def in_world(cls, world: World, name: str) -> Robot:
        """The robot ``name`` already standing in ``world``, or a new one put there."""
        existing = world.robots.get(name)
        return existing if isinstance(existing, Robot) else cls(world, name)

    # -- state --------------------------------------------------------------------------

    def joint_positions(self, joints: Sequence[int]) -> np.ndarray:
        """Positions of ``joints`` (indices), radians or metres."""
        return np.array([s[0] for s in self.p.getJointStates(self.body, list(joints), physicsClientId=self.client)])

    def arm_positions(self, arm: str) -> np.ndarray:
        """The 7 joint positions of ``arm``, shoulder to wrist, radians."""
        return self.joint_positions(self.arms[arm].joints)

    def set_joints(self, joints: Sequence[int], values: ArrayLike) -> None:
        """Set joints (indices) to ``values`` and hold them there with position motors;
        held objects follow their grippers."""
        p, c = self.p, self.client
        values = [float(v) for v in np.asarray(values, dtype=float)]
        for j, v in zip(joints, values):
            p.resetJointState(self.body, j, v, 0.0, physicsClientId=c)
        p.setJointMotorControlArray(self.body, list(joints), p.POSITION_CONTROL, targetPositions=values,
                                    forces=[500.0] * len(values), physicsClientId=c)
        self._carry()

    def set_arm(self, arm: str, q: ArrayLike) -> None:
        """Set the 7 joints of ``arm`` (radians, shoulder to wrist)."""
        self.set_joints(self.arms[arm].joints, q)

    def set_torso(self, height: float) -> None:
        """Set the torso lift, metres (clamped to its limits; no-op for a fixed torso)."""
        if self.torso is not None:
            k = self._dof[self.torso]
            self.set_joints([self.torso], [float(np.clip(height, self.lower[k], self.upper[k]))])

    def open_gripper(self, arm: str, opening: float = 1.0) -> None:
        """Open ``arm``'s fingers to a fraction ``opening`` of their travel (0 closed, 1 open)."""
        fingers = self.arms[arm].fingers
        self.set_joints(fingers, [self.upper[self._dof[f]] * opening for f in fingers])

    def link_pose(self, link: int) -> list[float]:
        """Pose of a link's frame, shape (7,), metres, map."""
        s = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return [*s[4], *s[5]]

    def tool_pose(self, arm: str) -> list[float]:
        """Pose of ``arm``'s tool frame (between the fingertips, +x the approach), metres, map."""
        return self.link_pose(self.arms[arm].tool)

    def camera_pose(self) -> list[float]:
        """Pose of the camera (looking along its +x), metres, map."""
        return self.link_pose(self.camera)

    def base_pose(self) -> list[float]:
        """Pose of the base's footprint centre on the floor, metres, map."""
        x, y, yaw = self.base
        return [x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]

    # -- base ---------------------------------------------------------------------------

    def footprint(self, x: float, y: float, yaw: float) -> np.ndarray:
        """Corners of the base's floor rectangle at (x, y, yaw), shape (4, 2), metres, map."""
        hl, hw = self.spec.footprint[0] / 2, self.spec.footprint[1] / 2
        c, s = math.cos(yaw), math.sin(yaw)
        local = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
        return local @ np.array([[c, s], [-s, c]]) + np.array([x, y])

    def base_blocked(self, x: float, y: float, yaw: float) -> str | None:
        """Why the base cannot stand at (x, y, yaw) — its footprint leaves the room or
        overlaps a piece of furniture or a wall — or None when it can."""
        fp = self.footprint(x, y, yaw)
        x0, y0, x1, y1 = self.world.kitchen.room
        if fp[:, 0].min() < x0 or fp[:, 0].max() > x1 or fp[:, 1].min() < y0 or fp[:, 1].max() > y1:
            return f"footprint leaves the room {self.world.kitchen.room!r} at ({x:.3f}, {y:.3f}, {yaw:.3f})"
        for piece in self.world.kitchen.obstacles():
            if polygons_overlap(fp, piece.footprint()):
                return f"footprint collides with {piece.name} at ({x:.3f}, {y:.3f}, {yaw:.3f})"
        return None

    def set_base(self, x: float, y: float, yaw: float) -> bool:
        """Place the base at (x, y) metres, map, heading ``yaw`` radians; False (and the
        robot stays where it was) when :meth:`base_blocked` gives a reason."""
        if self.base_blocked(x, y, yaw) is not None:
            return False
        self._place(x, y, yaw)
        return True

    def _place(self, x: float, y: float, yaw: float) -> None:
        self.base = (float(x), float(y), float(yaw))
        self.p.resetBasePositionAndOrientation(self.body, [x, y, 0.0], [0, 0, math.sin(yaw / 2), math.cos(yaw / 2)],
                                               physicsClientId=self.client)
        self._carry()

    # -- grasping -----------------------------------------------------------------------

    def attach(self, arm: str, name: str, grasp: str) -> Held:
        """Hold object ``name`` in ``arm``'s gripper where it is now: a fixed constraint at
        the current tool-to-object transform; the object stops colliding with the robot."""
        if arm in self.held:
            raise ValueError(f"expected a free {arm} arm, got one holding {self.held[arm].name!r}")
        p, c = self.p, self.client
        obj = self.world.object(name)
        tool2map = matrix_from_pose(self.tool_pose(arm))
        obj2tool = np.linalg.inv(tool2map) @ matrix_from_pose(self.world.object_pose(name))
        rel = pose_from_matrix(obj2tool)
        cid = p.createConstraint(self.body, self.arms[arm].tool, obj.body, -1, p.JOINT_FIXED, [0, 0, 0],
                                 parentFramePosition=rel[:3], childFramePosition=[0, 0, 0],
                                 parentFrameOrientation=rel[3:], childFrameOrientation=[0, 0, 0, 1],
                                 physicsClientId=c)
        p.changeConstraint(cid, maxForce=200.0, physicsClientId=c)
        for link in range(-1, p.getNumJoints(self.body, physicsClientId=c)):
            p.setCollisionFilterPair(self.body, obj.body, link, -1, 0, physicsClientId=c)
        self.held[arm] = Held(name, obj.body, grasp, obj2tool, cid)
        return self.held[arm]

    def release(self, arm: str) -> Held:
        """Let go of the object in ``arm``'s gripper; it collides with the robot again."""
        held = self.held.pop(arm)
        p, c = self.p, self.client
        p.removeConstraint(held.constraint, physicsClientId=c)
        for link in range(-1, p.getNumJoints(self.body, physicsClientId=c)):
            p.setCollisionFilterPair(self.body, held.body, link, -1, 1, physicsClientId=c)
        return held

    def _carry(self) -> None:
        """Move held objects with their grippers (the robot moves kinematically)."""
        p, c = self.p, self.client
        for arm, held in self.held.items():
            pose = pose_from_matrix(matrix_from_pose(self.tool_pose(arm)) @ held.obj2tool)
            p.resetBasePositionAndOrientation(held.body, pose[:3], pose[3:], physicsClientId=c)
            p.resetBaseVelocity(held.body, [0, 0, 0], [0, 0, 0], physicsClientId=c)

    # -- collisions ---------------------------------------------------------------------

    def collisions(self, arm: str, ignore: Sequence[int] = (), tolerance: float = 0.001) -> list[str]:
        """Names of the bodies (furniture, floor, objects) that ``arm`` or the object it
        holds penetrates deeper than ``tolerance`` metres, in the arm's current state.

        ``ignore`` lists body ids not to check (the object being grasped). Candidates come
        from the links' bounding boxes (``getOverlappingObjects``), distances from
        ``getClosestPoints``.
        """
        p, c = self.p, self.client
        a = self.arms[arm]
        skip = {self.body, *ignore}
        held = self.held.get(arm)
        if held is not None:
            skip.add(held.body)
        hits: list[str] = []
        for body, links in ((self.body, a.links), (held.body if held else None, None)):
            if body is None:
                continue
            boxes = [p.getAABB(body, link, physicsClientId=c) for link in (links or [-1])]
            lo = np.min([b[0] for b in boxes], axis=0) - 0.01
            hi = np.max([b[1] for b in boxes], axis=0) + 0.01
            near = {b for b, _ in (p.getOverlappingObjects(lo.tolist(), hi.tolist(), physicsClientId=c) or ())}
            for other in sorted(near - skip):
                for pt in p.getClosestPoints(body, other, 0.0, physicsClientId=c):
                    if pt[8] < -tolerance and (links is None or pt[3] in a.link_set):
                        hits.append(self.world.body_name(other))
                        break
        return sorted(set(hits))

    # -- inverse kinematics -------------------------------------------------------------

    def solve_ik(self, arm: str, pose: ArrayLike, seeds: Sequence[ArrayLike] | None = None,
                 rounds: int = 6) -> tuple[np.ndarray | None, float, float]:
        """Joint positions of ``arm`` putting its tool frame at ``pose`` (metres, map) within its joint limits.

        PyBullet's damped-least-squares IK runs from each seed in turn (default: the
        arm's current positions, then the spec's rest posture); every other joint (torso,
        head, other arm, fingers) carries a high damping so that it stays put. A joint the
        answer puts beyond a limit is clamped there and frozen (high damping) for the next
        round, so the answers always respect the limits. (PyBullet's null-space variant,
        ``lowerLimits``/``restPoses``, ignores the damping: it moved the PR2's torso and
        missed reachable targets by 0.1-0.4 m.) The arm is left where it was.

        Returns (positions or None, position error m, angle error rad) of the best answer;
        positions is None unless it is within :data:`IK_POSITION_TOLERANCE` and
        :data:`IK_ANGLE_TOLERANCE`.
        """
        p, c = self.p, self.client
        a = self.arms[arm]
        start = self.arm_positions(arm)
        if seeds is None:
            seeds = (start, self.spec.arm_configuration(arm, self.spec.rest))
        target = np.asarray(pose, dtype=float)
        pos, orn = target[:3].tolist(), target[3:].tolist()
        k = [self._dof[j] for j in a.joints]
        best: tuple[np.ndarray | None, float, float] = (None, math.inf, math.inf)
        for seed in seeds:
            q = np.clip(np.asarray(seed, dtype=float), a.lower, a.upper)
            frozen = np.zeros(len(k), dtype=bool)
            for _ in range(rounds):
                self._reset_arm(a, q)
                damping = np.full(len(self.movable), 1e4)
                damping[k] = np.where(frozen, 1e4, 0.01)
                sol = np.asarray(p.calculateInverseKinematics(
                    self.body, a.tool, pos, orn, jointDamping=damping.tolist(), maxNumIterations=100,
                    residualThreshold=1e-5, physicsClientId=c))[k]
                sol = _wrap_into(sol, a.lower, a.upper)
                beyond = (sol < a.lower) | (sol > a.upper)
                q = np.clip(sol, a.lower, a.upper)
                if not beyond.any() or (frozen | beyond).all():
                    break
                frozen |= beyond
            self._reset_arm(a, q)
            dpos, dang = _pose_error(self.tool_pose(arm), target)
            if dpos + 0.1 * dang < best[1] + 0.1 * best[2]:
                best = (q.copy(), dpos, dang)
            if dpos <= IK_POSITION_TOLERANCE / 4 and dang <= IK_ANGLE_TOLERANCE / 4:
                break
        self._reset_arm(a, start)
        ok = best[1] <= IK_POSITION_TOLERANCE and best[2] <= IK_ANGLE_TOLERANCE
        return (best[0] if ok else None), best[1], best[2]

    def _reset_arm(self, a: _Arm, q: ArrayLike) -> None:
        for j, v in zip(a.joints, np.asarray(q, dtype=float)):
            self.p.resetJointState(self.body, j, float(v), physicsClientId=self.client)

    def within_limits(self, arm: str, q: ArrayLike, tol: float = 1e-9) -> bool:
        """Whether ``q`` lies within ``arm``'s joint limits."""
        a = self.arms[arm]
        q = np.asarray(q)
        return bool(np.all(q >= a.lower - tol) and np.all(q <= a.upper + tol))

    # -- reset --------------------------------------------------------------------------

    def reset(self) -> None:
        """Let go of everything, park both arms, torso at its default, head straight,
        fingers open, base at ``home``."""
        for arm in list(self.held):
            self.release(arm)
        self._place(*self.home)
        self.set_torso(self.spec.torso_default)
        self.set_joints([self.head_pan, self.head_tilt], [0.0, 0.0])
        for arm in self.spec.arms:
            self.set_arm(arm, self.spec.arm_configuration(arm, self.spec.park))
            self.open_gripper(arm)


def _wrap_into(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Angles shifted by a multiple of 2 pi into [lower, upper] where that is possible."""
    out = q.copy()
    for i, v in enumerate(q):
        if not lower[i] <= v <= upper[i]:
            for w in (v - 2 * math.pi, v + 2 * math.pi):
                if lower[i] <= w <= upper[i]:
                    out[i] = w
                    break
    return out


def _pose_error(a: ArrayLike, b: ArrayLike) -> tuple[float, float]:
    """Position distance (metres) and rotation angle (radians) between two poses."""
    pa, pb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    dpos = float(np.linalg.norm(pa[:3] - pb[:3]))
    dot = abs(float(np.dot(pa[3:] / np.linalg.norm(pa[3:]), pb[3:] / np.linalg.norm(pb[3:]))))
    return dpos, 2.0 * math.acos(min(1.0, dot))
