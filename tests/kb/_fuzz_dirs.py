"""Mutators and targets of the directory readers: KnowRob-2 NEEMs (BSON) and ``kb export`` directories.

A target mutates one file of a directory and writes the others unchanged beside it (see
:class:`tests.kb._fuzz.Target`). BSON files are mutated as bytes (the generic mutators, document
and string lengths changed, document boundaries moved) and as documents: decoded with ``bson``,
a field replaced by a wrong type, NaN, infinity, a huge number or string, deep nesting, removed,
tf frames made into cycles, documents dropped or repeated, and encoded again. An exported
directory has its ``graph.trig`` (TriG text), ``poses.csv`` (rows, columns, numbers) and
``episode.json`` mutated in turn.
"""
from __future__ import annotations

import math
import random
import re
import shutil
import struct
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import bson
from bson.codec_options import CodecOptions, DatetimeConversion

from kb.memory import Memory, summarise
from kb.readers import discover, read_episode, read_neem
from kb.settings import Settings
from tests.kb._fuzz import (COMMON, MUTATORS, NASTY_IRIS, NASTY_NUMBERS, NASTY_TEXT, Target, finite_table, nest_value,
                            replace_match, storable)

__all__ = ["DIR_TARGETS", "BSON_MUTATORS", "NEEMS"]

NEEMS = Path(__file__).resolve().parents[1] / "data" / "neem"
Mutator = Callable[[bytes, random.Random], bytes]
_I32 = struct.Struct("<i")
_OPTIONS: CodecOptions[dict[str, Any]] = CodecOptions(datetime_conversion=DatetimeConversion.DATETIME_MS)


def _nested(depth: int) -> dict[str, Any]:
    d: dict[str, Any] = {"x": 1.0}
    for _ in range(depth):
        d = {"a": d}
    return d


#: Values put in place of a field: wrong types, non-finite and huge numbers, odd strings, deep nesting.
NASTY_VALUES: list[Callable[[], Any]] = [
    lambda: None, lambda: True, lambda: "", lambda: "/", lambda: "map", lambda: [], lambda: [1.0, 2.0], lambda: {},
    lambda: float("nan"), lambda: float("inf"), lambda: float("-inf"), lambda: 1e308, lambda: -1e308, lambda: -0.0,
    lambda: 2 ** 63 - 1, lambda: -2 ** 63, lambda: bson.Int64(2 ** 62), lambda: 0, lambda: -1,
    lambda: bson.DatetimeMS(2 ** 62), lambda: bson.DatetimeMS(-2 ** 62), lambda: bson.DatetimeMS(0),
    lambda: b"\x00\xff", lambda: bson.ObjectId(b"x" * 12), lambda: "x" * 200_000, lambda: "é" * 70_000,
    lambda: "http://x/a b", lambda: "<http://x/y>", lambda: "<>", lambda: "_:b", lambda: "genid", lambda: "label",
    lambda: "a\x00b", lambda: "http://x/\u2028", lambda: {"secs": "noon", "nsecs": 0}, lambda: {"secs": 1e400, "nsecs": 1},
    lambda: {"secs": 1, "nsecs": [1]}, lambda: _nested(90), lambda: _nested(400), lambda: bson.Regex("x"),
]

# -- BSON as bytes -------------------------------------------------------------------------------------


def _length_fields(data: bytes) -> list[int]:
    """Offsets of the int32 lengths of documents, sub-documents and strings (as far as they parse)."""
    out: list[int] = []

    def walk(pos: int, depth: int) -> int:
        out.append(pos)
        end = pos + _I32.unpack_from(data, pos)[0] - 1
        if end < pos + 4 or end >= len(data):
            raise ValueError("no document here")
        pos += 4
        while pos < end and depth < 50:
            kind = data[pos]
            pos = data.index(b"\x00", pos + 1) + 1
            if kind in (0x02, 0x0D, 0x0E):
                out.append(pos)
                size = _I32.unpack_from(data, pos)[0]
                if size < 1:
                    raise ValueError("no string here")
                pos += 4 + size
            elif kind in (0x03, 0x04):
                pos = walk(pos, depth + 1)
            else:
                pos += {0x01: 8, 0x05: 5 + _I32.unpack_from(data, pos)[0], 0x07: 12, 0x08: 1, 0x09: 8,
                        0x0A: 0, 0x10: 4, 0x11: 8, 0x12: 8, 0x13: 16}.get(kind, 10 ** 9)
        return end + 1

    pos = 0
    try:
        while 0 <= pos < len(data) - 4:
            pos = walk(pos, 0)
    except (ValueError, IndexError, struct.error):
        pass
    return out


