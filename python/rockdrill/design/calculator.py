"""The design calculator: the classical constant-pressure theory of hydraulic impactors
(docs/design.md, "The three-stage model") applied to a parameter set, forward (design -> blow) and inverse (targets ->
designs).

Forward: the return stroke accelerates under `p A_f - p0 (A_r + A_m) - F` until the return signal
opens at S_R; the valve then needs its switching time t_v, during which the piston keeps
accelerating, before the forces reverse at the switch point x_sw; return braking and impact
acceleration follow under `p A_r - p0 (A_f - A_m) -/+ F`. The blow returns the piston with
`v_b = e v_i` after the contact time. The valve switching time is given directly or as
`t_v = k_v T` (the switching coefficient, 0.12-0.18)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .. import _core
from ..errors import ParameterError
from ..params import ParameterSet
from . import three_stage

PI4 = math.pi / 4
# Valve reversal time: from the signal to the forces reversing. The paper's 2.5 ms is signal to
# arrival; the metering edges cross at mid-travel, about half that time.
DEFAULT_REVERSAL = 1.25e-3


@dataclass(frozen=True)
class Machine:
    """What the linear theory needs of a drill (SI)."""

    mass: float
    area_front: float
    area_rear: float
    area_middle: float
    return_signal: float
    max_stroke: float
    pump_flow: float
    rebound: float
    contact_time: float

    @classmethod
    def of(cls, p: ParameterSet) -> "Machine":
        # The linear theory's blow is the restitution contact's closed form (e = 0.20 on the
        # reference) whatever the drill's contact model: with the wave contact's rebound (0.41 in
        # the running drill) the lossless theory returns the piston so fast that its stroke
        # overshoots S_max (66 mm against the simulator's 41 mm). `sizing` corrects the theory
        # by simulation, wave contact included.
        d = _core.derived(p.vector())
        return cls(p["piston_mass_kg"], d["front_area_m2"], d["rear_area_m2"], d["middle_area_m2"],
                   p["return_signal_position_m"], p["max_stroke_m"], p["pump_flow_m3_s"],
                   d["rebound_coefficient"], d["hold_time_s"])


@dataclass(frozen=True)
class Design:
    """The forward calculation's answer (SI)."""

    supply_pressure: float
    return_pressure: float
    switching_time: float
    friction: float
    area_front: float
    area_rear: float
    a1: float
    a2b: float
    a2: float
    rebound_velocity: float
    signal_velocity: float
    switch_position: float
    advance: float  # x_sw - S_R: travel while the valve switches
    peak_return_velocity: float
    stroke: float
    max_stroke: float
    max_return_signal: float  # the largest S_R that keeps the stroke within S_max
    impact_signal_distance: float  # where the stroke signal must open so the valve resets at impact
    impact_velocity: float
    t1: float
    t2: float
    t3: float
    contact_time: float
    period: float
    frequency: float
    energy: float
    power: float
    volume_per_cycle: float
    ideal_flow: float
    k_v: float

    def metrics(self) -> dict:
        """Display units, names as the simulator's metrics where they coincide."""
        return {
            "supply_pressure_MPa": self.supply_pressure / 1e6, "return_pressure_MPa": self.return_pressure / 1e6,
            "switching_time_ms": self.switching_time * 1e3, "k_v": self.k_v, "friction_N": self.friction,
            "return_acceleration_m_s2": self.a1, "braking_deceleration_m_s2": self.a2b, "impact_acceleration_m_s2": self.a2,
            "return_acceleration_time_ms": self.t1 * 1e3, "braking_time_ms": self.t2 * 1e3, "impact_time_ms": self.t3 * 1e3,
            "contact_time_ms": self.contact_time * 1e3,
            "return_signal_mm": (self.switch_position - self.advance) * 1e3, "switch_position_mm": self.switch_position * 1e3,
            "advance_mm": self.advance * 1e3, "peak_return_velocity_m_s": self.peak_return_velocity,
            "stroke_mm": self.stroke * 1e3, "max_stroke_mm": self.max_stroke * 1e3,
            "max_return_signal_mm": self.max_return_signal * 1e3, "impact_signal_mm": self.impact_signal_distance * 1e3,
            "impact_velocity_m_s": self.impact_velocity, "rebound_velocity_m_s": self.rebound_velocity,
            "impact_energy_J": self.energy, "frequency_Hz": self.frequency, "impact_power_kW": self.power / 1e3,
            "volume_per_cycle_mL": self.volume_per_cycle * 1e6, "ideal_flow_L_min": self.ideal_flow * 6e4,
        }


