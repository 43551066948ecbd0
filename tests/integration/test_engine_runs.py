"""An engine run as the command line makes it: the stall located and reported, and only figures a
running engine can have."""

import numpy as np
import pytest

from enginelab import presets, scenarios
from enginelab.analysis.engine_runs import SETTLED_DRIFT_PER_S, drift_per_s, engine_kpis, run_engine, stall_time_s
from enginelab.components.crankshaft import Crankshaft
from enginelab.core.results import Result
from enginelab.core.simulation import Simulation
from enginelab.errors import WiringError

SIGNALS = {"speed": "speed", "torque": "torque", "air_flow": "air", "fuel_flow": "fuel", "manifold_pressure": "p"}


def _steady(speed, torque, air, fuel):
    time_s = np.linspace(0.0, 1.0, 11)
    values = {"speed": speed, "torque": torque, "air": air, "fuel": fuel, "p": 0.5e5}
    return Result(time_s, {k: np.full(time_s.shape, float(v)) for k, v in values.items()}, {})


def test_a_load_the_engine_cannot_carry_stalls_it_at_the_located_crossing():
    """Crossley & Cook's engine under its load step: the speed falls through the stall speed (30 rad/s)
    at the time the run without the event crosses it too (linear between its steps), then stays 0."""
    chosen = presets.load("crossley-cook")
    plan = scenarios.built_in("load-step", chosen.operating_point)
    run = run_engine(chosen, plan, chosen.params)
    free = Simulation(chosen.system, plan.step_s, plan.duration_s).run(
        chosen.params, plan.input_arrays(Simulation(chosen.system, plan.step_s, plan.duration_s).time_s))
    speed, stall = free["crankshaft.speed_rad_s"], chosen.params["crankshaft"].stall_speed_rad_s
    k = np.flatnonzero(speed < stall)[0]
    crossing = np.interp(stall, [speed[k], speed[k - 1]], [free.time_s[k], free.time_s[k - 1]])
    assert stall_time_s(run) == pytest.approx(crossing, abs=1e-4)
    after = run.time_s > stall_time_s(run)
    assert np.all(run["crankshaft.speed_rad_s"][after] == 0.0)
    assert np.all(run["crankshaft.speed_rad_s"] >= 0.0)
    assert set(run.kpis) == {"manifold_pressure_pa"}  # no figure of a running engine
    load = run["crankshaft.load_torque_nm"]  # the scenario's input goes with the signals
    assert load[0] == chosen.operating_point["crankshaft.load_torque_nm"] and load[-1] == load[0] + 20.0
    assert "stalled at t = " in run.absent["bsfc_kg_j"] and run.warnings[0].startswith("the engine stalled at t = ")
    assert np.all(run["ports.mass_flow_kg_s"] >= 0.0)  # a stopped engine pumps no air backwards
    assert run["manifold.pressure_pa"][-1] == pytest.approx(1e5, rel=1e-4)  # it fills to ambient, no more


def test_no_lambda_is_given_while_the_fuel_is_cut_off():
    """The wall film still evaporates into the exhaust, so the λ of the flows (here 20) is not a
    mixture the engine burns."""
    time_s = np.linspace(0.0, 1.0, 11)
    values = {"speed": 300.0, "torque": -20.0, "air": 5e-3, "fuel": 1.7e-5, "p": 0.1e5, "cut": 1.0}
    cut = Result(time_s, {k: np.full(time_s.shape, v) for k, v in values.items()}, {})
    kpis, absent = engine_kpis(cut, {**SIGNALS, "fuel_cut": "cut"}, 14.7)
    assert "lambda_ratio" not in kpis and "the fuel is cut off" in absent["lambda_ratio"]
    assert "lambda_ratio" in engine_kpis(cut, SIGNALS, 14.7)[0]  # without the cut-off signal: λ = 20


def test_a_steady_run_starts_where_the_engine_has_settled():
    """turbo-diesel's steady point still drifts at 6 s (its speed finds the load slowly): asked to
    settle, the engine runs on in 6 s runs, each from where the last ended, until the drift is under
    1e-4 per second, and the run starts there: steady throughout, carrying its load (brake torque
    = load torque, which the drift criterion does not test) thousands of times closer."""
    chosen = presets.load("turbo-diesel-bf6m1015")
    plan = scenarios.built_in("steady", chosen.operating_point, 6.0)
    first = run_engine(chosen, plan, chosen.params)
    assert first.settling is None
    assert max(drift_per_s(first, chosen.signals, 0.5).values()) > SETTLED_DRIFT_PER_S
    run = run_engine(chosen, plan, chosen.params, settle=True)
    assert run.settling.settled and max(run.settling.change.values()) < SETTLED_DRIFT_PER_S
    assert run.settling.after_s in (12.0, 18.0, 24.0) and run.time_s[-1] == pytest.approx(6.0)
    both = first.replace(signals={name: np.stack([first[name], run[name]]) for name in chosen.signals.values()})
    batch = drift_per_s(both, chosen.signals, 0.5)  # a batch's drift: each member's own
    for member, single in enumerate((first, run)):
        assert {k: v[member] for k, v in batch.items()} == pytest.approx(drift_per_s(single, chosen.signals, 0.5))
    speed = run["crankshaft.speed_rad_s"]
    assert np.ptp(speed) < 1e-3 * speed[-1]  # steady from the start
    assert abs(run.kpis["torque_nm"] - 600.0) < 2e-4 * abs(first.kpis["torque_nm"] - 600.0)


