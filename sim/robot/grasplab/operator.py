"""The simulated VR operator: which grasp a person demonstrates on each object, and how they move.

SIMULATED: no person is involved. :data:`GRASPS` is the one table of the operator's choices, in
each object's frame (``sim/models/grasp/README.md``; metres, rad): the tool-frame pose of the
hand at the moment the fingers start closing, the pre-shape the hand has on the way and the
closure the fingers are commanded to, and how deep the operator squeezes past it. The choices are the author's, made the way a person
grasps these objects (power grasps across handles, necks, rims and arms with the palm on
top, the thumb opposing the fingers and kept off the table; the cup and the carafe from above;
the flat wrench pinched from above, fingertips and thumb at table level, the scissors' loops
pinched by the index alone and squeezed deeper)
and checked in the lab's physics with the robot at ground-truth poses (each demonstration lifts
its object).

:func:`operator_motion` turns a choice into a controller trajectory with human variability:
movement time, a curved path from the "up" pose (the hand 0.25 m above the grasp) with a
random bow, the approach direction tilted by a few degrees, a landing error of a few
millimetres, and a physiological tremor of 0.3 mm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kb.pose import matrix_from_pose, pose_compose, pose_from_matrix, quaternion_slerp

__all__ = ["Grasp", "GRASPS", "PinchShape", "PINCH_65", "PINCH_65_DEEP", "pinch_tool2obj", "grasp_of", "comfortable_tool2obj",
           "OperatorMotion", "operator_motion", "palm_down", "claw_down"]

_POWER = (0.0, 1.3, 1.3, 1.0) * 3 + (0.0, 1.55, 0.3, 0.2)
_POWER_PRE = (0.0, 0.15, 0.1, 0.05) * 3 + (0.0, 1.55, 0.0, 0.0)
_CLAW = (0.0, 1.5, 0.6, 0.4) * 3 + (0.0, 0.7, 0.5, 0.3)
_CLAW_PRE = (0.0, 0.9, 0.2, 0.1) * 3 + (0.0, 0.15, 0.0, 0.0)
#: Palm-down power grasps: the tool frame is 0.03 m in front of the palm's face (hand16.json) and
#: the pre-shaped thumb lies along the fingers' direction under the palm, its tip 0.135 m out;
#: the handle's near side is placed 3 mm beyond the thumb's tip and the palm 5 mm above its top.
_THUMB_CLEAR, _PALM_TO_TOOL, _PALM_GAP = 0.0285, 0.03, 0.005
#: The pre-shaped thumb's underside is 0.5 mm below the tool frame; on a handle lower than the
#: thumb (wrench, scissors, hammer) the palm stays higher, so that the thumb rests 2.5 mm above
#: the table beside the handle instead of landing on the table and propping the hand up.
_TOOL_FLOOR = 0.0


def _tool2obj(x_axis: tuple[float, float, float], y_axis: tuple[float, float, float],
              position: tuple[float, float, float]) -> tuple[float, ...]:
    """The tool frame's pose in the object frame from its x and y axes (object frame) and origin."""
    x = np.asarray(x_axis, float) / np.linalg.norm(x_axis)
    y = np.asarray(y_axis, float) - np.dot(y_axis, x) * x
    y /= np.linalg.norm(y)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, np.cross(x, y), position
    return tuple(pose_from_matrix(m))


def palm_down(centre: tuple[float, float, float], along: tuple[float, float, float], half_width: float,
              half_height: float, normal: tuple[float, float, float] = (0.0, 0.0, -1.0)) -> tuple[float, ...]:
    """A power grasp with the palm on top of a handle: ``centre`` of the handle's cross-section,
    the handle ``along`` hand +y, the palm's normal (hand +x) ``normal``; the handle is
    ``2 half_width`` across (along the fingers) and ``2 half_height`` high (along the normal).
    With the palm straight down the tool frame stays :data:`_TOOL_FLOOR` above the table."""
    n, a = np.asarray(normal, float), np.asarray(along, float)
    fingers = np.cross(n, a) / np.linalg.norm(np.cross(n, a))
    tool = np.asarray(centre, float) - (_THUMB_CLEAR + half_width) * fingers \
        + (_PALM_TO_TOOL - _PALM_GAP - half_height) * n
    if n[2] < -0.99:  # palm straight down: the thumb beside the handle, above the table (z = 0)
        tool[2] = max(float(tool[2]), _TOOL_FLOOR)
    return _tool2obj(normal, along, tuple(tool.tolist()))


