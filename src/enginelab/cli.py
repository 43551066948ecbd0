"""The ``enginelab`` command line.

Exit codes: 0 success, 2 bad input (the message names the field, value and allowed range),
1 a computation that failed. The help, the version and the preset list do not import JAX (they
answer in a fraction of a second); the commands that compute import it when they run.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from . import __version__, units
from .cycle_params import SPECS
from .errors import DataError, EngineLabError, ParameterError, Problem, SimulationError, unknown_choice, unknown_key
from .io import atomic_write
from .params import bounds_text, load_mapping, parse_overrides

app = typer.Typer(help="enginelab: engines, powertrains and vehicles from physics.", no_args_is_help=True,
                  add_completion=False, pretty_exceptions_enable=False)
cycle_app = typer.Typer(help="Ideal thermodynamic cycles (Kiencke & Nielsen ch. 2).", no_args_is_help=True)
app.add_typer(cycle_app, name="cycle")

console = Console()
error_console = Console(stderr=True, soft_wrap=True)


class OutputFormat(str, Enum):
    table = "table"
    json = "json"
    csv = "csv"


class DataFormat(str, Enum):
    csv = "csv"
    parquet = "parquet"


class Properties(str, Enum):
    constant = "constant"
    temperature_dependent = "temperature-dependent"


def _print_version(value: bool):
    if value:
        console.print(f"enginelab {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: Annotated[bool, typer.Option("--version", callback=_print_version, is_eager=True,
                                               help="Print the version and exit.")] = False):
    """enginelab: engines, powertrains and vehicles from physics."""


def run_guarded(action):
    """Run ``action``; map enginelab errors to exit codes 2 (bad input) and 1 (failed computation)."""
    try:
        return action()
    except (ParameterError, DataError) as exc:
        error_console.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False)
        raise typer.Exit(2) from None
    except (SimulationError, EngineLabError) as exc:
        error_console.print(f"[bold red]computation failed:[/] {escape(str(exc))}", highlight=False)
        raise typer.Exit(1) from None


# ---- tables ------------------------------------------------------------------------------------
def _state_rows(result) -> tuple[list[str], list[list]]:
    c = result.cycle
    header = ["state", "p [bar]", "V [cm³]", "T [K]", "s − s₀ [J/(kg·K)]"]
    rows = [[name, p / 1e5, v * 1e6, t, s] for name, p, v, t, s in
            zip(c.state_names, c.pressure_pa, c.volume_m3, c.temperature_k, c.entropy_j_kgk)]
    return header, rows


def _process_rows(result) -> tuple[list[str], list[list]]:
    c = result.cycle
    header = ["process", "kind", "W [J]", "Q [J]", "ΔU [J]", "ΔH [J]", "ΔS [J/K]"]
    rows = [[name, kind + (" (regenerator)" if regen else ""), w, q, du, dh, ds] for name, kind, regen, w, q, du, dh, ds
            in zip(c.process_names, c.process_kinds, c.regenerated, c.work_j, c.heat_j,
                   c.internal_energy_change_j, c.enthalpy_change_j, c.entropy_change_j_k)]
    return header, rows


def _summary_rows(result) -> tuple[list[str], list[list]]:
    s = result.summary()
    rows = [["η_th from the processes", s["thermal_eff"]],
            [f"η_th closed form (eq. {result.kind.equation}, κ = {result.params.heat_capacity_ratio:g})",
             s["closed_form_eff"]],
            ["net work W [J]", s["net_work_j"]], ["heat input Q_in [J]", s["heat_input_j"]],
            ["mean effective pressure [bar]", s["mean_effective_pressure_pa"] / 1e5],
            ["gas mass [g]", s["mass_kg"] * 1e3]]
    return ["quantity", "value"], rows


def _fmt(value, scale: float = 0.0) -> str:
    """Six significant digits; round-off below 1e-10 of the column's largest value prints as 0."""
    if isinstance(value, (float, np.floating)):
        return "0" if abs(value) <= 1e-10 * scale else f"{value:.6g}"
    return str(value)


