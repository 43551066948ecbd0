"""Otto-cycle efficiency over compression ratio: the air standard (κ = 1.4, Kiencke & Nielsen
eq. 2.71) against air with cp(T) from NASA polynomials, for three heat inputs (χ = p3/p2).

Run:  python examples/otto_air_standard_vs_real_air.py [OUT_DIR]
"""

import sys
from pathlib import Path

import jax
import numpy as np

import enginelab as el

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
eps = np.linspace(4.0, 16.0, 13)
real_gas = jax.vmap(el.cycles.cycle_function("otto", "temperature-dependent"))

curves = {}
for chi in (2.0, 3.0, 4.0):
    batch = el.cycles.OttoParams(*(np.full(eps.size, v) for v in (1e5, 300.0, 5e-4, 1.4, 287.05)), eps,
                              np.full(eps.size, chi))
    cycle, closed_form = real_gas(batch)
    curves["air standard (eq. 2.71)"] = np.asarray(closed_form)
    curves[f"air with cp(T), χ = {chi:g}"] = np.asarray(cycle.thermal_eff)
print("    ε  " + "  ".join(f"{label:>24}" for label in curves))
for i, e in enumerate(eps):
    print(f"{e:5.1f}  " + "  ".join(f"{curve[i]:24.3f}" for curve in curves.values()))

from enginelab.plotting import efficiency_vs_compression  # noqa: E402

path = efficiency_vs_compression(curves, eps, out_dir / "otto-real-air.png",
                                 title="Otto cycle: air standard vs air with cp(T)")
print("wrote", path)
