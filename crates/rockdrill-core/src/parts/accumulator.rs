//! Diaphragm gas accumulator on a short line.
//!
//! The state `V` is the oil that has entered since the diaphragm left its oil-side screen (m^3).
//! Along it the diaphragm has three regimes (docs/model/circuit.md, Accumulators):
//!
//! - **Free**, `0 <= V <= V_max = (1 - min_gas_fraction) V0`: the gas is polytropic,
//!   `p = p0 (V0 / (V0 - V))^kappa`, and the oil side carries the gas pressure. Its energy is
//!   `(p V_g - p0 V0) / (kappa - 1)`.
//! - **Seated**, `V < 0`: the diaphragm rests on the screen. The gas cannot follow it past the
//!   screen, so it keeps `p0` in `V0`; the oil drawn out comes from the small volume `V_s` behind
//!   the screen (its holes and the port), a closed pocket of oil. Its pressure follows the law of
//!   every chamber of the model, `dp/dV = beta_e(p) / V_s` with the oil's effective bulk modulus
//!   (`fluid::bulk`: the oil's own, softened by its free air, vanishing like `p_abs` at vacuum).
//!   So it falls from `p0` as stiffly as oil until it nears vacuum, where the air and vapour come
//!   out of the oil and a cavity opens behind the screen: the pressure then approaches vacuum
//!   without ever reaching it, and the cavity refills when oil flows back. (A pocket that only
//!   subtracted `k |V|` from the gas pressure went on falling without a floor, to -10.7 MPa
//!   gauge on the reference drill.)
//! - **Fully stretched**, `V > V_max`: the diaphragm lies on its stop, so the gas keeps its
//!   smallest volume and the pressure it had there; more oil compresses the oil the accumulator
//!   holds (`V_max + V_s`) by the same chamber law. (The free law leaves out the compliance of
//!   that oil, small beside the gas's as long as the gas volume is not tiny.)
//!
//! For a pocket of volume `V_p` the chamber law integrates to the volume taken in as an explicit
//! function of the absolute pressure `q`: `V_in = V_p (F(q) - F(q_ref))` with
//! `F(q) = q / beta + (a / p_c) ln(q / (q + p_c))` and `a = x_a p_atm` (the air of
//! `fluid::bulk`, cavity pressure `p_c`). `F` falls to minus infinity as `q -> 0`: no volume drawn
//! out reaches vacuum. It is inverted by a safeguarded Newton iteration in `ln q` (an algebraic
//! inversion, to round-off). Its potential is in closed form as well:
//! `integral p dV = V_p (H(q) - H(q_ref))`, `H(q) = (q^2/2 - p_atm q) / beta
//! + a ((1 + p_atm/p_c) ln(q + p_c) - (p_atm/p_c) ln q)`, so the energy audit stays exact.
//!
//! Each contact engages over its first `CONTACT_RAMP_PRESSURE`: the stiffness rises linearly with
//! the volume from the gas's (`kappa p / V_g`) to the pocket's, so `p(V)` is C1 (the Newton
//! iterations see no kink): the diaphragm settles onto its screen or stop over a small volume.
//! The contacts are critically damped against the line's inertance, `2 sqrt(k I)` (the diaphragm
//! closing the port), so the oil column does not ring on them. The line to the accumulator is a
//! [`super::line::Line`].

use crate::fluid::bulk::{effective_bulk_modulus, MIN_AIR, P_CAVITY};
use crate::fluid::{Oil, P_ATM};
use crate::real::{step01, Real};

/// Pressure over which a contact's stiffness ramps to its full value (Pa).
pub const CONTACT_RAMP_PRESSURE: f64 = 1e5;

/// A closed volume of oil compressed or expanded from a reference absolute pressure by the
/// chambers' law (see the module's text).
#[derive(Debug, Clone, Copy)]
pub struct OilPocket {
    pub volume: f64,
    inv_beta: f64,
    /// `x_a p_atm` (Pa): the free air of `fluid::bulk`, at least its trace.
    air: f64,
    /// Absolute pressure at the reference (Pa).
    pub q_ref: f64,
    f_ref: f64,
    h_ref: f64,
}

impl OilPocket {
    pub fn new(volume: f64, oil: &Oil, q_ref: f64) -> Self {
        let mut pocket = OilPocket { volume, inv_beta: 1.0 / oil.bulk_modulus, air: oil.air_fraction.max(MIN_AIR) * P_ATM, q_ref,
                                     f_ref: 0.0, h_ref: 0.0 };
        pocket.f_ref = pocket.f(q_ref.ln());
        pocket.h_ref = pocket.h(q_ref.ln());
        pocket
    }

    /// `ln(q + p_c)` at `u = ln q`, accurate at both ends.
    fn ln_q_plus_pc(u: f64) -> f64 {
        let ln_pc = P_CAVITY.ln();
        if u > ln_pc { u + (P_CAVITY * (-u).exp()).ln_1p() } else { ln_pc + (u - ln_pc).exp().ln_1p() }
    }

