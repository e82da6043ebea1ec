"""Write the project's robot descriptions: sim/models/pr2.urdf and sim/models/boxy.urdf.

Both are written from the numbers below (no public robot description is used), except the
base's footprint (length x width), which comes from the robot body's data file
``ontology/robots/<name>.json`` (read as data):

* ``pr2``: PR2-like. A 0.66 x 0.66 m base, a prismatic torso (0-0.30 m), two 7-DoF
  arms (shoulder pan, shoulder lift, upper-arm roll, elbow flex, forearm roll, wrist
  flex, wrist roll) with the PR2's link lengths (0.10 + 0.40 + 0.321 m to the wrist,
  0.18 m wrist to tool frame) and joint limits (the rolls, continuous on the real robot,
  are limited to +-pi so that IK respects limits), parallel grippers and a pan/tilt head
  whose camera is at 1.28-1.58 m.
* ``boxy``: Boxy-like. A 0.84 x 0.64 m base, a fixed torso with two 7-DoF arms of the
  same joint order with KUKA-LWR-like limits (+-170 deg rolls, +-120 deg flexes) and a
  0.70 m reach (0.30 + 0.28 m to the wrist, 0.12 m to the tool frame), and a pan/tilt
  camera on a mast at 1.50 m.

Frames: each base's origin is the centre of its footprint on the floor, +x forward,
+z up. Every gripper has a ``<side>_tool_frame`` link between its fingertips with +x
the approach direction (out of the palm), +y the finger opening direction and +z the
back of the hand; the camera link ``camera`` looks along +x.

Usage: python sim/models/make_urdf.py [--out sim/models]
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The robot bodies' data files (see ``ontology/robots/README.md``).
ROBOT_FILES = HERE.parents[1] / "ontology" / "robots"
PI = math.pi

GREY, WHITE, DARK, BLUE = "0.55 0.55 0.6 1", "0.9 0.9 0.9 1", "0.2 0.2 0.22 1", "0.2 0.35 0.7 1"


def _inertia(mass: float, size: tuple[float, float, float]) -> str:
    x, y, z = size
    k = mass / 12.0
    return (f'<inertial><origin xyz="0 0 0"/><mass value="{mass:g}"/>'
            f'<inertia ixx="{k * (y * y + z * z):.5g}" iyy="{k * (x * x + z * z):.5g}" izz="{k * (x * x + y * y):.5g}" '
            f'ixy="0" ixz="0" iyz="0"/></inertial>')


def link(name: str, size: tuple[float, float, float] | None = None, centre: tuple[float, float, float] = (0, 0, 0),
         mass: float = 1.0, rgba: str = GREY, collide: bool = True) -> str:
    """A link with one box (visual and, if ``collide``, collision) centred at ``centre``."""
    if size is None:
        return f'  <link name="{name}">{_inertia(0.01, (0.01, 0.01, 0.01))}</link>\n'
    xyz = " ".join(f"{c:g}" for c in centre)
    box = f'<origin xyz="{xyz}"/><geometry><box size="{size[0]:g} {size[1]:g} {size[2]:g}"/></geometry>'
    out = f'  <link name="{name}">\n    {_inertia(mass, size)}\n'
    out += f'    <visual>{box}<material name="{name}_m"><color rgba="{rgba}"/></material></visual>\n'
    if collide:
        out += f"    <collision>{box}</collision>\n"
    return out + "  </link>\n"


def joint(name: str, kind: str, parent: str, child: str, xyz: tuple[float, float, float] = (0, 0, 0),
          axis: tuple[float, float, float] | None = None, limit: tuple[float, float] | None = None,
          effort: float = 100.0, velocity: float = 2.0) -> str:
    """A joint; ``limit`` is (lower, upper) in radians or metres."""
    out = f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    out += f'<origin xyz="{xyz[0]:g} {xyz[1]:g} {xyz[2]:g}" rpy="0 0 0"/>'
    if axis is not None:
        out += f'<axis xyz="{axis[0]:g} {axis[1]:g} {axis[2]:g}"/>'
    if limit is not None:
        out += f'<limit lower="{limit[0]:.5g}" upper="{limit[1]:.5g}" effort="{effort:g}" velocity="{velocity:g}"/>'
    return out + "</joint>\n"


def arm(side: str, parent: str, mount: tuple[float, float, float], lengths: tuple[float, float, float, float],
        limits: list[tuple[float, float]], thickness: float, finger_travel: float) -> str:
    """A 7-DoF arm (pan z, lift y, roll x, flex y, roll x, flex y, roll x) with a parallel gripper.

    ``lengths`` = (pan to lift, upper arm, forearm, wrist to tool frame), metres.
    """
    p = side[0]
    off, upper, fore, tool = lengths
    names = ["shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex", "forearm_roll", "wrist_flex", "wrist_roll"]
    axes = [(0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0)]
    origins = [mount, (off, 0, 0), (0, 0, 0), (upper, 0, 0), (0, 0, 0), (fore, 0, 0), (0, 0, 0)]
    t = thickness
    shapes = [((off + t, t, t), (off / 2, 0, 0)), ((t, t, t), (0, 0, 0)), ((upper - t, t * 0.9, t * 0.9), (upper / 2, 0, 0)),
              ((t * 0.8, t * 0.8, t * 0.8), (0, 0, 0)), ((fore - t, t * 0.8, t * 0.8), (fore / 2, 0, 0)),
              ((t * 0.6, t * 0.6, t * 0.6), (0, 0, 0)), None]
    out, prev = "", parent
    for name, axis, xyz, (lo, hi), shape in zip(names, axes, origins, limits, shapes):
        child = f"{p}_{name}_link"
        out += joint(f"{p}_{name}_joint", "revolute", prev, child, xyz, axis, (lo, hi), 30.0, 2.0)
        size, centre = shape if shape else (None, (0.0, 0.0, 0.0))
        out += link(child, size, centre, mass=1.0 if shape else 0.3, rgba=WHITE if "roll" in name else GREY)
        prev = child
    palm = tool * 0.55
    out += joint(f"{p}_palm_joint", "fixed", prev, f"{p}_palm_link")
    out += link(f"{p}_palm_link", (palm, 0.08, 0.05), (palm / 2, 0, 0), 0.5, DARK)
    finger = tool - palm
    for f, sign in (("l", 1.0), ("r", -1.0)):
        out += joint(f"{p}_gripper_{f}_finger_joint", "prismatic", f"{p}_palm_link", f"{p}_gripper_{f}_finger_link",
                     (palm, sign * 0.005, 0), (0, sign, 0), (0.0, finger_travel), 20.0, 0.2)
        out += link(f"{p}_gripper_{f}_finger_link", (finger + 0.01, 0.01, 0.025), (finger / 2 + 0.005, sign * 0.005, 0),
                    0.1, DARK)
    out += joint(f"{p}_tool_joint", "fixed", f"{p}_palm_link", f"{p}_tool_frame", (tool, 0, 0))
    out += link(f"{p}_tool_frame")
    return out


def head(parent: str, mount: tuple[float, float, float], pan: tuple[float, float], tilt: tuple[float, float]) -> str:
    """Pan (z) and tilt (y, positive looks down) joints and a ``camera`` link 0.08 m ahead, 0.05 m up."""
    out = joint("head_pan_joint", "revolute", parent, "head_pan_link", mount, (0, 0, 1), pan, 10.0, 3.0)
    out += link("head_pan_link", (0.08, 0.08, 0.06), (0, 0, 0.0), 0.5, DARK, collide=False)
    out += joint("head_tilt_joint", "revolute", "head_pan_link", "head_tilt_link", (0.0, 0, 0.05), (0, 1, 0), tilt, 10.0, 3.0)
    out += link("head_tilt_link", (0.12, 0.26, 0.08), (0.03, 0, 0.03), 0.5, BLUE, collide=False)
    out += joint("camera_joint", "fixed", "head_tilt_link", "camera", (0.08, 0, 0.05))
    out += link("camera")
    return out


def footprint(name: str) -> tuple[float, float]:
    """The (length, width) of robot ``name``'s base, metres, from its data file."""
    path = ROBOT_FILES / f"{name}.json"
    value = json.loads(path.read_text(encoding="utf-8")).get("footprint")
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value)):
        raise ValueError(f"expected footprint in {path} to be [length, width] metres, got {value!r}")
    return float(value[0]), float(value[1])


