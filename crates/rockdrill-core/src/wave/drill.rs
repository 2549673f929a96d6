//! The drill steel of a parameter set, cut into cells: the stepped piston, the shank, the
//! optional coupling and rod, the bit on the rock.
//!
//! The piston, from its striking end: the front rod d2 over `piston_front_rod_length_m`, the
//! front collar d1 over its fit l1, the rear collar d3 over its fit l3, and the rear rod d4,
//! whose length closes the mass `m_p`: the rounded sections before it leave the mass
//! `m_p - rho dx (A2 n2 + A1 n1 + A3 n3)`, which the rear rod takes as `round(.. / (rho A4 dx))`
//! whole cells with its section adjusted by the remainder (under half a cell). So the wave
//! model's piston has exactly the rigid-body model's mass and momentum.
//!
//! The classical case ([`SteelKind::Classical`]): a uniform piston of diameter d2 and mass
//! `m_p` (its length `m_p / (rho A2)` in whole cells, its section closing the mass) strikes the
//! shank alone, whose far end loads the rock directly (no coupling, rod, bit mass or feed).

use super::line::{cells_of, Bar, Line, Material};
use super::rock::RockLaw;
use crate::error::ParamError;
use crate::params::Params;
use std::f64::consts::PI;
use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SteelKind {
    /// The parameter set's own steel: stepped piston, shank, coupling and rod if any, bit.
    Drill,
    /// The textbook case: uniform piston of d2 on the shank alone, the shank on the rock.
    Classical,
}

/// The cells of piston and drill string and what bounds them.
#[derive(Debug, Clone)]
pub struct Steel {
    pub line: Line,
    pub piston: Range<usize>,
    /// Shank, coupling, rod: everything between the piston and the bit.
    pub string: Range<usize>,
    pub shank: Range<usize>,
    pub piston_mass_kg: f64,
    pub string_mass_kg: f64,
    pub rock: RockLaw,
    pub bit_mass_kg: f64,
    pub feed_force_N: f64,
    pub gauge_cell: usize,
    /// Distance of the gauge cell's centre from the shank's striking face (m).
    pub gauge_position_m: f64,
    /// Length of the piston's rear section as the mass closure makes it (m).
    pub closing_length_m: f64,
}

fn area(d: f64) -> f64 {
    PI / 4.0 * d * d
}

impl Steel {
    /// Builds the steel from bars; `piston` from the rear face to the striking face, `string`
    /// from the shank's striking face to the bit (the shank first).
    #[allow(clippy::too_many_arguments)]
    pub fn new(material: Material, cell_m: f64, piston: &[Bar], string: &[Bar], rock: RockLaw, bit_mass_kg: f64, feed_force_N: f64, gauge_position_m: f64) -> Steel {
        let bars: Vec<Bar> = piston.iter().chain(string).copied().collect();
        let line = Line::new(material, cell_m, &bars);
        let np = line.bar_start[piston.len()];
        let piston_r = 0..np;
        let string_r = np..line.len();
        let shank = line.cells(piston.len());
        let gauge_cell = (np + (gauge_position_m / cell_m).floor() as usize).min(line.len() - 1);
        Steel {
            piston_mass_kg: line.mass(piston_r.clone()),
            string_mass_kg: line.mass(string_r.clone()),
            gauge_position_m: (gauge_cell - np) as f64 * cell_m + 0.5 * cell_m,
            closing_length_m: piston.first().map_or(0.0, |b| b.length_m),
            line,
            piston: piston_r,
            string: string_r,
            shank,
            rock,
            bit_mass_kg,
            feed_force_N,
            gauge_cell,
        }
    }

