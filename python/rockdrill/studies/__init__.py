"""Parameter studies, optimisation and sensitivity, on one machine or a Dask cluster."""

from .designs import grid, latin_hypercube, parse_values
from .executor import DaskExecutor, PoolExecutor, SerialExecutor, make_executor
from .sweep import Study, run_designs, sweep

__all__ = ["DaskExecutor", "PoolExecutor", "SerialExecutor", "grid", "latin_hypercube", "make_executor",
           "parse_values", "run_designs", "Study", "sweep"]
