"""Level 2: one class per model part; the physics stays in :mod:`enginelab.physics`."""
