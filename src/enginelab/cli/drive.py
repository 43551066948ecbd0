"""``enginelab drive``: a vehicle through a drive cycle, the main job."""

from __future__ import annotations

import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape

from ..io import atomic_write
from ..params import load_mapping, parse_overrides
from ..scenarios.drive_cycles import DEFAULT_CYCLE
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


class Mode(str, Enum):
    forward = "forward"
    quasi_static = "quasi-static"


#: the key figures: table label, key of the run's ``kpis``, conversion from SI
DRIVE_KPIS = [("distance [km]", "distance_m", lambda v: v / 1e3), ("fuel [kg]", "fuel_kg", lambda v: v),
              ("fuel [L/100 km]", "fuel_l_100km", lambda v: v), ("fuel economy [mpg US]", "fuel_economy_mpg",
                                                                 lambda v: v),
              ("CO₂ [g/km]", "co2_g_km", lambda v: v),
              ("trace error, RMS [km/h]", "trace_rms_error_m_s", lambda v: v * 3.6),
              ("trace error, max [km/h]", "trace_max_error_m_s", lambda v: v * 3.6),
              ("gear shifts", "shifts_count", int),
              ("0-32 km/h [s]", "time_0_32_km_h_s", lambda v: v), ("0-100 km/h [s]", "time_0_100_km_h_s", lambda v: v),
              ("80-120 km/h [s]", "time_80_120_km_h_s", lambda v: v), ("top speed [km/h]", "top_speed_m_s",
                                                                       lambda v: v * 3.6)]


#: the energy audit's rows: table label, key of the run's ``audit``
AUDIT_ROWS = [("fuel energy", "fuel_energy_j"), ("engine losses", "engine_loss_j"), ("accessories", "accessory_j"),
              ("engine's kinetic energy, change", "engine_kinetic_j"),
              ("converter or clutch losses", "coupling_loss_j"), ("gearbox losses", "gearbox_loss_j"),
              ("drive shaft losses", "shaft_loss_j"), ("drive shaft's energy, change", "shaft_energy_j"),
              ("road load (rolling, air, grade)", "road_load_j"), ("brakes", "brakes_j"), ("tyre slip", "tyre_slip_j"),
              ("vehicle's kinetic energy, change", "vehicle_kinetic_j"),
              ("rotating parts' kinetic energy, change", "rotating_kinetic_j"),
              ("rotating parts' energy given up in shifts", "shift_kinetic_j"), ("not accounted for", "unaccounted_j")]
#: the rows left out where they are nil: of parts a vehicle may not have (an elastic drive shaft,
#: slipping tyres), and the quasi-static mode's instantaneous shifts
PART_AUDIT_ROWS = ("shaft_loss_j", "shaft_energy_j", "tyre_slip_j", "shift_kinetic_j")


def _cycle(name: str):
    from ..analysis.drives import WOT_NAME, wide_open_throttle
    from ..scenarios import drive_cycles

    return wide_open_throttle() if name == WOT_NAME else drive_cycles.load(name)