def _forces(m: Machine, p: float, p0: float, friction: float) -> tuple[float, float, float]:
    f1 = p * m.area_front - p0 * (m.area_rear + m.area_middle) - friction
    f_imp = p * m.area_rear - p0 * (m.area_front - m.area_middle)
    a1, a2b, a2 = f1 / m.mass, (f_imp + friction) / m.mass, (f_imp - friction) / m.mass
    if a1 <= 0:
        raise ParameterError("supply_pressure", p, f"too low to drive the return stroke: p A_f = {p * m.area_front:.4g} N must exceed "
                             f"p0 (A_r + A_m) + F = {p0 * (m.area_rear + m.area_middle) + friction:.4g} N")
    if a2 <= 0:
        raise ParameterError("supply_pressure", p, f"too low to drive the impact stroke: p A_r = {p * m.area_rear:.4g} N must exceed "
                             f"p0 (A_f - A_m) + F = {p0 * (m.area_front - m.area_middle) + friction:.4g} N")
    return a1, a2b, a2


def _kinematics(m: Machine, p, p0, t_v, friction, x_sig, v_b):
    a1, a2b, a2 = _forces(m, p, p0, friction)
    v_sig = math.sqrt(v_b ** 2 + 2 * a1 * x_sig)
    x_sw = x_sig + v_sig * t_v + 0.5 * a1 * t_v ** 2
    v_m = v_sig + a1 * t_v
    stroke = x_sw + v_m ** 2 / (2 * a2b)
    v_i = math.sqrt(2 * a2 * stroke)
    t1 = (v_m - v_b) / a1
    t2 = v_m / a2b
    t3 = v_i / a2
    period = t1 + t2 + t3 + m.contact_time
    return a1, a2b, a2, v_sig, x_sw, v_m, stroke, v_i, t1, t2, t3, period


def _converged(m: Machine, p, p0, t_v0, k_v, friction, x_sig):
    """Stage kinematics at the fixed point of the rebound (v_b = e v_i) and of t_v = k_v T."""
    t_v, v_b = t_v0, 0.0
    for _ in range(200):
        k = _kinematics(m, p, p0, t_v, friction, x_sig, v_b)
        v_b_new = m.rebound * k[7]
        t_v_new = k_v * k[11] if k_v is not None else t_v
        if abs(v_b_new - v_b) < 1e-12 and abs(t_v_new - t_v) < 1e-15:
            break
        v_b, t_v = v_b_new, t_v_new
    return t_v, v_b, _kinematics(m, p, p0, t_v, friction, x_sig, v_b)


def forward(m: Machine, supply_pressure: float, return_pressure: float, switching_time: float | None = DEFAULT_REVERSAL,
            k_v: float | None = None, friction: float = 0.0, return_signal: float | None = None,
            check_stroke: bool = True) -> Design:
    """The blow of machine `m` at constant pressures. Give the switching time, or `k_v` (then
    `t_v = k_v T`, solved with the period)."""
    x_sig = m.return_signal if return_signal is None else return_signal
    p, p0 = supply_pressure, return_pressure
    if (switching_time is None) == (k_v is None):
        raise ParameterError("switching_time", switching_time, "give either the valve switching time or k_v")
    if k_v is not None and not 0 <= k_v < 0.5:
        raise ParameterError("k_v", k_v, "must be in [0, 0.5) (a fraction of the cycle)")
    if switching_time is not None and switching_time < 0:
        raise ParameterError("switching_time", switching_time, "must be >= 0 s")
    t_v0 = switching_time if switching_time is not None else 0.0
    t_v, v_b, k = _converged(m, p, p0, t_v0, k_v, friction, x_sig)
    a1, a2b, a2, v_sig, x_sw, v_m, stroke, v_i, t1, t2, t3, period = k
    limit = max_return_signal(m, p, p0, t_v0, k_v, friction)
    if check_stroke and stroke > m.max_stroke:
        raise ParameterError("return_signal_position_m", f"{x_sig * 1e3:.4g} mm",
                             f"gives a stroke of {stroke * 1e3:.2f} mm beyond S_max = {m.max_stroke * 1e3:.4g} mm: "
                             f"S_R must be at most {limit * 1e3:.2f} mm at {p / 1e6:.4g} MPa")
    f = 1 / period
    energy = 0.5 * m.mass * v_i ** 2
    volume = (m.area_front + m.area_rear) * x_sw
    return Design(p, p0, t_v, friction, m.area_front, m.area_rear, a1, a2b, a2, v_b, v_sig, x_sw, x_sw - x_sig, v_m, stroke,
                  m.max_stroke, limit, v_i * t_v - 0.5 * a2 * t_v ** 2, v_i, t1, t2, t3, m.contact_time, period, f, energy,
                  energy * f, volume, volume * f, t_v * f)


