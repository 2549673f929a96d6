//! A short hydraulic line (an accumulator's connection, the drilled passages from the valve to
//! the piston chambers): `n` equal bores of diameter d and length l in parallel, a column of oil
//! with inertance `rho l / (n A)` whose flow Q is a state, and a pressure loss, so that
//! `I dQ/dt = p_in - p_out - loss(Q)`.
//!
//! The loss is one of three laws ([`FlowLaw`]); each bore carries `Q/n` at mean velocity `u`:
//! * **constant**: `(Lambda l/d + zeta) rho u|u|/2 + 128 mu l (Q/n) / (pi d^4)`, a fixed Darcy
//!   factor Lambda and minor loss zeta plus the laminar (Hagen-Poiseuille) drop;
//! * **churchill**: `(32 mu l / d^2) u (f_D Re/64) + zeta rho u|u|/2`, the Darcy factor of
//!   Churchill (1977) from the Reynolds number `|u| d / nu` and the wall roughness
//!   ([`crate::fluid::pipe`]), laminar to turbulent, plus the minor loss;
//! * **laminar**: `128 mu l (Q/n) / (pi d^4)` alone, the textbook slender-hole law (a hole with
//!   l/d > 4 in laminar flow) with no minor loss.

use crate::fluid::pipe::laminar_ratio;
use crate::real::Real;
use std::f64::consts::PI;

/// How a line loses pressure with its flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlowLaw {
    /// `dp = turbulent Q|Q| + laminar Q`.
    Constant { turbulent: f64, laminar: f64 },
    /// `dp = laminar Q phi(Re) + minor Q|Q|`, `Re = reynolds |Q|`.
    Churchill { laminar: f64, minor: f64, reynolds: f64, relative_roughness: f64 },
    /// `dp = laminar Q`.
    Laminar { laminar: f64 },
}

#[derive(Debug, Clone, Copy)]
pub struct Line {
    /// Flow area of all the bores together (m^2).
    pub area: f64,
    pub inertance: f64,
    pub law: FlowLaw,
}

/// The geometry and oil of a line, from which each law's coefficients follow.
#[derive(Debug, Clone, Copy)]
pub struct Bores {
    pub diameter: f64,
    pub length: f64,
    pub count: f64,
    pub density: f64,
    pub viscosity: f64,
}

impl Bores {
    fn bore_area(&self) -> f64 {
        PI / 4.0 * self.diameter * self.diameter
    }

    /// Hagen-Poiseuille resistance of the bores in parallel (Pa s/m^3).
    fn laminar(&self) -> f64 {
        128.0 * self.viscosity * self.length / (PI * self.diameter.powi(4) * self.count)
    }

    /// `rho / (2 (n A)^2)`: a loss coefficient of 1 as a pressure per flow squared.
    fn dynamic(&self) -> f64 {
        let a = self.bore_area() * self.count;
        self.density / (2.0 * a * a)
    }

    fn line(&self, law: FlowLaw) -> Line {
        let area = self.bore_area() * self.count;
        Line { area, inertance: self.density * self.length / area, law }
    }

    /// The constant law: fixed Darcy factor and minor loss, plus the laminar drop.
    pub fn constant(&self, friction_factor: f64, minor_loss: f64) -> Line {
        let k = friction_factor * self.length / self.diameter + minor_loss;
        self.line(FlowLaw::Constant { turbulent: k * self.dynamic(), laminar: self.laminar() })
    }

    /// Churchill's Darcy factor over the Reynolds number, plus the minor loss.
    pub fn churchill(&self, roughness: f64, minor_loss: f64) -> Line {
        let reynolds = self.density * self.diameter / (self.viscosity * self.bore_area() * self.count);
        self.line(FlowLaw::Churchill {
            laminar: self.laminar(), minor: minor_loss * self.dynamic(), reynolds, relative_roughness: roughness / self.diameter,
        })
    }