def set_length(data: bytes, rng: random.Random) -> bytes:
    """A document, sub-document or string length changed: off by a few, zero, negative, huge."""
    fields = _length_fields(data)
    if not fields:
        return data
    i = rng.choice(fields)
    old = _I32.unpack_from(data, i)[0] if i + 4 <= len(data) else 0
    new = rng.choice([old + 1, old - 1, old + 4, old - 5, 0, 1, 4, 5, -1, -2 ** 31, 2 ** 31 - 1, len(data) - i])
    return data[:i] + _I32.pack(max(-2 ** 31, min(2 ** 31 - 1, new))) + data[i + 4:]


def _doc_starts(data: bytes) -> list[int]:
    starts, i = [], 0
    while i + 4 <= len(data):
        size = _I32.unpack_from(data, i)[0]
        if size < 5:
            break
        starts.append(i)
        i += size
    return starts or [0]


def move_boundary(data: bytes, rng: random.Random) -> bytes:
    """A document boundary broken: garbage or a partial document between two, a terminator dropped."""
    at = rng.choice(_doc_starts(data) + [len(data)])
    pick = rng.randrange(4)
    if pick == 0:
        return data[:at] + bytes(rng.randrange(256) for _ in range(rng.randint(1, 9))) + data[at:]
    if pick == 1:
        return data[:at] + data[at:at + rng.randint(1, 40)] + data[at:]
    if pick == 2 and at > 0:
        return data[:at - 1] + data[at:]
    return data[:at] + _I32.pack(rng.choice([5, 6, 13])) + b"\x00" * rng.randint(0, 9) + data[at:]


# -- BSON as documents ---------------------------------------------------------------------------------


def _paths(doc: dict[str, Any], prefix: tuple[str, ...] = ()) -> Iterator[tuple[str, ...]]:
    for k, v in doc.items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from _paths(v, prefix + (k,))


def _documents_edit(edit: Callable[[list[dict[str, Any]], random.Random], None]) -> Mutator:
    """A mutator decoding the documents, applying ``edit`` and encoding them again (unchanged if either fails)."""

    def mutator(data: bytes, rng: random.Random) -> bytes:
        try:
            docs = bson.decode_all(data, codec_options=_OPTIONS)
        except Exception:  # bytes mutated before: nothing to edit as documents
            return data
        if not docs:
            return data
        edit(docs, rng)
        try:
            return b"".join(bson.encode(d) for d in docs)
        except Exception:  # a value bson cannot hold (surrogates, recursion): keep the input
            return data

    mutator.__name__ = edit.__name__
    return mutator


def _parent_of(doc: dict[str, Any], path: tuple[str, ...]) -> dict[str, Any]:
    for k in path[:-1]:
        doc = doc[k]
    return doc


def _set_field(docs: list[dict[str, Any]], rng: random.Random) -> None:
    doc = rng.choice(docs)
    path = rng.choice(list(_paths(doc)))
    _parent_of(doc, path)[path[-1]] = rng.choice(NASTY_VALUES)()


def _drop_field(docs: list[dict[str, Any]], rng: random.Random) -> None:
    doc = rng.choice(docs)
    path = rng.choice(list(_paths(doc)))
    del _parent_of(doc, path)[path[-1]]


def _frame_cycle(docs: list[dict[str, Any]], rng: random.Random) -> None:
    """A tf parent set to a frame below it (or to the frame itself); elsewhere ``s`` and ``o`` swapped."""
    a, b = rng.choice(docs), rng.choice(docs)
    if isinstance(a.get("header"), dict):
        a["header"]["frame_id"] = b.get("child_frame_id")
    elif "s" in a and "o" in b:
        a["s"], b["o"] = b["o"], a["s"]


