"""The `rockdrill` command: thin over the Python API. Tables for people, `--json` for machines;
bad input exits with code 2 and one line naming the parameter, its value and the rule.

One module per command group (simulate, studies, calibration, design, rig), the options they share in
`options`, the exit codes and the one-line error handling in `main`."""

from .app import app
from . import simulate, studies, paper, calibration, rig, design, explore  # noqa: E402,F401 - each registers its commands (in --help's order)
from .main import main

__all__ = ["app", "main"]
