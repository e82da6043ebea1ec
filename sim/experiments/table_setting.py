"""The table-setting experiments: many seeded runs of a robot asking the service, and their summaries.

An experiment (:data:`EXPERIMENTS`) fixes the robot, its kitchen, where the motion
parameters come from (``heuristics``, ``vr`` or a per-parameter mix of
:data:`sim.robot.decisions.MIXES`), whether the service applies the robot fit to them
(``robot`` or ``none``) and, for VR, the batch of demonstrations. :func:`run_experiment` runs :func:`sim.robot.executive.table_setting`
``runs`` times (run ``i`` with seed ``seed + i``) in worker processes and returns one
:class:`Row` per object per run; :func:`summarise` reduces the rows to the columns of the
literature's results table (success rates, failures per run, execution time).

Results of an experiment ``NAME`` go to ``<out>/NAME.csv`` (the rows),
``<out>/NAME.summary.json``, ``<out>/NAME.md`` (the summary table) and ``<out>/NAME.png``
(its bar chart); :func:`write_results` writes all four. Times are wall-clock seconds.

Like the executive, this module reaches the memory over HTTP only.
"""
from __future__ import annotations

import csv
import inspect
import json
import math
import statistics
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import httpx

from sim.experiments import _csv
from sim.experiments._plots import pyplot, save_png
from sim.experiments.runner import client as http_client, run_tasks
from sim.robot.executive import FAILURE_KINDS, PHASES, TABLE_SETTING, RunResult, table_setting, use_gui

__all__ = ["EXPERIMENTS", "HEADERS", "LEGEND", "OBJECTS", "Experiment", "ExperimentError", "MissingData", "Row", "Summary",
           "check_data", "experiment", "plot_summaries", "read_csv", "read_summary", "result_paths",
           "run_experiment", "summarise", "summary_markdown", "summary_table", "write_csv", "write_results"]

#: The objects of a run, in carrying order (the world's names).
OBJECTS = tuple(c.lower() for c in TABLE_SETTING)


class ExperimentError(RuntimeError):
    """An experiment cannot be run: the service did not answer as expected."""


class MissingData(ExperimentError, LookupError):
    """The memory lacks an experiment's environment or VR batch; the message names the command that adds it."""


@dataclass(frozen=True)
class Experiment:
    """One row of the literature's experiments: who sets the table where, with which knowledge.

    Attributes
    ----------
    name : e.g. ``"Pr2VrSim"``.
    robot : ``"pr2"`` or ``"boxy"``.
    kitchen : the robot's environment, ``"robot_similar"`` or ``"robot_modified"``.
    source : where the motion parameters come from, ``"heuristics"``, ``"vr"`` or a mix
        (``"vr-bases"``, ``"vr-grasps"``, ``"vr-placements"``: VR for those, heuristics for
        the rest).
    fit : ``"robot"`` (the robot's reach window, arm shift, footprint and reachable
        placements applied to the candidates) or ``"none"``.
    batch : the VR demonstrations used (a batch of :data:`sim.vr.batches.BATCHES`), or None.
    description : one line for tables.
    """

    name: str
    robot: str
    kitchen: str
    source: str
    fit: str
    batch: str | None
    description: str


#: Where the experiments are listed, one row each, in the literature's order.
EXPERIMENTS_FILE = Path(__file__).resolve().with_name("experiments.csv")


