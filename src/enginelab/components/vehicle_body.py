"""Longitudinal vehicle: mass, wheels, brakes and road load (:mod:`enginelab.physics.road_load`),
with wheels that roll or that slip (:mod:`enginelab.physics.tyre`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import road_load, tyre
from ..physics.interpolation import curve


class VehicleBodyParams(Params):
    mass_kg: float = param(1500.0, doc="test mass of the vehicle", gt=0.0)
    drag_coefficient_ratio: float = param(0.30, doc="aerodynamic drag coefficient C_D", ge=0.0)
    frontal_area_m2: float = param(2.2, doc="frontal area A_v", ge=0.0)
    rolling_resistance_ratio: float = param(0.009, doc="rolling resistance coefficient C_r", ge=0.0)
    air_density_kg_m3: float = param(1.2, doc="density of the air ρ_a", gt=0.0)
    wheel_radius_m: float = param(0.31, doc="rolling radius of the driven wheels", gt=0.0)
    wheel_inertia_kg_m2: float = param(3.2, doc="inertia of all wheels together", ge=0.0)
    max_brake_force_n: float = param(12000.0, doc="braking force with the brake pedal fully down", gt=0.0)
    stop_speed_m_s: float = param(0.05, doc="speed below which a braked vehicle comes to rest and is held", gt=0.0)
    regularisation_speed_m_s: float = param(0.1, doc="speed within which rolling resistance and brakes fade "
                                            "to nothing at rest", gt=0.0)
    initial_speed_m_s: float = param(0.0, doc="speed at t = 0", ge=0.0)
    grade_distance_m: tuple = param((0.0, 1.0), doc="distances along the route, increasing, where its grade "
                                    "profile is given (held beyond its ends)", ge=0.0)
    grade_profile_frac: tuple = param((0.0, 0.0), doc="the route's grade (rise over run) at those distances, "
                                      "added to the cycle's grade over time", ge=-0.5, le=0.5)


class VehicleBody(Component):
    """m_eff dv/dt = T_w/r - F_brake - F_road, with m_eff = m + (J_wheels + J_driveline)/r² and the
    road load of Arifin et al. eq. 93 (rolling, aerodynamic and grade resistance; the grade is the
    cycle's over time plus the route's over the distance driven): wheels that roll without slip. A
    braked vehicle that slows below ``stop_speed_m_s`` comes to rest and is held (an event), until
    the drive force overcomes the brakes and the grade (a second event). Its kinetic energy and the
    powers it loses to the road, the brakes and the tyres' slip are outputs, for the energy audit."""

    Params = VehicleBodyParams
    states = ("speed_m_s", "distance_m")
    discrete_states = ("held_frac",)
    inputs = ("wheel_torque_nm", "brake_frac", "reflected_inertia_kg_m2", "grade_frac")
    outputs = ("speed_m_s", "distance_m", "wheel_speed_rad_s", "road_load_force_n", "brake_force_n",
               "inertial_mass_kg", "wheel_radius_m", "max_brake_force_n", "held_frac", "kinetic_energy_j",
               "road_load_power_w", "brake_power_w", "tyre_slip_power_w")
    feedthrough = {"road_load_force_n": ("grade_frac",), "inertial_mass_kg": ("reflected_inertia_kg_m2",),
                   "brake_force_n": ("brake_frac",), "kinetic_energy_j": ("reflected_inertia_kg_m2",),
                   "road_load_power_w": ("grade_frac",), "brake_power_w": ("brake_frac",)}
    events = {"stop": "falling", "start": "falling"}
    input_bounds = {"grade_frac": {"ge": -0.5, "le": 0.5}}

    def initial_state(self, p):
        return {"speed_m_s": p.initial_speed_m_s, "distance_m": 0.0}

    def initial_discrete_state(self, p):
        return {"held_frac": jnp.where(p.initial_speed_m_s > 0.0, 0.0, 1.0)}

    @staticmethod
    def grade_frac(distance_m, grade_frac, p):
        """The grade: the cycle's at this time plus the route's at this distance."""
        return grade_frac + curve(distance_m, p.grade_distance_m, p.grade_profile_frac)

    @staticmethod
    def _road_load_n(x, u, p):
        speed, grade = x["speed_m_s"], VehicleBody.grade_frac(x["distance_m"], u["grade_frac"], p)
        rolling = road_load.rolling_resistance_n(p.mass_kg, p.rolling_resistance_ratio, grade)
        return (rolling * jnp.tanh(speed / p.regularisation_speed_m_s)
                + road_load.aerodynamic_drag_n(speed, p.drag_coefficient_ratio, p.frontal_area_m2,
                                               p.air_density_kg_m3) * jnp.sign(speed)
                + road_load.grade_resistance_n(p.mass_kg, grade))

    @staticmethod
    def _brake_force_n(rolling_speed_m_s, u, p):
        """The brakes' force at the wheels' rim, fading to nothing as the wheels stop turning."""
        return u["brake_frac"] * p.max_brake_force_n * jnp.tanh(rolling_speed_m_s / p.regularisation_speed_m_s)

    def _wheel_speed_rad_s(self, x, p):
        return x["speed_m_s"] / p.wheel_radius_m

    @staticmethod
    def _rotating_inertia_kg_m2(u, p):
        """The wheels' inertia and the driveline's reflected to them."""
        return p.wheel_inertia_kg_m2 + u["reflected_inertia_kg_m2"]

    def _inertial_mass_kg(self, u, p):
        return p.mass_kg + self._rotating_inertia_kg_m2(u, p) / p.wheel_radius_m ** 2

    def rhs(self, time_s, x, u, p):
        road, brake = self._road_load_n(x, u, p), self._brake_force_n(x["speed_m_s"], u, p)
        rate = (u["wheel_torque_nm"] / p.wheel_radius_m - brake - road) / self._inertial_mass_kg(u, p)
        held = x["held_frac"] > 0.5
        return {"speed_m_s": jnp.where(held, 0.0, rate), "distance_m": jnp.where(held, 0.0, x["speed_m_s"])}

    def _energies(self, x, u, p):
        """Kinetic energy and the powers lost to the road, the brakes and the tyres' slip."""
        speed = x["speed_m_s"]
        return {"kinetic_energy_j": 0.5 * self._inertial_mass_kg(u, p) * speed ** 2,
                "road_load_power_w": self._road_load_n(x, u, p) * speed,
                "brake_power_w": self._brake_force_n(speed, u, p) * speed, "tyre_slip_power_w": 0.0 * speed}

    def output(self, time_s, x, u, p):
        wheel_speed = self._wheel_speed_rad_s(x, p)
        return {"speed_m_s": x["speed_m_s"], "distance_m": x["distance_m"], "wheel_speed_rad_s": wheel_speed,
                "road_load_force_n": self._road_load_n(x, u, p),
                "brake_force_n": self._brake_force_n(wheel_speed * p.wheel_radius_m, u, p),
                "inertial_mass_kg": self._inertial_mass_kg(u, p),
                "wheel_radius_m": p.wheel_radius_m + 0.0 * x["speed_m_s"],
                "max_brake_force_n": p.max_brake_force_n + 0.0 * x["speed_m_s"], "held_frac": x["held_frac"],
                **self._energies(x, u, p)}

    def event_conditions(self, time_s, x, u, p):
        held = x["held_frac"] > 0.5
        braked = u["brake_frac"] > 0.0
        grade = self.grade_frac(x["distance_m"], u["grade_frac"], p)
        holding = (u["brake_frac"] * p.max_brake_force_n
                   + road_load.rolling_resistance_n(p.mass_kg, p.rolling_resistance_ratio, grade)
                   - jnp.abs(u["wheel_torque_nm"] / p.wheel_radius_m - road_load.grade_resistance_n(p.mass_kg, grade)))
        return {"stop": jnp.where(~held & braked, x["speed_m_s"] - p.stop_speed_m_s, 1.0),
                "start": jnp.where(held, holding, 1.0)}

    def on_event(self, name, time_s, x, d, u, p):
        if name == "stop":  # every speed state to rest
            return ({**x, **{k: jnp.zeros_like(x[k]) for k in self.states if k != "distance_m"}},
                    {"held_frac": jnp.ones_like(d["held_frac"])})
        return x, {"held_frac": jnp.zeros_like(d["held_frac"])}


