"""``python -m enginelab`` runs the command line."""

from .cli import run

run()
