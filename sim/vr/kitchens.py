"""Kitchen environments (data) and their semantic maps.

Conventions (shared with :mod:`sim.vr.objects`, the demonstrator, the robot world and the KB's queries):

* metres, map frame right-handed, Z up; poses are ``[x, y, z, qx, qy, qz, qw]``;
* every furniture pose is the centre of its bounding box; ``size`` is
  ``(depth, width, height)`` along its own x, y, z (the semantic map's
  ``depthOfObject``/``widthOfObject``/``heightOfObject``); furniture is rotated about +z only;
* a counter's front (where a person stands: SinkArea, IslandArea, OvenArea,
  Fridge, Cupboard, Dishwasher) is its **+x** face, as the SinkArea of the real
  iai kitchen (RvYS map: identity rotation, backed against a wall at smaller x);
* the person eating sits at the DiningTable's ``Kitchen.seat_side`` face
  (``"+x"``, ``"-x"``, ``"+y"``, ``"-y"`` in the table frame);
* every kitchen leaves at least :data:`FREE_DEPTH` metres of free floor in front
  of the SinkArea and at the seat side (:meth:`Kitchen.check`);
* the semantic map writes ``knowrob:translation`` "x y z" and
  ``knowrob:quaternion`` "w x y z" (the RvYS map's order).

Individual names are ``<Class>_<id>``; :meth:`Kitchen.renamed` gives every
episode its own ids so that no fact repeats across episodes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from sim.vr.vrlog import MapEntity, make_id, semantic_map_text

__all__ = [
    "FREE_DEPTH", "FRONT_FACE", "Furniture", "Kitchen", "KITCHENS", "kitchen", "semantic_map_owl",
    "write_kitchen_map",
]

#: Free floor (metres) required in front of the sink counter and at the seat side.
FREE_DEPTH = 0.9
#: The face of a counter a person stands at.
FRONT_FACE = "+x"
#: Wall thickness and height, metres.
WALL = (0.1, 2.5)

_FACE_AXES = {"+x": (0, 1.0), "-x": (0, -1.0), "+y": (1, 1.0), "-y": (1, -1.0)}


@dataclass(frozen=True)
class Furniture:
    """A piece of furniture: an oriented box.

    Attributes
    ----------
    name : individual local name, unique within the kitchen (``"SinkArea_Rs1a"``).
    cls : KnowRob class local name (``"SinkArea"``).
    position : (x, y, z), metres, map; the centre of the bounding box.
    yaw : radians about +z.
    size : (depth, width, height), metres, along its own x, y, z.
    supporting : its top face is a horizontal surface objects stand on.
    """

    name: str
    cls: str
    position: tuple[float, float, float]
    yaw: float
    size: tuple[float, float, float]
    supporting: bool

    def pose(self) -> list[float]:
        """``[x, y, z, qx, qy, qz, qw]``, metres, map."""
        return [*map(float, self.position), 0.0, 0.0, math.sin(self.yaw / 2), math.cos(self.yaw / 2)]

    @property
    def top_z(self) -> float:
        """Height of the top face, metres, map."""
        return float(self.position[2] + self.size[2] / 2)

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The furniture's x and y axes in the map, unit vectors, shape (2,) each."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([c, s]), np.array([-s, c])

    def footprint(self) -> np.ndarray:
        """Corners of the floor rectangle, shape (4, 2), metres, map, counter-clockwise."""
        ax, ay = self.axes
        hx, hy = self.size[0] / 2, self.size[1] / 2
        c = np.asarray(self.position[:2], dtype=float)
        return np.array([c - hx * ax - hy * ay, c + hx * ax - hy * ay, c + hx * ax + hy * ay, c - hx * ax + hy * ay])

    def face(self, face: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """A vertical face: its centre (2,), outward normal (2,), the direction along it (2,)
        (the normal turned +90°) and its half length, metres, map. ``face`` is ``"+x"``,
        ``"-x"``, ``"+y"`` or ``"-y"`` in the furniture frame."""
        if face not in _FACE_AXES:
            raise ValueError(f"expected a face among {sorted(_FACE_AXES)!r}, got {face!r}")
        k, sign = _FACE_AXES[face]
        ax, ay = self.axes
        normal = sign * (ax if k == 0 else ay)
        centre = np.asarray(self.position[:2], dtype=float) + normal * self.size[k] / 2
        along = np.array([-normal[1], normal[0]])
        return centre, normal, along, self.size[1 - k] / 2

    def to_local(self, xy) -> np.ndarray:
        """Map (x, y) points, shape (..., 2), in the furniture frame (x, y)."""
        ax, ay = self.axes
        d = np.asarray(xy, dtype=float) - np.asarray(self.position[:2])
        return np.stack([d @ ax, d @ ay], axis=-1)

    def from_local(self, uv) -> np.ndarray:
        """Furniture-frame (x, y) points, shape (..., 2), in the map."""
        ax, ay = self.axes
        uv = np.asarray(uv, dtype=float)
        return np.asarray(self.position[:2]) + uv[..., :1] * ax + uv[..., 1:2] * ay


def _region(centre: np.ndarray, normal: np.ndarray, along: np.ndarray, half: float, depth: float) -> np.ndarray:
    return np.array([centre - half * along, centre + half * along,
                     centre + half * along + depth * normal, centre - half * along + depth * normal])


def polygons_overlap(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether two convex polygons, shape (n, 2), overlap with positive area (separating axes)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for e in edges:
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + tol * np.linalg.norm(n) or pb.max() <= pa.min() + tol * np.linalg.norm(n):
                return False
    return True


@dataclass(frozen=True)
class Kitchen:
    """A kitchen: a floor rectangle and its furniture.

    Attributes
    ----------
    name : ``"vr_like_real"``, ``"vr_var1"`` … ``"robot_similar"``, ``"robot_modified"``.
    room : (xmin, ymin, xmax, ymax), metres, map; the floor rectangle.
    furniture : every piece, walls and floor included.
    seat_side : the DiningTable face the person sits at, in the table frame.
    """

    name: str
    room: tuple[float, float, float, float]
    furniture: tuple[Furniture, ...]
    seat_side: str

    def by_class(self, cls: str) -> list[Furniture]:
        """The furniture of class ``cls`` (exact local name)."""
        return [f for f in self.furniture if f.cls == cls]

    def surface(self, cls: str) -> Furniture:
        """The single piece of class ``cls``; KeyError if none, ValueError if several."""
        found = self.by_class(cls)
        if not found:
            raise KeyError(f"expected one {cls} in kitchen {self.name!r}, got none")
        if len(found) > 1:
            raise ValueError(f"expected one {cls} in kitchen {self.name!r}, got {[f.name for f in found]!r}")
        return found[0]

    def get(self, name: str) -> Furniture:
        """The piece named ``name``; KeyError otherwise."""
        for f in self.furniture:
            if f.name == name:
                return f
        raise KeyError(f"expected a furniture name of kitchen {self.name!r}, got {name!r}")

    def renamed(self, suffix: str) -> "Kitchen":
        """The same kitchen with every furniture id replaced by one derived from ``suffix``."""
        pieces = []
        for f in self.furniture:
            prefix = f.name.rsplit("_", 1)[0]
            pieces.append(replace(f, name=f"{prefix}_{make_id(suffix, f.name)}"))
        return replace(self, furniture=tuple(pieces))

    def front_region(self, piece: Furniture, depth: float = FREE_DEPTH) -> np.ndarray:
        """The floor rectangle ``depth`` deep in front of a counter's front face, shape (4, 2)."""
        return _region(*piece.face(FRONT_FACE), depth)

    def seat_region(self, depth: float = FREE_DEPTH) -> np.ndarray:
        """The floor rectangle ``depth`` deep at the table's seat side, shape (4, 2)."""
        return _region(*self.surface("DiningTable").face(self.seat_side), depth)

    def obstacles(self) -> list[Furniture]:
        """Everything standing on the floor (all but the Floor)."""
        return [f for f in self.furniture if f.cls != "Floor"]

    def check(self) -> None:
        """Raise ValueError unless the layout is sound: unique names, one SinkArea and one
        DiningTable, everything inside the room, no two pieces overlapping, and
        :data:`FREE_DEPTH` free floor in front of the sink counter and at the seat side."""
        names = [f.name for f in self.furniture]
        if len(set(names)) != len(names):
            raise ValueError(f"expected unique furniture names in {self.name!r}, got {sorted(names)!r}")
        self.surface("SinkArea"), self.surface("DiningTable")
        x0, y0, x1, y1 = self.room
        obstacles = self.obstacles()
        for f in obstacles:
            fp = f.footprint()
            if fp[:, 0].min() < x0 - 1e-9 or fp[:, 0].max() > x1 + 1e-9 or fp[:, 1].min() < y0 - 1e-9 or fp[:, 1].max() > y1 + 1e-9:
                raise ValueError(f"expected {f.name} inside the room {self.room!r} of {self.name!r}, got corners {fp.round(3).tolist()!r}")
        for i, a in enumerate(obstacles):
            for b in obstacles[i + 1:]:
                if polygons_overlap(a.footprint(), b.footprint()):
                    raise ValueError(f"expected no overlap in {self.name!r}, got {a.name} and {b.name}")
        for label, region in (("in front of the SinkArea", self.front_region(self.surface("SinkArea"))),
                              ("at the seat side", self.seat_region())):
            for f in obstacles:
                if polygons_overlap(region, f.footprint()):
                    raise ValueError(f"expected {FREE_DEPTH} m free floor {label} in {self.name!r}, got {f.name} there")


