"""``python -m fcgrasp``: the command line."""

from .cli.main import run

run()
