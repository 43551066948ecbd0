"""``enginelab heat-release TRACE``: a cylinder-pressure trace analysed for its heat release and burn."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import ParameterError, Problem
from ..io import atomic_write
from .common import (
    FormatOption,
    OutOption,
    OutputFormat,
    OverwriteOption,
    PlotOption,
    SetOption,
    app,
    console,
    csv_text,
    print_csv,
    print_json,
    quantity_option,
    results_folder,
    rich_table,
    run_guarded,
)


def _window(text: str, option: str) -> tuple[float, float]:
    parts = [part.strip() for part in text.split(",")]
    if len(parts) != 2:
        raise ParameterError(Problem(option, text, "must be two angles, e.g. '-60deg,120deg'"))
    start, end = (quantity_option(part, "rad", option, "-60deg,120deg") for part in parts)
    if not start < end:
        raise ParameterError(Problem(option, text, "must go from the earlier angle to the later"))
    return start, end


@app.command("heat-release")
def heat_release(trace: Annotated[Path, typer.Argument(help="CSV with a crank-angle column and a pressure column, "
                                                            "units in the header: crank_angle_deg, pressure_bar.")],
                 preset_name: Annotated[str, typer.Option("--preset", help="The cylinder whose geometry gives the "
                                                                          "volume; `enginelab presets --kind cylinder` "
                                                                          "lists them.")] = "si-2l",
                 kappa: Annotated[Optional[float], typer.Option(help="Constant κ of the first law (default: the "
                                                                     "compression's polytropic exponent going to "
                                                                     "the late expansion's, 90° to 120°, as the "
                                                                     "charge burns).")] = None,
                 trapped_mass: Annotated[Optional[str], typer.Option(help="The trapped mass, e.g. '330mg': κ(T, x) "
                                                                          "of the charge at its mean temperature, "
                                                                          "as the preset's fuel burns, instead.")]
                 = None,
                 window: Annotated[str, typer.Option(help="The crank angles analysed, from firing TDC.")]
                 = "-60deg,120deg",
                 compression: Annotated[str, typer.Option(help="The compression the exponent, pegging and TDC are "
                                                               "checked on.")] = "-100deg,-40deg",
                 peg: Annotated[bool, typer.Option(help="Add the pegging offset to the trace before the analysis "
                                                        "(a relative, piezoelectric trace).")] = False,
                 set_: SetOption = None, out: OutOption = Path("out"), overwrite: OverwriteOption = False,
                 plot: PlotOption = True, format: FormatOption = OutputFormat.table):
    """Analyse a cylinder-pressure trace: apparent heat release, burn points by the first law and
    by Rassweiler-Withers, polytropic exponent, pegging and TDC offsets."""
    def act():
        from .. import plotting
        from ..analysis import heat_release as hr
        from ..components import cylinder_cycle as cc
        from ..params import parse_overrides
        from ..presets.cylinders import cylinder_preset

        if kappa is not None and not kappa > 1.0:
            raise ParameterError(Problem("--kappa", kappa, "must exceed 1"))
        if kappa is not None and trapped_mass is not None:
            raise ParameterError(Problem("--trapped-mass", trapped_mass, "and --kappa choose the κ model twice; "
                                         "give one"))
        mass = None
        if trapped_mass is not None:
            mass = quantity_option(trapped_mass, "kg", "--trapped-mass", "330mg")
            if not mass > 0:
                raise ParameterError(Problem("--trapped-mass", trapped_mass, "must be a positive mass"))
        windows = _window(window, "--window"), _window(compression, "--compression")
        chosen = cylinder_preset(preset_name)
        params = cc.CylinderParams.from_dict({**chosen.params.to_dict(), **parse_overrides(set_ or [])})
        angles, pressure = hr.read_trace(trace)
        first, last = min(windows[0][0], windows[1][0]), max(windows[0][1], windows[1][1])
        if angles[0] > first or angles[-1] < last:
            raise ParameterError(Problem(str(trace), f"{math.degrees(angles[0]):g}° to {math.degrees(angles[-1]):g}°",
                                         f"must cover {math.degrees(first):g}° to {math.degrees(last):g}° from firing "
                                         "TDC (the compression and the window analysed; its angles in degrees, 0 at "
                                         "firing TDC)"))
        analysis = hr.analyse(angles, pressure, lambda a: cc.volume_m3(a, params), kappa, mass, *windows, peg=peg,
                              fuel=chosen.model.fuel)
        stem = f"{trace.stem}-heat-release"
        with results_folder(out, stem, overwrite) as folder:
            files = plotting.heat_release_analysis(analysis, folder) if folder is not None and plot else []
            if folder is not None:
                arrays = analysis["arrays"]
                names = [k for k in arrays if k != "angles_rad"]
                rows = [[math.degrees(a), *(float(arrays[n][i]) for n in names)]
                        for i, a in enumerate(arrays["angles_rad"])]
                files.append(atomic_write(folder / "heat_release.csv", csv_text(["crank_angle_deg", *names], rows)))
            _report(analysis["figures"], format, [out / stem / f.name for f in files])
    run_guarded(act)


def _report(figures: dict, fmt_: OutputFormat, files: list[Path]):
    if fmt_ is OutputFormat.json:
        print_json({"figures": figures, "files": [str(f) for f in files]})
        return
    rows = [["heat released", figures["heat_released_j"], "J"],
            ["peak pressure", figures["peak_pressure_pa"] / 1e5, "bar"],
            ["angle of peak pressure", math.degrees(figures["peak_pressure_angle_rad"]), "°"],
            ["compression's polytropic exponent", figures["compression_exponent"], "-"],
            ["late expansion's polytropic exponent", figures["expansion_exponent"], "-"],
            ["pegging offset (added: --peg)", figures["pegging_offset_pa"] / 1e5, "bar"],
            ["TDC offset of the angle scale", math.degrees(figures["tdc_offset_rad"]), "°"]]
    for key in figures:
        if key.startswith("ca"):
            level = key[2:-4].replace("_", ".")
            rows.append([f"CA{level}: first law / Rassweiler-Withers",
                         f"{math.degrees(figures[key]):.2f} / "
                         f"{math.degrees(figures['rassweiler_withers_' + key]):.2f}", "°"])
    if fmt_ is OutputFormat.csv:
        print_csv(["figure", "value", "unit"], rows)
        return
    console.print(rich_table("heat-release analysis", ["figure", "value", "unit"], rows))
    if files:
        console.print(f"wrote {', '.join(str(f) for f in files)}")
