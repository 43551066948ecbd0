"""An ECU uses only what its sensors measure: the manifold pressure and temperature, the speed, the
λ sensor's reading, the throttle's position and its own commands and external inputs (battery
voltage, coolant temperature) — never a flow or a fraction inside the engine. It estimates the air
with its own speed-density calibration (Kiencke & Nielsen eq. 3.37) and the EGR with its own model
of its valve; the λ loop corrects what the estimates get wrong."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.core.simulation import Simulation
from enginelab.core.system import System

#: the engines' signals an ECU has a sensor for
MEASURED = {"manifold.pressure_pa", "manifold.temperature_k", "crankshaft.speed_rad_s", "dynamometer.speed_rad_s",
            "lambda_sensor.measured_lambda_ratio", "idle.throttle_angle_rad"}
#: the ECU's own models (its calibration), which read what it measures
ECU_MODELS = ("ecu", "air_estimate", "ecu_egr")


def _unmeasured_signals_read(system: System, name: str = "ecu") -> list[str]:
    """The engine-internal signals the ECU reads, directly or through its own models."""
    read = []
    for signal in (f"{name}.{i}" for i in system.components[name].inputs):
        source = system.connections.get(signal, signal)
        if source in system.inputs or source in MEASURED:
            continue
        part = source.split(".")[0]
        read += _unmeasured_signals_read(system, part) if part in ECU_MODELS else [f"{signal} <- {source}"]
    return read


@pytest.mark.parametrize("name", ["si-2l", "si-2l-egr", "cng-4hf1", "idle-4"])
def test_the_ecu_reads_only_what_its_sensors_measure(name):
    system = presets.load(name).system
    assert _unmeasured_signals_read(system) == []
    bench = presets.on_dynamometer(presets.load(name), 2000 * np.pi / 30).system
    assert _unmeasured_signals_read(bench) == []


@pytest.mark.parametrize(("name", "true_flow"), [("cng-4hf1", "air.air_flow_kg_s"), ("idle-4", "air.air_flow_kg_s"),
                                                 ("si-2l-egr", "dilution.fresh_air_flow_kg_s")])
def test_an_ecu_wired_to_the_true_air_flow_is_found(name, true_flow):
    engine = presets.load(name).system
    cheating = System(list(engine.components.values()), {**engine.connections, "ecu.air_flow_kg_s": true_flow},
                      engine.inputs, engine.name)
    assert _unmeasured_signals_read(cheating) == [f"ecu.air_flow_kg_s <- {true_flow}"]


def test_a_wrong_volumetric_efficiency_shows_open_loop_and_the_lambda_loop_removes_it():
    """cng-4hf1 at 2000 rpm with the ECU's η̂_v 10 % over the engine's η_v: open loop it meters gas
    for 10 % more air than there is, λ = (trapped/inducted air)/1.1. Closed loop the PI
    correction's integral leaves no steady error; the loop's slowest mode decays with
    T_i (1 + k_p)/k_p ≈ 1.3 s (k_p = 0.3, T_i = 0.3 s) from the 14 % error, so that after 6 s λ is
    within 2e-3 of 1 and the correction is the estimate's error, 1/1.1 (with the backflow's share)."""
    speed = 2000 * np.pi / 30
    engine = presets.on_dynamometer(presets.load("cng-4hf1"), speed)
    wrong = {**engine.params, "air_estimate": engine.params["air_estimate"].replace(
        peak_volumetric_eff=1.1 * engine.params["air"].peak_volumetric_eff)}
    simulation, inputs = Simulation(engine.system, 1e-3, 6.0), {"idle.pedal_angle_rad": np.radians(20.0),
                                                                  "dynamometer.set_speed_rad_s": speed}
    open_loop = {**wrong, "ecu": wrong["ecu"].replace(proportional_gain_ratio=0.0)}
    free = simulation.run(open_loop, inputs).final()
    trapped_share = free["backflow.trapped_air_kg_s"] / free["air.air_flow_kg_s"]
    assert free["combustion.lambda_ratio"] == pytest.approx(trapped_share / 1.1, rel=2e-3)
    closed = simulation.run(wrong, inputs).final()
    assert closed["combustion.lambda_ratio"] == pytest.approx(1.0, abs=2e-3)
    assert closed["ecu.correction_ratio"] == pytest.approx(trapped_share / 1.1, rel=3e-3)
