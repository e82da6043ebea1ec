"""The legacy USemLog writers: number format, timepoints, delta encoding, as in the real RvYS files."""
from __future__ import annotations

import json

import numpy as np
import pytest

from sim.vr.vrlog import Actor, Event, event_data_text, raw_data_text, timepoint

pytestmark = pytest.mark.sim


def _docs(text: str) -> list[dict]:
    dec, i, out = json.JSONDecoder(), 0, []
    while i < len(text):
        doc, i = dec.raw_decode(text, i)
        out.append(doc)
    return out


def test_timepoints_like_the_real_logs() -> None:
    # EventData_RvYS.owl: timepoint_0.0, timepoint_0.26889, timepoint_5.742653 (raw 5.7426533699035645).
    assert [timepoint(0.0), timepoint(0.26889), timepoint(5.7426533699035645)] == \
        ["timepoint_0.0", "timepoint_0.26889", "timepoint_5.742653"]


def test_numbers_and_layout_like_the_real_raw_log() -> None:
    # RawData_RvYS.head.json, tick 0: RightHand_uNGy as written there.
    pose = np.array([[-2.7699999809265137, -1.7099999189376831, 0.96999996900558472, -0.68300950527191162, 0.18301047384738922, -0.68301308155059814,
                      0.18302497267723083]])
    text = raw_data_text([0.0], [Actor("RightHand_uNGy", pose)])
    assert text == ('{\n\t"timestamp": 0,\n\t"actors": [\n\t\t{\n\t\t\t"name": "RightHand_uNGy",\n\t\t\t"pos":\n\t\t\t{\n'
                    '\t\t\t\t"x": -2.7699999809265137,\n\t\t\t\t"y": -1.7099999189376831,\n'
                    '\t\t\t\t"z": 0.96999996900558472\n\t\t\t},\n\t\t\t"rot":\n\t\t\t{\n'
                    '\t\t\t\t"w": 0.18302497267723083,\n\t\t\t\t"x": -0.68300950527191162,\n'
                    '\t\t\t\t"y": 0.18301047384738922,\n\t\t\t\t"z": -0.68301308155059814\n\t\t\t}\n\t\t}\n\t]\n}')


def test_delta_encoding() -> None:
    # x moves 4 mm, 2 mm (6 mm since the last write: written), 1 mm, 0 mm, 0 mm (the last tick: written).
    xs = [0.0, 0.004, 0.006, 0.007, 0.007, 0.007]
    moving = np.array([[x, 0, 0, 0, 0, 0, 1] for x in xs])
    turning = np.array([[0, 0, 0, 0, 0, np.sin(k / 4), np.cos(k / 4)] for k in range(6)])
    table = Actor("Table_1", np.array([[1.0, 2.0, 0.5, 0, 0, 0, 1]]), static=True)
    docs = _docs(raw_data_text([0.0, 0.1, 0.2, 0.3, 0.4, 0.5], [table, Actor("Cup_1", moving), Actor("Head_1", turning)]))
    assert [d["timestamp"] for d in docs] == pytest.approx([0.0, 0.2, 0.5])
    assert [[a["name"] for a in d["actors"]] for d in docs] == [["Table_1", "Cup_1", "Head_1"], ["Cup_1"],
                                                                ["Cup_1", "Head_1"]]
    assert docs[1]["actors"][0]["pos"]["x"] == pytest.approx(0.006)


def test_event_data_header_and_experiment() -> None:
    ev = Event("TouchingSituation_a1", "knowrob_u:TouchingSituation", "Contact-Cup_1-Table_1", 0.0, 1.5,
               (("knowrob_u:inContact", "Table_1"), ("knowrob_u:inContact", "Cup_1")))
    text = event_data_text("X1", [ev], [("Table_1", "DiningTable"), ("Cup_1", "Cup")], 2.25, "Set it.", "X1_2018")
    assert text.startswith('<?xml version="1.0" encoding="utf-8"?>\n\n<!DOCTYPE rdf:RDF[\n')
    assert 'xml:base="http://knowrob.org/kb/u_map.owl#"' in text
    assert '\t\t<knowrob:startTime rdf:resource="&log;timepoint_0.0"/>\n' in text
    assert '<owl:NamedIndividual rdf:about="&log;timepoint_1.5">' in text
    assert '<knowrob:subAction rdf:resource="&log;TouchingSituation_a1"/>' in text
    assert text.rstrip().endswith('<knowrob:endTime rdf:resource="&log;timepoint_2.25"/>\n\t</owl:NamedIndividual>\n\n</rdf:RDF>')
