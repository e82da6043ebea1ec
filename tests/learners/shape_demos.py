"""Synthetic shape-grasp demonstrations for tests, written with the lab's log writers (sim/vr/vrlog.py).

A demonstration directory holds ``EventData_<tag>.owl`` (one ``GraspingSomething`` of the
object), ``RawData_<tag>.json`` (the object, static, and the skeletal ``Hand`` whose bones are
the palm and the 16 links, posed by the hand model's forward kinematics), the object's
``PointClouds/<Object>.ply`` (map frame, t = 0) and ``Images/<Object>_<k>.png``.

The hand's tool frame moves from ``UP`` to the grasp pose in minimum-jerk time from 0 to
``T_GRASP``; the joints go open → pre-shape over the approach, then pre-shape → closure until
``T_END``. Everything is analytic, so tests know the exact values to expect.
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
from PIL import Image

from kb.pose import matrix_from_pose, pose_compose
from kb.readers.ply import ply_bytes
from learners.shape_grasp.hand import Hand
from sim.vr.vrlog import Actor, Event, event_data_text, raw_data_text

if TYPE_CHECKING:
    from kb.memory import Memory

T_GRASP, T_END, DT = 1.0, 1.5, 0.02
UP = (0.3, 0.0, 1.3, 0.0, 0.0, 0.0, 1.0)
COLOURS = {"Hammer": (150, 90, 40), "Cup": (230, 230, 250), "Wrench": (120, 120, 130)}


def shape_points(cls: str, n: int = 1200, seed: int = 0) -> np.ndarray:
    """Points (n, 3) on a synthetic object of class ``cls`` in its own frame, metres."""
    rng = np.random.default_rng(seed)
    h = n // 2
    if cls == "Hammer":  # a 25 cm handle along z with a 12 cm head across x at its top
        a = rng.uniform(size=(n, 3))
        handle = np.c_[(a[:h, 0] - 0.5) * 0.03, (a[:h, 1] - 0.5) * 0.03, a[:h, 2] * 0.25]
        head = np.c_[(a[h:, 0] - 0.5) * 0.12, (a[h:, 1] - 0.5) * 0.04, 0.25 + a[h:, 2] * 0.04]
        return np.vstack([handle, head])
    if cls == "Cup":  # a cylinder shell of radius 4 cm, 9 cm high, its bottom, a ring handle on +x
        q = n // 4
        phi = rng.uniform(0, 2 * np.pi, size=n - 2 * q)
        z = rng.uniform(0, 0.09, size=len(phi))
        shell = np.c_[0.04 * np.cos(phi), 0.04 * np.sin(phi), z]
        r, th = 0.04 * np.sqrt(rng.uniform(size=q)), rng.uniform(0, 2 * np.pi, size=q)
        bottom = np.c_[r * np.cos(th), r * np.sin(th), np.zeros(q)]
        psi = rng.uniform(0, 2 * np.pi, size=q)
        ring = np.c_[0.055 + 0.02 * np.cos(psi), np.zeros_like(psi), 0.06 + 0.025 * np.sin(psi)]
        return np.vstack([shell, bottom, ring])
    if cls == "Wrench":  # a bar with an open jaw at one end, the jaw's opening turned to +y, a lug on top
        a = rng.uniform(size=(n, 3))
        bar = np.c_[a[:h, 0] * 0.18, (a[:h, 1] - 0.5) * 0.02, a[:h, 2] * 0.01]
        ang = rng.uniform(1.2, 2 * np.pi, size=n - h)
        jaw = np.c_[0.2 + 0.025 * np.cos(ang), 0.025 * np.sin(ang), a[h:, 2] * 0.01 + 0.01 * (ang > 4.5)]
        return np.vstack([bar, jaw])
    raise ValueError(f"no synthetic shape for {cls!r}")


def view_png(points: np.ndarray, colour: Sequence[int], axis: int) -> bytes:
    """A 64 x 64 PNG: the points seen along ``axis`` (0, 1, 2), the crop fitted to them."""
    keep = [k for k in range(3) if k != axis]
    uv = points[:, keep]
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    px = ((uv - lo) / np.maximum(hi - lo, 1e-6).max() * 60 + 2).astype(int)
    img = np.zeros((64, 64, 3), dtype=np.uint8)
    img[px[:, 1], px[:, 0]] = colour
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    return buf.getvalue()


def _min_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def write_demo(out: Path, hand: Hand, tag: str, cls: str, obj_pose: Sequence[float], grasp_in_obj: Sequence[float],
               preshape: Sequence[float], closure: Sequence[float], seed: int = 0) -> Path:
    """Write one demonstration directory under ``out / tag`` and return it."""
    d = out / tag
    d.mkdir(parents=True)
    obj = f"{cls}_{tag}"
    times = np.round(np.arange(0.0, T_END + DT / 2, DT), 6)
    goal = np.asarray(pose_compose(obj_pose, grasp_in_obj))
    s = _min_jerk(np.clip(times / T_GRASP, 0, 1))[:, None]
    tool = np.hstack([np.asarray(UP[:3]) + s * (goal[:3] - np.asarray(UP[:3])), np.tile(goal[3:], (len(times), 1))])
    open_ = np.asarray(hand.open)
    pre, clo = np.asarray(preshape), np.asarray(closure)
    bones: dict[str, list[list[float]]] = {link: [] for link in hand.links}
    for i, t in enumerate(times):
        u = min(t / T_GRASP, 1.0)
        w = min(max((t - T_GRASP) / (T_END - T_GRASP), 0.0), 1.0)
        angles = open_ + u * (pre - open_) + w * (clo - pre)
        for link, pose in hand.bone_poses(hand.palm_from_tool(tool[i]), angles).items():
            bones[link].append(pose)
    palm = np.asarray(bones[hand.palm])
    actors = [Actor(obj, np.asarray([obj_pose], dtype=float), static=True),
              Actor("Hand", palm, bones=[(k, np.asarray(v)) for k, v in bones.items()])]
    (d / f"RawData_{tag}.json").write_text(raw_data_text(times, actors, threshold=0.0))
    grasp = Event(f"GraspingSomething_{tag}", "knowrob:GraspingSomething", "Grasp", T_GRASP, T_END,
                  (("knowrob:objectActedOn", obj),))
    (d / f"EventData_{tag}.owl").write_text(event_data_text(tag, [grasp], [(obj, cls)], T_END, "ShapeGrasp", "ShapeGrasp"))
    local = shape_points(cls, seed=seed)
    o = matrix_from_pose(obj_pose)
    cloud = local @ o[:3, :3].T + o[:3, 3]
    (d / "PointClouds").mkdir()
    (d / "PointClouds" / f"{obj}.ply").write_bytes(ply_bytes(cloud))
    (d / "Images").mkdir()
    for k in range(3):
        (d / "Images" / f"{obj}_{k}.png").write_bytes(view_png(local, COLOURS[cls], k))
    return d


#: The demonstrated grasps per class: the tool frame in the object frame.
GRASPS = {
    "Hammer": (0.0, -0.06, 0.12, 0.0, 0.7071067811865476, 0.0, 0.7071067811865476),
    "Cup": (0.0, -0.1, 0.05, -0.7071067811865476, 0.0, 0.0, 0.7071067811865476),
}
#: The closure of every demonstration, radians (the pre-shape is hand16.json's).
CLOSURE = 0.8


def random_quaternion(rng: np.random.Generator) -> list[float]:
    """A uniformly random unit quaternion x-y-z-w."""
    q = rng.normal(size=4)
    return [float(v) for v in q / np.linalg.norm(q)]


def write_demo_set(out: Path, hand: Hand, per_class: int = 2, seed: int = 0) -> list[Path]:
    """``per_class`` demonstrations of each class of :data:`GRASPS`, objects in seeded random orientations."""
    rng = np.random.default_rng(seed)
    dirs = []
    for cls, grasp in GRASPS.items():
        for j in range(per_class):
            tag = f"{cls}Demo{j}"
            pose = [0.5, 0.1 * j, 0.8, *random_quaternion(rng)]
            dirs.append(write_demo(out, hand, tag, cls, pose, grasp, hand.preshape, [CLOSURE] * 16, seed=len(dirs)))
    return dirs


def build_shape_memory(root: Path, per_class: int = 2) -> "Memory":
    """A memory under ``root / 'data'`` holding :func:`write_demo_set`'s demonstrations."""
    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings

    write_demo_set(root / "logs", _hand(), per_class=per_class, seed=0)
    mem = Memory(Settings(data_dir=root / "data", _env_file=None))
    for src in discover([root / "logs"]):
        mem.ingest(read_episode(src))
    return mem


def _hand() -> Hand:
    from learners.shape_grasp.hand import load_hand

    return load_hand()
