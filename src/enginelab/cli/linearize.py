"""``enginelab linearize``: an engine preset trimmed to an operating point and linearised there."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.markup import escape

from .. import units
from ..errors import ParameterError, Problem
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
    engine_preset,
    fmt,
    print_json,
    results_folder,
    rich_table,
    run_guarded,
)

#: the short names ``--at`` takes: the preset's speed (a target) and the crankshaft's load (an input)
LOAD_INPUT = "crankshaft.load_torque_nm"


def _operating_conditions(text: str, chosen) -> tuple[dict[str, float], dict[str, float]]:
    """``"speed=1500rpm,load=200Nm"`` as (targets, fixed inputs) in SI units: a state or output is
    a target, an input is fixed; ``speed`` is the preset's speed signal and ``load`` its load."""
    system = chosen.system
    aliases = {"speed": chosen.signals["speed"], "load": LOAD_INPUT}
    targets, fixed, problems = {}, {}, []
    for item in filter(None, (part.strip() for part in text.split(","))):
        key, _, value = item.partition("=")
        name = aliases.get(key.strip(), key.strip())
        known = name in system.inputs or name in system.states or name in system.outputs
        if not value or not known:
            problems.append(Problem("--at", item, "must be name=value with a unit (speed=1500rpm, load=200Nm, or a "
                                    "state, output or input of the preset by its dotted name)"))
            continue
        try:
            number = units.parse_quantity(value.strip(), units.unit_of(name))
        except ValueError as error:
            problems.append(Problem(f"--at {key.strip()}", value, str(error)))
            continue
        (fixed if name in system.inputs else targets)[name] = number
    if problems:
        raise ParameterError(problems)
    return targets, fixed


@app.command("linearize")
def linearize(preset_name: Annotated[str, typer.Option("--preset", help="An engine; `enginelab presets` lists "
                                                                        "them.")] = "cng-4hf1",
              at: Annotated[str, typer.Option(help="The operating point: targets and fixed inputs, "
                                                   "'speed=1500rpm,load=200Nm' (other inputs at the preset's "
                                                   "operating point).")] = "speed=1500rpm,load=150Nm",
              free: Annotated[Optional[list[str]], typer.Option(help="Inputs the trim moves, one per target "
                                                                     "(default: the pedal).")] = None,
              output: Annotated[Optional[list[str]], typer.Option(help="Outputs of the linear model (default: the "
                                                                       "targets).")] = None,
              arifin: Annotated[bool, typer.Option(help="Also evaluate Arifin et al.'s reduced model (eq. "
                                                        "139-142) at the point and print it beside the exact "
                                                        "linearisation (a CNG preset).")] = False,
              horizon: Annotated[str, typer.Option(help="Horizon of the controllability and observability "
                                                       "Gramians, e.g. '10 s'.")] = "10 s",
              config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
              overwrite: OverwriteOption = False, plot: PlotOption = True,
              format: FormatOption = OutputFormat.table):
    """Trim an engine to an operating point and linearise it there: matrices, modes, structure, files."""
    from .. import plotting
    from ..analysis import arifin_model
    from ..analysis.operating_point import linearize, trim

    def act():
        chosen, params = engine_preset(preset_name, config, set_)
        targets, fixed = _operating_conditions(at, chosen)
        if arifin and (problems := arifin_model.cng_problems(chosen.system, "--preset", preset_name)):
            raise ParameterError(problems)
        horizon_s = units.parse_quantity(horizon, "s")
        if not horizon_s > 0:
            raise ParameterError(Problem("--horizon", horizon, "must be a positive time"))
        moved = list(free or [name for name in chosen.system.inputs if "pedal" in name])
        fixed = {**{k: v for k, v in chosen.operating_point.items() if k not in moved}, **fixed}
        point = trim(chosen.system, params, targets, moved, fixed,
                     guess={k: v for k, v in chosen.operating_point.items() if k in moved})
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model = linearize(chosen.system, params, point, [*moved, *(k for k in fixed if k not in moved)],
                              output or list(targets))
            paper = []
            if arifin:
                warnings.simplefilter("ignore")  # the kinks were reported above
                paper = arifin_model.comparison(arifin_model.arifin_model(chosen.system, params, point),
                                                arifin_model.exact_counterpart(chosen.system, params, point))
        notes = [str(w.message) for w in caught]
        stem = f"{chosen.name}-linear"
        with results_folder(out, stem, overwrite) as folder:
            written = [] if folder is None else [model.save(folder / f"{stem}{suffix}")
                                                 for suffix in (".npz", ".mat", ".json")]
            if folder is not None and plot:
                written += plotting.linear_responses(model, folder)
            _report(model, notes, format, [out / stem / path.name for path in written], paper, horizon_s)
    run_guarded(act)