    /// The slender-hole law alone.
    pub fn laminar_only(&self) -> Line {
        self.line(FlowLaw::Laminar { laminar: self.laminar() })
    }
}

impl Line {
    /// Pressure lost (Pa) at flow `q` (m^3/s, all bores together).
    #[inline]
    pub fn loss<T: Real>(&self, q: T) -> T {
        match self.law {
            FlowLaw::Constant { turbulent, laminar } => q * q.abs() * turbulent + q * laminar,
            FlowLaw::Churchill { laminar, minor, reynolds, relative_roughness } => {
                q * laminar * laminar_ratio(q.abs() * reynolds, relative_roughness) + q * q.abs() * minor
            }
            FlowLaw::Laminar { laminar } => q * laminar,
        }
    }

    /// The flow (m^3/s) whose loss is `dp`: the loss law solved for the flow (a resistive
    /// passage, without inertance). The loss is odd and increasing in the flow, so a safeguarded
    /// Newton iteration on the magnitude converges from the laminar bound `|dp| / r` (each law
    /// loses at least its laminar drop); the result is then carried to `dp`'s own number type by
    /// one linearisation, `q* + (dp - loss(q*)) / loss'(q*)`, which is exact in value and first
    /// derivative (the implicit function theorem).
    #[inline]
    pub fn flow<T: Real>(&self, dp: T) -> T {
        let target = dp.re().abs();
        let (mut lo, mut hi) = (0.0, target / self.laminar_resistance());
        let mut q = hi;
        for _ in 0..60 {
            let g = crate::real::Dual64::new(q, 1.0);
            let l = self.loss(g);
            let (residual, slope) = (l.re - target, l.eps);
            if residual > 0.0 { hi = q } else { lo = q }
            if residual.abs() <= 1e-13 * target.max(1.0) {
                break;
            }
            let next = q - residual / slope;
            q = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        }
        let q = if dp.re() < 0.0 { -q } else { q };
        let at = self.loss(crate::real::Dual64::new(q, 1.0));
        (dp - at.re) * (1.0 / at.eps) + q
    }

    /// The laminar (Hagen-Poiseuille) resistance every law loses at least (Pa s/m^3).
    fn laminar_resistance(&self) -> f64 {
        match self.law {
            FlowLaw::Constant { laminar, .. } | FlowLaw::Churchill { laminar, .. } | FlowLaw::Laminar { laminar } => laminar,
        }
    }

