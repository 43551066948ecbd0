"""Engine maps from the crank-angle cylinder: speed × load swept as batches, at the preset's ignition,
with the ignition set for a CA50 target, or at MBT (the ignition of maximum brake torque) at every
point, to tables of torque, BMEP, BSFC, air flow, volumetric efficiency and exhaust temperature;
and from them the curves and fuel map of a map-based engine (Luo et al. section 2: steady maps
feeding a dynamic model).

The load is the intake pressure of a premixed (SI) cylinder and the fuel per cycle of a CI one.
Every speed's loads run as one ``vmap`` batch of one compiled function; with a CA50 target each
point's ignition angle is a trim of its periodic cycle (:func:`~enginelab.core.periodic.
periodic_steady_state` by fixed-point iteration): after each cycle its start of combustion is moved
by the cycle's CA50 error (the burn's own CA50, which moves with it) by solving for the ignition
angle that gives it (:func:`_ignition_for`), until cycle and ignition both repeat; the figures are
those of the periodic cycle at that ignition. MBT starts there, at CA50 = 8°, and finds where the
brake torque's slope over the ignition angle (forward-mode AD through a cycle) is zero
(:func:`_mbt_ignition`).
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

from ..components import cylinder_cycle as cc
from ..core.periodic import Trim
from ..errors import ParameterError, Problem, SimulationError
from ..physics.four_stroke import CYCLE_ANGLE_RAD
from ..presets.cylinders import CylinderPreset

#: ignition angles sampled between IVC and TDC to find the earliest start of combustion
IGNITION_SAMPLES = 128
#: the CA50 an MBT search starts from: 8° after TDC, about where MBT puts it (Heywood 1988 section 9.2.2)
MBT_START_CA50_RAD = 0.13962634015954636
#: an MBT search looks this far either side of the ignition of :data:`MBT_START_CA50_RAD`
MBT_BRACKET_RAD = 0.2617993877991494  # 15°
#: and finds MBT's ignition this closely (0.05°; the torque is flat there: 0.1° costs about 1e-5)
MBT_TOLERANCE_RAD = 8.726646259971648e-4
#: the figures of a map, per point
FIGURES = ("brake_torque_nm", "bmep_pa", "net_imep_pa", "fmep_pa", "bsfc_kg_j", "brake_eff", "fuel_flow_kg_s",
           "air_flow_kg_s", "volumetric_eff", "exhaust_temperature_k", "peak_pressure_pa", "ignition_rad",
           "ca50_rad", "cycle_change_ratio", "first_law_residual_frac")


def load_field(chosen: CylinderPreset) -> str:
    """The condition a map's load is: the intake pressure (premixed) or the fuel per cycle (CI)."""
    return "intake_pressure_pa" if chosen.model.premixed else "fuel_per_cycle_kg"


@functools.partial(jax.jit, static_argnames=("model", "steps_per_cycle", "targeted", "mbt"))
def _points(model, p, conditions, target, steps_per_cycle, targeted, mbt=False):
    """The figures of a batch of points (``conditions`` with one value per point in each leaf)."""
    return jax.vmap(lambda c: _point(model, p, c, target, steps_per_cycle, targeted, mbt))(conditions)


def _ca50_trim(model, p, c, target, steps_per_cycle) -> Trim:
    """The ignition angle trimmed until the periodic cycle's CA50 is ``target``: after each cycle,
    moved so that its start of combustion moves by the cycle's CA50 error (:func:`_ignition_for`)."""
    ivc, evo = cc.in_cycle_rad(p.intake_closes_rad), cc.in_cycle_rad(p.exhaust_opens_rad)

    def apply(params, inputs, ignition):
        return params, {**inputs, "cylinder.ignition_rad": ignition}

    def ca50_error(result):
        angles, history, latches, _ = cc.recorded_cycle(result, steps_per_cycle)
        return cc.burn_angle_rad(angles, history, 0.5) - target, latches[-1]

    def update(ignition, result):
        error, latched = ca50_error(result)
        return _ignition_for(model, p, c, latched, ignition, error, ivc, evo)
    return Trim(apply, lambda params, result: ca50_error(result)[0], c.ignition_rad, update)


