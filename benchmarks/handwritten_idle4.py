"""Hand transcription of enginelab's preset "idle-4" into numba, for the benchmarks.

This module has no physics of its own: it writes out, by hand, the equations that enginelab's
components evaluate for the system of :func:`enginelab.assemblies.idle_engine` — idle-speed
control, linear throttle, isothermal manifold, mapped cylinder air with the residual-gas factor,
feed-forward injection, injectors, x–τ wall film, spark combustion and crankshaft — as plain
scalar code compiled by numba. The equations and their sources are in the components' and the
physics functions' docstrings (``src/enginelab/components/*.py``, ``src/enginelab/physics/*.py``);
the numbers come from the preset's parameters through :func:`parameters`, never typed in here.

It serves two purposes in the benchmarks: a fixed-step run (:func:`euler`, :func:`rk4`) as fast as
a hand-written loop gets, the limit for enginelab's compiled runs, and a fast right-hand side
(:func:`rhs`, :func:`rhs_into`) for scipy's ``solve_ivp``.

It must be kept in step with the components: a change to any of their equations, to the wiring
of ``idle_engine`` or to the integrators' conventions has to be made here too. ``python
benchmarks/handwritten_idle4.py`` runs :func:`check`, which compares the transcription with
enginelab's own Euler and RK4 runs (a difference beyond rounding means the two have drifted apart)
and times both.

Arithmetic follows enginelab's operation order, including its preparation stage
(:mod:`enginelab.core.preparation`), which evaluates what depends on the parameters alone once and turns
a division by such a value into a multiplication by its reciprocal; :func:`parameters` holds those
prepared values. Beyond that, the only liberty taken is to skip a branch whose value is discarded
(enginelab evaluates both sides of a ``where``): the choked flow function is its value at the
critical pressure ratio, prepared once. (Nor is the NaN propagation of ``jnp.minimum`` and
``jnp.maximum`` copied: a run that meets a NaN has diverged in either.)

States, in enginelab's order: ``idle.speed_error_integral_rad``, ``manifold.pressure_pa``,
``film.film_mass_kg``, ``crankshaft.speed_rad_s`` (:data:`STATES`). Inputs:
``idle.pedal_angle_rad``, ``crankshaft.load_torque_nm``, ``injectors.battery_voltage_v``.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

#: enginelab's state names, in the order of the state vectors here
STATES = ("idle.speed_error_integral_rad", "manifold.pressure_pa", "film.film_mass_kg", "crankshaft.speed_rad_s")
LOAD = "crankshaft.load_torque_nm"
PEDAL = "idle.pedal_angle_rad"
BATTERY = "injectors.battery_voltage_v"

# constants of the equations (not parameters), as enginelab's preparation stage computes them
_INV_4PI = 1.0 / (4.0 * math.pi)  # a division by 4π becomes this multiplication
_INV_2PI = 1.0 / (2.0 * math.pi)
_INV_1000 = 1.0 / 1000.0
_FOUR_PI = 4.0 * math.pi
_SIXTH, _THIRD = 1.0 / 6.0, 1.0 / 3.0  # RK4 weights, as in enginelab.core.integrators.METHODS

# ---- the parameter vector: index of each entry (see parameters() for what each one is) -----------
_NAMES = (
    # idle-speed control (components/ecu.py: IdleSpeedControl)
    "IDLE_SPEED_RAD_S", "IDLE_CLOSED_ANGLE_RAD", "IDLE_GAIN_S", "IDLE_INV_INTEGRAL_TIME_1_S",
    "IDLE_MAX_OPENING_RAD", "IDLE_SPARK_RESERVE_RAD", "IDLE_SPARK_GAIN_S",
    # throttle (components/throttle.py: LinearThrottle; physics/flow.py)
    "THR_AREA_SLOPE_M2_RAD", "THR_LEAKAGE_AREA_M2", "THR_DISCHARGE_RATIO", "THR_AMBIENT_PRESSURE_PA",
    "THR_SQRT_RT_AMBIENT_M_S", "THR_SQRT_RT_MANIFOLD_M_S", "THR_CRITICAL_RATIO", "THR_CHOKED_PSI",
    "THR_INV_KAPPA", "THR_PSI_COEFF", "THR_LAMINAR_RATIO", "THR_LAMINAR_LINEAR", "THR_LAMINAR_CUBIC",
    # isothermal manifold (components/manifold.py; physics/manifold.py)
    "MAN_TEMPERATURE_K", "MAN_PRESSURE_GAIN_PA_KG",
    # mapped cylinder air (components/cylinders.py: MappedCylinderAir; physics/cylinder_charge.py)
    "AIR_MAP_SPEED_0_RAD_S", "AIR_MAP_SPEED_1_RAD_S", "AIR_MAP_INV_SPEED_SPAN_S_RAD",
    "AIR_MAP_PRESSURE_0_PA", "AIR_MAP_PRESSURE_1_PA", "AIR_MAP_INV_PRESSURE_SPAN_1_PA",
    "AIR_MAP_EFF_00", "AIR_MAP_EFF_01", "AIR_MAP_EFF_10", "AIR_MAP_EFF_11",
    "AIR_CLEARANCE_RATIO", "AIR_EXHAUST_PRESSURE_PA", "AIR_INV_KAPPA", "AIR_DISPLACEMENT_M3",
    "AIR_INV_RT_MANIFOLD_KG_J",
    # feed-forward fuel control (components/ecu.py: FeedforwardFuelControl; physics/injection.py)
    "ECU_INV_AFR_LAMBDA", "ECU_CYLINDERS", "ECU_INV_OPEN_FLOW_S_KG", "ECU_DEAD_TIME_V_S",
    # injectors (components/fuel.py: Injectors)
    "INJ_OPEN_FLOW_KG_S", "INJ_CYLINDERS", "INJ_DEAD_TIME_V_S",
    # wall film (components/fuel.py: FuelFilm; physics/fuel_film.py)
    "FILM_DEPOSIT_FRAC", "FILM_PASSING_FRAC", "FILM_INV_EVAPORATION_TIME_1_S",
    # spark combustion (components/cylinders.py: SparkCombustion; physics/torque.py)
    "CMB_AFR", "CMB_INV_AFR", "CMB_LOWER_HEATING_VALUE_J_KG", "CMB_INDICATED_EFF", "CMB_EFF_SLOPE_S_RAD",
    "CMB_BEST_LAMBDA", "CMB_INV_LAMBDA_WIDTH", "CMB_INV_SPARK_WIDTH_1_RAD", "CMB_FRICTION_CONSTANT_PA",
    "CMB_FRICTION_LINEAR_PA", "CMB_FRICTION_QUADRATIC_PA", "CMB_EXHAUST_PRESSURE_PA", "CMB_DISPLACEMENT_M3",
    # crankshaft (components/crankshaft.py; physics/crankshaft.py)
    "CRK_LOAD_RATIO", "CRK_FRICTION_NM_S", "CRK_INV_INERTIA_1_KG_M2",
    # the constant inputs of a fixed-step run (euler, rk4)
    "RUN_PEDAL_ANGLE_RAD", "RUN_BATTERY_VOLTAGE_V",
)
(IDLE_SPEED_RAD_S, IDLE_CLOSED_ANGLE_RAD, IDLE_GAIN_S, IDLE_INV_INTEGRAL_TIME_1_S,
 IDLE_MAX_OPENING_RAD, IDLE_SPARK_RESERVE_RAD, IDLE_SPARK_GAIN_S,
 THR_AREA_SLOPE_M2_RAD, THR_LEAKAGE_AREA_M2, THR_DISCHARGE_RATIO, THR_AMBIENT_PRESSURE_PA,
 THR_SQRT_RT_AMBIENT_M_S, THR_SQRT_RT_MANIFOLD_M_S, THR_CRITICAL_RATIO, THR_CHOKED_PSI,
 THR_INV_KAPPA, THR_PSI_COEFF, THR_LAMINAR_RATIO, THR_LAMINAR_LINEAR, THR_LAMINAR_CUBIC,
 MAN_TEMPERATURE_K, MAN_PRESSURE_GAIN_PA_KG,
 AIR_MAP_SPEED_0_RAD_S, AIR_MAP_SPEED_1_RAD_S, AIR_MAP_INV_SPEED_SPAN_S_RAD,
 AIR_MAP_PRESSURE_0_PA, AIR_MAP_PRESSURE_1_PA, AIR_MAP_INV_PRESSURE_SPAN_1_PA,
 AIR_MAP_EFF_00, AIR_MAP_EFF_01, AIR_MAP_EFF_10, AIR_MAP_EFF_11,
 AIR_CLEARANCE_RATIO, AIR_EXHAUST_PRESSURE_PA, AIR_INV_KAPPA, AIR_DISPLACEMENT_M3,
 AIR_INV_RT_MANIFOLD_KG_J,
 ECU_INV_AFR_LAMBDA, ECU_CYLINDERS, ECU_INV_OPEN_FLOW_S_KG, ECU_DEAD_TIME_V_S,
 INJ_OPEN_FLOW_KG_S, INJ_CYLINDERS, INJ_DEAD_TIME_V_S,
 FILM_DEPOSIT_FRAC, FILM_PASSING_FRAC, FILM_INV_EVAPORATION_TIME_1_S,
 CMB_AFR, CMB_INV_AFR, CMB_LOWER_HEATING_VALUE_J_KG, CMB_INDICATED_EFF, CMB_EFF_SLOPE_S_RAD,
 CMB_BEST_LAMBDA, CMB_INV_LAMBDA_WIDTH, CMB_INV_SPARK_WIDTH_1_RAD, CMB_FRICTION_CONSTANT_PA,
 CMB_FRICTION_LINEAR_PA, CMB_FRICTION_QUADRATIC_PA, CMB_EXHAUST_PRESSURE_PA, CMB_DISPLACEMENT_M3,
 CRK_LOAD_RATIO, CRK_FRICTION_NM_S, CRK_INV_INERTIA_1_KG_M2,
 RUN_PEDAL_ANGLE_RAD, RUN_BATTERY_VOLTAGE_V) = range(len(_NAMES))
#: number of entries of the parameter vector
PARAMETER_COUNT = len(_NAMES)


def _isentropic_flow_function(pressure_ratio: float, kappa: float) -> float:
    """Ψ(Π) = √(2κ/(κ-1) a (a - Π)), a = Π^(1/κ), in enginelab's operation order (physics/flow.py)."""
    a = pressure_ratio ** (1.0 / kappa)
    return math.sqrt(2.0 * kappa / (kappa - 1.0) * a * (a - pressure_ratio))