    /// The steel of `p`; a parameter that makes it impossible is named with its rule.
    pub fn from_params(p: &Params, kind: SteelKind) -> Result<Steel, ParamError> {
        check(p)?;
        let material = Material { youngs_modulus_Pa: p.steel_youngs_modulus_Pa, density_kg_m3: p.steel_density_kg_m3 };
        let (dx, rho) = (p.wave_cell_length_m, p.steel_density_kg_m3);
        let rock = RockLaw { stiffness_N_m: p.rock_stiffness_N_m, unloading_factor: p.rock_unloading_factor };
        let shank = Bar { length_m: p.shank_length_m, area_m2: area(p.shank_diameter_m) };
        let closing = |mass: f64, a: f64| {
            let n = cells_of(mass / (rho * a), dx);
            Bar { length_m: n as f64 * dx, area_m2: mass / (rho * n as f64 * dx) }
        };
        Ok(match kind {
            SteelKind::Classical => {
                if p.gauge_position_m >= p.shank_length_m {
                    return Err(ParamError::new("gauge_position_m", p.gauge_position_m,
                        format!("must lie inside the shank ({} m) for the classical blow", p.shank_length_m)));
                }
                let piston = closing(p.piston_mass_kg, area(p.front_rod_diameter_m));
                Steel::new(material, dx, &[piston], &[shank], rock, 0.0, 0.0, p.gauge_position_m)
            }
            SteelKind::Drill => {
                let front = [
                    Bar { length_m: p.rear_collar_length_m, area_m2: area(p.rear_collar_diameter_m) },
                    Bar { length_m: p.front_collar_length_m, area_m2: area(p.front_collar_diameter_m) },
                    Bar { length_m: p.piston_front_rod_length_m, area_m2: area(p.front_rod_diameter_m) },
                ];
                let rest = p.piston_mass_kg - front.iter().map(|b| rho * b.area_m2 * cells_of(b.length_m, dx) as f64 * dx).sum::<f64>();
                let mut piston = vec![closing(rest, area(p.rear_rod_diameter_m))];
                piston.extend(front);
                let mut string = vec![shank];
                if p.rod_length_m > 0.0 {
                    if p.coupling_length_m > 0.0 {
                        string.push(Bar { length_m: p.coupling_length_m, area_m2: area(p.coupling_diameter_m) });
                    }
                    string.push(Bar { length_m: p.rod_length_m, area_m2: area(p.rod_diameter_m) });
                }
                Steel::new(material, dx, &piston, &string, rock, p.bit_mass_kg, p.feed_force_N, p.gauge_position_m)
            }
        })
    }

    pub fn wave_speed(&self) -> f64 {
        self.line.material.wave_speed()
    }

    /// Length of the string from the shank's striking face to the bit (m).
    pub fn string_length_m(&self) -> f64 {
        self.string.len() as f64 * self.line.cell_m
    }

    pub fn piston_length_m(&self) -> f64 {
        self.piston.len() as f64 * self.line.cell_m
    }
}

/// Most cells a wave model may have (about 40 MB of waves and coefficients; the reference has 425).
pub const MAX_CELLS: f64 = 1e6;

