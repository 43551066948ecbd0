"""The tracked vehicle with the mean-value turbo-diesel (luo-tracked-vehicle): its torque curves
are the engine's steady torques, and its 0-32 km/h pull shows Luo et al.'s effects of the turbo
rotor's inertia and of the intake air's temperature (section 4.1, Figures 7-12)."""

import numpy as np
import pytest

from enginelab import drives, presets
from enginelab.simulation import Simulation


@pytest.fixture(scope="module")
def tracked():
    return presets.vehicle("luo-tracked-vehicle")


@pytest.fixture(scope="module")
def pull(tracked):
    """The wide-open-throttle pull with some of the vehicle's parameters changed (one compilation)."""
    def run(**changes):
        return drives.run_forward(tracked, drives.wide_open_throttle(),
                                  tracked.system.params_from_dict(changes, base=tracked.params))
    return run


@pytest.fixture(scope="module")
def standard(pull):
    return pull()


def test_the_torque_curves_are_the_engine_presets_steady_torques(tracked):
    """The curves the controller reads (the vehicle file's) against the engine preset on a
    dynamometer at zero and full pedal, 25 s at each speed: a change of the engine that leaves
    the curves behind fails here."""
    curves = tracked.params["engine"]
    engine = presets.on_dynamometer(presets.preset("turbo-diesel-bf6m1015"), 1000.0)
    speeds = np.repeat(np.asarray(curves.curve_speed_rad_s), 2)
    pedals = np.tile([0.0, 1.0], len(curves.curve_speed_rad_s))
    simulation = Simulation(engine.system, 1e-3, 25.0, output_step_s=25.0)
    result = simulation.run_batch(engine.params, {"dynamometer.set_speed_rad_s": speeds[:, None],
                                                  "fueling.pedal_frac": pedals[:, None]})
    torque = np.asarray(result["combustion.torque_nm"])[:, -1].reshape(-1, 2)
    np.testing.assert_allclose(torque[:, 0], curves.motoring_torque_nm, atol=0.5)
    np.testing.assert_allclose(torque[:, 1], curves.full_load_torque_nm, rtol=2e-3)


def test_the_pull_reaches_32_km_h_with_its_turbo_lagging_and_the_audit_closes(standard):
    """At launch the boost is low and the smoke limiter holds the torque well under the full-load
    curve (the turbo lag of Luo et al. Figure 7); the energy audit closes within 0.5 %."""
    c = standard.columns
    assert 4.0 < standard.kpis["time_0_32_km_h_s"] < 12.0
    assert not any("stalled" in w or "over-sped" in w for w in standard.warnings)
    launch = (c["time_s"] > 1.0) & (c["speed_m_s"] < 2.0)
    assert np.all(c["engine_torque_nm"][launch] < 1000.0)  # full load at those speeds is 1100-1420 N·m
    assert c["engine_torque_nm"].max() > 1350.0  # and it reaches it once the boost is up
    assert np.all(c["engine_speed_rad_s"] > 550 * np.pi / 30)
    assert abs(standard.audit["unaccounted_j"]) < 5e-3 * standard.audit["fuel_energy_j"]


def test_a_lighter_turbo_rotor_reaches_32_km_h_sooner(pull, standard):
    """Luo et al. Figure 8: 0.0005 kg·m² against the original 0.00085 kg·m²."""
    lighter = pull(**{"turbo.inertia_kg_m2": 0.0005})
    original = standard.kpis["time_0_32_km_h_s"]
    assert lighter.kpis["time_0_32_km_h_s"] < original - 0.3


def test_hotter_intake_air_slows_the_pull(pull):
    """Luo et al. Figure 11: intake air at 370 K against 330 K (an ideal intercooler, ε = 1, sets
    the charge air to its coolant's temperature)."""
    def time_to_32_s(temperature_k):
        run = pull(**{"intercooler.effectiveness_eff": 1.0, "intercooler.coolant_temperature_k": temperature_k})
        return run.kpis["time_0_32_km_h_s"]
    assert time_to_32_s(370.0) > time_to_32_s(330.0) + 0.5
