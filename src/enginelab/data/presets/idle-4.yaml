name: idle-4
description: Four-state mean-value SI engine for idle-speed control (idle integral, manifold pressure, wall-film mass, speed) with throttle and spark idle control and feed-forward injection.
illustrative: true
source: Engine numbers from the Guzzella & Onder-style idle-speed set of Guzzella & Onder, Introduction to Modeling and Control of Internal Combustion Engine Systems (2nd ed., Springer 2010), ch. 2 — throttle α0 = 3e-6 m² and α1 = 6e-6 m² (read here per degree of command), V_m = 7 L, V_d = 2.48 L, V_c = 0.248 L, σ0 = 14.7, κ = 1.35, λ_l = 0.6 + 0.002 ω, H_l = 42.5 MJ/kg, η_e = 0.3 - 3e-4 ω, friction 7 N·m, Θ = 0.2 kg·m², ω0 = 190 rad/s. Ambient state, the pumping loss of enginelab's torque model, the wall film, the injectors and the idle controller are illustrative, chosen by the enginelab developers; not measured data.
citation: Guzzella & Onder (2010), ch. 2; Kiencke & Nielsen section 3.2.2 for the idle-speed and injection functions.
licence: MIT (part of enginelab); the cited figures are facts from the textbook.
assembly: idle_engine
fuel: gasoline
signals:
  speed: crankshaft.speed_rad_s
  torque: combustion.torque_nm
  air_flow: air.air_flow_kg_s
  fuel_flow: film.cylinder_fuel_flow_kg_s
  manifold_pressure: manifold.pressure_pa
inputs:                             # the names every preset gives the same user input
  pedal_angle_rad: idle.pedal_angle_rad
  load_torque_nm: crankshaft.load_torque_nm
  battery_voltage_v: injectors.battery_voltage_v
operating_point:
  idle.pedal_angle_rad: 0.0
  crankshaft.load_torque_nm: 10.0
  injectors.battery_voltage_v: 14.0
idle_point:
  idle.pedal_angle_rad: 0.0
  crankshaft.load_torque_nm: 10.0
  injectors.battery_voltage_v: 14.0
parameters:
  idle:
    idle_speed_rad_s: 190.0
    closed_angle_rad: 0 deg
    proportional_gain_s: 0.004
    integral_time_s: 0.5
    max_opening_rad: 30 deg
    initial_opening_rad: 5.72 deg          # the opening of the idle point
  throttle:
    leakage_area_m2: 3.0e-6
    area_slope_m2_rad: 3.4377e-4   # 6e-6 m² per degree
    discharge_coefficient_ratio: 1.0
    ambient_pressure_pa: 1.0 bar
    ambient_temperature_k: 298.0
    gas_constant_j_kgk: 287.0
    heat_capacity_ratio: 1.35
  manifold:
    volume_m3: 7.0 L
    gas_constant_j_kgk: 287.0
    initial_pressure_pa: 0.25 bar          # near the idle point
    initial_temperature_k: 298.0
  air: &cylinder_air
    displacement_m3: 2.48 L
    map_speed_rad_s: [0.0, 400.0]          # λ_lω = 0.6 + 0.002 ω, exact between the points
    map_pressure_pa: [0.1 bar, 1.0 bar]    # the same at every pressure: λ_lp carries it
    map_volumetric_eff: [[0.6, 0.6], [1.4, 1.4]]
    clearance_ratio: 0.1                   # V_c / V_d
    exhaust_pressure_pa: 1.0 bar
    heat_capacity_ratio: 1.35
    gas_constant_j_kgk: 287.0
  air_estimate: *cylinder_air             # the ECU's own map: the engine's, as calibrated on it
  ecu:
    stoichiometric_afr_ratio: 14.7         # Guzzella & Onder's σ0 (the fuel table's gasoline: 14.66)
  film:
    initial_film_mass_kg: 4.4e-5          # the film of the idle point, X τ ṁ_f
  combustion:
    displacement_m3: 2.48 L
    stoichiometric_afr_ratio: 14.7         # Guzzella & Onder's σ0 and H_l, which idle-4 burns at
    lower_heating_value_j_kg: 42.5e+6      # (the fuel table's gasoline: 14.66, 43.44 MJ/kg)
    indicated_eff: 0.3
    efficiency_slope_s_rad: -3.0e-4
    best_lambda_ratio: 1.0
    friction_constant_pa: 35470.0          # 7 N·m = fmep V_d / 4π
    friction_linear_pa: 0.0
    friction_quadratic_pa: 0.0
    exhaust_pressure_pa: 1.0 bar
  crankshaft:
    inertia_kg_m2: 0.2
    initial_speed_rad_s: 190.0