def pr2() -> str:
    """The PR2-like robot's URDF text."""
    out = '<?xml version="1.0"?>\n<robot name="pr2">\n'
    out += link("base_link", (*footprint("pr2"), 0.30), (0, 0, 0.15), 100.0, DARK)
    out += joint("torso_lift_joint", "prismatic", "base_link", "torso_lift_link", (-0.05, 0, 0.80), (0, 0, 1),
                 (0.0, 0.30), 1000.0, 0.1)
    # The spine reaches down into the base; its lower 0.45 m is never outside it.
    out += link("torso_lift_link", (0.28, 0.30, 0.55), (-0.05, 0, -0.17), 10.0, WHITE)
    lim = {"l": [(-0.7146, 2.2854), (-0.5236, 1.3963), (-0.65, 3.75), (-2.3213, 0.0), (-PI, PI), (-2.094, 0.0), (-PI, PI)],
           "r": [(-2.2854, 0.7146), (-0.5236, 1.3963), (-3.75, 0.65), (-2.3213, 0.0), (-PI, PI), (-2.094, 0.0), (-PI, PI)]}
    for side, y in (("left", 0.188), ("right", -0.188)):
        out += arm(side, "torso_lift_link", (0.0, y, 0.0), (0.10, 0.40, 0.321, 0.18), lim[side[0]], 0.10, 0.045)
    out += head("torso_lift_link", (0.0, 0, 0.38), (-2.9, 2.9), (-0.47, 1.2))
    return out + "</robot>\n"


def boxy() -> str:
    """The Boxy-like robot's URDF text."""
    out = '<?xml version="1.0"?>\n<robot name="boxy">\n'
    out += link("base_link", (*footprint("boxy"), 0.35), (0, 0, 0.175), 150.0, DARK)
    out += joint("torso_joint", "fixed", "base_link", "torso_link", (0.0, 0, 0.35))
    out += link("torso_link", (0.30, 0.34, 0.75), (-0.05, 0, 0.375), 30.0, WHITE)
    r170, r120 = math.radians(170), math.radians(120)
    lim = [(-r170, r170), (-r120, r120), (-r170, r170), (-r120, r120), (-r170, r170), (-r120, r120), (-r170, r170)]
    for side, y in (("left", 0.22), ("right", -0.22)):
        out += arm(side, "torso_link", (0.18, y, 0.70), (0.05, 0.30, 0.28, 0.12), lim, 0.08, 0.05)
    out += joint("mast_joint", "fixed", "base_link", "mast_link", (-0.30, 0, 0.35))
    out += link("mast_link", (0.05, 0.05, 1.05), (0, 0, 0.525), 2.0, GREY)
    out += head("mast_link", (0.0, 0, 1.05), (-PI / 2, PI / 2), (-0.5, 1.3))
    return out + "</robot>\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE)
    args = ap.parse_args(argv)
    for name, make in (("pr2", pr2), ("boxy", boxy)):
        path = args.out / f"{name}.urdf"
        path.write_text(make(), encoding="utf-8")
        print(path)


if __name__ == "__main__":
    main()
