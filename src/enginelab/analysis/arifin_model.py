"""Arifin et al.'s reduced state-space model of the CNG-converted diesel engine (eq. 139-142),
evaluated as printed on a CNG preset's parameters at an operating point, and put beside the
exact linearisation of the nonlinear engine there (docs/models/linearisation.md discusses where
and why the two differ).

States p_m (Pa), N (rad/s) and m_c (kg); inputs θ (rad) and Γ_load (N·m); output Γ_eng (N·m).
Each constant of the equations is the engine's own where the engine has it. The paper leaves some
of them open; they are read as follows:

- N is in rpm where it multiplies a flow with the 120 (2 revolutions per cycle × 60 s per minute)
  and in rad/s in the law of motion (eq. 128), as the nomenclature gives it;
- K_th = dA/dθ and K_γ = Ψ(p_m/p_0), the flow function of eq. 113, at the point: the factors
  κ_θ(θ) and κ_γ of the throttle flow the term linearises (eq. 119). Eq. 139 prints a third factor
  K_f beside them (not the friction coefficient K_f of eq. 131; eq. 137 has K_v alone in place of
  both it and K_γ); the paper defines it nowhere and gives no value, and eq. 119 has no factor it
  could stand for, so it is 1 (the value that keeps eq. 139 the linearised eq. 119), an
  assumption of this reading, not a figure of the paper;
- c_v ΔT is set so that eq. 130 gives the engine's indicated torque at the point;
- K_f is the slope of the friction torque with speed; K_l = 1, the paper's "loading coefficient";
- ζ_f is eq. 52 at the point, and φ̇ = 0, since the backflow share φ is a constant;
- C_v = c_v = R/(κ - 1) of air, and the θ of eq. 142 (φ in eq. 138) is the throttle angle as printed.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import numpy as np

from ..core.system import System, SystemParams
from ..errors import ParameterError, Problem
from ..physics import flow, torque
from .operating_point import LinearModel, OperatingPoint, linearize, signals_at

#: the model's states and inputs, in the exact linearisation's names where it has them
STATES = ("manifold.pressure_pa", "crankshaft.speed_rad_s", "charge_mass_kg")
INPUTS = ("throttle_angle_rad", "crankshaft.load_torque_nm")
#: the signals of the nonlinear engine the comparison reads
PEDAL, THROTTLE_ANGLE, TORQUE = "idle.pedal_angle_rad", "idle.throttle_angle_rad", "combustion.torque_nm"
CHARGE_FLOWS = ("backflow.trapped_air_kg_s", "gas_injectors.gas_flow_kg_s")
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


@dataclasses.dataclass(frozen=True)
class ArifinModel:
    """ẋ = A x + B u, Γ_eng = C x of eq. 139-142 (states :data:`STATES`, inputs :data:`INPUTS`) and
    the value of each constant in them."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    constants: dict[str, float]