def max_return_signal(m: Machine, p, p0, t_v, k_v, friction) -> float:
    """The largest S_R whose stroke stays within S_max (docs/design.md, "The three-stage model": the stroke limit, with the
    valve delay and the rebound solved at each trial S_R)."""
    from scipy.optimize import brentq

    def excess(x):
        return _converged(m, p, p0, t_v, k_v, friction, x)[2][6] - m.max_stroke

    if excess(0.0) > 0:
        return 0.0
    hi = m.max_stroke
    return brentq(excess, 0.0, hi, xtol=1e-12) if excess(hi) > 0 else hi


def matching_pressure(m: Machine, return_pressure: float, switching_time: float = DEFAULT_REVERSAL, friction=0.0,
                      p_max: float = 100e6) -> float:
    """The supply pressure at which the ideal consumption equals the pump flow. `friction` is a
    force (N) or a function of the supply pressure."""
    from scipy.optimize import brentq

    fr = friction if callable(friction) else (lambda _p: friction)

    def surplus(p):
        return forward(m, p, return_pressure, switching_time, friction=fr(p), check_stroke=False).ideal_flow - m.pump_flow

    def drives(p):
        try:
            _forces(m, p, return_pressure, fr(p))
            return True
        except ParameterError:
            return False

    lo, hi = return_pressure, p_max
    if not drives(hi):
        raise ParameterError("supply_pressure", p_max, "even this pressure cannot drive both strokes against the friction")
    for _ in range(100):  # the lowest pressure that drives both strokes
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if drives(mid) else (mid, hi)
    lo = hi * 1.0001
    if surplus(p_max) < 0:
        raise ParameterError("pump_flow_m3_s", m.pump_flow, f"exceeds the ideal consumption even at {p_max / 1e6:g} MPa: "
                             "the drill cannot take the pump's flow (the relief valve would pass the rest)")
    return brentq(surplus, lo, p_max)


def estimated_friction(p: ParameterSet, supply_pressure: float, return_pressure: float, velocity: float) -> float:
    """A constant friction for the linear theory: the viscous shear of the four fits at `velocity`,
    plus seal and clamping friction with one chamber at supply and one at return pressure."""
    d = _core.derived(p.vector())  # the core's fits and seals
    f = p["friction_coefficient"]
    viscous = sum(d["fit_shear_N_s_m"]) * velocity
    dp = supply_pressure - return_pressure
    # half the lands' projected area sees the pressure difference across them
    clamp = f * p["piston_clamping_coefficient"] * dp * 0.5 * sum(d["fit_clamped_area_m2"])
    seal = f * sum(d["seal_area_m2"]) * (
        p["seal_preload_pressure_Pa"] + p["seal_pressure_coefficient"] * 0.5 * (supply_pressure + return_pressure))
    return viscous + clamp + seal


def classical(p: ParameterSet, supply_pressure: float, return_pressure: float, contact_time: float = 0.0):
    """The textbook model (instantaneous valve, no friction, no rebound): `three_stage.forward`."""
    m = Machine.of(p)
    return three_stage.forward(m.mass, m.area_front, m.area_rear, supply_pressure, return_pressure, m.return_signal,
                               contact_time=contact_time, area_middle=m.area_middle)


