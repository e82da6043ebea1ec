"""The Prolog heap's collapse into huge pages (queries/_hugepages.py): which regions, and that contents stay."""
from __future__ import annotations

import mmap

from queries import _hugepages as H

MAPS = """\
55d0c0a00000-55d0c1234000 rw-p 00000000 00:00 0                          [heap]
7f0000001000-7f0000a00000 rw-p 00000000 00:00 0 
7f0000a00000-7f0000b00000 rw-p 00000000 00:00 0 
7f0001000000-7f0001600000 r--p 00000000 00:00 0 
7f0002000000-7f0002600000 rw-s 00000000 fe:00 1234                       /tmp/m/poses.npy
7f0003000000-7f0003600000 rw-p 00000000 00:00 0                          [stack]
7f0004000000-7f0004400000 ---p 00000000 00:00 0 
"""


def test_the_whole_huge_pages_of_the_anonymous_writable_regions_are_chosen() -> None:
    # [heap]: 0x55d0c0a00000 is 2 MB-aligned, its end 0x55d0c1234000 rounds down to 0x55d0c1200000;
    # the anonymous region 0x7f0000001000.. starts up to 0x7f0000200000 and ends at 0x7f0000a00000;
    # the next one (1 MB) holds no whole huge page; read-only, file-backed, named and
    # inaccessible regions are left out.
    assert H.anonymous_regions(MAPS) == [(0x55D0C0A00000, 0x55D0C1200000), (0x7F0000200000, 0x7F0000A00000)]


def test_nothing_is_collapsed_below_the_threshold() -> None:
    assert H.collapse(min_bytes=1 << 60) == 0


def test_a_collapsed_region_keeps_its_contents() -> None:
    size = 8 << 20
    m = mmap.mmap(-1, size)
    pattern = bytes(range(256)) * (size // 256)
    m.write(pattern)
    done = H.collapse(min_bytes=0)  # 0 where the kernel has no huge pages: the contents stay all the same
    assert done % (2 << 20) == 0
    m.seek(0)
    assert m.read(size) == pattern
    m.close()


def test_no_thread_starts_for_a_small_heap_and_one_for_a_large_one_each_time() -> None:
    H.join_collapse(timeout=180)  # an engine opened by an earlier test may have started one (it waits for idle)
    assert H.collapse_in_background(min_bytes=1 << 60) is None
    first = H.collapse_in_background(min_bytes=0, idle=False)
    assert first is not None
    first.join(timeout=60)
    assert not first.is_alive()
    again = H.collapse_in_background(min_bytes=0, idle=False)  # the first one has ended: another may run
    assert again is not None
    again.join(timeout=60)
