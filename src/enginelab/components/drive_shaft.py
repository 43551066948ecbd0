"""An elastic drive shaft between the gearbox and the driven wheels: the driveline's shuffle mode."""

from __future__ import annotations

from ..core.component import Component
from ..params import Params, param


class DriveShaftParams(Params):
    stiffness_nm_rad: float = param(12000.0, doc="torsional stiffness k of the drive shafts together, at the wheels "
                                    "(illustrative: a car's two half-shafts)", gt=0.0)
    damping_nm_s: float = param(40.0, doc="their torsional damping c (illustrative)", ge=0.0)
    inertia_kg_m2: float = param(0.05, doc="inertia of the final drive and differential, at the wheels' speed", gt=0.0)
    initial_speed_rad_s: float = param(0.0, doc="speed of the gearbox's output at t = 0", ge=0.0)


class DriveShaft(Component):
    """The gearbox's output turns at its own speed ω_g, J dω_g/dt = T_gearbox - T_s, with J the
    final drive's inertia plus the gearbox input's reflected (J_in i², an input), and drives the
    wheels through the shafts' twist θ: T_s = k θ + c (ω_g - ω_w), dθ/dt = ω_g - ω_w. Against the
    vehicle's inertia at the wheels this is the two-mass oscillator of driveline shuffle (the
    drive-shaft flexibility of Kiencke & Nielsen 2005, ch. 8). The wheels get no inertia from
    it (``reflected_inertia_kg_m2`` = 0); ``energy_j`` is its kinetic and elastic energy."""

    Params = DriveShaftParams
    states = ("twist_rad", "speed_rad_s")
    inputs = ("input_torque_nm", "input_inertia_kg_m2", "wheel_speed_rad_s")
    outputs = ("speed_rad_s", "torque_nm", "reflected_inertia_kg_m2", "energy_j")
    feedthrough = {"torque_nm": ("wheel_speed_rad_s",), "energy_j": ("input_inertia_kg_m2",)}

    def initial_state(self, p):
        return {"twist_rad": 0.0, "speed_rad_s": p.initial_speed_rad_s}

    @staticmethod
    def _inertia_kg_m2(u, p):
        """The final drive's inertia and the gearbox input's reflected to it."""
        return p.inertia_kg_m2 + u["input_inertia_kg_m2"]

    @staticmethod
    def _shaft_torque_nm(x, u, p):
        return p.stiffness_nm_rad * x["twist_rad"] + p.damping_nm_s * (x["speed_rad_s"] - u["wheel_speed_rad_s"])

    def rhs(self, time_s, x, u, p):
        return {"twist_rad": x["speed_rad_s"] - u["wheel_speed_rad_s"],
                "speed_rad_s": (u["input_torque_nm"] - self._shaft_torque_nm(x, u, p)) / self._inertia_kg_m2(u, p)}

    def output(self, time_s, x, u, p):
        inertia = self._inertia_kg_m2(u, p)
        return {"speed_rad_s": x["speed_rad_s"], "torque_nm": self._shaft_torque_nm(x, u, p),
                "reflected_inertia_kg_m2": 0.0 * x["speed_rad_s"],
                "energy_j": 0.5 * inertia * x["speed_rad_s"] ** 2 + 0.5 * p.stiffness_nm_rad * x["twist_rad"] ** 2}
