"""Gearbox with its final drive (Luo et al. eq. 5-6, :mod:`enginelab.physics.driveline`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import Params, param
from ..physics import driveline
from .base import Component


class GearboxParams(Params):
    gear_ratio: tuple = param((4.15, 2.37, 1.56, 1.16, 0.86, 0.69),
                              doc="ratio of each gear, first to last (illustrative six-speed automatic)", gt=0.0)
    final_drive_ratio: float = param(3.5, doc="ratio of the final drive", gt=0.0)
    efficiency_frac: float = param(0.93, doc="efficiency of gearbox and final drive together", gt=0.0, le=1.0)
    input_inertia_kg_m2: float = param(0.06, doc="inertia on the input shaft (turbine and gear set)", ge=0.0)


class Gearbox(Component):
    """The gear (an input, from the transmission's controller) sets the ratio i = i_g i_fd. The
    input turns at N_i = i N_o (eq. 6); the output carries i (T_i - J dN_i/dt) with the efficiency
    on the power's direction (eq. 5), the input inertia's share J i² being handed to the vehicle
    as ``reflected_inertia_kg_m2`` at the wheels."""

    Params = GearboxParams
    inputs = ("gear_count", "output_speed_rad_s", "input_torque_nm")
    outputs = ("input_speed_rad_s", "output_torque_nm", "overall_ratio", "reflected_inertia_kg_m2")
    feedthrough = {"input_speed_rad_s": ("gear_count", "output_speed_rad_s"),
                   "output_torque_nm": ("gear_count", "input_torque_nm"),
                   "overall_ratio": ("gear_count",), "reflected_inertia_kg_m2": ("gear_count",)}

    @staticmethod
    def overall_ratio(gear_count, p):
        """i = i_g i_fd of the engaged gear (1 … n, held in that range)."""
        ratio = p.gear_ratio[0]
        for gear, value in enumerate(p.gear_ratio[1:], start=2):
            ratio = jnp.where(gear_count >= gear, value, ratio)
        return ratio * p.final_drive_ratio

    def output(self, time_s, x, u, p):
        ratio = self.overall_ratio(u["gear_count"], p)
        return {"input_speed_rad_s": driveline.gearbox_input_speed_rad_s(u["output_speed_rad_s"], ratio),
                "output_torque_nm": driveline.gearbox_output_torque_nm(u["input_torque_nm"], 0.0, ratio,
                                                                       p.efficiency_frac, 0.0),
                "overall_ratio": ratio, "reflected_inertia_kg_m2": p.input_inertia_kg_m2 * ratio ** 2}
