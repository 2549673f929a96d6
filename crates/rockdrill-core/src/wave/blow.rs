//! One blow: the piston, moving at `v_i` and free of stress, strikes the string at rest (or
//! held static by the feed force); the waves run until the piston has left for good or the
//! window ends. Rebound, penetration, secondary impacts and every peak come out of the waves.
//!
//! The blow ends once the contact is open, has stayed open for a round trip of the string
//! (`2 L_string / c`: the string's reply to the separation has come back), and the piston moves
//! rearward (or rests) no faster forward than the string as a whole: without forces on it, it
//! would not strike again. Otherwise it ends at `max_window_s`.

use super::contact::Contact;
use super::drill::Steel;
use super::energy::Account;
use super::gauge::Gauge;
use super::rock::Bit;

/// The waves of one blow as they run.
#[derive(Debug, Clone)]
pub struct Wave<'s> {
    pub steel: &'s Steel,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    na: Vec<f64>,
    nb: Vec<f64>,
    pub contact: Contact,
    pub bit: Bit,
    pub time_s: f64,
    /// Force on the piston's rear face (N, forward): the hydraulics, if coupled.
    pub rear_force_N: f64,
    pub external_work_J: f64,
    /// The part of `external_work_J` done by the rear force (J).
    pub rear_work_J: f64,
    /// Momentum of the piston's cells and of the string's (N s, forward), kept step by step:
    /// inside the line a step only moves momentum between cells, so each changes by the
    /// forces on its ends times dt.
    piston_momentum: f64,
    string_momentum: f64,
    initial_J: f64,
}