def _ignition_for(model, p, c, latched, ignition, ca50_error, ivc, evo):
    """The ignition angle whose start of combustion is the present one less ``ca50_error`` (CA50
    moves with the start of combustion): the root of SOC(α_ign) = target on the branch where SOC
    rises with α_ign (optimistix's bisection), from the angle of the earliest SOC on. Advancing the
    spark into colder, thinner gas lengthens the delay (eq. 3.20), so SOC has an earliest value;
    a target before it gets that angle."""
    import optimistix as optx

    def start(angle):
        return cc.start_of_combustion_rad(model, p, dataclasses.replace(c, ignition_rad=angle), latched)
    wanted = start(ignition) - ca50_error
    low, high = ivc + cc.IGNITION_MARGIN_RAD, jnp.minimum(evo - cc.IGNITION_MARGIN_RAD, 0.0)
    candidates = jnp.linspace(low, high, IGNITION_SAMPLES)
    earliest = candidates[jnp.argmin(jax.vmap(start)(candidates))]
    # SOC rises from the lower end (flip=False: no check of the bracket); a target outside the
    # branch's range of starts gets its end
    reached = jnp.clip(wanted, start(earliest), start(high))
    found = optx.root_find(lambda angle, _: start(angle) - reached, optx.Bisection(rtol=1e-10, atol=1e-10, flip=False),
                           0.5 * (earliest + high), options={"lower": earliest, "upper": high}, throw=False)
    return jnp.clip(found.value, earliest, high)


def _mbt_ignition(model, p, c, start, ignition, steps_per_cycle, ivc, evo):
    """The ignition angle of maximum brake torque within :data:`MBT_BRACKET_RAD` of ``ignition``: the
    root of dBMEP/dα_ign (forward-mode AD through one cycle from ``start``), found by optimistix's
    bisection. The slope falls through zero as the spark retards; where it does not within the
    bracket, the bracket's end of the larger torque is MBT."""
    import optimistix as optx

    def bmep_pa(angle):
        conditions = dataclasses.replace(c, ignition_rad=angle)
        run = cc.run_cycles(model, p, conditions, 1, steps_per_cycle, start=start)
        return cc.cycle_kpis(model, p, conditions, *run)["bmep_pa"]

    def falling_slope(angle, _):  # -dBMEP/dα_ign rises through zero at MBT
        return -jax.jvp(bmep_pa, (angle,), (jnp.ones_like(angle),))[1]
    lower = jnp.maximum(ignition - MBT_BRACKET_RAD, ivc + cc.IGNITION_MARGIN_RAD)
    upper = jnp.minimum(ignition + MBT_BRACKET_RAD, jnp.minimum(evo - cc.IGNITION_MARGIN_RAD, 0.0))
    found = optx.root_find(falling_slope, optx.Bisection(rtol=0.0, atol=MBT_TOLERANCE_RAD, flip=False), ignition,
                           options={"lower": lower, "upper": upper}, throw=False)
    return jnp.clip(found.value, lower, upper)


def _point(model, p, c, target, steps_per_cycle, targeted, mbt):
    """One point: the figures of its periodic cycle (:func:`~enginelab.components.cylinder_cycle.
    periodic_start`); when ``targeted``, at the ignition angle trimmed with it for the CA50
    ``target`` (:func:`_ca50_trim`); with ``mbt``, then moved to MBT and run again."""
    ivc, evo = cc.in_cycle_rad(p.intake_closes_rad), cc.in_cycle_rad(p.exhaust_opens_rad)

    def run(start, ignition):
        conditions = dataclasses.replace(c, ignition_rad=ignition)
        angles, history, latches, starts = cc.run_cycles(model, p, conditions, 1, steps_per_cycle, start=start)
        kpis = cc.cycle_kpis(model, p, conditions, angles, history, latches, starts)
        return (history[-1], latches[-1]), {**kpis, "ignition_rad": ignition}
    start, found = cc.periodic_start(model, p, c, steps_per_cycle,
                                     trim=_ca50_trim(model, p, c, target, steps_per_cycle) if targeted else None)
    ignition = found.trimmed if targeted else c.ignition_rad
    end, figures = run(start, ignition)
    if not mbt:
        return figures
    ignition = _mbt_ignition(model, p, c, end, ignition, steps_per_cycle, ivc, evo)
    start, _ = cc.periodic_start(model, p, dataclasses.replace(c, ignition_rad=ignition), steps_per_cycle, guess=end)
    return run(start, ignition)[1]


