//! The blow coupled to the hydraulics. At impact the piston's rigid-body state hands over to the
//! waves, and the two run side by side, each step of the solver:
//! - the oil sees the piston's centre of mass move at a velocity the driver gives it for the
//!   next step (linear in time, [`crate::model::PistonMode::Contact`]), steered to follow the
//!   waves' piston ([`CoupledBlow::follow`]);
//! - after the step the waves are stepped up to the solver's time with the oil's force on the
//!   piston (pressures, friction, stops, gravity) going linearly from its value at the last step
//!   to its value now, on the piston's rear face.
//! The waves decide when the blow is over ([`BlowRun`]); the driver then gives the piston's
//! momentum back to the rigid body where the oil has it.
//!
//! Energy: the oil's work on the piston during the blow (`oil_work_J`, by the trapezoidal rule
//! over the solver's steps, as the oil's books see it) joins the piston's kinetic energy in the
//! blow. The waves take the same force on the piston's rear face, which moves with the piston's
//! elastic vibration as well as its centre of mass; the oil sees only the centre of mass. The
//! difference of the two works is `coupling_error_J` (-0.37 J of a 242 J blow on the reference,
//! whatever the follower's time constant between 3 and 10 us: it is the rigid piston's, not
//! the follower's).

use super::blow::{steps_between_checks, BlowOutcome, BlowRun, BlowSettings};
use super::drill::Steel;
use crate::model::PistonMode;

#[derive(Debug, Clone)]
pub struct CoupledBlow<'s> {
    pub run: BlowRun<'s>,
    /// Time of the impact (s).
    pub start_s: f64,
    /// The last time the hydraulics reported and their forward force on the piston then (N).
    last: (f64, f64),
    /// The oil's side at the last accepted step: piston position (m, rearward) and the oil's
    /// force on it (N, rearward).
    oil: (f64, f64),
    /// Work of the oil on the piston since the impact (J).
    pub oil_work_J: f64,
    /// Length of the last solver step (s).
    last_step_s: f64,
}

/// Longest blow, in round trips of the waves through piston and string: a piston still on the
/// shank after it rests there, pressed by the oil (the reference blow ends after 2.4).
const MAX_WINDOW_ROUND_TRIPS: f64 = 6.0;

/// The oil's piston follows the waves' centre of mass as a critically damped follower of this
/// time constant (at least two solver steps, so that the follower is stable).
const FOLLOW_TIME_S: f64 = 10e-6;

impl<'s> CoupledBlow<'s> {
    /// The impact at `t_s` at `v_i` (m/s, forward) at the oil's position `x_m` (rearward), where
    /// the oil pushes the piston rearward with `oil_force_N`.
    pub fn new(steel: &'s Steel, v_i: f64, t_s: f64, x_m: f64, oil_force_N: f64, record_gauge: bool) -> Self {
        let round_trip = 2.0 * (steel.piston_length_m() + steel.string_length_m()) / steel.wave_speed();
        let settings = BlowSettings { max_window_s: MAX_WINDOW_ROUND_TRIPS * round_trip, record_gauge };
        CoupledBlow {
            run: BlowRun::new(steel, v_i, &settings),
            start_s: t_s,
            last: (t_s, -oil_force_N),
            oil: (x_m, oil_force_N),
            oil_work_J: 0.0,
            last_step_s: 0.0,
        }
    }

    /// The oil's piston motion right after the impact at `t_s` (rearward velocity `-v_i`).
    pub fn first_motion(t_s: f64, v_i: f64) -> PistonMode {
        PistonMode::Contact { t0: t_s, v0: -v_i, accel: 0.0, now: t_s }
    }

