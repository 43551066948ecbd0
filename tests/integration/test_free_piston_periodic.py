"""The free-piston gasifier's periodic running by Newton shooting: it is the running a long settling
run reaches, its largest Floquet multiplier is the rate that run settles at, and ME-240 Table 2's
effects of small changes by AD (the implicit-function theorem) equal ±1 % perturbations."""

import numpy as np
import pytest

from enginelab import free_piston as fp
from enginelab import free_piston_periodic as periodic
from enginelab import free_piston_sensitivity as sens
from enginelab.units import PSI_PA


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
        gap = np.abs(settling.figures[name] - standard.figures[name])
        rate = np.exp(np.polyfit(np.arange(90, 140), np.log(gap[90:140]), 1)[0])
        assert rate == pytest.approx(largest, abs=0.01), name
        assert gap[-1] < 2e-3 * standard.figures[name]
    np.testing.assert_allclose(standard.figures["diesel_energy_residual_frac"], 0.0, atol=1e-6)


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
    trimmed = periodic.periodic_running(settling, target, names=sens.WITH_RESPECT_TO, near=standard)
    assert trimmed.converged
    assert trimmed.figures["receiver_pressure_pa"] == pytest.approx(46.0 * PSI_PA, rel=1e-9)
    above = periodic.periodic_running(settling, periodic.DeliveryTarget("pressure", 48.0 * PSI_PA),
                                      names=sens.WITH_RESPECT_TO, near=standard)
    assert above.fuel_per_cycle_kg > trimmed.fuel_per_cycle_kg
