"""Hand transcription of enginelab's preset "si-2l" as a numba right-hand side, for benchmarking.

The baseline that enginelab is compared with at equal accuracy: scipy's ``solve_ivp`` on a fast
hand-written rhs of the same model. It adds no physics of its own: every equation is transcribed
from the components that :func:`enginelab.assemblies.si_engine` wires together (IdleSpeedControl,
Throttle, IsothermalManifold, CylinderAir, MappedCylinderAir (the ECU's air estimate), FuelControl,
Injectors, FuelFilm, SparkCombustion, LambdaSensor, Crankshaft) and the :mod:`enginelab.physics`
functions they call; the sources of the equations are in those docstrings. It must be kept in step with them: ``python
benchmarks/handwritten_si2l.py`` runs :func:`check`, which compares it with enginelab.

States (enginelab's order): idle.speed_error_integral_rad, manifold.pressure_pa,
ecu.film_estimate_kg, ecu.lambda_error_integral_s, film.film_mass_kg,
lambda_sensor.transport_lambda_ratio, lambda_sensor.measured_lambda_ratio, crankshaft.speed_rad_s.

The discrete state ecu.fuel_cut_frac (fuel cut-off) changes only in the ECU's ``update`` between
steps; :func:`rhs` takes it as an argument and the solve_ivp baseline holds it at its initial value
(0). At the benchmark's operating point enginelab's own run keeps it at 0 throughout (checked).
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from handwritten_idle4 import laminar_coefficients

_SIXTH, _THIRD = 1.0 / 6.0, 1.0 / 3.0  # RK4 weights, as in enginelab.core.integrators.METHODS

# ---- parameter vector layout (index constants) --------------------------------------------------
# idle (IdleSpeedControl)
IDLE_SPEED_RAD_S = 0
IDLE_CLOSED_ANGLE_RAD = 1
IDLE_PROPORTIONAL_GAIN_S = 2
IDLE_INTEGRAL_TIME_S = 3
IDLE_MAX_OPENING_RAD = 4
IDLE_SPARK_RESERVE_RAD = 5
IDLE_SPARK_GAIN_S = 6
# throttle (Throttle)
THR_LEAKAGE_AREA_M2 = 7
THR_DISCHARGE_COEFFICIENT_RATIO = 8
THR_AMBIENT_PRESSURE_PA = 9
THR_AMBIENT_TEMPERATURE_K = 10
THR_GAS_CONSTANT_J_KGK = 11
THR_HEAT_CAPACITY_RATIO = 12
THR_LAMINAR_PRESSURE_RATIO = 13
THR_BORE_M = 14
THR_SHAFT_M = 15
THR_CLOSED_ANGLE_RAD = 16
# manifold (IsothermalManifold)
MAN_VOLUME_M3 = 17
MAN_GAS_CONSTANT_J_KGK = 18
MAN_TEMPERATURE_K = 19  # initial_temperature_k, the fixed temperature of the isothermal manifold
# air (CylinderAir)
AIR_DISPLACEMENT_M3 = 20
AIR_PEAK_VOLUMETRIC_EFF = 21
AIR_PEAK_VOLUMETRIC_SPEED_RAD_S = 22
AIR_VOLUMETRIC_DROOP_RATIO = 23
AIR_GAS_CONSTANT_J_KGK = 24
# ecu (FuelControl, with its own belief about the injectors)
ECU_TARGET_LAMBDA_RATIO = 25
ECU_PROPORTIONAL_GAIN_RATIO = 26
ECU_INTEGRAL_TIME_S = 27
ECU_CORRECTION_LIMIT_FRAC = 28
ECU_CLOSED_LOOP_WINDOW_RATIO = 29
ECU_STOICHIOMETRIC_AFR_RATIO = 30
ECU_INJ_CYLINDER_COUNT = 31
ECU_INJ_EFFECTIVE_AREA_M2 = 32
ECU_INJ_FUEL_DENSITY_KG_M3 = 33
ECU_INJ_PRESSURE_DIFFERENCE_PA = 34
ECU_INJ_NOMINAL_DEAD_TIME_S = 35
ECU_INJ_NOMINAL_VOLTAGE_V = 36
ECU_FILM_DEPOSIT_FRAC = 37
ECU_FILM_EVAPORATION_TIME_S = 38
ECU_FILM_COMPENSATION_FRAC = 39
ECU_WARM_TEMPERATURE_K = 40
ECU_COLD_TEMPERATURE_K = 41
ECU_COLD_ENRICHMENT_FRAC = 42
# injectors (Injectors)
INJ_CYLINDER_COUNT = 43
INJ_EFFECTIVE_AREA_M2 = 44
INJ_FUEL_DENSITY_KG_M3 = 45
INJ_PRESSURE_DIFFERENCE_PA = 46
INJ_NOMINAL_DEAD_TIME_S = 47
INJ_NOMINAL_VOLTAGE_V = 48
# film (FuelFilm)
FILM_DEPOSIT_FRAC = 49
FILM_EVAPORATION_TIME_S = 50
# combustion (SparkCombustion)
CMB_DISPLACEMENT_M3 = 51
CMB_STOICHIOMETRIC_AFR_RATIO = 52
CMB_LOWER_HEATING_VALUE_J_KG = 53
CMB_INDICATED_EFF = 54
CMB_EFFICIENCY_SLOPE_S_RAD = 55
CMB_BEST_LAMBDA_RATIO = 56
CMB_LAMBDA_WIDTH_RATIO = 57
CMB_FRICTION_CONSTANT_PA = 58
CMB_FRICTION_LINEAR_PA = 59
CMB_FRICTION_QUADRATIC_PA = 60
CMB_EXHAUST_PRESSURE_PA = 61
CMB_SPARK_WIDTH_RAD = 62
# lambda_sensor (LambdaSensor)
LS_TRANSPORT_DELAY_S = 63
LS_SENSOR_TIME_S = 64
LS_MAX_LAMBDA_RATIO = 65
# crankshaft (Crankshaft, built without the stall event)
CS_INERTIA_KG_M2 = 66
CS_FRICTION_NM_S = 67
CS_LOAD_RATIO = 68
# the throttle's laminar branch (physics/flow.py), prepared from γ and its switch ratio
THR_LAMINAR_LINEAR = 69
THR_LAMINAR_CUBIC = 70
# air_estimate (MappedCylinderAir, the ECU's speed-density estimate; its map follows the fixed part)
EST_DISPLACEMENT_M3 = 71
EST_GAS_CONSTANT_J_KGK = 72
EST_MAP_ROWS = 73
EST_MAP_COLUMNS = 74
PARAMETER_COUNT = 75  # then the map: its speeds, its pressures, its η_v row by row

STATE_NAMES = ("idle.speed_error_integral_rad", "manifold.pressure_pa", "ecu.film_estimate_kg",
               "ecu.lambda_error_integral_s", "film.film_mass_kg", "lambda_sensor.transport_lambda_ratio",
               "lambda_sensor.measured_lambda_ratio", "crankshaft.speed_rad_s")
INPUT_NAMES = ("idle.pedal_angle_rad", "crankshaft.load_torque_nm", "injectors.battery_voltage_v",
               "ecu.coolant_temperature_k")  # the order of rhs's input arguments


def parameters(params) -> np.ndarray:
    """The flat float64 parameter vector of :func:`rhs` (indices: the constants above) from an
    enginelab si-2l parameter dict (component name -> Params)."""
    idle, thr, man, air = params["idle"], params["throttle"], params["manifold"], params["air"]
    ecu, inj, film, cmb = params["ecu"], params["injectors"], params["film"], params["combustion"]
    ls, cs, est = params["lambda_sensor"], params["crankshaft"], params["air_estimate"]
    assert float(est.clearance_ratio) == 0.0, "the transcription has the ECU's map without a residual-gas factor"
    speeds, pressures = np.asarray(est.map_speed_rad_s, float), np.asarray(est.map_pressure_pa, float)
    entries = {
        IDLE_SPEED_RAD_S: idle.idle_speed_rad_s, IDLE_CLOSED_ANGLE_RAD: idle.closed_angle_rad,
        IDLE_PROPORTIONAL_GAIN_S: idle.proportional_gain_s, IDLE_INTEGRAL_TIME_S: idle.integral_time_s,
        IDLE_MAX_OPENING_RAD: idle.max_opening_rad, IDLE_SPARK_RESERVE_RAD: idle.spark_reserve_rad,
        IDLE_SPARK_GAIN_S: idle.spark_gain_s,
        THR_LEAKAGE_AREA_M2: thr.leakage_area_m2, THR_DISCHARGE_COEFFICIENT_RATIO: thr.discharge_coefficient_ratio,
        THR_AMBIENT_PRESSURE_PA: thr.ambient_pressure_pa, THR_AMBIENT_TEMPERATURE_K: thr.ambient_temperature_k,
        THR_GAS_CONSTANT_J_KGK: thr.gas_constant_j_kgk, THR_HEAT_CAPACITY_RATIO: thr.heat_capacity_ratio,
        THR_LAMINAR_PRESSURE_RATIO: thr.laminar_pressure_ratio, THR_BORE_M: thr.bore_m, THR_SHAFT_M: thr.shaft_m,
        THR_CLOSED_ANGLE_RAD: thr.closed_angle_rad,
        MAN_VOLUME_M3: man.volume_m3, MAN_GAS_CONSTANT_J_KGK: man.gas_constant_j_kgk,
        MAN_TEMPERATURE_K: man.initial_temperature_k,
        AIR_DISPLACEMENT_M3: air.displacement_m3, AIR_PEAK_VOLUMETRIC_EFF: air.peak_volumetric_eff,
        AIR_PEAK_VOLUMETRIC_SPEED_RAD_S: air.peak_volumetric_speed_rad_s,
        AIR_VOLUMETRIC_DROOP_RATIO: air.volumetric_droop_ratio, AIR_GAS_CONSTANT_J_KGK: air.gas_constant_j_kgk,
        ECU_TARGET_LAMBDA_RATIO: ecu.target_lambda_ratio, ECU_PROPORTIONAL_GAIN_RATIO: ecu.proportional_gain_ratio,
        ECU_INTEGRAL_TIME_S: ecu.integral_time_s, ECU_CORRECTION_LIMIT_FRAC: ecu.correction_limit_frac,
        ECU_CLOSED_LOOP_WINDOW_RATIO: ecu.closed_loop_window_ratio,
        ECU_STOICHIOMETRIC_AFR_RATIO: ecu.stoichiometric_afr_ratio,
        ECU_INJ_CYLINDER_COUNT: ecu.injector.cylinder_count, ECU_INJ_EFFECTIVE_AREA_M2: ecu.injector.effective_area_m2,
        ECU_INJ_FUEL_DENSITY_KG_M3: ecu.injector.fuel_density_kg_m3,
        ECU_INJ_PRESSURE_DIFFERENCE_PA: ecu.injector.pressure_difference_pa,
        ECU_INJ_NOMINAL_DEAD_TIME_S: ecu.injector.nominal_dead_time_s,
        ECU_INJ_NOMINAL_VOLTAGE_V: ecu.injector.nominal_voltage_v,
        ECU_FILM_DEPOSIT_FRAC: ecu.film_deposit_frac, ECU_FILM_EVAPORATION_TIME_S: ecu.film_evaporation_time_s,
        ECU_FILM_COMPENSATION_FRAC: ecu.film_compensation_frac, ECU_WARM_TEMPERATURE_K: ecu.warm_temperature_k,
        ECU_COLD_TEMPERATURE_K: ecu.cold_temperature_k, ECU_COLD_ENRICHMENT_FRAC: ecu.cold_enrichment_frac,
        INJ_CYLINDER_COUNT: inj.cylinder_count, INJ_EFFECTIVE_AREA_M2: inj.effective_area_m2,
        INJ_FUEL_DENSITY_KG_M3: inj.fuel_density_kg_m3, INJ_PRESSURE_DIFFERENCE_PA: inj.pressure_difference_pa,
        INJ_NOMINAL_DEAD_TIME_S: inj.nominal_dead_time_s, INJ_NOMINAL_VOLTAGE_V: inj.nominal_voltage_v,
        FILM_DEPOSIT_FRAC: film.deposit_frac, FILM_EVAPORATION_TIME_S: film.evaporation_time_s,
        CMB_DISPLACEMENT_M3: cmb.displacement_m3, CMB_STOICHIOMETRIC_AFR_RATIO: cmb.stoichiometric_afr_ratio,
        CMB_LOWER_HEATING_VALUE_J_KG: cmb.lower_heating_value_j_kg, CMB_INDICATED_EFF: cmb.indicated_eff,
        CMB_EFFICIENCY_SLOPE_S_RAD: cmb.efficiency_slope_s_rad, CMB_BEST_LAMBDA_RATIO: cmb.best_lambda_ratio,
        CMB_LAMBDA_WIDTH_RATIO: cmb.lambda_width_ratio, CMB_FRICTION_CONSTANT_PA: cmb.friction_constant_pa,
        CMB_FRICTION_LINEAR_PA: cmb.friction_linear_pa, CMB_FRICTION_QUADRATIC_PA: cmb.friction_quadratic_pa,
        CMB_EXHAUST_PRESSURE_PA: cmb.exhaust_pressure_pa, CMB_SPARK_WIDTH_RAD: cmb.spark_width_rad,
        LS_TRANSPORT_DELAY_S: ls.transport_delay_s, LS_SENSOR_TIME_S: ls.sensor_time_s,
        LS_MAX_LAMBDA_RATIO: ls.max_lambda_ratio,
        CS_INERTIA_KG_M2: cs.inertia_kg_m2, CS_FRICTION_NM_S: cs.friction_nm_s, CS_LOAD_RATIO: cs.load_ratio,
        EST_DISPLACEMENT_M3: est.displacement_m3, EST_GAS_CONSTANT_J_KGK: est.gas_constant_j_kgk,
        EST_MAP_ROWS: speeds.size, EST_MAP_COLUMNS: pressures.size,
    }
    entries[THR_LAMINAR_LINEAR], entries[THR_LAMINAR_CUBIC] = laminar_coefficients(
        float(thr.laminar_pressure_ratio), float(thr.heat_capacity_ratio))
    assert sorted(entries) == list(range(PARAMETER_COUNT)), "parameter indices must be 0 … PARAMETER_COUNT-1"
    p = np.empty(PARAMETER_COUNT)
    for index, value in entries.items():
        p[index] = float(value)
    return np.concatenate([p, speeds, pressures, np.asarray(est.map_volumetric_eff, float).ravel()])


@numba.njit
def _interval(value, nodes):
    """(i, w): ``value`` held in [nodes[0], nodes[-1]] lies between nodes i and i + 1, at weight w
    of node i + 1."""
    x = min(max(value, nodes[0]), nodes[-1])
    i = 0
    while i < nodes.size - 2 and x > nodes[i + 1]:
        i += 1
    return i, (x - nodes[i]) / (nodes[i + 1] - nodes[i])


@numba.njit
def _mapped_volumetric_eff(speed_rad_s, pressure_pa, p):
    """η_v of the ECU's map, bilinear in speed (rows) and pressure (columns), held at its edges."""
    rows, columns = int(p[EST_MAP_ROWS]), int(p[EST_MAP_COLUMNS])
    speeds = p[PARAMETER_COUNT:PARAMETER_COUNT + rows]
    pressures = p[PARAMETER_COUNT + rows:PARAMETER_COUNT + rows + columns]
    table = p[PARAMETER_COUNT + rows + columns:]
    i, a = _interval(speed_rad_s, speeds)
    j, b = _interval(pressure_pa, pressures)
    return ((1.0 - a) * ((1.0 - b) * table[i * columns + j] + b * table[i * columns + j + 1])
            + a * ((1.0 - b) * table[(i + 1) * columns + j] + b * table[(i + 1) * columns + j + 1]))