def cylinder_map(chosen: CylinderPreset, speeds_rad_s, loads, ca50_target_rad: float | None = None,
                 steps_per_cycle: int = 720, report=None, mbt: bool = False):
    """The map of ``chosen`` over ``speeds_rad_s`` (rows) × ``loads`` (columns, see :func:`load_field`)
    as an ``xarray.Dataset`` of :data:`FIGURES` (engine figures for all its cylinders), at the
    preset's ignition, with ``ca50_target_rad`` at the ignition that puts each point's CA50 there,
    or with ``mbt`` at each point's MBT. ``report(share done)`` is called after each speed."""
    import xarray as xr

    speeds, loads = np.asarray(speeds_rad_s, float), np.asarray(loads, float)
    problems = []
    for name, values in (("speeds", speeds), ("loads", loads)):
        if values.ndim != 1 or values.size < 2 or np.any(np.diff(values) <= 0) or not np.all(np.isfinite(values)):
            problems.append(Problem(name, values.tolist(), "must be 2 or more finite values, strictly increasing"))
    if mbt and ca50_target_rad is not None:
        problems.append(Problem("ca50_target_rad", ca50_target_rad, "must be None at MBT (it sets its own CA50)"))
    if problems:
        raise ParameterError(problems)
    if mbt:
        ca50_target_rad = MBT_START_CA50_RAD
    field = load_field(chosen)
    base = chosen.conditions
    if problems := cc.condition_problems(chosen.params, base):
        raise ParameterError(problems)
    count = chosen.cylinder_count
    displaced = float(cc.displaced_volume_m3(chosen.params)) * count
    target = 0.0 if ca50_target_rad is None else ca50_target_rad
    rows = []
    for index, speed in enumerate(speeds):
        conditions = jax.tree.map(lambda v: jnp.full(loads.shape, v), dataclasses.replace(base, speed_rad_s=speed))
        conditions = dataclasses.replace(conditions, **{field: jnp.asarray(loads)})
        figures = _points(chosen.model, chosen.params, conditions, target, steps_per_cycle,
                          ca50_target_rad is not None, mbt)
        figures = {k: np.asarray(v) for k, v in figures.items()}
        diverged = ~np.isfinite(figures["net_imep_pa"] + figures["peak_pressure_pa"])
        if np.any(diverged):  # the cycles' states turned NaN (the core's unchecked solve)
            load = loads[np.argmax(diverged)]
            raise SimulationError("the cylinder's states", f"the map point at {speed * 30 / np.pi:.0f} rpm, {field} = "
                                  f"{load:g}", "diverged (not finite)")
        per_second = count * speed / CYCLE_ANGLE_RAD  # cylinder cycles per second
        rows.append({**figures, "brake_torque_nm": figures["bmep_pa"] * displaced / CYCLE_ANGLE_RAD,
                     "fuel_flow_kg_s": figures["fuel_per_cycle_kg"] * per_second,
                     "air_flow_kg_s": figures["air_per_cycle_kg"] * per_second})
        if report:
            report((index + 1) / len(speeds))
    data = {name: (("speed_rad_s", field), np.stack([row[name] for row in rows])) for name in FIGURES}
    return xr.Dataset(data, coords={"speed_rad_s": speeds, field: loads},
                      attrs={"preset": chosen.name, "cylinders": count, "displacement_m3": displaced,
                             "load": field, "ignition": "MBT" if mbt else "preset" if ca50_target_rad is None
                             else "CA50 target",
                             "ca50_target_rad": "none" if ca50_target_rad is None or mbt else ca50_target_rad,
                             "steps_per_cycle": steps_per_cycle,
                             "source": f"computed by enginelab from the crank-angle cylinder preset {chosen.name}"
                                       + (" (illustrative)" if chosen.metadata.get("illustrative") else "")})


