"""Plots (matplotlib, imported lazily, engineering units on the axes).

Every function writes PNG files atomically and returns their paths.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .io import atomic_write
from .units import pa_to_bar


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight")
    _pyplot().close(fig)
    return atomic_write(path, buffer.getvalue())


def cycle_diagrams(results, out_dir: str | Path, stem: str = "cycle") -> list[Path]:
    """p-V and T-s diagrams of one or several evaluated cycles (``CycleResult``), overlaid."""
    plt = _pyplot()
    out_dir = Path(out_dir)
    fig_pv, ax_pv = plt.subplots(figsize=(7, 5))
    fig_ts, ax_ts = plt.subplots(figsize=(7, 5))
    for index, result in enumerate(results):
        colour = f"C{index}"
        label = f"{result.kind.title} (η = {result.thermal_eff:.3f})"
        for number, line in enumerate(result.paths()):
            kw = {"color": colour, "label": label if number == 0 else None}
            ax_pv.plot(line["volume_m3"] * 1e6, pa_to_bar(line["pressure_pa"]), **kw)
            ax_ts.plot(line["entropy_j_kgk"] / 1e3, line["temperature_k"], **kw)
        c = result.cycle
        s = np.asarray(c.entropy_j_kgk)
        for name, v, p, t, s_i in zip(c.state_names, c.volume_m3, c.pressure_pa, c.temperature_k, s):
            ax_pv.annotate(name, (v * 1e6, pa_to_bar(p)), color=colour, fontsize=8,
                           xytext=(3, 3), textcoords="offset points")
            ax_ts.annotate(name, (s_i / 1e3, t), color=colour, fontsize=8, xytext=(3, 3), textcoords="offset points")
    ax_pv.set(xlabel="volume [cm³]", ylabel="pressure [bar]", title="p–V diagram")
    ax_ts.set(xlabel="specific entropy s − s₀ [kJ/(kg·K)], s₀ at the start of compression", ylabel="temperature [K]",
               title="T–s diagram")
    for ax in (ax_pv, ax_ts):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return [_save(fig_pv, out_dir / f"{stem}-pv.png"), _save(fig_ts, out_dir / f"{stem}-ts.png")]


def efficiency_vs_compression(curves: dict[str, np.ndarray], compression_ratio: np.ndarray, out_path: str | Path,
                              title: str = "Ideal-cycle efficiency (κ const, eq. 2.71, 2.73, 2.75)") -> Path:
    """η_th over ε, one line per labelled curve (Kiencke & Nielsen Figure 2.13).

    Curves labelled "… ρ=…" share a colour per load ρ (the others are then black); "Diesel …" lines
    are dashed, "Seiliger …" dotted.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5))
    loads = sorted({label.split("ρ=")[1] for label in curves if "ρ=" in label}, key=float)
    for label, eta in curves.items():
        colour = f"C{loads.index(label.split('ρ=')[1])}" if "ρ=" in label else "black" if loads else None
        style = "--" if label.startswith("Diesel") else ":" if label.startswith("Seiliger") else "-"
        ax.plot(compression_ratio, eta, style, color=colour, label=label)
    ax.set(xlabel="compression ratio ε [-]", ylabel="thermal efficiency η_th [-]", title=title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, Path(out_path))


def time_series(result, panels: list[tuple[str, str | tuple[str, ...], float]], out_path: str | Path,
                title: str = "", marks: dict[str, float | None] | None = None) -> Path:
    """One panel per (label with unit, signal name or names, scale factor to the label's unit), over
    time (several signals in a panel get a legend); ``marks`` (label -> time in s, or None) draws a
    labelled vertical line at each time given."""
    plt = _pyplot()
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
    return _save(fig, Path(out_path))
