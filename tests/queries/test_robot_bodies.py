"""The robot bodies' data files read twice: Prolog's robot_body/2 and Python's ROBOTS agree.

Both come from ``ontology/robots/<name>.json``; every field of
:class:`sim.robot.robots.RobotSpec` but ``name`` is a property of ``robot_body/2``
of the same name, with the same value (``field_of_view`` in degrees in Prolog, in
radians in Python: the file has degrees).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest

pytestmark = [pytest.mark.prolog, pytest.mark.sim]


def _prolog_value(args: list[Any]) -> Any:
    """A property's value as RobotSpec has it: one argument as itself, lists and pairs as tuples."""
    value = args[0] if len(args) == 1 else args
    return tuple(value) if isinstance(value, list) else value


@pytest.fixture(scope="module")
def bodies(engine) -> dict[str, dict[str, Any]]:
    """robot_body/2 as {robot: {property: value}}."""
    rows = engine.query("kb_params:robot_body(R, Ps)")
    return {r["R"]: {p["functor"]: _prolog_value(p["args"]) for p in r["Ps"]} for r in rows}


def test_both_sides_know_the_same_robots(bodies) -> None:
    from sim.robot.robots import ROBOTS

    assert sorted(bodies) == sorted(ROBOTS) == ["boxy", "pr2"]


def test_every_field_agrees(bodies) -> None:
    from sim.robot.robots import ROBOTS, RobotSpec

    names = [f.name for f in dataclasses.fields(RobotSpec) if f.name != "name"]
    for robot, spec in ROBOTS.items():
        props = bodies[robot]
        assert list(props) == names, robot
        for key in names:
            want = getattr(spec, key)
            got = props[key]
            if key == "field_of_view":
                got = tuple(math.radians(d) for d in got)
            assert got == want, (robot, key)


def test_the_values_prolog_reasons_with(bodies) -> None:
    pr2, boxy = bodies["pr2"], bodies["boxy"]
    assert (pr2["footprint"], pr2["vr_base_offset"], pr2["grasp_distance"], pr2["arm_shift"]) == (
        (0.66, 0.66), 0.20, (0.64, 0.70), 0.10)
    assert (boxy["footprint"], boxy["vr_base_offset"], boxy["grasp_distance"], boxy["arm_shift"]) == (
        (0.84, 0.64), 0.30, (0.68, 0.76), 0.0)
    assert (pr2["reach"], boxy["reach"]) == ((0.45, 0.85), (0.50, 0.75))
    assert (pr2["arm_length"], boxy["arm_length"]) == (0.901, 0.70)


def test_the_bodies_do_every_grasp_an_object_offers(engine, bodies) -> None:
    from sim.vr.objects import OBJECTS

    offered = {g for r in engine.query("kb_params:object_model(_, _, Gs, _)") for g in r["Gs"]}
    offered |= {g for model in OBJECTS.values() for g in model.grasps}
    for robot, props in bodies.items():
        assert offered <= set(props["grasps"]), robot