def laminar_coefficients(laminar_ratio: float, kappa: float) -> tuple[float, float]:
    """(a, b) of the laminar branch Ψ = s (a + b s²), s = 1 - Π, above Π_l (physics/flow.py): the
    cubic with Ψ(1) = 0 and no curvature there that meets Ψ(Π) of eq. 4 at Π_l in value and slope,
    the slope dΨ/dΠ = κ'(a'(2a - Π) - a)/(2Ψ) with κ' = 2κ/(κ-1), a = Π^(1/κ), a' = a/(κΠ)."""
    width = 1.0 - laminar_ratio
    psi = _isentropic_flow_function(laminar_ratio, kappa)
    a = laminar_ratio ** (1.0 / kappa)
    slope = 2.0 * kappa / (kappa - 1.0) * (a / (kappa * laminar_ratio) * (2.0 * a - laminar_ratio) - a) / (2.0 * psi)
    steepness = -slope
    secant = psi / width
    return 0.5 * (3.0 * secant - steepness), 0.5 * (steepness - secant) / width ** 2


def parameters(params, inputs=None) -> np.ndarray:
    """The flat float64 parameter vector of the transcription from enginelab's parameters of
    idle-4 (``params``: component name -> Params, e.g. ``presets.load("idle-4").params``),
    with the values that depend on parameters alone prepared as enginelab prepares them (reciprocals
    of divisors, products, the flow function's constants). The entries are indexed by this
    module's constants (``MAN_PRESSURE_GAIN_PA_KG`` …).

    ``inputs`` (e.g. the preset's ``operating_point``) gives the constant pedal angle and battery
    voltage of the fixed-step runs :func:`euler` and :func:`rk4`; without it the pedal is released
    (0 rad) and the battery at the injectors' nominal voltage. Only a 2 × 2 volumetric-efficiency
    map (the preset's) is transcribed; another map size raises ValueError."""
    idle, thr, man, air = params["idle"], params["throttle"], params["manifold"], params["air"]
    ecu, inj, film, cmb, crk = params["ecu"], params["injectors"], params["film"], params["combustion"], \
        params["crankshaft"]
    speeds, pressures = tuple(map(float, air.map_speed_rad_s)), tuple(map(float, air.map_pressure_pa))
    table = np.asarray(air.map_volumetric_eff, dtype=float)
    if len(speeds) != 2 or len(pressures) != 2 or table.shape != (2, 2):
        raise ValueError(f"the transcription has a 2 × 2 volumetric-efficiency map, not {table.shape}")
    inputs = dict(inputs or {})
    f = float
    p = np.full(PARAMETER_COUNT, np.nan)
    # idle-speed control
    p[IDLE_SPEED_RAD_S] = f(idle.idle_speed_rad_s)
    p[IDLE_CLOSED_ANGLE_RAD] = f(idle.closed_angle_rad)
    p[IDLE_GAIN_S] = f(idle.proportional_gain_s)
    p[IDLE_INV_INTEGRAL_TIME_1_S] = 1.0 / f(idle.integral_time_s)
    p[IDLE_MAX_OPENING_RAD] = f(idle.max_opening_rad)
    p[IDLE_SPARK_RESERVE_RAD] = f(idle.spark_reserve_rad)
    p[IDLE_SPARK_GAIN_S] = f(idle.spark_gain_s)
    # throttle: the orifice flow between ambient and the manifold (whose temperature is a parameter)
    kappa = f(thr.heat_capacity_ratio)
    laminar = f(thr.laminar_pressure_ratio)
    critical = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    p[THR_AREA_SLOPE_M2_RAD] = f(thr.area_slope_m2_rad)
    p[THR_LEAKAGE_AREA_M2] = f(thr.leakage_area_m2)
    p[THR_DISCHARGE_RATIO] = f(thr.discharge_coefficient_ratio)
    p[THR_AMBIENT_PRESSURE_PA] = f(thr.ambient_pressure_pa)
    p[THR_SQRT_RT_AMBIENT_M_S] = math.sqrt(f(thr.gas_constant_j_kgk) * f(thr.ambient_temperature_k))
    p[THR_SQRT_RT_MANIFOLD_M_S] = math.sqrt(f(thr.gas_constant_j_kgk) * f(man.initial_temperature_k))
    p[THR_CRITICAL_RATIO] = critical
    p[THR_CHOKED_PSI] = _isentropic_flow_function(min(critical, laminar), kappa)
    p[THR_INV_KAPPA] = 1.0 / kappa
    p[THR_PSI_COEFF] = 2.0 * kappa / (kappa - 1.0)
    p[THR_LAMINAR_RATIO] = laminar
    p[THR_LAMINAR_LINEAR], p[THR_LAMINAR_CUBIC] = laminar_coefficients(laminar, kappa)
    # isothermal manifold: dp/dt = (R ϑ / V)(ṁ_in - ṁ_out)
    p[MAN_TEMPERATURE_K] = f(man.initial_temperature_k)
    p[MAN_PRESSURE_GAIN_PA_KG] = f(man.gas_constant_j_kgk) * f(man.initial_temperature_k) / f(man.volume_m3)
    # cylinder air: η_v from the map, times the residual-gas factor
    p[AIR_MAP_SPEED_0_RAD_S], p[AIR_MAP_SPEED_1_RAD_S] = speeds
    p[AIR_MAP_INV_SPEED_SPAN_S_RAD] = 1.0 / (speeds[1] - speeds[0])
    p[AIR_MAP_PRESSURE_0_PA], p[AIR_MAP_PRESSURE_1_PA] = pressures
    p[AIR_MAP_INV_PRESSURE_SPAN_1_PA] = 1.0 / (pressures[1] - pressures[0])
    p[AIR_MAP_EFF_00], p[AIR_MAP_EFF_01] = table[0]
    p[AIR_MAP_EFF_10], p[AIR_MAP_EFF_11] = table[1]
    p[AIR_CLEARANCE_RATIO] = f(air.clearance_ratio)
    p[AIR_EXHAUST_PRESSURE_PA] = f(air.exhaust_pressure_pa)
    p[AIR_INV_KAPPA] = 1.0 / f(air.heat_capacity_ratio)
    p[AIR_DISPLACEMENT_M3] = f(air.displacement_m3)
    p[AIR_INV_RT_MANIFOLD_KG_J] = 1.0 / (f(air.gas_constant_j_kgk) * f(man.initial_temperature_k))
    # feed-forward fuel control, with what the ECU believes about its injectors
    believed = ecu.injector
    p[ECU_INV_AFR_LAMBDA] = 1.0 / (f(ecu.stoichiometric_afr_ratio) * f(ecu.target_lambda_ratio))
    p[ECU_CYLINDERS] = f(believed.cylinder_count)
    p[ECU_INV_OPEN_FLOW_S_KG] = 1.0 / _open_flow_kg_s(believed)
    p[ECU_DEAD_TIME_V_S] = f(believed.nominal_dead_time_s) * f(believed.nominal_voltage_v)
    # injectors
    p[INJ_OPEN_FLOW_KG_S] = _open_flow_kg_s(inj)
    p[INJ_CYLINDERS] = f(inj.cylinder_count)
    p[INJ_DEAD_TIME_V_S] = f(inj.nominal_dead_time_s) * f(inj.nominal_voltage_v)
    # wall film
    p[FILM_DEPOSIT_FRAC] = f(film.deposit_frac)
    p[FILM_PASSING_FRAC] = 1.0 - f(film.deposit_frac)
    p[FILM_INV_EVAPORATION_TIME_1_S] = 1.0 / f(film.evaporation_time_s)
    # spark combustion
    p[CMB_AFR] = f(cmb.stoichiometric_afr_ratio)
    p[CMB_INV_AFR] = 1.0 / f(cmb.stoichiometric_afr_ratio)
    p[CMB_LOWER_HEATING_VALUE_J_KG] = f(cmb.lower_heating_value_j_kg)
    p[CMB_INDICATED_EFF] = f(cmb.indicated_eff)
    p[CMB_EFF_SLOPE_S_RAD] = f(cmb.efficiency_slope_s_rad)
    p[CMB_BEST_LAMBDA] = f(cmb.best_lambda_ratio)
    p[CMB_INV_LAMBDA_WIDTH] = 1.0 / f(cmb.lambda_width_ratio)
    p[CMB_INV_SPARK_WIDTH_1_RAD] = 1.0 / f(cmb.spark_width_rad)
    p[CMB_FRICTION_CONSTANT_PA] = f(cmb.friction_constant_pa)
    p[CMB_FRICTION_LINEAR_PA] = f(cmb.friction_linear_pa)
    p[CMB_FRICTION_QUADRATIC_PA] = f(cmb.friction_quadratic_pa)
    p[CMB_EXHAUST_PRESSURE_PA] = f(cmb.exhaust_pressure_pa)
    p[CMB_DISPLACEMENT_M3] = f(cmb.displacement_m3)
    # crankshaft
    p[CRK_LOAD_RATIO] = f(crk.load_ratio)
    p[CRK_FRICTION_NM_S] = f(crk.friction_nm_s)
    p[CRK_INV_INERTIA_1_KG_M2] = 1.0 / f(crk.inertia_kg_m2)
    # constant inputs of the fixed-step runs
    p[RUN_PEDAL_ANGLE_RAD] = f(inputs.get(PEDAL, 0.0))
    p[RUN_BATTERY_VOLTAGE_V] = f(inputs.get(BATTERY, inj.nominal_voltage_v))
    assert np.isfinite(p).all(), "a parameter entry was left unset"
    return p


