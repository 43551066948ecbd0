"""Dynamometer: holds the engine at a prescribed speed (a test-bench boundary condition)."""

from __future__ import annotations

from ..core.component import Component
from ..params import Params


class DynamometerParams(Params):
    pass


class Dynamometer(Component):
    """The engine speed follows the external set speed exactly (the engine torque is whatever the
    engine makes; read it from the engine's own output)."""

    Params = DynamometerParams
    inputs = ("set_speed_rad_s",)
    outputs = ("speed_rad_s",)
    input_bounds = {"set_speed_rad_s": {"gt": 0.0}}

    def output(self, time_s, x, u, p):
        return {"speed_rad_s": u["set_speed_rad_s"]}
