"""The shaft every engine turns: a crankshaft against a load, or a dynamometer on a test bench."""

from __future__ import annotations

from ..components.crankshaft import Crankshaft
from ..components.dynamometer import Dynamometer
from ..core.system import System
from ..errors import WiringError

SPEED = "crankshaft.speed_rad_s"  # the engine speed, which every engine's parts read


def on_shaft(parts, connections, inputs, name: str) -> System:
    """Finish an engine on its crankshaft, driven by ``combustion.torque_nm`` against the input
    ``crankshaft.load_torque_nm``."""
    connections = {**connections, "crankshaft.engine_torque_nm": "combustion.torque_nm"}
    return System([*parts, Crankshaft("crankshaft")], connections=connections,
                  inputs=[*inputs, "crankshaft.load_torque_nm"], name=name)


def on_dynamometer(system: System) -> System:
    """The engine of ``system`` on a test bench: its crankshaft and load replaced by a dynamometer
    that imposes the input ``dynamometer.set_speed_rad_s``, which every part that read the
    crankshaft's speed now reads."""
    shaft_signals = {source for source in system.connections.values() if source.startswith("crankshaft.")}
    if "crankshaft" not in system.components or shaft_signals - {SPEED}:
        raise WiringError(f"{system.name} has no crankshaft whose speed alone its parts read, to put on a "
                          f"dynamometer (it reads {', '.join(sorted(shaft_signals)) or 'nothing of a crankshaft'})")
    parts = [c for c in system.components.values() if c.name != "crankshaft"] + [Dynamometer("dynamometer")]
    connections = {target: "dynamometer.speed_rad_s" if source == SPEED else source
                   for target, source in system.connections.items() if not target.startswith("crankshaft.")}
    inputs = [*(i for i in system.inputs if not i.startswith("crankshaft.")), "dynamometer.set_speed_rad_s"]
    return System(parts, connections=connections, inputs=inputs, name=f"{system.name}-on-dynamometer")
