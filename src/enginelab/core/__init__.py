"""The contract every model family runs on: Component, System, Simulation, the integrators and
events, tangent-linear derivatives, the preparation of parameter-only work, and Result."""
