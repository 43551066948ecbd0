"""``enginelab cylinder``: one cylinder's four-stroke cycle, resolved in crank angle, and the gas
torque of an engine of such cylinders."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.markup import escape

from .. import units
from ..errors import ParameterError, Problem, unknown_key
from ..io import atomic_write
from ..params import load_mapping, parse_overrides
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
    quantity_option,
    results_folder,
    rich_table,
    run_guarded,
)

#: the figures the table shows: (key, label, factor from SI, unit)
SHOWN = (("gross_imep_pa", "gross IMEP", 1e-5, "bar"), ("net_imep_pa", "net IMEP", 1e-5, "bar"),
         ("pmep_pa", "PMEP", 1e-5, "bar"), ("fmep_pa", "FMEP", 1e-5, "bar"), ("bmep_pa", "BMEP", 1e-5, "bar"),
         ("indicated_eff", "indicated efficiency (net)", 100.0, "%"),
         ("gross_indicated_eff", "indicated efficiency (gross)", 100.0, "%"),
         ("brake_eff", "brake efficiency", 100.0, "%"), ("bsfc_kg_j", "BSFC", 3.6e9, "g/kWh"),
         ("peak_pressure_pa", "peak pressure", 1e-5, "bar"),
         ("peak_pressure_angle_rad", "angle of peak pressure", 180 / math.pi, "°"),
         ("max_pressure_rise_pa_rad", "largest dp/dα", 1e-5 * math.pi / 180, "bar/°"),
         ("max_pressure_rise_angle_rad", "angle of largest dp/dα", 180 / math.pi, "°"),
         ("start_of_combustion_rad", "start of combustion", 180 / math.pi, "°"),
         ("ca10_rad", "CA10", 180 / math.pi, "°"), ("ca50_rad", "CA50", 180 / math.pi, "°"),
         ("ca90_rad", "CA90", 180 / math.pi, "°"),
         ("fuel_per_cycle_kg", "fuel per cycle", 1e6, "mg"), ("trapped_mass_kg", "trapped mass", 1e6, "mg"),
         ("residual_gas_frac", "residual gas", 100.0, "%"),
         ("trapped_lambda_ratio", "λ of the trapped charge", 1.0, "-"),
         ("combustion_eff", "fuel burnt", 100.0, "%"), ("volumetric_eff", "volumetric efficiency", 100.0, "%"),
         ("wall_heat_j", "heat to the walls", 1.0, "J"),
         ("exhaust_temperature_k", "exhaust temperature (mass-averaged)", 1.0, "K"),
         ("first_law_residual_frac", "first-law residual (of the fuel heat)", 100.0, "%"))


def _split_overrides(config: Optional[Path], sets: Optional[list[str]], classes) -> list[dict]:
    """The config file's and the ``--set`` values, each routed to the parameter class that has
    the field; a key that none has is refused with the fields they have."""
    given = {**(load_mapping(config) if config else {}), **parse_overrides(sets or [])}
    routed = [{} for _ in classes]
    known = [name for cls in classes for name in cls.field_names()]
    problems = []
    for key, value in given.items():
        owner = next((i for i, cls in enumerate(classes) if key in cls.field_names()), None)
        if owner is None:
            problems.append(unknown_key(key, value, known))
        else:
            routed[owner][key] = value
    if problems:
        raise ParameterError(problems)
    return routed


def _firing_order(text: str, count: int) -> tuple[int, ...]:
    try:
        order = tuple(int(part) for part in text.replace(",", "-").split("-"))
    except ValueError:
        raise ParameterError(Problem("--firing-order", text, "must be cylinder numbers joined by '-', e.g. "
                                     "1-3-4-2")) from None
    if len(order) != count:
        raise ParameterError(Problem("--firing-order", text, f"must name each of the {count} cylinders once"))
    return order


@app.command("cylinder")
def cylinder(preset_name: Annotated[str, typer.Option("--preset", help="A crank-angle cylinder; `enginelab presets "
                                                                      "--kind cylinder` lists them.")] = "si-2l",
             speed: Annotated[Optional[str], typer.Option(help="Engine speed, e.g. '2000rpm' (default: the "
                                                               "preset's).")] = None,
             load: Annotated[Optional[str], typer.Option(help="The load: the intake pressure of a premixed (SI) "
                                                              "engine, e.g. '0.6bar', the fuel per cycle of a CI one, "
                                                              "e.g. '120mg' (default: the preset's).")] = None,
             lambda_: Annotated[Optional[float], typer.Option("--lambda", help="Air-fuel equivalence ratio λ of a "
                                                                               "premixed charge.")] = None,
             ignition: Annotated[Optional[str], typer.Option(help="Spark angle (SI) or start of injection (CI) "
                                                                  "from firing TDC, e.g. '-25deg'.")] = None,
             firing_order: Annotated[Optional[str], typer.Option(help="Firing order of the engine, e.g. '1-3-4-2' "
                                                                      "(default: the preset's).")] = None,
             cycles: Annotated[Optional[int], typer.Option(
                 help="Run this many cycles from residual gas at the exhaust's state and show the last (the "
                      "engine's first cycles); default: the periodic cycle, repeated until it repeats itself.")] = None,
             steps_per_cycle: Annotated[int, typer.Option(help="Steps per 720 °CA (720: 1 °CA).")] = 720,
             config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
             overwrite: OverwriteOption = False, plot: PlotOption = True,
             format: FormatOption = OutputFormat.table):
    """Run a crank-angle single-zone cylinder preset through its four-stroke cycle: its indicated and
    brake figures, the engine's gas torque, and plots of pressure, burn and torque."""
    def act():
        from .. import plotting
        from ..components import cylinder_cycle as cc
        from ..physics import kinematics
        from ..presets.cylinders import cylinder_preset

        chosen = cylinder_preset(preset_name)
        premixed = chosen.model.premixed
        problems = []
        if cycles is not None and cycles < 2:
            problems.append(Problem("--cycles", cycles, "must be at least 2 (settling is judged between two)"))
        if steps_per_cycle < 72 or steps_per_cycle % 4:
            problems.append(Problem("--steps-per-cycle", steps_per_cycle, "must be a multiple of 4, at least 72"))
        if lambda_ is not None and not premixed:
            problems.append(Problem("--lambda", lambda_, f"is for a premixed charge; {preset_name} burns the fuel "
                                    "per cycle (--load)"))
        load_field = "intake_pressure_pa" if premixed else "fuel_per_cycle_kg"
        given = {}
        for option, text, field, example in (("--speed", speed, "speed_rad_s", "2000rpm"),
                                             ("--load", load, load_field, "0.6bar" if premixed else "120mg"),
                                             ("--ignition", ignition, "ignition_rad", "-25deg")):
            if text is not None:
                try:
                    given[field] = quantity_option(text, units.unit_of(field), option, example)
                except ParameterError as error:
                    problems += error.problems
        if lambda_ is not None and premixed:
            given["lambda_ratio"] = lambda_
        if problems:
            raise ParameterError(problems)
        order = chosen.firing_order if firing_order is None else _firing_order(firing_order, chosen.cylinder_count)
        cylinder_set, condition_set = _split_overrides(config, set_, (cc.CylinderParams, cc.CycleConditions))
        params = cc.CylinderParams.from_dict({**chosen.params.to_dict(), **cylinder_set})
        conditions = cc.CycleConditions.from_dict({**chosen.conditions.to_dict(), **given, **condition_set})
        offsets = kinematics.firing_offsets_rad(order, 4 * math.pi)
        result = cc.simulate(chosen.model, params, conditions, cycles, steps_per_cycle)
        gas, inertia = (np.asarray(t) for t in cc.engine_torques_nm(
            result["crank_angle_rad"], result["pressure_pa"], params, conditions.ambient_pressure_pa, offsets,
            conditions.speed_rad_s))
        stem = f"{chosen.name}-cylinder"
        with results_folder(out, stem, overwrite) as folder:
            files = plotting.cylinder_cycle(result, gas, inertia, folder) if folder is not None and plot else []
            if folder is not None:
                atomic_write(folder / "cycle.csv", _trace_csv(result).encode())
                files.append(folder / "cycle.csv")
            engine = _engine_figures(result, gas, inertia, params, conditions, len(order))
            _report(chosen, result, engine, conditions, format, [out / stem / f.name for f in files])
    run_guarded(act)


