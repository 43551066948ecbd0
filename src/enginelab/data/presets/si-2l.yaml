name: si-2l
description: Four-cylinder 2.0 L port-injected gasoline engine, mean-value model (throttle, isothermal manifold, speed-density cylinders, crankshaft).
illustrative: true
source: Illustrative parameters chosen by the enginelab developers to be typical of a 2.0 L naturally aspirated SI engine; not measured data.
citation: Model structure after Arifin et al. eq. 1-14 and Kiencke & Nielsen section 3.2.6; friction after Heywood (1988) ch. 13.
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
  cylinders:
    displacement_m3: 2.0 L
    peak_volumetric_eff: 0.86
    peak_volumetric_speed_rad_s: 3300 rpm
    volumetric_droop_ratio: 0.25
    lambda_ratio: 1.0
    indicated_eff: 0.36
  crankshaft:
    inertia_kg_m2: 0.16
    friction_nm_s: 0.0
    initial_speed_rad_s: 1500 rpm