    /// `F` at `u = ln q` (m^3 per m^3 of pocket).
    fn f(&self, u: f64) -> f64 {
        u.exp() * self.inv_beta + self.air / P_CAVITY * (u - Self::ln_q_plus_pc(u))
    }

    /// `H` at `u = ln q` (J per m^3 of pocket).
    fn h(&self, u: f64) -> f64 {
        let q = u.exp();
        let r = P_ATM / P_CAVITY;
        (0.5 * q * q - P_ATM * q) * self.inv_beta + self.air * ((1.0 + r) * Self::ln_q_plus_pc(u) - r * u)
    }

    /// `q dF/dq = q / beta + a / (q + p_c)`, the chambers' `p_abs / beta_e`.
    fn capacity(&self, q: f64) -> f64 {
        q * self.inv_beta + self.air / (q + P_CAVITY)
    }

    /// `ln q` once the pocket has taken in `inflow` (m^3; negative: drawn out).
    pub fn log_pressure(&self, inflow: f64) -> f64 {
        let t = self.f_ref + inflow / self.volume;
        let (b, a) = (1.0 / self.inv_beta, self.air);
        // bounds: q/beta - a/q <= F(q) <= q/beta + (a/p_c) ln(q/p_c)
        let root = (t * t + 4.0 * a * self.inv_beta).sqrt();
        let q_hi = if t >= 0.0 { 0.5 * b * (t + root) } else { 2.0 * a / (root - t) };
        let mut hi = q_hi.ln();
        let mut lo = P_CAVITY.ln() + (t - q_hi * self.inv_beta) * P_CAVITY / a;
        if t > 0.0 {
            lo = lo.max((b * t).ln());
        }
        lo = lo.min(hi);
        let mut u = hi;
        for _ in 0..200 {
            let r = self.f(u) - t;
            if r == 0.0 {
                break;
            }
            if r > 0.0 { hi = u } else { lo = u }
            let step = r / self.capacity(u.exp());
            if step.abs() <= 4.0 * f64::EPSILON * (1.0 + u.abs()) {
                return u - step;
            }
            // Newton's step, or halving the bracket where it would leave it
            u = if u - step > lo && u - step < hi { u - step } else { 0.5 * (lo + hi) };
        }
        u
    }

    /// Gauge pressure and its slope `dp/d(inflow)` (Pa/m^3) once the pocket has taken in `inflow`.
    pub fn pressure_and_stiffness(&self, inflow: f64) -> (f64, f64) {
        let q = self.log_pressure(inflow).exp();
        // dq/dV = q (q + p_c) / (V_p (q (q + p_c) / beta + a)): finite, and 0 at vacuum
        let s = q * (q + P_CAVITY);
        (q - P_ATM, s / (self.volume * (s * self.inv_beta + self.air)))
    }

    /// `integral p dV` (J) from the reference to `inflow`.
    pub fn energy(&self, inflow: f64) -> f64 {
        self.volume * (self.h(self.log_pressure(inflow)) - self.h_ref)
    }
}

/// The diaphragm on its screen (`direction` -1: the pressure falls as oil leaves) or on its
/// full-stretch stop (+1), at depth `e >= 0` (m^3) past the contact's start.
#[derive(Debug, Clone, Copy)]
struct Contact {
    direction: f64,
    /// Gauge pressure where the contact starts (the gas pressure there).
    start: f64,
    /// The gas's stiffness there (Pa/m^3), where the ramp starts.
    gas_stiffness: f64,
    /// The pocket's stiffness, where the ramp ends (Pa/m^3).
    stiffness: f64,
    /// Depth of the ramp (m^3).
    ramp: f64,
    /// The pocket beyond the ramp, from the pressure at its end.
    pocket: OilPocket,
    /// Critical damping against the line, `2 sqrt(k I)` (Pa s/m^3).
    damping: f64,
}

impl Contact {
    fn new(direction: f64, start: f64, gas_stiffness: f64, pocket_volume: f64, oil: &Oil, inertance: f64) -> Self {
        // a low pre-charge ramps over half its absolute pressure at most, never to vacuum
        let ramp_pressure = CONTACT_RAMP_PRESSURE.min(0.5 * (start + P_ATM));
        let q_end = start + P_ATM + direction * ramp_pressure;
        let stiffness = effective_bulk_modulus(q_end - P_ATM, oil) / pocket_volume;
        Contact {
            direction, start, gas_stiffness, stiffness,
            ramp: 2.0 * ramp_pressure / (stiffness + gas_stiffness),
            pocket: OilPocket::new(pocket_volume, oil, q_end),
            damping: 2.0 * (stiffness * inertance).sqrt(),
        }
    }

    /// The ramp's pressure change and its integral over the depth, at depth `e <= ramp`.
    fn ramp_law(&self, e: f64) -> (f64, f64, f64) {
        let (g, k, dc) = (self.gas_stiffness, self.stiffness, self.ramp);
        let dp = g * e + (k - g) * e * e / (2.0 * dc);
        let slope = g + (k - g) * e / dc;
        let integral = g * e * e / 2.0 + (k - g) * e * e * e / (6.0 * dc);
        (dp, slope, integral)
    }

