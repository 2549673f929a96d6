"""The same equations (rockdrill.verification.numpy_model), the same coordinates, events and
tolerances as the Rust core, integrated by scipy's solve_ivp: the baseline of engine.py."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from rockdrill import _core
from rockdrill.verification import numpy_model as nm

P_REF = 1e6
# solver coordinates as in the core: mm, m/s, mL, L/s, and ln(p_abs / 1 MPa) for the pressures
SCALES = np.zeros(nm.N_STATES)
SCALES[[nm.X, nm.Y]] = 1e-3
SCALES[[nm.V, nm.W]] = 1.0
SCALES[[nm.VH, nm.VL]] = 1e-6
SCALES[[nm.QH, nm.QL, nm.QA, nm.QB]] = 1e-3
PRESSURES = slice(nm.PS, nm.PB + 1)


def to_si(ys):
    y = ys * SCALES
    y[PRESSURES] = np.exp(ys[PRESSURES]) * P_REF - nm.P_ATM
    return y


def to_solver(y):
    ys = np.where(SCALES > 0, y / np.where(SCALES > 0, SCALES, 1.0), 0.0)
    ys[PRESSURES] = np.log((y[PRESSURES] + nm.P_ATM) / P_REF)
    return ys


def refuse_unknown_readings(peer: str, readings: dict[str, set[str]], params) -> None:
    """Exits with one line if `params` uses a reading (a named choice: a choice parameter's
    option) that the peer does not implement, or a choice parameter it does not know; `readings`
    maps each choice parameter the peer knows to the options it implements."""
    import rockdrill as rd

    for name, spec in rd.specs().items():
        if not spec.options:
            continue
        option = spec.options[int(params[name])]
        if name not in readings:
            raise SystemExit(f"{peer}: the parameter set chooses {name} = {option}, a choice the peer does not know "
                             f"(it implements {', '.join(f'{k} = {sorted(v)}' for k, v in sorted(readings.items()))})")
        if option not in readings[name]:
            raise SystemExit(f"{peer}: the parameter set uses {name} = {option}, a reading the peer does not implement "
                             f"(it implements {', '.join(sorted(readings[name]))})")


# the largest relative difference to the NumPy model's equations a peer may show (the tests hold
# the core to the same, tests/test_reference_rhs.py); beyond it the benchmark refuses the peer
EQUATIONS_TOLERANCE = 1e-9
# the passage bores in parallel the check takes besides the set's own count
PARALLEL_BORES = 3


def reading_combinations(values, readings: dict[str, set[str]]) -> list[dict]:
    """Every combination of the options a peer implements of each choice parameter (the contact
    model aside: the hybrid driver, not the equations, sees it), those with passages both with the
    set's passage count and with PARALLEL_BORES: the readings a transcription is checked in."""
    choices = sorted(k for k in readings if k != "contact_model")
    out = []
    for options in itertools.product(*(sorted(readings[k]) for k in choices)):
        combination = dict(zip(choices, options))
        out.append(combination)
        if combination.get("passage_model", "none") != "none" and values["passage_count"] != PARALLEL_BORES:
            out.append({**combination, "passage_count": PARALLEL_BORES})
    return out


def check_transcription(values, readings: dict[str, set[str]], rates_for, samples: int = 8, seed: int = 0) -> dict:
    """A peer's equations against the NumPy model's in every combination of the readings it
    implements (reading_combinations), `samples` random states each (largest_difference);
    `rates_for(params)` gives the peer's rates(y, free) for a parameter set. Returns the
    largest relative difference, the combination it was found in and how many were checked."""
    worst, where = -1.0, None
    combinations = reading_combinations(values, readings)
    for k, combination in enumerate(combinations):
        drill = values.replace(**combination)
        d = largest_difference(drill, rates_for(drill), samples, seed + k)
        if not math.isnan(worst) and not d <= worst:  # a NaN is the worst of all
            worst, where = d, combination
    return {"largest": worst, "readings": where, "combinations": len(combinations)}


