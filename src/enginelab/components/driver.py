"""Driver: forward-facing tracking of a speed trace."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param


class DriverParams(Params):
    response_time_s: float = param(0.5, doc="time in which the driver means to take out a speed error", gt=0.0)
    integral_time_s: float = param(4.0, doc="integral time of the speed error's correction", gt=0.0)
    integral_limit_m: float = param(2.0, doc="largest distance error the integral action keeps", gt=0.0)


class Driver(Component):
    """Feed-forward from the trace plus PI on the speed error (Simulink Powertrain Blockset's
    longitudinal driver has the same form): the wheel force demand is
    F = F_road + m_eff (a_trace + (e + ∫e dt / T_i) / τ), e = v_trace - v. The integral holds while
    the powertrain cannot give more (``saturated_frac``), and is bounded (anti-windup)."""

    Params = DriverParams
    states = ("error_integral_m",)
    inputs = ("target_speed_m_s", "target_acceleration_m_s2", "speed_m_s", "road_load_force_n",
              "inertial_mass_kg", "saturated_frac")
    outputs = ("wheel_force_demand_n",)
    feedthrough = {"wheel_force_demand_n": ("target_speed_m_s", "target_acceleration_m_s2", "speed_m_s",
                                            "road_load_force_n", "inertial_mass_kg")}

    def initial_state(self, p):
        return {"error_integral_m": 0.0}

    def rhs(self, time_s, x, u, p):
        error = u["target_speed_m_s"] - u["speed_m_s"]
        integral = x["error_integral_m"]
        winding = (u["saturated_frac"] > 0.5) & (error > 0.0) | (jnp.abs(integral) >= p.integral_limit_m) & (
            error * integral > 0.0)
        return {"error_integral_m": jnp.where(winding, 0.0, error)}

    def output(self, time_s, x, u, p):
        error = u["target_speed_m_s"] - u["speed_m_s"]
        correction = (error + x["error_integral_m"] / p.integral_time_s) / p.response_time_s
        return {"wheel_force_demand_n": u["road_load_force_n"]
                + u["inertial_mass_kg"] * (u["target_acceleration_m_s2"] + correction)}
