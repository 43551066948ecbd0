name: crossley-cook
description: Crossley & Cook's (1991) throttle-to-crankshaft SI engine, their published regressions (throttle flow, manifold, port flow, torque with the induction-to-power delay) on a crankshaft.
illustrative: false
source: Crossley & Cook (1991), IEE Control 91, pp. 921-925; coefficients as published (cubic throttle term -0.00063)
citation: Crossley & Cook (1991); the coefficients are in enginelab.physics.crossley_cook.
licence: published coefficients, cited as facts
assembly: crossley_cook_engine
fuel: gasoline
signals:
  speed: crankshaft.speed_rad_s
  torque: torque.torque_nm
  air_flow: ports.mass_flow_kg_s
  fuel_flow: torque.fuel_flow_kg_s
  manifold_pressure: manifold.pressure_pa
inputs:                             # the names every preset gives the same user input
  pedal_angle_rad: throttle.angle_rad
  load_torque_nm: crankshaft.load_torque_nm
operating_point:
  throttle.angle_rad: 8.97 deg
  crankshaft.load_torque_nm: 25.0
