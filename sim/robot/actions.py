"""Primitive actions of the robot executor: navigate, look, perceive, grasp, place, park.

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map frame, quaternion x-y-z-w
(:mod:`kb.pose`). Each action returns an :class:`Outcome`: on success ``ok`` and its
``value`` (a pose, or None), on failure a :class:`Failure` of kind ``navigation``,
``perception`` or ``manipulation`` with a one-sentence ``reason``. A failed action leaves
the robot as it found it. Misuse (an unknown object or arm) raises KeyError/ValueError instead.

Arm motions are kinematic: a joint path interpolated in steps of at most
:data:`JOINT_STEP` radians, each state checked for collisions (arm and held object
against furniture, floor and other objects). Nothing here is random.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from kb.pose import matrix_from_pose, pose_from_matrix, yaw_from_quaternion
from sim.vr.objects import ObjectModel
from sim.robot.robots import Robot
from sim.robot.world import World

__all__ = [
    "APPROACH",
    "LIFT",
    "FAILURE_KINDS",
    "Failure",
    "Outcome",
    "grasp",
    "grasp_poses",
    "look_at",
    "navigate",
    "park_arms",
    "perceive",
    "place",
]

#: Distance of the pre-grasp (and pre-place, retreat) pose from the grasp pose, metres.
APPROACH = 0.10
#: Height the object is lifted after grasping, metres.
LIFT = 0.10
#: How deep the tool frame goes behind the grasped face, metres (at most half the object).
GRASP_DEPTH = {"handle": 0.015}
DEFAULT_GRASP_DEPTH = 0.03
#: Largest joint change between two checked states of an arm path, radians.
JOINT_STEP = 0.2
#: How far the shoulder is raised on the detours over the furniture, radians.
RAISE = (0.6, 1.0)
#: Height above its target pose an object is let go, metres.
DROP = 0.004
#: A placed object must end within this distance (metres) and tilt (radians) of its target.
PLACE_TOLERANCE = (0.03, math.radians(15))


#: The kinds of failure, in table order.
FAILURE_KINDS = ("perception", "navigation", "manipulation")


@dataclass(frozen=True)
class Failure:
    """Why an action did not succeed: its ``kind`` (one of :data:`FAILURE_KINDS`) and one sentence."""

    kind: str
    reason: str


@dataclass(frozen=True)
class Outcome:
    """What an action came to: ``ok`` with its ``value`` (a pose, or None), or a ``failure``."""

    ok: bool
    failure: Failure | None = None
    value: list[float] | None = None

    @staticmethod
    def success(value: list[float] | None = None) -> Outcome:
        """A successful outcome with ``value``."""
        return Outcome(True, None, value)

    @staticmethod
    def failed(kind: str, reason: str) -> Outcome:
        """A failed outcome of ``kind`` for ``reason``."""
        return Outcome(False, Failure(kind, reason))


# -- navigation ---------------------------------------------------------------------------

def navigate(robot: Robot, world: World, pose: Sequence[float]) -> Outcome:
    """Move the base to ``pose``: ``[x, y, z, qx, qy, qz, qw]`` (only x, y and the yaw
    count) or ``(x, y, yaw)``; returns the new base pose."""
    if len(pose) == 7:
        x, y, yaw = float(pose[0]), float(pose[1]), yaw_from_quaternion(pose[3:])
    elif len(pose) == 3:
        x, y, yaw = (float(v) for v in pose)
    else:
        raise ValueError(f"expected a base pose of 7 or (x, y, yaw) 3 numbers, got {list(pose)!r}")
    reason = robot.base_blocked(x, y, yaw)
    if reason is not None:
        return Outcome.failed("navigation", reason)
    robot.set_base(x, y, yaw)
    return Outcome.success(robot.base_pose())


# -- perception ---------------------------------------------------------------------------

def _head_angles(robot: Robot, point: np.ndarray) -> tuple[float, float]:
    """Pan and tilt turning the camera's axis towards ``point`` (map), one linearised step."""
    cam = matrix_from_pose(robot.camera_pose())
    d = np.linalg.inv(cam) @ np.append(point, 1.0)
    pan, tilt = robot.joint_positions([robot.head_pan, robot.head_tilt])
    return pan + math.atan2(d[1], d[0]), tilt + math.atan2(-d[2], math.hypot(d[0], d[1]))


