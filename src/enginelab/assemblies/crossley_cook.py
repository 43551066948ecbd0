"""Crossley & Cook's (1991) engine: their regressions on a crankshaft."""

from __future__ import annotations

from ..components import crossley_cook as cc
from ..components.crankshaft import Crankshaft
from ..core.system import System


def crossley_cook_engine() -> System:
    """Crossley & Cook's (1991) throttle-to-crankshaft SI engine (published coefficients).

    External inputs: ``throttle.angle_rad`` and ``crankshaft.load_torque_nm``.
    """
    return System(
        [cc.Throttle("throttle"), cc.Manifold("manifold"), cc.PortFlow("ports"), cc.Induction("induction"),
         cc.Torque("torque"), Crankshaft("crankshaft")],
        connections={
            "throttle.manifold_pressure_pa": "manifold.pressure_pa",
            "manifold.inflow_kg_s": "throttle.mass_flow_kg_s",
            "manifold.outflow_kg_s": "ports.mass_flow_kg_s",
            "ports.speed_rad_s": "crankshaft.speed_rad_s",
            "ports.manifold_pressure_pa": "manifold.pressure_pa",
            "induction.speed_rad_s": "crankshaft.speed_rad_s",
            "induction.mass_flow_kg_s": "ports.mass_flow_kg_s",
            "torque.charge_kg": "induction.charge_kg",
            "torque.speed_rad_s": "crankshaft.speed_rad_s",
            "torque.air_flow_kg_s": "ports.mass_flow_kg_s",
            "crankshaft.engine_torque_nm": "torque.torque_nm",
        },
        inputs=["throttle.angle_rad", "crankshaft.load_torque_nm"],
        name="crossley-cook")