def _open_flow_kg_s(injector) -> float:
    """ṁ_open = A_eff √(2 ρ_f max(Δp, 0)) of one open injector (physics/injection.py)."""
    return float(injector.effective_area_m2) * math.sqrt(
        2.0 * float(injector.fuel_density_kg_m3) * max(float(injector.pressure_difference_pa), 0.0))


def initial_state(params) -> np.ndarray:
    """The initial state vector (order :data:`STATES`) from the components' ``initial_state``: the
    idle integral that holds ``initial_opening_rad`` at zero speed error, the initial manifold
    pressure, film mass and speed."""
    idle = params["idle"]
    gain = float(idle.proportional_gain_s)
    integral = float(idle.initial_opening_rad) * float(idle.integral_time_s) / max(gain, 1e-300)
    return np.array([integral if gain > 0.0 else 0.0, float(params["manifold"].initial_pressure_pa),
                     float(params["film"].initial_film_mass_kg), float(params["crankshaft"].initial_speed_rad_s)])


# ---- the model ----------------------------------------------------------------------------------------
@numba.njit(cache=False, fastmath=False, inline="always")
def _rates(integral_rad, pressure_pa, film_kg, speed_rad_s, pedal_angle_rad, load_torque_nm, ecu_dead_time_s,
           injector_dead_time_s, p):
    """(d integral/dt, dp_m/dt, dm_film/dt, dω/dt) of idle-4: every output in the system's
    dependency order, then each component's rhs. The dead times are (t0 U0)/U_B of the ECU's and the
    injectors' parameters for the battery voltage U_B (constant over a run: computed once)."""
    # crankshaft output: ω; manifold outputs: p_m and its fixed temperature
    # idle-speed control (outputs and rhs)
    error_rad_s = p[IDLE_SPEED_RAD_S] - speed_rad_s
    demand_rad = p[IDLE_GAIN_S] * (error_rad_s + integral_rad * p[IDLE_INV_INTEGRAL_TIME_1_S])
    opening_rad = min(max(demand_rad, 0.0), p[IDLE_MAX_OPENING_RAD])
    idle_angle_rad = p[IDLE_CLOSED_ANGLE_RAD] + opening_rad
    governs = pedal_angle_rad < idle_angle_rad
    throttle_angle_rad = max(pedal_angle_rad, idle_angle_rad)
    reserve_rad = p[IDLE_SPARK_RESERVE_RAD]
    retard_rad = min(max(reserve_rad - p[IDLE_SPARK_GAIN_S] * error_rad_s, 0.0), 2.0 * reserve_rad)
    spark_retard_rad = retard_rad if governs else 0.0
    winding_up = ((opening_rad >= p[IDLE_MAX_OPENING_RAD]) and (error_rad_s > 0.0)) or (
        (opening_rad <= 0.0) and (error_rad_s < 0.0))
    d_integral = error_rad_s if (governs and not winding_up) else 0.0
    # throttle: linear open area, compressible orifice flow (choked, isentropic or laminar)
    area_m2 = p[THR_AREA_SLOPE_M2_RAD] * max(throttle_angle_rad, 0.0) + p[THR_LEAKAGE_AREA_M2]
    ambient_pa = p[THR_AMBIENT_PRESSURE_PA]
    forward = ambient_pa >= pressure_pa
    if forward:
        up_pa, down_pa, sqrt_rt_m_s, sign = ambient_pa, pressure_pa, p[THR_SQRT_RT_AMBIENT_M_S], 1.0
    else:  # back flow, with the manifold's temperature
        up_pa, down_pa, sqrt_rt_m_s, sign = pressure_pa, ambient_pa, p[THR_SQRT_RT_MANIFOLD_M_S], -1.0
    ratio = min(max(down_pa / up_pa, p[THR_CRITICAL_RATIO]), 1.0)
    laminar_ratio = p[THR_LAMINAR_RATIO]
    if ratio > laminar_ratio:
        s = 1.0 - ratio
        psi = s * (p[THR_LAMINAR_LINEAR] + p[THR_LAMINAR_CUBIC] * (s * s))
    elif ratio == p[THR_CRITICAL_RATIO]:  # choked: Ψ at the critical ratio, prepared
        psi = p[THR_CHOKED_PSI]
    else:
        a = ratio ** p[THR_INV_KAPPA]
        psi = math.sqrt(p[THR_PSI_COEFF] * a * (a - ratio))
    throttle_kg_s = p[THR_DISCHARGE_RATIO] * area_m2 * up_pa / sqrt_rt_m_s * psi * sign
    # cylinder air: bilinear map (hat weights, held at the edges) times the residual-gas factor
    s0, s1 = p[AIR_MAP_SPEED_0_RAD_S], p[AIR_MAP_SPEED_1_RAD_S]
    q0, q1 = p[AIR_MAP_PRESSURE_0_PA], p[AIR_MAP_PRESSURE_1_PA]
    s = min(max(speed_rad_s, s0), s1)
    q = min(max(pressure_pa, q0), q1)
    ws0 = min(max((s1 - s) * p[AIR_MAP_INV_SPEED_SPAN_S_RAD], 0.0), 1.0)
    ws1 = min(max((s - s0) * p[AIR_MAP_INV_SPEED_SPAN_S_RAD], 0.0), 1.0)
    wq0 = min(max((q1 - q) * p[AIR_MAP_INV_PRESSURE_SPAN_1_PA], 0.0), 1.0)
    wq1 = min(max((q - q0) * p[AIR_MAP_INV_PRESSURE_SPAN_1_PA], 0.0), 1.0)
    mapped_eff = (ws0 * wq0 * p[AIR_MAP_EFF_00] + ws0 * wq1 * p[AIR_MAP_EFF_01]
                  + ws1 * wq0 * p[AIR_MAP_EFF_10] + ws1 * wq1 * p[AIR_MAP_EFF_11])
    expansion = (p[AIR_EXHAUST_PRESSURE_PA] / pressure_pa) ** p[AIR_INV_KAPPA]
    volumetric_eff = mapped_eff * (1.0 + p[AIR_CLEARANCE_RATIO] * (1.0 - expansion))
    density_kg_m3 = pressure_pa * p[AIR_INV_RT_MANIFOLD_KG_J]
    air_kg_s = volumetric_eff * p[AIR_DISPLACEMENT_M3] * speed_rad_s * _INV_4PI * density_kg_m3
    # feed-forward fuel control: injection time for ṁ_a/(L_st λ)
    command_kg_s = air_kg_s * p[ECU_INV_AFR_LAMBDA]
    if command_kg_s > 0.0:
        per_injection_kg = command_kg_s / (speed_rad_s * p[ECU_CYLINDERS] * _INV_4PI)
        injection_time_s = per_injection_kg * p[ECU_INV_OPEN_FLOW_S_KG] + ecu_dead_time_s
    else:
        injection_time_s = 0.0
    # injectors
    injected_kg = p[INJ_OPEN_FLOW_KG_S] * max(injection_time_s - injector_dead_time_s, 0.0)
    injected_kg_s = injected_kg * (speed_rad_s * p[INJ_CYLINDERS] * _INV_4PI)
    # wall film (output and rhs)
    evaporation_kg_s = film_kg * p[FILM_INV_EVAPORATION_TIME_1_S]
    fuel_kg_s = p[FILM_PASSING_FRAC] * injected_kg_s + evaporation_kg_s
    d_film = p[FILM_DEPOSIT_FRAC] * injected_kg_s - evaporation_kg_s
    # spark combustion: brake torque
    burnt_kg = min(fuel_kg_s, air_kg_s * p[CMB_INV_AFR]) * 4.0 * math.pi / speed_rad_s
    stoichiometric_air_kg_s = p[CMB_AFR] * max(fuel_kg_s, 1e-12)
    lambda_ratio = air_kg_s * (1.0 / stoichiometric_air_kg_s)
    by_speed = max(p[CMB_INDICATED_EFF] + p[CMB_EFF_SLOPE_S_RAD] * speed_rad_s, 0.0)
    lambda_dev = (lambda_ratio - p[CMB_BEST_LAMBDA]) * p[CMB_INV_LAMBDA_WIDTH]
    spark_dev = spark_retard_rad * p[CMB_INV_SPARK_WIDTH_1_RAD]
    efficiency = by_speed * max(1.0 - lambda_dev * lambda_dev, 0.0) * max(1.0 - spark_dev * spark_dev, 0.0)
    n_krpm = speed_rad_s * 60.0 * _INV_2PI * _INV_1000
    friction_pa = (p[CMB_FRICTION_CONSTANT_PA] + p[CMB_FRICTION_LINEAR_PA] * n_krpm
                   + p[CMB_FRICTION_QUADRATIC_PA] * n_krpm * n_krpm)
    losses_pa = friction_pa + (p[CMB_EXHAUST_PRESSURE_PA] - pressure_pa)
    torque_nm = (efficiency * burnt_kg * p[CMB_LOWER_HEATING_VALUE_J_KG] * _INV_4PI
                 - losses_pa * p[CMB_DISPLACEMENT_M3] * _INV_4PI)
    # manifold and crankshaft rhs
    d_pressure = p[MAN_PRESSURE_GAIN_PA_KG] * (throttle_kg_s - air_kg_s)
    d_speed = (torque_nm - p[CRK_LOAD_RATIO] * load_torque_nm - p[CRK_FRICTION_NM_S] * speed_rad_s) \
        * p[CRK_INV_INERTIA_1_KG_M2]
    return d_integral, d_pressure, d_film, d_speed


