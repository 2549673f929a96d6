"""The HP accumulator's dynamics, linearised at an operating point (docs/model/circuit.md, "Accumulators"; docs/design.md, "The three-stage model": oil balance).

The accumulator is a gas compliance `C = V_g / (kappa p)` behind a line of inertance
`I = rho l / A` and resistance R (laminar, plus the turbulent loss linearised by harmonic balance
for the line's flow amplitude: `R_t = 8/(3 pi) 2 K Q_amp`). Then

    p_g / p_line = 1 / (I C s^2 + R C s + 1)        natural frequency 1/sqrt(I C), damping R/2 sqrt(C/I)
    p_line / Q_acc = I s + R + 1/(C s)              the accumulator branch's impedance

and the supply node (compliance C_s = V_s/beta) sees the pump and drill flows through
`p_s / Q = 1 / (C_s s + 1 / (I s + R + 1/(C s)))`. The volume needed for a pressure-ripple limit
dp follows from the peak-to-peak excursion dV of the stored oil over a cycle:
`V_g >= kappa p dV / dp`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..errors import ParameterError
from ..params import ParameterSet


@dataclass(frozen=True)
class AccumulatorDynamics:
    pressure: float
    gas_volume: float
    compliance: float
    inertance: float
    resistance: float
    supply_compliance: float
    natural_frequency_Hz: float  # of p_g / p_line
    damping_ratio: float
    supply_resonance_Hz: float  # the supply node's pole pair (branch + node compliance)
    supply_damping_ratio: float

    def gas_response(self, f_hz):
        s = 2j * np.pi * np.asarray(f_hz)
        return 1 / (self.inertance * self.compliance * s ** 2 + self.resistance * self.compliance * s + 1)

    def branch_impedance(self, f_hz):
        s = 2j * np.pi * np.asarray(f_hz)
        return self.inertance * s + self.resistance + 1 / (self.compliance * s)

    def supply_impedance(self, f_hz):
        """p_s / Q in Pa per m^3/s (SI)."""
        s = 2j * np.pi * np.asarray(f_hz)
        return 1 / (self.supply_compliance * s + 1 / self.branch_impedance(f_hz))

    def bode_curves(self, f_hz) -> dict:
        """What the Bode plots show, in their display units: name -> (axis label, complex response)."""
        return {"bode_gas_pressure": ("p_gas / p_line", self.gas_response(f_hz)),
                "bode_supply_impedance": ("p_supply / Q [MPa per L/min]", self.supply_impedance(f_hz) * PA_S_M3_TO_MPA_MIN_L)}


# 1 Pa per (m^3/s) in MPa per (L/min): a flow of 1 L/min is 1/60000 m^3/s and gives Z/60000 Pa
PA_S_M3_TO_MPA_MIN_L = 1e-6 / 6e4


def plot_bode(dyn: AccumulatorDynamics, directory, f_hz=None) -> list:
    """One PNG per response (magnitude and phase), each written whole into the folder (made if
    missing, locked while it is written: `files.locked_output`); the paths written."""
    import matplotlib.pyplot as plt

    from ..files import locked_output, write_figure

    f = np.logspace(0, 4, 400) if f_hz is None else np.asarray(f_hz)
    paths = []
    with locked_output(directory) as folder:
        for name, (label, h) in dyn.bode_curves(f).items():
            fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
            a1.loglog(f, np.abs(h))
            a1.set_ylabel(f"|{label}|")
            a2.semilogx(f, np.degrees(np.angle(h)))
            a2.set_ylabel("phase [deg]")
            a2.set_xlabel("frequency [Hz]")
            for a in (a1, a2):
                a.grid(True, which="both", alpha=0.3)
            fig.tight_layout()
            paths.append(write_figure(fig, folder / f"{name}.png", dpi=100))
            plt.close(fig)
    return paths


def dynamics(p: ParameterSet, pressure: float, flow_amplitude: float = 0.0, node_volume: float | None = None,
             node_conductance: float = 0.0) -> AccumulatorDynamics:
    """Linearised HP accumulator and supply node at line pressure `pressure` (Pa). The node's
    oil volume defaults to the supply volume (add the chambers the valve opens onto it);
    `node_conductance` (m^3/s/Pa) is what leaves the node per Pa (e.g. an open relief valve)."""
    p0, v0, kappa = p["hp_precharge_Pa"], p["hp_volume_m3"], p["gas_polytropic_exponent"]
    if pressure <= p0:
        raise ParameterError("pressure", f"{pressure / 1e6:g} MPa", f"must exceed the HP pre-charge ({p0 / 1e6:g} MPa): below it the diaphragm rests on its screen")
    vg = v0 * (p0 / pressure) ** (1 / kappa)
    c = vg / (kappa * pressure)
    line = _core.derived(p.vector())  # the core's line: dp = turbulent Q|Q| + laminar Q, inertance rho l / A
    inertance, k_turb = line["line_inertance_kg_m4"], line["line_turbulent_Pa_s2_m6"]
    # the turbulent loss linearised by its describing function at the flow amplitude
    r = line["line_laminar_Pa_s_m3"] + 8 / (3 * math.pi) * 2 * k_turb * abs(flow_amplitude)
    wn = 1 / math.sqrt(inertance * c)
    zeta = 0.5 * r * math.sqrt(c / inertance)
    cs = (p["supply_volume_m3"] if node_volume is None else node_volume) / p["oil_bulk_modulus_Pa"]
    g = node_conductance
    # poles of C_s s + G + 1/(I s + R + 1/(C s)) = 0:
    # (C_s s + G)(I C s^2 + R C s + 1) + C s = 0
    roots = np.roots([inertance * c * cs, r * c * cs + g * inertance * c, cs + g * r * c + c, g])
    pair = roots[np.argmax(np.abs(roots.imag))]
    w = abs(pair)
    return AccumulatorDynamics(pressure, vg, c, inertance, r, cs, wn / (2 * math.pi), zeta, w / (2 * math.pi), -pair.real / w)


def required_volume(p: ParameterSet, pressure: float, stored_excursion: float, ripple: float) -> float:
    """Nominal (pre-charge) gas volume that keeps the pressure ripple within `ripple` (Pa) for a
    peak-to-peak stored-oil excursion `stored_excursion` (m^3) at `pressure`."""
    if ripple <= 0:
        raise ParameterError("ripple", ripple, "must be positive")
    kappa, p0 = p["gas_polytropic_exponent"], p["hp_precharge_Pa"]
    vg = kappa * pressure * stored_excursion / ripple
    return vg * (pressure / p0) ** (1 / kappa)


def ripple_with(p: ParameterSet, pressure: float, stored_excursion: float, nominal_volume: float | None = None) -> float:
    """Peak-to-peak pressure ripple (Pa) at `pressure` for a stored-oil excursion, with the
    installed nominal gas volume (or `nominal_volume`): the inverse of `required_volume`."""
    kappa, p0 = p["gas_polytropic_exponent"], p["hp_precharge_Pa"]
    v0 = p["hp_volume_m3"] if nominal_volume is None else nominal_volume
    vg = v0 * (p0 / pressure) ** (1 / kappa)
    return kappa * pressure * stored_excursion / vg


def simulated_ripple(p: ParameterSet, duration: float = 1.5) -> tuple[float, float]:
    """(mean peak-to-peak supply pressure ripple over the steady blows, mean supply pressure),
    both Pa, of the simulator's run of `p` with its installed accumulator."""
    from ..simulation import simulate

    r = simulate(p, duration=duration, output_interval=None, stop_at_steady=True)
    b = r.blows[r.blows.steady] if r.steady else r.blows.tail(8)
    if not len(b):
        raise ParameterError("params", p.name, f"the simulator's run of {duration:g} s holds no blows to read a ripple from")
    return float((b.peak_supply_pressure - b.min_supply_pressure).mean()), r.metrics()["mean_supply_pressure_MPa"] * 1e6


def cycle_excursion(d, pump_flow: float, n: int = 400) -> float:
    """Peak-to-peak of the oil the accumulator must store, `integral (Q_pump - q(t)) dt`, over
    the three-stage cycle of a forward `Design`: q = A_f v in return acceleration, -A_r v in
    return braking (oil pushed back), A_r |v| in the impact stroke, 0 during contact."""
    stages = [
        (d.t1, lambda t: d.area_front * (d.rebound_velocity + d.a1 * t)),
        (d.t2, lambda t: -d.area_rear * (d.peak_return_velocity - d.a2b * t)),
        (d.t3, lambda t: d.area_rear * d.a2 * t),
        (d.contact_time, lambda t: 0.0 * t),
    ]
    stored, level = [0.0], 0.0
    for duration, q in stages:
        if duration <= 0:
            continue
        t = np.linspace(0.0, duration, n)
        inflow = pump_flow - q(t)
        cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (inflow[1:] + inflow[:-1]) * np.diff(t))])
        stored.extend(level + cumulative[1:])
        level += cumulative[-1]
    stored = np.array(stored)
    return float(stored.max() - stored.min())