    /// Gauge pressure and `dp/de` at depth `e`.
    fn pressure_and_slope(&self, e: f64) -> (f64, f64) {
        if e <= self.ramp {
            let (dp, slope, _) = self.ramp_law(e);
            (self.start + self.direction * dp, self.direction * slope)
        } else {
            let (p, k) = self.pocket.pressure_and_stiffness(self.direction * (e - self.ramp));
            (p, self.direction * k)
        }
    }

    /// `integral p dV` (J) from the contact's start to depth `e`.
    fn energy(&self, e: f64) -> f64 {
        let ramp = |e: f64| self.direction * (self.start * e + self.direction * self.ramp_law(e).2);
        if e <= self.ramp {
            ramp(e)
        } else {
            ramp(self.ramp) + self.pocket.energy(self.direction * (e - self.ramp))
        }
    }

    /// The pressure at depth `depth` as a `T`: the value and its first derivative (the contact
    /// is solved in f64; a dual number carries `dp/de` times its own derivative).
    #[inline]
    fn pressure<T: Real>(&self, depth: T) -> T {
        let e = depth.re();
        let (p, slope) = self.pressure_and_slope(e);
        (depth - e) * slope + p
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Accumulator {
    pub precharge: f64,
    pub volume: f64,
    pub kappa: f64,
    /// Oil volume at which the gas reaches its smallest volume.
    pub max_oil: f64,
    /// Stiffness of the oil behind the seated diaphragm, `beta_e / V_s` (Pa/m^3).
    pub screen_stiffness: f64,
    seated: Contact,
    stretched: Contact,
}

impl Accumulator {
    /// `screen_volume`: the oil behind the seated diaphragm (m^3); `inertance`: its line's (kg/m^4).
    pub fn new(precharge: f64, volume: f64, kappa: f64, min_gas_fraction: f64, screen_volume: f64, oil: &Oil, inertance: f64) -> Self {
        let max_oil = volume * (1.0 - min_gas_fraction);
        let min_gas = volume - max_oil;
        let full = precharge * (volume / min_gas).powf(kappa);
        let seated = Contact::new(-1.0, precharge, kappa * precharge / volume, screen_volume, oil, inertance);
        let stretched = Contact::new(1.0, full, kappa * full / min_gas, max_oil + screen_volume, oil, inertance);
        Accumulator { precharge, volume, kappa, max_oil, screen_stiffness: seated.stiffness, seated, stretched }
    }

    /// Critical damping of the contacts against the line (Pa s/m^3), rising with their ramps.
    #[inline]
    pub fn contact_damping<T: Real>(&self, oil: T) -> T {
        step01(-oil, self.seated.ramp) * self.seated.damping + step01(oil - self.max_oil, self.stretched.ramp) * self.stretched.damping
    }

    /// Gas pressure while the diaphragm is free (`0 <= oil <= max_oil`).
    #[inline]
    fn gas_pressure<T: Real>(&self, oil: T) -> T {
        ((-oil + self.volume) * (1.0 / self.volume)).powf(-self.kappa) * self.precharge
    }

    /// Oil-side pressure (Pa, gauge) at stored oil volume `oil` (m^3).
    #[inline]
    pub fn pressure<T: Real>(&self, oil: T) -> T {
        if oil < 0.0 {
            self.seated.pressure(-oil)
        } else if oil > self.max_oil {
            self.stretched.pressure(oil - self.max_oil)
        } else {
            self.gas_pressure(oil)
        }
    }

    /// Absolute gas pressure (Pa): the gas holds its pre-charge on the screen and its
    /// full-stretch pressure beyond.
    pub fn gas_pressure_abs(&self, oil: f64) -> f64 {
        self.gas_pressure(oil.clamp(0.0, self.max_oil)) + P_ATM
    }

    /// Stored energy (J) relative to the pre-charged, empty accumulator: `integral p dV`.
    pub fn potential(&self, oil: f64) -> f64 {
        let gas = |v: f64| {
            let p: f64 = self.gas_pressure(v);
            (p * (self.volume - v) - self.precharge * self.volume) / (self.kappa - 1.0)
        };
        if oil < 0.0 {
            self.seated.energy(-oil)
        } else if oil > self.max_oil {
            gas(self.max_oil) + self.stretched.energy(oil - self.max_oil)
        } else {
            gas(oil)
        }
    }

    /// Oil volume at which the oil-side pressure equals `p` (the initial condition).
    pub fn oil_at_pressure(&self, p: f64) -> f64 {
        // the pressure is monotonic in the oil volume: bisect
        let (mut lo, mut hi) = (-self.volume, self.max_oil + 0.05 * (self.volume - self.max_oil));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.pressure(mid) < p { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
#[path = "accumulator_tests.rs"]
mod tests;