@numba.njit(cache=False, fastmath=False)
def rhs_into(t_s, x, pedal_angle_rad, load_torque_nm, battery_voltage_v, p, out):
    """dx/dt of idle-4 at time ``t_s`` (unused: the model is autonomous but for its inputs) into
    ``out`` (float64[4]), for state ``x`` (order :data:`STATES`), the three inputs and the parameter
    vector ``p`` of :func:`parameters`."""
    d0, d1, d2, d3 = _rates(x[0], x[1], x[2], x[3], pedal_angle_rad, load_torque_nm,
                            p[ECU_DEAD_TIME_V_S] / battery_voltage_v, p[INJ_DEAD_TIME_V_S] / battery_voltage_v, p)
    out[0], out[1], out[2], out[3] = d0, d1, d2, d3
    return out


@numba.njit(cache=False, fastmath=False)
def rhs(t_s, x, pedal_angle_rad, load_torque_nm, battery_voltage_v, p):
    """dx/dt of idle-4 as a new float64[4] array (see :func:`rhs_into`); for ``solve_ivp`` wrap it,
    e.g. ``lambda t, x: rhs(t, x, p[RUN_PEDAL_ANGLE_RAD], load_nm(t), p[RUN_BATTERY_VOLTAGE_V], p)``."""
    return rhs_into(t_s, x, pedal_angle_rad, load_torque_nm, battery_voltage_v, p, np.empty(4))


