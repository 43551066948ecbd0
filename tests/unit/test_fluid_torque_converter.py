"""The converter whose circulation flow takes time (Luo eq. 3-4) at fixed pump and turbine speeds:
from still fluid, the closed-form solution of dQ/dt = (Q_ss - Q)/τ_Q, its torques with the flow's
acceleration terms, and the steady converter once settled; and reversed, the wheels driving."""

import numpy as np
import pytest

from enginelab.components.torque_converter import FluidTorqueConverter, FluidTorqueConverterParams
from enginelab.core.simulation import Simulation
from enginelab.core.system import System
from enginelab.physics import driveline

PARAMS = FluidTorqueConverterParams()


def _from_still_fluid(pump_rad_s, turbine_rad_s):
    system = System([FluidTorqueConverter("converter")], inputs=["converter.pump_speed_rad_s",
                                                                 "converter.turbine_speed_rad_s",
                                                                 "converter.lockup_command_frac"])
    simulation = Simulation(system, 1e-4, 10 * PARAMS.circulation_time_s, output_step_s=1e-3)
    result = simulation.run({"converter": PARAMS}, {"converter.pump_speed_rad_s": pump_rad_s,
                                                    "converter.turbine_speed_rad_s": turbine_rad_s,
                                                    "converter.lockup_command_frac": 0.0})
    steady = driveline.converter_torques_nm(pump_rad_s, turbine_rad_s, PARAMS.ratio_nodes_ratio,
                                            PARAMS.capacity_nm_s2, PARAMS.torque_ratio)
    return result, [float(torque) for torque in steady]


@pytest.mark.parametrize("pump_rad_s, turbine_rad_s", [(200.0, 0.0), (250.0, 150.0), (120.0, 200.0)])
def test_the_flow_rises_as_a_first_order_lag_and_settles_to_the_steady_converter(pump_rad_s, turbine_rad_s):
    """Q(t) = Q_ss (1 - e^(-t/τ)), Q_ss = M_P / (ρ R² ω), so M_HP = M_P (1 - e^(-t/τ)) and
    dQ/dt = Q_ss e^(-t/τ) / τ: the pump takes ρ F_Py dQ/dt more, the turbine ρ F_Ty dQ/dt less.
    The third case is reversed (the turbine faster, pumping), the flow running the other way."""
    result, (pump_nm, turbine_nm) = _from_still_fluid(pump_rad_s, turbine_rad_s)
    t, tau, rho = result.time_s, PARAMS.circulation_time_s, PARAMS.fluid_density_kg_m3
    steady_flow = pump_nm / (rho * PARAMS.pump_radius_m ** 2 * max(pump_rad_s, turbine_rad_s))
    rate = steady_flow * np.exp(-t / tau) / tau
    rising = 1.0 - np.exp(-t / tau)
    np.testing.assert_allclose(result["converter.circulation_flow_m3_s"], steady_flow * rising, rtol=1e-6,
                               atol=1e-9 * abs(steady_flow))
    np.testing.assert_allclose(result["converter.pump_torque_nm"],
                               pump_nm * rising + rho * PARAMS.pump_shape_factor_m2 * rate, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(result["converter.turbine_torque_nm"],
                               turbine_nm * rising - rho * PARAMS.turbine_shape_factor_m2 * rate, rtol=1e-6, atol=1e-6)
    assert float(result["converter.pump_torque_nm"][-1]) == pytest.approx(pump_nm, rel=1e-4)
    assert np.sign(steady_flow) == (1.0 if pump_rad_s > turbine_rad_s else -1.0)