def _power(centre: tuple[float, float, float], along: tuple[float, float, float], half_width: float,
           half_height: float, note: str, normal: tuple[float, float, float] = (0.0, 0.0, -1.0),
           pivot: tuple[float, float, float] | None = None) -> "Grasp":
    return Grasp(palm_down(centre, along, half_width, half_height, normal), _POWER_PRE, _POWER, note,
                 centre if pivot is None else pivot, normal)


@dataclass(frozen=True)
class PinchShape:
    """A pinch's hand: index and middle (joints 1-3) and thumb (joints 0-3) angles before and after closing (rad),
    the tilt of the palm's normal from straight down (rad, about hand +y), the fingertips' centre in the tool frame.

    Solved by forward kinematics of ``hand16.json`` (the author's choice, as a person shapes a pinch):
    the thumb under the palm opposes the index and middle fingertips, the three tips (link 3 ends) at
    one height and the lowest points of the hand (every other joint and the palm at least 15 mm
    higher; the ring curled out of the way), their gap the object's width + 19 mm (two tip
    diameters' worth) + 20 mm before closing and that less 36 mm after (the fingers close
    16 mm into the object, the squeeze presses).
    """

    fingers_pre: tuple[float, float, float]
    thumb_pre: tuple[float, float, float, float]
    fingers_closed: tuple[float, float, float]
    thumb_closed: tuple[float, float, float, float]
    tilt: float
    centre: tuple[float, float, float]

    def angles(self, closed: bool) -> tuple[float, ...]:
        """The 16 joint angles (index, middle, ring, thumb) of the pre-shape or the closure."""
        f, t = (self.fingers_closed, self.thumb_closed) if closed else (self.fingers_pre, self.thumb_pre)
        return (0.0, *f) * 2 + (0.0, 1.5, 1.5, 1.0) + t


#: The pinch shape for an object 65 mm across (solved as :class:`PinchShape` says).
PINCH_65 = PinchShape((0.464, 0.454, 0.253), (0.207, 0.562, 0.13, 0.136), (0.48, 0.645, 0.395),
                      (0.213, 0.801, 0.014, 0.001), math.atan2(0.3791, 0.9254), (0.0525, -0.015, 0.0215))


#: The pinch shape for the scissors: :data:`PINCH_65` with the closure driven 2.2 times as far from
#: the pre-shape (within the joints' limits): on so light an object the fingers press while closing, so
#: the squeeze that follows does not flick it (tried on a development seed: 1.0 times lifted 11 of 16
#: demonstrations, 2.2 times 15 of 16).
PINCH_65_DEEP = PinchShape(PINCH_65.fingers_pre, PINCH_65.thumb_pre, (0.499, 0.874, 0.565), (0.22, 1.088, 0.0, 0.0),
                           PINCH_65.tilt, PINCH_65.centre)


def pinch_tool2obj(shape: PinchShape, centre: tuple[float, float, float],
                   thumb_side: tuple[float, float, float]) -> tuple[float, ...]:
    """The tool frame's pose in the object frame for ``shape`` with the fingertips' centre on
    ``centre`` and the thumb towards ``thumb_side`` (horizontal), the fingers on the opposite side."""
    t = shape.tilt
    a = np.array([math.sin(t), 0.0, -math.cos(t)])  # fingertips -> thumb tip, tool frame
    d = np.array([math.cos(t), 0.0, math.sin(t)])  # down, tool frame
    side = np.asarray(thumb_side, float) / np.linalg.norm(thumb_side)
    down = np.array([0.0, 0.0, -1.0])
    rot = np.column_stack([side, down, np.cross(side, down)]) @ np.column_stack([a, d, np.cross(a, d)]).T
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rot, np.asarray(centre, float) - rot @ np.asarray(shape.centre)
    return tuple(pose_from_matrix(m))


def _pinch(shape: PinchShape, centre: tuple[float, float, float], thumb_side: tuple[float, float, float],
           note: str, flippable: bool) -> "Grasp":
    return Grasp(pinch_tool2obj(shape, centre, thumb_side), shape.angles(False), shape.angles(True), note, centre,
                 (0.0, 0.0, -1.0), flippable)


#: The index's abduction that turns its tip in line with the thumb's (tool y -0.017 against the
#: thumb's -0.015 closed; forward kinematics of ``hand16.json``), and the curl of a finger kept away.
_INDEX_TO_THUMB, _CURLED = -0.17, (0.0, 1.5, 1.5, 1.0)


def _index_pinch(shape: PinchShape, centre: tuple[float, float, float], thumb_side: tuple[float, float, float],
                 note: str, squeeze: float) -> "Grasp":
    """``shape`` with the index alone against the thumb: two fingers against the thumb push it back under
    the squeeze on a light object, one finger in line with it does not; the middle curls away with the ring."""
    def one(angles: tuple[float, ...]) -> tuple[float, ...]:
        return (_INDEX_TO_THUMB, *angles[1:4], *_CURLED, *angles[8:])

    return Grasp(pinch_tool2obj(shape, centre, thumb_side), one(shape.angles(False)), one(shape.angles(True)), note,
                 centre, (0.0, 0.0, -1.0), True, squeeze)


