"""Mutators of real log files and the harness that feeds them to the readers.

Shared by ``tests/kb/test_fuzz_readers.py`` (hypothesis, a fixed budget) and
``bench/fuzz_readers.py`` (a long run). Each input must read cleanly or raise
:class:`kb.errors.InvalidLog`; anything else is a crash, and a read that takes
longer than the time guard is a hang. A clean read must also be storable: its
graph written as N-Triples and read back, its times and poses finite.
"""
from __future__ import annotations

import contextlib
import json
import math
import random
import re
import signal
import traceback
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import numpy as np
import rdflib

from kb.errors import InvalidLog
from kb.memory import summarise
from kb.model import PoseTable
from kb.readers.eventdata import read_event_log
from kb.readers.rawdata import read_raw_log
from kb.readers.semantic_map import read_semantic_map
from tests.conftest import DATA, ROBCOG_2016, ROBCOG_RVYS
from tests.kb.test_rawdata import WS2020, WS2022

__all__ = ["Target", "TARGETS", "Outcome", "MUTATORS", "COMMON", "NASTY_NUMBERS", "NASTY_IRIS", "NASTY_TEXT",
           "mutate", "run_one", "time_guard", "Hang", "storable", "finite_table", "replace_match"]

#: Seconds one input may take before it counts as a hang.
TIME_LIMIT = 10.0

NASTY_NUMBERS = [
    "NaN", "nan", "inf", "-inf", "Infinity", "-Infinity", "1e400", "-1e400", "-1", "-0.5", "1e7", "10000001",
    "1e308", "9" * 5000, "-" + "7" * 4400, "0x1F", "", "1.2.3", "--1", "1e", "1_000", "0" * 300 + "1", "1e-400",
]
NASTY_IRIS = [
    "http://x/a b", "http://x/<a>", "a", "", "#", "http://x/\u00a0y", "http://x/" + " " * 40 + "y", "&nope;",
    'http://x/"q', "urn:x", "http://x/a\tb", "&#0;", "&#x1;", "\u2028", "http://x/{y}", "http://x/a|b^c`d\\e",
    "timepoint_1e400", "&log;timepoint_NaN", "&log;timepoint_-5", "&log;timepoint_" + "9" * 40,
]
NASTY_TEXT = [
    "abc", "NaN", "&amp;", "<![CDATA[x]]>", "&#xD800;", "1e400", "", " " * 100, "-1", "1 2", "1 2 3 4 5", "0 0 0 0",
    "&undefined;", "<", "]]>", "\x00", "&#12;",
]
NASTY_JSON = [
    "null", "[]", "{}", '"str"', "true", "1e400", "9" * 5000, "[" * 3000 + "]" * 3000, "-1", "1e7", "10000001",
    '{"x": 1}', "NaN", "Infinity", '"\\ud800"', "0", "[1, 2, 3]",
]
BOMB_DTD = (b'<!DOCTYPE rdf:RDF [<!ENTITY a "aaaaaaaaaa">'
            + b"".join(b'<!ENTITY a%d "%s">' % (i, (b"&a%d;" % (i - 1) if i > 1 else b"&a;") * 10) for i in range(1, 10))
            + b"]>")


@dataclass(frozen=True)
class Target:
    """One reader on one real file: ``name`` says which, ``kind`` picks the mutators."""

    name: str
    kind: str  # "owl", "json", "bson", "trig" or "csv"
    file_name: str  # relative to the case directory; may hold sub-directories
    base: bytes
    read: Callable[[Path], None]
    #: Files written unchanged beside the mutated one (relative path, content): the rest of a directory.
    others: tuple[tuple[str, bytes], ...] = ()
    #: Mutators of this target; empty for those of its kind (:data:`MUTATORS`).
    mutators: tuple[Callable[[bytes, random.Random], bytes], ...] = ()


def storable(graph: rdflib.Graph) -> None:
    data = graph.serialize(format="nt", encoding="utf-8")
    again = rdflib.Graph()
    again.parse(data=data, format="nt")
    assert len(again) == len(graph), f"N-Triples round trip lost triples: {len(graph)} -> {len(again)}"


def finite_table(table: PoseTable) -> None:
    assert np.isfinite(table.times).all() and np.isfinite(table.poses).all(), "non-finite pose table"


def _read_events(path: Path) -> None:
    log = read_event_log(path)
    start, end, _, _ = summarise(log.graph, log.episode_iri)
    assert math.isfinite(start) and math.isfinite(end), f"non-finite episode bounds {start!r}, {end!r}"
    storable(log.graph)


