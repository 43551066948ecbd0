"""``enginelab free-piston``: the NRC ME-240 free-piston gasifier, run from its air start."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.markup import escape

from ..errors import ParameterError, Problem, SimulationError, unknown_choice
from ..io import atomic_write
from ..params import load_mapping, parse_overrides
from ..presets.free_pistons import DEFAULT as DEFAULT_PRESET
from ..units import HORSEPOWER_W, INCH_M, POUND_MASS_KG, PSI_PA
from .common import (
    ConfigOption,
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
    progress_bar,
    quantity_option,
    results_folder,
    rich_table,
    run_guarded,
)

free_piston_app = typer.Typer(help="The free-piston gasifier of NRC ME-240 (Swiderski, Rueter & Gagné 1973).",
                              no_args_is_help=True)
app.add_typer(free_piston_app, name="free-piston")

#: the figures shown: (key, label, factor from SI to the report's unit, that unit, SI unit); the
#: first eight are ME-240 Table 2's outputs, in its order and units
SHOWN = (("idp_m", "inner dead point (IDP)", 1 / INCH_M, "in", "m"),
         ("odp_m", "outer dead point (ODP)", 1 / INCH_M, "in", "m"),
         ("gas_power_w", "gas horsepower", 1 / HORSEPOWER_W, "hp", "W"),
         ("frequency_per_s", "frequency", 60.0, "1/min", "1/s"),
         ("specific_fuel_consumption_kg_j", "SFC", 3600 * HORSEPOWER_W / POUND_MASS_KG, "lbm/ghph", "kg/J"),
         ("delivery_temperature_k", "gas delivery temperature", 1.0, "K", "K"),
         ("mass_flow_kg_s", "mass flow", 1 / POUND_MASS_KG, "lbm/s", "kg/s"),
         ("fuel_flow_kg_s", "fuel flow", 3600 / POUND_MASS_KG, "lbm/h", "kg/s"),
         ("receiver_pressure_pa", "receiver pressure (cycle mean)", 1 / PSI_PA, "psia", "Pa"),
         ("peak_pressure_pa", "diesel peak pressure", 1 / PSI_PA, "psia", "Pa"),
         ("trapped_air_kg", "air trapped per cycle", 1e3 / POUND_MASS_KG, "10⁻³ lbm", "kg"),
         ("gasifier_eff", "gasifier efficiency (ghp / fuel power)", 100.0, "%", "1"),
         ("friction_power_w", "friction power", 1 / HORSEPOWER_W, "hp", "W"),
         ("diesel_energy_residual_frac", "first-law residual, diesel charge", 100.0, "% of heat", "1"),
         ("mechanical_energy_residual_frac", "energy residual, pistons", 100.0, "% of diesel work", "1"))


def _inputs(combustion_model: int, cycles: int, config: Optional[Path], sets: Optional[list[str]],
            preset: str = DEFAULT_PRESET):
    """(the preset's model with the combustion model asked, its parameters with the config file's and
    the ``--set`` values), every problem with them reported at once."""
    from .. import presets
    from ..components import free_piston as fp

    problems = []
    if combustion_model not in (1, 2):
        problems.append(Problem("--combustion-model", combustion_model, "must be 1 (constant volume, then constant "
                                "pressure) or 2 (heat release from Δx₅ before IDP)"))
    if cycles < 10:
        problems.append(Problem("--cycles", cycles, f"must be at least 10 (steadiness is judged over the last "
                                f"{fp.SETTLING_WINDOW})"))
    try:
        chosen = presets.load(preset, kind="free-piston")
        params = fp.FreePistonParams.from_dict({**chosen.params.to_dict(), **(load_mapping(config) if config else {}),
                                                **parse_overrides(sets or [])})
    except ParameterError as error:
        problems += error.problems
    if problems:
        raise ParameterError(problems)
    return dataclasses.replace(chosen.model, combustion_model=combustion_model), params


def _settled(combustion_model, cycles, config, sets, preset: str = DEFAULT_PRESET):
    """The inputs checked, and a run from the air start that did not fail."""
    from ..components import free_piston as fp

    model, params = _inputs(combustion_model, cycles, config, sets, preset)
    run = fp.simulate(params, model, cycles)
    if run.failure is not None:
        _raise_failure(run)
    return run


def _raise_failure(run):
    cycle = int((run.cycles["idp_m"] == run.cycles["idp_m"]).sum()) + 1
    position_m = run.final()["piston.position_m"]
    raise SimulationError("position_m", f"t = {run.failure.time_s:.4g} s (cycle {cycle} from the start)",
                          f"= {position_m:.4g} m ({position_m / INCH_M:.3f} in): {run.failure.reason}")


def _cycles_csv(run) -> str:
    names = list(run.cycles)
    rows = [[k + 1, *(float(run.cycles[n][k]) for n in names)] for k in range(len(run.cycles["idp_m"]))]
    return csv_text(["cycle", *names], rows)


@free_piston_app.command("run")
def run_command(combustion_model: Annotated[int, typer.Option(help="1: constant volume to a preset peak, then "
                                                                   "constant pressure; 2: heat release from Δx₅ "
                                                                   "before IDP (ME-240 §3.1).")] = 2,
                cycles: Annotated[int, typer.Option(help="Cycles run from the air start (ME-240 §3.4 used "
                                                         "100).")] = 150,
                preset: Annotated[str, typer.Option(help="A free piston; `enginelab presets --kind free-piston` "
                                                         "lists them.")] = DEFAULT_PRESET,
                config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
                overwrite: OverwriteOption = False, plot: PlotOption = True,
                format: FormatOption = OutputFormat.table):
    """Run the gasifier (a free-piston preset, with the config file's and ``--set`` values on its
    parameters) from its air start until it settles: ME-240 Table 2's figures of the last cycle,
    and plots of the motion, each chamber's p–V loop and the settling."""
    def act():
        from .. import plotting
        from ..components import free_piston as fp

        run = _settled(combustion_model, cycles, config, set_, preset)
        stem = f"free-piston-model-{combustion_model}"
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None:
                if plot:
                    files = plotting.free_piston_run(run, fp.trace_cycle(run), folder)
                atomic_write(folder / "cycles.csv", _cycles_csv(run).encode())
                files.append(folder / "cycles.csv")
        _report(run, format, [out / stem / f.name for f in files])
    run_guarded(act)


