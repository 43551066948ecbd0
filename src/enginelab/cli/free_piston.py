"""``enginelab free-piston``: the NRC ME-240 free-piston gasifier, run from its air start."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from ..errors import ParameterError, Problem, SimulationError
from ..io import atomic_write
from ..params import load_mapping, parse_overrides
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


def _inputs(combustion_model: int, cycles: int, config: Optional[Path], sets: Optional[list[str]]):
    """(the model, the parameters with the config file's and the ``--set`` values), every problem
    with them reported at once."""
    from .. import free_piston as fp

    problems = []
    if combustion_model not in (1, 2):
        problems.append(Problem("--combustion-model", combustion_model, "must be 1 (constant volume, then constant "
                                "pressure) or 2 (heat release from Δx₅ before IDP)"))
    if cycles < 10:
        problems.append(Problem("--cycles", cycles, f"must be at least 10 (steadiness is judged over the last "
                                f"{fp.SETTLING_WINDOW})"))
    try:
        params = fp.FreePistonParams.from_dict({**(load_mapping(config) if config else {}),
                                                **parse_overrides(sets or [])})
    except ParameterError as error:
        problems += error.problems
    if problems:
        raise ParameterError(problems)
    return fp.FreePistonModel(combustion_model), params


def _settled(combustion_model, cycles, config, sets):
    """The inputs checked, and a run from the air start that did not fail."""
    from .. import free_piston as fp

    model, params = _inputs(combustion_model, cycles, config, sets)
    run = fp.simulate(params, model, cycles)
    if run.failure is not None:
        _raise_failure(run)
    return run


def _raise_failure(run):
    cycle = int((run.figures["idp_m"] == run.figures["idp_m"]).sum()) + 1
    raise SimulationError("position_m", f"t = {run.end_time_s:.4g} s (cycle {cycle} from the start)",
                          f"= {run.end_position_m:.4g} m ({run.end_position_m / INCH_M:.3f} in): {run.failure}")


def _cycles_csv(run) -> str:
    names = list(run.figures)
    rows = [[k + 1, *(float(run.figures[n][k]) for n in names)] for k in range(len(run.figures["idp_m"]))]
    return csv_text(["cycle", *names], rows)


@free_piston_app.command("run")
def run_command(combustion_model: Annotated[int, typer.Option(help="1: constant volume to a preset peak, then "
                                                                   "constant pressure; 2: heat release from Δx₅ "
                                                                   "before IDP (ME-240 §3.1).")] = 2,
                cycles: Annotated[int, typer.Option(help="Cycles run from the air start (ME-240 §3.4 used "
                                                         "100).")] = 150,
                config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
                overwrite: OverwriteOption = False, plot: PlotOption = True,
                format: FormatOption = OutputFormat.table):
    """Run the gasifier from its air start until it settles: ME-240 Table 2's figures of the last
    cycle, and plots of the motion, each chamber's p–V loop and the settling."""
    def act():
        from .. import free_piston as fp
        from .. import plotting

        run = _settled(combustion_model, cycles, config, set_)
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
    last = run.last
    if fmt_ is OutputFormat.json:
        print_json({"combustion_model": run.model.combustion_model, "figures": last,
                    "settled_from_cycle": None if run.settled_from is None else run.settled_from + 1,
                    "cycles": len(run.figures["idp_m"]), "files": [str(f) for f in files]})
        return
    if fmt_ is OutputFormat.csv:
        print_csv(["figure", "value", "unit", "SI value", "SI unit"],
                  [[label, last[key] * factor, unit, last[key], si] for key, label, factor, unit, si in SHOWN])
        return
    header = ["figure", "value", "unit", "SI"]
    rows = [[label, last[key] * factor, unit, f"{last[key]:.6g} {si}"] for key, label, factor, unit, si in SHOWN]
    count = len(run.figures["idp_m"])
    console.print(rich_table(f"free-piston gasifier, combustion model {run.model.combustion_model}: cycle {count} "
                             "from the air start", header, rows))
    if run.settled_from is None:
        console.print("[yellow]warning:[/] running has not settled: the dead points, receiver pressure or "
                      "frequency still change (run more --cycles)")
    else:
        console.print(f"steady from cycle {run.settled_from + 1}")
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
        from .. import free_piston_sensitivity as sens
        from .. import plotting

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
                atomic_write(folder / "sensitivity.csv", _sensitivity_csv(sens, run.params, by_ad, by_steps).encode())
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
    header = ["parameter", "standard", "unit", *OUTPUT_LABELS, "Fig.", "held"]
    rows = _sensitivity_rows(sens, run.params, by_ad)
    if fmt_ is OutputFormat.json:
        print_json({"combustion_model": run.model.combustion_model, "method": by_ad.method,
                    "outputs": list(OUTPUT_LABELS), "standard": standard.figures,
                    "rows": [dict(zip(header, row)) for row in rows],
                    "largest_difference_to_perturbations": difference,
                    "floquet_multipliers_abs": sorted(np.abs(standard.multipliers).tolist(), reverse=True)[:4],
                    "files": [str(f) for f in files]})
        return
    if fmt_ is OutputFormat.csv:
        print_csv(header, rows)
        return
    console.print(rich_table(f"effects of small changes (% per 1 %), combustion model {run.model.combustion_model}:"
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
        from .. import free_piston as fp
        from .. import free_piston_periodic as periodic
        from .. import plotting
        from ..free_piston import CUBIC_FOOT_M3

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
                rows.append([label, "not steady" if run.settled_from is None else run.settled_from + 1,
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
