//! The bit on the rock: a bilinear force-penetration law and the boundary it makes at the end
//! of the drill steel, with an optional lumped bit mass.
//!
//! The law (Lundberg 1973; docs/model/blow.md, "The laws of the waves"): loading slope `K` on first loading (`u >= u_max`),
//! unloading and reloading slope `gamma K` below the deepest penetration `u_max` (`gamma >= 1`;
//! `gamma = inf` is rigid unloading), no tension:
//! `R = K u` if `u >= u_max`, else `R = max(0, K u_max - gamma K (u_max - u))`.
//!
//! The boundary: incoming wave `a` in the last cell (impedance `Z`), bit mass `m` (0 for none),
//! penetration `u`, bit velocity `v`. The bar's end force over the step is `F = 2 a - Z vbar`
//! (`vbar` the bit's mean velocity over the step), the bit obeys `m dv/dt = F - Fr` with `Fr`
//! the rock's force over the step. The bit is taken with the trapezoidal rule,
//! `vbar = (u' - u)/dt = (v + v')/2`, `m (v' - v)/dt = 2 a - Z vbar - Fr`, solved exactly for `u'`
//! each step (piecewise linear and increasing in `u'`: the root's piece is found from the
//! breakpoints). While the rock loads, `Fr = (R + K u')/2` (trapezoidal: second order). While it
//! unloads or the bit lifts off, `Fr = R(u')`, the force at the step's end: an unloading faster
//! than a step (`gamma K dt / Z` large, or `gamma = inf`) is then a drop of the force at the
//! step's start that does no work, where the trapezoid would return a spurious `R^2 dt / (4 Z)`
//! (it would show as a first-order error of the rock energy) and ring. Then `b = F - a`.
//! Energy: the bar loses exactly `F (u' - u)`, which is the bit's kinetic energy change plus the
//! work on the rock `Fr (u' - u)`.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RockLaw {
    pub stiffness_N_m: f64,
    /// gamma >= 1; infinity: no elastic recovery.
    pub unloading_factor: f64,
}

impl RockLaw {
    /// Force at penetration `u` below the deepest penetration `u_max` (or at it).
    pub fn force(&self, u: f64, u_max: f64) -> f64 {
        let k = self.stiffness_N_m;
        if u >= u_max {
            k * u
        } else if self.unloading_factor.is_infinite() {
            0.0
        } else {
            (k * u_max - self.unloading_factor * k * (u_max - u)).max(0.0)
        }
    }

    /// Elastic energy the rock gives back when it unloads from force `r` (J).
    pub fn recoverable_energy(&self, r: f64) -> f64 {
        if self.unloading_factor.is_infinite() { 0.0 } else { r * r / (2.0 * self.unloading_factor * self.stiffness_N_m) }
    }

    /// Penetration left once the force is gone, after reaching `u_max`.
    pub fn permanent(&self, u_max: f64) -> f64 {
        u_max * (1.0 - 1.0 / self.unloading_factor)
    }
}

/// State of the bit on the rock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bit {
    pub law: RockLaw,
    pub mass_kg: f64,
    pub penetration_m: f64,
    pub deepest_m: f64,
    pub velocity_m_s: f64,
    pub force_N: f64,
    /// Work done on the rock so far (J).
    pub work_J: f64,
}