def _report(run, fmt_: OutputFormat, files: list[Path]):
    from ..components import free_piston as fp

    last, steady, model = run.kpis, run.settling.after_cycles, fp.made_by(run)[1]
    if fmt_ is OutputFormat.json:
        print_json({"combustion_model": model.combustion_model, "figures": last,
                    "settled_from_cycle": None if steady is None else steady + 1,
                    "cycles": len(run.cycles["idp_m"]), "files": [str(f) for f in files]})
        return
    if fmt_ is OutputFormat.csv:
        print_csv(["figure", "value", "unit", "SI value", "SI unit"],
                  [[label, last[key] * factor, unit, last[key], si] for key, label, factor, unit, si in SHOWN])
        return
    header = ["figure", "value", "unit", "SI"]
    rows = [[label, last[key] * factor, unit, f"{last[key]:.6g} {si}"] for key, label, factor, unit, si in SHOWN]
    count = len(run.cycles["idp_m"])
    console.print(rich_table(f"free-piston gasifier, combustion model {model.combustion_model}: cycle {count} "
                             "from the air start", header, rows))
    for warning in run.warnings:
        console.print(f"[yellow]warning:[/] {escape(warning)}")
    if steady is not None:
        console.print(f"steady from cycle {steady + 1}")
    if files:
        console.print(f"wrote {', '.join(str(f) for f in files)}")


#: the table's columns as ME-240 Table 2 heads them
OUTPUT_LABELS = ("IDP", "ODP", "gas horsepower", "frequency", "SFC", "gas delivery temperature", "mass flow",
                 "fuel flow")


