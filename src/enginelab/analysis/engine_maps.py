"""Steady maps of a dynamic engine model: the engine on a dynamometer at every speed and pedal of
a grid, run as one batch until it settles, gives its brake torque and fuel flow there, and from
them the fuel map over speed and torque that a mapped engine reads (Luo et al. section 2: maps
measured at steady state feeding a dynamic model)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, Problem
from ..presets import Preset, on_dynamometer
from .engine_runs import SETTLED_DRIFT_PER_S, drift_per_s

#: the windows a map point's drift is measured over (the last two of its run) and its output step, s
DRIFT_WINDOW_S = 1.0


def steady_map(chosen: Preset, speeds_rad_s, pedals_frac, pedal: str, duration_s: float = 50.0,
               step_s: float = 1e-3):
    """Brake torque and fuel flow of the engine preset ``chosen`` at each speed (rows) and value of
    its pedal input ``pedal`` (columns), each held for ``duration_s`` from the preset's initial
    state, as an ``xarray.Dataset``. A point that has not settled by the engine runs' rule (speed,
    torque and manifold pressure each drifting by less than
    :data:`~enginelab.analysis.engine_runs.SETTLED_DRIFT_PER_S` of their value per second, from the
    window before the last :data:`DRIFT_WINDOW_S` to the last: :func:`~enginelab.analysis.
    engine_runs.drift_per_s`) is refused, naming it."""
    import xarray as xr

    from ..core.simulation import Simulation

    speeds, pedals = np.asarray(speeds_rad_s, dtype=float), np.asarray(pedals_frac, dtype=float)
    bench = on_dynamometer(chosen, float(speeds[0]))
    if pedal not in bench.system.inputs:
        raise ParameterError(Problem("pedal", pedal, f"must be an input of {chosen.name}: "
                                     f"{', '.join(bench.system.inputs)}"))
    grid_speed, grid_pedal = np.meshgrid(speeds, pedals, indexing="ij")
    simulation = Simulation(bench.system, step_s, duration_s, output_step_s=DRIFT_WINDOW_S)
    result = simulation.run_batch(bench.params, {**bench.operating_point,
                                                 "dynamometer.set_speed_rad_s": grid_speed.reshape(-1, 1),
                                                 pedal: grid_pedal.reshape(-1, 1)})
    torque = np.asarray(result[chosen.signals["torque"]])
    drift = drift_per_s(result, bench.signals, DRIFT_WINDOW_S)
    if (unsettled := ~(np.maximum.reduce(list(drift.values())) < SETTLED_DRIFT_PER_S)).any():  # NaN: unsettled
        first = int(np.flatnonzero(unsettled)[0])
        worst = max(drift, key=lambda key: np.nan_to_num(drift[key][first], nan=np.inf))
        raise ParameterError(Problem("duration_s", duration_s, f"too short: at {grid_speed.flat[first]:.1f} rad/s "
                                     f"and {pedal} = {grid_pedal.flat[first]:g} the {worst.replace('_', ' ')} "
                                     f"still changes by {drift[worst][first]:.2%} per second (settled is under "
                                     f"{SETTLED_DRIFT_PER_S:.2%}; {int(unsettled.sum())} points unsettled)"))
    shape = grid_speed.shape
    return xr.Dataset({"brake_torque_nm": (("speed_rad_s", "pedal_frac"), torque[:, -1].reshape(shape)),
                       "fuel_flow_kg_s": (("speed_rad_s", "pedal_frac"),
                                          np.asarray(result[chosen.signals["fuel_flow"]])[:, -1].reshape(shape))},
                      coords={"speed_rad_s": speeds, "pedal_frac": pedals},
                      attrs={"engine": chosen.name, "pedal": pedal, "duration_s": duration_s, "step_s": step_s})


def fuel_map_over_torque(table, torques_nm) -> np.ndarray:
    """The fuel flow of a :func:`steady_map` at each of its speeds (rows) and each brake torque of
    ``torques_nm`` (columns): along each speed's line of torque against fuel (pedals that give
    the same torque, held by a limiter, counted once), none below its
    lowest torque (the fuel cut), and extended in a straight line above its highest (so that
    the map's bilinear interpolation stays right up to the full-load torque)."""
    torques = np.asarray(torques_nm, dtype=float)
    rows = []
    for torque, fuel in zip(np.asarray(table["brake_torque_nm"]), np.asarray(table["fuel_flow_kg_s"])):
        torque, first = np.unique(np.round(torque, 9), return_index=True)  # smoke-limited pedals repeat a point
        fuel = fuel[first]
        slope = (fuel[-1] - fuel[-2]) / (torque[-1] - torque[-2])
        above = fuel[-1] + slope * (torques - torque[-1])
        rows.append(np.where(torques < torque[0], 0.0, np.where(torques > torque[-1], above,
                                                                 np.interp(torques, torque, fuel))))
    return np.asarray(rows)
