"""Write sim/models/panda_hand16.urdf (pybullet_data's Franka Panda arm + the 16-DoF hand) and hand16.urdf.

The hand is generated from ``ontology/robots/hand16.json`` (read as data; its README row says
what each key means): a box palm, four fingers of four links each (capsules), and a ``tool_frame``
link in front of the palm where grasp poses are measured. The arm is pybullet_data's
``franka_panda/panda.urdf`` up to its flange (``panda_link8``); its parallel gripper is left out.
``hand16.urdf`` is the hand alone (the simulated VR operator's hand). The arm's mesh paths are relative to pybullet_data (``franka_panda/meshes/collision/...``);
PyBullet does not search its additional paths for meshes, so ``load_robot_urdf`` in
``sim/robot/grasplab/world.py`` loads the text with those paths made absolute.

Frames: the palm's origin is on the flange, +z out of the flange (the fingers' direction when
open), +x out of the palm's front face (the side the fingers close to), +y from the thumb side
to the ring finger. Finger joints ``<finger>_joint_0`` spread the finger (about x), the other
three flex it (about y, positive closes).

Usage: python sim/models/make_hand_urdf.py [--out sim/models]
"""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
#: The hand's data file.
HAND_FILE = HERE.parents[1] / "ontology" / "robots" / "hand16.json"
SKIN, DARK = "0.85 0.72 0.62 1", "0.25 0.25 0.28 1"


def _fmt(values: Any) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)


def _inertial(mass: float, ixx: float, iyy: float, izz: float, centre: tuple[float, float, float]) -> str:
    return (f'<inertial><origin xyz="{_fmt(centre)}"/><mass value="{mass:g}"/>'
            f'<inertia ixx="{ixx:.4g}" iyy="{iyy:.4g}" izz="{izz:.4g}" ixy="0" ixz="0" iyz="0"/></inertial>')


def _palm(hand: dict[str, Any]) -> str:
    x, y, z = hand["palm_size"]
    centre = tuple(hand["palm_centre"])
    m = float(hand["palm_mass"])
    box = f'<origin xyz="{_fmt(centre)}"/><geometry><box size="{_fmt((x, y, z))}"/></geometry>'
    return (f'  <link name="{hand["palm"]}">\n    {_inertial(m, m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12, centre)}\n'
            f'    <visual>{box}<material name="palm_m"><color rgba="{DARK}"/></material></visual>\n'
            f'    <collision>{box}</collision>\n  </link>\n')


def _finger_link(name: str, spec: dict[str, Any]) -> str:
    """A finger link: a capsule along +z from its joint, ``length`` long (the link 0 knuckles are spheres)."""
    length, radius, m = float(spec["length"]), float(spec["radius"]), float(spec["mass"])
    centre = (0.0, 0.0, length / 2)
    ixx = m * (3 * radius ** 2 + length ** 2) / 12
    inertial = _inertial(m, ixx, ixx, m * radius ** 2 / 2, centre)
    if length < 2 * radius:
        geo = f'<origin xyz="{_fmt(centre)}"/><geometry><sphere radius="{radius:g}"/></geometry>'
    else:
        geo = (f'<origin xyz="{_fmt((0, 0, length / 2))}"/>'
               f'<geometry><capsule radius="{radius:g}" length="{length - radius:g}"/></geometry>')
    return (f'  <link name="{name}">\n    {inertial}\n'
            f'    <visual>{geo}<material name="{name}_m"><color rgba="{SKIN}"/></material></visual>\n'
            f'    <collision>{geo}</collision>\n  </link>\n')


def _joint(j: dict[str, Any], effort: float, velocity: float) -> str:
    lo, hi = j["limits"]
    return (f'  <joint name="{j["name"]}" type="revolute"><parent link="{j["parent"]}"/><child link="{j["child"]}"/>'
            f'<origin xyz="{_fmt(j["origin"]["xyz"])}" rpy="{_fmt(j["origin"]["rpy"])}"/><axis xyz="{_fmt(j["axis"])}"/>'
            f'<limit lower="{lo:g}" upper="{hi:g}" effort="{effort:g}" velocity="{velocity:g}"/></joint>\n')


