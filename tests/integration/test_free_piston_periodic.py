"""The free-piston gasifier's periodic running by Newton shooting: it is the running a long settling
run reaches, its largest Floquet multiplier is the rate that run settles at, ME-240 Table 2's
effects of small changes by AD (the implicit-function theorem) equal ±1 % perturbations, and its
continuation along a parameter reproduces the report's studies of load, timing and friction."""

import numpy as np
import pytest

from enginelab.analysis import free_piston_periodic as periodic
from enginelab.analysis import free_piston_sensitivity as sens
from enginelab.analysis import free_piston_sweep as sweeps
from enginelab.components import free_piston as fp
from enginelab.units import HORSEPOWER_W, INCH_M, PSI_PA


@pytest.fixture(scope="module")
def settling():
    """150 cycles from the air start, x_d5 following IDP exactly (the shooting's timing law)."""
    return fp.simulate(fp.FreePistonParams(timing_dead_band_m=0.0), fp.FreePistonModel(2), cycles=150)


@pytest.fixture(scope="module")
def standard(settling):
    return sens.standard_running(settling)


def test_the_shooting_finds_the_running_the_settling_approaches_at_the_rate_of_its_multiplier(settling, standard):
    """|figure(k) - periodic| shrinks by the largest Floquet multiplier each cycle (ME-240 §3.4's
    settling, predicted); the settled run ends within 10⁻³ of the periodic running."""
    largest = np.max(np.abs(standard.multipliers))
    assert 0.8 < largest < 1.0 and standard.converged
    for name in ("receiver_pressure_pa", "delivery_temperature_k"):
        gap = np.abs(settling.cycles[name] - standard.figures[name])
        rate = np.exp(np.polyfit(np.arange(90, 140), np.log(gap[90:140]), 1)[0])
        assert rate == pytest.approx(largest, abs=0.01), name
        assert gap[-1] < 2e-3 * standard.figures[name]
    np.testing.assert_allclose(standard.figures["diesel_energy_residual_frac"], 0.0, atol=1e-6)


@pytest.mark.slow  # its own compilation: the longest in the suite
def test_table_two_by_ad_equals_plus_and_minus_one_percent_and_shows_the_report_s_findings(settling, standard):
    """ME-240 §3.3: ambient pressure moves IDP, gas horsepower, mass and fuel flow strongly; bounce
    reference pressure and the compressor's expansion exponent move IDP strongly, the start of heat
    release hardly; bounce pressure moves the frequency fairly strongly. At constant delivery
    pressure the diesel efficiency changes only the fuel (the heat m_f HV η is what is held)."""
    by_ad = sens.by_automatic_differentiation(settling, standard)
    # a row of each running condition (the CLI perturbs them all)
    checked = ("ambient_pressure_pa", "bounce_reference_pressure_pa", "coulomb_friction_n")
    by_steps = sens.by_perturbation(settling, standard, rows=checked)
    rows = [i for i, row in enumerate(sens.ROWS) if row[0] in checked]
    np.testing.assert_allclose(by_ad.elasticities[rows], by_steps.elasticities[rows], atol=2e-3)
    table = {row[0]: dict(zip(sens.OUTPUTS, by_ad.elasticities[i])) for i, row in enumerate(sens.ROWS)}
    idp = {name: abs(row["idp_m"]) for name, row in table.items()}
    assert sorted(idp, key=idp.get)[-4:] == ["compressor_expansion_exponent_ratio", "compressor_compression_"
                                             "exponent_ratio", "bounce_reference_pressure_pa", "ambient_pressure_pa"]
    assert idp["heat_release_advance_m"] < 0.2 * idp["bounce_reference_pressure_pa"]
    for output in ("gas_power_w", "mass_flow_kg_s", "fuel_flow_kg_s"):
        assert table["ambient_pressure_pa"][output] > 0.9
    assert table["bounce_reference_pressure_pa"]["frequency_per_s"] > 0.2
    efficiency = table["diesel_eff"]
    assert efficiency["fuel_flow_kg_s"] == pytest.approx(-1.0, abs=1e-6)
    assert max(abs(v) for k, v in efficiency.items() if k not in ("fuel_flow_kg_s", "specific_fuel_consumption_kg_j")) \
        < 1e-6


