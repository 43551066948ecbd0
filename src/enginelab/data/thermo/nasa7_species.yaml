# NASA 7-coefficient polynomials for the species of air and of burned gas.
# cp/R = a1 + a2 T + a3 T^2 + a4 T^3 + a5 T^4
# h/(R T) = a1 + a2 T/2 + a3 T^2/3 + a4 T^3/4 + a5 T^4/5 + a6/T
# s0/R = a1 ln T + a2 T + a3 T^2/2 + a4 T^3/3 + a5 T^4/4 + a7      (at 1 bar)
# Ranges: 'low' for 200-1000 K, 'high' for 1000-6000 K; enginelab uses them over 200-3500 K.
source: >-
  B. J. McBride, S. Gordon and M. A. Reno, "Coefficients for Calculating Thermodynamic and
  Transport Properties of Individual Species", NASA Technical Memorandum 4513, October 1993
  (NTRS 19940013151), in the 7-coefficient form distributed by the Shepherd group, Caltech.
licence: Work of the United States Government (NASA); public domain.
molar_mass_source: IUPAC standard atomic weights (abridged) C 12.011, H 1.008, N 14.007, O 15.999, Ar 39.948.
t_min_k: 200.0
t_mid_k: 1000.0
t_max_k: 3500.0
species:
  Ar:
    composition: {Ar: 1}
    note: 'L 6/88'
    low: [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.37967491]
    high: [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.37967491]
  CO2:
    composition: {C: 1, O: 2}
    note: 'L 7/88'
    low: [2.35677352, 0.00898459677, -7.12356269e-06, 2.45919022e-09, -1.43699548e-13, -48371.9697, 9.90105222]
    high: [4.63659493, 0.00274131991, -9.95828531e-07, 1.60373011e-10, -9.16103468e-15, -49024.9341, -1.93534855]
  H2O:
    composition: {H: 2, O: 1}
    note: 'L 8/89'
    low: [4.19864056, -0.0020364341, 6.52040211e-06, -5.48797062e-09, 1.77197817e-12, -30293.7267, -0.849032208]
    high: [2.67703787, 0.00297318329, -7.7376969e-07, 9.44336689e-11, -4.26900959e-15, -29885.8938, 6.88255571]
  N2:
    composition: {N: 2}
    note: 'TPIS78'
    low: [3.53100528, -0.000123660987, -5.02999437e-07, 2.43530612e-09, -1.40881235e-12, -1046.97628, 2.96747468]
    high: [2.95257626, 0.00139690057, -4.92631691e-07, 7.86010367e-11, -4.60755321e-15, -923.948645, 5.87189252]
  O2:
    composition: {O: 2}
    note: 'TPIS89'
    low: [3.78245636, -0.00299673415, 9.847302e-06, -9.68129508e-09, 3.24372836e-12, -1063.94356, 3.65767573]
    high: [3.66096083, 0.000656365523, -1.41149485e-07, 2.05797658e-11, -1.29913248e-15, -1215.97725, 3.41536184]
