"""Figures of the VR demonstrations (matplotlib, headless): the spoon-placement plot.

The one module that imports matplotlib; it draws what the Prolog queries return.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from queries import _plterm as pt

__all__ = ["placements_relative_to_reference", "plot_placements"]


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
    try:
        import matplotlib
    except ImportError as e:  # pragma: no cover - a dependency of the project
        raise ImportError("matplotlib is needed for plots: pip install matplotlib") from e
    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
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
