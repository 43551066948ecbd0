"""Engine-management functions (Kiencke & Nielsen section 3.2.2) as components."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import Params, param
from ..physics import fuel_film, injection
from .base import Component
from .fuel import InjectorsParams


class FuelControlParams(Params):
    target_lambda_ratio: float = param(1.0, doc="λ the controller aims for", gt=0.3, lt=3.0)
    stoichiometric_afr_ratio: float = param(14.66, doc="L_st of the fuel (Kiencke eq. 3.16)", gt=0.0)
    injector: InjectorsParams = InjectorsParams()  # what the ECU believes about its injectors
    film_deposit_frac: float = param(0.3, doc="the ECU's estimate X̂ of the wall-film fraction", ge=0.0, lt=1.0)
    film_evaporation_time_s: float = param(0.25, doc="the ECU's estimate τ̂ of the film time constant", gt=0.0)
    film_compensation_frac: float = param(1.0, doc="share of the transient film compensation used (0: off)",
                                          ge=0.0, le=1.0)
    proportional_gain_ratio: float = param(0.3, doc="closed-loop λ: fuel correction per unit λ error (0: open "
                                           "loop)", ge=0.0)
    integral_time_s: float = param(0.3, doc="closed-loop λ: integral time T_i of the PI correction", gt=0.0)
    correction_limit_frac: float = param(0.25, doc="largest fuel correction either way", gt=0.0, lt=1.0)
    initial_film_estimate_kg: float = param(0.0, doc="the ECU's film estimate at t = 0", ge=0.0)


class FuelControl(Component):
    """Injection time from the air flow and the desired λ (eq. 3.31-3.36) with a PI λ correction
    and x–τ transient fuel compensation:

        ṁ_f,desired = ṁ_a/(L_st λ_target) · (1 + k_p (e + ∫e dt/T_i)),  e = λ_measured - λ_target
        ṁ_inj = (ṁ_f,desired - m̂_film/τ̂)/(1 - X̂)  (compensation on), t_inj = m_f/ṁ_open + Δt(U_B)

    The film estimate m̂_film is the ECU's own copy of the x–τ model, driven by its commands.
    """

    Params = FuelControlParams
    states = ("film_estimate_kg", "lambda_error_integral_s")
    inputs = ("air_flow_kg_s", "speed_rad_s", "battery_voltage_v", "measured_lambda_ratio")
    outputs = ("injection_time_s", "commanded_flow_kg_s", "correction_ratio")

    def initial_state(self, p):
        return {"film_estimate_kg": p.initial_film_estimate_kg, "lambda_error_integral_s": 0.0}

    def _command(self, x, u, p):
        error = u["measured_lambda_ratio"] - p.target_lambda_ratio
        pi = p.proportional_gain_ratio * (error + x["lambda_error_integral_s"] / p.integral_time_s)
        correction = jnp.clip(1.0 + pi, 1.0 - p.correction_limit_frac, 1.0 + p.correction_limit_frac)
        desired = u["air_flow_kg_s"] / (p.stoichiometric_afr_ratio * p.target_lambda_ratio) * correction
        compensated = fuel_film.compensated_injection_kg_s(desired, x["film_estimate_kg"], p.film_deposit_frac,
                                                           p.film_evaporation_time_s)
        command = jnp.maximum(p.film_compensation_frac * compensated + (1.0 - p.film_compensation_frac) * desired,
                              0.0)
        return error, correction, command

    def rhs(self, time_s, x, u, p):
        error, _, command = self._command(x, u, p)
        return {"film_estimate_kg": fuel_film.film_mass_rate_kg_s(command, x["film_estimate_kg"], p.film_deposit_frac,
                                                                  p.film_evaporation_time_s),
                "lambda_error_integral_s": error}

    def output(self, time_s, x, u, p):
        _, correction, command = self._command(x, u, p)
        inj = p.injector
        open_flow = injection.injector_flow_kg_s(inj.effective_area_m2, inj.fuel_density_kg_m3,
                                                 inj.pressure_difference_pa)
        dead = injection.dead_time_s(u["battery_voltage_v"], inj.nominal_dead_time_s, inj.nominal_voltage_v)
        per_injection = command / injection.injections_per_s(u["speed_rad_s"], inj.cylinder_count)
        return {"injection_time_s": injection.injection_time_s(per_injection, open_flow, dead),
                "commanded_flow_kg_s": command, "correction_ratio": correction}
