name: si-2l-egr
description: si-2l with an adiabatic intake manifold and a cooled EGR valve from the exhaust; the fresh-air share of the charge burns and the ECU meters for it.
illustrative: true
source: si-2l's illustrative parameters; the EGR valve's and the manifold's extra numbers are illustrative defaults, and so is the ECU's model of its valve (7 % under the valve's area); not measured data.
citation: as si-2l.
licence: MIT (part of enginelab)
extends: si-2l.yaml                 # si-2l's parameters, on the assembly with EGR
assembly: si_engine
options:
  egr: true
fuel: gasoline
signals:
  speed: crankshaft.speed_rad_s
  torque: combustion.torque_nm
  air_flow: dilution.fresh_air_flow_kg_s
  fuel_flow: film.cylinder_fuel_flow_kg_s
  manifold_pressure: manifold.pressure_pa
  fuel_cut: ecu.fuel_cut_frac
inputs:                             # the names every preset gives the same user input
  pedal_angle_rad: idle.pedal_angle_rad
  load_torque_nm: crankshaft.load_torque_nm
  battery_voltage_v: injectors.battery_voltage_v
  coolant_temperature_k: ecu.coolant_temperature_k
  egr_command_frac: egr.command_frac
operating_point:
  idle.pedal_angle_rad: 15 deg
  crankshaft.load_torque_nm: 40.0
  injectors.battery_voltage_v: 14.0
  ecu.coolant_temperature_k: 363.0
  egr.command_frac: 0.3
parameters:
  ecu_egr:                          # the ECU's model of its EGR valve: illustrative, its area 7 % under the valve's
    max_area_m2: 1.4e-4