def largest_difference(values, rates, samples: int = 20, seed: int = 0) -> float:
    """Largest relative difference of a peer's `rates(y, free) -> (dy/dt, d ln p/dt)` to the
    NumPy model's at random states near the initial one, in both modes: a transcription's test."""
    pd_ = dict(values)
    y0 = np.array(_core.derived(values.vector())["initial_state"], dtype=float)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        y = y0 * (1 + 0.2 * rng.standard_normal(nm.N_STATES)) + rng.standard_normal(nm.N_STATES) * np.array(
            [5e-3, 2.0, 1e-3, 1.0] + [2e6] * 8 + [1e-5, 1e-3, 1e-5, 1e-3, 1e-3, 1e-3])
        y[nm.X] = abs(y[nm.X]) % values["max_stroke_m"]
        y[nm.Y] = abs(y[nm.Y]) % values["spool_stroke_m"]
        for mode in ("free", "resting"):
            ref, _, ref_dlnp = nm.evaluate_with_log_rates(pd_, y, mode)
            got, got_dlnp = rates(y, mode == "free")
            worst = max(worst, float(np.max(np.abs(got - ref) / np.maximum(np.abs(ref), 1e-12))),
                        float(np.max(np.abs(got_dlnp - ref_dlnp) / np.maximum(np.abs(ref_dlnp), 1e-12))))
    return worst


def tolerances(p, atol):
    a = np.full(nm.N_STATES, atol)
    volume = atol * 1e6 / (p["oil_bulk_modulus_Pa"] / p["acc_screen_volume_m3"])
    a[nm.VH] = a[nm.VL] = volume / 1e-6
    return a


def run(params, duration: float, method: str, rtol: float, atol: float, max_wall: float = 3600.0, compiled: bool = False) -> dict:
    """Integrates the hybrid system with solve_ivp (`method`); returns impacts, timing and step
    counts. `compiled`: the numba right-hand side and Jacobian of numba_model instead of the
    NumPy model's."""
    p = dict(params)
    scaled = SCALES > 0
    if compiled:
        import numba_model

        rhs_p, jac_p = numba_model.compiled(params)

        def make_rhs(free):
            return (lambda _t, s: rhs_p(s, free)), (lambda _t, s: jac_p(s, free))
    else:
        def make_rhs(free):
            mode = "free" if free else "resting"

            def rhs(_t, s):
                dy, _, dlnp = nm.evaluate_with_log_rates(p, to_si(s), mode)
                out = np.empty(nm.N_STATES)
                out[scaled] = dy[scaled] / SCALES[scaled]
                out[PRESSURES] = dlnp
                return out
            return rhs, None

    def segment(free, t, ys, ev, a):
        rhs, jac = make_rhs(free)
        options = {"jac": jac} if jac is not None and method in ("LSODA", "BDF", "Radau") else {}
        sol = solve_ivp(rhs, (t, duration), ys, method=method, rtol=rtol, atol=a, events=[ev], **options)
        event = sol.status == 1
        return {"event": event, "ok": sol.status >= 0, "steps": len(sol.t) - 1, "nfev": sol.nfev,
                "x_max": float(np.max(sol.y[0])) * 1e-3,
                "t_event": float(sol.t_events[0][0]) if event else None, "y_event": sol.y_events[0][0] if event else None}

    return hybrid(params, duration, atol, segment, max_wall)