def _claw(fingers: tuple[float, float, float], position: tuple[float, float, float], pivot: tuple[float, float, float],
          note: str) -> "Grasp":
    return Grasp(claw_down(fingers, position), _CLAW_PRE, _CLAW, note, pivot, (0.0, 0.0, -1.0))


def claw_down(fingers: tuple[float, float, float], position: tuple[float, float, float]) -> tuple[float, ...]:
    """The palm flat on top of a rim or neck, the fingers pointing along ``fingers`` (horizontal)."""
    f = np.asarray(fingers, float)
    down = np.array([0.0, 0.0, -1.0])
    return _tool2obj(tuple(down), tuple(np.cross(f, down)), position)


@dataclass(frozen=True)
class Grasp:
    """One demonstrated grasp: ``tool2obj`` pose, 16 pre-shape and 16 closure angles (rad), a note."""

    tool2obj: tuple[float, ...]
    preshape: tuple[float, ...]
    closure: tuple[float, ...]
    note: str
    pivot: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] = (0.0, 0.0, -1.0)
    flippable: bool = True
    #: How far the operator squeezes past the closure, in multiples of the shared
    #: :data:`~sim.robot.grasplab.hand.SQUEEZE` (their tracked finger angles go on while the object
    #: stops the simulated fingers).
    squeeze: float = 1.0

    def flipped(self) -> tuple[float, ...]:
        """The same grasp from the other side: ``tool2obj`` turned by pi about ``normal`` through ``pivot``."""
        n = np.asarray(self.normal, float) / np.linalg.norm(self.normal)
        turn = np.eye(4)
        turn[:3, :3] = 2.0 * np.outer(n, n) - np.eye(3)
        turn[:3, 3] = np.asarray(self.pivot) - turn[:3, :3] @ np.asarray(self.pivot)
        return tuple(pose_from_matrix(turn @ matrix_from_pose(list(self.tool2obj))))


_S12, _C12 = math.sin(math.radians(12)), math.cos(math.radians(12))

#: The operator's grasp per object (object frame). SIMULATED choices, see the module docstring.
GRASPS: dict[str, Grasp] = {
    "screwdriver": _power((-0.057, 0.0, 0.016), (1, 0, 0), 0.014, 0.016,
                          "power grasp across the middle of the handle, palm on top"),
    "cup": Grasp(claw_down((1, 0, 0), (0.03, -0.0165, 0.07)), _CLAW_PRE[:12] + (0.0, 1.2, 0.0, 0.0),
                 _CLAW[:12] + (0.0, 1.45, 0.4, 0.2),
                 "from above: palm on the rim, fingers down the far wall, the thumb bent under the palm against "
                 "the near wall (stretched down it, the thumb would reach the table before the palm the rim), "
                 "handle aside", (0.0, -0.0165, 0.0), (0.0, 0.0, -1.0)),
    "carafe": _claw((1, 0, 0), (0.035, 0.0, 0.225), (0.0, 0.0, 0.0), "from above around the neck, palm on the lip"),
    "telephone": _power((0.0, 0.0, 0.032), (1, 0, 0), 0.0175, 0.013,
                        "power grasp across the handset's grip between ear and mouth pieces"),
    "valve": _power((0.045, 0.0, 0.125), (0, 1, 0), 0.007, 0.007,
                    "power grasp over a segment of the hand wheel's rim, fingers curling inwards", pivot=(0.0, 0.0, 0.125)),
    "hammer": _power((-0.05, 0.0025, 0.015), (1, 0, 0), 0.015, 0.012,
                     "power grasp across the handle, a third of the way from its end"),
    "wrench": _pinch(PINCH_65, (0.08, 0.0008, 0.012), (0, 1, 0),
                     "pinch across the jaw head's 65 mm from above: the index and middle fingertips on one side "
                     "(30 mm apart along the wrench), the thumb on the other, all three at 12 mm above the table "
                     "on the 22 mm high faces (a palm-down power grasp closes above so flat an object)", True),
    "skillet": _power((0.173 - 0.0865, 0.0, 0.055), (_C12, 0, _S12), 0.014, 0.009,
                      "power grasp across the handle near the pan, palm on top, tilted with it", (_S12, 0, -_C12)),
    "scissors": _index_pinch(PINCH_65_DEEP, (-0.06, 0.0, 0.0085), (0, 1, 0),
                             "pinch across both finger loops' 80 mm from above, the index fingertip on one loop's "
                             "outer face and the thumb on the other's, 8.5 mm above the table on the 14 mm high "
                             "loops; the middle and ring curled away (a palm-down power grasp sweeps so flat and "
                             "light an object along the table); squeezed 2.2 times as deep as the shared squeeze "
                             "(once as deep, the robot's squeeze from the shallow recorded closure held 3 of 8 "
                             "trials on a development seed)", 2.2),
    "lamp": _power((0.05 - 0.07, 0.0, 0.24), (1, 0, 0), 0.011, 0.011, "power grasp around the arm next to the post"),
}


