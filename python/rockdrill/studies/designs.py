"""Design specifications: full grids over `NAME=VALUES` (lists `26.5,28.5,30.5` or evenly spaced
ranges `LO:HI:N`, read with the unit rule of `rockdrill.assignments`), and Latin hypercube
samples over ranges (`NAME=LO:HI`, scipy.stats.qmc). From Python a specification may also be a
mapping {NAME: VALUES}, the values a list of numbers, strings or pint quantities (or a range text)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from .. import assignments as assign
from ..errors import ParameterError
from ..limits import check_designs


def parse_spec(spec: str) -> tuple[str, str]:
    name, values = assign.split(spec, "design", "NAME=VALUES", "S_R=26.5,28.5,30.5 or P_H=6:8:3")
    assign.once(name, values, {}, "sweep")  # a known name
    return name, values


def parse_values(name: str, values) -> list:
    """The values of one `NAME=VALUES`, each as the parameter set accepts it (`assignments.values`)."""
    return assign.values(name, values, "sweep")


def _items(specs) -> list[tuple[str, object]]:
    """(NAME, VALUES) of `NAME=VALUES` texts, or of a mapping."""
    if isinstance(specs, dict):
        return list(specs.items())
    return [parse_spec(s) for s in specs]


def grid(specs) -> list[dict[str, str]]:
    """The full grid over every `NAME=VALUES` (or {NAME: VALUES})."""
    names, columns = [], []
    seen: dict[str, str] = {}
    items = _items(specs)
    for name, values in items:
        assign.once(name, values, seen, "sweep")
        names.append(name)
        columns.append(parse_values(name, values))
    check_designs("designs", " ".join(f"{n}={v}" for n, v in items), math.prod(len(c) for c in columns))
    return [dict(zip(names, combo)) for combo in itertools.product(*columns)]


def latin_hypercube(specs, n: int, seed: int = 0) -> list[dict[str, str]]:
    """`n` Latin hypercube samples over `NAME=LO:HI` ranges (or {NAME: (LO, HI)}), each value a
    bare number in NAME's unit."""
    from scipy.stats import qmc

    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("--lhs", n, "must be a whole number of at least 1")
    check_designs("--lhs", n, n)
    from .optimize import check_seed

    check_seed(seed)
    names, bounds = [], []
    seen: dict[str, str] = {}
    for name, values in _items(specs):
        assign.once(name, values, seen, "sweep")
        lo, hi = assign.bounds(name, values, "sweep", "LO:HI (a Latin hypercube range)")
        names.append(name)
        bounds.append((assign.in_bare_unit(name, lo), assign.in_bare_unit(name, hi)))
    sample = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
    points = qmc.scale(sample, np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds]))
    return [{name: repr(float(x)) for name, x in zip(names, row)} for row in points]
