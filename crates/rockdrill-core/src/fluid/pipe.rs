//! Friction in a round bore, laminar to turbulent in one formula.
//!
//! Churchill (1977), "Friction-factor equation spans all fluid-flow regimes", Chem. Eng. 84(24):
//!   f_D = 8 [ (8/Re)^12 + (A + B)^(-3/2) ]^(1/12),
//!   A = [ -2.457 ln( (7/Re)^0.9 + 0.27 k/d ) ]^16,  B = (37530/Re)^16,
//! the Darcy factor of a pipe of relative roughness k/d at Reynolds number Re: 64/Re in laminar
//! flow, the Colebrook curve in turbulent flow, a smooth bridge between (about Re 2000-4000).
//! Written here as the ratio to the laminar factor, `f_D Re / 64 = [1 + (Re/8)^12 (A + B)^(-3/2)]^(1/12)`,
//! which is exactly 1 in creeping flow, so that the pressure drop
//! `f_D (l/d) rho u^2 / 2 = (32 mu l / d^2) u (f_D Re / 64)` is smooth through zero flow.

use crate::real::{c, Real};

/// Below this Reynolds number `f_D Re / 64` is 1 to within 1e-12 (the turbulent branch's
/// weight is `(Re/8)^12 B^(-3/2) < 1e-24`), and it is taken as 1: the log and powers of the
/// formula are then never evaluated at zero flow.
const LAMINAR_BELOW: f64 = 500.0;

/// `f_D Re / 64`: Churchill's Darcy factor over the laminar one, at Reynolds number `re` >= 0.
#[inline]
pub fn laminar_ratio<T: Real>(re: T, relative_roughness: f64) -> T {
    if re < LAMINAR_BELOW {
        return c(1.0);
    }
    let a = (((re * (1.0 / 7.0)).powf(-0.9) + 0.27 * relative_roughness).ln() * -2.457).powi(16);
    let b = (re * (1.0 / 37530.0)).powi(-16);
    ((re * 0.125).powi(12) * (a + b).powf(-1.5) + 1.0).powf(1.0 / 12.0)
}

/// Churchill's Darcy friction factor at `re` > 0.
pub fn darcy_factor(re: f64, relative_roughness: f64) -> f64 {
    64.0 / re * laminar_ratio(re, relative_roughness)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laminar_and_turbulent_limits() {
        // laminar: 64/Re
        assert!((darcy_factor(1000.0, 0.0) * 1000.0 / 64.0 - 1.0).abs() < 1e-9);
        // smooth pipe, turbulent: Blasius 0.316 Re^-0.25 at Re = 1e4 (0.0316) and 2e4 (0.0266);
        // Churchill follows Colebrook-White (Prandtl-Karman) within about 2 % there
        for (re, blasius) in [(1e4, 0.3164 / 1e4_f64.powf(0.25)), (2e4, 0.3164 / 2e4_f64.powf(0.25))] {
            assert!((darcy_factor(re, 0.0) / blasius - 1.0).abs() < 0.03, "{re}: {}", darcy_factor(re, 0.0));
        }
        // Colebrook-White at Re = 1e5, k/d = 1e-3: f = 0.02218 (solved by hand iteration of
        // 1/sqrt(f) = -2 log10(k/(3.7 d) + 2.51/(Re sqrt(f))))
        assert!((darcy_factor(1e5, 1e-3) / 0.02218 - 1.0).abs() < 0.01, "{}", darcy_factor(1e5, 1e-3));
        // fully rough: von Karman 1/sqrt(f) = -2 log10(k/(3.7 d)) at k/d = 0.01: f = 0.03790
        assert!((darcy_factor(1e8, 0.01) / 0.03790 - 1.0).abs() < 0.01, "{}", darcy_factor(1e8, 0.01));
    }

    #[test]
    fn smooth_through_the_laminar_cutoff() {
        let below = laminar_ratio(LAMINAR_BELOW * (1.0 - 1e-12), 1e-3);
        let above = laminar_ratio(LAMINAR_BELOW, 1e-3);
        assert!(below == 1.0 && (above - 1.0).abs() < 1e-12, "{above}");
    }
}
