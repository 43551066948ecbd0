"""An engine preset through a scenario, as the command line runs it: a stall located and reported,
and only the key figures that a running engine can have.

A preset's crankshaft is built without the stall event, whose event-locating steps make a run
compile two to three times longer (docs/models/simulation.md). A run whose speed falls through
the crankshaft's stall speed is therefore run again with ``Crankshaft(stall=True)``: the shaft then
stops at the located crossing, instead of being driven backwards by equations made for a running
engine, and the run says when it stalled. Only runs that stall pay for the event. A run that
diverged is run again too: if the engine slowed down to its stall speed and stalled, the divergence
was that of equations run past the stall, and the stall is the result.

A run asked to settle (the built-in scenarios) first runs at the scenario's first inputs, again and
again from where it ended, until its key signals no longer drift (or :data:`LONGEST_SETTLING_S`
have passed), and starts from there; it says whether the engine settled."""

from __future__ import annotations

import functools
import math

import numpy as np

from ..components.crankshaft import Crankshaft
from ..core import settling
from ..core.results import Result
from ..core.settling import Settling
from ..core.simulation import Simulation
from ..errors import SimulationError
from ..physics.fuels import fuel
from ..scenarios import Scenario

#: λ outside this window is not a mixture an engine burns (a figure there is reported absent)
PLAUSIBLE_LAMBDA_RATIO = (0.3, 30.0)
#: a run has settled when speed, torque and manifold pressure each drift by less than this share
#: of their value per second (the change of their mean from one window to the next)
SETTLED_DRIFT_PER_S = 1e-4
#: the longest a run asked to settle is run
LONGEST_SETTLING_S = 100.0
#: the key signals whose drift says whether a run has settled
DRIFTING = ("speed", "torque", "manifold_pressure")


def run_engine(chosen, plan: Scenario, params, method: str = "rk4", window_s: float = 0.5,
               settle: bool = False, progress=None) -> Result:
    """``chosen`` (a :class:`~enginelab.presets.Preset`) with ``params`` through ``plan``: the run's
    Result, with the scenario's inputs among its signals and its key figures (SI units, averaged
    over the last ``window_s``), each either in ``kpis`` or, with the reason it cannot be given, in
    ``absent``; a stall (:func:`stall_time_s`) among its warnings. With
    ``settle``, the engine first settles at the plan's first input values (runs of the plan's
    length, each from where the last ended, until the drift is under :data:`SETTLED_DRIFT_PER_S`
    or :data:`LONGEST_SETTLING_S` have passed), and the plan starts from there: a steady run is
    then steady throughout, a tip-in starts from equilibrium, and the Result's ``settling`` says
    how it settled (the drift per second of speed, torque and manifold pressure its ``change``).
    ``progress(plan, share)`` hears how far each run has come (see ``Simulation.run``)."""
    simulations = {}
    report = None if progress is None else functools.partial(progress, plan)

    def simulation(system) -> Simulation:  # one per system: a continued run reuses its compilation
        if system not in simulations:
            simulations[system] = Simulation(system, plan.step_s, plan.duration_s, method=method)
        return simulations[system]
    start, settling = (_settled_state(chosen, plan, params, window_s, simulation, report) if settle else
                       (None, None))
    return _run_engine(chosen, plan, params, window_s, simulation, start, report).replace(settling=settling)


def _settled_state(chosen, plan: Scenario, params, window_s: float, simulation,
                   progress=None) -> tuple[dict | None, Settling]:
    """The states (continuous and discrete) where the engine settles at the plan's first input
    values, or None if it stalls or diverges there, with how it settled."""
    system = chosen.system
    run = simulation(system)
    first = {name: schedule[0][1] for name, schedule in plan.schedules.items()}
    inputs = {name: np.full(run.time_s.shape, value) for name, value in first.items()}
    state = {**system.initial_state(params), **system.initial_discrete_state(params)}  # the keys of every run
    stall = params["crankshaft"].stall_speed_rad_s if "crankshaft" in system.components else -math.inf
    elapsed = 0.0
    while True:
        try:
            result = run.run(params, inputs, initial_state=state, progress=progress)
        except SimulationError:
            return None, Settling(False, elapsed + plan.duration_s, change={key: math.inf for key in DRIFTING})
        elapsed += plan.duration_s
        drift = drift_per_s(result, chosen.signals, min(window_s, plan.duration_s / 2.0))  # two windows a run
        if np.min(result[chosen.signals["speed"]]) < stall:
            return None, Settling(False, elapsed, change=drift)
        final = result.final()
        state = {name: final[name] for name in state}
        settled = max(drift.values()) < SETTLED_DRIFT_PER_S
        if settled or elapsed >= LONGEST_SETTLING_S:
            return state, Settling(settled, elapsed, change=drift)


