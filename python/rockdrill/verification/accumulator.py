"""The diaphragm accumulator of the independent reference, written from the equations as
docs/model/circuit.md states them, not from the Rust code.

Free diaphragm (0 <= V <= V_max): polytropic gas, p = p0 (V0 / (V0 - V))^kappa.
Seated (V < 0): the gas keeps p0 in V0; the oil leaves the pocket V_s behind the screen, which
obeys the chambers' law dV = V_s (1/beta_e(q)) dq with the effective bulk modulus of
`bulk_capacity` (oil, free air, vanishing at vacuum): q never reaches 0 absolute.
Fully stretched (V > V_max): the gas keeps V0 - V_max at its pressure there; the oil in the
accumulator (V_max + V_s) is compressed by the same law.
Each contact's stiffness rises linearly from the gas's to the pocket's over its first
CONTACT_RAMP_PRESSURE (at most half the absolute pressure where it starts); beyond the ramp the
pocket's pressure is found from its volume law with scipy's brentq."""

from __future__ import annotations

import math

from scipy.optimize import brentq

from .. import _core

P_ATM = 101_325.0
CONTACT_RAMP_PRESSURE = _core.constants()["contact_ramp_pressure_Pa"]  # the core's contact ramp (Pa)


class Pocket:
    """A closed oil volume `volume` at absolute pressure `q_ref` when it has taken in nothing."""

    def __init__(self, volume, q_ref, beta, air, p_cavity):
        self.volume, self.q_ref, self.beta, self.air, self.pc = volume, q_ref, beta, air, p_cavity

    def taken_in(self, u):
        """Oil taken in (m^3) to reach q = exp(u): V int_{q_ref}^{q} (1/beta + air / (s (s + p_c))) ds."""
        q = math.exp(u)
        log_ratio = u - math.log(q + self.pc) - (math.log(self.q_ref) - math.log(self.q_ref + self.pc))
        return self.volume * ((q - self.q_ref) / self.beta + self.air / self.pc * log_ratio)

    def pressure(self, inflow):
        """Gauge pressure once `inflow` (m^3) has been taken in."""
        def miss(u):
            return self.taken_in(u) - inflow

        u0 = math.log(self.q_ref)
        lo, hi, step = u0 - 1.0, u0 + 1.0, 1.0
        while miss(hi) < 0:
            step *= 2
            hi = u0 + step
        step = 1.0
        while miss(lo) > 0:
            step *= 2
            lo = u0 - step
        u = brentq(miss, lo, hi, xtol=1e-14, rtol=1e-15, maxiter=500)
        return math.exp(u) - P_ATM


class Contact:
    """The screen (direction -1) or the stop (+1): pressure at depth e >= 0 past its start."""

    def __init__(self, direction, start, gas_stiffness, pocket_volume, beta, air, p_cavity, inertance):
        ramp_pressure = min(CONTACT_RAMP_PRESSURE, 0.5 * (start + P_ATM))
        q_end = start + P_ATM + direction * ramp_pressure
        compliance = 1 / beta + air / (q_end * (q_end + p_cavity))  # 1 / beta_e at the ramp's end
        self.k = 1 / (compliance * pocket_volume)
        self.g, self.direction, self.start = gas_stiffness, direction, start
        self.ramp = 2 * ramp_pressure / (self.k + gas_stiffness)
        self.pocket = Pocket(pocket_volume, q_end, beta, air, p_cavity)
        self.damping = 2 * math.sqrt(self.k * inertance)

    def pressure(self, e):
        if e <= self.ramp:
            return self.start + self.direction * (self.g * e + (self.k - self.g) * e * e / (2 * self.ramp))
        return self.pocket.pressure(self.direction * (e - self.ramp))


class Accumulator:
    def __init__(self, p0, v0, kappa, min_frac, screen_volume, beta, air, p_cavity, inertance):
        self.p0, self.v0, self.kappa = p0, v0, kappa
        self.vmax = v0 * (1 - min_frac)
        gas_min = v0 - self.vmax
        p_full = p0 * (v0 / gas_min) ** kappa
        self.screen = Contact(-1, p0, kappa * p0 / v0, screen_volume, beta, air, p_cavity, inertance)
        self.stop = Contact(1, p_full, kappa * p_full / gas_min, self.vmax + screen_volume, beta, air, p_cavity, inertance)

    def pressure(self, oil):
        if oil < 0:
            return self.screen.pressure(-oil)
        if oil > self.vmax:
            return self.stop.pressure(oil - self.vmax)
        return self.p0 * (self.v0 / (self.v0 - oil)) ** self.kappa

    def damping(self, oil):
        """The contacts' critical damping against the line (Pa s/m^3), rising over their ramps."""
        return step01(-oil, self.screen.ramp) * self.screen.damping + step01(oil - self.vmax, self.stop.ramp) * self.stop.damping


def step01(x, width):
    if x <= 0:
        return 0.0
    if x >= width:
        return 1.0
    s = x / width
    return s * s * (3.0 - 2.0 * s)
