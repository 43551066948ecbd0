"""A vehicle whose driven wheels slip and whose drive shaft twists (``options: tyre_slip: true,
elastic_shaft: true``), at 1 ms steps: on a dry road it drives as the rigid car does, its audit
closing with the tyres' and the shaft's losses; on ice the tyres' friction limits its traction
and the wheels spin. And a converter whose fluid takes time (``converter_fluid: true``)."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.analysis import drives
from enginelab.components.torque_converter import FluidTorqueConverter
from enginelab.physics.road_load import STANDARD_GRAVITY_M_S2

STEP_S = 1e-3  # spinning wheels and the shaft's gearbox side are too fast for 10 ms (docs/models/vehicle.md)


@pytest.fixture(scope="module")
def compliant(tmp_path_factory):
    path = tmp_path_factory.mktemp("vehicles") / "compliant.yaml"
    path.write_text("name: midsize-compliant\nextends: midsize-6at\noptions:\n  tyre_slip: true\n"
                    "  elastic_shaft: true\n")
    return presets.vehicle(str(path))


@pytest.fixture(scope="module")
def pull(compliant):
    """The wide-open-throttle pull on a road of friction μ (one compilation for every road)."""
    runs = {}

    def run(friction_ratio):
        if friction_ratio not in runs:
            params = compliant.system.params_from_dict({"body.peak_friction_ratio": friction_ratio},
                                                       base=compliant.params)
            runs[friction_ratio] = drives.run_forward(compliant, drives.wide_open_throttle(20.0), params,
                                                      step_s=STEP_S)
        return runs[friction_ratio]
    return run


def test_on_a_dry_road_it_pulls_as_the_rigid_car_and_the_audit_closes_with_the_new_losses(pull):
    """The rigid, rolling midsize car's 0-32 km/h takes 2.2 s and its 0-100 km/h 11.6 s."""
    run = pull(1.0)
    audit, fuel = run.audit, run.audit["fuel_energy_j"]
    assert run.kpis["time_0_32_km_h_s"] == pytest.approx(2.2, abs=0.2)
    assert run.kpis["time_0_100_km_h_s"] == pytest.approx(11.6, rel=0.03)
    assert 0.0 < audit["tyre_slip_j"] < 0.01 * fuel and 0.0 < audit["shaft_loss_j"] < 0.01 * fuel
    assert abs(audit["unaccounted_j"]) < 1e-3 * fuel
    assert run.warnings == ()


def test_on_ice_the_traction_limit_holds_the_acceleration_and_the_wheels_spin(pull):
    """F_x ≤ μ N: with μ = 0.1 and 60 % of the weight on the driven wheels the car cannot speed up
    faster than 0.1 × 0.6 g; its wheels spin the engine up to the rev limiter, and the tyres'
    slip takes more of the work than the vehicle's speed does."""
    run = pull(0.1)
    c = {"time_s": run.time_s, **run.signals}
    moving = c["time_s"] > 1.0
    acceleration = np.diff(c["speed_m_s"][moving]) / np.diff(c["time_s"][moving])
    limit = 0.1 * 0.6 * STANDARD_GRAVITY_M_S2
    assert 0.5 * limit < acceleration.max() <= limit  # it pulls, at the limit
    assert any("over-sped" in w for w in run.warnings)
    assert run.kpis["time_0_32_km_h_s"] is None  # not in 20 s (dry: 2.2 s)
    assert run.audit["tyre_slip_j"] > run.audit["vehicle_kinetic_j"]
    assert abs(run.audit["unaccounted_j"]) < 5e-3 * run.audit["fuel_energy_j"]


def test_a_run_whose_audit_does_not_close_says_its_step_is_too_coarse():
    """As 10 ms steps do on ice (−92 % of the fuel's energy unaccounted for, measured)."""
    audit = {"fuel_energy_j": 1.0e6, "unaccounted_j": -0.92e6}
    assert "too coarse" in drives.audit_warnings(audit, 0.01)[0] and "-92.0 %" in drives.audit_warnings(audit, 0.01)[0]
    assert drives.audit_warnings({**audit, "unaccounted_j": 2e3}, 0.01) == []


def test_a_vehicle_file_gives_the_car_a_converter_whose_fluid_lags(tmp_path):
    """``converter_fluid: true`` puts the converter of Luo eq. 3-4 into the car, its circulation
    flow a state and a recorded signal (the pull itself: docs/models/vehicle.md, 11.6 s to 100 km/h
    as with the steady converter, its audit closing; the component: tests/unit/test_fluid_torque_converter.py)."""
    path = tmp_path / "fluid.yaml"
    path.write_text("name: midsize-fluid\nextends: midsize-6at\noptions:\n  converter_fluid: true\n")
    car = presets.vehicle(str(path))
    assert isinstance(car.system.components["converter"], FluidTorqueConverter)
    assert "converter.circulation_flow_m3_s" in car.system.states
    assert car.params["converter"].capacity_nm_s2 == presets.vehicle("midsize-6at").params["converter"].capacity_nm_s2