@free_piston_app.command("sensitivity")
def sensitivity_command(combustion_model: Annotated[int, typer.Option(help="1 or 2 (ME-240 §3.1).")] = 2,
                        cycles: Annotated[int, typer.Option(help="Cycles from the air start before the periodic "
                                                                 "running is found by shooting.")] = 100,
                        config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
                        overwrite: OverwriteOption = False, plot: PlotOption = True,
                        format: FormatOption = OutputFormat.table):
    """ME-240 Table 2, the effects of small changes: % change of each output per 1 % change of each
    parameter under the table's running conditions, by forward-mode AD through the periodic running
    and by ±1 % perturbations of it, side by side."""
    def act():
        from .. import plotting
        from ..analysis import free_piston_sensitivity as sens
        from ..components import free_piston as fp

        run = _settled(combustion_model, cycles, config, set_)
        standard = sens.standard_running(run)
        by_ad = sens.by_automatic_differentiation(run, standard)
        with progress_bar("±1 % perturbations", format is not OutputFormat.json) as report:
            by_steps = sens.by_perturbation(run, standard, report)
        difference = float(np.max(np.abs(by_ad.elasticities - by_steps.elasticities)))
        stem = f"free-piston-sensitivity-model-{combustion_model}"
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None:
                if plot:
                    files.append(plotting.small_changes(
                        [row[1] for row in sens.ROWS], list(OUTPUT_LABELS), by_ad.elasticities,
                        f"effects of small changes, combustion model {combustion_model} (NRC ME-240 Table 2)",
                        folder / "sensitivity.png"))
                table = _sensitivity_csv(sens, fp.made_by(run)[0], by_ad, by_steps)
                atomic_write(folder / "sensitivity.csv", table.encode())
                files.append(folder / "sensitivity.csv")
        _report_sensitivity(sens, run, standard, by_ad, difference, format, [out / stem / f.name for f in files])
    run_guarded(act)


def _sensitivity_rows(sens, params, table):
    return [[label, getattr(params, name) * factor, unit, *table.elasticities[i], figure, condition]
            for i, (name, label, factor, unit, condition, figure) in enumerate(sens.ROWS)]


def _sensitivity_csv(sens, params, by_ad, by_steps) -> str:
    header = ["parameter", "standard value", "unit", *OUTPUT_LABELS, "figure", "condition"]
    rows = [["AD: " + row[0], *row[1:]] for row in _sensitivity_rows(sens, params, by_ad)]
    rows += [["±1 %: " + row[0], *row[1:]] for row in _sensitivity_rows(sens, params, by_steps)]
    return csv_text(header, rows)


def _report_sensitivity(sens, run, standard, by_ad, difference: float, fmt_: OutputFormat, files: list[Path]):
    from ..components import free_piston as fp

    header = ["parameter", "standard", "unit", *OUTPUT_LABELS, "Fig.", "held"]
    rows = _sensitivity_rows(sens, fp.made_by(run)[0], by_ad)
    if fmt_ is OutputFormat.json:
        print_json({"combustion_model": fp.made_by(run)[1].combustion_model, "method": by_ad.method,
                    "outputs": list(OUTPUT_LABELS), "standard": standard.figures,
                    "rows": [dict(zip(header, row)) for row in rows],
                    "largest_difference_to_perturbations": difference,
                    "floquet_multipliers_abs": sorted(np.abs(standard.multipliers).tolist(), reverse=True)[:4],
                    "files": [str(f) for f in files]})
        return
    if fmt_ is OutputFormat.csv:
        print_csv(header, rows)
        return
    model = fp.made_by(run)[1].combustion_model
    console.print(rich_table(f"effects of small changes (% per 1 %), combustion model {model}:"
                             f" {by_ad.method}", header, rows))
    console.print(f"±1 % perturbations of the periodic running give the same table to within {difference:.2g}; "
                  f"the periodic running settles in about {standard.settling_cycles:.0f} cycles (largest Floquet "
                  f"multiplier {np.max(np.abs(standard.multipliers)):.3f})")
    if files:
        console.print(f"wrote {', '.join(str(f) for f in files)}")


