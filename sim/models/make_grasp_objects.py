"""Write the grasp lab's ten objects into sim/models/grasp/: meshes, convex decompositions, URDFs.

Each object is composed of trimesh primitives (boxes, cylinders, revolved profiles, tori) at
real-world sizes (metres) and has a real-world mass (kg). For each ``<name>``:

* ``<name>.obj`` the visual mesh, ``<name>_vhacd.obj`` its convex decomposition for collision
  (PyBullet's V-HACD, ``pybullet.vhacd``), ``<name>.urdf`` one link with both, its mass and the
  inertia of the mesh at uniform density;
* ``objects.json`` (class, mass, size, resting-pose notes) and ``README.md`` (the table of sizes).

Object frame: the resting pose on a table; z up, the origin on the table plane below the centre
of the mesh's bounding box; the long axis along x where there is one.

Usage: python sim/models/make_grasp_objects.py [--out sim/models/grasp] [--resolution 100000]
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Callable

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
SECTIONS = 32


def _box(extents: tuple[float, float, float], centre: tuple[float, float, float]) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=extents)
    m.apply_translation(centre)
    return m


def _cyl(radius: float, length: float, centre: tuple[float, float, float], axis: str = "z",
         sections: int = SECTIONS) -> trimesh.Trimesh:
    """A cylinder of ``radius`` and ``length`` along ``axis`` centred at ``centre``."""
    m = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
    if axis == "x":
        m.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, (0, 1, 0)))
    elif axis == "y":
        m.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, (1, 0, 0)))
    m.apply_translation(centre)
    return m


def _revolved(profile: list[tuple[float, float]]) -> trimesh.Trimesh:
    """A solid of revolution about +z from a (radius, z) polyline that starts and ends on the axis."""
    return trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=SECTIONS)


def _ring(major: float, minor: float, centre: tuple[float, float, float]) -> trimesh.Trimesh:
    m = trimesh.creation.torus(major_radius=major, minor_radius=minor, major_sections=32, minor_sections=12)
    m.apply_translation(centre)
    return m


def screwdriver() -> list[trimesh.Trimesh]:
    """A 0.21 m screwdriver lying down: hexagonal handle (32 mm across corners) and a 7 mm shaft."""
    return [_cyl(0.016, 0.105, (-0.0525, 0, 0.016), "x", sections=6), _cyl(0.011, 0.012, (0.006, 0, 0.016), "x"),
            _cyl(0.0035, 0.095, (0.06, 0, 0.016), "x"), _box((0.01, 0.006, 0.0015), (0.11, 0, 0.016))]


def cup() -> list[trimesh.Trimesh]:
    """A mug, 80 mm wide and 95 mm high, 4 mm walls, a C-shaped handle on its +y side."""
    r, h, t = 0.04, 0.095, 0.004
    body = _revolved([(0.0, 0.0), (r, 0.0), (r, h), (r - t, h), (r - t, t), (0.0, t)])
    return [body, _box((0.012, 0.03, 0.01), (0, r + 0.013, 0.075)), _box((0.012, 0.03, 0.01), (0, r + 0.013, 0.025)),
            _box((0.012, 0.01, 0.06), (0, r + 0.028, 0.05))]


def carafe() -> list[trimesh.Trimesh]:
    """A 1 l glass carafe, 0.25 m high: a 0.12 m wide body, a shoulder and a 60 mm neck with a lip."""
    body = _revolved([(0.0, 0.0), (0.06, 0.0), (0.06, 0.14), (0.045, 0.17), (0.03, 0.185), (0.03, 0.24),
                      (0.034, 0.25), (0.026, 0.25), (0.026, 0.01), (0.0, 0.01)])
    return [body]


def telephone() -> list[trimesh.Trimesh]:
    """A desk telephone's handset lying on its back: ear and mouth pieces joined by a raised grip."""
    return [_box((0.055, 0.055, 0.035), (-0.07, 0, 0.0175)), _box((0.055, 0.055, 0.035), (0.07, 0, 0.0175)),
            _box((0.10, 0.035, 0.026), (0, 0, 0.032))]


