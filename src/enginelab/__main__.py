"""``python -m enginelab`` runs the command line."""

from .cli import app

app(prog_name="enginelab")