@free_piston_app.command("stability")
def stability_command(volumes: Annotated[str, typer.Option(help="Receiver volumes, comma-separated, each with "
                                                                "its unit.")] = "1ft3,2ft3,4.7ft3",
                      combustion_model: Annotated[int, typer.Option(help="1 or 2 (ME-240 §3.1).")] = 2,
                      cycles: Annotated[int, typer.Option(help="Cycles run from the air start.")] = 300,
                      config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
                      overwrite: OverwriteOption = False, plot: PlotOption = True,
                      format: FormatOption = OutputFormat.table):
    """ME-240 §3.4 (Figure 21): settling from the air start for several receiver volumes, the cycle
    each becomes steady at, the settling its largest Floquet multiplier predicts, and the same
    equilibrium for all."""
    def act():
        from .. import plotting
        from ..analysis import free_piston_periodic as periodic
        from ..components import free_piston as fp
        from ..components.free_piston import CUBIC_FOOT_M3

        chosen = [quantity_option(text.strip(), "m³", "--volumes", "2ft3") for text in volumes.split(",")]
        model, params = _inputs(combustion_model, cycles, config, set_)
        if any(v <= 0.0 for v in chosen):
            raise ParameterError(Problem("--volumes", volumes, "must all be positive"))
        rows, runs = [], {}
        with progress_bar("receiver volumes", format is not OutputFormat.json) as report:
            for i, volume in enumerate(chosen):
                run = fp.simulate(params.replace(receiver_volume_m3=volume), model, cycles)
                if run.failure is not None:
                    _raise_failure(run)
                running = periodic.periodic_running(run)
                label = f"{volume / CUBIC_FOOT_M3:.3g} ft³"
                runs[label] = run
                steady = run.settling.after_cycles
                rows.append([label, "not steady" if steady is None else steady + 1,
                             running.settling_cycles, float(np.max(np.abs(running.multipliers))),
                             running.figures["idp_m"] / INCH_M, running.figures["gas_power_w"] / HORSEPOWER_W,
                             running.figures["receiver_pressure_pa"] / PSI_PA])
                if report is not None:
                    report((i + 1) / len(chosen))
        stem = f"free-piston-stability-model-{combustion_model}"
        header = ["receiver", "steady from cycle", "cycles to 10⁻³ (multiplier)", "largest multiplier",
                  "IDP [in]", "gas horsepower [hp]", "receiver pressure [psia]"]
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None:
                if plot:
                    files.append(plotting.free_piston_stability(runs, folder / "stability.png"))
                atomic_write(folder / "stability.csv", csv_text(header, rows).encode())
                files.append(folder / "stability.csv")
        files = [out / stem / f.name for f in files]
        if format is OutputFormat.json:
            print_json({"rows": [dict(zip(header, row)) for row in rows], "files": [str(f) for f in files]})
        elif format is OutputFormat.csv:
            print_csv(header, rows)
        else:
            console.print(rich_table(f"settling against receiver volume, combustion model {combustion_model} "
                                     "(the periodic running by shooting)", header, rows))
            if files:
                console.print(f"wrote {', '.join(str(f) for f in files)}")
    run_guarded(act)


def _parameter_display(name: str) -> tuple[str, float, str]:
    """(label, factor from SI, unit) with which a swept parameter is shown: Table 2's where it is
    one of the table's."""
    from ..analysis import free_piston_sensitivity as sens
    from ..units import unit_of

    shown = {row[0]: (row[1], row[2], row[3]) for row in sens.ROWS} | {"fuel_per_cycle_kg": ("fuel per cycle", 1e3,
                                                                                            "g")}
    return shown.get(name, (name, 1.0, unit_of(name)))


