name: si-2l
description: Four-cylinder 2.0 L port-injected gasoline engine, mean-value model (throttle, isothermal manifold, speed-density air flow, injectors with wall film, combustion torque, λ sensor, ECU with PI λ control and film compensation, crankshaft).
illustrative: true
source: Illustrative parameters chosen by the enginelab developers to be typical of a 2.0 L naturally aspirated SI engine; not measured data.
citation: Model structure after Arifin et al. eq. 1-14, Kiencke & Nielsen sections 3.2.2-3.2.6 and Aquino (SAE 810494) for the wall film; friction after Heywood (1988) ch. 13.
licence: MIT (part of enginelab)
parameters:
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
    peak_volumetric_eff: 0.86
    peak_volumetric_speed_rad_s: 3300 rpm
    volumetric_droop_ratio: 0.25
  combustion:
    displacement_m3: 2.0 L
    indicated_eff: 0.36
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
    film_deposit_frac: 0.3
    film_evaporation_time_s: 0.25
    proportional_gain_ratio: 0.3
    integral_time_s: 0.3
  crankshaft:
    inertia_kg_m2: 0.16
    initial_speed_rad_s: 1500 rpm
