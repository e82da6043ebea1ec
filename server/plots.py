"""Figures of the VR demonstrations (matplotlib, headless): the spoon-placement plot and an
episode's statistics (its events by type over time, the speed of its hands).

The server's one module that draws (with the headless pyplot of :mod:`sim.experiments._plots`);
it draws what the Prolog queries and the pose store return.
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from queries import _plterm as pt
from sim.experiments._plots import pyplot as _pyplot  # the project's headless pyplot (Agg)

__all__ = ["placements_relative_to_reference", "plot_placements", "events_over_time_png", "hand_speed_png",
           "hand_speeds"]


def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png")
    _pyplot().close(fig)
    return buf.getvalue()


def events_over_time_png(events: Sequence[Mapping[str, Any]], start: float, end: float, title: str) -> bytes:
    """A PNG of how many events of each type are going on over the episode (step lines, one per
    type); ``events`` are the timeline's (``type``, ``start``, ``end`` in seconds, ``end`` None while open)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.2), dpi=110)
    types = sorted({str(e["type"]) for e in events})
    grid = np.linspace(start, end if end > start else start + 1.0, 600)
    for kind in types:
        spans = [(float(e["start"]), end if e["end"] is None else float(e["end"])) for e in events if e["type"] == kind]
        going_on = [sum(1 for a, b in spans if a <= t <= b) for t in grid]
        ax.step(grid, going_on, where="post", lw=1.4, label=f"{kind} ({len(spans)})")
    ax.set_xlabel("time since the episode's start (s)")
    ax.set_ylabel("events going on")
    ax.set_title(title, fontsize=10)
    if types:
        ax.legend(fontsize=7, loc="upper right")
    else:
        ax.text(0.5, 0.5, "no events", ha="center", va="center", transform=ax.transAxes, color="0.4")
    ax.grid(alpha=0.3)
    return _png(fig)


def hand_speeds(times: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(midpoint times s, speeds m/s) between consecutive samples of one track; ``positions`` shape
    (n, 3), metres; samples at one time are skipped."""
    dt = np.diff(times)
    keep = dt > 0
    speed = np.linalg.norm(np.diff(positions, axis=0), axis=1)[keep] / dt[keep]
    return ((times[:-1] + times[1:]) / 2)[keep], speed


#: m/s: the top of the hand-speed axis (people move their hands at up to about 3 m/s; faster
#: samples are jumps in the log, such as the first poses of an episode).
MAX_HAND_SPEED = 5.0
#: s: samples further apart than this are drawn without a line between them.
GAP = 0.5


def hand_speed_png(tracks: Mapping[str, tuple[np.ndarray, np.ndarray]], title: str) -> bytes:
    """A PNG of the speed of each hand over time; ``tracks`` maps a hand's name to its sample
    times (s) and positions (shape (n, 3), metres, map frame)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.2), dpi=110)
    off_scale = 0
    for name, (times, positions) in sorted(tracks.items()):
        t, v = hand_speeds(np.asarray(times, dtype=float), np.asarray(positions, dtype=float))
        off_scale += int((v > MAX_HAND_SPEED).sum())
        gaps = np.flatnonzero(np.diff(t) > GAP)  # no line across a stretch without samples
        ax.plot(np.insert(t, gaps + 1, np.nan), np.insert(v, gaps + 1, np.nan), lw=1.2,
                marker="." if len(t) < 200 else None,
                label=f"{name} (median {np.median(v) if len(v) else 0:.2f} m/s)")
    ax.set_ylim(0, MAX_HAND_SPEED)
    ax.set_xlabel("time since the episode's start (s)")
    ax.set_ylabel("speed (m/s)")
    if off_scale:
        title += f" ({off_scale} samples above {MAX_HAND_SPEED:g} m/s off the scale)"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    return _png(fig)


def placements_relative_to_reference(engine: Any, object_type: str, batch: str) -> list[tuple[float, float]]:
    """(depth into the table, lateral to the person's left), metres, of every placement of
    ``object_type`` in ``batch``, relative to where the bowl of the same episode was put
    (``kb_params:placement_in_side_frame/3``)."""
    goal = (f"kb_params:vr_demonstration({pt.atom(object_type)}, [batch({pt.atom(batch)})], D), "
            f"kb_params:placement_in_side_frame(D, [], [X, Y|_])")
    return [(float(r["X"]), float(r["Y"])) for r in engine.query(goal)]


def plot_placements(series: Sequence[tuple[str, list[tuple[float, float]]]], out: Path, object_type: str) -> Path:
    """Scatter the placements of each (label, points) series around the bowl (at the origin),
    seen from above with the person at the bottom, and write a PNG."""
    plt = _pyplot()
    from matplotlib.patches import Circle

    fig, ax = plt.subplots(figsize=(5.5, 5.0), dpi=120)
    ax.add_patch(Circle((0.0, 0.0), 0.08, fill=False, lw=1.5, color="0.3", label="bowl (reference)"))
    markers = ["o", "^", "s", "D"]
    for i, (label, points) in enumerate(series):
        # x on the plot: to the person's right; y: away from the person, into the table
        xs = [-lat for _depth, lat in points]
        ys = [depth for depth, _lat in points]
        ax.scatter(xs, ys, s=22, marker=markers[i % len(markers)], alpha=0.75, label=f"{label} ({len(points)})")
    ax.axhline(0.0, color="0.85", lw=0.8)
    ax.axvline(0.0, color="0.85", lw=0.8)
    ax.set_xlim(-0.35, 0.35)
    ax.set_ylim(-0.3, 0.4)
    ax.set_aspect("equal")
    ax.set_xlabel("to the person's right of the bowl (m)")
    ax.set_ylabel("further into the table (m)")
    ax.set_title(f"{object_type} placements relative to the bowl")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="png")
    plt.close(fig)
    return out