def look_at(robot: Robot, world: World, target: str | ArrayLike) -> Outcome:
    """Point the head at ``target`` (an object's name or a point (3,), metres, map).

    Pan and tilt are clamped to their limits; the failure says when the target then
    lies outside the camera's field of view.
    """
    point = np.asarray(world.object_pose(target) if isinstance(target, str) else target, dtype=float)[:3]
    joints = [robot.head_pan, robot.head_tilt]
    lo = [robot.lower[robot._dof[j]] for j in joints]
    hi = [robot.upper[robot._dof[j]] for j in joints]
    for _ in range(3):  # the camera sits off the joint axes: a few steps converge
        pan, tilt = _head_angles(robot, point)
        robot.set_joints(joints, [float(np.clip(pan, lo[0], hi[0])), float(np.clip(tilt, lo[1], hi[1]))])
    h, v = _view_angles(robot, point)
    fh, fv = robot.spec.field_of_view
    if abs(h) > fh / 2 or abs(v) > fv / 2:
        return Outcome.failed("perception", f"the head cannot turn to {target!r}: it stays {math.degrees(h):.0f} deg aside and "
                                 f"{math.degrees(v):.0f} deg up of the camera's axis")
    return Outcome.success()


def _view_angles(robot: Robot, point: np.ndarray) -> tuple[float, float]:
    """Horizontal and vertical angle of ``point`` from the camera's axis, radians."""
    d = np.linalg.inv(matrix_from_pose(robot.camera_pose())) @ np.append(point, 1.0)
    if d[0] <= 0:
        return math.pi, math.pi
    return math.atan2(d[1], d[0]), math.atan2(d[2], d[0])


def perceive(robot: Robot, world: World, object_name: str) -> Outcome:
    """The pose of ``object_name`` if the camera sees it.

    Seen means: its centre is within the spec's ``max_perception_distance`` of the
    camera; after :func:`look_at` it is inside the field of view; and of the rays
    (``rayTestBatch``) from the camera to its centre and to the 8 corners of its
    bounding box pulled halfway to the centre, at least one hits the object first or
    nothing at all.
    """
    p, c = world.p, world.client
    obj = world.object(object_name)
    pose = world.object_pose(object_name)
    centre = np.asarray(pose[:3])
    eye = np.asarray(robot.camera_pose()[:3])
    dist = float(np.linalg.norm(centre - eye))
    if dist > robot.spec.max_perception_distance:
        return Outcome.failed("perception", f"{object_name!r} is {dist:.2f} m from the camera, farther than "
                                 f"{robot.spec.max_perception_distance} m")
    looked = look_at(robot, world, centre)
    if not looked.ok:
        return looked
    eye = np.asarray(robot.camera_pose()[:3])
    lo, hi = (np.asarray(v) for v in p.getAABB(obj.body, physicsClientId=c))
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    targets = np.vstack([centre, (corners + centre) / 2])
    fh, fv = robot.spec.field_of_view
    inside = [t for t in targets if all(abs(a) <= f / 2 for a, f in zip(_view_angles(robot, t), (fh, fv)))]
    if not inside:
        return Outcome.failed("perception", f"{object_name!r} is outside the camera's field of view")
    hits = p.rayTestBatch([eye.tolist()] * len(inside), [t.tolist() for t in inside], physicsClientId=c)
    blockers = []
    for hit in hits:
        if hit[0] in (-1, obj.body):
            return Outcome.success(pose)
        blockers.append(world.body_name(hit[0]))
    return Outcome.failed("perception", f"{object_name!r} is occluded by {', '.join(sorted(set(blockers)))}")


