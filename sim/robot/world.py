"""The robot's PyBullet world: a kitchen's furniture as static boxes and the objects as dynamic bodies.

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map frame (right-handed, Z up),
quaternion x-y-z-w as in :mod:`kb.pose` (PyBullet uses the same order). An
object's pose is the centre of its bounding box (:mod:`sim.vr.objects`).

A world is built once per kitchen and :meth:`World.reset` between runs: it puts
every spawned object back where it was spawned and resets the robots, in well
under a millisecond per body, instead of rebuilding the physics client. Every
call passes the world's own ``physicsClientId``, so several worlds can live in one
process. Nothing here draws random numbers: the same calls give the same world.
"""
from __future__ import annotations

import builtins
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from sim._common.bullet import require_pybullet
from sim.vr.kitchens import Furniture, Kitchen
from sim.vr.objects import OBJECTS, ObjectModel, object_model

__all__ = ["MODELS", "OBJECT_MASS", "RobotBody", "SimObject", "World"]

#: Folder of the project's URDF files and object meshes.
MODELS = Path(__file__).resolve().parent.parent / "models"
#: Mass of each object class, kg.
OBJECT_MASS = {"Bowl": 0.25, "Cup": 0.2, "Spoon": 0.03, "Fork": 0.03}
#: Physics time step, seconds.
TIME_STEP = 1.0 / 240.0
#: Height an object is spawned above the surface it rests on, metres.
SPAWN_CLEARANCE = 0.001

_COLOURS = {"Floor": (0.75, 0.72, 0.65, 1), "Wall": (0.92, 0.92, 0.88, 1), "DiningTable": (0.55, 0.38, 0.22, 1),
            "SinkArea": (0.8, 0.8, 0.82, 1), "IslandArea": (0.7, 0.7, 0.75, 1), "Fridge": (0.95, 0.95, 0.97, 1)}
_OBJECT_COLOURS = {"Bowl": (0.9, 0.9, 0.85, 1), "Cup": (0.2, 0.45, 0.8, 1), "Spoon": (0.7, 0.7, 0.72, 1),
                   "Fork": (0.65, 0.65, 0.7, 1)}
_MESH = {"Bowl": "bowl", "Cup": "cup", "Spoon": "spoon", "Fork": "fork"}
_HULL = {"Bowl", "Cup"}  # the others collide as their bounding box


class _HeldBody(Protocol):
    """What a world reads of an object in a gripper: its name and body id."""

    @property
    def name(self) -> str: ...

    @property
    def body(self) -> int: ...


class RobotBody(Protocol):
    """What a world needs of a robot standing in it (:class:`sim.robot.robots.Robot` is one):
    its body id, what each arm holds, letting go (whatever ``release`` returns is unused)
    and going back to its home state."""

    body: int

    @property
    def held(self) -> Mapping[str, _HeldBody]: ...

    def release(self, arm: str) -> object: ...

    def reset(self) -> None: ...


@dataclass
class SimObject:
    """A dynamic object of the world.

    Attributes
    ----------
    name : unique name in the world (``"bowl"``, ``"bowl_2"``).
    model : the object's class model.
    body : PyBullet body id.
    spawn_pose : pose it was spawned at, shape (7,), metres, map.
    """

    name: str
    model: ObjectModel
    body: int
    spawn_pose: list[float]


