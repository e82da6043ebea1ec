"""Point clouds and views of a demonstration: the PLY reader on known bytes and hostile input; ingest,
read back, verify and delete with the episode."""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from kb.errors import InvalidLog
from kb.export import export_episode_dir
from kb.memory import Memory
from kb.readers import discover, read_episode
from kb.readers.ply import MAX_POINTS, parse_ply, ply_bytes
from kb.verify import verify_data_dir
from learners.shape_grasp.hand import load_hand
from tests.learners.shape_demos import write_demo

HEADER = (b"ply\nformat binary_little_endian 1.0\ncomment made by hand\nelement vertex 2\n"
          b"property float x\nproperty float y\nproperty float z\nend_header\n")


def test_known_bytes() -> None:
    body = struct.pack("<6f", 1.0, 2.0, 3.0, -0.5, 0.25, 0.0)
    pts = parse_ply("a.ply", HEADER + body)
    assert pts.dtype == np.float32 and pts.tolist() == [[1.0, 2.0, 3.0], [-0.5, 0.25, 0.0]]
    assert parse_ply("b.ply", ply_bytes([[1, 2, 3], [-0.5, 0.25, 0]])).tolist() == pts.tolist()


@pytest.mark.parametrize(("data", "match"), [
    (b"PLY\n" + HEADER[4:], r"a\.ply: byte 0: expected a PLY file starting"),
    (HEADER.replace(b"binary_little_endian", b"ascii"), r"header line 2: expected 'format binary_little_endian 1.0'"),
    (HEADER.replace(b"property float y", b"property double y"), r"header line 6: expected 'property float y'"),
    (HEADER.replace(b"vertex 2", b"vertex 2x"), r"header line 4: expected 'element vertex N'"),
    (HEADER.replace(b"vertex 2", b"vertex %d" % (MAX_POINTS + 1)), r"expected at most 1000000 vertices"),
    (HEADER.replace(b"end_header\n", b"element face 0\nend_header\n"), r"header: expected the header lines"),
    (HEADER[:-11], r"header: expected 'end_header' within"),
    (HEADER + struct.pack("<5f", 1, 2, 3, 4, 5), r"byte 136: expected 24 bytes of 2 vertices after the header, got 20"),
    (HEADER + struct.pack("<6f", 1, 2, 3, 4, float("nan"), 6), r"vertex 1 \(byte 152\): expected a finite y"),
    (HEADER + struct.pack("<6f", 1, 2, 3e5, 4, 5, 6), r"vertex 0 \(byte 144\): expected a finite z of at most 10000 m"),
])
def test_malformed_is_one_error(data: bytes, match: str) -> None:
    with pytest.raises(InvalidLog, match=match):
        parse_ply("a.ply", data)


def _demo(tmp_path: Path) -> Path:
    pose = [0.5, 0.0, 0.8, 0.0, 0.0, 0.0, 1.0]
    hand = load_hand()
    return write_demo(tmp_path / "logs", hand, "D0", "Hammer", pose, [0.0, -0.06, 0.12, 0, 0, 0, 1],
                      hand.preshape, [0.8] * 16)


def test_ingest_read_verify_delete(tmp_path: Path, memory: Memory) -> None:
    d = _demo(tmp_path)
    written = parse_ply(str(d), (d / "PointClouds" / "Hammer_D0.ply").read_bytes())
    [src] = discover([d])
    ep = read_episode(src)
    assert list(ep.clouds) == ["Hammer_D0"] and sorted(ep.images) == ["Hammer_D0_0", "Hammer_D0_1", "Hammer_D0_2"]
    memory.ingest(ep)
    again = Memory(memory.settings)
    assert np.array_equal(again.point_cloud("D0", "Hammer_D0"), written)
    assert np.array_equal(again.point_clouds("D0")["Hammer_D0"], written)
    assert again.images("D0")["Hammer_D0_1"] == (d / "Images" / "Hammer_D0_1.png").read_bytes()
    with pytest.raises(KeyError, match=r"expected an object with a stored cloud in episode 'D0' \(\['Hammer_D0'\]\)"):
        again.point_cloud("D0", "Cup_x")
    root = Path(memory.settings.data_dir)
    assert [f.level for f in verify_data_dir(root)] == ["ok"]
    cloud = again.episode_dir("D0") / "clouds" / "Hammer_D0.npy"
    with open(cloud, "r+b") as f:
        f.seek(-4, 2)
        f.write(b"\x00\x00\x80\x7f")
    found = verify_data_dir(root)
    assert [f.path for f in found if f.level == "problem"] == [str(cloud)]
    version_dir = again.episode_dir("D0")
    again.delete("D0")
    assert not version_dir.exists()


def test_bad_cloud_stores_nothing(tmp_path: Path, memory: Memory) -> None:
    d = _demo(tmp_path)
    (d / "PointClouds" / "Hammer_D0.ply").write_bytes(HEADER + b"\x00" * 7)
    with pytest.raises(InvalidLog, match=r"Hammer_D0\.ply: byte 136: expected 24 bytes"):
        memory.ingest(read_episode(discover([d])[0]))
    assert memory.episodes() == []


def test_unknown_object_is_left_out_with_a_warning(tmp_path: Path) -> None:
    d = _demo(tmp_path)
    (d / "PointClouds" / "Ghost_1.ply").write_bytes(ply_bytes([[0, 0, 0]]))
    (d / "Images" / "Hammer_D0_0.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    with pytest.raises(InvalidLog, match=r"Hammer_D0_0\.png: byte 8: expected an IHDR chunk"):
        read_episode(discover([d])[0])
    (d / "Images" / "Hammer_D0_0.png").unlink()
    ep = read_episode(discover([d])[0])
    assert list(ep.clouds) == ["Hammer_D0"]
    assert ep.warnings == [f"{d / 'PointClouds' / 'Ghost_1.ply'} names no object of episode 'D0'; left out"]


def test_export_keeps_clouds_and_views(tmp_path: Path, memory: Memory) -> None:
    d = _demo(tmp_path)
    written = parse_ply(str(d), (d / "PointClouds" / "Hammer_D0.ply").read_bytes())
    views = {f.stem: f.read_bytes() for f in (d / "Images").iterdir()}
    [src] = discover([d])
    memory.ingest(read_episode(src))
    out = export_episode_dir(memory, "D0", tmp_path / "out")
    assert sorted(p.name for p in (out / "PointClouds").iterdir()) == ["Hammer_D0.ply"]
    assert sorted(p.name for p in (out / "Images").iterdir()) == ["Hammer_D0_0.png", "Hammer_D0_1.png", "Hammer_D0_2.png"]
    memory.delete("D0")
    [back] = discover([out])
    ep = read_episode(back)
    assert ep.warnings == [] and np.array_equal(ep.clouds["Hammer_D0"], written) and ep.images == views
    memory.ingest(ep)
    assert np.array_equal(Memory(memory.settings).point_cloud("D0", "Hammer_D0"), written)