# -- arm motion ---------------------------------------------------------------------------

def _path(start: np.ndarray, goal: np.ndarray) -> list[np.ndarray]:
    """Joint states from ``start`` (excluded) to ``goal`` (included), at most JOINT_STEP apart."""
    n = max(1, math.ceil(float(np.max(np.abs(goal - start))) / JOINT_STEP))
    return [start + (goal - start) * (i / n) for i in range(1, n + 1)]


def _raised(robot: Robot, arm: str, q: np.ndarray, by: float) -> np.ndarray:
    """``q`` with the shoulder lifted by ``by`` radians (within its limit)."""
    out = q.copy()
    out[1] = max(robot.arms[arm].lower[1], out[1] - by)
    return out


def _move(robot: Robot, arm: str, goal: np.ndarray, ignore: Sequence[int], label: str,
          tolerance: float = 0.001) -> str | None:
    """Move ``arm`` along a collision-checked joint path to ``goal``; None on success, else
    the reason (and the arm back at its start).

    Routes tried in turn: straight to ``goal``; then, for each lift of :data:`RAISE`,
    through ``goal`` with the shoulder raised; through the start and then ``goal`` with
    the shoulder raised (over the furniture rather than through it); the same through the
    spec's rest posture in between.
    """
    start = robot.arm_positions(arm)
    rest = np.asarray(robot.spec.arm_configuration(arm, robot.spec.rest))
    routes = [[goal]]
    for by in RAISE:
        up_goal, up_start = _raised(robot, arm, goal, by), _raised(robot, arm, start, by)
        routes += [[up_goal, goal], [up_start, up_goal, goal], [up_start, rest, up_goal, goal]]
    hits: list[str] = []
    for route in routes:
        at, clear = start, True
        for via in route:
            for q in _path(at, via):
                robot.set_arm(arm, q)
                hits = robot.collisions(arm, ignore, tolerance)
                if hits:
                    clear = False
                    break
            if not clear:
                break
            at = via
        if clear:
            return None
        robot.set_arm(arm, start)
    return f"the {arm} arm would collide with {', '.join(hits)} {label}"


def _solve(robot: Robot, arm: str, poses: list[tuple[str, np.ndarray]]) -> tuple[list[np.ndarray], str | None]:
    """IK of consecutive tool poses (4x4, map), each seeded by the previous answer."""
    qs: list[np.ndarray] = []
    seed = robot.arm_positions(arm)
    rest = robot.spec.arm_configuration(arm, robot.spec.rest)
    for label, m in poses:
        q, dpos, dang = robot.solve_ik(arm, pose_from_matrix(m), seeds=(seed, rest))
        if q is None:
            return qs, (f"the {label} pose of the {arm} arm is out of reach "
                        f"(IK misses by {dpos * 100:.1f} cm, {math.degrees(dang):.0f} deg)")
        qs.append(q)
        seed = q
    return qs, None


def _translated(m: np.ndarray, offset: ArrayLike) -> np.ndarray:
    out = m.copy()
    out[:3, 3] += np.asarray(offset, dtype=float)
    return out


# -- grasping -----------------------------------------------------------------------------

