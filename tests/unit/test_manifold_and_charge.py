"""Manifold filling and emptying, speed-density charge, crankshaft and mep (Arifin eq. 13-14,
86-98, 131; Kiencke & Nielsen eq. 3.37, 3.42-3.46)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import RegularGridInterpolator

from enginelab.components.cylinders import MappedCylinderAir
from enginelab.errors import ParameterError
from enginelab.physics import crankshaft, cylinder_charge, manifold, performance
from enginelab.physics import gas as g
from enginelab.physics import processes as pr

R, KAPPA, VOLUME, T_AMB = 287.05, 1.4, 2.0e-3, 298.0


def test_isothermal_manifold_mass_integral_matches_in_minus_out():
    inflow = lambda t: 5e-3 + 2e-3 * np.sin(3 * t)  # noqa: E731
    outflow = lambda t: 4e-3 * (1 + 0.5 * t)  # noqa: E731
    rhs = lambda t, p: [float(manifold.isothermal_pressure_rate_pa_s(inflow(t), outflow(t), T_AMB, VOLUME, R))]  # noqa: E731
    solution = solve_ivp(rhs, (0.0, 2.0), [0.5e5], rtol=1e-11, atol=1e-6)
    mass = solution.y[0] * VOLUME / (R * T_AMB)
    added = 5e-3 * 2.0 + 2e-3 * (1 - np.cos(6.0)) / 3 - 4e-3 * (2.0 + 0.25 * 4.0)
    assert mass[-1] - mass[0] == pytest.approx(added, rel=1e-8)


def test_a_manifold_with_a_lagging_temperature_conserves_mass():
    """p and ϑ integrated together, ϑ lagging behind a swinging target: the mass pV/(Rϑ) changes by
    the net inflow alone (without the p (dϑ/dt)/ϑ term it would miss by about 5 % here)."""
    inflow = lambda t: (3e-3 + 1e-3 * np.sin(5 * t), 2e-4)  # noqa: E731  two inflows, e.g. air and fuel
    outflow = lambda t: 3.5e-3 + 1e-3 * t  # noqa: E731

    def rhs(t, y):
        temperature_rate = (700.0 + 150.0 * np.sin(4 * t) - y[1]) / 0.3
        return [float(manifold.pressure_rate_pa_s(inflow(t), outflow(t), y[0], y[1], temperature_rate, VOLUME, R)),
                temperature_rate]
    solution = solve_ivp(rhs, (0.0, 2.0), [1.2e5, 600.0], rtol=1e-11, atol=[1e-6, 1e-9])
    mass = solution.y[0] * VOLUME / (R * solution.y[1])
    added = 3.2e-3 * 2.0 + 1e-3 * (1 - np.cos(10.0)) / 5 - (3.5e-3 * 2.0 + 0.5e-3 * 4.0)
    assert mass[-1] - mass[0] == pytest.approx(added, rel=1e-8)


def test_several_inflows_add():
    one = manifold.isothermal_pressure_rate_pa_s((3e-3, 1e-3), 2e-3, T_AMB, VOLUME, R)
    assert float(one) == pytest.approx(R * T_AMB / VOLUME * 2e-3)


def test_adiabatic_manifold_conserves_mass_and_energy():
    """Filling a closed volume from a reservoir at ϑ_in: mass and internal energy gain equal
    ∫ṁ dt and ∫ṁ cp ϑ_in dt (Kiencke & Nielsen eq. 3.42 with no outflow)."""
    cv = R / (KAPPA - 1)
    flow, t_in = 4e-3, 350.0

    def rhs(t, x):
        return list(manifold.adiabatic_rates(flow, t_in, 0.0, x[0], x[1], VOLUME, R, KAPPA))
    solution = solve_ivp(rhs, (0.0, 1.0), [0.4e5, 290.0], rtol=1e-11, atol=1e-9)
    p, t = solution.y
    mass = p * VOLUME / (R * t)
    assert mass[-1] - mass[0] == pytest.approx(flow * 1.0, rel=1e-7)
    energy = mass * cv * t
    assert energy[-1] - energy[0] == pytest.approx(flow * cv * KAPPA * t_in, rel=1e-7)
    assert t[-1] > t_in  # flow work heats the gas above the reservoir temperature


def test_adiabatic_manifold_at_steady_state_with_equal_flows_and_temperatures():
    dp, dt = manifold.adiabatic_rates((3e-3, 1e-3), (300.0, 300.0), 4e-3, 0.6e5, 300.0,
                                      VOLUME, R, KAPPA)
    assert abs(float(dp)) < 1e-9 and abs(float(dt)) < 1e-12


def test_speed_density_flow_equals_mass_per_cycle_times_cycle_rate():
    omega = 2 * np.pi * 3000 / 60
    flow = cylinder_charge.speed_density_flow_kg_s(0.8e5, 310.0, omega, 2.0e-3, 0.85, R)
    per_cycle = cylinder_charge.air_mass_per_cycle_kg(0.8e5, 310.0, 2.0e-3, 0.85, R)
    assert float(flow) == pytest.approx(float(cylinder_charge.flow_from_mass_per_cycle_kg_s(per_cycle, omega)))
    # Arifin eq. 14 in rpm: η_v V_d N p_m / (120 R ϑ_m)
    assert float(flow) == pytest.approx(0.85 * 2.0e-3 * 3000 * 0.8e5 / (120 * R * 310.0), rel=1e-12)


def test_manifold_time_constant_of_a_pressure_step():
    """Linear isothermal manifold with speed-density outflow: 63 % of a step after τ = 4πV_m/(η_v V_d ω)."""
    omega, eta_v, v_d = 2 * np.pi * 2000 / 60, 0.8, 2.0e-3
    tau = float(manifold.filling_time_constant_s(VOLUME, eta_v, v_d, omega))
    inflow = 6e-3

    def rhs(t, p):
        out = cylinder_charge.speed_density_flow_kg_s(p[0], T_AMB, omega, v_d, eta_v, R)
        return [float(manifold.isothermal_pressure_rate_pa_s(inflow, out, T_AMB, VOLUME, R))]
    p_final = inflow * 4 * np.pi * R * T_AMB / (eta_v * v_d * omega)
    solution = solve_ivp(rhs, (0.0, tau), [0.0], rtol=1e-10, atol=1e-6)
    assert solution.y[0, -1] / p_final == pytest.approx(1 - np.exp(-1), rel=1e-6)
    assert tau == pytest.approx(VOLUME / (eta_v * v_d * 2000 / 120), rel=1e-12)


def test_crankshaft_speed_rate_and_power():
    assert crankshaft.speed_rate_rad_s2(120.0, 100.0, 200.0, 0.2, friction_nm_s=0.05) == pytest.approx(50.0)
    assert crankshaft.power_w(100.0, 300.0) == 3.0e4


def test_mep_from_power_and_from_torque_agree():
    """Arifin eq. 95-98: 100 kW at 3000 rpm in a 2.0 L four-stroke is 4000 J per cycle, mep 20 bar."""
    omega = 2 * np.pi * 3000 / 60
    work = performance.work_per_cycle_j(1.0e5, omega)
    assert work == pytest.approx(4000.0)
    assert performance.mean_effective_pressure_pa(work, 2.0e-3) == pytest.approx(20e5)
    assert performance.mean_effective_pressure_from_torque_pa(1.0e5 / omega, 2.0e-3) == pytest.approx(20e5)


def test_volumetric_map_interpolates_bilinearly_and_holds_its_edges():
    speeds, pressures, table = (100.0, 300.0, 600.0), (0.2e5, 0.6e5, 1.0e5), np.arange(9.0).reshape(3, 3)

    def eta(speed, pressure):
        return float(cylinder_charge.mapped_volumetric_efficiency(speed, pressure, speeds, pressures, table))
    assert eta(300.0, 0.6e5) == 4.0  # a node
    assert eta(200.0, 0.4e5) == pytest.approx((0 + 1 + 3 + 4) / 4, rel=1e-12)  # a cell's centre
    assert eta(450.0, 0.3e5) == pytest.approx(0.5 * (3 + 6) + 0.25 * 1, rel=1e-12)  # linear along each axis
    assert eta(50.0, 0.1e5) == 0.0 and eta(900.0, 2e5) == 8.0  # held outside the map
    reference = RegularGridInterpolator((speeds, pressures), table)
    rng = np.random.default_rng(1)
    for speed, pressure in zip(rng.uniform(100, 600, 20), rng.uniform(0.2e5, 1e5, 20)):
        assert eta(speed, pressure) == pytest.approx(float(reference([speed, pressure])[0]), rel=1e-12)


def test_residual_gas_factor_is_the_clearance_gas_expanded_isentropically_to_the_manifold():
    """Derived with processes.py, not the closed form: the residual gas fills V_c = 0.1 V_d at p_e = 1 bar
    and expands isentropically (κ = 1.35) to p_m = 0.35 bar; the fresh charge gets what is left of
    V_c + V_d, λ = (V_c + V_d - V_end)/V_d = 0.88237. The factor falls as the manifold pressure falls."""
    v_d, v_c = 1.0e-3, 1.0e-4
    clearance_gas = pr.GasState(jnp.asarray(1.0e5), jnp.asarray(v_c), jnp.asarray(900.0))
    expanded = pr.isentropic_to_pressure(g.constant_property_gas(1.35, R), clearance_gas, 0.35e5)
    left_for_fresh_charge = (v_c + v_d - float(expanded.end.volume_m3)) / v_d
    factor = cylinder_charge.residual_gas_factor(0.35e5, 1.0e5, 0.1, 1.35)
    assert factor == pytest.approx(left_for_fresh_charge, rel=1e-12)
    assert factor == pytest.approx(0.88237, rel=1e-5)
    pressures = np.linspace(0.2e5, 1.0e5, 41)
    assert np.all(np.diff(np.asarray(cylinder_charge.residual_gas_factor(pressures, 1.0e5, 0.1, 1.35))) > 0.0)
    assert cylinder_charge.residual_gas_factor(0.35e5, 1.0e5, 0.0, 1.35) == 1.0
    assert cylinder_charge.residual_gas_factor(1.0e5, 1.0e5, 0.1, 1.35) == 1.0  # nothing to expand


def test_a_batch_of_volumetric_maps_validates_and_maps_under_vmap():
    base = MappedCylinderAir.Params()
    batch = jax.tree.map(lambda leaf: np.array([leaf, leaf]), base)  # two parameter sets ...
    batch = batch.replace(map_volumetric_eff=jax.tree.map(lambda v: np.array([v, 1.01 * v]),
                                                          base.map_volumetric_eff))  # ... whose maps differ
    with pytest.raises(ParameterError, match="map_speed_rad_s .* must increase strictly"):
        base.replace(map_speed_rad_s=(np.array([100.0, 100.0]), np.array([300.0, 50.0]), np.array([600.0, 600.0])))
    inputs = {"speed_rad_s": 300.0, "manifold_pressure_pa": 0.6e5, "manifold_temperature_k": 300.0}
    eta = jax.vmap(lambda p: MappedCylinderAir("air").output(0.0, {}, inputs, p)["volumetric_eff"])(batch)
    np.testing.assert_allclose(eta, [0.85, 0.85 * 1.01], rtol=1e-12)  # the map's node, scaled in the second set
