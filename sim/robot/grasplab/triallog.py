"""The robot's grasp trials written as robot episodes the memory ingests.

One trial of the grasp lab (:func:`sim.robot.grasplab.trial.run_trial`) becomes a legacy USemLog
episode (FORMATS.md 2.1-2.2), as the table-setting executive's runs are
(:mod:`sim.robot.robotlog`): ``EventData_<tag>.owl`` with one ``knowrob:RobotExperiment_<tag>``
(read as generation ``"robot"``) whose ``knowrob:subAction`` is one ``knowrob:GraspingSomething``
— ``performedBy`` the arm (``knowrob:Robot``), ``objectActedOn`` the object (its class),
``knowrob:taskSuccess`` whether the object was held, ``knowrob:demonstrationUsed`` the demonstration the
plan carried (its episode id), and a ``knowrob:failure`` (a ``ManipulationFailure`` with its
``knowrob:failureReason``) when the plan was refused — and ``RawData_<tag>.json`` with the
object's and the tool frame's poses at the start (the tool frame when the plan is asked for) and
the end of the trial.
Times are the trial's simulated seconds. :func:`sim.robot.robotlog.upload` posts it like any robot
episode.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import rdflib
from rdflib import RDF, Literal

from sim.robot.grasplab.trial import TrialResult
from sim.robot.robotlog import KNOWROB, LOG, add_failure, experiment_graph
from sim.vr.vrlog import Actor, make_id, raw_data_text

__all__ = ["TASK", "GraspTrialLog"]

#: The ``knowrob:taskContext`` of a grasp trial's episode.
TASK = "Grasping complex-shaped objects (the robot's own trial)"


@dataclass
class GraspTrialLog:
    """One finished trial as an episode: ``tag`` (``[A-Za-z0-9_.-]``), the object's class, the result."""

    tag: str
    cls: str
    result: TrialResult
    experiment_name: str = ""

    def _names(self) -> tuple[str, str, str]:
        return (f"Robot_{make_id(self.tag, 'robot')}", f"Gripper_{make_id(self.tag, 'hand')}",
                f"{self.cls}_{make_id(self.tag, 'object')}")

    def graph(self) -> rdflib.Graph:
        """The EventData triples of the episode."""
        r = self.result
        kr, log = rdflib.Namespace(KNOWROB), rdflib.Namespace(LOG)
        names = self._names()
        robot, hand, obj = (log[n] for n in names)
        end = max(float(r.sim_seconds), 1e-3)
        g, ep, tp = experiment_graph(self.tag, self.experiment_name or self.tag, TASK, end, names[0])
        action_name = f"GraspingSomething_{make_id(self.tag, 'grasp')}"
        action = log[action_name]
        for s, p, o in [(robot, RDF.type, kr.Robot), (hand, RDF.type, kr.Gripper),
                        (robot, kr.hasGripper, hand), (obj, RDF.type, kr[self.cls]), (ep, kr.subAction, action),
                        (action, RDF.type, kr.GraspingSomething), (action, kr.startTime, tp(0.0)),
                        (action, kr.endTime, tp(end)), (action, kr.performedBy, robot),
                        (action, kr.objectActedOn, obj), (action, kr.taskSuccess, Literal(bool(r.success)))]:
            g.add((s, p, o))
        demo = str(r.plan.get("episode", ""))
        if demo:
            g.add((action, kr.demonstrationUsed, Literal(demo)))
        if r.error:
            add_failure(g, action, self.tag, action_name, "manipulation", r.error[:500])
        return g

    def raw_data(self) -> bytes:
        """The RawData JSON of the tool frame's and the object's poses at the start and the end."""
        _, hand, obj = self._names()
        r = self.result
        missing = [k for k in ("tool_start", "tool_end", "object_start", "object_end") if len(getattr(r, k)) != 7]
        if missing:
            raise ValueError(f"expected 7-value poses of the trial {self.tag!r}'s tool frame and object, "
                             f"got none or others for {missing!r}")
        actors = [Actor(hand, np.asarray([r.tool_start, r.tool_end], dtype=float)),
                  Actor(obj, np.asarray([r.object_start, r.object_end], dtype=float))]
        return raw_data_text([0.0, max(float(r.sim_seconds), 1e-3)], actors).encode()

    def files(self) -> dict[str, bytes]:
        """File name -> content of the episode's log."""
        return {f"EventData_{self.tag}.owl": self.graph().serialize(format="xml", encoding="utf-8"),
                f"RawData_{self.tag}.json": self.raw_data()}