@numba.njit(cache=False, fastmath=False)
def _run_constants(p):
    """The fixed-step runs' constants: pedal angle, and the ECU's and the injectors' dead times at
    the run's battery voltage."""
    battery_v = p[RUN_BATTERY_VOLTAGE_V]
    return p[RUN_PEDAL_ANGLE_RAD], p[ECU_DEAD_TIME_V_S] / battery_v, p[INJ_DEAD_TIME_V_S] / battery_v


@numba.njit(cache=False, fastmath=False)
def euler(x0, load_per_step_nm, dt_s, p):
    """Euler's method as enginelab runs it: ``len(load_per_step_nm)`` steps of ``dt_s`` from ``x0``,
    step k with the load at t_k; pedal and battery voltage are the constants in ``p``. Returns the
    state history [steps + 1, 4] at t_0 … t_steps."""
    steps = load_per_step_nm.shape[0]
    history = np.empty((steps + 1, 4))
    pedal, ecu_dead_s, injector_dead_s = _run_constants(p)
    x0_, x1, x2, x3 = x0[0], x0[1], x0[2], x0[3]
    history[0, 0], history[0, 1], history[0, 2], history[0, 3] = x0_, x1, x2, x3
    for k in range(steps):
        d0, d1, d2, d3 = _rates(x0_, x1, x2, x3, pedal, load_per_step_nm[k], ecu_dead_s, injector_dead_s, p)
        x0_, x1, x2, x3 = x0_ + dt_s * d0, x1 + dt_s * d1, x2 + dt_s * d2, x3 + dt_s * d3
        history[k + 1, 0], history[k + 1, 1], history[k + 1, 2], history[k + 1, 3] = x0_, x1, x2, x3
    return history