def test_constant_delivery_pressure_trims_the_fuel_until_the_receiver_is_at_46_psia(settling, standard):
    """ME-240 Table 2's "constant delivery pressure": the fuel per cycle is the unknown that puts
    the periodic running's receiver at 46 psia; a higher pressure needs more fuel."""
    target = periodic.DeliveryTarget("pressure", 46.0 * PSI_PA)
    trimmed = periodic.periodic_running(settling, target, near=standard)
    assert trimmed.converged
    assert trimmed.figures["receiver_pressure_pa"] == pytest.approx(46.0 * PSI_PA, rel=1e-9)
    above = periodic.periodic_running(settling, periodic.DeliveryTarget("pressure", 48.0 * PSI_PA),
                                      near=standard)
    assert above.fuel_per_cycle_kg > trimmed.fuel_per_cycle_kg


def test_idp_rises_with_load_alike_in_both_combustion_models(settling):
    """ME-240 §3.1 and Figure 6 (Q1): along the fuel per cycle (the load, the nozzle fixed) IDP and
    the gas horsepower rise together; model II (heat release from Δx₅ = 0.1 in before IDP) gives
    IDP the slope against load of model I (Δx₅ = 0, which is model I), within a quarter: it does
    not cure the report's discrepancy with the engine, whose IDP rises steeply with load."""
    slopes = []
    for advance_m in (0.0, settling.provenance["params"].heat_release_advance_m):
        points = sweeps.sweep(settling, "fuel_per_cycle_kg", (0.035e-3, 0.05e-3, 0.065e-3),
                              params=settling.provenance["params"].replace(heat_release_advance_m=advance_m))
        assert all(point.stable for point in points)
        idp_in = np.array([point.figures["idp_m"] for point in points]) / INCH_M
        power_hp = np.array([point.figures["gas_power_w"] for point in points]) / HORSEPOWER_W
        assert np.all(np.diff(idp_in) > 0.0) and power_hp[-1] > 2.0 * power_hp[0]
        slopes.append(np.polyfit(power_hp, idp_in, 1)[0])
    assert slopes[1] == pytest.approx(slopes[0], rel=0.25)


def test_timing_moves_the_running_only_mildly_and_the_sweep_passes_through_the_standard_point(settling, standard):
    """ME-240 §3.1.2 and Figure 5 (Q2): from heat release at IDP (model I) to 0.15 in before it,
    the gas horsepower changes by less than a tenth and IDP by less than 0.05 in; the point at the
    standard Δx₅ is the standard periodic running."""
    advances_m = np.array([0.0, 0.05, 0.1, 0.15]) * INCH_M
    points = sweeps.sweep(settling, "heat_release_advance_m", advances_m)
    power_w = np.array([point.figures["gas_power_w"] for point in points])
    idp_m = np.array([point.figures["idp_m"] for point in points])
    assert np.ptp(power_w) < 0.1 * power_w.max() and np.ptp(idp_m) < 0.05 * INCH_M
    for name in fp.TABLE_FIGURES:
        assert points[2].figures[name] == pytest.approx(standard.figures[name], rel=1e-9), name


def test_viscous_friction_acts_as_coulomb_friction_of_its_mean_force(settling, standard):
    """ME-240 §3.2 and Figures 7 and 20 (Q4): the viscous term, about a sixth of all friction at the
    mean piston speed, replaced by Coulomb friction of its mean force c·v̄ gives the same running
    to within 1 %, where leaving it out raises the gas horsepower by more than 3 %."""
    figures, p = standard.figures, settling.provenance["params"]
    mean_speed_m_s = 2.0 * (figures["odp_m"] - figures["idp_m"]) * figures["frequency_per_s"]
    viscous_n = p.viscous_friction_n_s_m * mean_speed_m_s
    assert viscous_n / (viscous_n + p.coulomb_friction_n) == pytest.approx(1 / 6, abs=0.02)
    without, coulomb = sweeps.sweep(settling, "coulomb_friction_n", (p.coulomb_friction_n,
                                                                     p.coulomb_friction_n + viscous_n),
                                    params=p.replace(viscous_friction_n_s_m=0.0))
    for name in fp.TABLE_FIGURES:
        assert coulomb.figures[name] == pytest.approx(figures[name], rel=0.01), name
    assert without.figures["gas_power_w"] > 1.03 * figures["gas_power_w"]


def test_a_load_the_pistons_cannot_carry_is_reported_as_such(settling):
    """Past the stroke the fuel can drive (0.1 g hits the outer limit), the sweep settles the point
    afresh from the air start and reports that run's failure instead of a running."""
    inside, beyond = sweeps.sweep(settling, "fuel_per_cycle_kg", (0.05e-3, 0.1e-3), cycles=150)
    assert inside.stable and beyond.figures is None
    assert beyond.note == "settling from the air start: " + fp.FreePiston.failures["outer_limit"]