def _read_map(path: Path) -> None:
    smap = read_semantic_map(path)
    assert all(math.isfinite(v) for d in smap.dimensions.values() for v in d), "non-finite dimension"
    finite_table(smap.initial_poses)
    storable(smap.graph)


def _read_raw(path: Path) -> None:
    finite_table(read_raw_log(path))


def _map_excerpt(limit: int = 24_000) -> bytes:
    """The head of the RvYS semantic map cut after a whole individual, closed again (fast to parse)."""
    text = (ROBCOG_RVYS / "SemanticMap.owl").read_bytes()
    cut = text.index(b"</owl:NamedIndividual>", limit) + len(b"</owl:NamedIndividual>")
    return text[:cut] + b"\n</rdf:RDF>\n"


def _targets() -> list[Target]:
    gen = DATA / "generations"
    owl = [("2016-u_1", ROBCOG_2016 / "u_1_EventData.owl"), ("2016-u_0", ROBCOG_2016 / "u_0_EventData.owl"),
           ("2017-RvYS", ROBCOG_RVYS / "EventData_RvYS.owl"), ("2020-Gx7Q", gen / "Gx7Q_ED.owl"),
           ("2021-ameva", gen / "ameva_ep1_ED.owl")]
    out = [Target(f"eventdata-{n}", "owl", p.name, p.read_bytes(), _read_events) for n, p in owl]
    out.append(Target("semantic-map", "owl", "SemanticMap.owl", _map_excerpt(), _read_map))
    out.append(Target("raw-legacy", "json", "RawData_RvYS.json", (ROBCOG_RVYS / "RawData_RvYS.tail.json").read_bytes(), _read_raw))
    out.append(Target("raw-ws2020", "json", "x_WS.json", "\n".join(json.dumps(d, indent=1) for d in WS2020).encode(), _read_raw))
    out.append(Target("raw-ws2022", "json", "master.json", "".join(json.dumps(d) for d in WS2022).encode(), _read_raw))
    return out


TARGETS = _targets()

# -- mutators: (data, rng) -> data -------------------------------------------------------------------


def _pos(data: bytes, rng: random.Random) -> int:
    return rng.randrange(len(data) + 1)


def replace_match(pattern: bytes, group: int, choices: list[str]) -> Callable[[bytes, random.Random], bytes]:
    regex = re.compile(pattern)

    def mutator(data: bytes, rng: random.Random) -> bytes:
        matches = list(regex.finditer(data))
        if not matches:
            return data
        m = rng.choice(matches)
        return data[:m.start(group)] + rng.choice(choices).encode("utf-8", "surrogatepass") + data[m.end(group):]

    mutator.__name__ = f"replace_{pattern[:12]!r}"
    return mutator


def flip_byte(data: bytes, rng: random.Random) -> bytes:
    """One byte replaced by a random one."""
    if not data:
        return data
    i = rng.randrange(len(data))
    return data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]


def delete_slice(data: bytes, rng: random.Random) -> bytes:
    """Up to 64 bytes removed."""
    i = _pos(data, rng)
    return data[:i] + data[i + rng.randint(1, 64):]


def truncate(data: bytes, rng: random.Random) -> bytes:
    """The file cut short."""
    return data[:_pos(data, rng)]


def duplicate_slice(data: bytes, rng: random.Random) -> bytes:
    """Up to 200 bytes repeated in place."""
    i = _pos(data, rng)
    j = min(len(data), i + rng.randint(1, 200))
    return data[:j] + data[i:j] + data[j:]


def swap_lines(data: bytes, rng: random.Random) -> bytes:
    """Two lines exchanged."""
    lines = data.split(b"\n")
    if len(lines) < 2:
        return data
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def insert_bomb(data: bytes, rng: random.Random) -> bytes:
    """A billion-laughs DTD (replacing the file's) and a use of it."""
    body = re.sub(rb"<!DOCTYPE[^\[]*\[.*?\]>", b"", data, count=1, flags=re.S)
    head = body.find(b"?>") + 2 if body.startswith(b"<?xml") else 0
    body = body[:head] + BOMB_DTD + body[head:]
    i = body.rfind(b"</rdf:RDF>")
    return body[:i] + b"<rdf:Description rdf:about='http://x/b'><rdf:value>&a9;</rdf:value></rdf:Description>" + body[i:]


