"""The figures `simulate --out` (`Result.write`) can draw, by name, and which it draws unless
asked (`--plots`): known without importing matplotlib, which a run that draws none never loads."""

from __future__ import annotations

# every figure, in the order written: the six time panels on one figure, the control chamber
# over the piston's travel, the strain gauge's waves, then each of the six panels on its own
PLOTS = ("overview", "control_chamber", "gauge_waves", "piston_displacement", "piston_velocity", "valve_displacement",
         "valve_velocity", "chamber_pressures", "accumulator_flow")
# drawn unless others are asked for: none. A figure costs more than all the data files of a short
# run (importing matplotlib and drawing the overview: about 3x the CPU of a 0.3 s
# `simulate --json`, docs/speed.md); `--plots overview` (the six panels on one figure), the other
# names or `--plots all` draw them
DEFAULT_PLOTS: tuple[str, ...] = ()


def plot_names(spec) -> tuple[str, ...]:
    """The figures a `--plots` value asks for: "all", "none", "default" (DEFAULT_PLOTS) or names
    separated by commas (from Python also a list of names, True for all, False or None for
    none), in PLOTS' order; ParameterError naming an unknown one."""
    from .errors import ParameterError

    if spec is True or spec == "all":
        return PLOTS
    if spec is False or spec is None or spec == "none":
        return ()
    if spec == "default":
        return DEFAULT_PLOTS
    names = [n.strip() for n in spec.split(",")] if isinstance(spec, str) else list(spec)
    for n in names:
        if n not in PLOTS:
            raise ParameterError("--plots", n, f"must be all, none, default or names of {', '.join(PLOTS)}")
    return tuple(n for n in PLOTS if n in names)