impl Bit {
    /// At rest, pressed on the rock by `preload_N` (on the loading curve).
    pub fn preloaded(law: RockLaw, mass_kg: f64, preload_N: f64) -> Bit {
        let u = preload_N / law.stiffness_N_m;
        Bit { law, mass_kg, penetration_m: u, deepest_m: u, velocity_m_s: 0.0, force_N: preload_N, work_J: 0.0 }
    }

    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass_kg * self.velocity_m_s * self.velocity_m_s
    }

    /// One step with incoming wave `a` in the end cell of impedance `z`; returns the outgoing `b`.
    pub fn step(&mut self, a: f64, z: f64, dt: f64) -> f64 {
        let (u, v, r) = (self.penetration_m, self.velocity_m_s, self.force_N);
        let law = self.law;
        let k = law.stiffness_N_m;
        let um = self.deepest_m;
        // c1 (u' - u) + Fr = rhs
        let c1 = 2.0 * self.mass_kg / (dt * dt) + z / dt;
        let rhs = 2.0 * a + 2.0 * self.mass_kg * v / dt;
        let (u_new, r_new, f_rock) = if c1 * (um - u) + k * um <= rhs {
            // loading beyond the deepest point
            let u_new = ((rhs + c1 * u - 0.5 * r) / (c1 + 0.5 * k)).max(um);
            (u_new, k * u_new, 0.5 * (r + k * u_new))
        } else {
            let u_zero = law.permanent(um);
            if c1 * (u_zero - u) >= rhs {
                // lifted off (or resting unloaded)
                ((u + rhs / c1).min(u_zero), 0.0, 0.0)
            } else if law.unloading_factor.is_infinite() {
                let r_new = (rhs - c1 * (um - u)).clamp(0.0, k * um);
                (um, r_new, r_new)
            } else {
                let gk = law.unloading_factor * k;
                let u_new = ((rhs + c1 * u - k * um + gk * um) / (c1 + gk)).clamp(u_zero, um);
                let r_new = law.force(u_new, um);
                (u_new, r_new, r_new)
            }
        };
        let s = u_new - u;
        let v_mean = s / dt;
        self.work_J += f_rock * s;
        self.penetration_m = u_new;
        self.deepest_m = um.max(u_new);
        self.force_N = r_new;
        self.velocity_m_s = if self.mass_kg > 0.0 { 2.0 * v_mean - v } else { v_mean };
        let f_end = 2.0 * a - z * v_mean;
        f_end - a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: RockLaw = RockLaw { stiffness_N_m: 1.5e9, unloading_factor: 10.0 };

    #[test]
    fn the_law_is_bilinear_without_tension() {
        assert_eq!(LAW.force(1e-4, 0.0), 1.5e5);
        assert_eq!(LAW.force(1e-4, 1e-4), 1.5e5);
        // unloading at 10 K from the deepest point; zero below the permanent penetration
        assert!((LAW.force(0.95e-4, 1e-4) - (1.5e5 - 15e9 * 0.05e-4)).abs() < 1e-6);
        assert_eq!(LAW.force(0.5e-4, 1e-4), 0.0);
        assert!((LAW.permanent(1e-4) - 0.9e-4).abs() < 1e-18);
    }

    /// Energy of one step: the bar loses `dt (a^2 - b^2)/Z`; that is the bit's kinetic energy
    /// change plus the rock work.
    fn check_energy(mut bit: Bit, inputs: &[f64]) {
        let (z, dt) = (7.96e4, 3.9e-7);
        let (mut lost, mut throughput) = (0.0, 0.0);
        let e0 = bit.kinetic_energy() + bit.work_J;
        for &a in inputs {
            let b = bit.step(a, z, dt);
            lost += dt * (a * a - b * b) / z;
            throughput += dt * (a * a + b * b) / z;
            assert!(bit.force_N >= 0.0);
            let law_force = bit.law.force(bit.penetration_m, bit.deepest_m);
            if bit.law.unloading_factor.is_infinite() && bit.penetration_m == bit.deepest_m {
                // rigid unloading: any force up to K u_max at the deepest point
                assert!(bit.force_N <= law_force * (1.0 + 1e-12));
            } else {
                assert!((bit.force_N - law_force).abs() <= 1e-6 * bit.force_N.max(1.0));
            }
        }
        let e1 = bit.kinetic_energy() + bit.work_J;
        assert!((lost - (e1 - e0)).abs() < 1e-13 * throughput, "{lost} {}", e1 - e0);
    }

    #[test]
    fn the_boundary_conserves_energy_through_loading_unloading_and_lift_off() {
        let pulse: Vec<f64> = (0..3000).map(|n| if n < 1500 { 2e5 } else if n < 2000 { -1e5 } else { 3e4 }).collect();
        for mass in [0.0, 3.0] {
            for gamma in [1.0, 10.0, f64::INFINITY] {
                check_energy(Bit::preloaded(RockLaw { unloading_factor: gamma, ..LAW }, mass, 0.0), &pulse);
                check_energy(Bit::preloaded(RockLaw { unloading_factor: gamma, ..LAW }, mass, 1e4), &pulse);
            }
        }
    }

    #[test]
    fn a_free_end_reflects_with_opposite_sign_and_a_preload_stays_put() {
        let mut bit = Bit::preloaded(LAW, 0.0, 0.0);
        // a tensile wave meets no resistance: b = -a
        assert!((bit.step(-1e4, 8e4, 4e-7) - 1e4).abs() < 1e-9);
        let mut bit = Bit::preloaded(LAW, 2.0, 1e4);
        for _ in 0..10 {
            let b = bit.step(0.5e4, 8e4, 4e-7);
            assert!((b - 0.5e4).abs() < 1e-6);
        }
        assert!(bit.velocity_m_s.abs() < 1e-12 && (bit.force_N - 1e4).abs() < 1e-6);
    }
}
