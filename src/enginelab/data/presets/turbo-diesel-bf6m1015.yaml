name: turbo-diesel-bf6m1015
description: Six-cylinder turbocharged, intercooled diesel after the DEUTZ BF6M1015CP of Luo et al. (bore 132 mm, stroke 145 mm, compression ratio 17.5, 300 kW at 2100 rpm) as a mean-value model.
illustrative: true
source: Geometry, rated point and rotor inertia (0.00085 kg m2) from Luo et al., Analysis of vehicle powertrain dynamic performance (Table 1 and section 3); the turbocharger, volumetric-efficiency, efficiency, friction and exhaust parameters are illustrative, chosen by the enginelab developers to reach about 300 kW at 2100 rpm with 2 bar boost and a full-load BSFC of 209-215 g/kWh from 1000 to 2100 rpm (within the 200-230 g/kWh of heavy-duty diesels); not measured data.
citation: Luo et al.; Arifin et al. eq. 8-14 for the flows.
licence: MIT (part of enginelab); the cited figures are facts from the paper.
assembly: turbo_diesel
fuel: diesel
signals:
  speed: crankshaft.speed_rad_s
  torque: combustion.torque_nm
  air_flow: air.air_flow_kg_s
  fuel_flow: fueling.fuel_flow_kg_s
  manifold_pressure: intake.pressure_pa
inputs:                             # the names every preset gives the same user input
  pedal_frac: fueling.pedal_frac
  load_torque_nm: crankshaft.load_torque_nm
operating_point:
  fueling.pedal_frac: 0.6
  crankshaft.load_torque_nm: 600.0
parameters:
  fueling:
    full_load_fuel_kg: 1.03 g
    smoke_limit_lambda_ratio: 1.3
  compressor:
    compressor_eff: 0.75
    wheel_radius_m: 0.04
    head_coefficient_ratio: 1.0
    reference_flow_kg_s: 0.71
    reference_speed_rad_s: 11250
  intercooler:
    effectiveness_eff: 0.7          # about 330 K charge air at rated boost
    coolant_temperature_k: 298.0
  intake:
    volume_m3: 12 L
    initial_pressure_pa: 1.2 bar
    initial_temperature_k: 330.0
  air:
    displacement_m3: 11.9 L
    peak_volumetric_eff: 0.92
    peak_volumetric_speed_rad_s: 1500 rpm
    volumetric_droop_ratio: 0.15
  combustion:
    displacement_m3: 11.9 L
    indicated_eff: 0.44
    # a heavy-duty diesel's friction, higher than the spark-ignition default (illustrative):
    # fmep 1.1 bar at 1000 rpm, 1.5 bar at 1500 rpm, 2.1 bar at 2100 rpm
    friction_constant_pa: 0.6 bar
    friction_linear_pa: 0.3 bar
    friction_quadratic_pa: 0.2 bar
    # lean diesel combustion: efficiency nearly flat over λ (within 1 % over 1.3-6, 7 % at λ 10 near idle)
    best_lambda_ratio: 1.8
    lambda_width_ratio: 30.0
  exhaust:
    volume_m3: 8 L
    exhaust_energy_frac: 0.35
  turbine:
    effective_area_m2: 1.7e-3
    turbine_eff: 0.7
  turbo:
    inertia_kg_m2: 0.00085
    initial_speed_rad_s: 4000
  crankshaft:
    inertia_kg_m2: 3.0
    initial_speed_rad_s: 1500 rpm