def _shuffle_documents(docs: list[dict[str, Any]], rng: random.Random) -> None:
    pick = rng.randrange(3)
    if pick == 0:
        docs.pop(rng.randrange(len(docs)))
    elif pick == 1:
        docs.insert(rng.randrange(len(docs) + 1), rng.choice(docs))
    else:
        rng.shuffle(docs)


def _episode_typing(docs: list[dict[str, Any]], rng: random.Random) -> None:
    """A second episode, or an interval bound that is not a finite number of seconds."""
    soma = "http://www.ease-crc.org/ont/SOMA.owl#"
    doc = dict(rng.choice(docs))
    if rng.random() < 0.5:
        doc.update(s=rng.choice(["http://x/E2", "_:e", "genid7"]), p="http://www.w3.org/1999/02/22-rdf-syntax-ns#type",
                   o=soma + "Episode")
    else:
        doc.update(p=soma + rng.choice(["hasIntervalBegin", "hasIntervalEnd"]),
                   o=rng.choice([math.nan, math.inf, -1e308, 1e308, 2 ** 63 - 1, "1e400", True]))
    docs.insert(rng.randrange(len(docs) + 1), doc)


BSON_MUTATORS: list[Mutator] = [
    *COMMON[:4], set_length, set_length, move_boundary, *[_documents_edit(e) for e in (
        _set_field, _set_field, _set_field, _drop_field, _frame_cycle, _shuffle_documents, _episode_typing)],
]

# -- exported directories --------------------------------------------------------------------------------


def swap_columns(data: bytes, rng: random.Random) -> bytes:
    """A CSV row with a column added, removed or quoted oddly."""
    lines = data.split(b"\n")
    k = rng.randrange(len(lines))
    cells = lines[k].split(b",")
    pick = rng.randrange(4)
    if pick == 0:
        cells.insert(rng.randrange(len(cells) + 1), rng.choice([b"", b"1", b"x", b'"a,b"']))
    elif pick == 1 and len(cells) > 1:
        cells.pop(rng.randrange(len(cells)))
    elif pick == 2:
        cells[rng.randrange(len(cells))] = rng.choice([b'"', b'"x', b"\xff", b"\x00", b"a\rb"])
    else:
        cells[0] = rng.choice([b"", b"/", b"a/b", b" ", b"x" * 100_000])
    lines[k] = b",".join(cells)
    return b"\n".join(lines)


def insert_deep_trig(data: bytes, rng: random.Random) -> bytes:
    """Collections or blank-node lists nested thousands deep in place of an object."""
    return nest_value(data, rng, [50, 3000, 100_000], rb" (\"[^\"\n]*\"(?:\^\^<[^>]*>)?|<[^>\n]*>) *[.;]",
                      [(b"(", b")"), (b"[ <http://x/p> ", b"]")], inner=b"1")


TRIG_MUTATORS: list[Mutator] = [
    *COMMON, replace_match(rb"<([^<>\n]*)>", 1, NASTY_IRIS), replace_match(rb'"([^"\n]*)"', 1, NASTY_TEXT),
    replace_match(rb'"([^"\n]*)"', 1, NASTY_NUMBERS), replace_match(rb"\^\^<([^<>\n]*)>", 1,
                                                                   ["http://www.w3.org/2001/XMLSchema#double", "x", ""]),
    replace_match(rb"(GRAPH|graph|\{|\})", 1, ["", "{", "}", "GRAPH", "@prefix", "."]), insert_deep_trig,
]
CSV_MUTATORS: list[Mutator] = [*COMMON, swap_columns, swap_columns, replace_match(rb"([^,\n]+)", 1, NASTY_NUMBERS)]
META_MUTATORS: list[Mutator] = [
    *MUTATORS["json"], replace_match(rb'"([a-z]+)" *:', 1, ["id", "iri", "generation", "convention", "x", ""]),
    replace_match(rb': *("[^"]*")', 1, ['"../../x"', '""', '"a b"', '"http://x/a b"', '"unreal"', '"neem"',
                                        "null", "7", '"' + "x" * 200 + '"', '"ros"', "[]"]),
]

