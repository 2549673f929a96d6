//! The virtual strain gauge: axial force, strain and stress at one cell of the drill steel
//! through the blow, and the separation into the incident (toward the rock) and reflected waves.
//!
//! In the cell, `F = a + b` with `a` the forward and `b` the backward wave, so the strain is
//! `eps = F / (E A)` and the stress `F / A`. The cell's own waves are the separation a
//! two-gauge (or strain-and-velocity) bench measurement makes: `a = (F + Z v)/2`,
//! `b = (F - Z v)/2`. The energy a one-directional wave carries past the gauge is
//! `W = (1/Z) int F^2 dt = A E c int eps^2 dt` (docs/model/blow.md, "The laws of the waves"); the incident energy is
//! that of `a`, the reflected energy that of `b`.

#[derive(Debug, Clone, PartialEq)]
pub struct Gauge {
    pub cell: usize,
    /// Distance from the shank's striking face to the gauge cell's centre (m).
    pub position_m: f64,
    pub impedance: f64,
    pub area_m2: f64,
    pub youngs_modulus_Pa: f64,
    pub dt: f64,
    pub time_s: Vec<f64>,
    pub forward_N: Vec<f64>,
    pub backward_N: Vec<f64>,
}

impl Gauge {
    pub fn new(cell: usize, position_m: f64, impedance: f64, area_m2: f64, youngs_modulus_Pa: f64, dt: f64) -> Gauge {
        Gauge { cell, position_m, impedance, area_m2, youngs_modulus_Pa, dt, time_s: Vec::new(), forward_N: Vec::new(), backward_N: Vec::new() }
    }

    pub fn record(&mut self, t: f64, a: f64, b: f64) {
        self.time_s.push(t);
        self.forward_N.push(a);
        self.backward_N.push(b);
    }

    pub fn force_N(&self, i: usize) -> f64 {
        self.forward_N[i] + self.backward_N[i]
    }

    pub fn strain(&self, i: usize) -> f64 {
        self.force_N(i) / (self.youngs_modulus_Pa * self.area_m2)
    }

    /// Particle velocity (forward positive).
    pub fn velocity_m_s(&self, i: usize) -> f64 {
        (self.forward_N[i] - self.backward_N[i]) / self.impedance
    }

    fn wave_energy(&self, w: &[f64]) -> f64 {
        w.iter().map(|f| f * f).sum::<f64>() * self.dt / self.impedance
    }

    /// Energy carried past the gauge toward the rock (J).
    pub fn incident_energy_J(&self) -> f64 {
        self.wave_energy(&self.forward_N)
    }

    /// Energy carried past the gauge back toward the piston (J).
    pub fn reflected_energy_J(&self) -> f64 {
        self.wave_energy(&self.backward_N)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_of_a_rectangular_pulse_from_force_and_from_strain() {
        let (z, area, e, dt) = (7.96e4, 1.963e-3, 210e9, 3.87e-7);
        let mut g = Gauge::new(0, 0.0, z, area, e, dt);
        for n in 0..2000 {
            let f = if (100..1100).contains(&n) { 2.0e5 } else { 0.0 };
            g.record(n as f64 * dt, f, 0.0);
        }
        let w = 2.0e5f64.powi(2) * 1000.0 * dt / z;
        assert!((g.incident_energy_J() - w).abs() < 1e-12 * w);
        assert_eq!(g.reflected_energy_J(), 0.0);
        // W = A E c int eps^2 dt with c = Z / (rho A) = E A / Z
        let c = e * area / z;
        let from_strain = area * e * c * (0..2000).map(|i| g.strain(i).powi(2)).sum::<f64>() * dt;
        assert!((from_strain - w).abs() < 1e-9 * w);
        assert!((g.velocity_m_s(500) - 2.0e5 / z).abs() < 1e-12);
    }
}
