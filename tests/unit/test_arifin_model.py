"""Arifin et al.'s reduced model (eq. 139-142) as printed, against the exact linearisation of
cng-4hf1 at 1500 rpm and 150 N·m: where the paper's terms are right but incomplete, putting back
what it leaves out gives the exact entry; where they are wrong, the table says so."""

import math
import warnings

import numpy as np
import pytest

from enginelab import presets
from enginelab.analysis.arifin_model import arifin_model, comparison, exact_counterpart
from enginelab.analysis.operating_point import trim
from enginelab.errors import ParameterError

PEDAL, LOAD, SPEED = "idle.pedal_angle_rad", "crankshaft.load_torque_nm", "crankshaft.speed_rad_s"


@pytest.fixture(scope="module")
def engine():
    return presets.load("cng-4hf1")


@pytest.fixture(scope="module")
def models(engine):
    point = trim(engine.system, engine.params, {SPEED: 1500 * np.pi / 30}, [PEDAL], {LOAD: 150.0},
                 guess={PEDAL: engine.operating_point[PEDAL]})
    paper = arifin_model(engine.system, engine.params, point)
    with warnings.catch_warnings():  # the λ loop's kink; the entries compared here are smooth
        warnings.simplefilter("ignore")
        exact = exact_counterpart(engine.system, engine.params, point)
    return paper, exact, {row["entry"]: row for row in comparison(paper, exact)}


def test_the_throttle_gain_is_exact_once_its_missing_factors_are_back(engine, models):
    """Eq. 139's throttle term times R T_m / V_m (the manifold's filling, eq. 110) and (R T_0)^(3/2)
    (√(R T_0) of the orifice, eq. 118, where (R T_0)² is printed) is the exact ∂ṗ_m/∂θ."""
    paper, _, rows = models
    c = paper.constants
    filling = c["R_j_kgk"] * c["T_c_k"] / engine.params["manifold"].volume_m3
    corrected = rows["B[p_m, θ]"]["paper"] * filling * (c["R_j_kgk"] * c["T_0_k"]) ** 1.5
    assert corrected == pytest.approx(rows["B[p_m, θ]"]["exact"], rel=1e-12)
    assert rows["B[p_m, θ]"]["ratio"] < 1e-14  # as printed: fifteen orders too small


def test_the_torque_slope_is_the_indicated_torques_plus_the_pumping_loss(models):
    """Eq. 140's ∂Ṅ/∂p_m (the indicated torque, proportional to p_m) plus the pumping loss's
    slope V_d/(4π) per I_c is the exact one; eq. 142's torque row, the same."""
    paper, _, rows = models
    c = paper.constants
    pumping = c["V_d_m3"] / (4 * math.pi)
    assert rows["A[N, p_m]"]["paper"] * c["I_c_kg_m2"] + pumping == pytest.approx(
        rows["C[Γ_eng, p_m]"]["exact"], rel=1e-10)
    assert rows["A[N, p_m]"]["exact"] * c["I_c_kg_m2"] == pytest.approx(rows["C[Γ_eng, p_m]"]["exact"], rel=1e-10)
    assert 0.85 < rows["C[Γ_eng, p_m]"]["ratio"] < 0.95


def test_the_charge_flow_needs_the_speed_on_its_air_part(models):
    """Eq. 141's ∂ṁ_c/∂p_m with the air's part multiplied by N (rpm) is the exact slope of the
    trapped charge flow, within the backflow's share (the paper's m_c keeps all the air)."""
    paper, _, rows = models
    c = paper.constants
    density = c["eta_v"] * c["V_d_m3"] / (120 * c["R_j_kgk"] * c["T_c_k"])
    corrected = density * (c["N_rpm"] + 2 / (c["L_SR"] * c["lambda"] * c["CC"]))
    assert corrected == pytest.approx(rows["∂ṁ_c/∂p_m"]["exact"], rel=2e-3)
    assert rows["∂ṁ_c/∂p_m"]["ratio"] == pytest.approx(1 / c["N_rpm"], rel=0.05)


def test_the_printed_signs_make_the_manifold_unstable_and_the_load_accelerate(models):
    paper, exact, rows = models
    assert rows["A[p_m, p_m]"]["paper"] > 0 > rows["A[p_m, p_m]"]["exact"]
    assert rows["B[N, Γ_load]"]["paper"] == pytest.approx(-rows["B[N, Γ_load]"]["exact"], rel=1e-12)
    assert rows["A[p_m, N]"]["paper"] == 0 and rows["A[p_m, N]"]["exact"] < 0  # more speed, more outflow
    assert max(np.linalg.eigvals(paper.A).real) > 0  # the printed model is unstable
    assert np.isnan(rows["C[Γ_eng, m_c]"]["exact"])  # m_c is no state of the engine


def test_a_preset_without_gas_injection_is_refused():
    engine = presets.load("si-2l")
    with pytest.raises(ParameterError, match="must be a CNG engine"):
        exact_counterpart(engine.system, engine.params, None)