def insert_deep(data: bytes, rng: random.Random) -> bytes:
    """Elements (or arrays) nested tens of thousands deep."""
    n = rng.choice([150, 5000, 50_000])
    i = _pos(data, rng)
    return data[:i] + b"<a>" * n + b"</a>" * n + data[i:]


def nest_value(data: bytes, rng: random.Random, sizes: list[int], value: bytes,
               pairs: list[tuple[bytes, bytes]], inner: bytes = b"") -> bytes:
    """One match of group 1 of ``value`` replaced by brackets nested ``rng.choice(sizes)`` deep."""
    n = rng.choice(sizes)
    m = list(re.finditer(value, data))
    if not m:
        return data
    hit = rng.choice(m)
    open_, close = pairs[0] if len(pairs) == 1 else rng.choice(pairs)
    return data[:hit.start(1)] + open_ * n + inner + close * n + data[hit.end(1):]


def insert_deep_json(data: bytes, rng: random.Random) -> bytes:
    """Arrays nested up to 100,000 deep in place of a value."""
    return nest_value(data, rng, [500, 5000, 100_000], rb": *(-?[0-9][0-9.eE+\-]*)", [(b"[", b"]")])


_NUMBER = rb"(?<![A-Za-z_0-9.])(-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)"

COMMON = [flip_byte, delete_slice, truncate, duplicate_slice, swap_lines,
          replace_match(_NUMBER, 1, NASTY_NUMBERS)]
MUTATORS: dict[str, list[Callable[[bytes, random.Random], bytes]]] = {
    "owl": COMMON + [
        replace_match(rb'="([^"]*)"', 1, NASTY_IRIS),
        replace_match(rb">([^<>]+)<", 1, NASTY_TEXT),
        replace_match(rb"timepoint_([^\"&<]*)", 1, NASTY_NUMBERS),
        replace_match(rb'<!ENTITY [a-z_\-]+ "([^"]*)"', 1, NASTY_IRIS),
        replace_match(rb"<(/?[A-Za-z_]+:[A-Za-z]+)", 1, ["rdf:Description", "rdf:li", "x:y", "a", "rdf:RDF"]),
        insert_bomb, insert_deep,
    ],
    "json": COMMON + [
        replace_match(rb": *([^,\[\]{}\n]+)", 1, NASTY_JSON),
        replace_match(rb'"([A-Za-z_]+)" *:', 1, ["timestamp", "actors", "entities", "individuals", "x", "", "type_id"]),
        insert_deep_json,
    ],
}


def mutate(target: Target, rng: random.Random, steps: int) -> bytes:
    """``target``'s file after ``steps`` random mutations of its kind."""
    data = target.base
    for _ in range(steps):
        data = rng.choice(target.mutators or MUTATORS[target.kind])(data, rng)
    return data


# -- the harness --------------------------------------------------------------------------------------


class Hang(BaseException):
    """Raised by the time guard inside a read that ran too long."""


@contextlib.contextmanager
def time_guard(seconds: float) -> Iterator[None]:
    """Raise :class:`Hang` in the block once it has run ``seconds`` (main thread, SIGALRM)."""

    def expire(signum: int, frame: Any) -> None:
        raise Hang(f"no result within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@dataclass
class Outcome:
    """What one input did: ``kind`` is "ok", "invalid", "crash" or "hang"; ``detail`` the message."""

    kind: str
    detail: str = ""
    error: Optional[BaseException] = None


def run_one(target: Target, data: bytes, directory: Path, limit: float = TIME_LIMIT) -> Outcome:
    """Write ``data`` as ``target``'s file in ``directory`` and read it (warnings ignored, as in production)."""
    for name, content in target.others:
        (directory / name).parent.mkdir(parents=True, exist_ok=True)
        (directory / name).write_bytes(content)
    path = directory / target.file_name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    try:
        with warnings.catch_warnings(), time_guard(limit):
            warnings.simplefilter("ignore")
            target.read(path)
    except InvalidLog as e:
        if not str(e).startswith(str(path)) or not e.position or "\n" in str(e):
            return Outcome("crash", f"InvalidLog without the file name, a position or on more than one line: {e}", e)
        return Outcome("invalid", str(e), e)
    except Hang as e:
        return Outcome("hang", str(e), e)
    except Exception as e:  # anything else is what the fuzzing looks for
        return Outcome("crash", "".join(traceback.format_exception(e))[-2000:], e)
    return Outcome("ok")
