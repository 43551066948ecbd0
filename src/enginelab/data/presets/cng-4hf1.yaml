name: cng-4hf1
description: The CNG-converted HICOM/Isuzu 4HF1 (4.3 L, four cylinders) of Arifin et al. as a mean-value SI engine with gas injection from a pressure regulator and charge backflow.
illustrative: true
source: Displacement (4,300 cc), regulator 3-5 bar above the manifold and the structure from Arifin et al., State-space formulation for a CNG converted diesel engine (Fig. 1, eq. 23-58); throttle, volumetric efficiency, efficiency, injector and controller numbers are illustrative, chosen by the enginelab developers; not measured data.
citation: Arifin et al.; Kiencke & Nielsen section 3.2.2 for the λ loop.
licence: MIT (part of enginelab); the cited figures are facts from the paper.
assembly: cng_engine
fuel: natural_gas
signals:
  speed: crankshaft.speed_rad_s
  torque: combustion.torque_nm
  air_flow: backflow.trapped_air_kg_s
  fuel_flow: gas_injectors.gas_flow_kg_s
  manifold_pressure: manifold.pressure_pa
inputs:                             # the names every preset gives the same user input
  pedal_angle_rad: idle.pedal_angle_rad
  load_torque_nm: crankshaft.load_torque_nm
operating_point:
  idle.pedal_angle_rad: 20 deg
  crankshaft.load_torque_nm: 120.0
idle_point:
  idle.pedal_angle_rad: 7 deg
  crankshaft.load_torque_nm: 10.0
parameters:
  throttle:
    bore_m: 0.070
    shaft_m: 0.009
    closed_angle_rad: 7 deg
    leakage_area_m2: 6.0e-6
  manifold:
    volume_m3: 4.0 L
    initial_pressure_pa: 0.5 bar
  air:
    displacement_m3: 4.3 L
    peak_volumetric_eff: 0.85
    peak_volumetric_speed_rad_s: 2000 rpm
    volumetric_droop_ratio: 0.25
  air_estimate:                     # the ECU's speed-density calibration: illustrative, its η_v law
    displacement_m3: 4.3 L          # 0.83/0.85 of the engine's at every speed (droop 0.25 × 0.83/0.85)
    peak_volumetric_eff: 0.83
    peak_volumetric_speed_rad_s: 2000 rpm
    volumetric_droop_ratio: 0.24411764705882352
  backflow:
    backflow_frac: 0.03
  gas_injectors:
    cylinder_count: 4
    nozzle_area_m2: 5.0e-6
    regulator_offset_pa: 4 bar
  combustion:
    displacement_m3: 4.3 L
    indicated_eff: 0.36
  ecu:
    injector:
      cylinder_count: 4
      nozzle_area_m2: 5.0e-6
      regulator_offset_pa: 4 bar
  crankshaft:
    inertia_kg_m2: 0.6
    initial_speed_rad_s: 1500 rpm
