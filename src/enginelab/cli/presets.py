"""``enginelab presets``: the bundled presets of every kind, and the parameters of an engine preset."""

from __future__ import annotations

import dataclasses
import sys
from typing import Annotated, Optional

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..errors import ParameterError, Problem, unknown_choice
from ..params import bounds_text
from ..units import unit_of
from .common import FormatOption, OutputFormat, app, console, csv_text, print_json, rich_table, run_guarded


@app.command("presets")
def list_presets(preset_name: Annotated[Optional[str], typer.Option(
                     "--preset", help="List this engine preset's parameters (units, defaults, bounds, origin), its "
                                      "inputs and the scenarios it supports.")] = None,
                 kind: Annotated[Optional[str], typer.Option(
                     help="List only the presets of this kind: engine, vehicle, cylinder (with its geometry) or "
                          "free-piston.")] = None,
                 format: FormatOption = OutputFormat.table):
    """The bundled presets of every kind: what each builds, its file, its default scenario, whether its
    numbers are illustrative, its description, source and licence."""
    from .. import presets

    def act():
        if kind is not None and kind not in presets.FOLDERS:
            raise ParameterError(unknown_choice("--kind", kind, list(presets.FOLDERS)))
        if preset_name is not None:
            if kind not in (None, "engine"):
                raise ParameterError(Problem("--kind", kind, "--preset lists an engine preset's parameters: "
                                             "leave --kind out or give engine"))
            return _describe(preset_name, format)
        geometry = kind == "cylinder"
        header = [*(FIELD_NAMES.get(f.name, f.name) for f in dataclasses.fields(presets.Entry)),
                  *(CYLINDER_COLUMNS if geometry else ())]
        entries = presets.registry(kind)
        rows = [[*dataclasses.astuple(entry), *(_cylinder_cells(entry.name) if geometry else ())] for entry in entries]
        if format is OutputFormat.json:
            print_json([dict(zip(header, row)) for row in rows])
            return
        flag = header.index("illustrative")
        rows = [[*row[:flag], "yes" if row[flag] else "no", *row[flag + 1:]] for row in rows]
        if format is OutputFormat.csv:
            sys.stdout.write(csv_text(header, rows))
            return
        # the table: what tells the presets apart (a cylinder's geometry for what every cylinder builds)
        shown = ["preset", *(["kind"] if kind is None else []), *(CYLINDER_COLUMNS if geometry else ["builds"]),
                 "illustrative"]
        table = Table(title=f"{kind or 'all'} presets (each described below)", title_justify="left")
        for column in shown:  # the names to type are never cut
            heading = _HEADINGS.get(column, column)
            table.add_column(heading, no_wrap=column in ("preset", "kind"), overflow="fold" if column == "builds"
                             else "ellipsis", min_width=None if geometry else len(heading))
        for row in rows:
            table.add_row(*(escape(f"{row[i]:g}" if isinstance(row[i], float) else str(row[i]))
                            for i in map(header.index, shown)))
        console.print(table)
        for entry in entries:
            console.print(f"[bold]{entry.name}[/] ({entry.kind}, {entry.file}; default scenario: "
                          f"{escape(entry.scenario)}): {escape(entry.description)}\nSource: {escape(entry.source)} "
                          f"Licence: {escape(entry.licence)}\n")
    run_guarded(act)


#: the listing's names of the registry's fields where they differ
FIELD_NAMES = {"name": "preset"}
#: what the cylinder presets' listing shows of each
CYLINDER_COLUMNS = ("cylinders", "bore [mm]", "stroke [mm]", "displacement [L]", "ε", "charge")
#: the short headings of a table's columns
_HEADINGS = dict(zip(CYLINDER_COLUMNS, ("Z", "bore mm", "stroke mm", "V_d L", "ε", "charge")))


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
    from .. import presets

    rows = presets.parameters(name)
    chosen = presets.load(name)
    supported = presets.engine_scenarios(name)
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
