"""FASTSim's 2012 Ford Fusion as an enginelab vehicle: fuel within 2 % of FASTSim's own results,
in the quasi-static mode (as FASTSim computes) and in the forward mode; at rest the engine burns
what its accessories need, at the efficiency its curve gives."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.analysis import drives
from enginelab.scenarios import drive_cycles

#: fuel energy, MJ, of FASTSim 3.1.0's SimDrive with its bundled 2012_Ford_Fusion.yaml on its
#: bundled udds.csv and hwfet.csv (energy_fuel_joules of the engine's state; fastsim from PyPI)
FASTSIM_FUEL_MJ = {"udds": 26.2919, "hwfet": 26.4877}


@pytest.fixture(scope="module")
def fusion():
    return presets.load("fastsim-2012-ford-fusion", "vehicle")


def _fuel_mj(run, vehicle):
    return run.kpis["fuel_kg"] * vehicle.params["engine"].lower_heating_value_j_kg / 1e6


@pytest.mark.parametrize("cycle", sorted(FASTSIM_FUEL_MJ))
def test_quasi_static_fuel_is_within_two_percent_of_fastsim(fusion, cycle):
    run = drives.run_quasi_static(fusion, drive_cycles.load(cycle))
    assert run.warnings == ()
    assert _fuel_mj(run, fusion) == pytest.approx(FASTSIM_FUEL_MJ[cycle], rel=0.02)


@pytest.fixture(scope="module")
def forward_udds(fusion):
    return drives.run_forward(fusion, drive_cycles.load("udds"))


def test_the_automated_manual_car_launches_shifts_and_follows_udds(fusion, forward_udds):
    run = forward_udds
    c = {"time_s": run.time_s, **run.signals}
    assert run.warnings == ()
    assert run.kpis["trace_rms_error_m_s"] < 0.5 / 3.6
    assert run.kpis["distance_m"] == pytest.approx(drive_cycles.load(run.provenance["cycle"]).distance_m, rel=2e-3)
    assert set(np.unique(c["gear_count"])) >= {1.0, 2.0, 3.0, 4.0}
    assert _fuel_mj(run, fusion) == pytest.approx(FASTSIM_FUEL_MJ["udds"], rel=0.02)
    assert abs(run.audit["unaccounted_j"]) < 5e-3 * run.audit["fuel_energy_j"]  # the energy audit closes


def test_at_rest_the_clutch_is_open_and_the_engine_burns_for_its_accessories(fusion, forward_udds):
    """Standing, the idling engine gives the accessories' 700 W and nothing else, so its fuel power
    is 700 W over the efficiency at 700 W / 130.5 kW, 0.12 + 0.04 (0.00536 - 0.005) / 0.01."""
    c = {"time_s": forward_udds.time_s, **forward_udds.signals}
    standing = (c["time_s"] > 5.0) & (c["time_s"] < 19.0)  # UDDS stands for its first 20 s
    engine = fusion.params["engine"]
    efficiency = 0.12 + 0.04 * (700.0 / 130.5e3 - 0.005) / 0.01
    assert np.all(c["locked_frac"][standing] == 0.0) and np.all(c["speed_m_s"][standing] == 0.0)
    np.testing.assert_allclose(c["fuel_flow_kg_s"][standing] * engine.lower_heating_value_j_kg, 700.0 / efficiency,
                               rtol=1e-6)


def test_a_wide_open_throttle_pull_holds_the_engine_at_full_load(fusion, forward_udds):
    """Pedal down from rest: in gear, with the clutch locked and the torque settled after a shift,
    the engine gives its full-load torque at its speed (within 2 %: the torque's lag behind a
    full-load torque that moves with the speed); the times come in order."""
    from enginelab.physics.engine_map import curve_torque_nm

    udds = drive_cycles.load("udds")  # a pull as long as UDDS runs on the simulation compiled for it
    run = drives.run_forward(fusion, drives.wide_open_throttle(udds.duration_s - drives.WOT_HOLD_S))
    c, engine = {"time_s": run.time_s, **run.signals}, fusion.params["engine"]
    shifted = c["time_s"][np.flatnonzero(np.diff(c["gear_count"])) + 1]
    settled = np.array([np.all((t - shifted < 0.0) | (t - shifted > 1.5)) for t in c["time_s"]])
    steady = settled & (c["locked_frac"] == 1.0) & (c["time_s"] > 3.0)
    full = np.asarray(curve_torque_nm(c["engine_speed_rad_s"], engine.curve_speed_rad_s, engine.full_load_torque_nm))
    assert steady.sum() > 50
    np.testing.assert_allclose(c["engine_torque_nm"][steady], full[steady], rtol=0.02)
    k = run.kpis
    assert 0.0 < k["time_0_32_km_h_s"] < k["time_0_100_km_h_s"] < 30.0 and k["time_80_120_km_h_s"] > 0.0