impl<'s> Wave<'s> {
    /// The instant of impact: piston at `v_i` (forward, m/s), string at rest.
    pub fn new(steel: &'s Steel, v_i: f64) -> Wave<'s> {
        let n = steel.line.len();
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        for k in steel.piston.clone() {
            // v = (a - b)/Z = v_i, F = a + b = 0
            a[k] = 0.5 * steel.line.impedance[k] * v_i;
            b[k] = -a[k];
        }
        for k in steel.string.clone() {
            a[k] = 0.5 * steel.feed_force_N;
            b[k] = 0.5 * steel.feed_force_N;
        }
        let mut w = Wave {
            steel,
            na: vec![0.0; n],
            nb: vec![0.0; n],
            contact: Contact::closed_at(steel.piston.end - 1),
            bit: Bit::preloaded(steel.rock, steel.bit_mass_kg, steel.feed_force_N),
            time_s: 0.0,
            rear_force_N: 0.0,
            external_work_J: 0.0,
            rear_work_J: 0.0,
            piston_momentum: 0.0,
            string_momentum: 0.0,
            initial_J: 0.0,
            a,
            b,
        };
        w.initial_J = steel.line.energy(&w.a, &w.b, 0..n);
        w.piston_momentum = steel.line.momentum(&w.a, &w.b, steel.piston.clone());
        w.string_momentum = steel.line.momentum(&w.a, &w.b, steel.string.clone());
        w
    }

    /// Moves every wave one cell and applies the joint, contact and boundary rules.
    pub fn step(&mut self) {
        let line = &self.steel.line;
        let (dt, n) = (line.dt, line.len());
        let z = &line.impedance;
        line.shift(&self.a, &self.b, &mut self.na, &mut self.nb);
        // the piston's rear face
        self.na[0] = self.rear_force_N - self.b[0];
        let rear_work = self.rear_force_N * (self.na[0] - self.b[0]) / z[0] * dt;
        self.rear_work_J += rear_work;
        self.external_work_J += rear_work;
        // the striking face on the shank
        let c = self.contact.cell;
        let f_feed = self.steel.feed_force_N;
        let o = self.contact.step(self.a[c], self.b[c + 1], z[c], z[c + 1], f_feed, dt);
        self.nb[c] = o.b_left;
        self.na[c + 1] = o.a_right;
        self.external_work_J += f_feed * o.v_right * dt;
        // the bit on the rock
        self.nb[n - 1] = self.bit.step(self.a[n - 1], z[n - 1], dt);
        let face = self.a[c] + o.b_left;
        self.piston_momentum += (self.rear_force_N - face) * dt;
        self.string_momentum += (o.a_right + self.b[c + 1] - (self.a[n - 1] + self.nb[n - 1])) * dt;
        std::mem::swap(&mut self.a, &mut self.na);
        std::mem::swap(&mut self.b, &mut self.nb);
        self.time_s += dt;
    }

    /// The piston's mean velocity (forward positive).
    pub fn piston_velocity(&self) -> f64 {
        self.piston_momentum / self.steel.piston_mass_kg
    }

    /// The mean velocity of string and bit (forward positive).
    pub fn string_velocity(&self) -> f64 {
        (self.string_momentum + self.bit.mass_kg * self.bit.velocity_m_s) / (self.steel.string_mass_kg + self.bit.mass_kg)
    }

    pub fn account(&self) -> Account {
        let s = self.steel;
        let line = &s.line;
        Account::new(
            self.initial_J,
            self.external_work_J,
            line.energy(&self.a, &self.b, s.piston.clone()),
            self.piston_momentum,
            s.piston_mass_kg,
            line.energy(&self.a, &self.b, s.string.clone()),
            self.bit.kinetic_energy(),
            self.bit.work_J,
        )
    }

    /// Largest compressive stress in the shank now (Pa).
    pub fn peak_shank_stress(&self) -> f64 {
        // the shank is one bar: one section
        let r = self.steel.shank.clone();
        let mut peak = 0.0f64;
        for (a, b) in self.a[r.clone()].iter().zip(&self.b[r.clone()]) {
            // a select, not f64::max: it vectorises
            let f = a + b;
            peak = if f > peak { f } else { peak };
        }
        peak / self.steel.line.area[r.start]
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlowSettings {
    pub max_window_s: f64,
    pub record_gauge: bool,
}

impl Default for BlowSettings {
    fn default() -> Self {
        BlowSettings { max_window_s: 10e-3, record_gauge: true }
    }
}

/// What a blow gives.
#[derive(Debug, Clone, PartialEq)]
pub struct BlowOutcome {
    pub impact_velocity_m_s: f64,
    pub impact_energy_J: f64,
    /// The piston's mean velocity at the end, rearward positive.
    pub rebound_velocity_m_s: f64,
    pub energy_to_rock_J: f64,
    /// Work on the rock over the impact energy.
    pub transfer_efficiency: f64,
    /// (work on the rock + rebound kinetic energy) over the impact energy (Lundberg).
    pub transfer_efficiency_with_rebound: f64,
    /// Permanent penetration of the bit, `(u_max,end - u_max,start)(1 - 1/gamma)` (m).
    pub penetration_m: f64,
    pub peak_rock_force_N: f64,
    pub peak_contact_force_N: f64,
    /// Time the piston-shank contact carried force (s).
    pub contact_time_s: f64,
    pub peak_shank_stress_Pa: f64,
    /// Closings of the piston-shank contact after its first opening.
    pub secondary_impacts: usize,
    pub duration_s: f64,
    /// true if the piston left for good; false if the window ended first.
    pub separated: bool,
    pub energy: Account,
    pub gauge: Gauge,
}

/// One blow advanced step by step, keeping its peaks, contact time and secondary impacts, and
/// deciding when it is over ([`strike`] runs one to its end; the coupled run in
/// [`crate::simulate`] advances one alongside the hydraulics and sets the rear force as it goes).
#[derive(Debug, Clone)]
pub struct BlowRun<'s> {
    pub wave: Wave<'s>,
    pub gauge: Gauge,
    settings: BlowSettings,
    v_i: f64,
    round_trip_s: f64,
    start_deepest_m: f64,
    peak_rock_N: f64,
    peak_contact_N: f64,
    peak_stress_Pa: f64,
    contact_time_s: f64,
    secondary: usize,
    opened_at: Option<f64>,
    was_closed: bool,
    /// Displacement of the piston's centre of mass since the impact (m, forward positive).
    pub piston_displacement_m: f64,
    /// Mean velocity of the piston after the last step (m/s, forward positive).
    pub piston_velocity_m_s: f64,
    /// Some(separated) once the blow is over.
    pub finished: Option<bool>,
}

impl<'s> BlowRun<'s> {
    pub fn new(steel: &'s Steel, v_i: f64, settings: &BlowSettings) -> BlowRun<'s> {
        let wave = Wave::new(steel, v_i);
        let line = &steel.line;
        let g = steel.gauge_cell;
        let mut gauge = Gauge::new(g, steel.gauge_position_m, line.impedance[g], line.area[g], line.material.youngs_modulus_Pa, line.dt);
        if settings.record_gauge {
            gauge.record(0.0, wave.a[g], wave.b[g]);
        }
        BlowRun {
            gauge,
            settings: *settings,
            v_i,
            round_trip_s: 2.0 * steel.string_length_m() / steel.wave_speed(),
            start_deepest_m: wave.bit.deepest_m,
            peak_rock_N: wave.bit.force_N,
            peak_contact_N: 0.0,
            peak_stress_Pa: wave.peak_shank_stress(),
            contact_time_s: 0.0,
            secondary: 0,
            opened_at: None,
            was_closed: true,
            piston_displacement_m: 0.0,
            piston_velocity_m_s: v_i,
            finished: None,
            wave,
        }
    }

    /// One step of the waves; returns true while the blow goes on. The waves may be stepped on
    /// after the blow is over (the coupled run waits for the piston to clear the impact plane).
    pub fn step(&mut self) -> bool {
        let w = &mut self.wave;
        let dt = w.steel.line.dt;
        w.step();
        let v_p = w.piston_velocity();
        self.piston_displacement_m += 0.5 * (self.piston_velocity_m_s + v_p) * dt;
        self.piston_velocity_m_s = v_p;
        let closed = w.contact.closed;
        if closed && w.contact.force_N > 0.0 {
            self.contact_time_s += dt;
        }
        if closed && !self.was_closed {
            self.secondary += 1;
            self.opened_at = None;
        }
        if !closed && self.was_closed {
            self.opened_at = Some(w.time_s);
        }
        self.was_closed = closed;
        self.peak_rock_N = self.peak_rock_N.max(w.bit.force_N);
        self.peak_contact_N = self.peak_contact_N.max(w.contact.force_N);
        self.peak_stress_Pa = self.peak_stress_Pa.max(w.peak_shank_stress());
        if self.settings.record_gauge {
            let g = self.gauge.cell;
            self.gauge.record(w.time_s, w.a[g], w.b[g]);
        }
        let tol = 1e-9 * self.v_i;
        if self.finished.is_some() {
            return false;
        }
        if let Some(t_open) = self.opened_at {
            if w.time_s - t_open >= self.round_trip_s && v_p <= tol && v_p <= w.string_velocity() + tol {
                self.finished = Some(true);
            }
        }
        if self.finished.is_none() && w.time_s >= self.settings.max_window_s {
            self.finished = Some(false);
        }
        self.finished.is_none()
    }

    /// What the blow gave, so far or at its end.
    pub fn outcome(self) -> BlowOutcome {
        let w = &self.wave;
        let steel = w.steel;
        let (m, v_i) = (steel.piston_mass_kg, self.v_i);
        let impact_energy = 0.5 * m * v_i * v_i;
        let v_b = -w.piston_velocity();
        let rock = w.bit.work_J;
        BlowOutcome {
            impact_velocity_m_s: v_i,
            impact_energy_J: impact_energy,
            rebound_velocity_m_s: v_b,
            energy_to_rock_J: rock,
            transfer_efficiency: rock / impact_energy,
            transfer_efficiency_with_rebound: (rock + 0.5 * m * v_b.max(0.0).powi(2)) / impact_energy,
            penetration_m: steel.rock.permanent(w.bit.deepest_m) - steel.rock.permanent(self.start_deepest_m),
            peak_rock_force_N: self.peak_rock_N,
            peak_contact_force_N: self.peak_contact_N,
            contact_time_s: self.contact_time_s,
            peak_shank_stress_Pa: self.peak_stress_Pa,
            secondary_impacts: self.secondary,
            duration_s: w.time_s,
            separated: self.finished == Some(true),
            energy: w.account(),
            gauge: self.gauge,
        }
    }
}

/// Strikes `steel` once at `v_i` (m/s, > 0).
pub fn strike(steel: &Steel, v_i: f64, settings: &BlowSettings) -> BlowOutcome {
    strike_with_progress(steel, v_i, settings, &mut |_| true).expect("a run that is never stopped ends")
}

/// Cell updates between two looks at whether to go on (Ctrl-C, a time limit): some
/// milliseconds of work, however fine the steel (a step costs its number of cells, and a fine
/// steel takes millions of steps).
const CHECK_CELL_UPDATES: usize = 1 << 22;

/// Wave steps of `steel` between two such looks.
pub(crate) fn steps_between_checks(steel: &Steel) -> usize {
    (CHECK_CELL_UPDATES / steel.line.impedance.len().max(1)).max(1)
}

/// As [`strike`], calling `progress(t)` now and then with the waves' time; `None` if it
/// returned false (the caller stopped the blow).
pub fn strike_with_progress(steel: &Steel, v_i: f64, settings: &BlowSettings, progress: &mut dyn FnMut(f64) -> bool) -> Option<BlowOutcome> {
    let mut run = BlowRun::new(steel, v_i, settings);
    let every = steps_between_checks(steel);
    let mut steps = 0usize;
    while run.step() {
        steps += 1;
        if steps % every == 0 && !progress(run.wave.time_s) {
            return None;
        }
    }
    Some(run.outcome())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parts::contact::{rock_rebound_ratio, rock_transfer_efficiency};
    use crate::wave::line::{Bar, Material};
    use crate::wave::rock::RockLaw;

    const STEEL: Material = Material { youngs_modulus_Pa: 210e9, density_kg_m3: 7850.0 };
    const A_S: f64 = 1.963e-3; // 50 mm
    const V_I: f64 = 10.0;

    fn steel(piston: &[Bar], string: &[Bar], rock: RockLaw, dx: f64) -> Steel {
        Steel::new(STEEL, dx, piston, string, rock, 0.0, 0.0, 0.05)
    }

    fn run_until(w: &mut Wave, t: f64) {
        while w.time_s < t - 1e-3 * w.steel.line.dt {
            w.step();
        }
    }

    /// Uniform piston and shank of equal impedance, shank on the rock, rigid unloading, with
    /// the stiffness that makes `beta = K T0 / Z`.
    fn equal_impedance(beta: f64, dx: f64) -> Steel {
        let (lp, ls) = (0.2, 0.25);
        let c = STEEL.wave_speed();
        let z = STEEL.density_kg_m3 * c * A_S;
        let k = beta * z / (2.0 * lp / c);
        steel(&[Bar { length_m: lp, area_m2: A_S }], &[Bar { length_m: ls, area_m2: A_S }], RockLaw { stiffness_N_m: k, unloading_factor: f64::INFINITY }, dx)
    }

    #[test]
    fn energy_is_conserved_to_round_off_through_contact_opening_and_closing() {
        let p = crate::params::test_drill();
        let mut secondary_seen = false;
        for (gamma, feed, bit, rod) in [(10.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (1.0, 15e3, 3.0, 2.0), (f64::INFINITY, 5e3, 0.0, 1.0)] {
            let mut q = p.clone();
            q.rock_unloading_factor = if gamma == f64::INFINITY { 1e9 } else { gamma };
            q.feed_force_N = feed;
            q.bit_mass_kg = bit;
            q.rod_length_m = rod;
            let mut s = Steel::from_params(&q, crate::wave::SteelKind::Drill).unwrap();
            s.rock.unloading_factor = gamma;
            let o = strike(&s, V_I, &BlowSettings::default());
            secondary_seen |= o.secondary_impacts > 0;
            assert!(o.energy.closure_error() < 1e-12, "{gamma} {feed}: {:?}", o.energy);
            // an elastic rock (gamma = 1) gives all back: its net work is zero to the discretisation
            assert!(o.energy_to_rock_J > -1e-5 * o.impact_energy_J && o.energy_to_rock_J < o.impact_energy_J + o.energy.external_work_J, "{gamma}: {}", o.energy_to_rock_J);
        }
        assert!(secondary_seen, "no blow reopened and reclosed its contact");
    }

    #[test]
    fn equal_impedance_piston_on_a_long_rod_sends_a_rectangular_pulse() {
        let (lp, dx) = (0.3, 1e-3);
        let s = Steel::new(STEEL, dx, &[Bar { length_m: lp, area_m2: A_S }], &[Bar { length_m: 3.0, area_m2: A_S }],
            RockLaw { stiffness_N_m: 1e9, unloading_factor: 10.0 }, 0.0, 0.0, 1.0);
        let mut w = Wave::new(&s, V_I);
        let c = STEEL.wave_speed();
        let z = s.line.impedance[0];
        let mut forces = Vec::new();
        while w.time_s < (1.0 + 2.0 * lp + 0.2) / c {
            w.step();
            forces.push(w.a[s.gauge_cell] + w.b[s.gauge_cell]);
        }
        let loaded: Vec<_> = forces.iter().filter(|f| f.abs() > 1e-6).collect();
        // 2 L / c long: 2 L / dx steps, every one at Z v / 2
        assert_eq!(loaded.len(), (2.0 * lp / dx).round() as usize);
        for f in loaded {
            assert!((f - z * V_I / 2.0).abs() < 1e-9 * z * V_I, "{f}");
        }
        // the piston is left at rest and has let go
        assert!(w.piston_velocity().abs() < 1e-12 * V_I);
        assert!(!w.contact.closed && w.contact.force_N == 0.0);
    }

    #[test]
    fn a_heavier_impedance_piston_leaves_a_staircase_of_ratio_zp_minus_zs_over_zp_plus_zs() {
        let (lp, dx) = (0.3, 1e-3);
        let a_p = 2.4 * A_S;
        let s = Steel::new(STEEL, dx, &[Bar { length_m: lp, area_m2: a_p }], &[Bar { length_m: 5.0, area_m2: A_S }],
            RockLaw { stiffness_N_m: 1e9, unloading_factor: 10.0 }, 0.0, 0.0, 0.1);
        let (zp, zs) = (s.line.impedance[0], s.line.impedance[s.shank.start]);
        let r = (zp - zs) / (zp + zs);
        let f0 = zp * zs / (zp + zs) * V_I;
        let mut w = Wave::new(&s, V_I);
        let mut forces = Vec::new();
        let c = STEEL.wave_speed();
        while w.time_s < (0.1 + 5.0 * 2.0 * lp) / c {
            w.step();
            forces.push(w.a[s.gauge_cell] + w.b[s.gauge_cell]);
        }
        // the front reaches the gauge after 0.1 m; each stair lasts 2 L / c = 600 steps
        let first = forces.iter().position(|f| *f > 0.0).unwrap();
        for k in 0..4 {
            let stair = &forces[first + 600 * k..first + 600 * (k + 1)];
            let expected = f0 * r.powi(k as i32);
            assert!(stair.iter().all(|f| (f - expected).abs() < 1e-9 * f0), "stair {k}: {} vs {expected}", stair[0]);
        }
    }

    fn transfer(beta: f64, dx: f64) -> f64 {
        let s = equal_impedance(beta, dx);
        let mut w = Wave::new(&s, V_I);
        let c = STEEL.wave_speed();
        // the pulse reaches the rock after L_s / c and lasts T0; the next wave comes 2 L_s / c later
        run_until(&mut w, (s.string_length_m() + 2.0 * s.piston_length_m()) / c + 2.0 * s.line.dt);
        w.bit.work_J / (0.5 * s.piston_mass_kg * V_I * V_I)
    }

    #[test]
    fn equal_impedance_energy_transfer_matches_the_closed_form() {
        // the trapezoidal bit-rock step is second order: 1e-6 at 1 mm (README "One blow")
        for beta in [0.5, 1.0, 1.2564, 2.0, 3.0, 5.0] {
            let eta = transfer(beta, 1e-3);
            let exact = rock_transfer_efficiency(beta);
            assert!((eta - exact).abs() < 1e-5 * exact, "beta {beta}: {eta} vs {exact}");
        }
    }

    fn rebound(beta: f64, dx: f64) -> f64 {
        let s = equal_impedance(beta, dx);
        let mut w = Wave::new(&s, V_I);
        let c = STEEL.wave_speed();
        // the whole first reflection has passed the striking face
        run_until(&mut w, (2.0 * s.string_length_m() + 2.0 * s.piston_length_m()) / c + 2.0 * s.line.dt);
        -w.piston_velocity() / V_I
    }

    #[test]
    fn energy_to_rock_converges_with_the_cell_size() {
        let exact = rock_transfer_efficiency(1.2564);
        let errors: Vec<f64> = [4e-3, 2e-3, 1e-3, 0.5e-3].iter().map(|&dx| (transfer(1.2564, dx) - exact).abs()).collect();
        // second order: each halving of the cell divides the error by about four
        for e in errors.windows(2) {
            assert!(e[1] < 0.3 * e[0], "{errors:?}");
        }
    }

    #[test]
    fn equal_impedance_rebound_tracks_the_gap() {
        // zero up to beta* = 1.594 (the gap never closes); the gap closes within a step, so the
        // error is a fraction of a step's impulse: under 1e-3 v_i at 0.5 mm cells
        for beta in [1.0, 1.5, 2.0, 3.0, 4.0, 10.0] {
            let e = rebound(beta, 0.5e-3);
            let exact = rock_rebound_ratio(beta);
            assert!((e - exact).abs() < 1e-3, "beta {beta}: {e} vs {exact}");
        }
    }

    #[test]
    fn without_feed_a_blow_scales_with_the_impact_velocity() {
        // every rule is positively homogeneous (the rock law through the origin, the contact's
        // thresholds at zero): twice the velocity, the same ratios and times
        let p = crate::params::test_drill();
        let s = Steel::from_params(&p, crate::wave::SteelKind::Drill).unwrap();
        let (slow, fast) = (strike(&s, 4.0, &BlowSettings::default()), strike(&s, 8.0, &BlowSettings::default()));
        assert!((fast.rebound_velocity_m_s / 8.0 - slow.rebound_velocity_m_s / 4.0).abs() < 1e-12);
        assert!((fast.transfer_efficiency - slow.transfer_efficiency).abs() < 1e-12);
        assert!((fast.penetration_m - 2.0 * slow.penetration_m).abs() < 1e-12 * fast.penetration_m);
        assert_eq!((fast.contact_time_s, fast.duration_s, fast.secondary_impacts), (slow.contact_time_s, slow.duration_s, slow.secondary_impacts));
    }

    #[test]
    fn a_force_on_the_piston_rear_face_does_its_work_and_passes_its_impulse() {
        // the hydraulic push at impact (about 11.6 kN forward on the reference drill)
        let p = crate::params::test_drill();
        let s = Steel::from_params(&p, crate::wave::SteelKind::Drill).unwrap();
        let mut w = Wave::new(&s, 7.75);
        w.rear_force_N = 11.6e3;
        let all = 0..s.line.len();
        let p0 = s.line.momentum(&w.a, &w.b, all.clone());
        let mut rock_impulse = 0.0;
        let mut external = 0.0;
        while w.time_s < 0.8e-3 {
            let before = w.external_work_J;
            let b0 = w.b[0];
            w.step();
            // the face moves at (a - b)/Z: its work is F v dt
            external += 11.6e3 * (w.a[0] - b0) / s.line.impedance[0] * s.line.dt;
            assert!((w.external_work_J - before - 11.6e3 * (w.a[0] - b0) / s.line.impedance[0] * s.line.dt).abs() < 1e-9);
            rock_impulse += w.bit.force_N * s.line.dt;
        }
        assert!(w.account().closure_error() < 1e-12);
        assert!((w.external_work_J - external).abs() < 1e-9 * external.abs());
        let dp = s.line.momentum(&w.a, &w.b, all) - p0;
        // momentum: F t in, the rock's impulse out (to the rock force's step rule, 1e-3)
        assert!((dp - (11.6e3 * w.time_s - rock_impulse)).abs() < 1e-3 * rock_impulse, "{dp}");
    }
}

#[cfg(test)]
mod momentum_tests {
    use super::*;

    #[test]
    fn momentum_kept_step_by_step_equals_the_sum_over_the_cells() {
        let mut p = crate::params::test_drill();
        p.bit_mass_kg = 3.0;
        p.feed_force_N = 12e3;
        let s = Steel::from_params(&p, crate::wave::SteelKind::Drill).unwrap();
        let mut w = Wave::new(&s, 7.0);
        w.rear_force_N = 11e3;
        for _ in 0..6000 {
            w.step();
        }
        let line = &s.line;
        let p_sum = line.momentum(&w.a, &w.b, s.piston.clone());
        let s_sum = line.momentum(&w.a, &w.b, s.string.clone());
        let scale = s.piston_mass_kg * 7.0;
        assert!((w.piston_momentum - p_sum).abs() < 1e-10 * scale, "{} {p_sum}", w.piston_momentum);
        assert!((w.string_momentum - s_sum).abs() < 1e-10 * scale, "{} {s_sum}", w.string_momentum);
    }
}
