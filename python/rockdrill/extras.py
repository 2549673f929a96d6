"""The optional parts of rockdrill (pyproject.toml's extras) and the modules that need them, so that
a command reaching for a module that is not installed says in one line which extra brings it."""

from __future__ import annotations

# top-level module -> (extra, what it is for)
MODULES = {
    "nptdms": ("rig", "reading and writing TDMS recordings"),
    "pyuff": ("rig", "reading and writing UFF recordings"),
    "pymatreader": ("rig", "reading MAT v7.3 recordings"),
    "hdf5storage": ("rig", "writing MAT v7.3 recordings"),
    "asammdf": ("rig", "reading and writing MDF4 recordings"),
    "distributed": ("dask", "running a study on a Dask cluster"),
    "dask": ("dask", "running a study on a Dask cluster"),
    "pymoo": ("studies", "Pareto fronts (NSGA-II)"),
    "SALib": ("studies", "sensitivity analysis"),
    "markdown": ("report", "the HTML report of `rockdrill paper --html`"),
}


def missing_extra(error: ModuleNotFoundError) -> str | None:
    """The one-line message for a missing optional module, or None if `error` is not one."""
    top = (error.name or "").split(".")[0]
    if top not in MODULES:
        return None
    extra, what = MODULES[top]
    return f"{what} needs the extra '{extra}' (the module {top} is not installed): pip install 'rockdrill[{extra}]'"
