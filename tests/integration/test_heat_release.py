"""Heat-release analysis recovers the burn a simulated trace was made with: its heat, burn points
and Wiebe parameters, the polytropic exponent, a pegging offset and a TDC offset."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab.analysis import heat_release as hr
from enginelab.components import cylinder_cycle as cc
from enginelab.physics import combustion

KAPPA = 1.4
START, DURATION, SHAPE = math.radians(-15.0), math.radians(40.0), 2.0


@pytest.fixture(scope="module")
def trace():
    """A closed, adiabatic cylinder of the air standard burning one Wiebe function, sampled at 0.5 °CA."""
    model = cc.CylinderModel(premixed=True, constant_heat_capacity_ratio=KAPPA)
    p = cc.CylinderParams(intake_max_lift_m=0.0, exhaust_max_lift_m=0.0, heat_transfer_ratio=0.0,
                          wiebe_duration_rad=(DURATION,), ignition_delay_ratio=0.0)
    c = cc.CycleConditions(lambda_ratio=1.5, ignition_rad=START)
    angles, history, _ = cc.integrate(model, p, c, *cc.charged_state(model, p, c, 1e5, 300.0, -math.pi), -math.pi,
                                      720, 1440)  # 0.5 °CA
    pressure = jax.vmap(lambda a, y: cc.pressure_pa(model, p, a, y))(angles, history)
    burned = history[:, cc.STATES.index("fuel_burned_kg")]
    return {"angles": angles, "pressure": pressure, "volume": jax.vmap(lambda a: cc.volume_m3(a, p))(angles),
            "heat": float(history[-1, cc.STATES.index("fuel_heat_j")]), "burned": burned / burned[-1],
            "volume_of": lambda a: cc.volume_m3(a, p)}


def _apparent(trace):
    rate = hr.apparent_heat_release_rate_j_rad(trace["angles"], trace["pressure"], trace["volume"], KAPPA)
    return hr.cumulative_j(trace["angles"], rate)


def test_the_apparent_heat_release_is_the_heat_released_and_its_burn_points_the_burns(trace):
    heat = _apparent(trace)
    assert float(heat[-1]) == pytest.approx(trace["heat"], rel=1e-4)
    for level in (0.1, 0.5, 0.9):
        found = combustion.burn_angle_rad(trace["angles"], heat / heat[-1], level)
        assert math.degrees(float(found)) == pytest.approx(
            math.degrees(float(combustion.burn_angle_rad(trace["angles"], trace["burned"], level))), abs=0.05)


def test_a_wiebe_fit_to_the_analysed_burn_recovers_the_simulated_one(trace):
    heat = _apparent(trace)
    angles = trace["angles"]
    burning = (angles > START - 0.1) & (angles < START + DURATION + 0.2)
    start, duration, shape = hr.fit_wiebe(angles[burning], (heat / heat[-1])[burning], -0.2, 0.6, 1.5)
    assert math.degrees(start) == pytest.approx(math.degrees(START), abs=0.1)
    assert math.degrees(duration) == pytest.approx(math.degrees(DURATION), abs=0.2)
    assert shape == pytest.approx(SHAPE, abs=0.02)


def test_rassweiler_withers_finds_the_same_burn(trace):
    burned = hr.rassweiler_withers_burned_frac(trace["pressure"], trace["volume"], KAPPA, float(trace["volume"].min()))
    ca50 = combustion.burn_angle_rad(trace["angles"], burned, 0.5)
    assert math.degrees(float(ca50)) == pytest.approx(
        math.degrees(float(combustion.burn_angle_rad(trace["angles"], trace["burned"], 0.5))), abs=0.1)


def test_the_checks_find_the_exponent_a_pegging_offset_and_a_tdc_offset(trace):
    angles, pressure, volume = trace["angles"], trace["pressure"], trace["volume"]
    compression = (angles > math.radians(-150.0)) & (angles < math.radians(-30.0))
    assert float(hr.polytropic_exponent(pressure, volume, compression)) == pytest.approx(KAPPA, abs=1e-9)
    assert float(hr.pegging_offset_pa(pressure - 0.3e5, volume, KAPPA, compression)) == pytest.approx(0.3e5, rel=1e-6)
    shifted = hr.tdc_offset_rad(angles + math.radians(1.0), pressure, trace["volume_of"], KAPPA,
                                (math.radians(-60.0), math.radians(-16.0)))
    assert math.degrees(shifted) == pytest.approx(1.0, abs=0.02)


def test_a_fired_cycles_trace_gives_its_burn_within_a_degree():
    """The default SI cylinder (wall heat, temperature-dependent gases, valves): the apparent heat,
    with κ(T) of air at the trapped charge's mean temperature, is the fuel heat less the wall heat
    to 5 % of the fuel heat (κ of the burned gas is lower than air's), and its CA50 within 1.5° of the burn's."""
    result = cc.simulate(cc.CylinderModel(), cc.CylinderParams(), cc.CycleConditions())
    s, kpis = result.signals, result.kpis
    closed = (result["crank_angle_rad"] > math.radians(-120.0)) & (result["crank_angle_rad"] < math.radians(120.0))
    angles, pressure, volume = (jnp.asarray(v[closed])
                                for v in (result["crank_angle_rad"], s["pressure_pa"], s["volume_m3"]))
    kappa = hr.temperature_heat_capacity_ratio(pressure, volume, kpis["trapped_mass_kg"])
    heat = hr.cumulative_j(angles, hr.apparent_heat_release_rate_j_rad(angles, pressure, volume, kappa))
    released = float(heat.max() - heat[0])
    assert released == pytest.approx(kpis["fuel_heat_j"] - kpis["wall_heat_j"], abs=0.05 * kpis["fuel_heat_j"])
    burned = jnp.cumsum(jnp.asarray(s["burn_rate_per_rad"][closed]))
    ca50 = math.degrees(float(combustion.burn_angle_rad(angles, burned, 0.5)))
    # the net heat release's CA50 comes early, the wall taking heat as the burn goes on; with the
    # wall heat added back (what an analysis does with Woschni's correlation) late, air's κ being
    # higher than the burned gas's: within 1.5° either way
    net = math.degrees(float(combustion.burn_angle_rad(angles, heat - heat[0], 0.5)))
    gross = heat + hr.cumulative_j(angles, jnp.asarray(s["wall_heat_rate_j_rad"][closed]))
    gross = math.degrees(float(combustion.burn_angle_rad(angles, gross - gross[0], 0.5)))
    assert ca50 - 1.5 < net < ca50 < gross < ca50 + 1.5


def test_the_burning_charges_kappa_finds_the_late_burn_that_airs_kappa_misses():
    """An adiabatic fired cycle (temperature-dependent gases): κ(T) of air puts CA90 6° late, the burned
    gas's lower κ making the expansion look like more burning; κ(T, x) of the burning charge finds
    CA10, CA50 and CA90 within 0.7°."""
    params = cc.CylinderParams().replace(heat_transfer_ratio=0.0)
    result = cc.simulate(cc.CylinderModel(), params, cc.CycleConditions())
    angles, s = jnp.asarray(result["crank_angle_rad"]), result.signals
    burned = jnp.cumsum(jnp.asarray(s["burn_rate_per_rad"]))
    true = np.degrees([float(combustion.burn_angle_rad(angles, burned, level)) for level in (0.1, 0.5, 0.9)])

    def found(fuel):
        figures = hr.analyse(result["crank_angle_rad"], s["pressure_pa"], lambda a: cc.volume_m3(a, params), None,
                             result.kpis["trapped_mass_kg"], fuel=fuel)["figures"]
        return np.degrees([figures[name] for name in ("ca10_rad", "ca50_rad", "ca90_rad")]) - true
    assert found(None)[2] > 4.0
    np.testing.assert_allclose(found("gasoline"), 0.0, atol=0.7)


def test_the_default_kappa_finds_a_known_wiebe_burn_on_the_cylinders_own_trace_within_a_degree():
    """The default SI cylinder (Woschni wall heat, temperature-dependent gases, valves) burning one
    Wiebe function from its start of combustion α_s: CA_X = α_s + Δα (-ln(1 - X)/a)^(1/(m+1))
    (the inverse of Heywood 1988 eq. 9.23). From the trace alone, the default κ (the compression's
    polytropic exponent going to the late expansion's as the charge burns) finds CA10, CA50 and
    CA90 within 1°; the compression's exponent held constant puts CA90 more than 10° late, the
    burned gas's lower κ making the expansion look like more burning."""
    params, conditions = cc.CylinderParams(), cc.CycleConditions()
    result = cc.simulate(cc.CylinderModel(), params, conditions)
    start = result.kpis["start_of_combustion_rad"]
    duration = params.wiebe_duration_rad[0] * float(cc.duration_scale_ratio(params, conditions))
    known = np.degrees([float(combustion.wiebe_burn_angle_rad(level, start, duration, params.wiebe_shape_ratio[0]))
                        for level in (0.1, 0.5, 0.9)])

    def found(kappa=None):
        figures = hr.analyse(result["crank_angle_rad"], result["pressure_pa"], lambda a: cc.volume_m3(a, params),
                             kappa)["figures"]
        return np.degrees([figures[name] for name in ("ca10_rad", "ca50_rad", "ca90_rad")]), figures
    default, figures = found()
    np.testing.assert_allclose(default, known, atol=1.0)
    constant, _ = found(figures["compression_exponent"])
    assert constant[2] - known[2] > 10.0
    assert figures["expansion_exponent"] < figures["compression_exponent"]
