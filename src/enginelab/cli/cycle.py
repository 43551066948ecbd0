"""``enginelab cycle KIND`` and ``enginelab cycle compare``: ideal cycles (Kiencke & Nielsen ch. 2)."""

from __future__ import annotations

import dataclasses
import inspect
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from ..analysis.cycle_params import SPECS
from ..errors import ParameterError, Problem, unknown_key
from ..io import atomic_write
from ..params import bounds_text, load_mapping, parse_overrides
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
    json_text,
    print_json,
    results_folder,
    rich_table,
    run_guarded,
    versions,
)

cycle_app = typer.Typer(help="Ideal thermodynamic cycles (Kiencke & Nielsen ch. 2).", no_args_is_help=True)
app.add_typer(cycle_app, name="cycle")


class Properties(str, Enum):
    constant = "constant"
    temperature_dependent = "temperature-dependent"


class CycleTable(str, Enum):
    states = "states"
    processes = "processes"
    summary = "summary"


PropertiesOption = Annotated[Properties, typer.Option(help="Gas model: the air standard with constant κ, or "
                                                           "air with cp(T) from NASA polynomials.")]
TableOption = Annotated[CycleTable, typer.Option("--table", help="The table --format csv prints (each is a file "
                                                                 "of its own in the run's folder).")]

#: the parameters with an option of their own, and what the option says
SHORTCUTS = {"compression_ratio": "ε, the compression ratio.",
             "cutoff_ratio": "ρ, the injection / cut-off ratio.",
             "pressure_ratio": "χ or π, the pressure ratio.",
             "t_hot_k": "Hot temperature in K.",
             "isothermal_ratio": "V2/V1 of the isothermal expansion."}


def _number_option(help_text: str):
    return Annotated[Optional[float], typer.Option(help=help_text)]


def _options_and_overrides(options: dict, sets: Optional[list[str]]) -> dict:
    """The parameters given by option and by --set; one given both ways is refused, not overridden."""
    given = {k: v for k, v in options.items() if v is not None}
    overrides = parse_overrides(sets or [])
    twice = [Problem(f"--{k.replace('_', '-')}", given[k], f"and --set {k}={overrides[k]} give it twice; give one")
             for k in given if k in overrides]
    if twice:
        raise ParameterError(twice)
    return {**given, **overrides}


def _report(results, fmt: OutputFormat, folder: Optional[Path], stem: str, table: Optional[CycleTable],
            plot: bool) -> int:
    """Print the cycles' tables (or JSON, or the one ``table`` as CSV) and write them into ``folder``;
    the number of plots written."""
    from ..plotting import cycle_diagrams

    if fmt is OutputFormat.json:
        records = [{**r.to_record(), "versions": versions()} for r in results]
        print_json(records[0] if len(records) == 1 else records)
    for result in results:
        tables = result.tables()
        if fmt is OutputFormat.table:
            title = f"{result.kind.title} cycle — {result.properties} properties"
            for name, (header, rows) in tables.items():
                console.print(rich_table(f"{title}: {name}", header, rows))
        elif fmt is OutputFormat.csv and table is not None:
            sys.stdout.write(csv_text(*tables[table.value]))
        if folder is not None:
            for name, contents in tables.items():
                atomic_write(folder / f"{result.kind.name}-{name}.csv", csv_text(*contents))
            atomic_write(folder / f"{result.kind.name}.json", json_text({**result.to_record(), "versions": versions()}))
    return len(cycle_diagrams(results, folder, stem)) if folder is not None and plot else 0


def _wrote(folder: Optional[Path], plots: int, fmt: OutputFormat) -> None:
    if folder is not None and fmt is OutputFormat.table:
        what = f"{plots} plot{'s' if plots != 1 else ''} and the data" if plots else "the data"
        console.print(f"wrote {what} to {folder}/")


