"""The elastic drive shaft against the wheels: the two-mass oscillator's closed-form frequency,
and its energy balance."""

import numpy as np
import pytest

from enginelab.components.drive_shaft import DriveShaft, DriveShaftParams
from enginelab.components.vehicle_body import VehicleBody, VehicleBodyParams
from enginelab.core.simulation import Simulation
from enginelab.core.system import System

SPEED_M_S, RADIUS_M, INPUT_INERTIA_KG_M2 = 10.0, 0.31, 0.3


@pytest.fixture(scope="module")
def tip_in():
    """A torque step of 300 N·m on the gearbox's side of a shaft that drives a coasting car (no
    drag, no rolling resistance: the body is a pure inertia)."""
    system = System([DriveShaft("shaft"), VehicleBody("body")],
                    connections={"shaft.wheel_speed_rad_s": "body.wheel_speed_rad_s",
                                 "body.wheel_torque_nm": "shaft.torque_nm",
                                 "body.reflected_inertia_kg_m2": "shaft.reflected_inertia_kg_m2"},
                    inputs=["shaft.input_torque_nm", "shaft.input_inertia_kg_m2", "body.brake_frac",
                            "body.grade_frac"])
    params = {"shaft": DriveShaftParams(initial_speed_rad_s=SPEED_M_S / RADIUS_M, damping_nm_s=5.0),  # ζ ≈ 0.04
              "body": VehicleBodyParams(initial_speed_m_s=SPEED_M_S, wheel_radius_m=RADIUS_M,
                                        drag_coefficient_ratio=0.0, rolling_resistance_ratio=0.0)}
    simulation = Simulation(system, 1e-4, 1.0)
    return params, simulation.run(params, {"shaft.input_torque_nm": 300.0, "shaft.input_inertia_kg_m2":
                                           INPUT_INERTIA_KG_M2, "body.brake_frac": 0.0, "body.grade_frac": 0.0})


def test_the_shaft_oscillates_at_the_two_mass_frequency(tip_in):
    """ω_d = √(k/J_r - (c/2J_r)²), J_r = J_g J_v / (J_g + J_v): J_g the gearbox side's inertia, J_v
    the vehicle's at the wheels, m r² + J_w."""
    params, result = tip_in
    shaft, body = params["shaft"], params["body"]
    gearbox_side = shaft.inertia_kg_m2 + INPUT_INERTIA_KG_M2
    vehicle = body.mass_kg * RADIUS_M ** 2 + body.wheel_inertia_kg_m2
    reduced = gearbox_side * vehicle / (gearbox_side + vehicle)
    expected = np.sqrt(shaft.stiffness_nm_rad / reduced - (shaft.damping_nm_s / (2 * reduced)) ** 2)
    twist = np.asarray(result["shaft.twist_rad"])
    swing = twist - 300.0 * vehicle / (gearbox_side + vehicle) / shaft.stiffness_nm_rad  # about the static twist
    upward = np.flatnonzero((swing[:-1] < 0.0) & (swing[1:] >= 0.0))[:8]  # while the swing is well above round-off
    period = np.diff(result.time_s[upward]).mean()
    assert 2 * np.pi / period == pytest.approx(expected, rel=2e-3)


def test_the_work_put_in_becomes_kinetic_energy_twist_and_damping_loss(tip_in):
    params, result = tip_in
    shaft = params["shaft"]
    t, speed = result.time_s, np.asarray(result["shaft.speed_rad_s"])
    work_in = np.trapezoid(300.0 * speed, t)
    relative = speed - np.asarray(result["body.wheel_speed_rad_s"])
    damping = np.trapezoid(shaft.damping_nm_s * relative ** 2, t)
    energy = np.asarray(result["shaft.energy_j"]) + np.asarray(result["body.kinetic_energy_j"])
    assert energy[-1] - energy[0] + damping == pytest.approx(work_in, rel=1e-6)
    assert damping > 0.0