@app.command("drive")
def drive(vehicle: Annotated[str, typer.Option(help="A vehicle preset (`enginelab presets --kind vehicle` lists "
                                                      "them), or a YAML or TOML file of one (see the README).")]
          = "midsize-6at",
          cycle: Annotated[str, typer.Option(help="A bundled cycle (udds, ftp75, hwfet, nedc, wltc_class1 … "
                                                  "wltc_class3b), wot (a wide-open-throttle pull from rest, 60 s: "
                                                  "0-32, 0-100 and 80-120 km/h times) or a CSV file (time and speed "
                                                  "with their units in the header, e.g. time [s], speed [km/h]).")]
          = DEFAULT_CYCLE,
          mode: Annotated[Mode, typer.Option(help="forward: the driver follows the trace (dynamic, fixed steps); "
                                                  "quasi-static: the powertrain worked back from the trace.")]
          = Mode.forward,
          grade: Annotated[Optional[Path], typer.Option(help="A route's grade over distance, added to the cycle's: "
                                                         "a CSV file with distance and grade columns, their units in "
                                                         "the header (distance [m], grade [%]).")] = None,
          engine: Annotated[Optional[str], typer.Option(help="The engine model: map (the vehicle's mapped engine) or "
                                                            "mean-value (the engine preset its file names, as "
                                                            "luo-tracked-vehicle's turbo-diesel); default: the "
                                                            "vehicle's own.")] = None,
          step_s: Annotated[float, typer.Option("--step-s", help="Step of the forward mode in s.")] = 0.01,
          config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
          overwrite: OverwriteOption = False, format: FormatOption = OutputFormat.table,
          data: Annotated[DataFormat, typer.Option(help="File format of the time series.")] = DataFormat.csv,
          plot: PlotOption = True):
    """Drive a vehicle through a cycle: fuel, CO₂ and trace error; time series and plots."""
    from .. import presets
    from ..analysis import drives
    from ..assemblies.vehicle import engine_kind
    from ..scenarios import drive_cycles

    def act():
        chosen = presets.vehicle(vehicle, engine)
        overrides = {**(load_mapping(config) if config else {}), **parse_overrides(set_ or [])}
        params = chosen.system.params_from_dict(overrides, base=chosen.params)
        if grade is not None:
            distance_m, grade_frac = drive_cycles.grade_profile_from_csv(grade)
            params = {**params, "body": params["body"].replace(grade_distance_m=tuple(distance_m),
                                                               grade_profile_frac=tuple(grade_frac))}
        trace = _cycle(cycle)
        stem = f"{chosen.name}-{trace.name}-{mode.value}"
        bar = progress_bar(f"{trace.name}, {mode.value}", mode is Mode.forward)
        with results_folder(out, stem, overwrite) as folder, bar as progress:
            if mode is Mode.forward:
                run = drives.run_forward(chosen, trace, params, step_s=step_s, progress=progress, compile_params=True)
            else:
                run = drives.run_quasi_static(chosen, trace, params)
            provenance = {"vehicle": chosen.name, "cycle": trace.name, "cycle_source": trace.source,
                          "mode": mode.value, "engine": engine_kind(chosen.system), "overrides": overrides,
                          "grade_profile": None if grade is None else str(grade.resolve()),
                          "config": None if config is None else str(config.resolve()),
                          "step_s": step_s if mode is Mode.forward else None}
            _report(chosen, run, provenance, format, folder, stem, data, plot)
    run_guarded(act)


def _report(chosen, run, provenance: dict, fmt: OutputFormat, folder: Optional[Path], stem: str, data: DataFormat,
            plot: bool):
    from ..analysis.drives import time_in_gear_s

    rows = [[label, "—" if run.kpis[key] is None else convert(run.kpis[key])]
            for label, key, convert in DRIVE_KPIS if key in run.kpis]
    record = {**provenance, "kpis": run.kpis, "energy_audit_j": run.audit, "time_in_gear_s": time_in_gear_s(run),
              "absent": run.absent, "warnings": list(run.warnings), "metadata": chosen.metadata,
              "versions": versions()}
    if fmt is OutputFormat.json:
        print_json(record)
    elif fmt is OutputFormat.csv:
        sys.stdout.write(csv_text(["quantity", "value"], rows))
    else:
        note = " (illustrative parameters)" if chosen.metadata.get("illustrative") else ""
        title = f"{chosen.name} on {run.provenance['cycle']}, {run.provenance['mode']}{note}"
        console.print(rich_table(title, ["quantity", "value"], rows))
        fuel = run.audit["fuel_energy_j"]
        if fuel > 0.0:
            audit = [[label, round(run.audit[key] / 1e6, 3) + 0.0, round(100.0 * run.audit[key] / fuel, 2) + 0.0]
                     for label, key in AUDIT_ROWS if key not in PART_AUDIT_ROWS or run.audit[key] != 0.0]
            console.print(rich_table("where the fuel's energy went", ["term", "MJ", "% of fuel"], audit))
        for warning in run.warnings:
            console.print(f"[bold yellow]warning:[/] {escape(warning)}")
    if folder is None:
        return
    frame = run.to_pandas().reset_index()
    if data is DataFormat.parquet:
        buffer = frame.to_parquet()
        atomic_write(folder / f"{stem}.parquet", buffer)
    else:
        atomic_write(folder / f"{stem}.csv", frame.to_csv(index=False))
    atomic_write(folder / f"{stem}-kpis.json", json_text(record))
    save_result(run, folder / f"{stem}-result.npz", provenance)
    written = "the time series and the key figures"
    if plot:
        from ..plotting import drive_histograms, drive_trace, operating_points

        drive_trace(run, folder / f"{stem}-trace.png")
        drive_histograms(run, chosen.params["engine"], folder / f"{stem}-histograms.png")
        operating_points(run, chosen.system.components["engine"], chosen.params["engine"],
                         folder / f"{stem}-operating-points.png")
        written = "the time series, the key figures and the plots"
    if fmt is OutputFormat.table:
        console.print(f"wrote {written} to {folder.parent / stem}/")
