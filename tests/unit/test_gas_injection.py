"""CNG injection from the regulator and charge backflow (Arifin et al. eq. 23-25, 47-54)."""

import numpy as np
import pytest

from enginelab.physics import gas_injection as gi
from enginelab.units import MOLAR_GAS_CONSTANT_J_MOLK

AREA, CD = 2.0e-6, 0.8


def test_methane_gas_constant_from_its_molar_mass():
    assert gi.METHANE_GAS_CONSTANT_J_KGK == pytest.approx(MOLAR_GAS_CONSTANT_J_MOLK / 16.043e-3, rel=1e-4)


def test_incompressible_nozzle_is_eq_47():
    rho = 4.0e5 / (gi.METHANE_GAS_CONSTANT_J_KGK * 300.0)  # regulator gas at 4 bar, 300 K
    flow = float(gi.incompressible_nozzle_flow_kg_s(AREA, CD, rho, 4.5e5, 0.5e5))
    assert flow == pytest.approx(AREA * CD * np.sqrt(2 * rho * 4.0e5))
    assert float(gi.incompressible_nozzle_flow_kg_s(AREA, CD, rho, 0.5e5, 0.6e5)) == 0.0  # no reverse flow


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
    assert float(gi.backflow_mass_kg(m_a, m_g, phi)) == pytest.approx(phi * (2 * m_a + m_g) / (m_a + m_g) * m_a)
    assert float(gi.trapped_charge_kg(m_a, m_g, phi)) < m_a + m_g