def _engine_figures(result, gas, inertia, params, conditions, cylinder_count: int) -> dict:
    """The engine's figures from its cylinders' cycle: mean gas torque (eq. 3.10), brake torque and
    power from the BMEP (T = bmep V_d/4π), fuel flow, and the orders of its gas and inertia torque."""
    from ..components.cylinder_cycle import displaced_volume_m3, torque_orders
    from ..physics.four_stroke import CYCLE_ANGLE_RAD

    displaced = float(displaced_volume_m3(params)) * cylinder_count
    brake_torque = result.kpis["bmep_pa"] * displaced / CYCLE_ANGLE_RAD
    speed = conditions.speed_rad_s
    angles = result["crank_angle_rad"]
    orders, amplitudes = torque_orders(angles, (gas + inertia).sum(axis=0))
    return {"cylinders": cylinder_count, "displacement_m3": displaced,
            "mean_gas_torque_nm": float(np.trapezoid(gas.sum(axis=0), angles) / CYCLE_ANGLE_RAD),
            "brake_torque_nm": brake_torque, "brake_power_w": brake_torque * speed,
            "fuel_flow_kg_s": result.kpis["fuel_per_cycle_kg"] * cylinder_count * speed / CYCLE_ANGLE_RAD,
            "torque_orders": [{"order": float(o), "amplitude_nm": float(a)} for o, a in zip(orders, amplitudes)]}