    /// Steps the waves up to `t_s`, where the oil's rearward force on the piston is
    /// `oil_force_N`. Returns the time the blow ended if it ended on the way (the waves are not
    /// stepped past it): once the waves say it is over and the piston has cleared the impact
    /// plane, or at once if it stays on the shank. Now and then ([`steps_between_checks`]: a
    /// fine steel can take minutes for one solver step) it asks `keep_going`
    /// with the waves' time, and stops with its error.
    pub fn advance_to(&mut self, t_s: f64, oil_force_N: f64, keep_going: &mut dyn FnMut(f64) -> Result<(), String>) -> Result<Option<f64>, String> {
        let (t0, f0) = self.last;
        let force = -oil_force_N;
        let dt = self.run.wave.steel.line.dt;
        let every = steps_between_checks(self.run.wave.steel);
        let mut steps = 0usize;
        loop {
            steps += 1;
            if steps % every == 0 {
                keep_going(self.start_s + self.run.wave.time_s)?;
            }
            let t_next = self.start_s + self.run.wave.time_s + dt;
            if t_next > t_s {
                break;
            }
            let f = if t_s > t0 { f0 + (force - f0) * (t_next - t0) / (t_s - t0) } else { force };
            self.run.wave.rear_force_N = f;
            self.run.step();
            let over = match self.run.finished {
                Some(true) => self.run.piston_displacement_m <= 0.0,
                Some(false) => true,
                None => false,
            };
            if over {
                self.last = (t_next, f);
                return Ok(Some(t_next));
            }
        }
        self.last = (t_s, force);
        Ok(None)
    }

    /// The oil's books at an accepted state: position `x_m` and rearward force `force_N` on the
    /// piston. Returns the oil's work on the piston since the last call (J).
    pub fn oil_work_to(&mut self, x_m: f64, force_N: f64) -> f64 {
        let (x0, f0) = self.oil;
        let w = 0.5 * (f0 + force_N) * (x_m - x0);
        self.oil = (x_m, force_N);
        self.oil_work_J += w;
        w
    }

    /// The oil's piston motion for the step after `t_s` (from `piston`, its motion over the
    /// step that ended there): on from its present velocity, accelerating as the waves' piston
    /// does, plus a critically damped pull toward the waves' velocity and position.
    pub fn follow(&mut self, t_s: f64, piston: &PistonMode, x_oil_m: f64) -> PistonMode {
        let PistonMode::Contact { t0, v0, accel, .. } = *piston else { return *piston };
        self.last_step_s = t_s - t0;
        let v = v0 + accel * (t_s - t0);
        let w = &self.run.wave;
        let m = w.steel.piston_mass_kg;
        // rearward: the contact pushes the piston back, the oil (on the rear face) forward
        let a_waves = (w.contact.force_N - w.rear_force_N) / m;
        let (v_waves, x_waves) = (-self.run.piston_velocity_m_s, -self.run.piston_displacement_m);
        let tau = FOLLOW_TIME_S.max(2.0 * self.last_step_s);
        let accel = a_waves + 2.0 * (v_waves - v) / tau + (x_waves - x_oil_m) / (tau * tau);
        PistonMode::Contact { t0: t_s, v0: v, accel, now: t_s }
    }

    pub fn finished(&self) -> bool {
        self.run.finished.is_some()
    }

    /// The waves' rear-face work minus the oil's work on the piston (J).
    pub fn coupling_error_J(&self) -> f64 {
        self.run.wave.rear_work_J - self.oil_work_J
    }

    pub fn outcome(self) -> BlowOutcome {
        self.run.outcome()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;
    use crate::wave::SteelKind;

    #[test]
    fn a_long_stretch_of_waves_asks_to_keep_going_and_stops_with_its_error() {
        let mut p = test_drill();
        p.wave_cell_length_m = 0.5e-3; // fine enough to be asked within the blow's first 0.1 ms
        let steel = Steel::from_params(&p, SteelKind::Drill).unwrap();
        let every = steps_between_checks(&steel) as f64;
        let mut blow = CoupledBlow::new(&steel, 8.0, 0.0, 0.0, 0.0, false);
        let (mut asked, mut last) = (0, 0.0);
        let reached = blow.advance_to(1e-3, 0.0, &mut |t| {
            asked += 1;
            last = t;
            if asked == 3 { Err("stop here".into()) } else { Ok(()) }
        });
        assert_eq!(reached, Err("stop here".to_string()));
        assert!((last / steel.line.dt - 3.0 * every).abs() < 2.0, "asked at {last} s, every {every} steps");
        // never asked over a shorter stretch
        let mut fresh = CoupledBlow::new(&steel, 8.0, 0.0, 0.0, 0.0, false);
        assert_eq!(fresh.advance_to(steel.line.dt * (every - 2.0), 0.0, &mut |_| Err("asked".into())), Ok(None));
    }
}