@numba.njit(cache=False, fastmath=False)
def rk4(x0, load_per_step_nm, dt_s, p):
    """The classical RK4 method as enginelab runs it: ``len(load_per_step_nm)`` steps of ``dt_s``
    from ``x0``, the load linear within a step (u_k, (u_k+u_{k+1})/2 twice, u_{k+1}; held after the
    last step); pedal and battery voltage are the constants in ``p``. Returns the state history
    [steps + 1, 4] at t_0 … t_steps."""
    steps = load_per_step_nm.shape[0]
    history = np.empty((steps + 1, 4))
    pedal, ecu_dead_s, injector_dead_s = _run_constants(p)
    y0, y1, y2, y3 = x0[0], x0[1], x0[2], x0[3]
    history[0, 0], history[0, 1], history[0, 2], history[0, 3] = y0, y1, y2, y3
    for k in range(steps):
        u_start = load_per_step_nm[k]
        u_next = load_per_step_nm[min(k + 1, steps - 1)]
        u_mid = u_start + 0.5 * (u_next - u_start)  # enginelab's blend a + c (b - a)
        u_end = u_start + 1.0 * (u_next - u_start)
        a0, a1, a2, a3 = _rates(y0, y1, y2, y3, pedal, u_start, ecu_dead_s, injector_dead_s, p)
        b0, b1, b2, b3 = _rates(y0 + dt_s * (0.5 * a0), y1 + dt_s * (0.5 * a1), y2 + dt_s * (0.5 * a2),
                                y3 + dt_s * (0.5 * a3), pedal, u_mid, ecu_dead_s, injector_dead_s, p)
        c0, c1, c2, c3 = _rates(y0 + dt_s * (0.5 * b0), y1 + dt_s * (0.5 * b1), y2 + dt_s * (0.5 * b2),
                                y3 + dt_s * (0.5 * b3), pedal, u_mid, ecu_dead_s, injector_dead_s, p)
        e0, e1, e2, e3 = _rates(y0 + dt_s * c0, y1 + dt_s * c1, y2 + dt_s * c2, y3 + dt_s * c3, pedal, u_end,
                                ecu_dead_s, injector_dead_s, p)
        y0 = y0 + dt_s * (_SIXTH * a0 + _THIRD * b0 + _THIRD * c0 + _SIXTH * e0)
        y1 = y1 + dt_s * (_SIXTH * a1 + _THIRD * b1 + _THIRD * c1 + _SIXTH * e1)
        y2 = y2 + dt_s * (_SIXTH * a2 + _THIRD * b2 + _THIRD * c2 + _SIXTH * e2)
        y3 = y3 + dt_s * (_SIXTH * a3 + _THIRD * b3 + _THIRD * c3 + _SIXTH * e3)
        history[k + 1, 0], history[k + 1, 1], history[k + 1, 2], history[k + 1, 3] = y0, y1, y2, y3
    return history


