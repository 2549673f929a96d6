//! Bars cut into cells of equal travel time, and the welded joints between cells.
//!
//! All bars are of one steel (wave speed `c = sqrt(E / rho)`), so one cell length `dx` gives one
//! time step `dt = dx / c` everywhere; a bar of length `L` becomes `round(L / dx)` cells (at least
//! one). Cell `k` has impedance `Z_k = rho c A_k`. A welded joint between cells of impedances
//! `Z1 | Z2`, with incoming `a1` (from the left) and `b2` (from the right), carries the force
//! `F* = (2 Z2 a1 + 2 Z1 b2) / (Z1 + Z2)` (equal velocities and forces on both faces) and sends
//! out `b1 = F* - a1`, `a2 = F* - b2`. Written as `a2 = t1 a1 + (t2 - 1) b2`,
//! `b1 = (t1 - 1) a1 + t2 b2` with `t1 = 2 Z2/(Z1 + Z2)`, `t2 = 2 Z1/(Z1 + Z2)`: inside a bar
//! `t1 = t2 = 1` and the step is an exact shift. The joint conserves energy,
//! `a1^2/Z1 + b2^2/Z2 = b1^2/Z1 + a2^2/Z2`.
//!
//! Cells are numbered from the piston's rear face (cell 0) to the bit (last cell).

/// A uniform bar: its length and cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    pub length_m: f64,
    pub area_m2: f64,
}

/// The steel and the cell size shared by every bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub youngs_modulus_Pa: f64,
    pub density_kg_m3: f64,
}

impl Material {
    pub fn wave_speed(&self) -> f64 {
        (self.youngs_modulus_Pa / self.density_kg_m3).sqrt()
    }
}

/// Number of cells of a bar: its length to the nearest cell, at least one.
pub fn cells_of(length_m: f64, cell_m: f64) -> usize {
    ((length_m / cell_m).round() as usize).max(1)
}

/// A chain of cells: impedance and area of each, and the welded-joint coefficients of each
/// interface `k | k+1`.
#[derive(Debug, Clone)]
pub struct Line {
    pub material: Material,
    pub cell_m: f64,
    pub dt: f64,
    pub impedance: Vec<f64>,
    pub area: Vec<f64>,
    /// First cell of each bar, and one past the last cell at the end.
    pub bar_start: Vec<usize>,
    /// The joints between cells of different impedance: interface `k | k+1` and its
    /// `(t1, t2 - 1, t1 - 1, t2)`. Everywhere else a step is an exact shift.
    joints: Vec<(usize, [f64; 4])>,
}

impl Line {
    /// Cells of `bars` in order (rear of the piston first). Bar lengths are rounded to whole
    /// cells by [`cells_of`].
    pub fn new(material: Material, cell_m: f64, bars: &[Bar]) -> Line {
        let c = material.wave_speed();
        let mut impedance = Vec::new();
        let mut area = Vec::new();
        let mut bar_start = Vec::new();
        for bar in bars {
            bar_start.push(impedance.len());
            for _ in 0..cells_of(bar.length_m, cell_m) {
                impedance.push(material.density_kg_m3 * c * bar.area_m2);
                area.push(bar.area_m2);
            }
        }
        bar_start.push(impedance.len());
        let joints = impedance.windows(2).enumerate().filter(|(_, z)| z[0] != z[1]).map(|(k, z)| (k, welded_coefficients(z[0], z[1]))).collect();
        Line { material, cell_m, dt: cell_m / c, impedance, area, bar_start, joints }
    }

    pub fn len(&self) -> usize {
        self.impedance.len()
    }

    pub fn is_empty(&self) -> bool {
        self.impedance.is_empty()
    }

    /// Cells of bar `i`.
    pub fn cells(&self, bar: usize) -> std::ops::Range<usize> {
        self.bar_start[bar]..self.bar_start[bar + 1]
    }

    /// Mass of the cells in `range`.
    pub fn mass(&self, range: std::ops::Range<usize>) -> f64 {
        self.area[range].iter().sum::<f64>() * self.material.density_kg_m3 * self.cell_m
    }

    /// One step across every interior interface: `a`/`b` in, `na`/`nb` out (cells 1.. of `na`
    /// and ..n-1 of `nb`; the two ends and any contact are left to their own rules).
    pub fn shift(&self, a: &[f64], b: &[f64], na: &mut [f64], nb: &mut [f64]) {
        let n = a.len();
        // inside a bar the waves move on unchanged (a copy); the joints scatter them
        na[1..].copy_from_slice(&a[..n - 1]);
        nb[..n - 1].copy_from_slice(&b[1..]);
        for &(k, t) in &self.joints {
            na[k + 1] = t[0] * a[k] + t[1] * b[k + 1];
            nb[k] = t[2] * a[k] + t[3] * b[k + 1];
        }
    }