def hand_urdf(hand: dict[str, Any]) -> str:
    """The hand's links and joints (URDF elements), from its data file's dictionary."""
    mount = hand["mount"]
    out = (f'  <joint name="hand_mount" type="fixed"><parent link="{mount["parent"]}"/><child link="{hand["palm"]}"/>'
           f'<origin xyz="{_fmt(mount["xyz"])}" rpy="{_fmt(mount["rpy"])}"/></joint>\n')
    out += _palm(hand)
    efforts = hand.get("efforts", [hand["effort"]] * len(hand["joints"]))
    for j, effort in zip(hand["joints"], efforts):
        out += _joint(j, float(effort), float(hand["velocity"]))
        out += _finger_link(j["child"], hand["links"][j["child"]])
    tool = hand["tool_frame"]
    out += (f'  <joint name="tool_joint" type="fixed"><parent link="{hand["palm"]}"/><child link="{tool["name"]}"/>'
            f'<origin xyz="{_fmt(tool["xyz"])}" rpy="{_fmt(tool["rpy"])}"/></joint>\n')
    out += f'  <link name="{tool["name"]}">{_inertial(0.001, 1e-7, 1e-7, 1e-7, (0.0, 0.0, 0.0))}</link>\n'
    return out


def panda_arm(panda_urdf: str) -> str:
    """The Panda's links and joints up to the flange (``panda_link8``), mesh paths into pybullet_data."""
    start = panda_urdf.index('<link name="panda_link0">')
    end = panda_urdf.index('<joint name="panda_hand_joint"')
    arm = panda_urdf[start:end]
    # The collision meshes serve as visuals too: they load faster and the wrist camera looks at objects.
    arm = re.sub(r'filename="package://meshes/(visual|collision)/', 'filename="franka_panda/meshes/collision/', arm)
    return "  " + arm.rstrip() + "\n"


#: The wrist camera: a fixed link on the flange beside the wrist end of the palm, optical axis +z (the
#: palm's normal), image "up" towards -x; (xyz, rpy) in the flange frame.
WRIST_CAMERA = ((-0.10, 0.0, -0.015), (0.0, 0.0, 0.0))


def _camera() -> str:
    xyz, rpy = WRIST_CAMERA
    return (f'  <joint name="wrist_camera_joint" type="fixed"><parent link="panda_link8"/><child link="wrist_camera"/>'
            f'<origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/></joint>\n'
            f'  <link name="wrist_camera">{_inertial(0.05, 1e-5, 1e-5, 1e-5, (0.0, 0.0, 0.0))}'
            '<visual><geometry><box size="0.03 0.08 0.025"/></geometry></visual></link>\n')


def panda_hand16(hand: dict[str, Any], panda_urdf: str) -> str:
    """The whole robot's URDF text: the arm, the wrist camera and the hand."""
    return ('<?xml version="1.0"?>\n<!-- Generated by sim/models/make_hand_urdf.py from ontology/robots/hand16.json and '
            "pybullet_data's franka_panda/panda.urdf (arm only). -->\n<robot name=\"panda_hand16\">\n"
            + panda_arm(panda_urdf) + _camera() + hand_urdf(hand) + "</robot>\n")


def free_hand16(hand: dict[str, Any]) -> str:
    """The hand alone (the palm is the base link): the simulated VR operator's hand."""
    body = hand_urdf(hand)
    body = body[body.index("\n") + 1:]  # without the mount joint
    return ('<?xml version="1.0"?>\n<!-- Generated by sim/models/make_hand_urdf.py from ontology/robots/hand16.json -->\n'
            '<robot name="hand16">\n' + body + "</robot>\n")


def main(argv: list[str] | None = None) -> None:
    import pybullet_data

    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE)
    args = ap.parse_args(argv)
    hand = json.loads(HAND_FILE.read_text(encoding="utf-8"))
    panda = (Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf").read_text(encoding="utf-8")
    for path, text in ((args.out / hand["urdf"], panda_hand16(hand, panda)), (args.out / "hand16.urdf", free_hand16(hand))):
        path.write_text(text, encoding="utf-8")
        print(path)


if __name__ == "__main__":
    main()
