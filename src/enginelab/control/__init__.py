"""Controller design on linear models and the closed loops: the λ loop, speed PI and H-infinity,
CA50 ignition control."""
