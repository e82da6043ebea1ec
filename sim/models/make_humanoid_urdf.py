"""Write the humanoid upper body's URDF: sim/models/humanoid.urdf.

Every number comes from the body's data file ``ontology/robots/upper_body/humanoid.json``
(read as data; its README gives each key's unit). The body is seated: the fixed base
``pelvis`` stands on the seat, the torso above it; then

* ``neck`` (yaw about z) and ``head`` (pitch about y, positive looks down);
* per side ``s`` in ``l``, ``r``: ``shoulder_s`` (the clavicle, a small roll about x),
  three shoulder joints (pitch y, roll x, yaw z, through two massless links) to
  ``upperarm_s``, the elbow (pitch y, negative bends forward) to ``elbow_s`` (the
  forearm), three wrist joints (roll z, pitch y, yaw x) to ``wrist_s`` (the palm), and five
  one-joint fingers hanging from the palm's lower edge: ``index/middle/ring/pinky_s`` on
  the palm's +x side closing towards -x, ``thumb_s`` on its -x side closing towards +x;
* a fixed ``grasp_s`` frame between the fingers, ``hand.grasp_point`` below the wrist.

These 20 moving links (``parts`` in the data file) are the bones of the logged skeleton.
With all joints at 0 the arms hang straight down (-z); frames are x forward, y left, z up.

Usage: python sim/models/make_humanoid_urdf.py [--out sim/models]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
from sim.models.make_urdf import DARK, GREY, WHITE, joint, link  # noqa: E402

#: The humanoid's data file.
BODY_FILE = HERE.parents[1] / "ontology" / "robots" / "upper_body" / "humanoid.json"
SKIN = "0.85 0.7 0.6 1"

Vec = tuple[float, float, float]


def _v(values: Any) -> Vec:
    x, y, z = (float(v) for v in values)
    return (x, y, z)


def _mirror(side: str, lo: float, hi: float) -> tuple[float, float]:
    """Limits of a joint whose motion mirrors across the sagittal plane (rolls and yaws)."""
    return (lo, hi) if side == "l" else (-hi, -lo)


def _arm(side: str, body: dict[str, Any]) -> str:
    """One arm from the clavicle to the fingers and the grasp frame."""
    arm, hand = body["arm"], body["hand"]
    sign = 1.0 if side == "l" else -1.0
    lim = {k: (float(a), float(b)) for k, (a, b) in arm["limits"].items()}
    for k in ("clavicle", "shoulder_roll", "shoulder_yaw", "wrist_roll", "wrist_yaw"):
        lim[k] = _mirror(side, *lim[k])
    effort, vel = float(arm["arm_effort"]), float(arm["arm_velocity"])
    t, cl = float(arm["thickness"]), float(arm["clavicle_length"])
    upper, fore = float(arm["upper_arm"]), float(arm["forearm"])
    mx, my, mz = _v(arm["clavicle_mount"])
    s = side
    out = joint(f"clavicle_{s}", "revolute", "torso", f"shoulder_{s}", (mx, sign * my, mz), (1, 0, 0),
                lim["clavicle"], effort, vel)
    out += link(f"shoulder_{s}", (t, cl, t), (0, sign * cl / 2, 0), 1.0, WHITE)
    chain: list[tuple[str, str, str, Vec, Vec]] = [
        ("shoulder_pitch", f"shoulder_{s}", f"shoulder_pitch_{s}", (0, sign * cl, 0), (0, 1, 0)),
        ("shoulder_roll", f"shoulder_pitch_{s}", f"shoulder_roll_{s}", (0, 0, 0), (1, 0, 0)),
        ("shoulder_yaw", f"shoulder_roll_{s}", f"upperarm_{s}", (0, 0, 0), (0, 0, 1)),
        ("elbow", f"upperarm_{s}", f"elbow_{s}", (0, 0, -upper), (0, 1, 0)),
        ("wrist_roll", f"elbow_{s}", f"wrist_roll_{s}", (0, 0, -fore), (0, 0, 1)),
        ("wrist_pitch", f"wrist_roll_{s}", f"wrist_pitch_{s}", (0, 0, 0), (0, 1, 0)),
        ("wrist_yaw", f"wrist_pitch_{s}", f"wrist_{s}", (0, 0, 0), (1, 0, 0)),
    ]
    shapes = {f"upperarm_{s}": ((t, t, upper - 0.02), (0, 0, -upper / 2), 1.5, GREY),
              f"elbow_{s}": ((t * 0.85, t * 0.85, fore - 0.02), (0, 0, -fore / 2), 1.0, WHITE)}
    palm = _v(hand["palm"])
    shapes[f"wrist_{s}"] = (palm, (0, 0, -0.01 - palm[2] / 2), 0.4, SKIN)
    for name, parent, child, xyz, axis in chain:
        out += joint(f"{name}_{s}", "revolute", parent, child, xyz, axis, lim[name], effort, vel)
        if child in shapes:
            size, centre, mass, rgba = shapes[child]
            out += link(child, size, centre, mass, rgba)
        else:
            out += link(child)
    return out + _fingers(s, hand)


def _fingers(s: str, hand: dict[str, Any]) -> str:
    """The five fingers of hand ``s`` and its grasp frame."""
    palm, finger = _v(hand["palm"]), _v(hand["finger"])
    edge = -0.01 - palm[2]
    off = float(hand["finger_offset"])
    lim = (float(hand["open"]), float(hand["closed"]))
    effort, vel = float(hand["finger_effort"]), float(hand["finger_velocity"])
    rows = [(name, (off, float(y), edge), (0.0, 1.0, 0.0)) for name, y in hand["finger_rows"].items()]
    rows.insert(0, ("thumb", (-off, 0.0, edge), (0.0, -1.0, 0.0)))
    out = ""
    for name, xyz, axis in rows:
        out += joint(f"{name}_joint_{s}", "revolute", f"wrist_{s}", f"{name}_{s}", xyz, axis, lim, effort, vel)
        out += link(f"{name}_{s}", finger, (0, 0, -finger[2] / 2), 0.03, DARK if name == "thumb" else SKIN)
    out += joint(f"grasp_joint_{s}", "fixed", f"wrist_{s}", f"grasp_{s}", (0, 0, -float(hand["grasp_point"])))
    return out + link(f"grasp_{s}")


def humanoid(body: dict[str, Any]) -> str:
    """The humanoid's URDF text from its data (the parsed data file)."""
    torso = body["torso"]
    size = _v(torso["size"])
    out = '<?xml version="1.0"?>\n<robot name="humanoid">\n'
    out += link("pelvis", _v(torso["pelvis"]), (0, 0, 0.05), 10.0, DARK)
    out += joint("torso_joint", "fixed", "pelvis", "torso", (0, 0, 0))
    out += link("torso", size, (0, 0, size[2] / 2 + 0.02), 20.0, WHITE)
    neck, head = body["neck"], body["head"]
    out += joint("neck_yaw", "revolute", "torso", "neck", _v(neck["mount"]), (0, 0, 1), tuple(neck["limit"]), 20.0, 2.0)
    nsize = _v(neck["size"])
    out += link("neck", nsize, (0, 0, nsize[2] / 2), 0.5, SKIN, collide=False)
    out += joint("head_pitch", "revolute", "neck", "head", _v(head["mount"]), (0, 1, 0), tuple(head["limit"]), 20.0, 2.0)
    hsize = _v(head["size"])
    out += link("head", hsize, (0.01, 0, hsize[2] / 2), 3.0, SKIN, collide=False)
    for side in ("l", "r"):
        out += _arm(side, body)
    return out + "</robot>\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE)
    args = ap.parse_args(argv)
    body = json.loads(BODY_FILE.read_text(encoding="utf-8"))
    path = args.out / str(body["urdf"])
    path.write_text(humanoid(body), encoding="utf-8")
    print(path)


if __name__ == "__main__":
    main()