def arifin_model(system: System, params: SystemParams, op: OperatingPoint) -> ArifinModel:
    """Eq. 139-142 evaluated on a CNG engine (the ``cng_engine`` assembly) at ``op``, each constant
    read as the module docstring says."""
    _check_cng(system)
    signals = signals_at(system, params, op)
    throttle, air, combustion = params["throttle"], params["air"], params["combustion"]
    pressure, speed = op.states["manifold.pressure_pa"], op.states["crankshaft.speed_rad_s"]
    rpm = speed * RPM_PER_RAD_S
    gas_constant, temperature = params["manifold"].gas_constant_j_kgk, float(signals["manifold.temperature_k"])
    eta_v, displacement = float(signals["air.volumetric_eff"]), air.displacement_m3
    angle = float(signals[THROTTLE_ANGLE])
    losses_pa = (torque.friction_mep_pa(speed, combustion.friction_constant_pa, combustion.friction_linear_pa,
                                        combustion.friction_quadratic_pa)
                 + torque.pumping_mep_pa(combustion.exhaust_pressure_pa, pressure))
    indicated_nm = float(signals[TORQUE]) + float(torque.torque_from_mep_nm(losses_pa, displacement))
    air_flow, gas_flow = float(signals["air.air_flow_kg_s"]), float(signals["gas_injectors.gas_flow_kg_s"])

    def friction_nm(w):
        return torque.torque_from_mep_nm(torque.friction_mep_pa(w, combustion.friction_constant_pa,
                                                                combustion.friction_linear_pa,
                                                                combustion.friction_quadratic_pa), displacement)
    c = {
        "eta_v": eta_v, "V_d_m3": displacement, "N_rpm": rpm, "R_j_kgk": gas_constant, "T_c_k": temperature,
        "C_D": throttle.discharge_coefficient_ratio, "P_0_pa": throttle.ambient_pressure_pa,
        "T_0_k": throttle.ambient_temperature_k,
        "K_th_m2_rad": float(jax.grad(flow.throttle_open_area_m2)(angle, throttle.bore_m, throttle.shaft_m,
                                                                  throttle.closed_angle_rad)),
        "K_gamma": float(flow.flow_function(pressure / throttle.ambient_pressure_pa, throttle.heat_capacity_ratio,
                                            throttle.laminar_pressure_ratio)),
        "K_f_throttle": 1.0,  # eq. 139's undefined third factor of the throttle term (module docstring)
        "c_v_delta_t_j_kg": 240.0 * math.pi * gas_constant * temperature * indicated_nm / (eta_v * displacement
                                                                                         * pressure),
        "K_f_nm_s": float(jax.grad(friction_nm)(speed)) + params["crankshaft"].friction_nm_s,
        "K_l": 1.0, "I_c_kg_m2": params["crankshaft"].inertia_kg_m2,
        "L_SR": combustion.stoichiometric_afr_ratio, "lambda": float(signals["combustion.lambda_ratio"]),
        "CC": params["gas_injectors"].cylinder_count,
        "zeta_f": (2.0 * air_flow + gas_flow) / (air_flow + gas_flow), "phi_dot_per_s": 0.0,
        "c_v_j_kgk": gas_constant / (params["manifold"].heat_capacity_ratio - 1.0), "theta_rad": angle,
    }
    # η_v V_d / (120 R T_c), the speed-density factor every equation shares (rpm, kg/(Pa·min))
    density = c["eta_v"] * c["V_d_m3"] / (120.0 * c["R_j_kgk"] * c["T_c_k"])
    richness = 2.0 / (c["L_SR"] * c["lambda"] * c["CC"])
    a = np.array([
        [density * c["N_rpm"], 0.0, 0.0],  # eq. 139
        [density * c["c_v_delta_t_j_kg"] / (2.0 * math.pi) / c["I_c_kg_m2"], -c["K_f_nm_s"] / c["I_c_kg_m2"], 0.0],
        [density * (richness + 1.0), 0.0, -c["phi_dot_per_s"] * c["zeta_f"]],  # eq. 141
    ])
    b = np.array([
        [c["C_D"] * c["P_0_pa"] / (c["R_j_kgk"] * c["T_0_k"]) ** 2 * c["K_f_throttle"] * c["K_gamma"]
         * c["K_th_m2_rad"], 0.0],
        [0.0, c["K_l"] / c["I_c_kg_m2"]],  # eq. 140
        [0.0, 0.0],
    ])
    output = np.array([[density * c["c_v_delta_t_j_kg"] / (2.0 * math.pi) * (1.0 + richness / c["N_rpm"]), 0.0,
                        -c["c_v_j_kgk"] * c["N_rpm"] * c["theta_rad"] * c["zeta_f"] / (2.0 * math.pi)]])  # eq. 142
    return ArifinModel(a, b, output, c)


def exact_counterpart(system: System, params: SystemParams, op: OperatingPoint) -> LinearModel:
    """The exact linearisation of the same engine at ``op`` from the pedal and the load to the
    speed, the torque, the charge flows and the throttle angle (the paper's model takes the
    throttle angle as its input; above idle the pedal sets it one to one)."""
    _check_cng(system)
    return linearize(system, params, op, [PEDAL, INPUTS[1]],
                     [TORQUE, *CHARGE_FLOWS, THROTTLE_ANGLE, "manifold.temperature_k"])