class World:
    """A kitchen in a PyBullet physics client (DIRECT unless ``gui``).

    Parameters
    ----------
    kitchen : the layout; every piece but the Floor becomes a static box, the Floor a
        static slab whose top is at z = 0.
    gui : open PyBullet's GUI (needs a display) instead of a DIRECT client.
    seed : recorded for the executor's own random choices; the world itself draws none.
    """

    def __init__(self, kitchen: Kitchen, gui: bool = False, seed: int = 0) -> None:
        self.p = p = require_pybullet()
        self.kitchen = kitchen
        self.seed = seed
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            raise RuntimeError(f"expected a PyBullet {'GUI' if gui else 'DIRECT'} client, got id {self.client!r}")
        c = self.client
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(TIME_STEP, physicsClientId=c)
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=c)
        if gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=c)
        #: body id -> furniture piece (the Floor included).
        self.furniture: dict[int, Furniture] = {}
        for piece in kitchen.furniture:
            self.furniture[self._box(piece)] = piece
        self.floor = next((b for b, f in self.furniture.items() if f.cls == "Floor"), None)
        self.objects: dict[str, SimObject] = {}
        self._by_body: dict[int, SimObject] = {}
        self.robots: dict[str, RobotBody] = {}
        self._shapes: dict[str, tuple[int, int]] = {}

    # -- building -----------------------------------------------------------------------

    def _box(self, piece: Furniture) -> int:
        p, c = self.p, self.client
        half = [s / 2 for s in piece.size]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=_COLOURS.get(piece.cls, (0.6, 0.6, 0.6, 1)),
                                  physicsClientId=c)
        pose = piece.pose()
        body = p.createMultiBody(baseMass=0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                                 basePosition=pose[:3], baseOrientation=pose[3:], physicsClientId=c)
        p.changeDynamics(body, -1, lateralFriction=0.9, physicsClientId=c)
        return body

    def _shape(self, model: ObjectModel) -> tuple[int, int]:
        """Collision and visual shape of a class, made once per world."""
        if model.cls not in self._shapes:
            p, c = self.p, self.client
            mesh = _MESH[model.cls]
            scale = list(model.size)
            if model.cls in _HULL:
                col = p.createCollisionShape(p.GEOM_MESH, fileName=str(MODELS / f"{mesh}_hull.obj"), meshScale=scale,
                                             physicsClientId=c)
            else:
                col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in scale], physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_MESH, fileName=str(MODELS / f"{mesh}.obj"), meshScale=scale,
                                      rgbaColor=_OBJECT_COLOURS.get(model.cls, (0.8, 0.8, 0.8, 1)), physicsClientId=c)
            self._shapes[model.cls] = (col, vis)
        return self._shapes[model.cls]

    def spawn(self, cls: str, pose: Sequence[float], name: str | None = None) -> int:
        """Add an object of class ``cls`` (a key of :data:`sim.vr.objects.OBJECTS`) at ``pose``.

        Parameters
        ----------
        pose : shape (7,), metres, map; the centre of the object's bounding box.
        name : unique name; default the lower-case class, numbered from the second one on.

        Returns the body id; ValueError for an unknown class or a taken name.
        """
        model = object_model(cls)
        if name is None:
            base, k = cls.lower(), 1
            name = base
            while name in self.objects:
                k += 1
                name = f"{base}_{k}"
        elif name in self.objects:
            raise ValueError(f"expected a new object name, got {name!r} (taken by a {self.objects[name].model.cls})")
        pose = [float(v) for v in pose]
        if len(pose) != 7:
            raise ValueError(f"expected a pose [x, y, z, qx, qy, qz, qw], got {pose!r}")
        p, c = self.p, self.client
        col, vis = self._shape(model)
        body = p.createMultiBody(baseMass=OBJECT_MASS.get(cls, 0.1), baseCollisionShapeIndex=col,
                                 baseVisualShapeIndex=vis, basePosition=pose[:3], baseOrientation=pose[3:],
                                 physicsClientId=c)
        p.changeDynamics(body, -1, lateralFriction=0.9, spinningFriction=0.001, rollingFriction=0.0005,
                         restitution=0.0, linearDamping=0.1, angularDamping=0.1, physicsClientId=c)
        obj = SimObject(name, model, body, pose)
        self.objects[name] = obj
        self._by_body[body] = obj
        return body

    def remove(self, name: str) -> None:
        """Take the object ``name`` out of the world (a robot holding it lets go first)."""
        obj = self.object(name)
        for robot in self.robots.values():
            for arm, held in list(robot.held.items()):
                if held.name == name:
                    robot.release(arm)
        self.p.removeBody(obj.body, physicsClientId=self.client)
        del self.objects[name], self._by_body[obj.body]

    # -- queries ------------------------------------------------------------------------

    def object(self, name: str) -> SimObject:
        """The object called ``name``; KeyError listing the names otherwise."""
        try:
            return self.objects[name]
        except KeyError:
            raise KeyError(f"expected an object among {sorted(self.objects)!r}, got {name!r}") from None

    def object_pose(self, name: str) -> list[float]:
        """Pose of object ``name``, shape (7,), metres, map."""
        pos, orn = self.p.getBasePositionAndOrientation(self.object(name).body, physicsClientId=self.client)
        return [*pos, *orn]

    def body_name(self, body: int) -> str:
        """Name of a body: a furniture piece, an object or a robot (``"body <id>"`` otherwise)."""
        if body in self.furniture:
            return self.furniture[body].name
        if body in self._by_body:
            return self._by_body[body].name
        for name, robot in self.robots.items():
            if robot.body == body:
                return name
        return f"body {body}"

    def piece(self, name_or_cls: str) -> Furniture:
        """A furniture piece by name, or the single piece of a class."""
        for f in self.kitchen.furniture:
            if f.name == name_or_cls:
                return f
        return self.kitchen.surface(name_or_cls)

    def pose_on(self, surface: str | Furniture, cls: str, u: float = 0.0, v: float = 0.0, yaw: float = 0.0) -> list[float]:
        """Pose of an upright object of class ``cls`` resting on a supporting piece's top.

        Parameters
        ----------
        surface : the piece, its name or its class.
        u, v : offset of the object's centre from the top's centre, metres, along the
            piece's own x (+x is a counter's front) and y.
        yaw : the object's yaw relative to the piece, radians.
        """
        piece = surface if isinstance(surface, Furniture) else self.piece(surface)
        xy = piece.from_local([u, v])
        a = piece.yaw + yaw
        z = piece.top_z + OBJECTS[cls].size[2] / 2 + SPAWN_CLEARANCE
        return [float(xy[0]), float(xy[1]), z, 0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]

    def support_below(self, x: float, y: float) -> Furniture | None:
        """The highest supporting piece (not the Floor) whose top contains (x, y), map metres."""
        best = None
        for f in self.kitchen.furniture:
            if f.supporting and f.cls != "Floor":
                u, v = f.to_local([x, y])
                if abs(u) <= f.size[0] / 2 and abs(v) <= f.size[1] / 2 and (best is None or f.top_z > best.top_z):
                    best = f
        return best

    def supports(self, name: str, tolerance: float = 0.01) -> Furniture | None:
        """The supporting piece object ``name`` stands on, or None.

        The object stands on a piece when it touches it with a contact normal within
        ~25 degrees of vertical and its lowest point is within ``tolerance`` metres of
        the piece's top.
        """
        obj = self.object(name)
        p, c = self.p, self.client
        lo = p.getAABB(obj.body, physicsClientId=c)[0][2]
        for pt in p.getContactPoints(bodyA=obj.body, physicsClientId=c):
            piece = self.furniture.get(pt[2])
            if piece is None or not piece.supporting:
                continue
            if abs(pt[7][2]) > 0.9 and abs(lo - piece.top_z) <= tolerance:
                return piece
        return None

    # -- simulation ---------------------------------------------------------------------

    def step(self, steps: int = 1) -> None:
        """Advance the physics by ``steps`` steps of :data:`TIME_STEP` seconds."""
        for _ in range(steps):
            self.p.stepSimulation(physicsClientId=self.client)

    def settle(self, max_steps: int = 240, speed: float = 0.005) -> int:
        """Step until every free object moves slower than ``speed`` m/s (checked every 10
        steps, at most ``max_steps``); returns the steps taken."""
        p, c = self.p, self.client
        held = {h.body for r in self.robots.values() for h in r.held.values()}
        done = 0
        while done < max_steps:
            self.step(10)
            done += 10
            if all(np.linalg.norm(p.getBaseVelocity(o.body, physicsClientId=c)[0]) < speed
                   for o in self.objects.values() if o.body not in held):
                break
        return done

    def reset(self) -> None:
        """Back to the state after the spawns: robots let go and are reset, every object
        is at its spawn pose at rest."""
        for robot in self.robots.values():
            robot.reset()
        p, c = self.p, self.client
        for obj in self.objects.values():
            p.resetBasePositionAndOrientation(obj.body, obj.spawn_pose[:3], obj.spawn_pose[3:], physicsClientId=c)
            p.resetBaseVelocity(obj.body, [0, 0, 0], [0, 0, 0], physicsClientId=c)

    def close(self) -> None:
        """Disconnect the physics client."""
        if self.client is not None and self.client >= 0:
            self.p.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: builtins.object) -> None:
        self.close()
