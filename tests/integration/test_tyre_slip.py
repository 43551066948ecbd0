"""A vehicle whose driven wheels slip (``options: tyre_slip: true``): on a dry road it drives as
the rolling car does, on ice the tyres' friction limits its traction and the wheels spin."""

import numpy as np
import pytest

from enginelab import drives, presets
from enginelab.physics.road_load import STANDARD_GRAVITY_M_S2


@pytest.fixture(scope="module")
def slipping(tmp_path_factory):
    path = tmp_path_factory.mktemp("vehicles") / "slipping.yaml"
    path.write_text("name: midsize-on-tyres\nextends: midsize-6at\noptions:\n  tyre_slip: true\n")
    return presets.vehicle(str(path))


@pytest.fixture(scope="module")
def pull(slipping):
    """The wide-open-throttle pull on a road of friction μ, with steps of ``step_s`` (one
    compilation for each step)."""
    def run(friction_ratio, step_s=0.01):
        params = slipping.system.params_from_dict({"body.peak_friction_ratio": friction_ratio}, base=slipping.params)
        return drives.run_forward(slipping, drives.wide_open_throttle(20.0), params, step_s=step_s)
    return run


def test_on_a_dry_road_the_tyres_slip_a_little_and_the_energy_audit_closes(pull):
    """The midsize car's 0-32 km/h takes 2.2 s rolling; slipping tyres lose a little of the work."""
    run = pull(1.0)
    audit, fuel = run.audit, run.audit["fuel_energy_j"]
    assert run.kpis["time_0_32_km_h_s"] == pytest.approx(2.2, abs=0.2)
    assert 0.0 < audit["tyre_slip_j"] < 0.01 * fuel
    assert abs(audit["unaccounted_j"]) < 5e-3 * fuel
    assert run.warnings == []


def test_spinning_wheels_need_small_steps_and_a_coarse_run_says_so(pull):
    """On ice the spinning wheels and the converter's turbine are light against the converter's
    steep torque near a speed ratio of 1 (a time constant of about 4 ms): 10 ms steps go wrong,
    which the energy audit shows; 1 ms steps close it."""
    coarse, fine = pull(0.1), pull(0.1, step_s=1e-3)
    assert any("energy audit does not close" in w for w in coarse.warnings)
    assert abs(fine.audit["unaccounted_j"]) < 5e-3 * fine.audit["fuel_energy_j"]
    assert not any("energy audit" in w for w in fine.warnings)


def test_on_ice_the_traction_limit_holds_the_acceleration_and_the_wheels_spin(pull):
    """F_x ≤ μ N: with μ = 0.1 and 60 % of the weight on the driven wheels the car cannot speed up
    faster than 0.1 × 0.6 g; its wheels spin the engine up to the rev limiter, and the tyres'
    slip takes more of the work than the vehicle's speed does."""
    run = pull(0.1, step_s=1e-3)
    c = run.columns
    moving = c["time_s"] > 1.0
    acceleration = np.diff(c["speed_m_s"][moving]) / np.diff(c["time_s"][moving])
    limit = 0.1 * 0.6 * STANDARD_GRAVITY_M_S2
    assert 0.5 * limit < acceleration.max() <= limit  # it pulls, at the limit
    assert any("over-sped" in w for w in run.warnings)
    assert run.kpis["time_0_32_km_h_s"] is None  # not in 20 s (dry: 2.2 s)
    assert run.audit["tyre_slip_j"] > run.audit["vehicle_kinetic_j"]