def valve() -> list[trimesh.Trimesh]:
    """A 1" gate valve: a flanged pipe body, a bonnet and stem, a 100 mm hand wheel with three spokes."""
    parts = [_cyl(0.025, 0.10, (0, 0, 0.035), "x"), _cyl(0.035, 0.014, (-0.048, 0, 0.035), "x"),
             _cyl(0.035, 0.014, (0.048, 0, 0.035), "x"), _cyl(0.018, 0.04, (0, 0, 0.075)),
             _cyl(0.006, 0.04, (0, 0, 0.11)), _ring(0.045, 0.007, (0, 0, 0.125)), _cyl(0.01, 0.014, (0, 0, 0.125))]
    for k in range(3):
        a = 2 * math.pi * k / 3
        spoke = _box((0.045, 0.006, 0.006), (0.0225 * math.cos(a), 0.0225 * math.sin(a), 0.125))
        spoke.apply_transform(trimesh.transformations.rotation_matrix(a, (0, 0, 1), (0.0225 * math.cos(a),
                                                                                      0.0225 * math.sin(a), 0.125)))
        parts.append(spoke)
    return parts


def hammer() -> list[trimesh.Trimesh]:
    """A 0.30 m claw hammer lying on its side: a 30 x 24 mm handle and a 0.11 m steel head."""
    return [_box((0.27, 0.03, 0.024), (-0.02, 0, 0.015)), _box((0.03, 0.11, 0.03), (0.13, 0.005, 0.015)),
            _cyl(0.014, 0.02, (0.13, -0.055, 0.015), "y")]


def wrench() -> list[trimesh.Trimesh]:
    """A 250 mm adjustable wrench lying flat: a 12 mm thick handle and a 22 mm thick jaw head."""
    return [_box((0.19, 0.026, 0.012), (-0.03, 0, 0.011)), _box((0.05, 0.065, 0.022), (0.09, 0.006, 0.011)),
            _box((0.025, 0.018, 0.022), (0.125, 0.028, 0.011))]


def skillet() -> list[trimesh.Trimesh]:
    """A 200 mm frying pan: a 45 mm deep pan and a 0.18 m handle rising 12 degrees from its rim."""
    pan = _revolved([(0.0, 0.0), (0.09, 0.0), (0.10, 0.045), (0.095, 0.045), (0.086, 0.004), (0.0, 0.004)])
    handle = _box((0.18, 0.028, 0.018), (0.09, 0, 0))
    handle.apply_transform(trimesh.transformations.rotation_matrix(-math.radians(12), (0, 1, 0)))
    handle.apply_translation((0.095, 0, 0.038))
    return [pan, handle]


def scissors() -> list[trimesh.Trimesh]:
    """Kitchen scissors lying flat: 0.10 m blades and two 14 mm thick moulded finger loops."""
    parts = [_box((0.10, 0.012, 0.004), (0.06, 0.006, 0.002)), _box((0.10, 0.012, 0.004), (0.06, -0.006, 0.006)),
             _cyl(0.007, 0.012, (0.008, 0, 0.007))]
    for y in (0.022, -0.022):
        parts.append(_box((0.05, 0.036, 0.014), (-0.035, y, 0.007)))
    return parts


def lamp() -> list[trimesh.Trimesh]:
    """A desk lamp: a weighted 140 mm base, a 0.22 m post, a 0.15 m arm and a conical shade."""
    shade = _revolved([(0.0, 0.0), (0.05, 0.0), (0.02, 0.06), (0.0, 0.06)])
    shade.apply_translation((0.16, 0, 0.16))
    return [_cyl(0.07, 0.02, (0, 0, 0.01)), _cyl(0.011, 0.22, (0, 0, 0.13)), _cyl(0.011, 0.17, (0.085, 0, 0.24), "x"),
            _cyl(0.011, 0.03, (0.16, 0, 0.225)), shade]


#: name -> (KnowRob class, mass kg, builder).
OBJECTS: dict[str, tuple[str, float, Callable[[], list[trimesh.Trimesh]]]] = {
    "screwdriver": ("Screwdriver", 0.09, screwdriver), "cup": ("Cup", 0.30, cup), "carafe": ("Carafe", 0.45, carafe),
    "telephone": ("Telephone", 0.20, telephone), "valve": ("Valve", 0.55, valve), "hammer": ("Hammer", 0.45, hammer),
    "wrench": ("Wrench", 0.30, wrench), "skillet": ("Skillet", 0.60, skillet), "scissors": ("Scissors", 0.08, scissors),
    "lamp": ("Lamp", 0.70, lamp),
}


#: Each object's colour (RGBA): its usual material (a red screwdriver handle, a white mug, ...).
COLOURS = {"screwdriver": "0.8 0.12 0.1 1", "cup": "0.92 0.92 0.88 1", "carafe": "0.6 0.8 0.9 1",
           "telephone": "0.12 0.12 0.13 1", "valve": "0.75 0.6 0.2 1", "hammer": "0.6 0.4 0.2 1",
           "wrench": "0.55 0.57 0.6 1", "skillet": "0.25 0.25 0.28 1", "scissors": "0.95 0.5 0.1 1",
           "lamp": "0.2 0.55 0.3 1"}


