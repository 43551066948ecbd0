# NRC ME-240's free-piston gasifier at the report's standard values. Its figures are the defaults of
# enginelab.components.free_piston.FreePistonParams (Table 1's engine data and Table 2's standard
# values, converted from the report's inches, pounds and psi), which are their one source: this file
# sets none of them. A file of this form may set any field under `parameters`, with units.
name: me-240-gasifier
description: The outward-compressing free-piston gasifier of NRC ME-240 - two opposed piston assemblies as one mass, a diesel cylinder (combustion model I or II), compressor, bounce and negative bounce cylinders, a gas receiver and a turbine nozzle - at the report's standard values.
illustrative: true
source: "Engine data (Table 1) and standard values (Table 2) from Swiderski, Rueter & Gagné, NRC Mechanical Engineering Report ME-240 (1973). The inputs the report leaves to its predecessor ME-230, marked [assumed] in FreePistonParams and docs/models/free-piston.md (fuel per cycle, the turbine nozzle's area, the exhaust ports' position, model I's peak pressure, the working gas, the gas springs' exponent and charge, the bounce pressure's reference position and the reading of the leakage factor), are chosen by the enginelab developers; not measured data."
citation: Swiderski, Rueter & Gagné, Free piston gasifier studies - further development and use of the hybrid simulation, NRC Mechanical Engineering Report ME-240 (1973), doi:10.4224/40003744; eq. 1-9, Tables 1-2.
licence: MIT (part of enginelab); the cited figures are facts from the report.
parameters: {}
