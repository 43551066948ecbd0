"""``enginelab engine``: a mean-value engine preset through a scenario."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.markup import escape

from .. import units
from ..errors import ParameterError, unknown_choice
from ..io import atomic_write
from ..params import load_mapping, parse_overrides
from .common import (
    ConfigOption,
    DataFormat,
    FormatOption,
    OutOption,
    OutputFormat,
    OverwriteOption,
    PlotOption,
    SetOption,
    app,
    console,
    csv_text,
    json_text,
    print_json,
    progress_bar,
    results_folder,
    rich_table,
    run_guarded,
    save_result,
    versions,
)


def _same(value):
    return value


#: the key figures of a run: table label, key of ``EngineRun.kpis``, conversion from SI
ENGINE_KPIS = [("speed [rpm]", "speed_rad_s", units.rad_s_to_rpm), ("torque [N·m]", "torque_nm", _same),
               ("power [kW]", "power_w", units.w_to_kw), ("λ [-]", "lambda_ratio", _same),
               ("air flow [g/s]", "air_flow_kg_s", units.kg_s_to_g_s),
               ("fuel flow [g/s]", "fuel_flow_kg_s", units.kg_s_to_g_s),
               ("BSFC [g/kWh]", "bsfc_kg_j", units.kg_j_to_g_kwh),
               ("manifold pressure [bar]", "manifold_pressure_pa", units.pa_to_bar)]


@app.command("engine")
def engine(preset_name: Annotated[str, typer.Option("--preset", help="An engine; `enginelab presets` lists them.")]
           = "si-2l",
           scenario: Annotated[str, typer.Option(help="steady, tip-in, load-step, idle (presets with idle control), "
                                                      "or a TOML/YAML file (docs/scenarios.md); `enginelab presets "
                                                      "--preset NAME` lists a preset's inputs and scenarios.")]
           = "steady",
           duration_s: Annotated[Optional[float], typer.Option(
               "--duration-s", help="Length of a built-in scenario in s (default 6); a scenario file sets its own.")]
           = None,
           method: Annotated[str, typer.Option(help="Integrator: fixed steps rk4, heun or euler; adaptive (diffrax) "
                                                    "tsit5, dopri5, dopri8, bosh3, kvaerno3 or kvaerno5.")] = "rk4",
           config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
           overwrite: OverwriteOption = False, format: FormatOption = OutputFormat.table,
           data: Annotated[DataFormat, typer.Option(help="File format of the time series in the run's folder.")]
           = DataFormat.csv, plot: PlotOption = True):
    """Run a mean-value engine through a scenario: key figures at the end, time series and plots."""
    from .. import presets, scenarios
    from ..analysis.engine_runs import run_engine
    from ..core.integrators import ADAPTIVE, METHODS

    def act():
        chosen = presets.load(preset_name)
        overrides = {**(load_mapping(config) if config else {}), **parse_overrides(set_ or [])}
        params = chosen.system.params_from_dict(overrides, base=chosen.params)
        plan = scenarios.resolve(scenario, chosen, duration_s)
        if method not in (*METHODS, *ADAPTIVE):  # before the run folder is made
            raise ParameterError(unknown_choice("method", method, [*METHODS, *ADAPTIVE]))
        stem = f"{chosen.name}-{plan.name}"
        with results_folder(out, stem, overwrite) as folder, _progress_bar(plan) as progress:
            # parameters as arguments: the persistent cache's one compilation serves every --set
            # a built-in scenario starts from the steady state at its first inputs (steady: stays there)
            run = run_engine(chosen, plan, params, method, settle=scenario in scenarios.BUILT_IN, progress=progress)
            provenance = {"preset": chosen.name, "config": None if config is None else str(config.resolve()),
                          "overrides": overrides, "scenario": plan.name,
                          "scenario_file": None if scenario in scenarios.BUILT_IN else str(Path(scenario).resolve()),
                          "method": method, "step_s": plan.step_s, "duration_s": float(run.time_s[-1])}
            _report(chosen, plan, run, provenance, format, folder, stem, data, plot)
    run_guarded(act)


#: runs of at least this many steps show a progress bar (at 1 ms, 50 s simulated: several seconds of
#: running); shorter ones run without, and keep their compilation in the persistent cache
PROGRESS_MIN_STEPS = 50_000


@contextlib.contextmanager
def _progress_bar(plan):
    """The progress bar of a long run (see :data:`PROGRESS_MIN_STEPS`): reports come as (plan, share)."""
    long_run = plan.duration_s / plan.step_s >= PROGRESS_MIN_STEPS
    with progress_bar(f"{plan.name}, {plan.duration_s:g} s", long_run) as report:
        yield None if report is None else (
            lambda run_plan, share: report(share, f"{run_plan.name}, {run_plan.duration_s:g} s"))


def _report(chosen, plan, run, provenance: dict, fmt: OutputFormat, folder: Optional[Path], stem: str,
            data: DataFormat, plot: bool):
    from ..analysis.engine_runs import stall_time_s

    kpis, stalled_at_s = run.kpis, stall_time_s(run)
    rows = [[label, convert(kpis[key]) if key in kpis else "—"] for label, key, convert in ENGINE_KPIS]
    if stalled_at_s is not None:
        rows.insert(0, ["stalled at t [s]", round(stalled_at_s, 4)])
    settling = None
    if run.settling is not None:
        done = run.settling
        rows.insert(0, ["settled first", f"{'yes' if done.settled else 'no'}, after {done.after_s:g} s"])
        settling = {"settled": done.settled, "after_s": done.after_s,  # an unmeasured drift is null
                    "drift_per_s": {k: v if np.isfinite(v) else None for k, v in done.change.items()}}
    record = {**provenance, "stalled_at_s": stalled_at_s, "settling": settling, "kpis": kpis,
              "absent": run.absent, "warnings": list(run.warnings), "metadata": chosen.metadata,
              "simulation": run.metadata, "versions": versions()}
    if fmt is OutputFormat.json:
        print_json(record)
    elif fmt is OutputFormat.csv:  # an absent figure is an empty field, as data tools expect
        sys.stdout.write(csv_text(["quantity", "value"], [[q, "" if v == "—" else v] for q, v in rows]))
    else:
        note = " (illustrative parameters)" if chosen.metadata.get("illustrative") else ""
        window = f"last {min(0.5, provenance['duration_s']):g} s"
        console.print(rich_table(f"{chosen.name}, {plan.name}{note}: {window}", ["quantity", "value"], rows))
        for reason in dict.fromkeys(run.absent.values()):  # each reason once, with the figures it removes
            labels = [label for label, key, _ in ENGINE_KPIS if run.absent.get(key) == reason]
            console.print(f"— {escape(', '.join(labels))}: {escape(reason)}")
        if run.settling is not None and not run.settling.settled:
            from ..analysis.engine_runs import SETTLED_DRIFT_PER_S

            drift = run.settling.change
            worst = max(drift, key=drift.get)
            console.print(f"— the engine did not settle at the first inputs within {run.settling.after_s:g} s: its "
                          f"{worst.replace('_', ' ')} still changed {drift[worst]:.2%} per second (settled is under "
                          f"{SETTLED_DRIFT_PER_S:.2%}); the run starts from where it got to (from the preset's initial "
                          "state if the engine stalled or diverged there)")
    if folder is None:
        return
    if data is DataFormat.parquet:
        run.to_parquet(folder / f"{stem}.parquet")
    else:
        run.to_csv(folder / f"{stem}.csv")
    atomic_write(folder / f"{stem}-kpis.json", json_text(record))
    save_result(run, folder / f"{stem}-result.npz", provenance)
    if plot:
        _engine_plot(chosen, plan, run, stalled_at_s, folder / f"{stem}.png")
    if fmt is OutputFormat.table:
        console.print(f"wrote the time series{', the key figures and a plot' if plot else ' and the key figures'} to "
                      f"{folder.parent / stem}/")


def _engine_plot(chosen, plan, result, stalled_at_s: float | None, path: Path):
    """Manifold pressure, speed, torque (with the load) and air flow over time; a stall marked, and
    the stopped engine's torque and flows not drawn."""
    from ..plotting import time_series

    s = chosen.signals
    panels = [("manifold p [bar]", s["manifold_pressure"], units.pa_to_bar(1.0)),
              ("speed [rpm]", s["speed"], units.rad_s_to_rpm(1.0)),
              ("torque [N·m]", (s["torque"], *[n for n in result.signals if n.endswith("load_torque_nm")]), 1.0),
              ("air flow [g/s]", s["air_flow"], units.kg_s_to_g_s(1.0))]
    title = f"{chosen.name}: {plan.name}" + (f", stalled at t = {stalled_at_s:.3f} s"
                                              if stalled_at_s is not None else "")
    shown = result
    if stalled_at_s is not None:  # a stopped engine's torque and flows are not drawn
        after = np.asarray(result.time_s) > stalled_at_s
        shown = result.replace(signals={**result.signals, **{s[k]: np.where(after, np.nan, result[s[k]])
                                                              for k in ("torque", "air_flow")}})
    time_series(shown, panels, path, title, marks={"stall": stalled_at_s})
