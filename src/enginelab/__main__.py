"""``python -m enginelab`` runs the command line."""

try:
    from .cli import run
except KeyboardInterrupt:  # Ctrl-C while the command line loads: interrupted, as during a run
    raise SystemExit(130) from None

run()
