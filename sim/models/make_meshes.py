"""Generate the object meshes of sim/models/ (bowl, cup with handle, spoon, fork) with trimesh.

Every mesh is written with its bounding box centred at the origin and scaled to the
unit cube (extent 1 along x, y and z): :class:`sim.robot.world.World` scales it per axis to
the object's ``size`` (depth, width, height) from :mod:`sim.vr.objects`, so the meshes
never go stale when a size changes. The cup's handle sticks out of its -y face
(``right-side``), the utensils lie along +x with their bowl or tines at +x.

For each object ``<name>.obj`` is the visual mesh and ``<name>_hull.obj`` its convex
hull, the collision shape of the bowl and the cup (flat bottom: they rest stably);
the spoon and the fork collide as their bounding box.

Usage: python sim/models/make_meshes.py [--out sim/models]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
SECTIONS = 48


def _joined(pieces: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """The pieces as one mesh (their triangles side by side, not a boolean union)."""
    mesh = trimesh.util.concatenate(pieces)
    if not isinstance(mesh, trimesh.Trimesh):
        raise TypeError(f"expected the joined pieces to be one Trimesh, got {type(mesh).__name__}")
    return mesh


def _revolved(profile: list[tuple[float, float]]) -> trimesh.Trimesh:
    """A solid of revolution about +z from a (radius, z) polyline that starts and ends on the axis."""
    return trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=SECTIONS)


def bowl() -> trimesh.Trimesh:
    """A bowl with a foot ring, a flared wall 8 % of its radius thick, open at the top."""
    r, h, t = 0.5, 0.44, 0.04
    return _revolved([(0.0, 0.0), (0.26, 0.0), (0.30, 0.06), (0.40, 0.18), (r, h), (r - t, h),
                      (0.36, 0.19), (0.26, 0.09), (0.0, 0.08)])


def cup() -> trimesh.Trimesh:
    """A cylindrical cup (diameter 1) with a C-shaped handle of three boxes on its -y side."""
    r, h, t = 0.5, 1.1, 0.06
    body = _revolved([(0.0, 0.0), (r, 0.0), (r, h), (r - t, h), (r - t, t), (0.0, t)])
    reach, bar, thick = 0.36, 0.1, 0.12
    pieces = [body]
    for z in (0.25, 0.85):  # the two arms joining the wall
        arm = trimesh.creation.box(extents=(thick, reach + 0.04, bar))
        arm.apply_translation((0.0, -r - reach / 2 + 0.02, z))
        pieces.append(arm)
    grip = trimesh.creation.box(extents=(thick, bar, 0.6 + bar))
    grip.apply_translation((0.0, -r - reach + bar / 2, 0.55))
    pieces.append(grip)
    return _joined(pieces)


def spoon() -> trimesh.Trimesh:
    """A flat handle along x with an oval bowl at +x."""
    handle = trimesh.creation.box(extents=(0.62, 0.06, 0.02))
    handle.apply_translation((0.31, 0.0, 0.01))
    head = trimesh.creation.icosphere(subdivisions=2)
    head.apply_scale((0.19, 0.11, 0.05))
    head.apply_translation((0.80, 0.0, 0.05))
    return _joined([handle, head])


def fork() -> trimesh.Trimesh:
    """A flat handle along x with four tines at +x."""
    handle = trimesh.creation.box(extents=(0.62, 0.07, 0.02))
    handle.apply_translation((0.31, 0.0, 0.01))
    neck = trimesh.creation.box(extents=(0.08, 0.2, 0.02))
    neck.apply_translation((0.66, 0.0, 0.01))
    pieces = [handle, neck]
    for y in np.linspace(-0.085, 0.085, 4):
        tine = trimesh.creation.box(extents=(0.3, 0.03, 0.02))
        tine.apply_translation((0.85, y, 0.01))
        pieces.append(tine)
    return _joined(pieces)


def normalised(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh moved and scaled so its bounding box is the unit cube centred at the origin."""
    lo, hi = mesh.bounds
    mesh = mesh.copy()
    mesh.apply_translation(-(lo + hi) / 2)
    mesh.apply_scale(1.0 / (hi - lo))
    return mesh


MESHES = {"bowl": bowl, "cup": cup, "spoon": spoon, "fork": fork}
#: The meshes whose convex hull is their collision shape.
HULLS = ("bowl", "cup")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name, make in MESHES.items():
        mesh = normalised(make())
        mesh.export(args.out / f"{name}.obj")
        print(f"{name}: {len(mesh.vertices)} vertices")
        if name in HULLS:
            mesh.convex_hull.export(args.out / f"{name}_hull.obj")


if __name__ == "__main__":
    main()
