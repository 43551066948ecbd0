"""Intake manifold: a lumped volume filled by the throttle and emptied by the cylinders."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import manifold


class ManifoldParams(Params):
    volume_m3: float = param(2.0e-3, doc="plenum and runner volume V_m", gt=0.0)
    gas_constant_j_kgk: float = param(287.05, doc="gas constant R", gt=0.0)
    heat_capacity_ratio: float = param(1.4, doc="κ (adiabatic manifold)", gt=1.0)
    initial_pressure_pa: float = param(0.5e5, doc="manifold pressure at t = 0", gt=0.0)
    initial_temperature_k: float = param(298.0, doc="manifold temperature at t = 0 (the fixed temperature of "
                                         "the isothermal manifold)", gt=0.0)


class IsothermalManifold(Component):
    """dp_m/dt = R ϑ_m / V_m (ṁ_in - ṁ_out) at fixed ϑ_m (Arifin eq. 13)."""

    Params = ManifoldParams
    states = ("pressure_pa",)
    inputs = ("inflow_kg_s", "outflow_kg_s")
    outputs = ("pressure_pa", "temperature_k", "mass_kg")
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa}

    def rhs(self, time_s, x, u, p):
        return {"pressure_pa": manifold.isothermal_pressure_rate_pa_s(u["inflow_kg_s"], u["outflow_kg_s"],
                                                                      p.initial_temperature_k, p.volume_m3,
                                                                      p.gas_constant_j_kgk)}

    def output(self, time_s, x, u, p):
        return {"pressure_pa": x["pressure_pa"],
                "temperature_k": jnp.zeros_like(x["pressure_pa"]) + p.initial_temperature_k,
                "mass_kg": x["pressure_pa"] * p.volume_m3 / (p.gas_constant_j_kgk * p.initial_temperature_k)}


class AdiabaticManifoldParams(ManifoldParams):
    inflow_temperature_k: float = param(298.0, doc="temperature of the incoming air", gt=0.0)


class AdiabaticManifold(Component):
    """Pressure and temperature states from the energy balance (Kiencke & Nielsen eq. 3.42-3.46)."""

    Params = AdiabaticManifoldParams
    states = ("pressure_pa", "temperature_k")
    inputs = ("inflow_kg_s", "outflow_kg_s")
    outputs = ("pressure_pa", "temperature_k", "mass_kg")
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa, "temperature_k": p.initial_temperature_k}

    def _inflow_temperature_k(self, u, p):
        return p.inflow_temperature_k

    def rhs(self, time_s, x, u, p):
        # back flow through the throttle leaves at the manifold temperature
        inflow_temperature_k = jnp.where(u["inflow_kg_s"] >= 0.0, self._inflow_temperature_k(u, p), x["temperature_k"])
        dp, dt = manifold.adiabatic_rates(u["inflow_kg_s"], inflow_temperature_k, u["outflow_kg_s"],
                                          x["pressure_pa"], x["temperature_k"], p.volume_m3, p.gas_constant_j_kgk,
                                          p.heat_capacity_ratio)
        return {"pressure_pa": dp, "temperature_k": dt}

    def output(self, time_s, x, u, p):
        return {"pressure_pa": x["pressure_pa"], "temperature_k": x["temperature_k"],
                "mass_kg": x["pressure_pa"] * p.volume_m3 / (p.gas_constant_j_kgk * x["temperature_k"])}


class ChargeAirManifold(AdiabaticManifold):
    """:class:`AdiabaticManifold` fed with gas of a varying temperature (an input): the intake of a
    turbocharged engine behind its charge-air cooler."""

    Params = ManifoldParams
    inputs = (*AdiabaticManifold.inputs, "inflow_temperature_k")

    def _inflow_temperature_k(self, u, p):
        return u["inflow_temperature_k"]


class EgrManifoldParams(AdiabaticManifoldParams):
    initial_egr_frac: float = param(0.0, doc="mass fraction of recirculated exhaust at t = 0", ge=0.0, lt=1.0)


class EgrManifold(Component):
    """The adiabatic manifold (Kiencke & Nielsen eq. 3.42-3.46) fed by the throttle and an EGR
    valve, with the EGR mass fraction as a third state (:func:`manifold.egr_fraction_rate`). The
    burned gas is treated with the air's R and κ."""

    Params = EgrManifoldParams
    states = ("pressure_pa", "temperature_k", "egr_frac")
    inputs = ("air_inflow_kg_s", "egr_inflow_kg_s", "egr_temperature_k", "outflow_kg_s")
    outputs = ("pressure_pa", "temperature_k", "mass_kg", "egr_frac")
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa, "temperature_k": p.initial_temperature_k,
                "egr_frac": p.initial_egr_frac}

    def _mass_kg(self, x, p):
        return x["pressure_pa"] * p.volume_m3 / (p.gas_constant_j_kgk * x["temperature_k"])

    def rhs(self, time_s, x, u, p):
        air, egr = u["air_inflow_kg_s"], u["egr_inflow_kg_s"]
        air_temperature_k = jnp.where(air >= 0.0, p.inflow_temperature_k, x["temperature_k"])
        dp, dt = manifold.adiabatic_rates((air, egr), (air_temperature_k, u["egr_temperature_k"]),
                                          u["outflow_kg_s"], x["pressure_pa"], x["temperature_k"], p.volume_m3,
                                          p.gas_constant_j_kgk, p.heat_capacity_ratio)
        return {"pressure_pa": dp, "temperature_k": dt,
                "egr_frac": manifold.egr_fraction_rate(air, egr, x["egr_frac"], self._mass_kg(x, p))}

    def output(self, time_s, x, u, p):
        return {"pressure_pa": x["pressure_pa"], "temperature_k": x["temperature_k"], "mass_kg": self._mass_kg(x, p),
                "egr_frac": x["egr_frac"]}
