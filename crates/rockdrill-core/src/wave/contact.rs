//! The unilateral contact between two bars (the piston's striking face on the shank), with the
//! gap between the faces tracked.
//!
//! Incoming waves `a1` (in the left bar's last cell) and `b2` (in the right bar's first cell);
//! the right face may also carry an external force `F_ext` (the feed force on the shank).
//! Closed (gap `g <= 0`): equal face velocities and `F_right = F_c + F_ext`, `F_left = F_c`, so
//! `F_c = (2 Z2 a1 + 2 Z1 b2 - Z1 F_ext) / (Z1 + Z2)`; the contact holds while `F_c > 0`.
//! Otherwise both faces are free (`b1 = -a1`, `a2 = F_ext - b2`) and the gap opens or closes at
//! `dg/dt = v_right - v_left` with the free-face velocities `v_left = 2 a1 / Z1`,
//! `v_right = (F_ext - 2 b2) / Z2`; the faces touch again once `g <= 0` (a compressive wave
//! that arrives while the gap is open must first close it: docs/model/blow.md, "The laws of the waves").
//! Energy: the waves gain exactly `F_ext v_right dt` per step.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Left cell of the interface (the right cell is `cell + 1`).
    pub cell: usize,
    /// Gap between the faces (m), > 0 open.
    pub gap_m: f64,
    pub closed: bool,
    /// Contact force of the last step (N, compression).
    pub force_N: f64,
}

/// What one step through the contact sends out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outgoing {
    pub b_left: f64,
    pub a_right: f64,
    /// Velocity of the right face (forward positive).
    pub v_right: f64,
}

impl Contact {
    pub fn closed_at(cell: usize) -> Contact {
        Contact { cell, gap_m: 0.0, closed: true, force_N: 0.0 }
    }

    /// Applies the contact rule for one step of length `dt` and advances the gap.
    pub fn step(&mut self, a1: f64, b2: f64, z1: f64, z2: f64, f_ext: f64, dt: f64) -> Outgoing {
        if self.gap_m <= 0.0 {
            let f_c = (2.0 * z2 * a1 + 2.0 * z1 * b2 - z1 * f_ext) / (z1 + z2);
            if f_c > 0.0 {
                self.closed = true;
                self.gap_m = 0.0;
                self.force_N = f_c;
                let a_right = f_c + f_ext - b2;
                return Outgoing { b_left: f_c - a1, a_right, v_right: (a_right - b2) / z2 };
            }
        }
        self.closed = false;
        self.force_N = 0.0;
        let v_left = 2.0 * a1 / z1;
        let v_right = (f_ext - 2.0 * b2) / z2;
        self.gap_m += (v_right - v_left) * dt;
        Outgoing { b_left: -a1, a_right: f_ext - b2, v_right }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn energy_change(a1: f64, b2: f64, z1: f64, z2: f64, o: &Outgoing) -> f64 {
        o.b_left * o.b_left / z1 + o.a_right * o.a_right / z2 - a1 * a1 / z1 - b2 * b2 / z2
    }

    #[test]
    fn closed_contact_is_a_welded_joint_and_conserves_energy() {
        let (z1, z2) = (2.4e5, 1.0e5);
        let mut c = Contact::closed_at(0);
        let (a1, b2) = (2.0e5, 1.0e4);
        let o = c.step(a1, b2, z1, z2, 0.0, 1e-7);
        assert!(c.closed && c.force_N > 0.0);
        assert!((c.force_N - (2.0 * z2 * a1 + 2.0 * z1 * b2) / (z1 + z2)).abs() < 1e-9);
        assert!(energy_change(a1, b2, z1, z2, &o).abs() < 1e-12 * a1 * a1 / z1);
    }

    #[test]
    fn tension_opens_the_contact_and_the_gap_must_close_before_compression_passes() {
        let (z, dt) = (1.0e5, 1e-7);
        let mut c = Contact::closed_at(0);
        // a tensile wave from the right: the faces separate, nothing passes
        let o = c.step(0.0, -1.0e4, z, z, 0.0, dt);
        assert!(!c.closed && c.gap_m > 0.0);
        assert_eq!(o.b_left, 0.0);
        assert!(energy_change(0.0, -1.0e4, z, z, &o).abs() < 1e-18);
        let g = c.gap_m;
        assert!((g - 2.0 * 1.0e4 / z * dt).abs() < 1e-20);
        // a compressive wave of the same size closes the gap in one step but passes nothing then
        let o = c.step(0.0, 1.0e4, z, z, 0.0, dt);
        assert!(!c.closed && c.gap_m.abs() < 1e-20, "{}", c.gap_m);
        assert_eq!(o.b_left, 0.0);
        // now it passes
        let o = c.step(0.0, 1.0e4, z, z, 0.0, dt);
        assert!(c.closed);
        assert!((o.b_left - 1.0e4).abs() < 1e-9);
    }

    #[test]
    fn an_external_force_does_exactly_its_work() {
        let (z1, z2, f, dt) = (2.0e5, 1.0e5, 1.5e4, 1e-7);
        for (a1, b2, gap) in [(3e4, 1e4, 0.0), (0.0, 2e4, 1e-6), (1e3, -4e4, 0.0)] {
            let mut c = Contact { cell: 0, gap_m: gap, closed: gap <= 0.0, force_N: 0.0 };
            let o = c.step(a1, b2, z1, z2, f, dt);
            let gained = dt * energy_change(a1, b2, z1, z2, &o);
            assert!((gained - f * o.v_right * dt).abs() < 1e-12 * (a1 * a1 / z1 + b2 * b2 / z2) * dt, "{a1} {b2} {gap}");
        }
    }
}