def _trace_csv(result) -> str:
    """The last cycle's traces, one row per crank angle (the angle in degrees, the rest SI)."""
    names = ["pressure_pa", "temperature_k", "volume_m3", "mass_kg", "burned_mass_frac", "burn_rate_per_rad",
             "fuel_heat_rate_j_rad", "wall_heat_rate_j_rad", "intake_flow_kg_rad", "exhaust_flow_kg_rad"]
    header = ["crank_angle_deg", *names]
    rows = [[math.degrees(a), *(float(result[n][i]) for n in names)]
            for i, a in enumerate(result["crank_angle_rad"])]
    return csv_text(header, rows)


def _report(chosen, result, engine: dict, conditions, fmt_: OutputFormat, files: list[Path]):
    kpis = result.kpis
    if fmt_ is OutputFormat.json:
        print_json({"preset": chosen.name, "kpis": kpis, "absent": result.absent, "settled": result.settling.settled,
                    "warnings": list(result.warnings), "engine": engine,
                    "conditions": dataclasses.asdict(conditions), "files": [str(f) for f in files]})
        return
    rows = [[label, "—" if kpis[key] is None else kpis[key] * factor, unit] for key, label, factor, unit in SHOWN]
    count = engine["cylinders"]
    rows += [[f"mean gas torque, {count} cylinders", engine["mean_gas_torque_nm"], "N·m"],
             [f"brake torque, {count} cylinders", engine["brake_torque_nm"], "N·m"],
             [f"brake power, {count} cylinders", engine["brake_power_w"] / 1e3, "kW"]]
    strongest = max(engine["torque_orders"], key=lambda item: item["amplitude_nm"])
    rows.append([f"largest torque order (gas and inertia): order {strongest['order']:g}", strongest["amplitude_nm"],
                 "N·m"])
    if fmt_ is OutputFormat.csv:
        print_csv(["figure", "value", "unit"], rows)
        return
    load = (f"{conditions.intake_pressure_pa / 1e5:.3g} bar intake" if chosen.model.premixed
            else f"{conditions.fuel_per_cycle_kg * 1e6:.4g} mg fuel per cycle")
    console.print(rich_table(f"{chosen.name}: cylinder cycle at {units.rad_s_to_rpm(conditions.speed_rad_s):.0f} rpm, "
                             f"{load}", ["figure", "value", "unit"], rows))
    for warning in result.warnings:
        console.print(f"[yellow]warning:[/] {escape(warning)}")
    if files:
        console.print(f"wrote {', '.join(str(f) for f in files)}")