# ---- the model -------------------------------------------------------------------------------------
@numba.njit
def _strip_area(u):
    """Area of the strip |y| ≤ u of the unit disk, S(u) = 2(u√(1-u²) + asin u)."""
    return 2.0 * (u * math.sqrt(1.0 - u * u) + math.asin(u))


@numba.njit
def _isentropic_flow_function(pressure_ratio, g):
    """Ψ(Π) = {2γ/(γ-1) a (a - Π)}^½ with a = Π^(1/γ)."""
    a = pressure_ratio ** (1.0 / g)
    return math.sqrt(2.0 * g / (g - 1.0) * a * (a - pressure_ratio))


@numba.njit
def rhs(t, x, pedal_angle_rad, load_torque_nm, battery_voltage_v, coolant_temperature_k, fuel_cut_frac, p):
    """dx/dt of si-2l (states in :data:`STATE_NAMES` order) at the given inputs and fuel cut-off
    fraction, for the parameter vector ``p`` of :func:`parameters`."""
    integral_rad = x[0]
    manifold_pressure_pa = x[1]
    film_estimate_kg = x[2]
    lambda_integral_s = x[3]
    film_mass_kg = x[4]
    transport_lambda_ratio = x[5]
    measured_lambda_ratio = x[6]
    speed_rad_s = x[7]
    pi = math.pi

    # idle-speed control: throttle PI (with anti-wind-up) and spark retard while idling
    speed_error_rad_s = p[IDLE_SPEED_RAD_S] - speed_rad_s
    demand_rad = p[IDLE_PROPORTIONAL_GAIN_S] * (speed_error_rad_s + integral_rad / p[IDLE_INTEGRAL_TIME_S])
    max_opening_rad = p[IDLE_MAX_OPENING_RAD]
    opening_rad = min(max(demand_rad, 0.0), max_opening_rad)
    idle_angle_rad = p[IDLE_CLOSED_ANGLE_RAD] + opening_rad
    governs = pedal_angle_rad < idle_angle_rad
    throttle_angle_rad = max(pedal_angle_rad, idle_angle_rad)
    spark_reserve_rad = p[IDLE_SPARK_RESERVE_RAD]
    spark_retard_rad = 0.0
    if governs:
        spark_retard_rad = min(max(spark_reserve_rad - p[IDLE_SPARK_GAIN_S] * speed_error_rad_s, 0.0),
                               2.0 * spark_reserve_rad)
    winding_up = ((opening_rad >= max_opening_rad and speed_error_rad_s > 0.0)
                  or (opening_rad <= 0.0 and speed_error_rad_s < 0.0))
    d_integral_rad = speed_error_rad_s if (governs and not winding_up) else 0.0

    # manifold outputs (isothermal)
    manifold_temperature_k = p[MAN_TEMPERATURE_K]

    # throttle: plate open area plus leakage, compressible orifice flow (negative for back flow)
    radius_m = 0.5 * p[THR_BORE_M]
    shaft_ratio = p[THR_SHAFT_M] / p[THR_BORE_M]
    c = max(math.cos(throttle_angle_rad) / math.cos(p[THR_CLOSED_ANGLE_RAD]), shaft_ratio)
    open_area_m2 = radius_m ** 2 * (pi * (1.0 - c) - _strip_area(shaft_ratio)
                                    + c * _strip_area(min(shaft_ratio / c, 1.0)))
    area_m2 = open_area_m2 + p[THR_LEAKAGE_AREA_M2]
    ambient_pressure_pa = p[THR_AMBIENT_PRESSURE_PA]
    if ambient_pressure_pa >= manifold_pressure_pa:
        up_pressure_pa, down_pressure_pa = ambient_pressure_pa, manifold_pressure_pa
        up_temperature_k, direction = p[THR_AMBIENT_TEMPERATURE_K], 1.0
    else:
        up_pressure_pa, down_pressure_pa = manifold_pressure_pa, ambient_pressure_pa
        up_temperature_k, direction = manifold_temperature_k, -1.0
    g = p[THR_HEAT_CAPACITY_RATIO]
    laminar_ratio = p[THR_LAMINAR_PRESSURE_RATIO]
    critical_ratio = (2.0 / (g + 1.0)) ** (g / (g - 1.0))
    ratio = min(max(down_pressure_pa / up_pressure_pa, critical_ratio), 1.0)
    if ratio > laminar_ratio:
        s = 1.0 - ratio
        psi = s * (p[THR_LAMINAR_LINEAR] + p[THR_LAMINAR_CUBIC] * (s * s))
    else:
        psi = _isentropic_flow_function(min(ratio, laminar_ratio), g)
    throttle_flow_kg_s = (p[THR_DISCHARGE_COEFFICIENT_RATIO] * area_m2 * up_pressure_pa
                          / math.sqrt(p[THR_GAS_CONSTANT_J_KGK] * up_temperature_k) * psi) * direction

    # cylinder air: speed-density flow with a parabolic volumetric efficiency
    peak_speed_rad_s = p[AIR_PEAK_VOLUMETRIC_SPEED_RAD_S]
    volumetric_eff = (p[AIR_PEAK_VOLUMETRIC_EFF]
                      - p[AIR_VOLUMETRIC_DROOP_RATIO] * ((speed_rad_s - peak_speed_rad_s) / peak_speed_rad_s) ** 2)
    density_kg_m3 = manifold_pressure_pa / (p[AIR_GAS_CONSTANT_J_KGK] * manifold_temperature_k)
    air_flow_kg_s = volumetric_eff * p[AIR_DISPLACEMENT_M3] * speed_rad_s / (4.0 * pi) * density_kg_m3

    # ECU: its own speed-density estimate of the air from its map
    estimated_air_kg_s = (_mapped_volumetric_eff(speed_rad_s, manifold_pressure_pa, p) * p[EST_DISPLACEMENT_M3]
                          * speed_rad_s / (4.0 * pi) * manifold_pressure_pa
                          / (p[EST_GAS_CONSTANT_J_KGK] * manifold_temperature_k))

    # ECU: warm-up enrichment, PI λ correction in its window, film compensation, fuel cut-off
    coldness = ((p[ECU_WARM_TEMPERATURE_K] - coolant_temperature_k)
                / (p[ECU_WARM_TEMPERATURE_K] - p[ECU_COLD_TEMPERATURE_K]))
    enrichment_frac = p[ECU_COLD_ENRICHMENT_FRAC] * min(max(coldness, 0.0), 1.0)
    target_lambda_ratio = p[ECU_TARGET_LAMBDA_RATIO] / (1.0 + enrichment_frac)
    raw_error = measured_lambda_ratio - target_lambda_ratio
    lambda_error = raw_error if abs(raw_error) < p[ECU_CLOSED_LOOP_WINDOW_RATIO] else 0.0
    pi_term = p[ECU_PROPORTIONAL_GAIN_RATIO] * (lambda_error + lambda_integral_s / p[ECU_INTEGRAL_TIME_S])
    limit = p[ECU_CORRECTION_LIMIT_FRAC]
    correction_ratio = min(max(1.0 + pi_term, 1.0 - limit), 1.0 + limit)
    desired_kg_s = estimated_air_kg_s / (p[ECU_STOICHIOMETRIC_AFR_RATIO] * target_lambda_ratio) * correction_ratio
    compensated_kg_s = ((desired_kg_s - film_estimate_kg / p[ECU_FILM_EVAPORATION_TIME_S])
                        / (1.0 - p[ECU_FILM_DEPOSIT_FRAC]))
    share = p[ECU_FILM_COMPENSATION_FRAC]
    command_kg_s = max(share * compensated_kg_s + (1.0 - share) * desired_kg_s, 0.0) * (1.0 - fuel_cut_frac)
    injection_time_s = 0.0
    if command_kg_s > 0.0:
        ecu_open_flow_kg_s = p[ECU_INJ_EFFECTIVE_AREA_M2] * math.sqrt(
            2.0 * p[ECU_INJ_FUEL_DENSITY_KG_M3] * max(p[ECU_INJ_PRESSURE_DIFFERENCE_PA], 0.0))
        ecu_dead_time_s = p[ECU_INJ_NOMINAL_DEAD_TIME_S] * p[ECU_INJ_NOMINAL_VOLTAGE_V] / battery_voltage_v
        per_injection_kg = command_kg_s / (speed_rad_s * p[ECU_INJ_CYLINDER_COUNT] / (4.0 * pi))
        injection_time_s = per_injection_kg / ecu_open_flow_kg_s + ecu_dead_time_s
    d_film_estimate_kg_s = (p[ECU_FILM_DEPOSIT_FRAC] * command_kg_s
                            - film_estimate_kg / p[ECU_FILM_EVAPORATION_TIME_S])
    d_lambda_integral = lambda_error * (1.0 - fuel_cut_frac)

    # injectors: fuel delivered for the injection time
    open_flow_kg_s = p[INJ_EFFECTIVE_AREA_M2] * math.sqrt(
        2.0 * p[INJ_FUEL_DENSITY_KG_M3] * max(p[INJ_PRESSURE_DIFFERENCE_PA], 0.0))
    dead_time_s = p[INJ_NOMINAL_DEAD_TIME_S] * p[INJ_NOMINAL_VOLTAGE_V] / battery_voltage_v
    injected_kg_s = (open_flow_kg_s * max(injection_time_s - dead_time_s, 0.0)
                     * (speed_rad_s * p[INJ_CYLINDER_COUNT] / (4.0 * pi)))

    # wall film (x–τ)
    deposit_frac = p[FILM_DEPOSIT_FRAC]
    evaporation_time_s = p[FILM_EVAPORATION_TIME_S]
    cylinder_fuel_kg_s = (1.0 - deposit_frac) * injected_kg_s + film_mass_kg / evaporation_time_s
    d_film_mass_kg_s = deposit_frac * injected_kg_s - film_mass_kg / evaporation_time_s

    # combustion: λ and brake torque
    stoichiometric_afr = p[CMB_STOICHIOMETRIC_AFR_RATIO]
    burnt_per_cycle_kg = min(cylinder_fuel_kg_s, air_flow_kg_s / stoichiometric_afr) * 4.0 * pi / speed_rad_s
    stoichiometric_air_kg_s = stoichiometric_afr * max(cylinder_fuel_kg_s, 1e-12)
    by_speed_eff = max(p[CMB_INDICATED_EFF] + p[CMB_EFFICIENCY_SLOPE_S_RAD] * speed_rad_s, 0.0)
    lambda_eff = max(1.0 - ((air_flow_kg_s * (1.0 / stoichiometric_air_kg_s) - p[CMB_BEST_LAMBDA_RATIO])
                            / p[CMB_LAMBDA_WIDTH_RATIO]) ** 2, 0.0)
    spark_eff = max(1.0 - (spark_retard_rad / p[CMB_SPARK_WIDTH_RAD]) ** 2, 0.0)
    efficiency = by_speed_eff * lambda_eff * spark_eff
    speed_krpm = speed_rad_s * 60.0 / (2.0 * pi) / 1000.0
    friction_pa = (p[CMB_FRICTION_CONSTANT_PA] + p[CMB_FRICTION_LINEAR_PA] * speed_krpm
                   + p[CMB_FRICTION_QUADRATIC_PA] * speed_krpm * speed_krpm)
    losses_pa = friction_pa + (p[CMB_EXHAUST_PRESSURE_PA] - manifold_pressure_pa)
    torque_nm = (efficiency * burnt_per_cycle_kg * p[CMB_LOWER_HEATING_VALUE_J_KG] / (4.0 * pi)
                 - losses_pa * p[CMB_DISPLACEMENT_M3] / (4.0 * pi))
    lambda_ratio = air_flow_kg_s / stoichiometric_air_kg_s

    # λ sensor: Padé transport delay, then a first-order sensor
    seen_lambda_ratio = min(lambda_ratio, p[LS_MAX_LAMBDA_RATIO])
    delayed_lambda_ratio = 2.0 * transport_lambda_ratio - seen_lambda_ratio
    d_transport = 2.0 / p[LS_TRANSPORT_DELAY_S] * (seen_lambda_ratio - transport_lambda_ratio)
    d_measured = (delayed_lambda_ratio - measured_lambda_ratio) / p[LS_SENSOR_TIME_S]

    # manifold and crankshaft
    d_pressure_pa_s = (p[MAN_GAS_CONSTANT_J_KGK] * manifold_temperature_k / p[MAN_VOLUME_M3]
                       * (throttle_flow_kg_s - air_flow_kg_s))
    d_speed_rad_s2 = ((torque_nm - p[CS_LOAD_RATIO] * load_torque_nm - p[CS_FRICTION_NM_S] * speed_rad_s)
                      / p[CS_INERTIA_KG_M2])

    dx = np.empty(8)
    dx[0] = d_integral_rad
    dx[1] = d_pressure_pa_s
    dx[2] = d_film_estimate_kg_s
    dx[3] = d_lambda_integral
    dx[4] = d_film_mass_kg_s
    dx[5] = d_transport
    dx[6] = d_measured
    dx[7] = d_speed_rad_s2
    return dx


