"""Drawing a run's signals over time (matplotlib, imported lazily): what every Result can plot of
itself, and the figures the plotting layer builds on. PNG files, written atomically."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..io import atomic_write


def pyplot():
    """matplotlib's pyplot on the Agg backend (no display needed), imported when first drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: Path) -> Path:
    """A figure written to ``path`` as PNG, atomically, and closed."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight")
    pyplot().close(fig)
    return atomic_write(path, buffer.getvalue())


def time_series(result, panels: list[tuple[str, str | tuple[str, ...], float]], out_path: str | Path,
                title: str = "", marks: dict[str, float | None] | None = None) -> Path:
    """One panel per (label with unit, signal name or names, scale factor to the label's unit), over
    time (several signals in a panel get a legend); ``marks`` (label -> time in s, or None) draws a
    labelled vertical line at each time given."""
    plt = pyplot()
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 1.6 * len(panels) + 0.8), sharex=True)
    marks = {label: t for label, t in (marks or {}).items() if t is not None}
    for index, (ax, (label, names, scale)) in enumerate(zip(np.atleast_1d(axes), panels)):
        names = (names,) if isinstance(names, str) else names
        for number, name in enumerate(names):
            ax.plot(result.time_s, result[name] * scale, linestyle="-" if number == 0 else "--", label=name)
        if len(names) > 1:
            ax.legend(fontsize=7, loc="best")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        for mark, time_s in marks.items():
            ax.axvline(time_s, color="C3", linestyle="--", linewidth=1.0)
            if index == 0:
                ax.annotate(mark, (time_s, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -10),
                            textcoords="offset points", color="C3", fontsize=8)
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    return save(fig, Path(out_path))