def _piece(cls: str, x: float, y: float, yaw_deg: float, depth: float, width: float, height: float,
           supporting: bool = False) -> Furniture:
    """A piece standing on the floor; :func:`_kitchen` names it."""
    return Furniture(cls, cls, (x, y, height / 2), math.radians(yaw_deg), (depth, width, height), supporting)


def _shell(room: tuple[float, float, float, float]) -> list[Furniture]:
    """Floor (top at z = 0) and four walls inside the room rectangle."""
    x0, y0, x1, y1 = room
    t, h = WALL
    w, d = x1 - x0, y1 - y0
    floor = Furniture("Floor", "Floor", ((x0 + x1) / 2, (y0 + y1) / 2, -0.025), 0.0, (w, d, 0.05), True)
    walls = [
        _piece("Wall", (x0 + x1) / 2, y0 + t / 2, 0, w, t, h),
        _piece("Wall", (x0 + x1) / 2, y1 - t / 2, 0, w, t, h),
        _piece("Wall", x0 + t / 2, (y0 + y1) / 2, 0, t, d - 2 * t, h),
        _piece("Wall", x1 - t / 2, (y0 + y1) / 2, 0, t, d - 2 * t, h),
    ]
    return [floor, *walls]


def _kitchen(name: str, room: tuple[float, float, float, float], seat_side: str, pieces: list[Furniture]) -> Kitchen:
    """A checked kitchen whose pieces are named ``<Class>_<4 characters>`` from the kitchen's name."""
    named = [replace(f, name=f"{f.cls}_{make_id(name, f.cls, i)[:4]}") for i, f in enumerate(_shell(room) + pieces)]
    k = Kitchen(name, room, tuple(named), seat_side)
    k.check()
    return k


