"""Sizing checked by the simulator: each design the linear theory proposes is run through the
nonlinear model and corrected from the simulated error until the simulated blow meets the
requested energy (or velocity) and frequency within a tolerance, or it is reported as not
reachable with the reason.

In the simulator the supply pressure is not a design variable: it settles where the drill takes
the pump's flow, or at the relief setting (the pressure limit) when the drill takes less. Per
area ratio the design variables are the front area and the return signal position S_R; the
correction is a quasi-Newton (Broyden) iteration on (ln A_f, ln S_R) against
(ln v_sim - ln v_t, ln f_sim - ln f_t), started from the linear design at the pressure limit and
from the linear theory's Jacobian at the simulated supply pressure; a run worse than the best so
far sends the next step back from the best with half the length. The stroke signal stays where
the linear design put it. The linear theory
overestimates the blow of a real valve and circuit (throttling, leakage, friction: about 2.5
times the energy of the reference drill at its pressure), so the first simulated run is far off
and the correction does the rest."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ParameterError, SimulationError
from ..params import ParameterSet
from . import calculator as calc

TOLERANCE = 0.05  # relative, on energy (or velocity) and frequency
CORRECTIONS = 8  # simulated runs per design at most
RUN = 1.5  # s simulated per check at most (the run stops once the blows are steady)
MAX_STEP = 0.5  # largest change of ln A_f or ln S_R in one correction


@dataclass(frozen=True)
class Simulated:
    impact_velocity: float  # m/s
    energy: float  # J
    frequency: float  # Hz
    supply_pressure: float  # Pa, mean
    stroke: float  # m
    steady: bool


@dataclass(frozen=True)
class Checked:
    """A design as sized and as simulated. `proposal` is the last one tried (None if the linear
    theory found none) with the linear theory's blow at its own operating point (where the
    ideal consumption meets the pump flow, at most the pressure limit); `reachable` when the
    simulated blow meets the targets."""

    label: str
    area_ratio: float
    proposal: calc.Proposal | None
    simulated: Simulated | None
    runs: int
    reachable: bool
    reason: str  # why not reachable ("" when it is)


def simulate_blow(params: ParameterSet, duration: float = RUN) -> Simulated:
    """The simulated steady blow of a design (no time series; stops at steady state)."""
    from ..simulation import simulate

    r = simulate(params, duration=duration, output_interval=None, stop_at_steady=True)
    m = r.metrics()
    if not m.get("impact_velocity_m_s") or not m.get("frequency_Hz"):
        raise SimulationError(f"no blows in {duration:g} s", duration, {})
    return Simulated(m["impact_velocity_m_s"], m["impact_energy_J"], m["frequency_Hz"], m["mean_supply_pressure_MPa"] * 1e6,
                     m["stroke_mm"] * 1e-3, bool(r.steady))


def _linear_point(base, m0, r, a_f, x_sig, p0, t_v, p_max) -> float:
    """The linear theory's operating pressure of a geometry: where its ideal consumption meets
    the pump flow, or the pressure limit when that lies above it."""
    mm, _, _ = calc.machine_with(m0, base, a_f, r * a_f, x_sig)
    try:
        return min(calc.matching_pressure(mm, p0, t_v, p_max=p_max), p_max)
    except ParameterError:
        return p_max


def _linear_jacobian(m0, base, r, u, p, p0, t_v) -> np.ndarray:
    """d(ln v_i, ln f)/d(ln A_f, ln S_R) of the linear theory at pressure p."""
    def g(w):
        mm, _, _ = calc.machine_with(m0, base, math.exp(w[0]), r * math.exp(w[0]), math.exp(w[1]))
        d = calc.forward(mm, p, p0, t_v, check_stroke=False)
        return np.array([math.log(d.impact_velocity), math.log(d.frequency)])

    h = 1e-4
    return np.column_stack([(g(u + h * e) - g(u - h * e)) / (2 * h) for e in np.eye(2)])


def _check(base, m0, r, v_t, f_t, p0, t_v, p_max, tolerance, corrections, by_energy) -> Checked:
    label = f"A_r/A_f = {r:g}"
    start = calc.linear_design(base, m0, r, p_max, v_t, f_t, p0, t_v, p_max)
    if isinstance(start, str):
        start = calc.linear_design(base, m0, r, None, v_t, f_t, p0, t_v, p_max)
    if isinstance(start, str):
        return Checked(label, r, None, None, 0, False, f"the linear theory finds no design: {start}")
    u = np.array([math.log(start.area_front), math.log(start.return_signal)])
    target = np.array([math.log(v_t), math.log(f_t)])
    q, sim, jac, prev = start, None, None, None  # prev: (step, residual) of the last correction
    best = None  # (worst relative error, u, proposal, simulated, residual): where a worse step retreats to
    radius = MAX_STEP
    for run in range(1, corrections + 1):
        try:
            sim = simulate_blow(q.params)
        except (SimulationError, ParameterError) as e:
            if best is None:
                return Checked(label, r, q, None, run, False, f"the simulator fails on it: {e}")
            sim = None
        if sim is not None:
            e_err = (sim.energy / (0.5 * m0.mass * v_t ** 2) if by_energy else sim.impact_velocity / v_t) - 1
            f_err = sim.frequency / f_t - 1
            if abs(e_err) <= tolerance and abs(f_err) <= tolerance and sim.steady:
                if sim.stroke > m0.max_stroke:
                    return Checked(label, r, q, sim, run, False, f"meets the targets with a stroke of {sim.stroke * 1e3:.1f} mm, "
                                   f"beyond S_max = {m0.max_stroke * 1e3:.1f} mm")
                return Checked(label, r, q, sim, run, True, "")
            res = np.array([math.log(sim.impact_velocity), math.log(sim.frequency)]) - target
            if jac is None:
                jac = _linear_jacobian(m0, base, r, u, sim.supply_pressure, p0, t_v)
            else:  # Broyden's update from the step just taken
                du, dres = prev[0], res - prev[1]
                jac = jac + np.outer(dres - jac @ du, du) / (du @ du)
            worst = max(abs(e_err), abs(f_err)) + (0.0 if sim.steady else 1.0)
        if sim is None or (best is not None and worst >= best[0]):  # worse than the best so far: retreat there with a shorter step
            radius = 0.5 * max(abs(prev[0]).max(), 1e-6)
            u, q, res = best[1], best[2], best[4]
        else:
            best = (worst, u, q, sim, res)
        try:
            step = -np.linalg.solve(jac, res)
        except np.linalg.LinAlgError:
            return Checked(label, r, best[2], best[3], run, False, "the correction is singular: energy and frequency cannot be set "
                           "apart by the front area and S_R")
        step *= min(1.0, radius / max(abs(step).max(), 1e-300))
        for _ in range(6):  # halve a step that leaves what can be built; the simulator judges the rest
            a_f, x_sig = math.exp(u[0] + step[0]), math.exp(u[1] + step[1])
            p_lin = _linear_point(base, m0, r, a_f, x_sig, p0, t_v, p_max)
            tried = calc.proposal_at(base, m0, r, a_f, x_sig, p_lin, p0, t_v, p_max, p_lin < p_max, linear_limits=False,
                                     stroke_signal=start.params["stroke_signal_position_m"])
            if not isinstance(tried, str):
                break
            step *= 0.5
        if isinstance(tried, str):
            return Checked(label, r, best[2], best[3], run, False, f"the correction leaves what can be built: {tried}")
        q, u, prev = tried, u + step, (step, res)
    _, _, q, sim, _ = best
    e_err = (sim.energy / (0.5 * m0.mass * v_t ** 2) if by_energy else sim.impact_velocity / v_t) - 1
    f_err = sim.frequency / f_t - 1
    what = "energy" if by_energy else "impact velocity"
    why = (f"after {corrections} simulated runs the closest design's simulated {what} is {e_err:+.1%} and its frequency "
           f"{f_err:+.1%} off the target{'' if sim.steady else ' (and its blows are not steady)'}")
    return Checked(label, r, q, sim, corrections, False, why)


RATIOS = (0.9, 1.0, 1.1, 1.2, 1.35, 1.5)  # the rear/front area ratios `size_checked` sizes a design for


def check_power(base: ParameterSet, frequency: float, energy: float | None, velocity: float | None,
                max_pressure: float | None = None, return_pressure: float | None = None) -> None:
    """Energy conservation, before any run: the blows cannot carry more power than the pump
    delivers across the pressure limit (its flow times the limit less the return pressure)."""
    m0 = calc.Machine.of(base)
    v_t = calc.target_velocity(base, frequency, energy, velocity)
    p_max = base["relief_pressure_Pa"] if max_pressure is None else max_pressure
    p0 = base["lp_precharge_Pa"] if return_pressure is None else return_pressure
    if p_max <= p0:  # no pressure difference to drive the piston: not a power to compare with
        raise ParameterError("max_pressure" if max_pressure is not None else "relief_pressure_Pa", f"{p_max / 1e6:g} MPa",
                             f"must exceed the return pressure ({p0 / 1e6:g} MPa)")
    impact_power, supplied = 0.5 * m0.mass * v_t**2 * frequency, m0.pump_flow * (p_max - p0)
    if impact_power > supplied:
        raise ParameterError("targets", f"{0.5 * m0.mass * v_t**2:.4g} J at {frequency:g} Hz",
                             f"need {impact_power / 1e3:.4g} kW of impact power, more than the pump's "
                             f"{m0.pump_flow * 6e4:.0f} L/min can deliver at {p_max / 1e6:g} MPa ({supplied / 1e3:.3g} kW)")


def size_checked(base: ParameterSet, frequency: float, energy: float | None = None, velocity: float | None = None,
                 max_pressure: float | None = None, return_pressure: float | None = None,
                 switching_time: float = calc.DEFAULT_REVERSAL, ratios=RATIOS,
                 tolerance: float = TOLERANCE, corrections: int = CORRECTIONS,
                 on_design: Callable[[int, Checked], None] | None = None) -> list[Checked]:
    """One design per rear/front area ratio, sized by the linear theory, run through the
    simulator and corrected until it meets the targets within `tolerance` (or reported as not
    reachable). `max_pressure` is the relief setting the designs are written with (default:
    the base set's). `on_design(i, design)` is called as each design is done (to keep it, or
    show progress: an interrupted sizing keeps the designs done before it)."""
    m0 = calc.Machine.of(base)
    v_t = calc.target_velocity(base, frequency, energy, velocity)
    p_max = base["relief_pressure_Pa"] if max_pressure is None else max_pressure
    p0 = base["lp_precharge_Pa"] if return_pressure is None else return_pressure
    check_power(base, frequency, energy, velocity, p_max, p0)
    designs = []
    for i, r in enumerate(ratios):
        designs.append(_check(base, m0, r, v_t, frequency, p0, switching_time, p_max, tolerance, corrections, energy is not None))
        if on_design is not None:
            on_design(i, designs[-1])
    return designs


def target_energy(base: ParameterSet, frequency: float, energy: float | None, velocity: float | None) -> float:
    v = calc.target_velocity(base, frequency, energy, velocity)
    return 0.5 * base["piston_mass_kg"] * v * v if energy is None else energy


# the linear design's metric -> the simulator's metric
AGAINST = {"supply_pressure_MPa": "mean_supply_pressure_MPa", "impact_velocity_m_s": "impact_velocity_m_s",
           "impact_energy_J": "impact_energy_J", "frequency_Hz": "frequency_Hz", "impact_power_kW": "impact_power_kW",
           "stroke_mm": "stroke_mm"}
DISAGREE = 0.10  # relative difference above which `design` warns


def against_simulator(d: calc.Design, params: ParameterSet, duration: float = RUN) -> tuple[list[dict], list[str]]:
    """The linear design's blow beside the simulator's run of the same parameter set (which finds
    its own supply pressure from the pump and relief); and the warnings a designer must see: the
    operating point above the relief setting, a disagreement above 10 %."""
    from ..simulation import simulate

    warnings = []
    relief = params["relief_pressure_Pa"]
    if d.supply_pressure > relief:
        warnings.append(f"the operating point {d.supply_pressure / 1e6:.2f} MPa exceeds the relief setting {relief / 1e6:.2f} MPa: "
                        "the relief valve opens below it and passes part of the pump flow, so the drill cannot work there")
    r = simulate(params, duration=duration, output_interval=None, stop_at_steady=True)
    sim = r.metrics()
    lin = d.metrics()
    rows = []
    for key, sim_key in AGAINST.items():
        s = sim.get(sim_key)
        rel = s / lin[key] - 1 if s is not None and lin[key] else math.nan
        rows.append({"metric": key, "linear": lin[key], "simulated": s, "relative": rel})
    off = [f"{row['metric']} {row['linear']:.4g} (linear) against {row['simulated']:.4g} (simulated), {row['relative']:+.0%}"
           for row in rows if math.isfinite(row["relative"]) and abs(row["relative"]) > DISAGREE]
    if off:
        warnings.append("the linear theory disagrees with the simulator (which finds its own supply pressure from the pump "
                        "and the relief) by more than 10 %: " + "; ".join(off))
    if not r.steady:
        warnings.append(f"the simulator's run is not steady after {sim['simulated_s']:.2f} s")
    return rows, warnings
