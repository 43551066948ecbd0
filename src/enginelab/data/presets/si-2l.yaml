name: si-2l
description: Four-cylinder 2.0 L port-injected gasoline engine, mean-value model (throttle, isothermal manifold, speed-density air flow, injectors with wall film, combustion torque, λ sensor, ECU with PI λ control and film compensation, crankshaft).
illustrative: true
source: Illustrative parameters chosen by the enginelab developers to be typical of a 2.0 L naturally aspirated SI engine (at full load 11.4 bar bmep, 182 N·m, at 3000-4000 rpm and 100 kW at 6000 rpm); not measured data.
citation: Model structure after Arifin et al. eq. 1-14, Kiencke & Nielsen sections 3.2.2-3.2.6 and Aquino (SAE 810494) for the wall film; friction after Heywood (1988) ch. 13.
licence: MIT (part of enginelab)
assembly: si_engine
fuel: gasoline
signals:
  speed: crankshaft.speed_rad_s
  torque: combustion.torque_nm
  air_flow: air.air_flow_kg_s
  fuel_flow: film.cylinder_fuel_flow_kg_s
  manifold_pressure: manifold.pressure_pa
  fuel_cut: ecu.fuel_cut_frac
inputs:                             # the names every preset gives the same user input
  pedal_angle_rad: idle.pedal_angle_rad
  load_torque_nm: crankshaft.load_torque_nm
  battery_voltage_v: injectors.battery_voltage_v
  coolant_temperature_k: ecu.coolant_temperature_k
operating_point:
  idle.pedal_angle_rad: 15 deg
  crankshaft.load_torque_nm: 40.0
  injectors.battery_voltage_v: 14.0
  ecu.coolant_temperature_k: 363.0
idle_point:
  idle.pedal_angle_rad: 7 deg
  crankshaft.load_torque_nm: 5.0
  injectors.battery_voltage_v: 14.0
  ecu.coolant_temperature_k: 363.0
parameters:
  idle:                             # the overrun (dashpot) opening: illustrative, chosen to hold the
    overrun_opening_rad: 6 deg      # manifold at 0.2-0.3 bar when coasting at 2000-3000 rpm, fully open
    overrun_speed_rad_s: 1530 rpm   # from 2000 rpm, shut below the coasting fuel cut-off's 1530 rpm
    overrun_ramp_rad_s: 470 rpm
  throttle:
    bore_m: 0.060
    shaft_m: 0.008
    closed_angle_rad: 7 deg
    leakage_area_m2: 3.0e-6
    discharge_coefficient_ratio: 0.8
    ambient_pressure_pa: 1.0 bar
    ambient_temperature_k: 298.0
  manifold:
    volume_m3: 2.0 L
    initial_pressure_pa: 0.5 bar
    initial_temperature_k: 298.0
  air:
    displacement_m3: 2.0 L
    peak_volumetric_eff: 0.95
    peak_volumetric_speed_rad_s: 4500 rpm
    volumetric_droop_ratio: 0.25
  air_estimate:                     # the ECU's own map: illustrative, as if calibrated on another engine
    displacement_m3: 2.0 L          # of the series (3 % under the engine's η_v at light load, 1 % over
    map_speed_rad_s: [600 rpm, 1000 rpm, 2000 rpm, 3000 rpm, 4000 rpm, 5000 rpm, 6000 rpm]  # at full load)
    map_pressure_pa: [0.3 bar, 0.6 bar, 1.0 bar]
    map_volumetric_eff: [[0.739, 0.755, 0.770], [0.775, 0.791, 0.807], [0.847, 0.864, 0.882],
                         [0.895, 0.913, 0.931], [0.918, 0.937, 0.956], [0.918, 0.937, 0.956],
                         [0.895, 0.913, 0.931]]
  combustion:
    displacement_m3: 2.0 L
    indicated_eff: 0.41
    # Barnes-Moss (0.97, 0.15, 0.05 bar; Heywood 1988 ch. 13) less the 25 % by which the friction of
    # 1997-2003 SI engines had fallen (Nam & Sorab, SAE 2004-01-1458)
    friction_constant_pa: 0.7275 bar
    friction_linear_pa: 0.1125 bar
    friction_quadratic_pa: 0.0375 bar
    best_lambda_ratio: 1.05
    lambda_width_ratio: 1.5
    spark_width_rad: 50 deg
  injectors:
    cylinder_count: 4
    effective_area_m2: 1.4e-7
    pressure_difference_pa: 3 bar
    nominal_dead_time_s: 1 ms
  film:
    deposit_frac: 0.3
    evaporation_time_s: 0.25
  lambda_sensor:
    transport_delay_s: 0.05
    sensor_time_s: 0.1
  ecu:
    target_lambda_ratio: 1.0
    film_deposit_frac: 0.27          # the ECU's film model, calibrated within 10 % of the engine's
    film_evaporation_time_s: 0.22
    proportional_gain_ratio: 0.3
    integral_time_s: 0.3
  crankshaft:
    inertia_kg_m2: 0.16
    initial_speed_rad_s: 1500 rpm