def _robot_similar(name: str = "robot_similar", d: dict | None = None) -> Kitchen:
    """The robot's kitchen; ``d`` perturbs it (metres) for the VR kitchen like it."""
    d = d or {}
    g = d.get
    return _kitchen(name, (0.0, 0.0, 5.0, 4.2), "+y", [
        _piece("SinkArea", 0.415 + g("sx", 0), 1.5 + g("sy", 0), 0, 0.62, 1.8 + g("sw", 0), 0.86 + g("sh", 0), True),
        _piece("Dishwasher", 0.405, 0.355, 0, 0.6, 0.45, 0.82),
        _piece("OvenArea", 0.415, 2.82 + g("oy", 0), 0, 0.62, 0.8, 0.86),
        _piece("Fridge", 0.43, 3.6 + g("oy", 0), 0, 0.65, 0.7, 1.8),
        _piece("IslandArea", 2.35 + g("ix", 0), 3.15 + g("iy", 0), 180, 0.8, 1.8 + g("iw", 0), 0.9, True),
        _piece("DiningTable", 3.0 + g("tx", 0), 0.9 + g("ty", 0), g("tyaw", 0), 1.2 + g("td", 0), 0.8 + g("tw", 0),
               0.74 + g("th", 0), True),
        _piece("Cupboard", 4.67, 3.2, 180, 0.45, 1.0, 2.0),
    ])


