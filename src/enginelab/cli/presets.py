"""``enginelab presets``: the bundled engines, and the parameters of one."""

from __future__ import annotations

import sys
from typing import Annotated, Optional

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..errors import ParameterError, Problem
from ..params import bounds_text
from ..units import unit_of
from .common import FormatOption, OutputFormat, app, console, csv_text, print_json, rich_table, run_guarded


@app.command("presets")
def list_presets(preset_name: Annotated[Optional[str], typer.Option(
                     "--preset", help="List this preset's parameters (units, defaults, bounds, origin), its inputs "
                                      "and the scenarios it supports.")] = None,
                 vehicles: Annotated[bool, typer.Option("--vehicles", help="List the vehicle presets instead.")]
                 = False,
                 cylinders: Annotated[bool, typer.Option("--cylinders", help="List the crank-angle cylinder presets "
                                                                           "(enginelab cylinder) instead.")] = False,
                 format: FormatOption = OutputFormat.table):
    """The bundled engine (or vehicle) presets with their source, licence and whether the numbers are illustrative."""
    from .. import presets

    def act():
        if preset_name is not None:
            return _describe(preset_name, format)
        rows = []
        if vehicles and cylinders:
            raise ParameterError(Problem("--cylinders", True, "lists other presets than --vehicles: give one"))
        kind = "vehicle" if vehicles else "cylinder" if cylinders else "engine"
        for name in presets.names(kind):
            metadata = presets.describe(name, kind)
            rows.append([name, *(_cylinder_cells(name) if cylinders else ()),
                         "yes" if metadata.get("illustrative") else "no", metadata.get("source", ""),
                         metadata.get("licence", "")])
        header = ["preset", *(CYLINDER_COLUMNS if cylinders else ()), "illustrative", "source", "licence"]
        if format is OutputFormat.json:  # whether illustrative as a JSON boolean
            print_json([{**dict(zip(header, row)), "illustrative": row[header.index("illustrative")] == "yes"}
                        for row in rows])
        elif format is OutputFormat.csv:
            sys.stdout.write(csv_text(header, rows))
        else:
            shown = len(header) - 2 if cylinders else len(header)  # a cylinder's source and licence below it
            table = Table(title=f"{kind} presets", title_justify="left")
            table.add_column("preset", no_wrap=True)  # the name to type is never cut
            for column in (("preset", *_CYLINDER_HEADINGS, "illustrative") if cylinders else header)[1:shown]:
                table.add_column(column)
            for row in rows:
                table.add_row(*(escape(f"{cell:g}" if isinstance(cell, float) else str(cell)) for cell in row[:shown]))
            console.print(table)
            for row in rows if cylinders else ():
                console.print(f"[bold]{row[0]}[/]: {escape(row[-2])} Licence: {escape(row[-1])}\n")
    run_guarded(act)


#: what the cylinder presets' listing shows of each
CYLINDER_COLUMNS = ("cylinders", "bore [mm]", "stroke [mm]", "displacement [L]", "ε", "charge")
#: their short headings in a table
_CYLINDER_HEADINGS = ("Z", "bore mm", "stroke mm", "V_d L", "ε", "charge")


def _cylinder_cells(name: str) -> list:
    from ..components.cylinder_cycle import displaced_volume_m3
    from ..presets.cylinders import cylinder_preset

    chosen = cylinder_preset(name)
    p, count = chosen.params, chosen.cylinder_count
    charge = f"{'SI' if chosen.model.premixed else 'CI'} {chosen.model.fuel.replace('_', ' ')}"
    return [count, round(p.bore_m * 1e3, 3), round(p.stroke_m * 1e3, 3),
            round(float(displaced_volume_m3(p)) * count * 1e3, 3), p.compression_ratio, charge]


def _shown(value) -> str:
    """A parameter's value as a table cell: a number, or a table's shape and range."""
    if isinstance(value, tuple):
        flat = np.asarray(value, float)
        return f"{' × '.join(map(str, flat.shape))} table, {flat.min():g} … {flat.max():g}"
    return f"{value:g}"


def _allowed(bounds) -> str:
    """An input's range as a table cell ("any" without bounds)."""
    if not bounds:
        return "any"
    return bounds_text(bounds).removeprefix("must be a finite number ")


def _describe(name: str, fmt: OutputFormat) -> None:
    """One preset: provenance, external inputs at the operating point, scenarios, parameters."""
    from .. import presets, scenarios

    rows = presets.parameters(name)
    chosen = presets.load(name)
    supported = [s for s in scenarios.BUILT_IN if s != "idle" or chosen.idle_point is not None]
    header = ["parameter", "value", "unit", "default", "allowed", "origin", "meaning"]
    if fmt is OutputFormat.json:
        print_json({"preset": name, "metadata": chosen.metadata, "inputs": chosen.operating_point,
                    "input_names": chosen.inputs, "input_bounds": chosen.system.input_bounds,
                    "scenarios": supported, "parameters": rows})
        return
    table = [[row["parameter"], _shown(row["value"]), row["unit"], _shown(row["default"]), row["allowed"],
              row["origin"], row["meaning"]] for row in rows]
    if fmt is OutputFormat.csv:
        sys.stdout.write(csv_text(header, table))
        return
    console.print(f"[bold]{escape(name)}[/]: {escape(chosen.metadata.get('description', ''))}")
    console.print(f"source: {escape(chosen.metadata.get('source', ''))}")
    bounds = chosen.system.input_bounds
    short = {dotted: name for name, dotted in chosen.inputs.items()}
    console.print(rich_table("external inputs (at the operating point; a scenario file may use either name)",
                             ["input", "name in every preset", "value", "unit", "allowed"],
                             [[key, short.get(key, "—"), value, unit_of(key), _allowed(bounds.get(key))]
                              for key, value in chosen.operating_point.items()]))
    console.print(f"scenarios: {', '.join(supported)}, or a TOML/YAML file (docs/scenarios.md)")
    listing = Table(title="parameters (for --set KEY=VALUE and --config)", title_justify="left", show_lines=True)
    longest = max(len(row["parameter"]) for row in rows)  # a name is not broken; what it means wraps below it
    listing.add_column("parameter: meaning; allowed", min_width=longest, max_width=max(longest, 44))
    listing.add_column("value", max_width=18)
    listing.add_column("from", max_width=16)
    origins = {"the preset's file": "file", "the fuel table": "fuel table", "the component's default": "default"}
    for row in rows:
        unit = "" if row["unit"] == "1" else f" {row['unit']}"
        origin = origins[row["origin"]]
        if row["value"] != row["default"]:
            origin += f" (default {_shown(row['default'])})"
        allowed = row["allowed"].removeprefix("a finite number").strip() or "finite"
        listing.add_row(f"{escape(row['parameter'])}\n[dim]{escape(row['meaning'])}; {escape(allowed)}[/]",
                        escape(_shown(row["value"]) + unit), escape(origin))
    console.print(listing)
