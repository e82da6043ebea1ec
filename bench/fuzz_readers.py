"""Long fuzz run of every log reader with the mutators of tests/kb/_fuzz.py.

Each input (a real file after 1-3 random mutations: EventData, semantic map, raw JSON, a NEEM
collection, a file of an exported directory) must read cleanly or raise InvalidLog naming file
and position; anything else is a crash, a read past the time guard a hang. Every
``--store-every``-th refused EventData, semantic map, NEEM or exported directory is also
ingested through a Memory holding two episodes, whose catalog and directories must stay as they were.

    .venv/bin/python bench/fuzz_readers.py [--inputs 10000] [--seed 1] [--limit 10] [--json out.json]

Exits 1 if any input crashed or hung or the store changed.
"""
from __future__ import annotations

import argparse
import collections
import hashlib
import json
import logging
import random
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kb.errors import InvalidLog  # noqa: E402
from kb.memory import Memory  # noqa: E402
from kb.readers import discover, read_episode  # noqa: E402
from kb.settings import Settings  # noqa: E402
from tests.conftest import DATA, ROBCOG_2016, ingest_paths  # noqa: E402
from tests.kb._fuzz import TARGETS as FILE_TARGETS, Target, mutate, run_one  # noqa: E402
from tests.kb._fuzz_dirs import DIR_TARGETS, case_root  # noqa: E402

TARGETS = FILE_TARGETS + DIR_TARGETS

#: Relative draw weights: the two large EventData files are drawn less often.
WEIGHTS = {"eventdata-2016-u_0": 1.0, "eventdata-2017-RvYS": 0.5}


def _snapshot(memory: Memory) -> tuple[bytes, list[str]]:
    return memory.catalog_path.read_bytes(), sorted(p.name for p in (memory.root / "episodes").iterdir())


def _store_check(memory: Memory, directory: Path) -> bool:
    """Ingest the refused input as the CLI would; True if it was refused and left the store as it was."""
    before = _snapshot(memory)
    try:
        for src in discover([directory]):
            memory.ingest(read_episode(src))
    except InvalidLog:
        return _snapshot(memory) == before
    return False


def run(n: int, seed: int, limit: float, store_every: int) -> dict[str, Any]:
    """Fuzz ``n`` inputs; returns the counts."""
    work = Path(tempfile.mkdtemp(prefix="kb-fuzz-"))
    memory = Memory(Settings(data_dir=work / "kb-data", _env_file=None))
    ingest_paths(memory, ROBCOG_2016 / "u_1_EventData.owl", DATA / "generations" / "Gx7Q_ED.owl")
    start_state = _snapshot(memory)
    weights = [WEIGHTS.get(t.name, 2.0) for t in TARGETS]
    counts: collections.Counter[str] = collections.Counter()
    per_target: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)
    problems: list[str] = []
    store_checks = store_failures = 0
    inputs = hashlib.sha256()  # the same seed gives the same inputs in every process (exports are canonical)
    t0 = time.monotonic()
    for i in range(n):
        rng = random.Random(seed * 1_000_003 + i)
        target: Target = rng.choices(TARGETS, weights)[0]
        case = work / f"case{i % 2}"
        shutil.rmtree(case, ignore_errors=True)
        case.mkdir()
        data = mutate(target, rng, rng.randint(1, 3))
        inputs.update(target.name.encode() + b"\0" + data)
        outcome = run_one(target, data, case, limit)
        counts[outcome.kind] += 1
        per_target[target.name][outcome.kind] += 1
        if outcome.kind in ("crash", "hang") and len(problems) < 20:
            problems.append(f"input {i} ({target.name}, seed {seed}): {outcome.kind}: {outcome.detail}")
        ingestible = target.kind == "owl" or target in DIR_TARGETS  # raw JSON alone is no episode
        if outcome.kind == "invalid" and ingestible and counts["invalid"] % store_every == 0:
            store_checks += 1
            store_failures += not _store_check(memory, case_root(target, case) or case)
        if (i + 1) % 1000 == 0:
            print(f"  {i + 1} inputs, {time.monotonic() - t0:.0f} s", file=sys.stderr, flush=True)
    unchanged = _snapshot(memory) == start_state and store_failures == 0
    return {"inputs": n, "seconds": round(time.monotonic() - t0, 1), "clean_reads": counts["ok"],
            "clean_errors": counts["invalid"], "crashes": counts["crash"], "hangs": counts["hang"],
            "store_checks": store_checks, "store_unchanged": unchanged, "inputs_sha256": inputs.hexdigest(),
            "per_target": {k: dict(v) for k, v in sorted(per_target.items())}, "problems": problems}


def main() -> int:
    """Run the fuzzing and print the counts; 1 if anything crashed, hung or changed the store."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--inputs", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--limit", type=float, default=10.0, help="seconds one input may take")
    ap.add_argument("--store-every", type=int, default=10, help="ingest every k-th refused OWL, NEEM or exported input")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    logging.getLogger("rdflib").setLevel(logging.CRITICAL)  # rdflib logs every odd literal it meets
    warnings.simplefilter("ignore")  # and warns of odd booleans: neither is an error of the reader
    r = run(args.inputs, args.seed, args.limit, args.store_every)
    print(f"inputs tried     {r['inputs']}  ({r['seconds']} s; sha256 of the inputs {r['inputs_sha256'][:16]})")
    print(f"clean reads      {r['clean_reads']}")
    print(f"clean errors     {r['clean_errors']}  (InvalidLog with file and position)")
    print(f"crashes          {r['crashes']}  (must be 0)")
    print(f"hangs            {r['hangs']}  (must be 0; guard {args.limit} s)")
    print(f"store unchanged  {r['store_unchanged']}  ({r['store_checks']} refused inputs ingested through Memory)")
    for name, c in r["per_target"].items():
        print(f"  {name:30s} " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
    for p in r["problems"]:
        print(p)
    if args.json:
        args.json.write_text(json.dumps(r, indent=1))
    return 0 if r["crashes"] == 0 and r["hangs"] == 0 and r["store_unchanged"] else 1


if __name__ == "__main__":
    sys.exit(main())