def _swept_values(params, name: str, texts: str, option: str) -> tuple[list[float], list[Problem]]:
    """The SI values of a comma-separated list for the parameter ``name``, each checked as a field
    of the parameter set (its unit as ``--set`` reads it), and the problems with them."""
    values, problems = [], []
    for text in texts.split(","):
        try:
            values.append(getattr(type(params).from_dict({**params.to_dict(), name: text.strip()}), name))
        except ParameterError as error:
            problems += [Problem(f"{option} ({problem.path})", problem.value, problem.allowed)
                         for problem in error.problems]
    return values, problems


def _sweep_inputs(parameter, values, curve, models, delivery_pressure, cycles, config, sets):
    """(the parameters, the swept values, the curves' parameter and values, the delivery target),
    every problem with the options reported at once."""
    from ..analysis.free_piston_periodic import DeliveryTarget
    from ..components import free_piston as fp

    problems, params = [], fp.FreePistonParams()
    for model in models:
        try:
            _, params = _inputs(model, cycles, config, sets)
        except ParameterError as error:
            problems += [problem for problem in error.problems if problem not in problems]
    names = params.field_names()
    asked = [("--parameter", "--values", parameter, values)]
    if curve is not None:
        name, _, texts = curve.partition("=")
        asked.append(("--curve", "--curve", name.strip(), texts))
    found, target = {}, None
    for option, values_option, name, texts in asked:
        if name not in names:
            problems.append(unknown_choice(option, name, names))
            continue
        if name == "timing_dead_band_m":
            problems.append(Problem(option, name, "cannot be swept: the periodic running follows IDP exactly, "
                                    "without the settling runs' dead band"))
            continue
        found[option], more = _swept_values(params, name, texts, values_option)
        problems += more
    if delivery_pressure is not None:
        if parameter == "fuel_per_cycle_kg":
            problems.append(Problem("--delivery-pressure", delivery_pressure, "cannot be held while the fuel per "
                                    "cycle is swept: the fuel is what it trims"))
        else:
            try:
                target = DeliveryTarget("pressure", quantity_option(delivery_pressure, "Pa", "--delivery-pressure",
                                                                    "46psi"))
            except ParameterError as error:
                problems += error.problems
    if problems:
        raise ParameterError(problems)
    curve_name = asked[1][2] if len(asked) > 1 else None
    return params, found["--parameter"], curve_name, found.get("--curve", [None]), target