def hybrid(params, duration: float, atol: float, segment, max_wall: float = 3600.0) -> dict:
    """The hybrid run of every engine: smooth segments between the piston's events (impact,
    release after the hold, lift-off), as in the core. `segment(free, t, ys, event, atol)`
    integrates from t to the first event or `duration` and returns a dict (event, ok, steps,
    nfev, x_max, t_event, y_event; optionally jacobians)."""
    p = dict(params)
    derived = _core.derived(params.vector())
    e_rebound, hold = derived["rebound_coefficient"], derived["hold_time_s"]
    y = np.array(derived["initial_state"], dtype=float)
    mode = "free" if nm.lift_force(p, y) > nm.LIFT_THRESHOLD_N else "resting"
    release, v_b = 0.0, 0.0
    nfev = steps = jacobians = 0
    impacts = []  # (time, velocity, primary)
    beyond = False
    t = 0.0
    ys = to_solver(y)
    a = tolerances(p, atol)
    started = time.perf_counter()
    finished = False

    while t < duration and time.perf_counter() - started < max_wall:
        if mode == "free":
            def ev(_t, s):
                return (s[nm.X] * 1e-3 + 1e-9) * 1e3
            ev.direction = -1
        elif mode == "held":
            def ev(_t, s):
                return (release - _t) * 1e3
            ev.direction = -1
        else:
            def ev(_t, s):
                return (nm.lift_force(p, to_si(s)) - nm.LIFT_THRESHOLD_N) * 1e-3
            ev.direction = 1
        ev.terminal = True
        # what the event is, for a peer that computes it itself (the C peer)
        ev.kind, ev.release = {"free": "impact", "held": "release"}.get(mode, "lift"), release
        seg = segment(mode == "free", t, ys, ev, a)
        nfev += seg["nfev"]
        steps += seg["steps"]
        jacobians += seg.get("jacobians", 0)
        if seg["x_max"] >= p["return_signal_position_m"]:
            beyond = True
        if not seg["event"]:
            finished = seg["ok"]
            break
        t = seg["t_event"]
        y = to_si(np.array(seg["y_event"], dtype=float))
        if mode == "free":
            v_i = max(-y[nm.V], 0.0)
            impacts.append((t, v_i, beyond, seg["x_max"]))
            beyond = False
            y[nm.X] = y[nm.V] = 0.0
            if v_i < p["min_bounce_velocity_m_s"]:
                mode = "free" if nm.lift_force(p, y) > nm.LIFT_THRESHOLD_N else "resting"
            else:
                mode, release, v_b = "held", t + hold, e_rebound * v_i
        elif mode == "held":
            y[nm.X] = 0.0
            y[nm.V] = v_b
            mode = "free" if v_b > 0 else ("free" if nm.lift_force(p, y) > nm.LIFT_THRESHOLD_N else "resting")
        else:
            y[nm.X] = y[nm.V] = 0.0
            mode = "free"
        ys = to_solver(y)
    wall = time.perf_counter() - started
    return {"wall_s": wall, "end_time_s": t if t < duration else duration, "nfev": nfev, "steps": steps,
            "jacobians": jacobians, "impacts": impacts, "finished": finished or t >= duration}


def run_cvode(params, duration: float, rtol: float, atol: float, max_wall: float = 3600.0) -> dict:
    """The hybrid run with SUNDIALS CVODE (BDF, dense LU; scikit-sundae) on the numba right-hand
    side and Jacobian."""
    import numba_model
    from sksundae.cvode import CVODE

    rhs_p, jac_p = numba_model.compiled(params)

    def segment(free, t, ys, ev, a):
        def rhsfn(_t, s, sp):
            sp[:] = rhs_p(s, free)

        def jacfn(_t, s, _sp, JJ):
            JJ[:, :] = jac_p(s, free)

        def eventsfn(_t, s, events):
            events[0] = ev(_t, s)

        eventsfn.terminal = [True]
        eventsfn.direction = [ev.direction]
        solver = CVODE(rhsfn, jacfn=jacfn, eventsfn=eventsfn, num_events=1, method="BDF", rtol=rtol, atol=a,
                       max_num_steps=100_000_000)
        sol = solver.solve(np.array([t, duration]), ys)
        event = sol.t_events is not None and len(sol.t_events) > 0
        return {"event": event, "ok": sol.success, "steps": len(sol.t) - 1, "nfev": sol.nfev,
                "x_max": float(np.max(sol.y[:, 0])) * 1e-3,
                "t_event": float(sol.t_events[0]) if event else None, "y_event": sol.y_events[0] if event else None}

    return hybrid(params, duration, atol, segment, max_wall)


def tail_metrics(times, velocities, n_last: int) -> dict:
    """Mean impact velocity and frequency over the last `n_last` primary blow cycles."""
    times, velocities = np.asarray(times), np.asarray(velocities)
    if len(times) < 3:
        return {"impact_velocity_m_s": math.nan, "frequency_Hz": math.nan, "blows": len(times)}
    k = min(n_last, len(times) - 1)
    intervals = np.diff(times)[-k:]
    return {"impact_velocity_m_s": float(velocities[-k:].mean()), "frequency_Hz": float(1 / intervals.mean()), "blows": k}