def grasp_poses(robot: Robot, arm: str, model: ObjectModel, obj2map: np.ndarray, grasp: str) -> list[np.ndarray]:
    """The tool frame's poses (4x4, map) grasping an object at ``obj2map`` by ``grasp``, best first.

    The tool's +x (approach) points into the grasped face; it sits
    :data:`DEFAULT_GRASP_DEPTH` (or :data:`GRASP_DEPTH`) behind the face, at most half
    the object's extent. Side and handle grasps keep the back of the hand (+z) up, so the
    fingers close horizontally (one pose). A top grasp turns the hand about the vertical
    so that it points away from the shoulder (one pose); an elongated object (spoon,
    fork) is taken across its width, the back of the hand along the object's x, pointing
    away from the shoulder first, then the other way (two poses).
    """
    face = model.grasp_face(grasp)
    r = obj2map[:3, :3]
    normal = r @ model.face_normal(face)
    axis = int(np.argmax(np.abs(model.face_normal(face))))
    half = model.size[axis] / 2
    depth = min(GRASP_DEPTH.get(grasp, DEFAULT_GRASP_DEPTH), half)
    position = obj2map[:3, 3] + normal * (half - depth)
    x = -normal
    backs: list[np.ndarray]
    if abs(x[2]) > 0.7:  # from above (or below)
        shoulder = np.asarray(robot.link_pose(robot.arms[arm].joints[1])[:3])
        out = position - shoulder
        out[2] = 0.0
        if model.size[0] > 1.5 * model.size[1]:  # across the width
            ax = r[:, 0].copy()
            ax[2] = 0.0
            first = ax if float(ax @ out) >= 0 else -ax
            backs = [first, -first]
        else:
            backs = [out]
        backs = [z - (z @ x) * x for z in backs]
    else:
        x = np.array([x[0], x[1], 0.0])
        backs = [np.array([0.0, 0.0, 1.0])]
    x /= np.linalg.norm(x)
    poses = []
    for z in backs:
        z = z / np.linalg.norm(z)
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, np.cross(z, x), z, position
        poses.append(m)
    return poses


def grasp(robot: Robot, world: World, object_name: str, grasp: str, arm: str) -> Outcome:
    """Take ``object_name`` with ``arm`` by ``grasp`` and lift it :data:`LIFT` m; returns its pose.

    For each of :func:`grasp_poses` in turn: the pre-grasp (:data:`APPROACH` m back along
    the approach), grasp and lift poses are solved by IK, the arm moves along checked
    joint paths to the grasp pose, the object is attached where it is with a fixed
    constraint, and lifted. The first pose that gets through wins; the failure names the
    last obstacle.
    """
    if arm not in robot.arms:
        raise ValueError(f"expected an arm among {sorted(robot.arms)!r}, got {arm!r}")
    obj = world.object(object_name)
    model = obj.model
    if grasp not in model.grasps:
        return Outcome.failed("manipulation", f"grasp {grasp!r} is not among the {model.cls}'s grasps {sorted(model.grasps)!r}")
    if arm in robot.held:
        return Outcome.failed("manipulation", f"the {arm} arm already holds {robot.held[arm].name!r}")
    for other, held in robot.held.items():
        if held.name == object_name:
            return Outcome.failed("manipulation", f"{object_name!r} is already in the {other} gripper")
    at = matrix_from_pose(world.object_pose(object_name))
    start = robot.arm_positions(arm)
    why = None
    for g in grasp_poses(robot, arm, model, at, grasp):
        poses = [("pre-grasp", _translated(g, -APPROACH * g[:3, 0])), ("grasp", g),
                 ("lift", _translated(g, (0, 0, LIFT)))]
        qs, why = _solve(robot, arm, poses)
        if why:
            continue
        robot.open_gripper(arm)
        for q, label in zip(qs[:2], ("on the way to the pre-grasp pose", "approaching the grasp pose")):
            why = _move(robot, arm, q, [obj.body], label)
            if why:
                break
        if why:
            robot.set_arm(arm, start)
            continue
        robot.attach(arm, object_name, grasp)
        finger = robot.upper[robot._dof[robot.arms[arm].fingers[0]]]
        robot.open_gripper(arm, min(1.0, model.size[1] / 2 / finger))
        # The object still touches its support at the grasp pose: allow that contact.
        why = _move(robot, arm, qs[2], [], "lifting it", tolerance=0.004)
        if why:
            robot.release(arm)
            world.p.resetBasePositionAndOrientation(obj.body, *_split(pose_from_matrix(at)),
                                                    physicsClientId=world.client)
            robot.set_arm(arm, start)
            continue
        return Outcome.success(world.object_pose(object_name))
    return Outcome.failed("manipulation", why or f"no grasp pose for {grasp!r}")