@dataclass(frozen=True)
class Proposal:
    """A sized design: areas (rods kept from the base set), pressure, signal positions."""

    area_ratio: float
    area_front: float
    area_rear: float
    front_collar_diameter: float
    rear_collar_diameter: float
    supply_pressure: float
    return_signal: float
    design: Design
    flow_balanced: bool  # consumption equals the pump flow (else the relief passes the surplus)
    params: ParameterSet


def machine_with(m: Machine, base: ParameterSet, a_f: float, a_r: float, x_sig: float) -> tuple[Machine, float, float]:
    d1 = math.sqrt(base["front_rod_diameter_m"] ** 2 + a_f / PI4)
    d3 = math.sqrt(base["rear_rod_diameter_m"] ** 2 + a_r / PI4)
    a_m = PI4 * (d1 ** 2 - d3 ** 2)
    return Machine(m.mass, a_f, a_r, a_m, x_sig, m.max_stroke, m.pump_flow, m.rebound, m.contact_time), d1, d3


def linear_design(base: ParameterSet, m0: Machine, r: float, fix_p: float | None, v_t: float, frequency: float,
                   p0: float, switching_time: float, max_pressure: float) -> "Proposal | str":
    """One design of area ratio `r` for impact velocity `v_t` at `frequency` by the linear theory:
    at the pressure where the ideal consumption equals the pump flow (`fix_p` None) or at
    `fix_p`. The Proposal, or why there is none (a sentence)."""
    from scipy.optimize import least_squares

    alpha, T = 0.4, 1 / frequency - m0.contact_time  # initial guess from the time-fraction form (docs/design.md)
    s_guess = 0.5 * alpha * v_t * T
    p_guess = fix_p or 12e6
    lo, hi = [1e-6, 1e6, 1e-4], [0.05, 200e6, m0.max_stroke]
    x0 = [m0.mass * v_t / (alpha * T) / (p_guess * r), p_guess, (1 - 2 * alpha) / (1 - alpha) ** 2 * s_guess * 0.8]
    x0 = [min(max(x, a * 1.001), b * 0.999) for x, a, b in zip(x0, lo, hi)]  # a start outside the bounds is an error

    def residual(z):
        a_f, x_sig = z[0], z[-1]
        p = fix_p if fix_p is not None else z[1]
        mm, _, _ = machine_with(m0, base, a_f, r * a_f, x_sig)
        try:
            d = forward(mm, p, p0, switching_time, check_stroke=False)
        except ParameterError:
            return [1e3] * len(z)
        out = [d.impact_velocity / v_t - 1, d.frequency / frequency - 1]
        return out + ([d.ideal_flow / m0.pump_flow - 1] if fix_p is None else [])

    if fix_p is None:
        sol = least_squares(residual, x0, bounds=(lo, hi), x_scale=[1e-4, 1e7, 0.01])
        a_f, p, x_sig = sol.x
    else:
        sol = least_squares(residual, [x0[0], x0[2]], bounds=([lo[0], lo[2]], [hi[0], hi[2]]), x_scale=[1e-4, 0.01])
        (a_f, x_sig), p = sol.x, fix_p
    if not sol.cost < 1e-16:
        return "no solution of the linear theory"
    if p > max_pressure * (1 + 1e-9):
        return f"needs {p / 1e6:.1f} MPa"
    return proposal_at(base, m0, r, a_f, x_sig, p, p0, switching_time, max_pressure, fix_p is None)


