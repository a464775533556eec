"""``python -m dathc`` runs the command-line interface."""

from dathc.cli.main import run

run()