def test_a_transient_starts_from_the_steady_state_of_its_first_inputs():
    """si-2l's tip-in: before the step at 1 s the engine holds its speed, where a run from the
    preset's initial state (1500 rpm) would still be speeding up towards 2400 rpm."""
    chosen = presets.load("si-2l")
    plan = scenarios.built_in("tip-in", chosen.operating_point, 2.0)
    run = run_engine(chosen, plan, chosen.params, settle=True)
    before = run["crankshaft.speed_rad_s"][np.asarray(run.time_s) < 1.0]
    assert run.settling.settled and np.ptp(before) < 1e-3 * before[-1]
    assert before[0] * 30 / np.pi > 2300.0
    assert run["crankshaft.speed_rad_s"][-1] > 1.1 * before[-1]  # and the tip-in speeds it up


def test_a_run_that_cannot_settle_in_time_says_so():
    chosen = presets.load("turbo-diesel-bf6m1015")
    heavy = chosen.system.params_from_dict({"crankshaft": {"inertia_kg_m2": 300.0}}, base=chosen.params)
    run = run_engine(chosen, scenarios.built_in("steady", chosen.operating_point, 1.0), heavy, settle=True)
    assert run.settling.settled is False and run.settling.after_s == pytest.approx(100.0)  # 100 runs of 1 s
    assert run.settling.change["speed"] > SETTLED_DRIFT_PER_S


def test_a_run_that_does_not_stall_keeps_the_presets_system():
    chosen = presets.load("si-2l")
    run = run_engine(chosen, scenarios.built_in("steady", chosen.operating_point, 2.0), chosen.params)
    assert stall_time_s(run) is None and not run.absent
    assert "crankshaft.stalled_frac" not in run.signals
    assert run.kpis["bsfc_kg_j"] == pytest.approx(run.kpis["fuel_flow_kg_s"] / run.kpis["power_w"], rel=1e-12)


@pytest.mark.parametrize("speed, torque, air, fuel, missing, reason", [
    (200.0, -10.0, 5e-3, 0.0, {"lambda_ratio", "bsfc_kg_j"}, "no fuel is burnt"),   # motored, fuel cut off
    (200.0, -10.0, 5e-3, 1e-4, {"bsfc_kg_j"}, "no brake power"),                    # fired, but motored
    (-50.0, 10.0, 5e-3, 3e-4, {"speed_rad_s", "power_w", "bsfc_kg_j"}, "does not turn forwards"),
    (200.0, 10.0, -1e-4, 3e-4, {"air_flow_kg_s", "lambda_ratio"}, "back flow"),
    (200.0, 10.0, 5e-3, 1e-2, {"lambda_ratio"}, "outside 0.3-30"),                  # λ = 0.034
    (200.0, 10.0, 5e-3, -1e-4, {"fuel_flow_kg_s", "lambda_ratio", "bsfc_kg_j"}, "negative fuel flow"),
])
def test_figures_an_engine_cannot_have_are_absent_with_a_reason(speed, torque, air, fuel, missing, reason):
    kpis, absent = engine_kpis(_steady(speed, torque, air, fuel), SIGNALS, 14.7)
    assert set(absent) == missing and not missing & set(kpis)
    assert any(reason in text for text in absent.values())
    assert all(np.isfinite(v) for v in kpis.values())


def test_a_running_engine_has_every_figure():
    kpis, absent = engine_kpis(_steady(200.0, 50.0, 7.35e-3, 5e-4), SIGNALS, 14.7)
    assert not absent
    assert kpis["lambda_ratio"] == pytest.approx(1.0) and kpis["power_w"] == pytest.approx(1e4)
    assert kpis["bsfc_kg_j"] == pytest.approx(5e-8)  # 180 g/kWh


def test_replacing_a_component_needs_one_of_that_name():
    system = presets.load("crossley-cook").system
    stalling = system.replaced(Crankshaft("crankshaft", stall=True))
    assert set(stalling.events) - set(system.events) == {"crankshaft.stall"}
    assert stalling.connections == system.connections and stalling.inputs == system.inputs
    with pytest.raises(WiringError, match="no component named 'shaft'"):
        system.replaced(Crankshaft("shaft"))


def test_an_engine_that_slows_to_a_stall_under_a_load_stalls_instead_of_diverging():
    """si-2l under 200 N·m: without the stall its equations run past it and the manifold pressure
    diverges at 2.9 s; with it the engine stops at 1.30 s."""
    chosen = presets.load("si-2l")
    plan = scenarios.from_mapping({"duration_s": 4.0, "inputs": {"crankshaft.load_torque_nm": [[0.0, 40.0],
                                                                                               [1.0, 200.0]]}},
                                  chosen.operating_point, "heavy load")
    run = run_engine(chosen, plan, chosen.params)
    assert stall_time_s(run) == pytest.approx(1.295, abs=2e-3)
    assert np.all(np.isfinite(run["manifold.pressure_pa"]))