class SlippingVehicleBodyParams(VehicleBodyParams):
    driven_load_frac: float = param(0.6, doc="share of the vehicle's weight on the driven wheels (static, no load "
                                    "transfer)", gt=0.0, le=1.0)
    stiffness_factor_ratio: float = param(10.0, doc="Magic Formula stiffness factor B (default: dry asphalt)", gt=0.0)
    shape_factor_ratio: float = param(1.9, doc="Magic Formula shape factor C (default: dry asphalt)", gt=0.0)
    peak_friction_ratio: float = param(1.0, doc="Magic Formula peak factor D, the road's friction coefficient μ "
                                       "(typical: dry 1.0, wet 0.82, snow 0.3, ice 0.1)", gt=0.0)
    curvature_factor_ratio: float = param(0.97, doc="Magic Formula curvature factor E (default: dry asphalt)", le=1.0)
    relaxation_length_m: float = param(0.5, doc="relaxation length σ of the longitudinal slip", gt=0.0)


class SlippingVehicleBody(VehicleBody):
    """:class:`VehicleBody` whose driven wheels slip: they turn at their own speed ω,
    J dω/dt = T_w - F_x r - T_brake (J the wheels' and the driveline's inertia), and push the
    vehicle with the tyres' force F_x of the Magic Formula on the relaxed slip κ
    (:mod:`enginelab.physics.tyre`), m dv/dt = F_x - F_road, so that the traction is limited to
    about μ N: on ice the wheels spin. The normal force N is the driven wheels' static share of
    the weight. The slip's work F_x (ω r - v) is lost in the tyres."""

    Params = SlippingVehicleBodyParams
    states = ("speed_m_s", "distance_m", "wheel_speed_rad_s", "slip_ratio")
    outputs = (*VehicleBody.outputs, "slip_ratio", "tyre_force_n")
    feedthrough = {**VehicleBody.feedthrough, "tyre_slip_power_w": ("grade_frac",), "tyre_force_n": ("grade_frac",)}

    def initial_state(self, p):
        return {**super().initial_state(p), "wheel_speed_rad_s": p.initial_speed_m_s / p.wheel_radius_m,
                "slip_ratio": 0.0}

    def _wheel_speed_rad_s(self, x, p):
        return x["wheel_speed_rad_s"]

    def _tyre_force_n(self, x, u, p):
        grade = self.grade_frac(x["distance_m"], u["grade_frac"], p)
        normal = p.driven_load_frac * road_load.rolling_resistance_n(p.mass_kg, 1.0, grade)
        return tyre.magic_formula_force_n(x["slip_ratio"], normal, p.stiffness_factor_ratio, p.shape_factor_ratio,
                                          p.peak_friction_ratio, p.curvature_factor_ratio)

    def rhs(self, time_s, x, u, p):
        held = x["held_frac"] > 0.5
        wheel_speed, radius = x["wheel_speed_rad_s"], p.wheel_radius_m
        force = self._tyre_force_n(x, u, p)
        brake = self._brake_force_n(wheel_speed * radius, u, p)
        rotating = self._rotating_inertia_kg_m2(u, p)
        rates = {"speed_m_s": (force - self._road_load_n(x, u, p)) / p.mass_kg, "distance_m": x["speed_m_s"],
                 "wheel_speed_rad_s": (u["wheel_torque_nm"] - (force + brake) * radius) / rotating,
                 "slip_ratio": tyre.slip_rate_per_s(wheel_speed, radius, x["speed_m_s"], x["slip_ratio"],
                                                    p.relaxation_length_m)}
        return {k: jnp.where(held, 0.0, v) for k, v in rates.items()}

    def _energies(self, x, u, p):
        speed, wheel_speed = x["speed_m_s"], x["wheel_speed_rad_s"]
        rotating = self._rotating_inertia_kg_m2(u, p)
        rim_speed = wheel_speed * p.wheel_radius_m
        return {"kinetic_energy_j": 0.5 * p.mass_kg * speed ** 2 + 0.5 * rotating * wheel_speed ** 2,
                "road_load_power_w": self._road_load_n(x, u, p) * speed,
                "brake_power_w": self._brake_force_n(rim_speed, u, p) * rim_speed,
                "tyre_slip_power_w": self._tyre_force_n(x, u, p) * (rim_speed - speed)}

    def output(self, time_s, x, u, p):
        return {**super().output(time_s, x, u, p), "slip_ratio": x["slip_ratio"],
                "tyre_force_n": self._tyre_force_n(x, u, p)}
