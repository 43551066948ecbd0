"""A motored, closed, adiabatic cylinder with temperature-dependent properties against Cantera's
ideal-gas reactor compressed by a moving wall on the same crank-slider geometry."""

import math

import jax
import numpy as np
import pytest

from enginelab.components import cylinder_cycle as cc
from enginelab.physics import kinematics

ct = pytest.importorskip("cantera")
AIR = {"N2": 0.78084, "O2": 0.20946, "AR": 0.00934, "CO2": 0.00036}  # enginelab's dry air


def test_a_motored_compression_and_expansion_is_cantera_s_within_its_property_fits():
    """Pressure and temperature agree to 1e-3 over BDC-TDC-BDC (ε = 10, 2000 rpm). The gap is that
    of the property fits: air's cp from NASA TM-4513 and from GRI-Mech 3.0's thermo (Cantera's
    gri30.yaml) differ by up to 0.13 % between 300 and 800 K."""
    model = cc.CylinderModel(premixed=False)
    p = cc.CylinderParams(intake_max_lift_m=0.0, exhaust_max_lift_m=0.0, heat_transfer_ratio=0.0)
    c = cc.CycleConditions(fuel_per_cycle_kg=0.0)
    start_volume = float(cc.volume_m3(-math.pi, p))
    angles, history, _ = cc.integrate(model, p, c, *cc.charged_state(model, p, c, 1e5, 300.0, -math.pi), -math.pi,
                                      720, 1440)  # 0.5 °CA
    pressure = np.asarray(jax.vmap(lambda a, y: cc.pressure_pa(model, p, a, y))(angles, history))
    temperature = np.asarray(history[:, cc.STATES.index("temperature_k")])

    charge = ct.Solution("gri30.yaml")
    charge.TPX = 300.0, 1e5, AIR
    cylinder = ct.IdealGasReactor(charge, volume=start_volume, clone=False)
    cylinder.chemistry_enabled = False
    outside = ct.Reservoir(ct.Solution("gri30.yaml"), clone=False)
    speed, radius = c.speed_rad_s, p.stroke_m / 2

    def wall_speed(t):  # positive into the cylinder: -dV/dt / A_p = -ds/dα ω
        return -float(kinematics.piston_travel_slope_m_rad(-math.pi + speed * t, radius, p.rod_length_m)) * speed
    ct.Wall(outside, cylinder, A=float(kinematics.piston_area_m2(p.bore_m)), velocity=wall_speed)
    network = ct.ReactorNet([cylinder])
    network.rtol, network.atol = 1e-10, 1e-14
    theirs = []
    for time_s in (np.asarray(angles) + math.pi) / speed:
        if time_s > 0.0:
            network.advance(time_s)
        theirs.append((cylinder.phase.P, cylinder.T))
    theirs = np.asarray(theirs)
    np.testing.assert_allclose(pressure, theirs[:, 0], rtol=1e-3)
    np.testing.assert_allclose(temperature, theirs[:, 1], rtol=1e-3)
    assert pressure.max() == pytest.approx(theirs[:, 0].max(), rel=1e-3)  # about 24 bar at TDC