def drift_per_s(result: Result, signals: dict[str, str], window_s: float) -> dict:
    """How fast speed, torque and manifold pressure still change at the end of a run: the change of
    their mean from the window before the last ``window_s`` to the last (the core's rule,
    :func:`~enginelab.core.settling.change_ratio`, over the two means), as a share of their value
    per second (of at least 1 % of its largest value in the run, for a signal near zero). A float
    each for a run, an array (one per member) for a batch's Result."""
    time_s = np.asarray(result.time_s)
    last = time_s > time_s[-1] - window_s
    before = (time_s > time_s[-1] - 2.0 * window_s) & ~last
    values = {key: np.asarray(result[signals[key]]) for key in DRIFTING}
    if not before.any():
        return {key: np.full(v.shape[:-1], math.inf) if v.ndim > 1 else math.inf for key, v in values.items()}
    means = {key: np.stack([v[..., before].mean(axis=-1), v[..., last].mean(axis=-1)], axis=-1)
             for key, v in values.items()}
    scale = {key: np.maximum(np.maximum(np.abs(means[key][..., -1]), 0.01 * np.max(np.abs(values[key]), axis=-1)),
                             1e-300) for key in DRIFTING}
    ratios = {key: np.asarray(ratio) / window_s for key, ratio in settling.change_ratio(means, scale).items()}
    return {key: float(r) if r.ndim == 0 else r for key, r in ratios.items()}


def _run_engine(chosen, plan: Scenario, params, window_s: float, simulation, start: dict | None,
                progress=None) -> Result:
    def run(system):
        known = system.states + system.discrete_states
        initial = None if start is None else {k: v for k, v in start.items() if k in known}
        return simulation(system).run(params, inputs=plan.input_arrays(simulation(system).time_s),
                                      initial_state=initial, progress=progress)
    shaft = chosen.system.components.get("crankshaft")
    can_stall = isinstance(shaft, Crankshaft) and not shaft.events
    try:
        result = run(chosen.system)
    except SimulationError as error:  # perhaps the equations of a running engine driven past a stall
        if not can_stall:
            raise
        result = _stalled_smoothly(run, chosen.system, params, error)
    else:
        if can_stall and np.min(result["crankshaft.speed_rad_s"]) < params["crankshaft"].stall_speed_rad_s:
            result = run(chosen.system.replaced(Crankshaft("crankshaft", stall=True)))
    stalled_at_s = stall_time_s(result)
    inputs = plan.input_arrays(np.asarray(result.time_s))  # the scenario's inputs go with the run's signals
    result = result.replace(signals={**inputs, **result.signals})
    # λ with the L_st the model burns at: its combustion's, or (where that has none) the preset fuel's
    afr = getattr(params.get("combustion"), "stoichiometric_afr_ratio", fuel(chosen.fuel).stoichiometric_afr_ratio)
    kpis, absent = engine_kpis(result, chosen.signals, float(afr), window_s, stalled_at_s)
    stall = () if stalled_at_s is None else (f"the engine stalled at t = {stalled_at_s:.4f} s",)
    return result.replace(kpis=kpis, absent=absent, warnings=stall)


def stall_time_s(result: Result) -> float | None:
    """The located time at which the speed of an engine run fell through the crankshaft's stall
    speed, or None if it did not stall."""
    stalled = result.signals.get("crankshaft.stalled_frac")
    return float(result["crankshaft.stall_time_s"][-1]) if stalled is not None and stalled[-1] > 0.5 else None


