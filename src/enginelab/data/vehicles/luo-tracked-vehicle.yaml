name: luo-tracked-vehicle
description: A tracked vehicle after Luo et al.'s, with the mean-value turbocharged DEUTZ BF6M1015CP (turbo-diesel-bf6m1015), a torque converter with lock-up clutch and a four-speed automatic gearbox, for the 0-32 km/h runs of Luo et al. section 4.1.
illustrative: true
source: "The engine is the engine preset turbo-diesel-bf6m1015 (its rated point and rotor inertia from Luo et al., the rest illustrative). Luo et al. give no vehicle, converter or gearbox figures: mass, road load, sprocket radius, gears, converter and shift schedule are illustrative, chosen by the enginelab developers for a 20 t tracked vehicle (rolling resistance of tracks on a hard road, 60 % grade in first gear at stall, about 65 km/h in top gear at rated speed); not a particular vehicle, and not measured data. The torque curves and the fuel map are the engine preset's steady full-load and motoring torques and fuel flows, computed by enginelab on a dynamometer (enginelab.analysis.engine_maps.steady_map: 50 s at each speed and pedal, 1 ms RK4 steps; tests/integration/test_tracked_vehicle.py checks them)."
citation: Luo et al., Analysis of vehicle powertrain dynamic performance (section 2, eq. 3-6, section 4.1); road load after Arifin et al. eq. 93.
licence: MIT (part of enginelab)
assembly: automatic_vehicle
options:
  engine: mean-value