# -- targets ---------------------------------------------------------------------------------------------


def _files(root: Path, under: Path) -> dict[str, bytes]:
    return {str(f.relative_to(root)): f.read_bytes() for f in sorted(under.rglob("*")) if f.is_file() and f.suffix != ".md"}


def _read_and_check(source: Path) -> None:
    """Read the episode as ``kb ingest`` does and check that the memory could store it."""
    (src,) = discover([source])
    episode = read_episode(src)
    start, end, _, _ = summarise(episode.graph, episode.iri)
    assert math.isfinite(start) and math.isfinite(end), f"non-finite episode bounds {start!r}, {end!r}"
    assert re.fullmatch(r"[A-Za-z0-9_.\-]{1,128}", episode.id), f"bad episode id {episode.id!r}"
    finite_table(episode.poses)
    storable(episode.graph)


def _read_neem_of(collection: Path) -> None:
    _read_and_check(collection.parents[2])


def _read_exported_of(member: Path) -> None:
    _read_and_check(member.parent)


def _exported_files() -> dict[str, bytes]:
    """The files ``kb export --dir`` writes for the kitchen NEEM (through a throw-away memory)."""
    from kb.export import export_episode_dir

    work = Path(tempfile.mkdtemp(prefix="kb-fuzz-export-"))
    try:
        memory = Memory(Settings(data_dir=work / "kb-data", _env_file=None))
        memory.ingest(read_neem(NEEMS / "kitchen_full"))
        d = export_episode_dir(memory, "kitchen_full", work / "out")
        files = {f"kitchen_full/{f.name}": f.read_bytes() for f in sorted(d.iterdir())}
    finally:
        shutil.rmtree(work, ignore_errors=True)
    files["kitchen_full/graph.trig"] = canonical_trig(files["kitchen_full/graph.trig"])
    return files


def canonical_trig(data: bytes) -> bytes:
    """``data`` (TriG of one named graph) with its statements sorted and its blank nodes labelled canonically.

    The stored graph's statement order and blank-node labels depend on the process (hash
    seeds), so the fuzz inputs built from an export would differ between runs of one seed.
    """
    import warnings

    import rdflib
    from rdflib.compare import to_canonical_graph

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # rdflib 7.6's own Dataset parser
        ds = rdflib.Dataset()
        ds.parse(data=data, format="trig")
        (graph,) = [g for g in ds.graphs() if len(g)]
        lines = sorted(line for line in to_canonical_graph(graph).serialize(format="nt").splitlines() if line)
    return ("<%s> {\n%s\n}\n" % (graph.identifier, "\n".join(lines))).encode()


def _dir_targets() -> list[Target]:
    out: list[Target] = []
    for neem, coll in (("kitchen_full", "tf"), ("kitchen_full", "triples"), ("kitchen_full", "annotations"),
                       ("tf_only", "tf")):
        files = _files(NEEMS, NEEMS / neem)
        name = f"{neem}/{coll}/roslog/{coll}.bson"
        out.append(Target(f"neem-{neem}-{coll}", "bson", name, files.pop(name), _read_neem_of,
                          tuple(files.items()), tuple(BSON_MUTATORS)))
    exported = _exported_files()
    for member, kind, mutators in (("graph.trig", "trig", TRIG_MUTATORS), ("poses.csv", "csv", CSV_MUTATORS),
                                   ("episode.json", "json", META_MUTATORS)):
        others = dict(exported)
        name = f"kitchen_full/{member}"
        out.append(Target(f"exported-{member}", kind, name, others.pop(name), _read_exported_of,
                          tuple(others.items()), tuple(mutators)))
    return out


#: The NEEM collections (of a full NEEM and of one with tf only) and the three files of an exported directory.
DIR_TARGETS = _dir_targets()


def case_root(target: Target, directory: Path) -> Optional[Path]:
    """The episode directory a case of ``target`` writes under ``directory`` (what ``kb ingest`` is given)."""
    return directory / target.file_name.split("/", 1)[0] if "/" in target.file_name else None