    /// Wave energy of the cells in `range` (J).
    pub fn energy(&self, a: &[f64], b: &[f64], range: std::ops::Range<usize>) -> f64 {
        range.map(|k| (a[k] * a[k] + b[k] * b[k]) / self.impedance[k]).sum::<f64>() * self.dt
    }

    /// Momentum of the cells in `range` (forward positive, N s): `rho A dx v = dt (a - b)`.
    pub fn momentum(&self, a: &[f64], b: &[f64], range: std::ops::Range<usize>) -> f64 {
        (a[range.clone()].iter().sum::<f64>() - b[range].iter().sum::<f64>()) * self.dt
    }
}

/// `(t1, t2 - 1, t1 - 1, t2)` of a welded joint `z1 | z2`; exactly `(1, 0, 0, 1)` if equal.
pub fn welded_coefficients(z1: f64, z2: f64) -> [f64; 4] {
    if z1 == z2 {
        return [1.0, 0.0, 0.0, 1.0];
    }
    let t1 = 2.0 * z2 / (z1 + z2);
    let t2 = 2.0 * z1 / (z1 + z2);
    [t1, t2 - 1.0, t1 - 1.0, t2]
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEEL: Material = Material { youngs_modulus_Pa: 210e9, density_kg_m3: 7850.0 };

    #[test]
    fn welded_joint_conserves_energy_and_matches_the_force_formula() {
        let (z1, z2) = (2.4e5, 1.0e5);
        let t = welded_coefficients(z1, z2);
        for (a1, b2) in [(1.0e5, 0.0), (3.0e4, -2.0e4), (-5.0e3, 7.0e4)] {
            let a2 = t[0] * a1 + t[1] * b2;
            let b1 = t[2] * a1 + t[3] * b2;
            let f = (2.0 * z2 * a1 + 2.0 * z1 * b2) / (z1 + z2);
            assert!((a2 + b2 - f).abs() < 1e-9 * f.abs().max(1.0));
            assert!((a1 + b1 - f).abs() < 1e-9 * f.abs().max(1.0));
            // equal velocities on both faces
            assert!(((a1 - b1) / z1 - (a2 - b2) / z2).abs() < 1e-12);
            let e_in = a1 * a1 / z1 + b2 * b2 / z2;
            let e_out = b1 * b1 / z1 + a2 * a2 / z2;
            assert!((e_in - e_out).abs() < 1e-14 * e_in);
        }
        // reflection and transmission of a step down in impedance
        assert!((t[2] - (z2 - z1) / (z1 + z2)).abs() < 1e-15);
    }

    #[test]
    fn a_free_bar_shifts_exactly_and_keeps_its_energy() {
        let line = Line::new(STEEL, 1e-3, &[Bar { length_m: 0.1, area_m2: 2e-3 }, Bar { length_m: 0.05, area_m2: 5e-3 }]);
        assert_eq!(line.len(), 150);
        let n = line.len();
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        for k in 10..30 {
            a[k] = 1e5 * (k as f64).sin();
            b[k + 40] = -3e4 * (k as f64).cos();
        }
        let e0 = line.energy(&a, &b, 0..n);
        let (mut na, mut nb) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..2000 {
            line.shift(&a, &b, &mut na, &mut nb);
            // free ends: a = -b at the left, b = -a at the right
            na[0] = -b[0];
            nb[n - 1] = -a[n - 1];
            std::mem::swap(&mut a, &mut na);
            std::mem::swap(&mut b, &mut nb);
        }
        let e1 = line.energy(&a, &b, 0..n);
        assert!((e1 - e0).abs() < 1e-12 * e0, "{e0} {e1}");
    }

    #[test]
    fn cells_have_equal_travel_time() {
        let line = Line::new(STEEL, 2e-3, &[Bar { length_m: 0.0475, area_m2: 1e-3 }]);
        assert_eq!(line.len(), 24); // 23.75 cells rounds to 24
        assert!((line.dt - 2e-3 / STEEL.wave_speed()).abs() < 1e-20);
        assert!((line.mass(0..24) - 7850.0 * 1e-3 * 0.048).abs() < 1e-12);
    }
}
