"""The crank-angle single-zone cylinder against closed forms (motored isentrope, Otto and Diesel
efficiencies) and conservation (first law over a fired cycle, IMEP against the mean gas torque)."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import brentq

from enginelab.components import cylinder_cycle as cc
from enginelab.core.integrators import runge_kutta_step
from enginelab.errors import ParameterError
from enginelab.physics import gas, ideal_cycles, kinematics, single_zone

KAPPA = 1.4
CLOSED = cc.CylinderParams(intake_max_lift_m=0.0, exhaust_max_lift_m=0.0, heat_transfer_ratio=0.0)


def _closed_start(model, p, c=None):
    """Air at 1 bar and 300 K filling the cylinder at BDC before firing TDC."""
    return cc.charged_state(model, p, c or cc.CycleConditions(), 1e5, 300.0, -math.pi)


def _closed_run(model, p, c, steps_per_cycle=1440):
    """The closed cylinder from BDC to BDC through firing TDC (0.5 °CA): (angles, states)."""
    angles, history, _ = cc.integrate(model, p, c, *_closed_start(model, p, c), -math.pi, steps_per_cycle // 2,
                                      steps_per_cycle)
    return angles, history


def test_a_motored_adiabatic_closed_cylinder_follows_its_isentrope_and_returns_to_its_start():
    model = cc.CylinderModel(premixed=False, constant_heat_capacity_ratio=KAPPA)
    angles, history = _closed_run(model, CLOSED, cc.CycleConditions())  # 0.5 °CA
    volume = np.asarray(jax.vmap(lambda a: cc.volume_m3(a, CLOSED))(angles))
    pressure = np.asarray(jax.vmap(lambda a, x: cc.pressure_pa(model, CLOSED, a, x))(angles, history))
    np.testing.assert_allclose(pressure * volume ** KAPPA, pressure[0] * volume[0] ** KAPPA, rtol=1e-8)
    mass = np.asarray(history[:, cc.STATES.index("fresh_kg")] + history[:, cc.STATES.index("burned_kg")])
    np.testing.assert_allclose(mass, 1e5 * volume[0] / (287.05 * 300.0), rtol=1e-3)  # p V = m R T at BDC, air
    np.testing.assert_allclose(mass, mass[0], rtol=1e-14)  # valves shut: not a molecule in or out
    assert pressure[-1] == pytest.approx(1e5, rel=1e-10)
    assert pressure.max() == pytest.approx(1e5 * 10.0 ** KAPPA, rel=1e-9)  # at TDC, ε = 10


def test_woschnis_motored_pressure_is_the_motored_cylinders_own():
    """The default cylinder (temperature-dependent gases, valves, residual gas) run unfired and
    adiabatic: from inlet valve closing to exhaust valve opening its pressure is the motored
    pressure its wall heat uses (Woschni's p_m, Heywood 1988 eq. 12.19), which it carries as the
    motored temperature T_m, a state integrated along the charge's isentrope from IVC. Unfired and
    adiabatic the cylinder's temperature obeys the same equation, c_v dT = -R T dV/V (Kiencke &
    Nielsen eq. 2.10), integrated by the same RK4 steps: they agree to round-off (1e-12). Both lie
    within RK4's error at 1 °CA (about 1e-9) of the isentrope in closed form (ds = 0 solved by
    Newton's method, :func:`~enginelab.components.cylinder_cycle.motored_state`): 1e-8 asserted. A
    polytropic exponent of 1.32 would put p_m 13 % low at TDC."""
    model, p, c = cc.CylinderModel(), cc.CylinderParams(wiebe_share_frac=(0.0,), heat_transfer_ratio=0.0), \
        cc.CycleConditions()
    angles, history, latches, _ = cc.run_cycles(model, p, c)
    closed = (angles > cc.in_cycle_rad(p.intake_closes_rad)) & (angles < cc.in_cycle_rad(p.exhaust_opens_rad))
    pressure = jax.vmap(lambda a, x: cc.pressure_pa(model, p, a, x))(angles, history)
    carried = jax.vmap(lambda a, x, held: cc.motored_pressure_pa(cc.volume_m3(a, p), x, held))(angles, history,
                                                                                              latches)
    motored, _ = jax.vmap(lambda a, held: cc.motored_state(model, cc.volume_m3(a, p), held))(angles, latches)
    np.testing.assert_allclose(np.asarray(pressure)[closed], np.asarray(carried)[closed], rtol=1e-12)
    np.testing.assert_allclose(np.asarray(carried)[closed], np.asarray(motored)[closed], rtol=1e-8)
    assert float(pressure.max()) > 20e5  # compressed: about 23 bar at TDC
    # so the wall heat's gas velocity has no combustion term on this trace: from the start of
    # combustion on, where C_2 (p - p_m) would add to C_1 S̄_p, w stays C_1 S̄_p, a constant, and
    # Heywood's h ∝ p^0.8 T^-0.55 w^0.8 leaves h p^-0.8 T^0.55 constant (a combustion term, growing
    # with p, would not)
    walls = p.replace(heat_transfer_ratio=1.0)
    used = jax.vmap(lambda a, x, held: cc.signals(model, walls, c, a, x, held)["heat_transfer_coefficient_w_m2k"])(
        angles, history, latches)
    burning = closed & (angles > latches[:, cc.LATCHED.index("start_of_combustion_rad")])
    temperature = np.asarray(history[:, cc.STATES.index("temperature_k")])[burning]
    reduced = np.asarray(used)[burning] * np.asarray(pressure)[burning] ** -0.8 * temperature ** 0.55
    np.testing.assert_allclose(reduced, reduced[0], rtol=1e-10)
    assert np.ptp(np.asarray(pressure)[burning]) > 10e5  # across a real compression and expansion
    assert burning.sum() > 100


def test_the_motored_pressure_of_a_fired_cylinder_with_walls_is_still_the_charges_isentrope():
    """Fired and with walls, the p_m the cylinder carries is still the IVC charge's isentrope (to
    RK4's error at 1 °CA, 1e-8 asserted): the walls' heat and the burn do not reach it."""
    model, p, c = cc.CylinderModel(), cc.CylinderParams(), cc.CycleConditions()
    angles, history, latches, _ = cc.run_cycles(model, p, c)
    closed = (angles > cc.in_cycle_rad(p.intake_closes_rad)) & (angles < cc.in_cycle_rad(p.exhaust_opens_rad))
    carried = np.asarray(jax.vmap(lambda a, x, held: cc.motored_pressure_pa(cc.volume_m3(a, p), x, held))(
        angles, history, latches))
    motored = np.asarray(jax.vmap(lambda a, held: cc.motored_state(model, cc.volume_m3(a, p), held)[0])(
        angles, latches))
    np.testing.assert_allclose(carried[closed], motored[closed], rtol=1e-8)
    pressure = np.asarray(jax.vmap(lambda a, x: cc.pressure_pa(model, p, a, x))(angles, history))
    assert pressure.max() > 2.5 * carried[closed].max()  # fired: well above the motored trace


@pytest.mark.parametrize("ignition_deg, steps", [(-25.0, 720), (-24.63, 720), (-40.7, 720), (-24.63, 360)])
def test_the_start_of_combustion_is_the_delay_at_the_ignition_angles_motored_state(ignition_deg, steps):
    """The run latches its start of combustion from the motored temperature it carries, carried on
    from the step before the spark to the ignition angle's volume (a trapezoidal step along the
    isentrope, no iteration): the ignition delay (Kiencke & Nielsen eq. 3.20) at the motored state of
    the ignition angle in closed form, on or between the steps, to 1e-7° at 1 °CA (measured: 3e-8°)
    and 1e-5° at 2 °CA (RK4's error in T_m, 16 times larger)."""
    model, p = cc.CylinderModel(), cc.CylinderParams()
    c = cc.CycleConditions(ignition_rad=math.radians(ignition_deg))
    _, _, latches, _ = cc.run_cycles(model, p, c, 3, steps)
    run = float(latches[-1, cc.LATCHED.index("start_of_combustion_rad")])
    closed_form = float(cc.start_of_combustion_rad(model, p, c, latches[-1]))
    assert math.degrees(run) == pytest.approx(math.degrees(closed_form), abs=1e-7 if steps == 720 else 1e-5)
    assert run > c.ignition_rad + math.radians(1.0)  # a delay of some degrees


def _otto_eff(duration_deg):
    model = cc.CylinderModel(premixed=True, constant_heat_capacity_ratio=KAPPA)
    p = CLOSED.replace(wiebe_duration_rad=(math.radians(duration_deg),), ignition_delay_ratio=0.0)
    c = cc.CycleConditions(lambda_ratio=5.0, ignition_rad=-math.radians(duration_deg) / 2)  # centred on TDC
    angles, history = _closed_run(model, p, c, steps_per_cycle=5760)  # 0.125 °CA
    return float(history[-1, cc.STATES.index("work_j")] / history[-1, cc.STATES.index("fuel_heat_j")])


def test_heat_released_at_constant_volume_gives_the_otto_efficiency():
    """A burn of 1 °CA centred on TDC is within 1e-5 of Otto's η = 1 - ε^(1-κ); the shortfall is
    that of a finite burn, quartered by halving it."""
    otto = float(ideal_cycles.otto_efficiency(10.0, KAPPA))
    one, half = _otto_eff(1.0) - otto, _otto_eff(0.5) - otto
    assert -1e-5 * otto < one < 0.0
    assert half / one == pytest.approx(0.25, rel=0.05)


def test_heat_released_at_constant_pressure_gives_the_diesel_efficiency():
    """The single-zone rates with dQ/dα = κ/(κ-1) p dV/dα from TDC to the cut-off, V = r_c V_c."""
    standard = gas.constant_property_gas(KAPPA)
    bore, radius, rod, ratio, cutoff = 0.13, 0.0725, 0.23, 17.5, 2.0
    clearance = kinematics.clearance_volume_m3(kinematics.piston_area_m2(bore) * 2 * radius, ratio)

    def volume(a):
        return kinematics.cylinder_volume_m3(a, bore, radius, rod, ratio)
    cutoff_angle = brentq(lambda a: float(volume(a)) - cutoff * clearance, 1e-6, math.pi)

    def rates(angle, x, burning):  # x = (mass, T, work, heat)
        v, slope = volume(angle), kinematics.cylinder_volume_slope_m3_rad(angle, bore, radius, rod)
        pressure = x[0] * standard.gas_constant_j_kgk * x[1] / v
        heat = jnp.where(burning, KAPPA / (KAPPA - 1.0) * pressure * slope, 0.0)
        temperature = single_zone.temperature_rate_k_rad(x[0], 0.0, x[1], standard, standard,
                                                         heat - pressure * slope, 0.0, 0.0)
        return jnp.stack([0.0, temperature, pressure * slope, heat])

    def stretch(x, start, end, burning, steps=4000):
        step = (end - start) / steps

        def one(x, angle):
            return runge_kutta_step("rk4", lambda a, y, u, d: rates(a, y, burning), angle, x, None, None, None,
                                    step), None
        return jax.lax.scan(one, x, start + step * jnp.arange(steps))[0]
    mass = gas.mass_kg(standard, 1e5, 300.0, volume(-math.pi))
    x = jnp.array([mass, 300.0, 0.0, 0.0])
    for start, end, burning in ((-math.pi, 0.0, False), (0.0, cutoff_angle, True), (cutoff_angle, math.pi, False)):
        x = jax.jit(stretch, static_argnums=(1, 2, 3))(x, start, end, burning)
    diesel = float(ideal_cycles.diesel_efficiency(ratio, cutoff, KAPPA))
    assert float(x[2] / x[3]) == pytest.approx(diesel, rel=1e-9)


@pytest.fixture(scope="module")
def fired():
    """The default SI cylinder at 2000 rpm, part load (0.6 bar), λ = 1."""
    return cc.simulate(cc.CylinderModel(), cc.CylinderParams(), cc.CycleConditions(intake_pressure_pa=0.6e5))


def test_a_fired_cycle_settles_and_closes_its_first_law(fired):
    """The first law closes to 1e-5 of the fuel's energy, which is all released (λ = 1), at
    gasoline's lower heating value (43.44 MJ/kg, the fuel table's, US DOE AFDC). Mass is conserved:
    over the settled cycle the ports pass in and out the same mass (the trapezoidal rule over the
    port flows at 1 °CA, measured 2e-7 apart), the inducted air with its premixed fuel at λ = 1
    (gasoline's L_st = 14.66, the fuel table's)."""
    kpis = fired.kpis
    assert fired.settling.settled and not fired.warnings
    assert abs(kpis["first_law_residual_frac"]) < 1e-5  # the issue asks for 0.1 % of the fuel energy
    assert kpis["combustion_eff"] == pytest.approx(1.0, abs=1e-5)
    assert kpis["fuel_heat_j"] == pytest.approx(kpis["fuel_per_cycle_kg"] * 43.44e6, rel=1e-4)
    angles = fired["crank_angle_rad"]
    inflow = np.trapezoid(fired.signals["intake_flow_kg_rad"], angles)
    outflow = np.trapezoid(fired.signals["exhaust_flow_kg_rad"], angles)
    assert -outflow == pytest.approx(inflow, rel=1e-5)  # the exhaust flow counts out of the cylinder as < 0
    assert inflow == pytest.approx(kpis["air_per_cycle_kg"] * (1.0 + 1.0 / 14.66), rel=1e-5)  # air with its fuel
    mass = fired.signals["mass_kg"]
    assert mass[-1] == pytest.approx(mass[0], rel=1e-4)  # the cycle returns to its start


def test_the_periodic_cycle_is_found_to_its_tolerance(fired):
    """The periodic cycle gives its own start back within the tolerance it was found to, and is
    the cycle that eight cycles from the exhaust's state come to (0.025⁸: settled to round-off),
    within 1e-7 in IMEP and residual gas."""
    c = cc.CycleConditions(intake_pressure_pa=0.6e5)
    assert fired.kpis["cycle_change_ratio"] < cc.PERIODIC_TOLERANCE
    eight = cc.simulate(cc.CylinderModel(), cc.CylinderParams(), c, cycles=8)
    assert eight.kpis["cycle_change_ratio"] < 1e-11
    for name in ("net_imep_pa", "residual_gas_frac"):
        assert fired.kpis[name] == pytest.approx(eight.kpis[name], rel=1e-7)


def test_imep_from_the_pressure_trace_is_the_mean_gas_torque_over_the_cycle(fired):
    """∮p dV / V_h (eq. 3.1) = 4π T̄_gas / V_h (eq. 3.7-3.10): the run's integrated work, and the
    trace's mean gas torque and ∮p dV by the trapezoidal rule."""
    p, angles = cc.CylinderParams(), fired["crank_angle_rad"]
    pressure, volume = fired.signals["pressure_pa"], fired.signals["volume_m3"]
    displaced = float(cc.displaced_volume_m3(p))
    imep = np.trapezoid(pressure, volume) / displaced
    torque = kinematics.gas_torque_nm(pressure, 1e5, angles, p.bore_m, p.stroke_m / 2, p.rod_length_m)
    mean_torque = np.trapezoid(torque, angles) / (4 * math.pi)
    # the integrated work of the run, then the two quadratures of the trace at 1 °CA
    assert 4 * math.pi * mean_torque / displaced == pytest.approx(fired.kpis["net_imep_pa"], rel=1e-5)
    assert imep == pytest.approx(fired.kpis["net_imep_pa"], rel=1e-4)


def test_a_fired_si_cycle_has_the_figures_of_a_throttled_2_litre_engine(fired):
    """The figures by their definitions (Heywood 1988 §2.7-2.10) from the geometry in closed form
    (V_d = π/4 B² S) and the intake state, and the limits physics sets: below the air-standard Otto
    efficiency at the same ε (eq. 2.71), a pumping loop no smaller than the ideal one, p_e - p_i,
    and the peak pressure after TDC and below that of the constant-volume burn of the same charge."""
    k, p, c = fired.kpis, cc.CylinderParams(), cc.CycleConditions(intake_pressure_pa=0.6e5)
    displaced = math.pi / 4 * p.bore_m ** 2 * p.stroke_m
    assert displaced == pytest.approx(0.5e-3, rel=2e-3)  # a 2-litre four-cylinder
    assert k["net_imep_pa"] * displaced == pytest.approx(k["work_j"], rel=1e-9)
    assert k["indicated_eff"] == pytest.approx(k["work_j"] / k["fuel_heat_j"], rel=1e-9)
    assert k["gross_imep_pa"] - k["net_imep_pa"] == pytest.approx(k["pmep_pa"], rel=1e-9)
    intake_density = c.intake_pressure_pa / (287.05 * c.intake_temperature_k)  # ideal gas, air
    assert k["volumetric_eff"] == pytest.approx(k["air_per_cycle_kg"] / (intake_density * displaced), rel=2e-3)
    otto = float(ideal_cycles.otto_efficiency(p.compression_ratio, KAPPA))
    assert k["gross_indicated_eff"] < otto and k["indicated_eff"] < k["gross_indicated_eff"]
    assert k["pmep_pa"] > c.exhaust_pressure_pa - c.intake_pressure_pa  # throttled: the engine pumps
    assert 0 < k["peak_pressure_angle_rad"] and k["start_of_combustion_rad"] > c.ignition_rad  # after its delay
    # the constant-volume burn of the trapped charge at TDC from the IVC state along κ = 1.4:
    # p_TDC = p_IVC ε_eff^κ, then + (κ-1) Q / V_c; a real, finite, cooled burn stays below it
    clearance = displaced / (p.compression_ratio - 1.0)
    ceiling = c.intake_pressure_pa * p.compression_ratio ** KAPPA + (KAPPA - 1.0) * k["fuel_heat_j"] / clearance
    assert k["peak_pressure_pa"] < ceiling
    assert k["exhaust_temperature_k"] > c.exhaust_temperature_k  # the hot burned gas leaves


def test_an_ignition_before_inlet_closing_is_refused_naming_the_field():
    with pytest.raises(ParameterError, match="ignition_rad.*between inlet valve closing"):
        cc.simulate(cc.CylinderModel(), cc.CylinderParams(), cc.CycleConditions(ignition_rad=math.radians(-150.0)))
    with pytest.raises(ParameterError, match="intake_closes_rad.*must follow the opening"):
        cc.CylinderParams(intake_closes_rad=math.radians(-400.0))
    with pytest.raises(ParameterError, match="wiebe_shape_ratio.*one entry per Wiebe function"):
        cc.CylinderParams(wiebe_shape_ratio=(2.0, 1.0))


def test_four_cylinders_phased_by_their_firing_order_leave_only_the_orders_of_their_firing(fired):
    """Eq. 3.9: four cylinders 180° apart sum to a torque with orders 2, 4, … only (the firing
    frequency and its harmonics); one cylinder has every half order. The inertia torque averages zero."""
    p, angles = cc.CylinderParams(), fired["crank_angle_rad"]
    offsets = kinematics.firing_offsets_rad((1, 3, 4, 2), 4 * math.pi)
    gas, inertia = cc.engine_torques_nm(angles, fired.signals["pressure_pa"], p, 1e5, offsets,
                                        cc.CycleConditions().speed_rad_s)
    orders, engine = cc.torque_orders(angles, (gas + inertia).sum(axis=0))
    _, single = cc.torque_orders(angles, gas[0])
    firing = np.isclose(np.asarray(orders) % 2.0, 0.0)
    assert np.all(np.asarray(engine)[~firing] < 1e-9 * float(np.max(engine)))
    assert np.all(np.asarray(single)[:4] > 1.0)  # orders 0.5 to 2 of one cylinder, N·m
    assert float(np.trapezoid(inertia.sum(axis=0), angles)) == pytest.approx(0.0, abs=1e-9 * float(np.max(inertia)))
