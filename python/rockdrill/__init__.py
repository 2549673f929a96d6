"""rockdrill: simulator and design workbench for the impact mechanism of hydraulic rock drills.

    import rockdrill as rd
    p = rd.load_params("reference").replace(S_R="30.5 mm")
    r = rd.simulate(p)
    r.metrics()["impact_velocity_m_s"], r.blows, r.series, r.audit.table()
    b = rd.blow(p, 10.0)       # one blow of the drill steel as stress waves
    b.metrics()["transfer_efficiency"], b.gauge
    rd.plots.plot_pressures(r)
"""

from .errors import ParameterError, SimulationError
from .params import ParameterSet, load as load_params, specs
from .result import METRIC_KEYS, Result
from .simulation import default_tolerances, simulate
from .wave import BLOW_KEYS, BlowResult, blow

__all__ = [
    "BLOW_KEYS", "BlowResult", "METRIC_KEYS", "ParameterError", "ParameterSet", "Result", "SimulationError",
    "blow", "default_tolerances", "load_params", "simulate", "specs",
]
__version__ = "0.1.0"


def __getattr__(name):
    # plots pull in matplotlib: only when asked
    if name == "plots":
        import importlib

        return importlib.import_module("rockdrill.plots")
    raise AttributeError(name)