@free_piston_app.command("sweep")
def sweep_command(parameter: Annotated[str, typer.Option(help="The parameter swept (a field of the parameter "
                                                               "set, e.g. fuel_per_cycle_kg).")],
                  values: Annotated[str, typer.Option(help="Its values, comma-separated, each with its unit "
                                                           "(e.g. 0.03g,0.04g,0.05g).")],
                  curve: Annotated[Optional[str], typer.Option(help="A second parameter, one curve for each of "
                                                                     "its values: NAME=V1,V2,…")] = None,
                  combustion_model: Annotated[Optional[list[int]], typer.Option(
                      help="1 or 2 (ME-240 §3.1); repeat for a curve of each.")] = None,
                  delivery_pressure: Annotated[Optional[str], typer.Option(
                      help="Trim the fuel per cycle at each point until the receiver is at this pressure "
                           "(Table 2's 'constant delivery pressure', e.g. 46psi); default: constant fuel per "
                           "cycle.")] = None,
                  cycles: Annotated[int, typer.Option(help="Cycles from the air start before the first "
                                                           "shooting.")] = 100,
                  config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
                  overwrite: OverwriteOption = False, plot: PlotOption = True,
                  format: FormatOption = OutputFormat.table):
    """ME-240's performance studies (Figures 5-8, and 9-20 over a range): the periodic running at each
    value of a parameter, for each combustion model and each value of a second parameter, found
    by Newton shooting continued from value to value."""
    def act():
        from .. import plotting
        from ..analysis import free_piston_sweep as sweeps
        from ..components import free_piston as fp

        models = combustion_model or [2]
        params, swept, curve_name, curve_values, target = _sweep_inputs(
            parameter, values, curve, models, delivery_pressure, cycles, config, set_)
        axis_label, factor, unit = _parameter_display(parameter)
        curves = {}
        with progress_bar("sweep", format is not OutputFormat.json) as report:
            count = len(models) * len(curve_values)
            for m, model in enumerate(models):
                run = fp.simulate(params, fp.FreePistonModel(model), cycles)  # the sweeps' first guess
                if run.failure is not None:
                    _raise_failure(run)
                for c, value in enumerate(curve_values):
                    case = params if curve_name is None else params.replace(**{curve_name: value})
                    done = m * len(curve_values) + c
                    progress = None if report is None else (lambda share, done=done: report((done + share) / count))
                    curves[_curve_label(model, len(models), curve_name, value)] = sweeps.sweep(
                        run, parameter, swept, target, params=case, cycles=cycles, report=progress)
        header = ["curve", f"{parameter} [{unit}]", *(f"{label} [{to}]" for _, label, _, to, _ in SHOWN[:9]),
                  "fuel per cycle [g]", "largest multiplier", "note"]
        rows = [[label, point.value * factor,
                 *((None,) * 11 if point.figures is None else
                   (*(point.figures[key] * to_unit for key, _, to_unit, _, _ in SHOWN[:9]),
                    point.fuel_per_cycle_kg * 1e3, point.largest_multiplier)), point.note or ""]
                for label, points in curves.items() for point in points]
        shown_rows = [["—" if v is None else v for v in row] for row in rows]
        stem = f"free-piston-sweep-{parameter}"
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None:
                if plot:
                    shown = [(key, label, to_unit, to) for key, label, to_unit, to, _ in SHOWN[:8]]
                    files.append(plotting.free_piston_sweep(curves, (f"{axis_label} [{unit}]", factor,
                                                                     getattr(params, parameter)), shown,
                                                            folder / "sweep.png"))
                atomic_write(folder / "sweep.csv", csv_text(header, shown_rows).encode())
                files.append(folder / "sweep.csv")
        files = [out / stem / f.name for f in files]
        if format is OutputFormat.json:
            print_json({"parameter": parameter, "unit": unit, "rows": [dict(zip(header, row)) for row in rows],
                        "files": [str(f) for f in files]})
        elif format is OutputFormat.csv:
            print_csv(header, shown_rows)
        else:
            held = "constant fuel per cycle" if target is None else f"the receiver held at {delivery_pressure}"
            for label, points in curves.items():
                _print_sweep(label, points, parameter, factor, unit, held, target is not None)
            if files:
                console.print(f"wrote {', '.join(str(f) for f in files)}")
    run_guarded(act)


def _print_sweep(label, points, parameter, factor, unit, held, trimmed):
    """One curve's sweep as a table, a column for each value (four digits), its notes below it."""
    lines = [(f"{name} [{to}]", lambda point, key=key, to_unit=to_unit: point.figures[key] * to_unit)
             for key, name, to_unit, to, _ in SHOWN[:9]]
    if trimmed:
        lines.append(("fuel per cycle [g]", lambda point: point.fuel_per_cycle_kg * 1e3))
    lines.append(("largest Floquet multiplier", lambda point: point.largest_multiplier))
    rows = [[name, *("—" if point.figures is None else float(f"{get(point):.4g}") for point in points)]
            for name, get in lines]
    header = [f"{parameter} [{unit}]", *(f"{point.value * factor:.4g}" for point in points)]
    console.print(rich_table(f"{label + ': ' if label else ''}periodic running, {held}", header, rows))
    for point in points:
        if point.note:
            console.print(f"  at {point.value * factor:.4g} {unit}: {point.note}")


def _curve_label(model: int, models: int, name: str | None, value: float | None) -> str:
    parts = [f"model {'I' * model}"] if models > 1 or name is None else []
    if name is not None:
        _, factor, unit = _parameter_display(name)
        parts.append(f"{name} = {value * factor:.4g}" + ("" if unit in ("-", "1") else f" {unit}"))
    return ", ".join(parts)