def _json_number(value: float):
    """A figure for strict JSON: an infinite one (a pole at zero's time constant) or none (NaN) as null."""
    return None if not np.isfinite(value) else value


def _shown(value: float) -> str:
    return "∞" if np.isinf(value) else "-" if np.isnan(value) else fmt(value)


def _report(model, notes: list[str], fmt_: OutputFormat, files: list[Path], paper: list[dict], horizon_s: float):
    structure, modes = model.structure(horizon_s), model.modes()
    if fmt_ is OutputFormat.json:
        print_json({"operating_point": {"states": model.operating_point.states,
                                        "inputs": model.operating_point.inputs},
                    **{name: getattr(model, name).tolist() for name in "ABCD"},
                    "state_names": model.state_names, "input_names": model.input_names,
                    "output_names": model.output_names, "modes": [{k: _json_number(v) for k, v in mode.items()}
                                                                   for mode in modes],
                    "structure": {k: _json_number(v) for k, v in structure.items()},
                    "kinks": list(model.kinks), "notes": notes, "files": [str(f) for f in files],
                    **({"arifin": [{k: _json_number(v) if isinstance(v, float) else v for k, v in row.items()}
                                   for row in paper]} if paper else {})})
        return
    point = model.operating_point
    console.print(rich_table("operating point", ["signal", "value"],
                             [[n, fmt(v)] for n, v in {**point.inputs, **point.states}.items()]))
    # states and inputs by number (x1 …, u1 …, named below), so that the tables fit; round-off
    # below 1e-10 of a row's largest entry prints as 0
    states = [f"x{i + 1}" for i in range(len(model.state_names))]
    inputs = [f"u{i + 1}" for i in range(len(model.input_names))]
    for name, rows, columns in (("A", states, states), ("B", states, inputs), ("C", model.output_names, states),
                                ("D", model.output_names, inputs)):
        matrix = getattr(model, name)
        console.print(rich_table(f"{name} (SI units)", ["", *columns],
                                 [[row, *(fmt(v, abs(matrix[i]).max()) for v in matrix[i])]
                                  for i, row in enumerate(rows)]))
    console.print("states: " + ", ".join(f"x{i + 1} {n}" for i, n in enumerate(model.state_names)))
    console.print("inputs: " + ", ".join(f"u{i + 1} {n}" for i, n in enumerate(model.input_names)))
    console.print(rich_table("modes", ["Re λ [1/s]", "Im λ [rad/s]", "damping ratio", "time constant [s]"],
                             [[fmt(m["real_per_s"]), fmt(m["imag_rad_s"]), _shown(m["damping_ratio"]),
                               _shown(m["time_constant_s"])]
                              for m in modes]))
    console.print(rich_table("structure (states and inputs scaled by their sizes)",
                             ["", "rank", "condition", f"Gramian condition ({fmt(horizon_s)} s)"],
                             [[kind, f"{structure[kind + '_rank']} of {structure['states']}",
                               _shown(structure[kind + "_condition"]), _shown(structure[kind + "_gramian_condition"])]
                              for kind in ("controllability", "observability")]))
    if paper:
        console.print(rich_table("Arifin et al. eq. 139-142 as printed, beside the exact linearisation (SI units)",
                                 ["entry", "eq.", "paper", "exact", "ratio", "unit"],
                                 [[row["entry"], row["equation"], fmt(row["paper"]), _shown(row["exact"]),
                                   _shown(row["ratio"]), row["unit"]] for row in paper]))
        for row in paper:
            console.print(escape(f"{row['entry']}: {row['why']}"))
    for note in notes:
        console.print(f"note: {note}")
    if files:
        console.print(f"wrote the model to {files[0].parent}/")
