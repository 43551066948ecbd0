"""The tracked vehicle with the mean-value turbo-diesel (luo-tracked-vehicle): its torque curves
are the engine's steady torques, and its 0-32 km/h pull shows Luo et al.'s effects of the turbo
rotor's inertia and of the intake air's temperature (section 4.1, Figures 7-12)."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.analysis import drives, engine_maps
from enginelab.errors import ParameterError
from enginelab.scenarios.drive_cycles import DriveCycle


@pytest.fixture(scope="module")
def tracked():
    return presets.vehicle("luo-tracked-vehicle")


@pytest.fixture(scope="module")
def mapped():
    """The same vehicle with its mapped engine (``--engine map``)."""
    return presets.vehicle("luo-tracked-vehicle", "map")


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


def test_the_curves_and_the_fuel_map_are_the_engine_presets_steady_running(tracked, mapped):
    """The curves the controller reads and the mapped engine's fuel map (the vehicle file's)
    against the engine preset on a dynamometer, 50 s at each speed and pedal: a change of the
    engine that leaves them behind fails here."""
    curves = tracked.params["engine"]
    table = engine_maps.steady_map(presets.load("turbo-diesel-bf6m1015"), curves.curve_speed_rad_s,
                                   np.linspace(0.0, 1.0, 11), "fueling.pedal_frac")
    torque = np.asarray(table["brake_torque_nm"])
    np.testing.assert_allclose(torque[:, 0], curves.motoring_torque_nm, atol=0.06)  # the file's one decimal
    np.testing.assert_allclose(torque[:, -1], curves.full_load_torque_nm, atol=0.06)
    fuel_map = mapped.params["engine"]
    np.testing.assert_allclose(engine_maps.fuel_map_over_torque(table, fuel_map.map_torque_nm),
                               fuel_map.map_fuel_flow_kg_s, atol=6e-7)  # three decimals of g/s
    assert np.all(np.diff(torque, axis=1) >= -1e-9)  # more pedal, never less torque


def test_a_steady_map_too_short_to_settle_is_refused_naming_the_point_and_the_drift():
    """The engine runs' settling rule (each key signal's drift under 1e-4 of its value per second):
    3 s is too short for the turbo-diesel to settle from its preset's start."""
    with pytest.raises(ParameterError, match=r"duration_s = 3.0: too short: at 100.0 rad/s and fueling.pedal_frac = "
                                             r"0.5 the .* still changes by .*% per second"):
        engine_maps.steady_map(presets.load("turbo-diesel-bf6m1015"), [100.0, 200.0], [0.5, 1.0],
                               "fueling.pedal_frac", duration_s=3.0)


def test_the_pull_reaches_32_km_h_with_its_turbo_lagging_and_the_audit_closes(standard):
    """At launch the boost is low and the smoke limiter holds the torque well under the full-load
    curve (the turbo lag of Luo et al. Figure 7); the energy audit closes within 0.5 %."""
    c = {"time_s": standard.time_s, **standard.signals}
    assert 4.0 < standard.kpis["time_0_32_km_h_s"] < 12.0
    assert not any("stalled" in w or "over-sped" in w for w in standard.warnings)
    assert standard.kpis["trace_rms_error_m_s"] is None and standard.absent["trace_rms_error_m_s"] == (
        "a pull follows no trace")  # a figure without meaning is absent, with why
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


def test_the_steady_maps_quasi_statically_agree_with_the_dynamic_engine_on_a_gentle_trip(tracked, mapped):
    """``--engine map`` is the same engine made steady (its curves and fuel map), which the
    quasi-static mode, unlike the mean-value engine, can run: on a short trip to 25 km/h and back
    (UDDS asks more power of a 20 t vehicle than its 300 kW) it burns within 3 % of the
    mean-value engine driven forward (-2.5 % measured), the turbo's lag mattering little there."""
    time_s = drives.wide_open_throttle().time_s  # as long as the pull: its compilation serves
    speed_m_s = np.interp(time_s, [0.0, 2.0, 17.0, 45.0, 56.0], [0.0, 0.0, 25 / 3.6, 25 / 3.6, 0.0])
    trip = DriveCycle("short-trip", time_s, speed_m_s, np.zeros_like(time_s), "to 25 km/h and back to rest",
                      "enginelab tests", "MIT (part of enginelab)")
    dynamic, steady = drives.run_forward(tracked, trip), drives.run_quasi_static(mapped, trip)
    assert dynamic.warnings == () and steady.warnings == ()
    assert dynamic.kpis["fuel_kg"] == pytest.approx(steady.kpis["fuel_kg"], rel=0.03)


def test_a_file_that_extends_the_vehicle_adds_to_its_options_and_keeps_its_engine(tmp_path):
    path = tmp_path / "on-tyres.yaml"
    path.write_text("name: tracked-on-tyres\nextends: luo-tracked-vehicle\noptions:\n  tyre_slip: true\n")
    chosen = presets.vehicle(str(path))
    assert type(chosen.system.components["engine"]).__name__ == "MeanValueEngineInterface"
    assert "turbo" in chosen.system.components and "slip_ratio" in chosen.system.components["body"].states
    assert chosen.params["turbo"].inertia_kg_m2 == pytest.approx(0.00085)  # the carried engine preset's


def test_an_engine_preset_a_vehicle_cannot_carry_is_refused_by_name(tmp_path):
    path = tmp_path / "spark.yaml"
    path.write_text("name: tracked-spark\nextends: luo-tracked-vehicle\nengine_preset: si-2l\n")
    with pytest.raises(ParameterError, match=r"engine_preset = 'si-2l': must be an engine preset a vehicle can carry, "
                                             r"one of turbo-diesel-bf6m1015"):
        presets.vehicle(str(path))