def proposal_at(base: ParameterSet, m0: Machine, r: float, a_f: float, x_sig: float, p: float, p0: float,
                switching_time: float, max_pressure: float, flow_balanced: bool, linear_limits: bool = True,
                stroke_signal: float | None = None) -> "Proposal | str":
    """The design of front area `a_f`, area ratio `r` and return signal `x_sig`, by the linear
    theory at supply pressure `p`, as a parameter set (collars from the rods and areas, the
    stroke signal where the valve resets at impact, the relief at `max_pressure`); or why it is
    not feasible: not buildable, or (with `linear_limits`) a linear stroke beyond S_max or a
    linear consumption beyond the pump flow. `stroke_signal` keeps the stroke signal where
    given instead of placing it by the linear theory."""
    mm, d1, d3 = machine_with(m0, base, a_f, r * a_f, x_sig)
    try:
        d = forward(mm, p, p0, switching_time, check_stroke=False)
    except ParameterError as e:
        return f"the linear theory cannot drive it ({e.rule})"
    if linear_limits and d.stroke > m0.max_stroke:
        return f"stroke {d.stroke * 1e3:.1f} mm beyond S_max"
    if linear_limits and d.ideal_flow > m0.pump_flow * (1 + 1e-6):
        return f"needs {d.ideal_flow * 6e4:.0f} L/min, more than the pump's {m0.pump_flow * 6e4:.0f}"
    changes = {"front_collar_diameter_m": d1, "rear_collar_diameter_m": d3, "return_signal_position_m": x_sig}
    if stroke_signal is not None:
        changes["stroke_signal_position_m"] = stroke_signal
    elif 0 < d.impact_signal_distance < x_sig - base["signal_hole_diameter_m"] - base["signal_overlap_m"]:
        changes["stroke_signal_position_m"] = d.impact_signal_distance
    if base["relief_pressure_Pa"] != max_pressure:
        changes["relief_pressure_Pa"] = max_pressure  # the pressure limit is the relief valve's setting
    try:
        params = base.replace(changes)
    except ParameterError as e:
        return f"the geometry is not buildable ({e})"
    return Proposal(r, a_f, r * a_f, d1, d3, p, x_sig, d, flow_balanced, params)


def target_velocity(base: ParameterSet, frequency: float, energy: float | None, velocity: float | None) -> float:
    """The target impact velocity, after checking the targets."""
    m0 = Machine.of(base)
    if energy is not None and velocity is not None:
        raise ParameterError("target", f"{energy:g} J and {velocity:g} m/s", "give the impact energy or the impact velocity, not both")
    if energy is None and velocity is None:
        raise ParameterError("target", None, "give the impact energy or the impact velocity")
    for name, value in (("energy", energy), ("velocity", velocity), ("frequency", frequency)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ParameterError(name, value, "must be a positive finite number")
    if 1 / frequency <= m0.contact_time:
        raise ParameterError("frequency", frequency, f"leaves no time for a stroke: the blow alone lasts {m0.contact_time * 1e3:.2f} ms")
    return velocity if velocity is not None else math.sqrt(2 * energy / m0.mass)


def size(base: ParameterSet, frequency: float, energy: float | None = None, velocity: float | None = None,
         max_pressure: float = 20e6, return_pressure: float | None = None, switching_time: float = DEFAULT_REVERSAL,
         ratios=(0.9, 1.0, 1.1, 1.2, 1.35, 1.5)) -> list[Proposal]:
    """Designs that deliver the target blow (energy or velocity) at `frequency` by the linear
    theory, with the base set's piston mass, rods, pump flow and switching time. For each
    rear/front area ratio two designs when both are feasible: the one whose ideal consumption
    equals the pump flow (the lowest pressure), and the one at `max_pressure` (smaller areas; the
    relief valve, set there, passes the surplus). Feasible: pressure at most `max_pressure`,
    stroke within S_max, consumption at most the pump flow, a buildable geometry. Not checked
    against the simulator: `sizing.size_checked` does that."""
    m0 = Machine.of(base)
    v_t = target_velocity(base, frequency, energy, velocity)
    p0 = base["lp_precharge_Pa"] if return_pressure is None else return_pressure
    proposals, reasons = [], []
    for r in ratios:
        for fix_p in (None, max_pressure):
            label = f"A_r/A_f = {r:g}" + (" at the pressure limit" if fix_p else " with the pump flow used")
            q = linear_design(base, m0, r, fix_p, v_t, frequency, p0, switching_time, max_pressure)
            if isinstance(q, str):
                reasons.append(f"{label}: {q}")
                continue
            if any(abs(o.supply_pressure - q.supply_pressure) < 1e3 and o.area_ratio == r for o in proposals):
                continue  # the flow-balanced design sits at the limit already
            proposals.append(q)
    if not proposals:
        raise ParameterError("targets", f"{v_t:.3g} m/s at {frequency:g} Hz", "no feasible design: " + "; ".join(reasons))
    return proposals