def _build() -> dict[str, Kitchen]:
    ks = [
        _robot_similar(),
        _robot_similar("vr_like_real", {"sx": 0.005, "sy": 0.06, "sw": -0.06, "sh": 0.03, "oy": 0.02, "ix": 0.05,
                                        "iy": 0.03, "iw": -0.08, "tx": 0.08, "ty": 0.04, "tyaw": 2.0, "td": -0.05,
                                        "tw": 0.04, "th": 0.02}),
        # Sink counter turned by 90° against the south wall, long table, seat at -y.
        _kitchen("vr_var1", (0.0, 0.0, 6.0, 4.5), "-y", [
            _piece("SinkArea", 2.0, 0.405, 90, 0.6, 2.4, 0.92, True),
            _piece("Dishwasher", 0.45, 0.405, 90, 0.6, 0.6, 0.85),
            _piece("Fridge", 3.65, 0.43, 90, 0.65, 0.7, 1.8),
            _piece("OvenArea", 0.415, 2.2, 0, 0.62, 0.9, 0.9),
            _piece("IslandArea", 4.6, 2.6, 90, 0.9, 1.6, 0.92, True),
            _piece("DiningTable", 2.3, 3.3, 0, 1.6, 0.9, 0.76, True),
            _piece("Cupboard", 4.8, 4.145, -90, 0.5, 1.2, 2.0),
        ]),
        # Short low counter turned by 180° against the east wall, square table turned by 30°.
        _kitchen("vr_var2", (0.0, 0.0, 5.5, 5.0), "-x", [
            _piece("SinkArea", 5.07, 2.5, 180, 0.65, 1.2, 0.80, True),
            _piece("Fridge", 5.07, 3.6, 180, 0.65, 0.75, 1.8),
            _piece("Dishwasher", 5.095, 1.5, 180, 0.6, 0.6, 0.82),
            _piece("OvenArea", 3.5, 4.585, -90, 0.62, 1.0, 0.85),
            _piece("IslandArea", 1.2, 3.8, 0, 0.8, 1.4, 0.9, True),
            _piece("DiningTable", 3.1, 2.2, 30, 0.9, 0.9, 0.72, True),
            _piece("Cupboard", 0.355, 1.5, 0, 0.5, 1.2, 2.0),
        ]),
        # Long high counter turned by -90° against the north wall, table turned by 45°.
        _kitchen("vr_var3", (0.0, 0.0, 6.0, 5.0), "+x", [
            _piece("SinkArea", 2.5, 4.595, -90, 0.6, 2.6, 0.95, True),
            _piece("Fridge", 4.3, 4.57, -90, 0.65, 0.8, 1.8),
            _piece("Dishwasher", 0.8, 4.595, -90, 0.6, 0.6, 0.85),
            _piece("OvenArea", 5.585, 3.0, 180, 0.62, 1.0, 0.9),
            _piece("IslandArea", 4.5, 1.5, 90, 0.9, 1.8, 0.95, True),
            _piece("DiningTable", 1.8, 1.6, 45, 1.4, 0.9, 0.78, True),
            _piece("Cupboard", 0.355, 3.0, 0, 0.5, 1.2, 2.0),
        ]),
        # Sink counter in the south-west corner, table in the north-east corner.
        _kitchen("robot_modified", (0.0, 0.0, 5.0, 4.5), "-x", [
            _piece("SinkArea", 0.415, 0.855, 0, 0.62, 1.5, 0.88, True),
            _piece("IslandArea", 2.6, 0.8, 90, 0.8, 1.4, 0.9, True),
            _piece("Fridge", 0.6, 4.07, -90, 0.65, 0.7, 1.8),
            _piece("OvenArea", 0.415, 2.5, 0, 0.62, 0.8, 0.86),
            _piece("Dishwasher", 3.9, 0.405, 90, 0.6, 0.6, 0.85),
            _piece("DiningTable", 4.44, 3.945, 0, 0.9, 0.8, 0.74, True),
            _piece("Cupboard", 2.2, 4.145, -90, 0.5, 1.2, 2.0),
        ]),
    ]
    return {k.name: k for k in ks}


#: The six kitchens by name.
KITCHENS: dict[str, Kitchen] = _build()


def kitchen(name: str) -> Kitchen:
    """The kitchen called ``name``; ValueError listing the names for an unknown one."""
    try:
        return KITCHENS[name]
    except KeyError:
        raise ValueError(f"expected a kitchen among {sorted(KITCHENS)!r}, got {name!r}") from None


def semantic_map_owl(kitchen: Kitchen, map_id: str, extra: tuple = ()) -> str:
    """SemanticMap.owl text of a kitchen: its furniture (static) plus ``extra``
    :class:`sim.vr.vrlog.MapEntity` items (the dynamic objects, hands and head of an
    episode). The map individual is ``u-map:SemanticEnvironmentMap_<map_id>``."""
    entities = [MapEntity(f.name, f.cls, tuple(f.pose()), f.size, False) for f in kitchen.furniture]
    return semantic_map_text([*entities, *extra], map_id)


def write_kitchen_map(kitchen: Kitchen, out_dir: str | Path) -> Path:
    """Write ``<out_dir>/<kitchen.name>/SemanticMap.owl`` (map id = the kitchen's name); returns its path."""
    path = Path(out_dir) / kitchen.name / "SemanticMap.owl"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(semantic_map_owl(kitchen, kitchen.name), encoding="utf-8")
    return path
