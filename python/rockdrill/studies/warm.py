"""Warm starts: a study starts each design from the converged cycle of the nearest design it has
already run (`simulate(start=...)`), instead of from rest. A design near another settles in a
few blows where one from rest takes about 25 (docs/speed.md).

Each process keeps the cycles of the designs it ran, per study (a pool worker those it ran, the
main process those of a serial study), and designs are handed out along a path that visits near
designs one after another (`path`), so that a worker's next design is usually near its last.
A design's metrics depend on where it started only within the steady stop's tolerance; a design
that fails from a neighbour's cycle is run again from rest, so a warm start never makes a design
fail."""

from __future__ import annotations

from collections import OrderedDict
from typing import Sequence

import numpy as np

# cycles kept per study, and studies kept per process (a process may run several in turn)
MAX_CYCLES = 20_000
MAX_STUDIES = 4

_studies: OrderedDict[str, list] = OrderedDict()


def _choices() -> np.ndarray:
    """The positions of the choice parameters (topology, passages, contact) in a parameter
    vector: designs of different choices never start from each other."""
    from ..params import specs

    return np.array([bool(s.options) for s in specs().values()])


def distance(a: np.ndarray, b: np.ndarray) -> np.ndarray | float:
    """How far design `b` (a vector, or rows of vectors) is from `a`: the root sum of the
    parameters' relative differences; infinite for another choice of a choice parameter."""
    b = np.atleast_2d(b)
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-300)
    rel = np.abs(b - a) / scale
    d = np.sqrt(np.sum(rel ** 2, axis=1))
    d[np.any((b != a) & _choices(), axis=1)] = np.inf
    return d


def remember(study: str, vector: Sequence[float], cycle, design_id: str) -> None:
    """Keeps a converged design's cycle for the study's later designs in this process."""
    cycles = _studies.setdefault(study, [])
    _studies.move_to_end(study)
    while len(_studies) > MAX_STUDIES:
        _studies.popitem(last=False)
    cycles.append((np.asarray(vector, dtype=float), cycle, design_id))
    del cycles[:-MAX_CYCLES]


def nearest(study: str, vector: Sequence[float]):
    """(cycle, design id) of the nearest design this process ran in the study, or None."""
    cycles = _studies.get(study)
    if not cycles:
        return None
    v = np.asarray(vector, dtype=float)
    d = distance(v, np.array([c[0] for c in cycles]))
    i = int(np.argmin(d))
    return None if not np.isfinite(d[i]) else cycles[i][1:]


# beyond this many designs the greedy path (quadratic) gives way to a sort
PATH_MAX = 4000


def path(vectors: Sequence[Sequence[float]]) -> list[int]:
    """An order of the designs (indices; each a vector of the parameters a study changes, no
    choice parameter among them) in which each is near the one before: from the first, always
    on to the nearest not yet visited (greedy nearest neighbour); beyond PATH_MAX designs,
    sorted by their values."""
    n = len(vectors)
    if n < 3:
        return list(range(n))
    x = np.asarray(vectors, dtype=float)
    if n > PATH_MAX:
        return [int(i) for i in np.lexsort(x.T[::-1])]
    scale = np.maximum(np.abs(x).max(axis=0), 1e-300)
    x = x / scale
    order, left = [0], np.ones(n, bool)
    left[0] = False
    for _ in range(n - 1):
        rest = np.flatnonzero(left)
        nxt = int(rest[np.argmin(np.sum((x[rest] - x[order[-1]]) ** 2, axis=1))])
        order.append(nxt)
        left[nxt] = False
    return order
