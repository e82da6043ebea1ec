"""The grasp lab's PyBullet world: a table, the Panda with the 16-DoF hand (or the hand alone), objects.

Poses are ``[x, y, z, qx, qy, qz, qw]`` (metres, map frame: the table top is z = 0, the Panda's
base at the origin, +x away from the robot). Physics: 120 Hz steps, 60 solver iterations,
Coulomb friction 1.0 on objects and :data:`TABLE_FRICTION` on the table (PyBullet multiplies
the two), ``HandSpec.friction`` and ``HandSpec.skin`` (soft rubber pads with friction anchors,
``hand16.json``) on the hand, finger motors position-controlled with the hand's torque limit.
Nothing but contacts holds an object in the hand.
"""
from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from kb.pose import pose_compose, pose_invert
from sim._common.bullet import require_pybullet
from sim.robot.grasplab.hand import MODELS, HandSpec, load_hand

__all__ = ["GraspLab", "OBJECTS", "object_names", "TIME_STEP", "HOME"]

#: Physics step, seconds: 120 Hz (with 60 solver iterations the grasps hold as at 240 Hz, for half the steps).
TIME_STEP = 1.0 / 120.0
#: The grasp objects' data (class, mass, size), written by ``sim/models/make_grasp_objects.py``.
OBJECTS: dict[str, dict[str, Any]] = json.loads((MODELS / "grasp" / "objects.json").read_text(encoding="utf-8"))
#: The Panda's joint angles before a trial (rad): the hand above the table, fingers down.
HOME = (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)
#: The most force (N) the VR hand's constraint uses to follow its controller: a person's arm holds the hand
#: where they move it (at 60 N the fingers' own squeeze pushed the hand off the handle), yet the
#: hand cannot be driven through the table.
FREE_HAND_FORCE = 300.0
#: The table top's lateral friction: PyBullet multiplies it by the object's 1.0, so 0.4 is plastic or
#: steel on a wooden table (0.3-0.5); the rubber skin (1.5) on the table is then 0.6.
TABLE_FRICTION = 0.4
_ARM_FORCES = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)


def object_names() -> list[str]:
    """The ten objects' names, in the order of ``objects.json``."""
    return list(OBJECTS)


def _robot_urdf_file(hand: HandSpec) -> str:
    """A temporary copy of the committed robot URDF with its pybullet_data mesh paths made absolute."""
    import pybullet_data

    text = (MODELS / hand.urdf).read_text(encoding="utf-8")
    text = text.replace('filename="franka_panda/', f'filename="{pybullet_data.getDataPath()}/franka_panda/')
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False, encoding="utf-8") as f:
        f.write(text)
    return f.name


