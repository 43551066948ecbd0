"""Torque converters with a lock-up clutch: steady characteristics (Eriksson & Nielsen 2014 section 14.8),
and with the circulation flow's dynamics of Luo et al. eq. 3-4 (:mod:`enginelab.physics.driveline`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import param
from ..physics import driveline
from .clutch import FrictionClutch, FrictionClutchParams


class TorqueConverterParams(FrictionClutchParams):
    # illustrative curves of the shape of Eriksson & Nielsen (2014) Fig. 14.9: stall torque ratio 2.0
    # falling to 1 at the coupling point ν = 0.85; capacity falling to nothing at ν = 1
    ratio_nodes_ratio: tuple = param((0.0, 0.2, 0.4, 0.6, 0.8, 0.85, 0.9, 0.95, 1.0),
                                     doc="speed ratios ν = ω_T/ω_P of the curves", ge=0.0, le=1.0)
    capacity_nm_s2: tuple = param((4.2e-3, 4.2e-3, 4.1e-3, 3.9e-3, 3.3e-3, 3.0e-3, 2.5e-3, 1.5e-3, 0.0),
                                  doc="capacity factor C(ν), T_P = C ω_P² (illustrative)", ge=0.0)
    torque_ratio: tuple = param((2.0, 1.8, 1.6, 1.4, 1.1, 1.0, 1.0, 1.0, 1.0),
                                doc="torque ratio μ(ν) = T_T/T_P (illustrative)", gt=0.0)


class TorqueConverter(FrictionClutch):
    """Pump on the engine, turbine on the gearbox input, and a lock-up clutch between them (a
    :class:`~enginelab.components.clutch.FrictionClutch`, applied by ``lockup_command_frac``).
    ``pump_torque_nm`` loads the engine and ``turbine_torque_nm`` drives the gearbox: fluid and
    clutch torque together."""

    Params = TorqueConverterParams
    inputs = ("pump_speed_rad_s", "turbine_speed_rad_s", "lockup_command_frac")
    outputs = ("pump_torque_nm", "turbine_torque_nm", "clutch_torque_nm", "torque_ratio", "speed_ratio",
               "slip_speed_rad_s", "locked_frac")
    feedthrough = {name: ("pump_speed_rad_s", "turbine_speed_rad_s", "lockup_command_frac")
                   for name in ("pump_torque_nm", "turbine_torque_nm", "clutch_torque_nm", "torque_ratio",
                                "speed_ratio", "slip_speed_rad_s")}
    _driving, _driven, _command = "pump_speed_rad_s", "turbine_speed_rad_s", "lockup_command_frac"

    def _fluid_torques_nm(self, x, u, p):
        """(pump, turbine) torques of the fluid: the steady characteristics."""
        return driveline.converter_torques_nm(u["pump_speed_rad_s"], u["turbine_speed_rad_s"], p.ratio_nodes_ratio,
                                              p.capacity_nm_s2, p.torque_ratio)

    def output(self, time_s, x, u, p):
        pump, turbine = u["pump_speed_rad_s"], u["turbine_speed_rad_s"]
        fluid_pump, fluid_turbine = self._fluid_torques_nm(x, u, p)
        clutch = self._clutch_torque_nm(x, u, p)
        return {"pump_torque_nm": fluid_pump + clutch, "turbine_torque_nm": fluid_turbine + clutch,
                "clutch_torque_nm": clutch,
                "torque_ratio": jnp.where(x["locked_frac"] > 0.5, 1.0, driveline.converter_torque_ratio(
                    pump, turbine, p.ratio_nodes_ratio, p.torque_ratio)),
                "speed_ratio": driveline.converter_speed_ratio(pump, turbine), "slip_speed_rad_s": pump - turbine,
                "locked_frac": x["locked_frac"]}


class FluidTorqueConverterParams(TorqueConverterParams):
    # of the order of an automatic transmission fluid and a passenger car's converter (illustrative)
    fluid_density_kg_m3: float = param(860.0, doc="density of the working fluid ρ", gt=0.0)
    pump_radius_m: float = param(0.12, doc="outlet radius R of the pump's blades", gt=0.0)
    circulation_time_s: float = param(0.05, doc="time constant τ_Q in which the circulation flow follows its "
                                      "steady value (illustrative)", gt=0.0)
    pump_shape_factor_m2: float = param(0.01, doc="shape factor F_Py of the pump's flow channel (illustrative)",
                                        ge=0.0)
    turbine_shape_factor_m2: float = param(0.01, doc="shape factor F_Ty of the turbine's flow channel "
                                           "(illustrative)", ge=0.0)


class FluidTorqueConverter(TorqueConverter):
    """A torque converter whose fluid takes time: the flow terms of Luo et al. eq. 3-4 (accelerating
    the circulation takes ρ F_Py dQ/dt more from the pump and gives the turbine ρ F_Ty dQ/dt less),
    their inertia terms left to the shafts (the engine's and the gearbox input's inertias are to include
    the pump's, the turbine's and their fluid's). Luo gives no law for the hydraulic torques and the
    flow; here (assumed, :mod:`enginelab.physics.driveline`) the circulation flow Q
    (``circulation_flow_m3_s``, a state) follows its steady value with the time constant τ_Q and
    carries M_HP = ρ R² ω Q on the pump (Euler's equation) and μ(ν) M_HP on the turbine. Settled,
    it is the steady converter."""

    Params = FluidTorqueConverterParams
    states = (*TorqueConverter.states, "circulation_flow_m3_s")
    outputs = (*TorqueConverter.outputs, "circulation_flow_m3_s")

    def initial_state(self, p):
        return {**super().initial_state(p), "circulation_flow_m3_s": 0.0}

    def _circulation_rate_m3_s2(self, x, u, p):
        steady_pump, _ = super()._fluid_torques_nm(x, u, p)
        return driveline.circulation_rate_m3_s2(x["circulation_flow_m3_s"], steady_pump, u["pump_speed_rad_s"],
                                                u["turbine_speed_rad_s"], p.fluid_density_kg_m3, p.pump_radius_m,
                                                p.circulation_time_s)

    def _fluid_torques_nm(self, x, u, p):
        pump, turbine = u["pump_speed_rad_s"], u["turbine_speed_rad_s"]
        rate = self._circulation_rate_m3_s2(x, u, p)
        hydraulic = driveline.circulation_torque_nm(x["circulation_flow_m3_s"], pump, turbine, p.fluid_density_kg_m3,
                                                    p.pump_radius_m)
        ratio = driveline.converter_torque_ratio(pump, turbine, p.ratio_nodes_ratio, p.torque_ratio)
        return (hydraulic + p.fluid_density_kg_m3 * p.pump_shape_factor_m2 * rate,
                ratio * hydraulic - p.fluid_density_kg_m3 * p.turbine_shape_factor_m2 * rate)

    def rhs(self, time_s, x, u, p):
        return {**super().rhs(time_s, x, u, p), "circulation_flow_m3_s": self._circulation_rate_m3_s2(x, u, p)}

    def output(self, time_s, x, u, p):
        return {**super().output(time_s, x, u, p), "circulation_flow_m3_s": x["circulation_flow_m3_s"]}