@numba.njit
def rk4(x0, steps, dt_s, pedal_angle_rad, load_torque_nm, battery_voltage_v, coolant_temperature_k, fuel_cut_frac,
        p):
    """The classical RK4 method as enginelab runs it, at constant inputs and fuel cut-off: ``steps``
    steps of ``dt_s`` from ``x0``. Returns the state history [steps + 1, 8] at t_0 … t_steps."""
    history = np.empty((steps + 1, x0.size))
    history[0] = x0
    x = x0.copy()
    inputs = (pedal_angle_rad, load_torque_nm, battery_voltage_v, coolant_temperature_k, fuel_cut_frac, p)
    for k in range(steps):
        t = k * dt_s
        a = rhs(t, x, *inputs)
        b = rhs(t + 0.5 * dt_s, x + dt_s * (0.5 * a), *inputs)
        c = rhs(t + 0.5 * dt_s, x + dt_s * (0.5 * b), *inputs)
        e = rhs(t + dt_s, x + dt_s * c, *inputs)
        x = x + dt_s * (_SIXTH * a + _THIRD * b + _THIRD * c + _SIXTH * e)
        history[k + 1] = x
    return history


# ---- the check against enginelab ---------------------------------------------------------------------
#: a typical magnitude of each state, for solve_ivp's atol and as the floor of relative differences
#: of states that stay near zero (the idle integral off idle, the λ integral in equilibrium)
STATE_SCALES = np.array([1.0, 1.0e5, 1.0e-5, 1.0e-2, 1.0e-5, 1.0, 1.0, 100.0])