class GraspLab:
    """One DIRECT-mode physics client with the table and either the Panda + hand or the free hand.

    ``robot=True`` loads ``panda_hand16.urdf`` (fixed base at the origin); ``robot=False`` loads
    ``hand16.urdf`` floating, its tool frame driven by a fixed constraint of limited force (how a VR
    hand follows its controller).
    """

    def __init__(self, robot: bool = True, hand: HandSpec | None = None, solver_iterations: int = 60) -> None:
        self.p = p = require_pybullet()
        self.client: int | None = p.connect(p.DIRECT)
        self.hand = hand or load_hand()
        self.time = 0.0
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP, numSolverIterations=solver_iterations,
                                    physicsClientId=self.client)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.6, 0.6, 0.025], physicsClientId=self.client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.6, 0.6, 0.025], rgbaColor=[0.6, 0.6, 0.62, 1],
                                     physicsClientId=self.client)
        self.table = p.createMultiBody(0, shape, visual, basePosition=[0.45, 0, -0.025], physicsClientId=self.client)
        p.changeDynamics(self.table, -1, lateralFriction=TABLE_FRICTION, physicsClientId=self.client)
        self.objects: dict[int, str] = {}
        self.constraint: int | None = None
        self._ik: _KinematicCopy | None = None
        if robot:
            path = _robot_urdf_file(self.hand)
            try:
                self.body = p.loadURDF(path, useFixedBase=True, flags=0,
                                       physicsClientId=self.client)
            finally:
                Path(path).unlink(missing_ok=True)
        else:
            self.body = p.loadURDF(str(MODELS / "hand16.urdf"), basePosition=[0, 0, 0.5], physicsClientId=self.client)
        self._index = {p.getJointInfo(self.body, i, physicsClientId=self.client)[12].decode(): i
                       for i in range(p.getNumJoints(self.body, physicsClientId=self.client))}
        self.arm = [self._index[f"panda_link{k}"] for k in range(1, 8)] if robot else []
        self.fingers = [self._index[link] for link in self.hand.links]
        self.tool = self._index[self.hand.tool_link]
        self.camera = self._index.get("wrist_camera")
        skin = self.hand.skin
        soft = {"contactStiffness": skin.contact_stiffness, "contactDamping": skin.contact_damping} \
            if skin.contact_stiffness > 0 else {}
        for link in [-1, *self.fingers]:
            p.changeDynamics(self.body, link, lateralFriction=self.hand.friction, spinningFriction=skin.spinning_friction,
                             frictionAnchor=int(skin.friction_anchor), physicsClientId=self.client, **soft)
        self._movable = [i for i in range(p.getNumJoints(self.body, physicsClientId=self.client))
                         if p.getJointInfo(self.body, i, physicsClientId=self.client)[2] != p.JOINT_FIXED]
        self.set_fingers(self.hand.open, reset=True)
        if robot:
            self.set_arm(HOME, reset=True)
        else:
            self._drive_free_hand()

    # -- bodies ---------------------------------------------------------------------------------
    def add_object(self, name: str, pose: Sequence[float]) -> int:
        """Object ``name`` (a key of :data:`OBJECTS`) with its frame at ``pose``; returns its body id."""
        if name not in OBJECTS:
            raise ValueError(f"expected an object name in {sorted(OBJECTS)}, got {name!r}")
        p = self.p
        body = p.loadURDF(str(MODELS / "grasp" / f"{name}.urdf"), basePosition=list(pose[:3]),
                          baseOrientation=list(pose[3:]), physicsClientId=self.client)
        p.changeDynamics(body, -1, lateralFriction=1.0, spinningFriction=0.002, rollingFriction=0.0005,
                         physicsClientId=self.client)
        self.objects[body] = name
        return body

    def object_pose(self, body: int) -> list[float]:
        """The object frame's pose in the map (PyBullet reports the centre of mass frame)."""
        p = self.p
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        info = p.getDynamicsInfo(body, -1, physicsClientId=self.client)
        com2obj = [*info[3], *info[4]]
        return pose_compose([*pos, *orn], pose_invert(com2obj))

    def link_pose(self, link: int) -> list[float]:
        """Pose of link ``link`` of the robot/hand body (its URDF link frame), map."""
        state = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return [*state[4], *state[5]]

    def tool_pose(self) -> list[float]:
        """The hand's tool frame, map."""
        return self.link_pose(self.tool)

    def palm_pose(self) -> list[float]:
        """The palm link's frame, map."""
        return pose_compose(self.tool_pose(), pose_invert(list(self.hand.tool2palm)))

    def bone_poses(self) -> list[tuple[str, list[float]]]:
        """(bone name, pose) of the palm and the 16 finger links, map."""
        return [(self.hand.palm, self.palm_pose())] + [(name, self.link_pose(i))
                                                        for name, i in zip(self.hand.links, self.fingers)]

    # -- control --------------------------------------------------------------------------------
    def finger_angles(self) -> list[float]:
        """The 16 finger joint angles, rad."""
        return [s[0] for s in self.p.getJointStates(self.body, self.fingers, physicsClientId=self.client)]

    def set_fingers(self, targets: Sequence[float], reset: bool = False, force: float | None = None) -> None:
        """Finger joint targets (16, rad) for the position motors; ``reset`` also places the joints there."""
        p = self.p
        if reset:
            for j, v in zip(self.fingers, targets):
                p.resetJointState(self.body, j, v, physicsClientId=self.client)
        forces = list(self.hand.efforts) if force is None else [force] * 16
        p.setJointMotorControlArray(self.body, self.fingers, p.POSITION_CONTROL, targetPositions=list(targets),
                                    forces=forces, positionGains=[0.15] * 16, physicsClientId=self.client)

    def set_arm(self, angles: Sequence[float], reset: bool = False) -> None:
        """Arm joint targets (7, rad); ``reset`` also places the joints there."""
        p = self.p
        if reset:
            for j, v in zip(self.arm, angles):
                p.resetJointState(self.body, j, v, physicsClientId=self.client)
        p.setJointMotorControlArray(self.body, self.arm, p.POSITION_CONTROL, targetPositions=list(angles),
                                    forces=list(_ARM_FORCES), positionGains=[0.2] * 7, physicsClientId=self.client)

    def arm_angles(self) -> list[float]:
        """The 7 arm joint angles, rad."""
        return [s[0] for s in self.p.getJointStates(self.body, self.arm, physicsClientId=self.client)]

    def ik(self, target: Sequence[float], link: int | None = None, seeds: Sequence[Sequence[float]] | None = None,
           tolerance: float = 0.001, refine: int = 8) -> list[float]:
        """Arm angles (7, rad) putting ``link`` (default the tool frame) at pose ``target``.

        PyBullet's damped least squares from each seed (default: the current angles, then
        ``HOME`` and ``HOME`` with the last joint turned by +-2.4 rad), refined by re-solving from
        its own answer on a kinematic copy of the robot; the answer with the smallest position
        + 0.1 m/rad orientation error, the first one within ``tolerance`` of position error.
        """
        if self._ik is None:
            self._ik = _KinematicCopy(self.hand)
        current = self.arm_angles()
        if seeds is None:
            seeds = [current, HOME, (*HOME[:6], HOME[6] + 2.4), (*HOME[:6], HOME[6] - 2.4)]
        return self._ik.solve(self.tool if link is None else link, target, seeds, self.finger_angles(), tolerance,
                              refine)

    def _drive_free_hand(self) -> None:
        """Attach the free hand's tool frame to a movable world frame (the VR controller)."""
        p = self.p
        info = p.getDynamicsInfo(self.body, -1, physicsClientId=self.client)
        com2palm = [*info[3], *info[4]]
        tool2com = pose_compose(pose_invert(com2palm), list(self.hand.tool2palm))
        pose = self.tool_pose()
        self.constraint = p.createConstraint(self.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], tool2com[:3], pose[:3],
                                             tool2com[3:], pose[3:], physicsClientId=self.client)
        p.changeConstraint(self.constraint, maxForce=FREE_HAND_FORCE, physicsClientId=self.client)

    def place_free_hand(self, tool: Sequence[float]) -> None:
        """Teleport the free hand so that its tool frame is at ``tool`` (before contacts)."""
        p = self.p
        info = p.getDynamicsInfo(self.body, -1, physicsClientId=self.client)
        com2palm = [*info[3], *info[4]]
        com = pose_compose(pose_compose(list(tool), pose_invert(list(self.hand.tool2palm))), com2palm)
        p.resetBasePositionAndOrientation(self.body, com[:3], com[3:], physicsClientId=self.client)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        self.move_free_hand(tool)

    def move_free_hand(self, tool: Sequence[float]) -> None:
        """The free hand's controller target: its tool frame goes to ``tool``."""
        assert self.constraint is not None, "move_free_hand needs GraspLab(robot=False)"
        self.p.changeConstraint(self.constraint, list(tool[:3]), list(tool[3:]), maxForce=FREE_HAND_FORCE,
                                physicsClientId=self.client)

    def step(self, n: int = 1) -> None:
        """Advance the physics ``n`` steps."""
        for _ in range(n):
            self.p.stepSimulation(physicsClientId=self.client)
        self.time += n * TIME_STEP

    def contacts(self, body: int) -> int:
        """How many contact points the hand has with ``body`` now."""
        return len(self.p.getContactPoints(self.body, body, physicsClientId=self.client))

    def hand_contacts(self, body: int) -> int:
        """How many contact points the hand's palm and finger links (not the arm, not the camera) have with ``body`` now."""
        palm = self._index.get(self.hand.palm, -1)
        links = {palm, *self.fingers}
        return sum(1 for c in self.p.getContactPoints(self.body, body, physicsClientId=self.client) if c[3] in links)

    def close(self) -> None:
        """Disconnect the client (and the IK copy's)."""
        if self._ik is not None:
            self._ik.close()
            self._ik = None
        if self.client is not None:
            self.p.disconnect(physicsClientId=self.client)
            self.client = None

    def __enter__(self) -> "GraspLab":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _KinematicCopy:
    """The robot alone in its own DIRECT client, for IK by resetting joints (no dynamics)."""

    def __init__(self, hand: HandSpec) -> None:
        self.p = p = require_pybullet()
        self.client = p.connect(p.DIRECT)
        path = _robot_urdf_file(hand)
        try:
            self.body = p.loadURDF(path, useFixedBase=True, physicsClientId=self.client)
        finally:
            Path(path).unlink(missing_ok=True)
        n = p.getNumJoints(self.body, physicsClientId=self.client)
        self.movable = [i for i in range(n) if p.getJointInfo(self.body, i, physicsClientId=self.client)[2] != p.JOINT_FIXED]
        info = [p.getJointInfo(self.body, i, physicsClientId=self.client) for i in self.movable]
        self.lower = [i[8] for i in info]
        self.upper = [i[9] for i in info]

    def _error(self, link: int, target: Sequence[float]) -> float:
        state = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        dp = float(np.linalg.norm(np.asarray(state[4]) - np.asarray(target[:3])))
        dot = abs(float(np.dot(state[5], target[3:])))
        return dp + 0.1 * 2 * float(np.arccos(min(1.0, dot)))

    def solve(self, link: int, target: Sequence[float], seeds: Sequence[Sequence[float]], fingers: Sequence[float],
              tolerance: float, refine: int) -> list[float]:
        p, best, best_err = self.p, list(seeds[0]), float("inf")
        ranges = [u - lo for lo, u in zip(self.lower, self.upper)]
        for seed in seeds:
            q = [min(max(v, lo), hi) for v, lo, hi in zip(seed, self.lower, self.upper)]
            for _ in range(refine):
                for j, v in zip(self.movable, [*q, *fingers]):
                    p.resetJointState(self.body, j, v, physicsClientId=self.client)
                q = list(p.calculateInverseKinematics(
                    self.body, link, list(target[:3]), list(target[3:]), lowerLimits=self.lower, upperLimits=self.upper,
                    jointRanges=ranges, restPoses=[*seed, *fingers], maxNumIterations=100, residualThreshold=1e-6,
                    physicsClientId=self.client))[:7]
            q = [min(max(v, lo), hi) for v, lo, hi in zip(q, self.lower, self.upper)]
            for j, v in zip(self.movable, q):
                p.resetJointState(self.body, j, v, physicsClientId=self.client)
            err = self._error(link, target)
            if err < best_err:
                best, best_err = q, err
            if err < tolerance:
                break
        return best

    def close(self) -> None:
        if self.client is not None:
            self.p.disconnect(physicsClientId=self.client)
            self.client = None


def settle(lab: GraspLab, body: int, seconds: float = 0.5) -> list[float]:
    """Let ``body`` come to rest on the table; returns its pose."""
    lab.step(int(seconds / TIME_STEP))
    return lab.object_pose(body)


def random_yaw_quaternion(rng: np.random.Generator) -> list[float]:
    """A quaternion of a uniform random yaw about +z."""
    a = float(rng.uniform(0, 2 * np.pi))
    return [0.0, 0.0, float(np.sin(a / 2)), float(np.cos(a / 2))]
