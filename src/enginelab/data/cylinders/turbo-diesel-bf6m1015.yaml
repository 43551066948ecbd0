name: turbo-diesel-bf6m1015
description: One cylinder of the six-cylinder turbocharged, intercooled DEUTZ BF6M1015CP diesel of Luo et al. (bore 132 mm, stroke 145 mm, compression ratio 17.5, 300 kW at 2100 rpm), resolved in crank angle, with a triple-Wiebe burn (premixed, mixing-controlled, late burning); the crank-angle counterpart of the mean-value engine preset turbo-diesel-bf6m1015.
illustrative: true
source: Bore, stroke, compression ratio and rated point from Luo et al., Analysis of vehicle powertrain dynamic performance (Table 1); the rod, valves, wall temperatures, the port states and the friction coefficients are illustrative, and so are the three Wiebe functions' shares, starts (0, 3 and 15 degrees after the start of combustion), durations and shapes, since Luo et al. give only the triple-Wiebe form (eq. 1-2) and map the main combustion's duration and quality factor in Figs. 1-2 without printing values, so these are assumed, chosen by the enginelab developers to be typical of a heavy-duty diesel of this size; the published coefficients of Chen & Flynn's friction correlation could not be traced, so its peak-pressure factor here is illustrative too; not measured data.
citation: Luo et al. eq. 1-2 (the triple-Wiebe form, not its values); Kiencke & Nielsen eq. 3.20 with Wolfer's activation temperature (Heywood 1988, Table 10.3); Woschni (1967, SAE 670931); Chen & Flynn (SAE 650733) for the form of the friction.
licence: MIT (part of enginelab); the cited figures are facts from the paper.
fuel: diesel
premixed: false
firing_order: [1, 5, 3, 6, 2, 4]
parameters:
  bore_m: 132 mm
  stroke_m: 145 mm
  rod_length_m: 230 mm
  compression_ratio: 17.5
  oscillating_mass_kg: 3.6        # piston, rings, pin and a third of the rod of a 132 mm bore (illustrative)
  intake_valve_count: 2
  intake_valve_diameter_m: 42 mm
  intake_max_lift_m: 12 mm
  intake_opens_rad: -376 deg
  intake_closes_rad: -150 deg
  exhaust_valve_count: 2
  exhaust_valve_diameter_m: 39 mm
  exhaust_max_lift_m: 12 mm
  exhaust_opens_rad: 130 deg
  exhaust_closes_rad: 374 deg
  head_temperature_k: 550.0
  piston_temperature_k: 600.0
  liner_temperature_k: 450.0
  # the three Wiebe functions (premixed, mixing-controlled, late burning) are assumed, not Luo's:
  # the paper prints the form (eq. 1-2) but no shares, starts, durations or shapes
  wiebe_share_frac: [0.12, 0.78, 0.10]
  wiebe_start_rad: [0 deg, 3 deg, 15 deg]
  wiebe_duration_rad: [10 deg, 55 deg, 80 deg]
  wiebe_shape_ratio: [2.0, 0.9, 1.5]
  reference_speed_rad_s: 2100 rpm
  burning_velocity_m_s: 0.0          # durations constant in crank angle
  ignition_activation_temperature_k: 4650.0
  # fmep about 2 bar at 2100 rpm and 150 bar peak pressure (illustrative)
  friction_constant_pa: 0.4 bar
  friction_linear_pa: 0.2 bar
  friction_quadratic_pa: 0.1 bar
  friction_peak_pressure_ratio: 0.005
conditions:
  speed_rad_s: 1500 rpm
  intake_pressure_pa: 1.8 bar
  intake_temperature_k: 320.0
  exhaust_pressure_pa: 1.6 bar
  exhaust_temperature_k: 800.0
  ignition_rad: -8 deg
  fuel_per_cycle_kg: 120 mg