def _split(pose: Sequence[float]) -> tuple[list[float], list[float]]:
    return list(pose[:3]), list(pose[3:])


# -- placing ------------------------------------------------------------------------------

def place(robot: Robot, world: World, object_name: str, pose: Sequence[float], arm: str,
          settle_steps: int = 240) -> Outcome:
    """Put the object held in ``arm`` down at ``pose`` and let go; returns where it rests.

    ``pose`` is the object's target pose (shape (7,), metres, map; or (3,) to keep the
    orientation it is held in). The tool goes to the pre-place pose :data:`APPROACH` m
    above, down to the target (:data:`DROP` m above it), releases, retreats
    :data:`APPROACH` m against its approach, and the physics runs until the object is
    still (at most ``settle_steps``). The object must then stand on a supporting surface
    (not the floor) within :data:`PLACE_TOLERANCE` of the target, else "object fell".
    """
    if arm not in robot.arms:
        raise ValueError(f"expected an arm among {sorted(robot.arms)!r}, got {arm!r}")
    held = robot.held.get(arm)
    if held is None or held.name != object_name:
        return Outcome.failed("manipulation", f"the {arm} arm does not hold {object_name!r}")
    pose = [float(v) for v in pose]
    if len(pose) == 3:
        pose += world.object_pose(object_name)[3:]
    target = matrix_from_pose(pose)
    tool = _translated(target @ np.linalg.inv(held.obj2tool), (0, 0, DROP))
    poses = [("pre-place", _translated(tool, (0, 0, APPROACH))), ("place", tool),
             ("retreat", _translated(tool, -APPROACH * tool[:3, 0] + np.array([0, 0, 0.02])))]
    qs, why = _solve(robot, arm, poses)
    if why:
        return Outcome.failed("manipulation", why)
    start = robot.arm_positions(arm)
    why = _move(robot, arm, qs[0], [], "on the way to the pre-place pose")
    if why is None:
        why = _move(robot, arm, qs[1], [], "lowering the object", tolerance=0.003)
    if why:
        robot.set_arm(arm, start)
        return Outcome.failed("manipulation", why)
    robot.release(arm)
    robot.open_gripper(arm)
    why = _move(robot, arm, qs[2], [held.body], "retreating")
    if why:
        return Outcome.failed("manipulation", why)
    world.settle(settle_steps)
    rest = world.object_pose(object_name)
    off = float(np.linalg.norm(np.asarray(rest[:3]) - np.asarray(pose[:3])))
    up = matrix_from_pose(rest)[:3, 2] @ target[:3, 2]
    tilt = math.acos(max(-1.0, min(1.0, float(up))))
    support = world.supports(object_name)
    if support is None or support.cls == "Floor" or off > PLACE_TOLERANCE[0] or tilt > PLACE_TOLERANCE[1]:
        where = f"on {support.name}" if support else "on no supporting surface"
        return Outcome.failed("manipulation", f"object fell: {object_name!r} ended {where}, {off * 100:.1f} cm from its target "
                                   f"and tilted {math.degrees(tilt):.0f} deg")
    return Outcome.success(rest)


def park_arms(robot: Robot, world: World, arms: Sequence[str] | None = None) -> Outcome:
    """Move the free arms (or ``arms``) to the spec's parking configuration along checked
    paths; an arm holding an object stays where it is unless named in ``arms``."""
    for arm in arms if arms is not None else [a for a in robot.arms if a not in robot.held]:
        goal = np.asarray(robot.spec.arm_configuration(arm, robot.spec.park))
        why = _move(robot, arm, goal, [], "parking")
        if why:
            return Outcome.failed("manipulation", why)
    return Outcome.success()