def composed(name: str) -> trimesh.Trimesh:
    """Object ``name``'s mesh in its object frame (bounding box centred over the origin, resting on z = 0)."""
    mesh = trimesh.util.concatenate(OBJECTS[name][2]())
    assert isinstance(mesh, trimesh.Trimesh)
    lo, hi = mesh.bounds
    mesh.apply_translation((-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]))
    return mesh


def _urdf(name: str, mass: float, mesh: trimesh.Trimesh) -> str:
    """One-link URDF with the visual mesh, the decomposition and the uniform-density inertia."""
    solid = mesh.convex_hull if not mesh.is_volume else mesh
    solid = solid.copy()
    solid.density = mass / solid.volume
    c = solid.center_mass
    inertia = solid.moment_inertia
    return (f'<?xml version="1.0"?>\n<!-- Generated by sim/models/make_grasp_objects.py -->\n<robot name="{name}">\n'
            f'  <link name="{name}">\n'
            f'    <contact><lateral_friction value="1.0"/><rolling_friction value="0.001"/><spinning_friction value="0.001"/></contact>\n'
            f'    <inertial><origin xyz="{c[0]:.5f} {c[1]:.5f} {c[2]:.5f}"/><mass value="{mass:g}"/>'
            f'<inertia ixx="{inertia[0, 0]:.4g}" iyy="{inertia[1, 1]:.4g}" izz="{inertia[2, 2]:.4g}" '
            f'ixy="{inertia[0, 1]:.4g}" ixz="{inertia[0, 2]:.4g}" iyz="{inertia[1, 2]:.4g}"/></inertial>\n'
            f'    <visual><geometry><mesh filename="{name}.obj"/></geometry>'
            f'<material name="{name}_m"><color rgba="{COLOURS[name]}"/></material></visual>\n'
            f'    <collision><geometry><mesh filename="{name}_vhacd.obj"/></geometry></collision>\n'
            '  </link>\n</robot>\n')


def _readme(rows: list[dict[str, object]]) -> str:
    out = ["# sim/models/grasp — the grasp lab's ten objects", "",
           "Generated by `python sim/models/make_grasp_objects.py` (trimesh compositions at real-world sizes;",
           "collision shapes from PyBullet's V-HACD). Sizes are the bounding box in the object frame",
           "(x, y, z; z up, resting on the table), millimetres; masses in grams.", "",
           "| object | class | x × y × z (mm) | mass (g) | convex parts | what it is |", "|---|---|---|---|---|---|"]
    for r in rows:
        x, y, z = (round(v * 1000) for v in r["size"])  # type: ignore[attr-defined]
        out.append(f"| {r['name']} | {r['class']} | {x} × {y} × {z} | {round(float(r['mass']) * 1000)} "  # type: ignore[arg-type]
                   f"| {r['parts']} | {r['what']} |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    import pybullet as p

    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "grasp")
    ap.add_argument("--resolution", type=int, default=200000)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    client = p.connect(p.DIRECT)
    rows = []
    for name, (cls, mass, make) in OBJECTS.items():
        mesh = composed(name)
        mesh.export(args.out / f"{name}.obj")
        log = args.out / f".{name}_vhacd.log"
        p.vhacd(str(args.out / f"{name}.obj"), str(args.out / f"{name}_vhacd.obj"), str(log),
                resolution=args.resolution, concavity=0.0015, maxNumVerticesPerCH=48, physicsClientId=client)
        log.unlink(missing_ok=True)
        parts = sum(line.startswith("o ") for line in (args.out / f"{name}_vhacd.obj").read_text().splitlines())
        (args.out / f"{name}.urdf").write_text(_urdf(name, mass, mesh), encoding="utf-8")
        size = (mesh.bounds[1] - mesh.bounds[0]).round(4).tolist()
        rows.append({"name": name, "class": cls, "mass": mass, "size": size, "parts": parts,
                     "what": (make.__doc__ or "").strip().rstrip(".")})
        print(f"{name}: {len(mesh.vertices)} vertices, {parts} convex parts, size {size}")
    p.disconnect(client)
    (args.out / "objects.json").write_text(json.dumps({r["name"]: {k: r[k] for k in ("class", "mass", "size")}
                                                       for r in rows}, indent=1) + "\n", encoding="utf-8")
    (args.out / "README.md").write_text(_readme(rows), encoding="utf-8")


if __name__ == "__main__":
    main()
