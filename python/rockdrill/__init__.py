"""rockdrill: simulator and design workbench for the impact mechanism of hydraulic rock drills.

    import rockdrill as rd
    p = rd.load_params("reference").replace(S_R="30.5 mm")
    r = rd.simulate(p)
    r.metrics()["impact_velocity_m_s"], r.blows, r.series, r.audit.table()
    b = rd.blow(p, 10.0)       # one blow of the drill steel as stress waves
    b.metrics()["transfer_efficiency"], b.gauge
    rd.plots.plot_pressures(r)  # matplotlib is imported only then
"""

from .errors import ParameterError, SimulationError

# public name -> (module, attribute): imported on first use, so that `rockdrill --help` and the
# modules that need only the errors do not load the core, NumPy and pandas
_LAZY = {
    "BLOW_KEYS": ("wave", "BLOW_KEYS"), "BlowResult": ("wave", "BlowResult"), "blow": ("wave", "blow"),
    "METRIC_KEYS": ("result", "METRIC_KEYS"), "Result": ("result", "Result"),
    "ParameterSet": ("params", "ParameterSet"), "load_params": ("params", "load"), "specs": ("params", "specs"),
    "default_tolerances": ("simulation", "default_tolerances"), "simulate": ("simulation", "simulate"),
}

__all__ = ["ParameterError", "SimulationError", *_LAZY]
__version__ = "0.1.0"


def __getattr__(name):
    import importlib

    if name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(importlib.import_module(f"rockdrill.{module}"), attribute)
        globals()[name] = value  # later look-ups skip this function
        return value
    if not name.startswith("_"):  # a submodule (`rd.plots`, `rd.params`), imported when first named
        try:
            return importlib.import_module(f"rockdrill.{name}")
        except ModuleNotFoundError as e:
            if e.name != f"rockdrill.{name}":
                raise
    raise AttributeError(f"module 'rockdrill' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_LAZY])