# ---- the check ------------------------------------------------------------------------------------------
def _best_seconds(action, repeats: int = 20) -> float:
    """Shortest wall time of ``repeats`` calls, after one warm-up call."""
    action()
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        best = min(best, time.perf_counter() - start)
    return best


#: states and inputs of the pointwise comparison of the rates: every branch of the model (choked,
#: isentropic and laminar throttle flow, back flow; the map held at its edges; the idle opening at
#: either limit; lean and rich; the speed efficiency clipped; pedal above and below the idle angle)
_GRID = {"idle.speed_error_integral_rad": (-20.0, 0.0, 25.0, 200.0),
         "manifold.pressure_pa": (5e3, 2.5e4, 7e4, 9.95e4, 1.0e5, 1.05e5),
         "film.film_mass_kg": (0.0, 4.4e-5, 3e-4),
         "crankshaft.speed_rad_s": (60.0, 190.0, 450.0, 1100.0),
         PEDAL: (0.0, 0.3), LOAD: (15.0,), BATTERY: (12.0, 14.0)}


def _check_rates(engine) -> dict:
    """Largest difference of each rate between :func:`rhs` and enginelab's ``system.rhs`` over
    :data:`_GRID`, relative to the rate's magnitude at that point (or to a 1e-9 share of its largest
    magnitude on the grid, where a rate cancels to nearly zero), for the preset's parameters and for
    them with the spark path of the idle control on and a closed angle above zero."""
    import itertools

    import jax
    import jax.numpy as jnp

    system = engine.system
    points = np.array(list(itertools.product(*_GRID.values())))
    names = tuple(_GRID)
    states, inputs = points[:, :4], {name: points[:, i] for i, name in enumerate(names) if i >= 4}
    worst = np.zeros(4)
    variants = ({}, {"idle.spark_reserve_rad": 0.05, "idle.spark_gain_s": 0.002, "idle.closed_angle_rad": 0.02})
    for changes in variants:
        params = system.params_from_dict(changes, base=engine.params)

        def reference(x, u, params=params):
            rates = system.rhs(0.0, dict(zip(STATES, x)), u, params)
            return jnp.stack([rates[name] for name in STATES])
        expected = np.asarray(jax.jit(jax.vmap(reference))(jnp.asarray(states), inputs))
        p = parameters(params)
        ours = np.array([rhs(0.0, x, pedal, load, battery, p)
                         for x, pedal, load, battery in zip(states, inputs[PEDAL], inputs[LOAD], inputs[BATTERY])])
        scale = np.maximum(np.abs(expected), 1e-9 * np.max(np.abs(expected), axis=0))
        worst = np.maximum(worst, np.max(np.abs(ours - expected) / scale, axis=0))
    return dict(zip(STATES, worst.tolist()))


