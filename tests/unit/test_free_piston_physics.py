"""The free-piston gasifier's processes (NRC ME-240 eq. 1-9), each against an independent
computation: quadrature of the first law, the ideal gas's energy, published figures."""

import numpy as np
import pytest
from scipy.integrate import quad

from enginelab.physics import free_piston as fp
from enginelab.units import HORSEPOWER_W, POUND_MASS_KG, PSI_PA

GAMMA = 1.35


def test_the_units_of_the_report_are_the_customary_definitions():
    assert PSI_PA == pytest.approx(6894.757, rel=1e-7)
    assert HORSEPOWER_W == pytest.approx(745.700, rel=1e-6)


@pytest.mark.parametrize("exponent", [1.6, 2.5, 4.0])
def test_model_two_heat_is_the_first_law_along_its_polytropic(exponent):
    """dQ = dU + p dV with U = pV/(γ-1), integrated numerically along p V^n = const (eq. 5-6)."""
    p5, v5, v6 = 40e5, 2.0e-4, 1.3e-4

    def pressure(v):
        return p5 * (v5 / v) ** exponent

    def heat_rate(v):  # dQ/dV = d(pV)/dV / (γ-1) + p
        return pressure(v) * (1.0 - exponent) / (GAMMA - 1.0) + pressure(v)

    expected = quad(heat_rate, v5, v6)[0]
    assert float(fp.polytropic_heat_j(p5, v5, v6, GAMMA, exponent)) == pytest.approx(expected, rel=1e-10)
    assert float(fp.polytropic_heat_volume_m3(p5, v5, expected, GAMMA, exponent)) == pytest.approx(v6, rel=1e-12)


def test_an_adiabatic_exponent_takes_no_heat():
    assert float(fp.polytropic_heat_j(40e5, 2e-4, 1e-4, GAMMA, GAMMA)) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("heat_j, peak_bar, branch", [(200.0, 200.0, "constant volume (eq. 3)"),
                                                     (2000.0, 200.0, "both (eq. 2)"),
                                                     (2000.0, 50.0, "constant pressure (eq. 4)")])
def test_model_one_burns_all_its_heat_at_the_pressure_it_may(heat_j, peak_bar, branch):
    """The first law of the two steps, each from the ideal gas: at constant volume ΔU = V ΔP/(γ-1);
    at constant pressure Q = ΔH = γ/(γ-1) P ΔV. The peak is never exceeded, never undershot where
    the heat suffices."""
    p5, v6 = 80e5, 1.0e-4
    p6, v7 = (float(x) for x in fp.constant_volume_then_pressure_burn(p5, v6, heat_j, peak_bar * 1e5, GAMMA))
    constant_volume_j = v6 * (p6 - p5) / (GAMMA - 1.0)
    constant_pressure_j = GAMMA / (GAMMA - 1.0) * p6 * (v7 - v6)
    assert constant_volume_j + constant_pressure_j == pytest.approx(heat_j, rel=1e-12), branch
    assert v7 >= v6 and p6 >= p5
    assert p6 <= max(peak_bar * 1e5, p5) * (1 + 1e-12)
    assert (v7 > v6) == (p6 == pytest.approx(max(peak_bar * 1e5, p5))), branch


def test_gas_power_is_the_isentropic_expansion_to_ambient():
    """1 lbm/s at 46 psia and 1200 °R expanded to 14.7 psia with γ = 1.35 (air's R) carries about
    115 hp (the free-piston brief's rule of thumb); no pressure ratio, no power."""
    cp = GAMMA * 287.05 / (GAMMA - 1.0)
    power = float(fp.gas_power_w(POUND_MASS_KG, 1200 / 1.8, 46 * PSI_PA, 14.7 * PSI_PA, GAMMA, 287.05))
    assert power / HORSEPOWER_W == pytest.approx(115.0, rel=0.01)
    assert float(fp.gas_power_w(1.0, 700.0, 1e5, 1e5, GAMMA, 287.05)) == 0.0
    assert float(fp.gas_power_w(1.0, 700.0, 1e20, 1e5, GAMMA, 287.05)) == pytest.approx(cp * 700.0, rel=1e-3)


def test_friction_is_coulomb_and_viscous_and_smooth_through_rest():
    """Eq. 9 away from rest; odd, and zero at rest, where the sign is regularised."""
    speeds = np.array([-8.0, -1.0, 1.0, 8.0])
    force = np.asarray(fp.friction_force_n(speeds, 700.0, 20.0, 0.05))
    np.testing.assert_allclose(force, -700.0 * np.sign(speeds) - 20.0 * speeds, rtol=1e-12)
    assert float(fp.friction_force_n(0.0, 700.0, 20.0, 0.05)) == 0.0
