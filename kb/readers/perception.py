"""What a demonstration perceived: the objects' point clouds and RGB views beside its logs.

A demonstration episode directory holds, beside its EventData / RawData / SemanticMap files::

    PointClouds/<Object>.ply         the object's merged cloud at t = 0 (kb.readers.ply), metres, map
    Images/<Object>_<k>.png          its RGB views (k = 0, 1, 2), cropped to the object, 64 x 64

``<Object>`` is the local name of an object individual of the episode (``Hammer_a1B2``). The
folders are looked up in the event file's folder and up to two folders above it (the legacy
layout puts the event file in ``Episodes/EventData_<id>/``); the nearest folder that has either
wins. Files that name no individual of the episode are left out with a warning (a folder may be
shared by several episodes). Everything read is hostile input: the PLY reader checks every
value, a PNG must have its signature, an ``IHDR`` of at most :data:`MAX_IMAGE_SIDE` pixels and an
``IEND``, and no file may be larger than its limit; each problem is one
:class:`~kb.errors.InvalidLog` naming the file.
"""
from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rdflib

from kb.errors import InvalidLog
from kb.readers.ply import read_ply

__all__ = ["Perception", "MAX_IMAGE_BYTES", "MAX_IMAGE_SIDE", "MAX_FILES", "read_perception", "check_png",
           "find_perception_dir"]

#: Largest PNG accepted, bytes.
MAX_IMAGE_BYTES = 4 << 20
#: Largest width or height of a PNG, pixels.
MAX_IMAGE_SIDE = 4096
#: Most clouds plus images of one episode.
MAX_FILES = 1000

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_NAME = re.compile(r"^[A-Za-z0-9_.\-]{1,128}$")
_IMAGE = re.compile(r"^(?P<object>[A-Za-z0-9_.\-]{1,128})_(?P<k>\d{1,3})$")


@dataclass
class Perception:
    """The clouds and images of one episode, keyed by file stem.

    Attributes
    ----------
    clouds : object local name -> points, shape (N, 3), float32, metres, map frame at t = 0
    images : ``<Object>_<k>`` -> the PNG file's bytes
    warnings : files left out, one sentence each
    """

    clouds: dict[str, np.ndarray] = field(default_factory=dict)
    images: dict[str, bytes] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


def check_png(path: str, data: bytes) -> None:
    """Raise :class:`InvalidLog` unless ``data`` is a PNG of at most :data:`MAX_IMAGE_SIDE` pixels a side."""
    if len(data) > MAX_IMAGE_BYTES:
        raise InvalidLog(path, "", f"expected at most {MAX_IMAGE_BYTES} bytes, got {len(data)}")
    if not data.startswith(_SIGNATURE):
        raise InvalidLog(path, "byte 0", f"expected the PNG signature, got {data[:8]!r}")
    if len(data) < 33 or data[8:16] != b"\x00\x00\x00\x0dIHDR":
        raise InvalidLog(path, "byte 8", f"expected an IHDR chunk of 13 bytes, got {data[8:16]!r}")
    width, height = struct.unpack(">II", data[16:24])
    if not (1 <= width <= MAX_IMAGE_SIDE and 1 <= height <= MAX_IMAGE_SIDE):
        raise InvalidLog(path, "byte 16", f"expected a width and height from 1 to {MAX_IMAGE_SIDE}, "
                                          f"got {width} x {height}")
    if not data.endswith(b"IEND\xaeB`\x82"):
        raise InvalidLog(path, f"byte {max(0, len(data) - 8)}", "expected the IEND chunk at the end, got none")


def find_perception_dir(event_file: Path) -> Path | None:
    """The nearest folder at or up to two above ``event_file``'s with ``PointClouds/`` or ``Images/``."""
    d = event_file.parent
    for _ in range(3):
        if (d / "PointClouds").is_dir() or (d / "Images").is_dir():
            return d
        if d.parent == d:
            break
        d = d.parent
    return None


def _individuals(graph: rdflib.Graph) -> set[str]:
    names = set()
    for s in graph.subjects(rdflib.RDF.type, None):
        text = str(s)
        names.add(text.rsplit("#", 1)[-1].rsplit("/", 1)[-1])
    return names


def _files(folder: Path, suffix: str) -> list[Path]:
    if not folder.is_dir():
        return []
    return sorted(f for f in folder.iterdir() if f.is_file() and f.suffix.lower() == suffix)


def read_perception(event_file: Path, graph: rdflib.Graph, episode_id: str) -> Perception:
    """The clouds and images beside ``event_file`` that name objects of ``graph`` (an empty one if none)."""
    out = Perception()
    base = find_perception_dir(event_file)
    if base is None:
        return out
    known = _individuals(graph)
    clouds, images = _files(base / "PointClouds", ".ply"), _files(base / "Images", ".png")
    if len(clouds) + len(images) > MAX_FILES:
        raise InvalidLog(str(base), "", f"expected at most {MAX_FILES} clouds and images, got {len(clouds) + len(images)}")
    for f in clouds:
        if not _NAME.match(f.stem) or f.stem not in known:
            out.warnings.append(f"{f} names no object of episode {episode_id!r}; left out")
            continue
        out.clouds[f.stem] = read_ply(f)
    for f in images:
        m = _IMAGE.match(f.stem)
        if m is None or m.group("object") not in known:
            out.warnings.append(f"{f} is not <Object>_<k>.png of an object of episode {episode_id!r}; left out")
            continue
        size = f.stat().st_size
        if size > MAX_IMAGE_BYTES:
            raise InvalidLog(str(f), "", f"expected at most {MAX_IMAGE_BYTES} bytes, got {size}")
        data = f.read_bytes()
        check_png(str(f), data)
        out.images[f.stem] = data
    return out