/// The rules of the wave parameters that tie several together (checked where the wave model is
/// built, not for every parameter set: the hydraulic model does not use them).
pub fn check(p: &Params) -> Result<(), ParamError> {
    let mut lengths = vec![("piston_front_rod_length_m", p.piston_front_rod_length_m), ("front_collar_length_m", p.front_collar_length_m),
        ("rear_collar_length_m", p.rear_collar_length_m), ("shank_length_m", p.shank_length_m)];
    if p.rod_length_m > 0.0 {
        lengths.push(("rod_length_m", p.rod_length_m));
        if p.coupling_length_m > 0.0 {
            lengths.push(("coupling_length_m", p.coupling_length_m));
        }
    }
    if let Some((name, l)) = lengths.iter().find(|(_, l)| p.wave_cell_length_m > *l) {
        return Err(ParamError::new("wave_cell_length_m", p.wave_cell_length_m,
            format!("must not exceed the shortest bar of the wave model ({name} = {l} m)")));
    }
    let (rho, dx) = (p.steel_density_kg_m3, p.wave_cell_length_m);
    let sections: f64 = [(p.front_rod_diameter_m, p.piston_front_rod_length_m), (p.front_collar_diameter_m, p.front_collar_length_m),
        (p.rear_collar_diameter_m, p.rear_collar_length_m)].iter().map(|&(d, l)| rho * area(d) * cells_of(l, dx) as f64 * dx).sum();
    if p.piston_mass_kg <= sections {
        return Err(ParamError::new("piston_mass_kg", p.piston_mass_kg,
            format!("must exceed the mass of the piston's front rod and collars ({sections:.3} kg) so that the rear rod (d4) can close it")));
    }
    let string = p.shank_length_m + if p.rod_length_m > 0.0 { p.rod_length_m + p.coupling_length_m } else { 0.0 };
    // counted before anything is allocated: the rear rod closes the mass at d4
    let rear_rod = (p.piston_mass_kg - sections) / (rho * area(p.rear_rod_diameter_m));
    let cells = (lengths.iter().map(|(_, l)| l).sum::<f64>() + rear_rod) / dx;
    if !(cells <= MAX_CELLS) {
        return Err(ParamError::new("wave_cell_length_m", dx,
            format!("gives {cells:.3e} cells in piston and drill steel ({:.3} m of steel): at most {MAX_CELLS:.0e}; take longer cells or a shorter string", cells * dx)));
    }
    if p.gauge_position_m >= string {
        return Err(ParamError::new("gauge_position_m", p.gauge_position_m,
            format!("must lie inside the drill steel: less than its length from the shank's striking face ({string} m)")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;

    #[test]
    fn the_stepped_piston_has_the_piston_mass_and_its_sections() {
        let p = test_drill();
        let s = Steel::from_params(&p, SteelKind::Drill).unwrap();
        assert!((s.piston_mass_kg - p.piston_mass_kg).abs() < 1e-12 * p.piston_mass_kg);
        // five bars: rear rod, rear collar, front collar, front rod, shank; the striking end is d2
        assert_eq!(s.line.bar_start.len(), 6);
        let z2 = p.steel_density_kg_m3 * s.wave_speed() * area(p.front_rod_diameter_m);
        assert!((s.line.impedance[s.piston.end - 1] - z2).abs() < 1e-9 * z2);
        // the closing rear rod keeps d4 to within half a cell of its length
        let a4 = s.line.area[0];
        assert!((a4 / area(p.rear_rod_diameter_m) - 1.0).abs() < 0.5 * p.wave_cell_length_m / s.closing_length_m + 1e-12);
        assert!(s.closing_length_m > 0.05 && s.closing_length_m < 0.15, "{}", s.closing_length_m);
    }

    #[test]
    fn the_classical_piston_is_uniform_with_the_same_mass() {
        let p = test_drill();
        let s = Steel::from_params(&p, SteelKind::Classical).unwrap();
        assert!((s.piston_mass_kg - p.piston_mass_kg).abs() < 1e-12 * p.piston_mass_kg);
        let l = p.piston_mass_kg / (p.steel_density_kg_m3 * area(p.front_rod_diameter_m));
        assert!((s.piston_length_m() - l).abs() <= 0.5 * p.wave_cell_length_m);
        assert_eq!(s.string, s.shank);
        assert_eq!((s.bit_mass_kg, s.feed_force_N), (0.0, 0.0));
    }

    #[test]
    fn impossible_steel_is_named() {
        let mut p = test_drill();
        p.piston_mass_kg = 5.0;
        assert_eq!(check(&p).unwrap_err().name, "piston_mass_kg");
        let mut p = test_drill();
        p.wave_cell_length_m = 0.05;
        assert_eq!(check(&p).unwrap_err().name, "wave_cell_length_m");
        let mut p = test_drill();
        p.gauge_position_m = 0.6;
        assert_eq!(check(&p).unwrap_err().name, "gauge_position_m");
        p.rod_length_m = 1.0;
        assert!(check(&p).is_ok());
        // a string of a million cells and more is refused before anything is allocated
        let mut q = test_drill();
        q.rod_length_m = 5000.0;
        assert_eq!(check(&q).unwrap_err().name, "wave_cell_length_m");
        assert_eq!(Steel::from_params(&p, SteelKind::Classical).unwrap_err().name, "gauge_position_m");
    }
}
