"""The simulator's one matplotlib adapter: a headless pyplot and PNG files.

The experiments' bar chart (:func:`sim.experiments.plot_summaries`) and the specialisation
experiment's base-location heatmaps (:func:`sim.experiments.specialisation_plot.plot_base_distribution`) draw
with it; matplotlib is imported only when a figure is drawn.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["pyplot", "save_png"]


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (no display); ImportError naming the package if it is missing."""
    try:
        import matplotlib
    except ImportError as e:  # pragma: no cover - a dependency of the project
        raise ImportError("matplotlib is needed for plots: pip install matplotlib") from e
    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    return plt


def save_png(fig: Any, out: Path) -> Path:
    """Write ``fig`` to ``out`` as PNG (creating its folder), close it and return the path."""
    from matplotlib import pyplot as plt

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="png")
    plt.close(fig)
    return out