def check(step_s: float = 1e-3, duration_s: float = 10.0, tolerance: float = 1e-12, repeats: int = 20) -> dict:
    """Compare the transcription with enginelab on idle-4 and time both.

    1. The rates of :func:`rhs` against ``system.rhs`` on a grid of states and inputs that reaches
       every branch of the model (:func:`_check_rates`).
    2. :func:`euler` and :func:`rk4` against enginelab's Euler and RK4 runs (parameters as
       arguments) under a load of 10 N·m, 20 N·m from t = 5 s: the largest difference of each state
       relative to that state's largest magnitude.
    3. Best of ``repeats`` runs after a warm-up, in ns per step: enginelab with the parameters
       compiled in (``fixed_params``) and the numba loops.

    Prints the figures; raises AssertionError if a difference exceeds ``tolerance``. Returns
    {"rates": {state: difference}, method: {"max_rel_diff": {state: difference},
    "enginelab_ns_per_step": …, "numba_ns_per_step": …}}."""
    from enginelab import presets
    from enginelab.core.simulation import Simulation

    engine = presets.load("idle-4")
    assert engine.system.states == STATES, f"the states of idle-4 are now {engine.system.states}"
    assert not engine.system.discrete_states, "idle-4 now has discrete states"
    assert set(engine.system.inputs) == {PEDAL, LOAD, BATTERY}, f"the inputs are now {engine.system.inputs}"
    failures = []
    rates = _check_rates(engine)
    report = {"rates": rates}
    print(f"rates against system.rhs at {len(list(np.ndindex(*map(len, _GRID.values()))))} points, "
          "2 parameter sets: max |difference| / |rate|")
    for name, value in rates.items():
        print(f"  {name:32s} {value:.2e}")
        if not value <= tolerance:
            failures.append(f"rate of {name}: {value:.2e}")
    p = parameters(engine.params, engine.operating_point)
    x0 = initial_state(engine.params)
    for method, loop in (("euler", euler), ("rk4", rk4)):
        simulation = Simulation(engine.system, step_s, duration_s, method=method, record=())
        load = np.where(simulation.time_s >= 5.0, 20.0, 10.0)
        inputs = {**engine.operating_point, LOAD: load}
        result = simulation.run(engine.params, inputs)
        reference = np.stack([np.asarray(result[name]) for name in STATES], axis=1)
        ours = loop(x0, load, step_s, p)
        assert ours.shape == reference.shape, (ours.shape, reference.shape)
        scale = np.max(np.abs(reference), axis=0)
        differences = np.max(np.abs(ours - reference), axis=0) / scale
        compiled_in = Simulation(engine.system, step_s, duration_s, fixed_params=engine.params, method=method,
                                 record=())
        enginelab_s = _best_seconds(lambda run=compiled_in.run, inputs=inputs: run(None, inputs), repeats)
        numba_s = _best_seconds(lambda loop=loop, load=load: loop(x0, load, step_s, p), repeats)
        steps = simulation.steps
        report[method] = {"max_rel_diff": dict(zip(STATES, differences.tolist())),
                          "enginelab_ns_per_step": enginelab_s / steps * 1e9,
                          "numba_ns_per_step": numba_s / steps * 1e9}
        print(f"{method}: max |difference| / max |state| against enginelab ({steps} steps of {step_s:g} s)")
        for name, value in zip(STATES, differences):
            print(f"  {name:32s} {value:.2e}")
            if not value <= tolerance:
                failures.append(f"{method} {name}: {value:.2e}")
        print(f"  enginelab, parameters compiled in: {report[method]['enginelab_ns_per_step']:8.1f} ns/step")
        print(f"  numba loop:                        {report[method]['numba_ns_per_step']:8.1f} ns/step")
    assert not failures, "transcription differs from enginelab beyond rounding: " + "; ".join(failures)
    return report


if __name__ == "__main__":
    check()
