"""CNG injection from the regulator and charge backflow (Arifin et al. eq. 23-25, 47-54)."""

import numpy as np
import pytest

from enginelab.physics import gas_injection as gi
from enginelab.units import MOLAR_GAS_CONSTANT_J_MOLK

AREA, CD = 2.0e-6, 0.8


def test_methane_gas_constant_from_its_molar_mass():
    assert gi.METHANE_GAS_CONSTANT_J_KGK == pytest.approx(MOLAR_GAS_CONSTANT_J_MOLK / 16.043e-3, rel=1e-4)


def test_incompressible_nozzle_is_the_bernoulli_limit_of_the_compressible_orifice():
    """Against another method, the compressible orifice (flow.py, eq. 8-11) with ρ at the regulator:
    their ratio is the expansibility factor 1 - 3(1 - Π)/(4κ) + O((1 - Π)²), rising to 1 as
    Π = p_m/p_reg → 1 (kept below Π = 0.99, where the orifice's laminar branch starts). At Π = 0.98:
    1 - 0.75·0.02/1.303 = 0.98849. Literal: 2e-6·0.8·√(2·2.5726 kg/m³·4e5 Pa) = 2.2954e-3 kg/s."""
    p_reg, t_gas = 4.5e5, 300.0
    rho = p_reg / (gi.METHANE_GAS_CONSTANT_J_KGK * t_gas)
    ratios = []
    for pi in (0.95, 0.97, 0.98):
        compressible = float(gi.choked_nozzle_flow_kg_s(AREA, CD, p_reg, t_gas, pi * p_reg))
        ratios.append(compressible / float(gi.incompressible_nozzle_flow_kg_s(AREA, CD, rho, p_reg, pi * p_reg)))
    assert np.all(np.diff(ratios) > 0.0) and ratios[-1] < 1.0
    assert ratios[-1] == pytest.approx(1 - 0.75 * 0.02 / 1.303, abs=2e-4)
    rho_4bar = 4.0e5 / (gi.METHANE_GAS_CONSTANT_J_KGK * 300.0)  # 2.5726 kg/m³
    assert float(gi.incompressible_nozzle_flow_kg_s(AREA, CD, rho_4bar, 4.5e5, 0.5e5)) == pytest.approx(2.2954e-3,
                                                                                                       rel=1e-4)
    assert float(gi.incompressible_nozzle_flow_kg_s(AREA, CD, rho_4bar, 0.5e5, 0.6e5)) == 0.0  # no reverse flow


def test_regulator_three_to_five_bar_above_the_manifold_chokes_the_nozzle():
    """p_m/p_reg ≈ 0.1-0.2 < 0.54: the compressible flow does not change with p_m; eq. 47 does (by 12 %)."""
    p_reg, t_gas = 4.5e5, 300.0
    choked = [float(gi.choked_nozzle_flow_kg_s(AREA, CD, p_reg, t_gas, p)) for p in (0.3e5, 0.9e5)]
    assert choked[0] == pytest.approx(choked[1], rel=1e-12)
    rho = p_reg / (gi.METHANE_GAS_CONSTANT_J_KGK * t_gas)
    incompressible = [float(gi.incompressible_nozzle_flow_kg_s(AREA, CD, rho, p_reg, p)) for p in (0.3e5, 0.9e5)]
    assert incompressible[0] / incompressible[1] == pytest.approx(np.sqrt(4.2 / 3.6), rel=1e-12)


def test_gas_per_injection_is_eq_23():
    omega = 1500 * np.pi / 30
    m = float(gi.gas_per_injection_kg(60e-3, omega, 4, 1.0, 17.24))
    assert m == pytest.approx(60e-3 / 17.24 / 25.0 * 2 / 4)  # N = 25 rev/s


def test_stratification_and_backflow_limits():
    """ζ_f = 2 for pure air, → 1 as the charge becomes all gas; φ = 0 means no backflow (eq. 48-54)."""
    assert float(gi.stratification_ratio(1.0, 0.0)) == 2.0
    assert float(gi.stratification_ratio(1e-9, 1.0)) == pytest.approx(1.0, abs=1e-8)
    assert float(gi.trapped_charge_kg(0.5e-3, 0.03e-3, 0.0)) == pytest.approx(0.53e-3)
    m_a, m_g, phi = 0.5e-3, 0.03e-3, 0.05
    # ζ_f = (1.0 + 0.03)/0.53 = 1.943396, m_bf = 0.05·1.943396·0.5e-3 = 4.85849e-5 kg
    assert float(gi.backflow_mass_kg(m_a, m_g, phi)) == pytest.approx(4.85849e-5, rel=1e-5)
    zeta = np.asarray(gi.stratification_ratio(1e-3, 1e-3 * np.geomspace(1e-6, 1e6, 121)))
    assert np.all((zeta >= 1.0) & (zeta <= 2.0)) and np.all(np.diff(zeta) < 0.0)  # falls from 2 to 1 with gas
    assert float(gi.trapped_charge_kg(m_a, m_g, phi)) < m_a + m_g