def missed_points(table, tolerance_rad: float = 1.7453292519943296e-3) -> list[str]:
    """The points whose CA50 is off its target by more than ``tolerance_rad`` (0.1°): a spark that
    cannot advance the burn further (the delay grows faster than the advance)."""
    target = table.attrs["ca50_target_rad"]
    if isinstance(target, str):
        return []
    field = table.attrs["load"]
    off = ~(np.abs(np.asarray(table["ca50_rad"]) - target) <= tolerance_rad)
    return [f"{float(table.speed_rad_s[i]) * 30 / np.pi:.0f} rpm, {field} = {float(table[field][j]):g}"
            for i, j in zip(*np.nonzero(off))]


def unsettled_points(table) -> list[str]:
    """The points whose last cycle had not settled, by speed and load (empty when all had)."""
    field = table.attrs["load"]
    change = np.asarray(table["cycle_change_ratio"])
    return [f"{float(table.speed_rad_s[i]) * 30 / np.pi:.0f} rpm, {field} = {float(table[field][j]):g}"
            for i, j in zip(*np.nonzero(~(change < cc.SETTLED_CHANGE_RATIO)))]


def motoring_torque_nm(chosen: CylinderPreset, speeds_rad_s, steps_per_cycle: int = 720):
    """The engine's brake torque with no fuel at each speed, at the preset's lowest load (a
    premixed engine's throttle closed as far as its conditions' intake pressure, no fuel): the
    motoring curve of a mapped engine (friction and pumping, negative)."""
    speeds = np.asarray(speeds_rad_s, float)
    base = chosen.conditions
    unfuelled = dict(lambda_ratio=jnp.full(speeds.shape, NO_FUEL_LAMBDA_RATIO)) if chosen.model.premixed else dict(
        fuel_per_cycle_kg=jnp.zeros(speeds.shape))
    conditions = jax.tree.map(lambda v: jnp.full(speeds.shape, v), base)
    conditions = dataclasses.replace(conditions, speed_rad_s=jnp.asarray(speeds), **unfuelled)
    figures = _points(chosen.model, chosen.params, conditions, 0.0, steps_per_cycle, False)
    displaced = float(cc.displaced_volume_m3(chosen.params)) * chosen.cylinder_count
    return np.asarray(figures["bmep_pa"]) * displaced / CYCLE_ANGLE_RAD


#: λ of a premixed charge without fuel (1e9: a nanogram of fuel in a kilogram of air)
NO_FUEL_LAMBDA_RATIO = 1e9


def mapped_engine_parameters(table, motoring_nm, torques_nm) -> dict:
    """The ``engine`` parameters of a vehicle's map-based engine from a map: its speeds, full-load
    torque (the highest load's brake torque at each speed), the motoring torque given, and the fuel
    flow over speed × ``torques_nm`` (:func:`enginelab.analysis.engine_maps.fuel_map_over_torque`)."""
    from .engine_maps import fuel_map_over_torque

    speeds = np.asarray(table.speed_rad_s, float)
    torque, fuel = np.asarray(table["brake_torque_nm"]), np.asarray(table["fuel_flow_kg_s"])
    # each speed's line of torque against fuel, from no fuel (the motoring torque) up
    rows = {"brake_torque_nm": np.column_stack([motoring_nm, torque]),
            "fuel_flow_kg_s": np.column_stack([np.zeros_like(motoring_nm), fuel])}
    return {"curve_speed_rad_s": speeds.tolist(), "full_load_torque_nm": torque[:, -1].tolist(),
            "motoring_torque_nm": np.asarray(motoring_nm).tolist(), "map_speed_rad_s": speeds.tolist(),
            "map_torque_nm": np.asarray(torques_nm, float).tolist(),
            "map_fuel_flow_kg_s": fuel_map_over_torque(rows, torques_nm).tolist()}