def comparison(paper: ArifinModel, exact: LinearModel) -> list[dict]:
    """The entries of A, B and C side by side: the paper's (as printed), the exact linearisation's
    (both in SI units), the ratio and what makes them differ. m_c is not a state of the nonlinear
    engine (the charge is not stored in a mean-value model): the paper's ∂ṁ_c/∂p_m stands beside
    the exact slope of the trapped charge flow."""
    state = {name: exact.state_names.index(name) for name in STATES[:2]}
    output = {name: exact.output_names.index(name) for name in (TORQUE, *CHARGE_FLOWS, THROTTLE_ANGLE)}
    throttle_per_pedal = exact.D[output[THROTTLE_ANGLE], 0]
    p, n = state["manifold.pressure_pa"], state["crankshaft.speed_rad_s"]
    charge = exact.C[output[CHARGE_FLOWS[0]]] + exact.C[output[CHARGE_FLOWS[1]]]
    rows = [
        ("A[p_m, p_m]", "139", paper.A[0, 0], exact.A[p, p], "1/s",
         "printed + sign, and kg/(Pa·s): a flow per pressure; R T_c / V_m (eq. 110) is missing"),
        ("A[p_m, N]", "139", paper.A[0, 1], exact.A[p, n], "Pa/rad",
         "missing: the flow into the cylinders grows with speed (N is read as a fixed coefficient)"),
        ("A[N, p_m]", "140", paper.A[1, 0], exact.A[n, p], "1/(Pa·s²)",
         "the indicated torque's slope; the exact (brake) one adds the pumping loss's, V_d/(4π I_c)"),
        ("A[N, N]", "140", paper.A[1, 1], exact.A[n, n], "1/s",
         "friction only; in the exact slope the charge per cycle, rising with η_v toward its peak, outweighs it"),
        ("B[p_m, θ]", "139", paper.B[0, 0], exact.B[p, 0] / throttle_per_pedal, "Pa/(rad·s)",
         "(R T_0)² where the orifice has √(R T_0), and R T_m / V_m missing"),
        ("B[N, Γ_load]", "140", paper.B[1, 1], exact.B[n, 1], "1/(kg·m²)",
         "printed + K_l Γ_load: the load accelerates the engine unless K_l = -1"),
        ("∂ṁ_c/∂p_m", "141", paper.A[2, 0], charge[p], "kg/(Pa·s)",
         "the air's part lacks its factor N (rpm) that the gas's part cancels"),
        ("C[Γ_eng, p_m]", "142", paper.C[0, 0], exact.C[output[TORQUE], p], "N·m/Pa",
         "indicated torque; the exact (brake) slope adds the pumping loss"),
        ("C[Γ_eng, N]", "142", paper.C[0, 1], exact.C[output[TORQUE], n], "N·m·s/rad",
         "missing: friction and η_v change the torque with speed"),
        ("C[Γ_eng, m_c]", "142", paper.C[0, 2], math.nan, "N·m/kg",
         "no counterpart (m_c is no state); c_v N θ ζ_f / 2π has no unit of torque per mass"),
    ]
    return [{"entry": entry, "equation": equation, "paper": float(ours), "exact": float(theirs),
             "ratio": float(ours / theirs) if theirs != 0 and np.isfinite(theirs) else math.nan, "unit": unit,
             "why": why}
            for entry, equation, ours, theirs, unit, why in rows]


def cng_problems(system: System, field: str = "system", value: str | None = None) -> list[Problem]:
    """Why ``system`` cannot carry the paper's model (nothing: an empty list): the signals of the
    cng_engine assembly it lacks."""
    missing = [name for name in (PEDAL, THROTTLE_ANGLE, TORQUE, *CHARGE_FLOWS)
               if name not in system.outputs and name not in system.inputs]
    return [Problem(field, value or system.name, "must be a CNG engine (the cng_engine assembly, as cng-4hf1): it "
                    f"has no {', '.join(missing)}")] if missing else []


def _check_cng(system: System) -> None:
    problems = cng_problems(system)
    if problems:
        raise ParameterError(problems)
