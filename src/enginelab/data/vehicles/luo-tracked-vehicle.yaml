name: luo-tracked-vehicle
description: A tracked vehicle after Luo et al.'s, with the mean-value turbocharged DEUTZ BF6M1015CP (turbo-diesel-bf6m1015), a torque converter with lock-up clutch and a four-speed automatic gearbox, for the 0-32 km/h runs of Luo et al. section 4.1.
illustrative: true
source: "The engine is the engine preset turbo-diesel-bf6m1015 (its rated point and rotor inertia from Luo et al., the rest illustrative). Luo et al. give no vehicle, converter or gearbox figures: mass, road load, sprocket radius, gears, converter and shift schedule are illustrative, chosen by the enginelab developers for a 20 t tracked vehicle (rolling resistance of tracks on a hard road, 60 % grade in first gear at stall, about 65 km/h in top gear at rated speed); not a particular vehicle, and not measured data. The torque curves are the engine preset's steady full-load and motoring torques, computed by enginelab on a dynamometer (25 s at each speed, 1 ms RK4 steps; tests/integration/test_tracked_vehicle.py checks them)."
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
    # the engine preset's steady brake torque at full and zero pedal (see source); the governor cuts
    # the fuel from 2100 rpm to 2300 rpm
    curve_speed_rad_s: [600 rpm, 700 rpm, 800 rpm, 1000 rpm, 1200 rpm, 1300 rpm, 1400 rpm, 1450 rpm, 1500 rpm, 1600 rpm, 1800 rpm, 2000 rpm, 2100 rpm, 2200 rpm]
    full_load_torque_nm: [912.3, 933.4, 957.6, 1018.1, 1106.9, 1172.0, 1265.6, 1332.1, 1423.8, 1421.5, 1408.1, 1389.6, 1376.9, 569.2]
    motoring_torque_nm: [-80.7, -86.2, -92.0, -104.9, -119.2, -127.0, -135.2, -139.4, -143.8, -152.7, -171.8, -192.5, -203.4, -214.7]
    idle_speed_rad_s: 650 rpm
    idle_gain_nm_s: 60.0
    rated_speed_rad_s: 2300 rpm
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