engine_preset: turbo-diesel-bf6m1015
fuel: diesel
parameters:
  body:
    mass_kg: 20000.0
    drag_coefficient_ratio: 1.0
    frontal_area_m2: 6.0
    rolling_resistance_ratio: 0.04     # tracks on a hard road: 0.03-0.06
    air_density_kg_m3: 1.2
    wheel_radius_m: 0.30               # the drive sprocket's pitch radius
    wheel_inertia_kg_m2: 60.0          # sprockets, road wheels and tracks, at the sprocket
    max_brake_force_n: 140 kN
  crankshaft:
    initial_speed_rad_s: 650 rpm
  intake:
    initial_pressure_pa: 1.0 bar
  exhaust:
    initial_pressure_pa: 1.02 bar
    initial_temperature_k: 450.0
  turbo:
    initial_speed_rad_s: 1500.0
  engine:
    # the engine preset's steady brake torque at full and zero pedal and its steady fuel flow (see
    # source; enginelab.analysis.engine_maps.steady_map); the governor cuts the fuel from 2100 to 2300 rpm
    curve_speed_rad_s: &speeds [600 rpm, 700 rpm, 800 rpm, 1000 rpm, 1200 rpm, 1300 rpm, 1400 rpm, 1450 rpm, 1500 rpm, 1600 rpm, 1800 rpm, 2000 rpm, 2100 rpm, 2200 rpm]
    full_load_torque_nm: [909.9, 932.3, 957.1, 1018.2, 1107.4, 1173.0, 1268.4, 1337.6, 1427.1, 1421.5, 1408.1, 1389.6, 1376.9, 569.2]
    motoring_torque_nm: [-81.0, -86.3, -92.1, -104.9, -119.3, -127.0, -135.2, -139.4, -143.8, -152.7, -171.8, -192.5, -203.4, -214.7]
    idle_speed_rad_s: 650 rpm
    idle_gain_nm_s: 60.0
    rated_speed_rad_s: 2300 rpm
    # the mapped engine of --engine map: the fuel map of the same steady runs, and a torque lag
    # in place of the turbo's (illustrative)
    torque_time_constant_s: 0.3
    map_speed_rad_s: *speeds
    map_torque_nm: [-250.0, 0.0, 200.0, 400.0, 600.0, 800.0, 1000.0, 1200.0, 1300.0, 1400.0, 1450.0]
    map_fuel_flow_kg_s:
      - [0.000 g/s, 0.283 g/s, 0.946 g/s, 1.605 g/s, 2.270 g/s, 2.936 g/s, 3.602 g/s, 4.268 g/s, 4.601 g/s, 4.934 g/s, 5.101 g/s]   # 600 rpm
      - [0.000 g/s, 0.352 g/s, 1.124 g/s, 1.893 g/s, 2.668 g/s, 3.444 g/s, 4.220 g/s, 4.996 g/s, 5.384 g/s, 5.772 g/s, 5.966 g/s]   # 700 rpm
      - [0.000 g/s, 0.430 g/s, 1.310 g/s, 2.188 g/s, 3.073 g/s, 3.959 g/s, 4.828 g/s, 5.636 g/s, 6.040 g/s, 6.444 g/s, 6.646 g/s]   # 800 rpm
      - [0.000 g/s, 0.614 g/s, 1.706 g/s, 2.804 g/s, 3.907 g/s, 5.011 g/s, 6.113 g/s, 7.214 g/s, 7.765 g/s, 8.315 g/s, 8.590 g/s]   # 1000 rpm
      - [0.000 g/s, 0.840 g/s, 2.141 g/s, 3.457 g/s, 4.777 g/s, 6.096 g/s, 7.411 g/s, 8.724 g/s, 9.381 g/s, 10.037 g/s, 10.365 g/s]   # 1200 rpm
      - [0.000 g/s, 0.970 g/s, 2.374 g/s, 3.798 g/s, 5.226 g/s, 6.652 g/s, 8.073 g/s, 9.489 g/s, 10.196 g/s, 10.904 g/s, 11.257 g/s]   # 1300 rpm
      - [0.000 g/s, 1.112 g/s, 2.619 g/s, 4.151 g/s, 5.686 g/s, 7.218 g/s, 8.743 g/s, 10.262 g/s, 11.020 g/s, 11.778 g/s, 12.157 g/s]   # 1400 rpm
      - [0.000 g/s, 1.189 g/s, 2.746 g/s, 4.332 g/s, 5.920 g/s, 7.504 g/s, 9.082 g/s, 10.652 g/s, 11.435 g/s, 12.216 g/s, 12.606 g/s]   # 1450 rpm
      - [0.000 g/s, 1.268 g/s, 2.876 g/s, 4.515 g/s, 6.157 g/s, 7.794 g/s, 9.423 g/s, 11.044 g/s, 11.852 g/s, 12.657 g/s, 13.059 g/s]   # 1500 rpm
      - [0.000 g/s, 1.432 g/s, 3.145 g/s, 4.892 g/s, 6.640 g/s, 8.381 g/s, 10.113 g/s, 11.836 g/s, 12.694 g/s, 13.549 g/s, 13.977 g/s]   # 1600 rpm
      - [0.000 g/s, 1.794 g/s, 3.723 g/s, 5.684 g/s, 7.643 g/s, 9.591 g/s, 11.528 g/s, 13.455 g/s, 14.415 g/s, 15.373 g/s, 15.852 g/s]   # 1800 rpm
      - [0.000 g/s, 2.213 g/s, 4.359 g/s, 6.533 g/s, 8.701 g/s, 10.856 g/s, 13.001 g/s, 15.139 g/s, 16.209 g/s, 17.278 g/s, 17.813 g/s]   # 2000 rpm
      - [0.000 g/s, 2.444 g/s, 4.700 g/s, 6.980 g/s, 9.253 g/s, 11.513 g/s, 13.765 g/s, 16.017 g/s, 17.146 g/s, 18.276 g/s, 18.841 g/s]   # 2100 rpm
      - [0.000 g/s, 2.683 g/s, 5.056 g/s, 7.444 g/s, 9.822 g/s, 12.198 g/s, 14.574 g/s, 16.950 g/s, 18.138 g/s, 19.326 g/s, 19.920 g/s]   # 2200 rpm
  converter:
    ratio_nodes_ratio: [0.0, 0.2, 0.4, 0.6, 0.8, 0.85, 0.9, 0.95, 1.0]
    capacity_nm_s2: [0.040, 0.040, 0.039, 0.037, 0.031, 0.028, 0.024, 0.014, 0.0]
    torque_ratio: [2.5, 2.2, 1.9, 1.55, 1.15, 1.0, 1.0, 1.0, 1.0]
    capacity_nm: 3000.0
  gearbox:
    gear_ratio: [3.2, 1.95, 1.3, 0.95]
    final_drive_ratio: 3.8
    efficiency_frac: 0.88
    input_inertia_kg_m2: 0.4
  pcm:
    upshift_light_m_s: [8 km/h, 14 km/h, 22 km/h]
    upshift_full_m_s: [18 km/h, 30 km/h, 45 km/h]
    hysteresis_m_s: 4 km/h
    gear_time_s: 1.5
    lockup_gear_count: 2
    lockup_speed_m_s: 15 km/h