    /// Reynolds number of the flow `q` in one bore (for the record: what regime a law sees).
    pub fn reynolds(bores: &Bores, q: f64) -> f64 {
        (q / bores.count).abs() / bores.bore_area() * bores.diameter * bores.density / bores.viscosity
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::pipe::darcy_factor;
    use crate::real::Dual64;

    /// The paper's passage: d = 10 mm, l = 100 mm, rho 850, mu 0.03893.
    fn passage(count: f64) -> Bores {
        Bores { diameter: 0.01, length: 0.1, count, density: 850.0, viscosity: 0.03893 }
    }

    const Q: f64 = 340.0 / 60_000.0; // the piston's peak flow, 340 L/min

    #[test]
    fn constant_law_paper_numbers() {
        let line = passage(1.0).constant(0.1, 1.0);
        // inertance rho l / A = 850 0.1 / 7.854e-5 = 1.0823e6 kg/m^4
        assert!((line.inertance / 1.0823e6 - 1.0).abs() < 1e-4, "{}", line.inertance);
        // 340 L/min: u = 72.15 m/s, (0.1 * 10 + 1) 850 u^2 / 2 = 4.425 MPa turbulent, plus
        // 128 mu l Q / (pi d^4) = 128 0.03893 0.1 5.667e-3 / (pi 1e-8) = 0.090 MPa laminar
        let u = Q / line.area;
        assert!((u - 72.15).abs() < 0.05, "{u}");
        assert!((line.loss(Q) / 4.515e6 - 1.0).abs() < 0.002, "{}", line.loss(Q));
        assert_eq!(line.loss(-Q), -line.loss(Q));
    }

    #[test]
    fn churchill_law_by_hand() {
        let b = passage(1.0);
        let line = b.churchill(5e-6, 1.0);
        // Re = u d / nu = 72.15 0.01 / 4.58e-5 = 15 754; Churchill f_D = 0.02853 at k/d = 5e-4
        // (the formula evaluated by hand); dp = (f_D l/d + zeta) rho u^2 / 2 = (0.2853 + 1) 2.2124 MPa
        let re = Line::reynolds(&b, Q);
        assert!((re / 15_754.0 - 1.0).abs() < 1e-3, "{re}");
        let f = darcy_factor(re, 5e-4);
        assert!((f / 0.02853 - 1.0).abs() < 2e-3, "{f}");
        let dynamic = 0.5 * 850.0 * 72.15_f64.powi(2);
        assert!((line.loss(Q) / ((f * 10.0 + 1.0) * dynamic) - 1.0).abs() < 2e-3, "{}", line.loss(Q));
        // creeping flow: the Hagen-Poiseuille drop (the minor loss is second order: 4e-7 of it here)
        let q = 1e-10;
        assert!((line.loss(q) / (128.0 * 0.03893 * 0.1 * q / (PI * 1e-8)) - 1.0).abs() < 1e-6);
        assert_eq!(line.loss(-Q), -line.loss(Q));
    }

    #[test]
    fn laminar_law_and_parallel_bores() {
        let one = passage(1.0).laminar_only();
        assert!((one.loss(Q) / 0.0899e6 - 1.0).abs() < 2e-3, "{}", one.loss(Q));
        // two bores: each carries half, so half the laminar drop, a quarter of a turbulent one,
        // and half the inertance
        let two = passage(2.0);
        assert!((two.laminar_only().loss(Q) / one.loss(Q) - 0.5).abs() < 1e-12);
        let (k1, k2) = (passage(1.0).constant(0.1, 1.0), two.constant(0.1, 1.0));
        assert!((k2.inertance / k1.inertance - 0.5).abs() < 1e-12);
        let turbulent = |l: &Line| match l.law { FlowLaw::Constant { turbulent, .. } => turbulent, _ => unreachable!() };
        assert!((turbulent(&k2) / turbulent(&k1) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn the_flow_of_a_pressure_drop_inverts_each_law_with_its_derivative() {
        let b = passage(2.0);
        for line in [b.constant(0.1, 1.0), b.churchill(5e-6, 1.5), b.laminar_only()] {
            for q in [-6e-3_f64, -3e-4, -1e-7, 0.0, 2e-6, 1e-3, 5.7e-3] {
                let dp = line.loss(q);
                let back = line.flow(dp);
                assert!((back - q).abs() <= 1e-10 * q.abs().max(1e-9), "{:?}: {q} -> {dp} -> {back}", line.law);
                // dq/ddp = 1 / loss'(q)
                let d = line.flow(Dual64::new(dp, 1.0));
                let slope = line.loss(Dual64::new(q, 1.0)).eps;
                assert!((d.eps * slope - 1.0).abs() < 1e-9, "{:?} at {q}: {} vs 1/{slope}", line.law, d.eps);
            }
        }
    }

    #[test]
    fn churchill_loss_is_smooth_through_zero_flow() {
        let line = passage(1.0).churchill(5e-6, 1.0);
        for q in [0.0, 1e-9, -1e-9] {
            let d = line.loss(Dual64::new(q, 1.0));
            let laminar = 128.0 * 0.03893 * 0.1 / (PI * 1e-8);
            assert!(d.eps.is_finite() && (d.eps / laminar - 1.0).abs() < 1e-3, "{q}: {}", d.eps);
        }
    }
}
