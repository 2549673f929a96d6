"""`python -m rockdrill`: the `rockdrill` command."""

from .cli import main

main()