def _read_experiments(path: Path) -> dict[str, Experiment]:
    """The experiments of ``path`` (columns as :class:`Experiment`'s fields; an empty batch is None)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    expected = [f.name for f in fields(Experiment)]
    if not rows or list(rows[0]) != expected:
        raise ExperimentError(f"expected the columns {expected!r} in {path}, got {list(rows[0]) if rows else []!r}")
    return {r["name"]: Experiment(r["name"], r["robot"], r["kitchen"], r["source"], r["fit"], r["batch"] or None,
                                  r["description"]) for r in rows}


#: The experiments of the literature's table-setting evaluation, in its order.
EXPERIMENTS: dict[str, Experiment] = _read_experiments(EXPERIMENTS_FILE)


def experiment(name: str) -> Experiment:
    """The experiment called ``name``; ValueError naming the known ones otherwise."""
    try:
        return EXPERIMENTS[name]
    except KeyError:
        raise ValueError(f"expected an experiment among {', '.join(EXPERIMENTS)}, got {name!r}") from None


@dataclass(frozen=True)
class Row:
    """The outcome of carrying one object in one run.

    Attributes
    ----------
    experiment, run, seed : which experiment, run index (from 0) and the run's seed.
    object : ``"bowl"``, ``"cup"`` or ``"spoon"``.
    success : the object stands at its chosen placement on the DiningTable.
    non_recoverable : the phase that gave up (``search``/``fetch``/``deliver``), ``""`` on success.
    perception, navigation, manipulation : recoverable failures of that kind.
    retries : recoverable failures followed by another attempt.
    time_s : seconds of wall-clock time carrying the object.
    reason : why the phase gave up, ``""`` on success.
    """

    experiment: str
    run: int
    seed: int
    object: str
    success: bool
    non_recoverable: str
    perception: int
    navigation: int
    manipulation: int
    retries: int
    time_s: float
    reason: str

    def key(self) -> tuple[int, int, str]:
        """Sort key: run, then carrying order."""
        return (self.run, OBJECTS.index(self.object) if self.object in OBJECTS else len(OBJECTS), self.object)

    def without_time(self) -> tuple[Any, ...]:
        """Every field but ``time_s`` (what the seed determines)."""
        return tuple(getattr(self, f.name) for f in fields(self) if f.name != "time_s")




def _row_of(name: str, run: int, seed: int, r: RunResult) -> Row:
    counts = {kind: int(r.failures.get(kind, 0)) for kind in FAILURE_KINDS}  # the fields named by the kinds
    return Row(name, run, seed, r.object_name, bool(r.success), r.non_recoverable or "", **counts,
               retries=int(r.retries), time_s=float(r.wall_time), reason=r.reason or "")


def _rows_of(name: str, run: int, seed: int, results: Sequence[RunResult]) -> list[Row]:
    return [_row_of(name, run, seed, r) for r in results]


# -- running ---------------------------------------------------------------------------------

def _logging_options(name: str, run: int, token: str | None) -> dict[str, Any]:
    """The keywords that make :func:`table_setting` record the run as episode ``<name>_<run:03d>``
    (none when the executive cannot record)."""
    accepted = inspect.signature(table_setting).parameters
    kw = {"log_episode": f"{name}_{run:03d}", "token": token, "experiment_name": name}
    return {k: v for k, v in kw.items() if k in accepted} if "log_episode" in accepted else {}


def _has_batch(client: Any, batch: str) -> bool:
    """Whether the memory lists an episode tagged ``<batch>_…`` (when no environment can be asked)."""
    resp = client.get("/api/episodes")
    return resp.status_code == 200 and any(str(e.get("id", "")).startswith(f"{batch}_") for e in resp.json())


def check_data(client: Any, names: Iterable[str]) -> None:
    """Ask the service whether the memory holds what the experiments need; raise :class:`MissingData`.

    One question per experiment (the bowl's likely location): an unknown environment is a
    400 answer, a VR batch without demonstrations gives no candidates (without the
    environment, the episode list is searched for the batch's tags). The error names
    every missing environment and batch and the ``kb demo-data`` commands that add them.
    """
    kitchens: list[str] = []
    batches: list[str] = []
    for e in (experiment(n) for n in names):
        query: dict[str, Any] = {"object_type": "bowl", "environment": e.kitchen, "robot": e.robot,
                                 "source": "vr" if e.batch is not None else e.source, "fit": e.fit}
        if e.batch is not None:
            query["batch"] = e.batch
        try:
            resp = client.get("/api/params/object_likely_location", params=query)
        except httpx.HTTPError as err:
            raise ExperimentError(f"expected the service to answer, got {type(err).__name__}: {err}") from None
        if resp.status_code != 200:
            text = resp.text
            if "does not exist" in text and e.kitchen in text:
                if e.kitchen not in kitchens:
                    kitchens.append(e.kitchen)
                if e.batch is not None and e.batch not in batches and not _has_batch(client, e.batch):
                    batches.append(e.batch)
                continue
            raise ExperimentError(f"expected an answer to {query!r}, got HTTP {resp.status_code}: {text[:300]!r}")
        if e.batch is not None and not resp.json().get("candidates") and e.batch not in batches:
            batches.append(e.batch)
    missing, commands = [], []
    if kitchens:
        missing.append("the environment(s) " + ", ".join(kitchens))
        commands.append("kb demo-data kitchens --ingest")  # writes both robot kitchens
    if batches:
        missing.append("VR demonstrations of the batch(es) " + ", ".join(batches))
        commands.append(f"kb demo-data generate {' '.join(batches)} --ingest")
    if missing:
        raise MissingData(f"expected {' and '.join(missing)} in the memory, found none "
                          f"(add them with `{'` and `'.join(commands)}`)")


def _one_run(name: str, run: int, seed: int, token: str | None, log: bool, client: Any) -> list[Row]:
    """Run ``run`` of experiment ``name`` with ``seed`` over ``client`` (the world is cached by the executive)."""
    e = EXPERIMENTS[name]
    kw = _logging_options(name, run, token) if log else {}
    try:
        results = table_setting(client, e.kitchen, e.robot, e.source, seed, e.batch, fit=e.fit, **kw)
    except RuntimeError as err:  # e.g. the service refused the episode upload
        raise ExperimentError(f"expected run {run} of {name} (seed {seed}) to complete, got: {err}") from None
    return _rows_of(name, run, seed, results)


def run_experiment(name: str, base_url: str, *, runs: int = 100, jobs: int = 2, seed: int = 0,
                   token: str | None = None, log: bool = True, check: bool = True,
                   progress: Callable[[int, int], None] | None = None, gui: bool = False) -> list[Row]:
    """Run experiment ``name`` against the service at ``base_url``; one :class:`Row` per object per run.

    Parameters
    ----------
    runs : table-setting runs; run ``i`` uses seed ``seed + i`` (the objects' start poses and
        the heuristics' sampling derive from it).
    jobs : worker processes (spawned; each has its own HTTP client and reuses its world);
        1 runs in this process (the executive's world cache stays open: ``close_worlds()``).
    token : bearer token for the service (reads off loopback, the episode uploads).
    log : record every run as a robot episode ``<name>_<run:03d>`` in the memory.
    check : first ask whether the memory holds the environment and batch (:func:`check_data`).
    progress : called as ``progress(done, total)`` after each run.
    gui : show the runs in PyBullet's GUI window (needs a display; runs in this process,
        whatever ``jobs`` says).

    Returns the rows sorted by run and carrying order: the same for the same seed whatever
    ``jobs`` is (except ``time_s``). Raises ValueError for an unknown name or bad counts,
    :class:`MissingData` when the memory lacks what the experiment needs.
    """
    experiment(name)
    if runs < 1:
        raise ValueError(f"expected runs >= 1, got {runs!r}")
    if jobs < 1:
        raise ValueError(f"expected jobs >= 1, got {jobs!r}")
    if gui:  # one window, in this process
        use_gui(True)
    if check:
        with http_client(base_url, token) as c:
            check_data(c, [name])
    tasks = [(name, i, seed + i, token, log) for i in range(runs)]
    per_run = run_tasks(_one_run, tasks, base_url, token=token, jobs=jobs, in_process=gui, progress=progress)
    rows = [row for rs in per_run for row in rs]
    return sorted(rows, key=Row.key)


# -- CSV -------------------------------------------------------------------------------------

def write_csv(rows: Iterable[Row], path: Path) -> Path:
    """Write the rows with a header line (times with full float precision); returns the path."""
    return _csv.write_rows(rows, Row, path)


def read_csv(path: Path) -> list[Row]:
    """The rows of a file :func:`write_csv` wrote; ValueError naming the file and line otherwise."""
    return _csv.read_rows(path, Row)


# -- summaries -------------------------------------------------------------------------------

@dataclass
class Summary:
    """The literature's columns for one experiment.

    Attributes
    ----------
    experiment : the name; robot, kitchen, source, batch from :data:`EXPERIMENTS` ("" if unknown).
    runs : table-setting runs; ``objects`` rows.
    success_rate : successful objects / all objects, percent.
    object_success : percent successful per object (``bowl``, ``cup``, ``spoon``).
    all_placed : runs with every object placed, percent.
    non_recoverable : per phase (search, fetch, deliver), non-recoverable failures per run.
    recoverable : per kind (perception, navigation, manipulation), recoverable failures per run.
    successful_runs : runs with every object placed.
    time_mean, time_sd : seconds of a successful run (the sum of its objects' times): mean and
        sample standard deviation (0 for one run); None without successful runs.
    fit : the robot fit of :data:`EXPERIMENTS` (``robot``/``none``).
    seeds : the runs' seeds, ``"FIRST..LAST"`` (run i: FIRST + i).
    commit, command : the git commit the rows were made from and the command that made them
        (given to :func:`write_results`; "" if unknown).
    """

    experiment: str
    runs: int
    objects: int
    success_rate: float
    object_success: dict[str, float]
    all_placed: float
    non_recoverable: dict[str, float]
    recoverable: dict[str, float]
    successful_runs: int
    time_mean: float | None
    time_sd: float | None
    robot: str = ""
    kitchen: str = ""
    source: str = ""
    batch: str = ""
    fit: str = ""
    seeds: str = ""
    commit: str = ""
    command: str = ""

    def as_json(self) -> dict[str, Any]:
        """A JSON-friendly dict (:func:`read_summary` reads it back)."""
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Summary:
        """The summary of :meth:`as_json`'s dict."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in known})


def _pct(part: int, whole: int) -> float:
    return 100.0 * part / whole if whole else 0.0


def summarise(rows: Sequence[Row]) -> Summary:
    """Reduce the rows of one experiment to its :class:`Summary`.

    A run is the rows sharing a run index; it is successful when all of them succeeded,
    and its time is the sum of their ``time_s``. ValueError for no rows or several experiments.
    """
    if not rows:
        raise ValueError("expected rows of one experiment, got none")
    names = sorted({r.experiment for r in rows})
    if len(names) != 1:
        raise ValueError(f"expected rows of one experiment, got {names!r}")
    by_run: dict[int, list[Row]] = {}
    for r in rows:
        by_run.setdefault(r.run, []).append(r)
    n_runs = len(by_run)
    objects = list(OBJECTS) + sorted({r.object for r in rows} - set(OBJECTS))
    object_success = {}
    for o in objects:
        of = [r for r in rows if r.object == o]
        if of or o in OBJECTS:
            object_success[o] = _pct(sum(r.success for r in of), len(of))
    ok_runs = [rs for rs in by_run.values() if all(r.success for r in rs)]
    times = [math.fsum(r.time_s for r in rs) for rs in ok_runs]
    e = EXPERIMENTS.get(names[0])
    seeds = sorted({r.seed for r in rows})
    return Summary(
        experiment=names[0], runs=n_runs, objects=len(rows),
        success_rate=_pct(sum(r.success for r in rows), len(rows)),
        object_success=object_success,
        all_placed=_pct(len(ok_runs), n_runs),
        non_recoverable={p: sum(r.non_recoverable == p for r in rows) / n_runs for p in PHASES},
        recoverable={k: sum(getattr(r, k) for r in rows) / n_runs for k in FAILURE_KINDS},
        successful_runs=len(ok_runs),
        time_mean=statistics.fmean(times) if times else None,
        time_sd=(statistics.stdev(times) if len(times) > 1 else 0.0) if times else None,
        robot=e.robot if e else "", kitchen=e.kitchen if e else "", source=e.source if e else "",
        batch=(e.batch or "") if e else "", fit=e.fit if e else "", seeds=f"{seeds[0]}..{seeds[-1]}")


#: Headers of the summary table, one column per :class:`Summary` figure.
HEADERS = ["experiment", "robot", "kitchen", "source", "fit", "runs", "success %", *(f"{o} %" for o in OBJECTS),
           "all 3 %", *(f"NR {p}" for p in PHASES), *(f"R {k}" for k in FAILURE_KINDS), "time s"]


#: What the table's abbreviations mean.
LEGEND = ("NR: non-recoverable failures per run (the phase gave up); R: recoverable failures per run; "
          "time: mean ± sd seconds of the runs that placed all three objects.")


def _cells(s: Summary) -> list[str]:
    time = "–" if s.time_mean is None or s.time_sd is None else f"{s.time_mean:.2f} ± {s.time_sd:.2f}"
    return [s.experiment, s.robot, s.kitchen, s.source + (f" ({s.batch})" if s.batch else ""), s.fit, str(s.runs),
            f"{s.success_rate:.1f}", *(f"{s.object_success.get(o, 0.0):.1f}" for o in OBJECTS),
            f"{s.all_placed:.1f}", *(f"{s.non_recoverable.get(p, 0.0):.2f}" for p in PHASES),
            *(f"{s.recoverable.get(k, 0.0):.2f}" for k in FAILURE_KINDS), time]


def summary_table(summaries: Sequence[Summary]) -> list[list[str]]:
    """The text cells of the side-by-side table (columns :data:`HEADERS`, one row per experiment)."""
    return [_cells(s) for s in summaries]


def summary_markdown(summaries: Sequence[Summary]) -> str:
    """The side-by-side Markdown table, one row per experiment, with a legend line.

    NR = non-recoverable failures per run (the phase gave up), R = recoverable failures per
    run; time = mean ± sd seconds of the runs that placed all three objects.
    """
    right = [h not in ("experiment", "robot", "kitchen", "source", "fit") for h in HEADERS]
    lines = ["| " + " | ".join(HEADERS) + " |",
             "|" + "|".join("---:" if r else "---" for r in right) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in summary_table(summaries)]
    lines += ["", LEGEND]
    return "\n".join(lines) + "\n"


def plot_summaries(summaries: Sequence[Summary], out: Path) -> Path:
    """A bar chart (PNG, matplotlib Agg): per experiment the success rate and each object's success."""
    plt = pyplot()
    series = [("all objects", [s.success_rate for s in summaries])]
    series += [(o, [s.object_success.get(o, 0.0) for s in summaries]) for o in OBJECTS]
    n = len(summaries)
    width = 0.8 / len(series)
    fig, ax = plt.subplots(figsize=(max(4.5, 1.3 * n + 1.5), 3.8), dpi=120)
    for j, (label, values) in enumerate(series):
        xs = [i - 0.4 + width * (j + 0.5) for i in range(n)]
        ax.bar(xs, values, width, label=label)
    ax.set_xticks(range(n))
    ax.set_xticklabels([s.experiment for s in summaries], rotation=30 if n > 3 else 0, ha="right" if n > 3 else "center",
                       fontsize=8)
    ax.set_ylim(0, 105)
    ax.set_ylabel("success (%)")
    ax.set_title("Table setting: success rate" + (f" ({summaries[0].runs} runs)" if n == 1 else ""))
    ax.legend(fontsize=7, ncol=len(series), loc="upper center", bbox_to_anchor=(0.5, -0.22 if n > 3 else -0.12))
    fig.tight_layout()
    return save_png(fig, out)


# -- result files ----------------------------------------------------------------------------

def result_paths(out_dir: Path, name: str) -> dict[str, Path]:
    """The files of experiment ``name``: ``csv``, ``summary`` (JSON), ``md``, ``png``."""
    d = Path(out_dir)
    return {"csv": d / f"{name}.csv", "summary": d / f"{name}.summary.json", "md": d / f"{name}.md",
            "png": d / f"{name}.png"}


def write_results(rows: Sequence[Row], out_dir: Path, *, plot: bool = True, commit: str = "",
                  command: str = "") -> Summary:
    """Write an experiment's CSV, summary JSON, Markdown table and (``plot``) bar chart; returns the
    summary, which records the ``commit`` and ``command`` that made the rows."""
    s = summarise(rows)
    s.commit, s.command = commit, command
    paths = result_paths(out_dir, s.experiment)
    write_csv(rows, paths["csv"])
    paths["summary"].write_text(json.dumps(s.as_json(), indent=1) + "\n")
    paths["md"].write_text(f"# {s.experiment}\n\n" + summary_markdown([s]))
    if plot:
        plot_summaries([s], paths["png"])
    return s


def read_summary(path: Path) -> Summary:
    """The summary in a ``<name>.summary.json`` file; ValueError naming the file otherwise."""
    path = Path(path)
    try:
        return Summary.from_json(json.loads(path.read_text()))
    except (ValueError, TypeError) as e:
        raise ValueError(f"{path}: expected an experiment summary, got {e}") from None
