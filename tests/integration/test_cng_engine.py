"""CNG-converted engine (cng-4hf1, after Arifin et al.): backflow as a disturbance of the λ loop,
regulator-fed gas injection, steady mass balance."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.core.simulation import Simulation

SPEED = 2000 * np.pi / 30


@pytest.fixture(scope="module")
def bench():
    engine = presets.on_dynamometer(presets.load("cng-4hf1"), SPEED)
    return Simulation(engine.system, 1e-3, 6.0), engine


def _inputs(pedal_deg=20.0):
    return {"idle.pedal_angle_rad": np.radians(pedal_deg), "dynamometer.set_speed_rad_s": SPEED}


def test_preset_states_its_source(bench):
    _, engine = bench
    assert engine.metadata["illustrative"] is True and "Arifin" in engine.metadata["source"]
    assert engine.params["air"].displacement_m3 == pytest.approx(4.3e-3)
    assert engine.params["gas_injectors"].regulator_offset_pa == pytest.approx(4e5)  # 3-5 bar above p_m


def test_backflow_enriches_the_open_loop_mixture_and_the_lambda_loop_corrects_it(bench):
    """The ECU meters gas for its own speed-density estimate of the air (η̂_v = 0.83 against the
    engine's 0.85 at its peak); backflow returns φ ζ_f ṁ_a²/(ṁ_a + ṁ_g) of the inducted air to the
    manifold, so open loop λ = (trapped/inducted air) · η_v/η̂_v; the PI loop brings λ back to 1."""
    simulation, engine = bench
    open_loop = {**engine.params, "ecu": engine.params["ecu"].replace(proportional_gain_ratio=0.0)}
    free = simulation.run(open_loop, _inputs()).final()
    trapped_share = free["backflow.trapped_air_kg_s"] / free["air.air_flow_kg_s"]
    estimate_error = free["air.volumetric_eff"] / free["air_estimate.volumetric_eff"]
    assert 0.9 < trapped_share < 0.99 and estimate_error == pytest.approx(0.85 / 0.83, rel=1e-12)
    assert free["combustion.lambda_ratio"] == pytest.approx(trapped_share * estimate_error, rel=2e-3)
    closed = simulation.run(engine.params, _inputs()).final()
    assert closed["combustion.lambda_ratio"] == pytest.approx(1.0, abs=3e-3)
    no_backflow = {**open_loop, "backflow": engine.params["backflow"].replace(backflow_frac=0.0)}
    assert simulation.run(no_backflow, _inputs()).final()["combustion.lambda_ratio"] == pytest.approx(
        estimate_error, rel=1e-3)


def test_steady_state_throttle_flow_equals_trapped_air(bench):
    simulation, engine = bench
    final = simulation.run(engine.params, _inputs(15.0)).final()
    assert final["throttle.mass_flow_kg_s"] == pytest.approx(final["backflow.trapped_air_kg_s"], rel=1e-6)


def test_choked_gas_injector_does_not_feel_the_manifold_pressure():
    """At a fixed regulator pressure (4.5 bar) the choked nozzle's flow does not depend on the
    manifold pressure; Arifin's eq. 47 makes it fall by 8 % from 0.3 to 0.9 bar."""
    from enginelab.components.gas import GasInjectorsParams, open_flow_kg_s

    fixed_regulator = GasInjectorsParams()
    low, high = (float(open_flow_kg_s(fixed_regulator.replace(regulator_offset_pa=4.5e5 - p), p))
                 for p in (0.3e5, 0.9e5))
    assert low == pytest.approx(high, rel=1e-12)  # regulator at 4.5 bar absolute both times
    incompressible = fixed_regulator.replace(choked_frac=0.0)
    low47, high47 = (float(open_flow_kg_s(incompressible.replace(regulator_offset_pa=4.5e5 - p), p))
                     for p in (0.3e5, 0.9e5))
    assert low47 / high47 == pytest.approx(np.sqrt(4.2 / 3.6), rel=1e-12)
