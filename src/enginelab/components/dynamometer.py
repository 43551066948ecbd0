"""Dynamometer: holds the engine at a prescribed speed (a test-bench boundary condition)."""

from __future__ import annotations

from ..core.component import Component
from ..params import Params


class DynamometerParams(Params):
    pass


class Dynamometer(Component):
    """The engine speed follows the external set speed exactly (the engine torque is whatever the
    engine makes; read it from the engine's own output). Built with ``angle=True`` it also turns
    the crank angle α, dα/dt = ω, for models resolved in crank angle (its start is the run's
    initial state ``crank_angle_rad``)."""

    Params = DynamometerParams
    inputs = ("set_speed_rad_s",)
    outputs = ("speed_rad_s",)
    input_bounds = {"set_speed_rad_s": {"gt": 0.0}}

    def __init__(self, name: str, angle: bool = False):
        super().__init__(name)
        if angle:
            self.states, self.outputs = ("crank_angle_rad",), ("speed_rad_s", "crank_angle_rad")
            self.feedthrough = {"speed_rad_s": ("set_speed_rad_s",)}

    def initial_state(self, p):
        return {"crank_angle_rad": 0.0} if self.states else {}

    def rhs(self, time_s, x, u, p):
        return {"crank_angle_rad": u["set_speed_rad_s"]} if self.states else {}

    def output(self, time_s, x, u, p):
        angle = {"crank_angle_rad": x["crank_angle_rad"]} if self.states else {}
        return {"speed_rad_s": u["set_speed_rad_s"], **angle}
