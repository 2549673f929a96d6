"""Options several commands share, declared once, and the helpers that turn them into objects
(the parameter set with its --set changes, the executor, the memory budget, a writable --out)."""

import math
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from ..errors import ParameterError

class OptionValueError(Exception):
    """A ParameterError from an option's parser, carried past click (which would replace a
    ValueError's message by the bare value); `main` prints it as one line, exit 2."""

    def __init__(self, error: ParameterError):
        super().__init__(str(error))
        self.error = error


def in_unit(option: str, unit: str):
    """A parser for an option read in `unit`: a bare number is in `unit`, and a number may carry
    a unit of the same kind, as --set's values do (`--duration "500 ms"`, `--pressure 160bar`)."""
    def parse(text) -> float:
        from ..units import KNOWN, from_si, to_si

        try:  # a bare number as before (the command checks it, in `unit`: "--pressure = 'nan MPa'")
            return float(text)
        except (TypeError, ValueError):
            pass
        si_unit = KNOWN.get(unit, (unit, 1.0))[0]  # through SI, so that a wrong kind is named as such
        try:
            return from_si(to_si(option, text, si_unit, unit, example=f"1 {unit}"), si_unit, unit)
        except ParameterError as e:
            try:  # a bare number (nan, inf) is shown in the unit it was read in
                float(text)
                e = ParameterError(e.name, f"{str(text).strip()} {unit}", e.rule, e.source)
            except (TypeError, ValueError):
                pass
            raise OptionValueError(e) from None

    parse.__name__ = f"number [{unit}]"  # the metavar --help shows
    return parse


def unit_option(default, *names: str, unit: str, help: str):
    """A quantity option: its number in `unit` unless it carries a unit of its own."""
    return typer.Option(default, *names, parser=in_unit(names[0], unit), help=help)


# the parameter set a command runs on, and its changes
ParamsArg = Annotated[str, typer.Argument(help="A built-in parameter set name or a TOML file.")]
BaseSet = Annotated[str, typer.Option("--base", help="Base parameter set: a built-in name or a TOML file.")]
Sets = Annotated[List[str], typer.Option("--set", help="NAME=VALUE: change a parameter (canonical name or paper symbol; the value may carry a unit). Repeatable.")]
Duration = Annotated[float, unit_option(..., "--duration", unit="s", help="Simulated time (s; a unit may be given: '500 ms').")]
StopAtSteady = Annotated[bool, typer.Option("--stop-at-steady/--full-window", help="End each run once its blows have settled (the mean of 8 blows drifting less than 0.2 %; each design started from the converged cycle of the nearest design already run; metrics within 0.5 % of the full window), or run every design from rest for the whole --duration.")]
DesignDuration = Annotated[float, unit_option(..., "--duration", unit="s", help="Longest simulated time per design (s): each stops once its blows are steady, unless --full-window.")]
Seed = Annotated[int, typer.Option("--seed", help="Random seed: the same seed gives the same designs.")]
JsonOutput = Annotated[bool, typer.Option("--json", help="Print JSON on stdout instead of a table.")]
# how a study runs its designs: sweep, optimize, sensitivity and calibrate-metrics
ExecutorName = Annotated[str, typer.Option("--executor", help="serial or pool (all cores).")]
PoolWorkers = Annotated[Optional[int], typer.Option("--workers", help="Pool size (default: all cores).")]
SchedulerAddress = Annotated[Optional[str], typer.Option("--scheduler", help="Run on a Dask cluster: tcp://HOST:PORT.")]
NoWorkerTimeout = Annotated[float, unit_option(..., "--no-worker-timeout", unit="s", help="With --scheduler: stop (keeping what finished) once the cluster has had no worker this long (s).")]
MemoryBudget = Annotated[Optional[str], typer.Option("--memory-budget", help="Refuse work estimated to need more memory than this, e.g. '2 GB' (default: half the machine's memory).")]
Progress = Annotated[bool, typer.Option("--progress/--no-progress", help="Progress bar on stderr.")]


def out_option(help: str):
    """`--out PATH`: what is written there differs by command, the option does not."""
    return Annotated[Optional[Path], typer.Option("--out", help=help)]


def load_with(params_name: str, set_: List[str]):
    """The parameter set `params_name` with the --set changes (`rockdrill.assignments`) applied."""
    from ..assignments import assignments
    from ..params import load

    p = load(params_name)
    changes = assignments(set_, "--set")
    return p.with_changes(changes, "--set") if changes else p


def design_variables(specs: List[str]):
    """--var / --free NAME=LO:HI design variables."""
    from ..studies.optimize import parse_variables

    return parse_variables(list(specs))


def writing(option: str, path: Path):
    """Output that cannot be written (a full disk, no permission, a FIFO in its place) is bad
    input naming `option`, exit 2."""
    from ..files import as_option

    return as_option(option, path)


@contextmanager
def named_as_options(options: dict[str, str]):
    """A ParameterError from the library names its argument (`steady_tolerance`); the user typed
    the option (`--steady-tol`)."""
    try:
        yield
    except ParameterError as e:
        if e.name not in options:
            raise
        raise ParameterError(options[e.name], e.value, e.rule, e.source) from None


def positive(option: str, value: float) -> float:
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(option, value, "must be a positive finite number")
    return value


def budget(text: Optional[str]) -> None:
    from ..limits import budget as current, set_budget

    set_budget(text)  # None: the default (so one command's budget never carries over to the next)
    current()  # ROCKDRILL_MEMORY_BUDGET, if set, checked now, not when the first estimate needs it


def one_format(**chosen: bool) -> None:
    """At most one of the output formats named (their options without the dashes, e.g.
    json=True, markdown=False): two would have one silently win."""
    given = [f"--{name.replace('_', '-')}" for name, on in chosen.items() if on]
    if len(given) > 1:
        raise ParameterError(" and ".join(given), "both given", "choose one output format")


def open_executor(executor: str, workers: Optional[int], scheduler: Optional[str], no_worker_timeout: float = 60.0):
    from ..studies import make_executor

    if workers is not None and executor == "serial" and not scheduler:
        raise ParameterError("--workers", workers, "sets the size of a pool: it applies with --executor pool, not serial")
    ex = make_executor(executor, workers, scheduler, no_worker_timeout)
    if scheduler:  # Dask logs a lost connection with tracebacks; the study reports it in one line
        import logging

        for name in ["distributed"] + [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]:
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    return ex


def where_kept(out: Optional[Path], what: str = "evaluated designs") -> str:
    return f"{what} are kept in {out}; rerun the same command to continue" if out else f"{what} are lost (give --out to keep them)"


def check_options(p, options: dict) -> None:
    """Bad simulation options fail before the study starts (its executor, its folder), named as
    the options the user typed."""
    from ..studies.sweep import check_options as check

    with named_as_options({"duration": "--duration", "rtol": "--rtol", "atol": "--atol", "method": "--method"}):
        check(p, options)