def _make_cycle_command(name: str):
    """The command of one cycle, with options for the parameters that cycle has."""
    spec = SPECS[name]
    fields = spec.params.field_names()
    shortcuts = [key for key in SHORTCUTS if key in fields]

    def command(**options):
        from ..analysis.cycles import evaluate

        def act():
            values = dict(load_mapping(options["config"])) if options["config"] else {}
            values.update(_options_and_overrides({k: options[k] for k in shortcuts}, options["set_"]))
            params = spec.params.from_dict(values)
            with results_folder(options["out"], name, options["overwrite"]) as folder:
                result = evaluate(name, params, options["properties"].value)
                plots = _report([result], options["format"], folder, name, options["table"], options["plot"])
            _wrote(options["out"] and options["out"] / name, plots, options["format"])
        run_guarded(act)

    keyword = inspect.Parameter.KEYWORD_ONLY
    parameters = [inspect.Parameter(key, keyword, annotation=_number_option(SHORTCUTS[key]), default=None)
                  for key in shortcuts]
    parameters += [inspect.Parameter("config", keyword, annotation=ConfigOption, default=None),
                   inspect.Parameter("set_", keyword, annotation=SetOption, default=None),
                   inspect.Parameter("properties", keyword, annotation=PropertiesOption, default=Properties.constant),
                   inspect.Parameter("out", keyword, annotation=OutOption, default=Path("out")),
                   inspect.Parameter("overwrite", keyword, annotation=OverwriteOption, default=False),
                   inspect.Parameter("format", keyword, annotation=FormatOption, default=OutputFormat.table),
                   inspect.Parameter("table", keyword, annotation=TableOption, default=CycleTable.summary),
                   inspect.Parameter("plot", keyword, annotation=PlotOption, default=True)]
    command.__signature__ = inspect.Signature(parameters)
    command.__doc__ = (f"{spec.title} cycle: states, process energies, efficiency (eq. {spec.equation}), plots. "
                       "s₀ is the entropy at the start of compression.")
    return command


def _parameter_epilog(params: type) -> str:
    """The parameters a --set or --config may give, with default, allowed range and meaning."""
    lines = [f"{f.name} = {f.default:g}  ({f.metadata['doc']}; {bounds_text(f.metadata)})"
             for f in dataclasses.fields(params)]
    return "Parameters for --set KEY=VALUE and --config:\n\n" + "\n\n".join(lines)


for _name, _spec in SPECS.items():
    cycle_app.command(_name, epilog=_parameter_epilog(_spec.params))(_make_cycle_command(_name))


@cycle_app.command("compare")
def cycle_compare(kinds: Annotated[Optional[list[str]], typer.Argument(help="Cycles to overlay.")] = None,
                  compression_ratio: _number_option("ε for every cycle that has one.") = None,
                  cutoff_ratio: _number_option("ρ for every cycle that has one.") = None,
                  pressure_ratio: _number_option("χ or π for every cycle that has one.") = None,
                  t_hot_k: _number_option("Hot temperature in K for every cycle that has one.") = None,
                  set_: SetOption = None, properties: PropertiesOption = Properties.constant,
                  out: OutOption = Path("out"), overwrite: OverwriteOption = False,
                  format: FormatOption = OutputFormat.table, plot: PlotOption = True):
    """Overlay several cycles (default: Otto, Diesel, Seiliger) and plot η over ε (Figure 2.13).

    Each option and --set applies to every cycle that has that parameter; --format csv prints the
    comparison table."""
    from ..analysis.cycles import efficiency_curves, evaluate, kind
    from ..plotting import efficiency_vs_compression

    def act():
        specs = [kind(name) for name in kinds or ["otto", "diesel", "seiliger"]]
        known = sorted({f for spec in specs for f in spec.params.field_names()})
        values = _options_and_overrides(dict(compression_ratio=compression_ratio, cutoff_ratio=cutoff_ratio,
                                             pressure_ratio=pressure_ratio, t_hot_k=t_hot_k), set_)
        unknown = [unknown_key(k, v, known) for k, v in values.items() if k not in known]
        if unknown:
            raise ParameterError(unknown)
        params = [spec.params.from_dict({k: v for k, v in values.items() if k in spec.params.field_names()})
                  for spec in specs]
        with results_folder(out, "compare", overwrite) as folder:
            results = [evaluate(spec.name, p, properties.value) for spec, p in zip(specs, params)]
            plots = _report(results, format, folder, "compare", None, plot)
            if folder is not None and plot:
                eps = np.linspace(2.0, 24.0, 200)
                efficiency_vs_compression(efficiency_curves(eps, results[0].params.heat_capacity_ratio), eps,
                                          folder / "efficiency-vs-compression.png")
                plots += 1
        def ratio(result, field):  # a ratio the cycle has, or "—"
            return float(getattr(result.params, field)) if hasattr(result.params, field) else "—"
        comparison = (["cycle", "ε", "ρ", "χ or π", "η_th (processes)", "η_th (closed form)", "mep [bar]"],
                      [[r.kind.title, ratio(r, "compression_ratio"), ratio(r, "cutoff_ratio"),
                        ratio(r, "pressure_ratio"), r.thermal_eff, r.closed_form_eff,
                        r.summary()["mean_effective_pressure_pa"] / 1e5] for r in results])
        if format is OutputFormat.table:
            console.print(rich_table("comparison", *comparison))
        elif format is OutputFormat.csv:
            sys.stdout.write(csv_text(*comparison))
        _wrote(out and out / "compare", plots, format)
    run_guarded(act)