def comfortable_tool2obj(grasp: "Grasp", obj2map: list[float], operator: tuple[float, float] = (0.0, 0.0)) -> list[float]:
    """The variant of ``grasp`` (as tabled or flipped) a person standing at ``operator`` (map x, y)
    uses on the object at ``obj2map``: the one whose fingers point away from them."""
    away = np.array([obj2map[0] - operator[0], obj2map[1] - operator[1], 0.0])
    if not grasp.flippable:
        return list(grasp.tool2obj)
    for tool2obj in (list(grasp.tool2obj), list(grasp.flipped())):
        fingers = matrix_from_pose(pose_compose(obj2map, tool2obj))[:3, 2]
        if float(np.dot(fingers, away)) >= 0.0:
            return tool2obj
    return list(grasp.tool2obj)


def grasp_of(name: str) -> Grasp:
    """The operator's grasp of object ``name``; ValueError naming the known objects otherwise."""
    if name not in GRASPS:
        raise ValueError(f"expected an object in {sorted(GRASPS)}, got {name!r}")
    return GRASPS[name]


@dataclass(frozen=True)
class OperatorMotion:
    """A controller trajectory: times (T,), s; tool poses (T, 7), map; when closing starts and ends, s."""

    times: np.ndarray
    tool: np.ndarray
    close_start: float
    close_end: float
    lift_end: float


def _with_error(grasp2map: list[float], rng: np.random.Generator) -> list[float]:
    """The landing pose: a few mm of position error and a degree or two about each axis."""
    err = rng.normal(0.0, 1.0, 6) * np.array([0.002, 0.002, 0.0015, 0.02, 0.02, 0.03])
    angle = float(np.linalg.norm(err[3:]))
    axis = err[3:] / angle if angle > 0 else np.array([0.0, 0.0, 1.0])
    dq = [*(axis * math.sin(angle / 2)), math.cos(angle / 2)]
    return pose_compose(grasp2map, [*err[:3], *dq])


def operator_motion(grasp2map: list[float], rng: np.random.Generator, rate: float = 30.0) -> OperatorMotion:
    """The operator's hand from the "up" pose to ``grasp2map`` (tool frame, map), closing, lifting.

    Up pose: 0.25 m above the grasp along the approach, tilted by up to ~8 degrees; the path
    bows sideways by up to 4 cm; reach takes 1.6-2.6 s with a minimum-jerk speed profile.
    """
    goal = _with_error(grasp2map, rng)
    start_q = _with_error([0.0, 0.0, 0.0, *goal[3:]], rng)[3:]
    start_q = _with_error([0.0, 0.0, 0.0, *start_q], rng)[3:]
    reach = float(rng.uniform(1.6, 2.6))
    tilt = rng.normal(0.0, 0.07, 2)
    up = np.array(goal[:3]) + 0.25 * np.array([math.sin(tilt[0]), math.sin(tilt[1]), 1.0])
    bow = rng.normal(0.0, 0.02, 3) * np.array([1.0, 1.0, 0.3])
    closing, hold, lift = 0.8, 0.4, 1.2
    times = np.arange(0.0, reach + closing + hold + lift + 1e-9, 1.0 / rate)
    tool = np.zeros((len(times), 7))
    for i, t in enumerate(times):
        if t <= reach:
            s = t / reach
            s = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
            pos = up + s * (np.array(goal[:3]) - up) + math.sin(math.pi * s) * bow
            quat = quaternion_slerp(start_q, goal[3:], [min(1.0, 1.25 * s)])[0]
        elif t <= reach + closing + hold:
            pos, quat = np.array(goal[:3]), np.array(goal[3:])
        else:
            s = min(1.0, (t - reach - closing - hold) / lift)
            pos, quat = np.array(goal[:3]) + np.array([0.0, 0.0, 0.15 * (3 * s * s - 2 * s ** 3)]), np.array(goal[3:])
        tool[i, :3] = pos + rng.normal(0.0, 0.0003, 3)
        tool[i, 3:] = quat
    return OperatorMotion(times, tool, reach, reach + closing, float(times[-1]))
