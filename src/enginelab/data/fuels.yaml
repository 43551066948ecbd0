# Fuel properties used by enginelab.physics.fuels.
# Formulas are per carbon atom (or per molecule for pure compounds); lower heating values
# are for liquid fuel (gaseous for natural gas, LPG vapour and hydrogen) to water vapour.
# LHV and density: U.S. DOE Alternative Fuels Data Center, "Properties of Fuels" table
# (values in Btu/lb converted with 1 Btu/lb = 2326 J/kg); carbon mass fractions from the same
# table where it gives them, otherwise from the formula. Stoichiometric air-fuel ratios
# are computed from the formula with dry air (23.14 % O2 by mass) except for gasoline, which
# uses Kiencke & Nielsen's L_st = 14.66 (eq. 3.16).
source: U.S. DOE Alternative Fuels Data Center, Properties of Fuels; Kiencke & Nielsen (2005) eq. 3.16; Heywood (1988) Appendix D (surrogate formulas CH1.87, CH1.8)
licence: Works of the United States Government (public domain); formulas and figures cited as facts.
fuels:
  gasoline:
    formula: {C: 1, H: 1.87, O: 0}
    formula_source: Heywood (1988), Internal Combustion Engine Fundamentals, Table D.4 (CnH1.87n)
    lower_heating_value_j_kg: 43.44e+6   # AFDC 18,676 Btu/lb
    stoichiometric_afr_ratio: 14.66     # Kiencke & Nielsen eq. 3.16
    carbon_mass_frac: 0.865             # AFDC 85-88 % (mid-range)
    density_kg_m3: 750.0                # AFDC specific gravity 0.72-0.78 (mid-range), liquid at 15.6 C
  diesel:
    formula: {C: 1, H: 1.8, O: 0}
    formula_source: Heywood (1988), Table D.4 (light diesel, CnH1.8n)
    lower_heating_value_j_kg: 42.78e+6   # AFDC No. 2 diesel 18,394 Btu/lb
    stoichiometric_afr_ratio: 14.50     # from the formula
    carbon_mass_frac: 0.87              # AFDC
    density_kg_m3: 850.0                # AFDC specific gravity 0.85
  natural_gas:
    formula: {C: 1, H: 4, O: 0}
    formula_source: methane, the main constituent of CNG (AFDC 83-99 % CH4)
    lower_heating_value_j_kg: 47.13e+6   # AFDC CNG 20,263 Btu/lb (pipeline gas with heavier HC and inerts)
    stoichiometric_afr_ratio: 17.24     # from the formula (CH4)
    carbon_mass_frac: 0.75              # AFDC
    density_kg_m3: 0.716                # ideal gas CH4 at 0 C, 1.01325 bar
  methanol:
    formula: {C: 1, H: 4, O: 1}
    formula_source: CH3OH
    lower_heating_value_j_kg: 20.09e+6   # AFDC 8,637 Btu/lb
    stoichiometric_afr_ratio: 6.47      # from the formula
    carbon_mass_frac: 0.375             # AFDC
    density_kg_m3: 796.0                # AFDC specific gravity 0.796
  ethanol:
    formula: {C: 2, H: 6, O: 1}
    formula_source: C2H5OH
    lower_heating_value_j_kg: 26.95e+6   # AFDC 11,585 Btu/lb
    stoichiometric_afr_ratio: 9.00      # from the formula
    carbon_mass_frac: 0.522             # AFDC
    density_kg_m3: 794.0                # AFDC specific gravity 0.794
  lpg:
    formula: {C: 3, H: 8, O: 0}
    formula_source: propane, C3H8 (AFDC lists LPG as propane)
    lower_heating_value_j_kg: 46.29e+6   # AFDC propane 19,900 Btu/lb
    stoichiometric_afr_ratio: 15.68     # from the formula
    carbon_mass_frac: 0.82              # AFDC
    density_kg_m3: 508.0                # AFDC specific gravity 0.508 (liquid)
  hydrogen:
    formula: {C: 0, H: 2, O: 0}
    formula_source: H2
    lower_heating_value_j_kg: 119.99e+6  # AFDC 51,585 Btu/lb
    stoichiometric_afr_ratio: 34.29     # from the formula
    carbon_mass_frac: 0.0
    density_kg_m3: 0.0899               # ideal gas H2 at 0 C, 1.01325 bar