def _rich_table(title: str, header: list[str], rows: list[list]) -> Table:
    table = Table(title=escape(title), title_justify="left")
    for i, column in enumerate(header):
        numeric = bool(rows) and isinstance(rows[0][i], (int, float, np.number))
        table.add_column(escape(column), justify="right" if numeric else "left")
    scales = [max((abs(r[i]) for r in rows if isinstance(r[i], (float, np.floating))), default=0.0)
              for i in range(len(header))]
    for row in rows:
        table.add_row(*(escape(_fmt(v, scale)) for v, scale in zip(row, scales)))
    return table


def _csv_text(header: list[str], rows: list[list]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([[_fmt(v) for v in row] for row in rows])
    return buffer.getvalue()


def _versions() -> dict[str, str]:
    import jax

    return {"enginelab": __version__, "jax": jax.__version__}


def _json_record(result) -> dict:
    c = result.cycle
    return {"cycle": result.kind.name, "properties": result.properties,
            "versions": _versions(),
            "params": {k: float(v) for k, v in result.params.to_dict().items()},
            "states": {name: {"pressure_pa": float(p), "volume_m3": float(v), "temperature_k": float(t),
                              "entropy_j_kgk": float(s)}
                       for name, p, v, t, s in zip(c.state_names, c.pressure_pa, c.volume_m3,
                                                   c.temperature_k, c.entropy_j_kgk)},
            "processes": {name: {"kind": kind, "regenerated": bool(regen), "work_j": float(w), "heat_j": float(q),
                                 "internal_energy_change_j": float(du), "enthalpy_change_j": float(dh),
                                 "entropy_change_j_k": float(ds)}
                          for name, kind, regen, w, q, du, dh, ds in
                          zip(c.process_names, c.process_kinds, c.regenerated, c.work_j, c.heat_j,
                              c.internal_energy_change_j, c.enthalpy_change_j, c.entropy_change_j_k)},
            "summary": result.summary()}


def _report(results, fmt: OutputFormat, out: Optional[Path], stem: str, plot: bool = True):
    from .plotting import cycle_diagrams

    if fmt is OutputFormat.json:
        records = [_json_record(r) for r in results]
        sys.stdout.write(json.dumps(records[0] if len(records) == 1 else records, indent=2) + "\n")
    for result in results:
        tables = {"states": _state_rows(result), "processes": _process_rows(result),
                  "summary": _summary_rows(result)}
        if fmt is OutputFormat.table:
            title = f"{result.kind.title} cycle — {result.properties} properties"
            for name, (header, rows) in tables.items():
                console.print(_rich_table(f"{title}: {name}", header, rows))
        elif fmt is OutputFormat.csv:
            sys.stdout.write("\n".join(_csv_text(*t) for t in tables.values()))
        if out is not None:
            for name, table in tables.items():
                atomic_write(out / f"{result.kind.name}-{name}.csv", _csv_text(*table))
            atomic_write(out / f"{result.kind.name}.json", json.dumps(_json_record(result), indent=2))
    if out is not None:
        written = cycle_diagrams(results, out, stem) if plot else []
        if fmt is OutputFormat.table:
            console.print(f"wrote {len(written)} plots and the data to {out}/" if plot else f"wrote the data to {out}/")


# ---- the cycle verb ------------------------------------------------------------------------------
def _cycle_values(config: Optional[Path], sets: Optional[list[str]], shortcuts: dict[str, Optional[float]]) -> dict:
    """Parameters from the file, then the shortcut options, then the --set overrides."""
    values = dict(load_mapping(config)) if config else {}
    values.update({k: v for k, v in shortcuts.items() if v is not None})
    values.update(parse_overrides(sets or []))
    return values


ConfigOption = Annotated[Optional[Path], typer.Option("--config", help="TOML or YAML file of parameters.")]
SetOption = Annotated[Optional[list[str]], typer.Option("--set", help="Override a parameter: key=value, e.g. "
                                                             "initial_pressure_pa='0.9 bar'. Repeatable.")]
PropertiesOption = Annotated[Properties, typer.Option(help="Gas model: the air standard with constant κ, or "
                                                           "air with cp(T) from NASA polynomials.")]
OutOption = Annotated[Optional[Path], typer.Option("--out", help="Folder for plots and data files.")]
FormatOption = Annotated[OutputFormat, typer.Option("--format", help="Output on the terminal.")]
PlotOption = Annotated[bool, typer.Option("--plot/--no-plot", help="Write the plots (PNG) into --out.")]
NumberOption = lambda text: Annotated[Optional[float], typer.Option(help=text)]  # noqa: E731


def _make_cycle_command(name: str):
    spec = SPECS[name]

    def command(compression_ratio: NumberOption("ε (Otto, Diesel, Seiliger, Stirling, steam).") = None,
                cutoff_ratio: NumberOption("ρ, the injection / cut-off ratio (Diesel, Seiliger, steam).") = None,
                pressure_ratio: NumberOption("χ or π, the pressure ratio (Otto, Seiliger, Brayton, steam).") = None,
                t_hot_k: NumberOption("Hot temperature in K (Carnot, Brayton, Stirling).") = None,
                isothermal_ratio: NumberOption("V2/V1 of the isothermal expansion (Carnot).") = None,
                config: ConfigOption = None, set_: SetOption = None,
                properties: PropertiesOption = Properties.constant,
                out: OutOption = Path("out"), format: FormatOption = OutputFormat.table, plot: PlotOption = True):
        from .cycles import evaluate

        shortcuts = dict(compression_ratio=compression_ratio, cutoff_ratio=cutoff_ratio,
                         pressure_ratio=pressure_ratio, t_hot_k=t_hot_k, isothermal_ratio=isothermal_ratio)

        def act():
            params = spec.params.from_dict(_cycle_values(config, set_, shortcuts))
            _report([evaluate(name, params, properties.value)], format, out, name, plot)
        run_guarded(act)

    command.__doc__ = (f"{spec.title} cycle: states, process energies, efficiency (eq. {spec.equation}), plots. "
                       "s₀ is the entropy at the start of compression.")
    return command


def _parameter_epilog(params: type) -> str:
    """The parameters a --set or --config may give, with default, allowed range and meaning."""
    lines = [f"{f.name} = {f.default:g}  ({f.metadata['doc']}; {bounds_text(f.metadata)})"
             for f in dataclasses.fields(params)]
    return "Parameters for --set KEY=VALUE and --config:\n\n" + "\n\n".join(lines)



def _register_cycle_commands():
    for name, spec in SPECS.items():
        cycle_app.command(name, epilog=_parameter_epilog(spec.params))(_make_cycle_command(name))


_register_cycle_commands()


@cycle_app.command("compare")
def cycle_compare(kinds: Annotated[Optional[list[str]], typer.Argument(help="Cycles to overlay.")] = None,
                  compression_ratio: NumberOption("ε for every cycle that has one.") = None,
                  cutoff_ratio: NumberOption("ρ for every cycle that has one.") = None,
                  pressure_ratio: NumberOption("χ or π for every cycle that has one.") = None,
                  t_hot_k: NumberOption("Hot temperature in K for every cycle that has one.") = None,
                  set_: SetOption = None, properties: PropertiesOption = Properties.constant,
                  out: OutOption = Path("out"), format: FormatOption = OutputFormat.table, plot: PlotOption = True):
    """Overlay several cycles (default: Otto, Diesel, Seiliger) and plot η over ε (Figure 2.13).

    Each option and --set applies to every cycle that has that parameter."""
    from .cycles import efficiency_curves, evaluate, kind
    from .plotting import efficiency_vs_compression

    def act():
        specs = [kind(name) for name in kinds or ["otto", "diesel", "seiliger"]]
        known = sorted({f for spec in specs for f in spec.params.field_names()})
        values = {k: v for k, v in dict(compression_ratio=compression_ratio, cutoff_ratio=cutoff_ratio,
                                        pressure_ratio=pressure_ratio, t_hot_k=t_hot_k).items() if v is not None}
        values.update(parse_overrides(set_ or []))
        unknown = [unknown_key(k, v, known) for k, v in values.items() if k not in known]
        if unknown:
            raise ParameterError(unknown)
        results = [evaluate(spec.name, spec.params.from_dict(
            {k: v for k, v in values.items() if k in spec.params.field_names()}), properties.value)
            for spec in specs]
        _report(results, format, out, "compare", plot)
        if out is not None and plot:
            eps = np.linspace(2.0, 24.0, 200)
            efficiency_vs_compression(efficiency_curves(eps, results[0].params.heat_capacity_ratio), eps,
                                      out / "efficiency-vs-compression.png")
        if format is OutputFormat.table:
            console.print(_rich_table("comparison", ["cycle", "η_th (processes)", "η_th (closed form)", "mep [bar]"],
                                      [[r.kind.title, r.thermal_eff, r.closed_form_eff,
                                        r.summary()["mean_effective_pressure_pa"] / 1e5] for r in results]))
    run_guarded(act)


# ---- the engine verb ------------------------------------------------------------------------------
def _same(value):
    return value


ENGINE_KPIS = [("speed [rpm]", "speed_rad_s", units.rad_s_to_rpm), ("torque [N·m]", "torque_nm", _same),
               ("power [kW]", "power_w", units.w_to_kw), ("λ [-]", "lambda_ratio", _same),
               ("air flow [g/s]", "air_flow_kg_s", units.kg_s_to_g_s),
               ("fuel flow [g/s]", "fuel_flow_kg_s", units.kg_s_to_g_s),
               ("BSFC [g/kWh]", "bsfc_kg_j", units.kg_j_to_g_kwh),
               ("manifold pressure [bar]", "manifold_pressure_pa", units.pa_to_bar)]


@app.command("engine")
def engine(preset_name: Annotated[str, typer.Option("--preset", help="An engine; `enginelab presets` lists them.")]
           = "si-2l",
           scenario: Annotated[str, typer.Option(help="steady, tip-in, load-step, idle, or a TOML/YAML file.")]
           = "steady",
           duration_s: Annotated[Optional[float], typer.Option(
               "--duration-s", help="Length of a built-in scenario [default: 6 s]; a scenario file sets its own.")]
           = None,
           method: Annotated[str, typer.Option(help="Integrator: fixed steps rk4, heun or euler; adaptive (diffrax) "
                                                    "tsit5, dopri5, dopri8, bosh3, kvaerno3 or kvaerno5.")] = "rk4",
           config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
           format: FormatOption = OutputFormat.table,
           data: Annotated[DataFormat, typer.Option(help="File format of the time series in --out.")]
           = DataFormat.csv, plot: PlotOption = True):
    """Run a mean-value engine through a scenario: key figures at the end, time series and plots."""
    from . import presets, scenarios
    from .engine_runs import run_engine

    def act():
        chosen = presets.preset(preset_name)
        params = chosen.system.params_from_dict({**(load_mapping(config) if config else {}),
                                                 **parse_overrides(set_ or [])}, base=chosen.params)
        if scenario == "idle" and chosen.idle_point is None:
            raise ParameterError(Problem("--scenario", scenario, f"preset {chosen.name!r} has no idle-speed control"))
        if scenario in scenarios.BUILT_IN:
            point = chosen.idle_point if scenario == "idle" else chosen.operating_point
            plan = scenarios.built_in(scenario, point, 6.0 if duration_s is None else duration_s)
        elif duration_s is not None:
            raise ParameterError(Problem("--duration-s", duration_s, "applies to a built-in scenario; a scenario "
                                         "file sets its own (duration_s in the file)"))
        elif Path(scenario).suffix in (".toml", ".yaml", ".yml"):
            plan = scenarios.from_mapping(load_mapping(Path(scenario), "--scenario"), chosen.operating_point,
                                          Path(scenario).stem)
        else:
            raise ParameterError(unknown_choice("scenario", scenario, [*scenarios.BUILT_IN, "FILE.toml", "FILE.yaml"]))
        # parameters as arguments: the persistent cache's one compilation serves every --set
        run = run_engine(chosen, plan, params, method, settle=plan.name == "steady")
        _engine_report(chosen, plan, run, format, out, data, plot)
    run_guarded(act)


def _engine_report(chosen, plan, run, fmt: OutputFormat, out: Optional[Path], data: DataFormat, plot: bool):
    result, kpis = run.result, run.kpis
    rows = [[label, convert(kpis[key]) if key in kpis else "—"] for label, key, convert in ENGINE_KPIS]
    if run.stalled_at_s is not None:
        rows.insert(0, ["stalled at t [s]", round(run.stalled_at_s, 4)])
    duration_s = float(result.time_s[-1])
    settling = None
    if run.settled is not None:
        rows.insert(0, ["settled", f"yes, within {duration_s:g} s" if run.settled else "no"])
        settling = {"settled": run.settled, "duration_s": duration_s,  # an unmeasured drift (a run too short) is null
                    "drift_per_s": {k: v if np.isfinite(v) else None for k, v in run.drift_per_s.items()}}
    record = {"preset": chosen.name, "scenario": plan.name, "stalled_at_s": run.stalled_at_s, "settling": settling,
              "kpis": kpis, "absent": run.absent, "metadata": chosen.metadata, "simulation": result.metadata,
              "versions": _versions()}
    if fmt is OutputFormat.json:
        sys.stdout.write(json.dumps(record, indent=2, default=str, allow_nan=False) + "\n")
    elif fmt is OutputFormat.csv:
        sys.stdout.write(_csv_text(["quantity", "value"], rows))
    else:
        note = " (illustrative parameters)" if chosen.metadata.get("illustrative") else ""
        console.print(_rich_table(f"{chosen.name}, {plan.name}{note}: last 0.5 s",
                                  ["quantity", "value"], rows))
        for reason in dict.fromkeys(run.absent.values()):  # each reason once, with the figures it removes
            labels = [label for label, key, _ in ENGINE_KPIS if run.absent.get(key) == reason]
            console.print(f"— {escape(', '.join(labels))}: {escape(reason)}")
        if run.settled is False:
            from .engine_runs import SETTLED_DRIFT_PER_S

            worst = max(run.drift_per_s, key=run.drift_per_s.get)
            console.print(f"— not settled within {duration_s:g} s: the {worst.replace('_', ' ')} still changes "
                          f"{run.drift_per_s[worst]:.2%} per second (settled is under "
                          f"{SETTLED_DRIFT_PER_S:.2%}); the figures are those of the last 0.5 s")
    if out is not None:
        stem = f"{chosen.name}-{plan.name}"
        if data is DataFormat.parquet:
            result.to_parquet(out / f"{stem}.parquet")
        else:
            result.to_csv(out / f"{stem}.csv")
        atomic_write(out / f"{stem}-kpis.json", json.dumps(record, indent=2, default=str, allow_nan=False))
        if plot:
            _engine_plot(chosen, plan, run, out / f"{stem}.png")
        if fmt is OutputFormat.table:
            console.print(f"wrote the time series, key figures{' and a plot' if plot else ''} to {out}/")


def _engine_plot(chosen, plan, run, path: Path):
    """Manifold pressure, speed, torque (with the load) and air flow over time; a stall marked, and
    the stopped engine's torque and flows not drawn."""
    from .plotting import time_series
    from .results import Result

    result = run.result
    s = chosen.signals
    panels = [("manifold p [bar]", s["manifold_pressure"], units.pa_to_bar(1.0)),
              ("speed [rpm]", s["speed"], units.rad_s_to_rpm(1.0)),
              ("torque [N·m]", (s["torque"], *[n for n in result.signals if n.endswith("load_torque_nm")]), 1.0),
              ("air flow [g/s]", s["air_flow"], units.kg_s_to_g_s(1.0))]
    title = f"{chosen.name}: {plan.name}" + (f", stalled at t = {run.stalled_at_s:.3f} s"
                                              if run.stalled_at_s is not None else "")
    shown = result
    if run.stalled_at_s is not None:  # a stopped engine's torque and flows are not drawn
        after = np.asarray(result.time_s) > run.stalled_at_s
        shown = Result(result.time_s, {**result.signals, **{s[k]: np.where(after, np.nan, result[s[k]])
                                                             for k in ("torque", "air_flow")}}, result.metadata)
    time_series(shown, panels, path, title, marks={"stall": run.stalled_at_s})


@app.command("presets")
def list_presets(format: FormatOption = OutputFormat.table):
    """The bundled engine presets with their source, licence and whether the numbers are illustrative."""
    from . import presets

    def act():
        rows = []
        for name in presets.names():
            metadata = presets.describe(name)
            rows.append([name, "yes" if metadata.get("illustrative") else "no", metadata.get("source", ""),
                         metadata.get("licence", "")])
        header = ["preset", "illustrative", "source", "licence"]
        if format is OutputFormat.json:
            sys.stdout.write(json.dumps([dict(zip(header, row)) for row in rows], indent=2) + "\n")
        elif format is OutputFormat.csv:
            sys.stdout.write(_csv_text(header, rows))
        else:
            console.print(_rich_table("engine presets", header, rows))
    run_guarded(act)
