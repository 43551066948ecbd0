"""``enginelab map``: an engine map from a crank-angle cylinder preset, as tables, a BSFC contour plot
and the map-based engine of a vehicle."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
import yaml

from .. import units
from ..errors import ParameterError, Problem
from ..io import atomic_write
from .common import (
    FormatOption,
    OutOption,
    OutputFormat,
    OverwriteOption,
    PlotOption,
    app,
    console,
    print_csv,
    print_json,
    progress_bar,
    quantity_option,
    results_folder,
    rich_table,
    run_guarded,
)


def values(text: str, unit: str, option: str, example: str) -> np.ndarray:
    """``"1000rpm:6000rpm:11"`` (first, last, count, evenly spaced) or ``"0.4bar,0.7bar,1bar"``, in
    SI; every value with its unit."""
    parts = [part.strip() for part in text.split(":" if ":" in text else ",")]
    if ":" in text:
        if len(parts) != 3 or not parts[2].isdigit() or int(parts[2]) < 2:
            raise ParameterError(Problem(option, text, f"must be 'first:last:count' with a count of 2 or more, or "
                                         f"a list 'a,b,c' (e.g. '{example}')"))
        first, last = (quantity_option(part, unit, option, example) for part in parts[:2])
        return np.linspace(first, last, int(parts[2]))
    return np.asarray([quantity_option(part, unit, option, example) for part in parts])


@app.command("map")
def engine_map(preset_name: Annotated[str, typer.Option("--preset", help="A crank-angle cylinder; `enginelab "
                                                                        "presets --kind cylinder` lists them.")]
               = "si-2l",
               speeds: Annotated[str, typer.Option(help="Speeds: 'first:last:count' or a list.")]
               = "1000rpm:6000rpm:6",
               loads: Annotated[Optional[str], typer.Option(help="Loads: intake pressures of an SI engine (default "
                                                                 "'0.3bar:1bar:6'), fuel per cycle of a CI one "
                                                                 "(default '20mg:180mg:6').")] = None,
               ca50: Annotated[Optional[str], typer.Option(help="Set each point's ignition for this CA50 (e.g. "
                                                                "'8deg', near MBT); default: the preset's "
                                                                "ignition.")] = None,
               mbt: Annotated[bool, typer.Option("--mbt", help="Set each point's ignition for maximum brake "
                                                               "torque (MBT).")] = False,
               vehicle: Annotated[Optional[str], typer.Option(help="Also write a vehicle file: this vehicle preset "
                                                                   "with the map as its engine (`enginelab drive "
                                                                   "--vehicle FILE`).")] = None,
               out: OutOption = Path("out"), overwrite: OverwriteOption = False, plot: PlotOption = True,
               format: FormatOption = OutputFormat.table):
    """Map a cylinder preset's engine over speed and load: torque, BMEP, BSFC, air flow, volumetric
    efficiency and exhaust temperature, a BSFC contour plot, netCDF and CSV."""
    def act():
        from .. import plotting
        from ..analysis import cylinder_maps
        from ..presets import describe
        from ..presets.cylinders import cylinder_preset

        chosen = cylinder_preset(preset_name)
        field = cylinder_maps.load_field(chosen)
        speed_values = values(speeds, "rad/s", "--speeds", "1000rpm:6000rpm:6")
        example = "0.3bar:1bar:6" if chosen.model.premixed else "20mg:180mg:6"
        load_values = values(loads or example, units.unit_of(field), "--loads", example)
        target = None if ca50 is None else quantity_option(ca50, "rad", "--ca50", "8deg")
        if mbt and target is not None:
            raise ParameterError(Problem("--ca50", ca50, "must be left out with --mbt (MBT sets its own CA50)"))
        if vehicle is not None:
            describe(vehicle, "vehicle")  # an unknown vehicle is refused before the map is made
        with progress_bar(f"mapping {chosen.name}", format is not OutputFormat.json) as report:
            table = cylinder_maps.cylinder_map(chosen, speed_values, load_values, target, report=report,
                                               mbt=mbt)
            motoring = cylinder_maps.motoring_torque_nm(chosen, speed_values) if vehicle else None
        unsettled, missed = cylinder_maps.unsettled_points(table), cylinder_maps.missed_points(table)
        stem = f"{chosen.name}-map"
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None:
                files.append(atomic_write(folder / "map.nc", table.to_netcdf()))
                frame = table.to_dataframe().reset_index()
                files.append(atomic_write(folder / "map.csv", frame.to_csv(index=False)))
                if plot:
                    files.append(plotting.bsfc_map(table, folder / "bsfc.png"))
                if vehicle:
                    files.append(atomic_write(folder / f"{vehicle}-{chosen.name}-map.yaml",
                                              _vehicle_file(vehicle, chosen, table, motoring)))
            _report(table, unsettled, missed, format, [out / stem / f.name for f in files])
    run_guarded(act)


def _vehicle_file(vehicle: str, chosen, table, motoring_nm) -> str:
    """A vehicle file extending ``vehicle`` with the map as its map-based engine."""
    from ..analysis.cylinder_maps import mapped_engine_parameters

    highest = float(np.max(table["brake_torque_nm"]))
    lowest = float(np.min(motoring_nm))
    torques = np.linspace(lowest, highest * 1.05, 12)
    engine = mapped_engine_parameters(table, motoring_nm, torques)
    return yaml.safe_dump({
        "name": f"{vehicle}-{chosen.name}-map", "extends": vehicle,
        "description": f"{vehicle} with the engine map of the crank-angle cylinder preset {chosen.name}",
        "illustrative": True, "source": table.attrs["source"] + f", on the vehicle preset {vehicle}",
        "licence": "MIT (part of enginelab)", "parameters": {"engine": engine}}, sort_keys=False)


def _report(table, unsettled: list[str], missed: list[str], fmt_: OutputFormat, files: list[Path]):
    field = table.attrs["load"]
    if fmt_ is OutputFormat.json:
        def listed(name):
            array = np.asarray(table[name], float)
            return [[None if not math.isfinite(v) else float(v) for v in row] for row in array]
        print_json({"speed_rad_s": table.speed_rad_s.values.tolist(), field: table[field].values.tolist(),
                    **{name: listed(name) for name in table.data_vars}, "unsettled": unsettled, "ca50_missed": missed,
                    "attrs": dict(table.attrs), "files": [str(f) for f in files]})
        return
    load_scale, load_unit = (1e-5, "bar") if field == "intake_pressure_pa" else (1e6, "mg")
    header = ["speed [rpm]", *(f"{v * load_scale:.3g} {load_unit}" for v in table[field].values)]
    tables = [("brake_torque_nm", "brake torque", 1.0, "N·m"), ("bsfc_kg_j", "BSFC", 3.6e9, "g/kWh"),
              ("volumetric_eff", "volumetric efficiency", 100.0, "%")]
    if table.attrs["ignition"] != "preset":
        tables.append(("ignition_rad", f"ignition at {table.attrs['ignition']}", 180.0 / math.pi, "° from TDC"))
    for name, title, scale, unit in tables:
        rows = [[float(speed) * 30 / math.pi, *("—" if not math.isfinite(v) else v * scale for v in row)]
                for speed, row in zip(table.speed_rad_s.values, np.asarray(table[name], float))]
        if fmt_ is OutputFormat.csv:
            sys.stdout.write(f"# {title} [{unit}]\n")
            print_csv(header, rows)
        else:
            console.print(rich_table(f"{table.attrs['preset']}: {title} [{unit}]", header, rows))
    for point in unsettled:
        console.print(f"[yellow]warning:[/] its periodic cycle not found at {point}")
    for point in missed:
        console.print(f"[yellow]note:[/] CA50 target not reached at {point}: an earlier spark would burn later "
                      "(the ignition delay grows faster than the advance); the earliest burn is shown")
    if files and fmt_ is OutputFormat.table:
        console.print(f"wrote {', '.join(str(f) for f in files)}")