def _stalled_smoothly(run, system, params, error: SimulationError) -> Result:
    """The run with the stall event, if the engine stalled in it after slowing down to the stall
    speed (its speed before the stall within twice the stall speed); otherwise ``error`` stands: a
    speed falling through the stall speed from far above within one step is an unstable step."""
    try:
        result = run(system.replaced(Crankshaft("crankshaft", stall=True)))
    except SimulationError:
        raise error from None
    stalled_at_s = stall_time_s(result)
    if stalled_at_s is None:
        raise error
    before = result["crankshaft.speed_rad_s"][np.asarray(result.time_s) < stalled_at_s]
    if before.size == 0 or before[-1] > 2.0 * params["crankshaft"].stall_speed_rad_s:
        raise error
    return result


def engine_kpis(result: Result, signals: dict[str, str], stoichiometric_afr_ratio: float, window_s: float = 0.5,
                stalled_at_s: float | None = None) -> tuple[dict[str, float], dict[str, str]]:
    """Speed, torque, power, λ, air and fuel flow, BSFC and manifold pressure averaged over the last
    ``window_s``, as ``(figures, absent)``: a figure an engine cannot have is not given but named
    in ``absent`` with the reason. BSFC = ṁ_f / P (Arifin eq. 88 with sfc = ṁ_g/P).

    ``signals`` maps "speed", "torque", "air_flow", "fuel_flow" and "manifold_pressure" to the
    model's dotted names, and "fuel_cut" (optional) to the ECU's fuel cut-off, during which no λ is
    given. A stalled engine has none of its running figures."""
    steady = result.mean_over_last(window_s)
    speed, torque = steady[signals["speed"]], steady[signals["torque"]]
    air, fuel_flow = steady[signals["air_flow"]], steady[signals["fuel_flow"]]
    figures = {"speed_rad_s": speed, "torque_nm": torque, "power_w": speed * torque, "air_flow_kg_s": air,
               "fuel_flow_kg_s": fuel_flow, "manifold_pressure_pa": steady[signals["manifold_pressure"]]}
    absent = {}
    if stalled_at_s is not None:
        absent = {name: f"the engine stalled at t = {stalled_at_s:.4f} s" for name in
                  ("speed_rad_s", "torque_nm", "power_w", "lambda_ratio", "air_flow_kg_s", "fuel_flow_kg_s",
                   "bsfc_kg_j")}
    else:
        for name, allowed, reason in (("speed_rad_s", speed > 0.0, "the shaft does not turn forwards"),
                                      ("air_flow_kg_s", air >= 0.0, "a net back flow out of the cylinders"),
                                      ("fuel_flow_kg_s", fuel_flow >= 0.0, "a negative fuel flow")):
            if not allowed:
                absent[name] = f"{reason} ({figures[name]:.4g} in SI units)"
        if "speed_rad_s" in absent:
            absent["power_w"] = absent["speed_rad_s"]
        cut = "fuel_cut" in signals and steady[signals["fuel_cut"]] > 0.0
        if cut or "air_flow_kg_s" in absent or "fuel_flow_kg_s" in absent or not fuel_flow > 0.0:
            absent["lambda_ratio"] = ("the fuel is cut off (only the wall film evaporates)" if cut
                                      else "no fuel is burnt (cut off)" if fuel_flow == 0.0
                                      else "the flows are not possible")
        else:
            lam = air / (fuel_flow * stoichiometric_afr_ratio)
            low, high = PLAUSIBLE_LAMBDA_RATIO
            if low <= lam <= high:
                figures["lambda_ratio"] = lam
            else:
                absent["lambda_ratio"] = f"λ = {lam:.4g} is outside {low:g}-{high:g}, no mixture an engine burns"
        power = figures["power_w"]
        if "power_w" in absent or "fuel_flow_kg_s" in absent or not power > 0.0:
            motored = "no brake power (the engine is motored or stopped)"
            absent["bsfc_kg_j"] = absent.get("power_w", absent.get("fuel_flow_kg_s", motored))
        else:
            figures["bsfc_kg_j"] = fuel_flow / power
    for name, value in figures.items():
        if name not in absent and not math.isfinite(value):
            absent[name] = "not finite"
    return {k: float(v) for k, v in figures.items() if k not in absent}, absent