def _relative(mine, theirs, floor=None):
    """Per-entry |mine - theirs| / max(|mine|, |theirs|, floor); 0 where both are 0."""
    mine, theirs = np.asarray(mine, float), np.asarray(theirs, float)
    scale = np.maximum(np.abs(mine), np.abs(theirs))
    if floor is not None:
        scale = np.maximum(scale, floor)
    return np.where(scale > 0.0, np.abs(mine - theirs) / np.where(scale > 0.0, scale, 1.0), 0.0)


def _input_args(point):
    return tuple(float(point[name]) for name in INPUT_NAMES)


def check(rhs_tolerance: float = 1e-12, final_tolerance: float = 1e-9) -> bool:
    """Compare :func:`rhs` with enginelab's si-2l: (a) the derivatives at the initial state and at
    perturbed and branch-exercising states, (b) a 10 s solve_ivp DOP853 run with enginelab's 0.1 ms
    RK4 run (relative to max(|value|, :data:`STATE_SCALES`)), (c) the time of one rhs call and of
    the solve_ivp run. Prints the figures; True if both comparisons pass."""
    import dataclasses

    from scipy.integrate import solve_ivp

    from enginelab import presets
    from enginelab.core.simulation import Simulation

    engine = presets.load("si-2l")
    system, point = engine.system, engine.operating_point
    assert system.states == STATE_NAMES, system.states
    assert system.discrete_states == ("ecu.fuel_cut_frac",), system.discrete_states
    assert set(system.inputs) == set(INPUT_NAMES), system.inputs
    assert not system.events, "the transcription has no stall event"

    def derivative_differences(params, states, discrete, inputs):
        theirs = system.rhs(0.0, {**states, **discrete}, inputs, params)
        theirs = np.array([float(theirs[name]) for name in STATE_NAMES])
        x = np.array([float(states[name]) for name in STATE_NAMES])
        mine = rhs(0.0, x, *_input_args(inputs), float(discrete["ecu.fuel_cut_frac"]), parameters(params))
        return _relative(mine, theirs), mine, theirs

    # (a) derivatives
    x0 = {k: float(v) for k, v in system.initial_state(engine.params).items()}
    d0 = {k: float(v) for k, v in system.initial_discrete_state(engine.params).items()}
    rng = np.random.default_rng(2024)
    cases = [("initial state", engine.params, x0, d0, point)]
    offsets = np.array([0.5, 1e4, 2e-6, 5e-3, 2e-6, 0.05, 0.05, 20.0])
    for i in range(4):
        values = np.array([x0[n] for n in STATE_NAMES]) * rng.uniform(0.8, 1.2, 8) + offsets * rng.normal(size=8)
        values[[2, 4]] = np.abs(values[[2, 4]])
        cases.append((f"perturbed {i + 1}", engine.params, dict(zip(STATE_NAMES, values)), d0, point))

    def varied(label, params=engine.params, cut=0.0, inputs=None, **states):
        cases.append((label, params, {**x0, **states}, {"ecu.fuel_cut_frac": cut}, {**point, **(inputs or {})}))
    idle_point = engine.idle_point
    spark = {**engine.params, "idle": dataclasses.replace(engine.params["idle"], spark_reserve_rad=0.1,
                                                          spark_gain_s=0.003)}
    varied("idle governs, integrator runs", inputs=idle_point, **{"crankshaft.speed_rad_s": 80.0,
                                                                 "idle.speed_error_integral_rad": 2.0})
    varied("idle opening at its limit", inputs=idle_point, **{"crankshaft.speed_rad_s": 40.0,
                                                             "idle.speed_error_integral_rad": 30.0})
    varied("idle, spark path on", params=spark, inputs=idle_point, **{"crankshaft.speed_rad_s": 75.0})
    varied("choked throttle", **{"manifold.pressure_pa": 0.3e5})
    varied("ECU map held at its edges", **{"manifold.pressure_pa": 0.2e5, "crankshaft.speed_rad_s": 700.0})
    varied("ECU map between its nodes", **{"manifold.pressure_pa": 0.77e5, "crankshaft.speed_rad_s": 480.0})
    varied("laminar throttle branch", **{"manifold.pressure_pa": 0.995e5})
    varied("throttle back flow", **{"manifold.pressure_pa": 1.05e5})
    varied("λ outside the loop window", **{"lambda_sensor.measured_lambda_ratio": 1.5})
    varied("λ correction clipped", **{"ecu.lambda_error_integral_s": 0.5})
    varied("rich, film compensation below zero", **{"film.film_mass_kg": 4e-4, "ecu.film_estimate_kg": 4e-4})
    varied("cold coolant", inputs={"ecu.coolant_temperature_k": 273.0})
    varied("colder than the full enrichment", inputs={"ecu.coolant_temperature_k": 240.0})
    varied("fuel cut off", cut=1.0, **{"film.film_mass_kg": 0.0})
    varied("fuel cut off, film evaporating", cut=1.0, **{"film.film_mass_kg": 1e-5, "ecu.film_estimate_kg": 1e-5})
    print("(a) rhs vs enginelab System.rhs, max relative difference over the 8 derivatives:")
    worst = np.zeros(8)
    for label, params, states, discrete, inputs in cases:
        difference, _, _ = derivative_differences(params, states, discrete, inputs)
        worst = np.maximum(worst, difference)
        print(f"    {label:<38s} {difference.max():.1e}")
    print("    worst per state: " + ", ".join(f"{n.split('.', 1)[1]} {w:.1e}" for n, w in zip(STATE_NAMES, worst)))
    rhs_ok = bool(worst.max() <= rhs_tolerance)

    # (b) a 10 s run: solve_ivp DOP853 on rhs against enginelab's RK4 at 0.1 ms
    duration_s, p = 10.0, parameters(engine.params)
    start = np.array([x0[n] for n in STATE_NAMES])
    args = (*_input_args(point), d0["ecu.fuel_cut_frac"], p)  # fuel cut held at its initial value

    def run_scipy():
        return solve_ivp(rhs, (0.0, duration_s), start, method="DOP853", rtol=1e-10, atol=1e-12 * STATE_SCALES,
                         args=args)
    run_scipy()  # warm-up
    clock = time.perf_counter()
    solution = run_scipy()
    scipy_s = time.perf_counter() - clock
    assert solution.success, solution.message
    simulation = Simulation(system, 1e-4, duration_s, method="rk4", record=())
    result = simulation.run(engine.params, point)
    final = result.final()
    theirs = np.array([final[n] for n in STATE_NAMES])
    difference = _relative(solution.y[:, -1], theirs, STATE_SCALES)
    cut = np.asarray(result["ecu.fuel_cut_frac"])
    print(f"(b) 10 s at the operating point, solve_ivp DOP853 (rtol 1e-10, {solution.nfev} rhs calls, "
          f"{solution.t.size - 1} steps) vs enginelab RK4 at 0.1 ms:")
    for name, mine, other, d in zip(STATE_NAMES, solution.y[:, -1], theirs, difference):
        print(f"    {name:<38s} {mine: .12e} {other: .12e}  rel {d:.1e}")
    print(f"    ecu.fuel_cut_frac over enginelab's run: min {cut.min():g}, max {cut.max():g}")
    final_ok = bool(difference.max() <= final_tolerance and cut.min() == 0.0 and cut.max() == 0.0)

    # (c) timings
    x = start.copy()
    calls = 100_000
    clock = time.perf_counter()
    for _ in range(calls):
        rhs(0.0, x, *args)
    call_us = (time.perf_counter() - clock) / calls * 1e6
    print(f"(c) one rhs call from Python: {call_us:.2f} µs; solve_ivp DOP853 10 s: {scipy_s * 1e3:.0f} ms "
          f"({scipy_s / solution.nfev * 1e6:.1f} µs per rhs call inside solve_ivp)")
    ok = rhs_ok and final_ok
    print("check", "passed" if ok else "FAILED")
    return ok


if __name__ == "__main__":
    raise SystemExit(0 if check() else 1)
