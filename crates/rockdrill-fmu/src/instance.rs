//! One FMU instance, independent of the FMI version: its parameter values, its inputs, the
//! running drill, and the state machine the host drives (instantiated, initialization,
//! stepping, terminated; failed after a simulation error until reset). Every refusal is an
//! `Err` with a sentence naming the variable, its value and the rule; the C API logs it.

use crate::description::{read_start_values, START_VALUES};
use crate::variables::{parameter_index, real_output, BACK_PRESSURE, BLOW_COUNT, SUPPLY_FLOW, TIME};
use rockdrill_core::stepper::{Inputs, Stepper};
use rockdrill_core::{Model, Options, Params, SPECS};
use self_cell::self_cell;
use std::path::Path;

/// What a stepper borrows: the drill built from the parameters, and the run options.
pub struct Drill {
    model: Model,
    options: Options,
}

self_cell!(
    /// The drill and its stepper, owned together by the instance.
    struct Running {
        owner: Drill,
        #[covariant]
        dependent: Stepper,
    }
);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    Failed,
}

pub struct Instance {
    start: Vec<f64>,
    params: Vec<f64>,
    /// Inputs the host set; `None`: unconnected, the parameter set's own value holds.
    inputs: [Option<f64>; 2],
    start_time: f64,
    /// The experiment's stop time, if the host gave one: no step goes past it.
    stop_time: Option<f64>,
    /// How the drill is integrated (the tests shorten the limits to provoke a failure).
    options: Options,
    running: Option<Running>,
    pub phase: Phase,
}

/// No simulated-time limit: the host decides when to stop.
fn options() -> Options {
    Options { duration_s: 3600.0, max_wall_time_s: 3600.0, ..Options::default() }
}

fn start(params: &[f64], options: &Options) -> Result<Running, String> {
    let p = Params::from_slice(params).map_err(|e| e.to_string())?;
    let model = Model::new(&p).map_err(|e| e.to_string())?;
    Running::try_new(Drill { model, options: options.clone() }, |d| Stepper::new(&d.model, &d.options)).map_err(|e| e.to_string())
}

/// The inputs in force: those the host set, the parameter set's own for the others.
fn held(inputs: [Option<f64>; 2], p: &Params) -> Inputs {
    Inputs { supply_flow_m3_s: inputs[0].unwrap_or(p.pump_flow_m3_s), back_pressure_Pa: inputs[1].unwrap_or(p.return_back_pressure_Pa) }
}

impl Instance {
    /// An instance with the start values of `resources/parameters.txt` in `resource_dir`.
    pub fn new(resource_dir: &Path) -> Result<Self, String> {
        let file = resource_dir.join(START_VALUES);
        let text = std::fs::read_to_string(&file).map_err(|e| format!("cannot read the start values {}: {e}", file.display()))?;
        let start = read_start_values(&text)?;
        Params::from_slice(&start).map_err(|e| format!("{START_VALUES}: {e}"))?;
        Ok(Instance { params: start.clone(), start, inputs: [None; 2], start_time: 0.0, stop_time: None, options: options(), running: None,
                      phase: Phase::Instantiated })
    }

    /// Back to the state after instantiation: start values, no inputs, not running.
    pub fn reset(&mut self) {
        self.params = self.start.clone();
        self.inputs = [None; 2];
        self.start_time = 0.0;
        self.stop_time = None;
        self.running = None;
        self.phase = Phase::Instantiated;
    }

    fn expect(&self, phases: &[Phase], what: &str) -> Result<(), String> {
        if phases.contains(&self.phase) {
            return Ok(());
        }
        if self.phase == Phase::Failed {
            return Err(format!("{what}: the instance failed earlier; reset it first"));
        }
        Err(format!("{what} is not allowed in phase {:?}", self.phase))
    }

    /// The experiment: the drill starts at rest at `start_time` (finite, not negative: its
    /// time is the time since it started), and runs to `stop_time` if the host gives one (after
    /// the start); `tolerance`, if given, must be a positive number (the drill integrates to
    /// its own accuracy, the convergence study's).
    pub fn enter_initialization(&mut self, start_time: f64, stop_time: Option<f64>, tolerance: Option<f64>) -> Result<(), String> {
        self.expect(&[Phase::Instantiated], "entering initialization")?;
        if !(start_time.is_finite() && start_time >= 0.0) {
            return Err(format!("start time {start_time} s must be a finite time, 0 or later"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop > start_time) {
                return Err(format!("stop time {stop} s must be a finite time after the start time {start_time} s"));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(format!("tolerance {tol} must be a positive number"));
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// Builds the drill from the parameters (checking the rules that tie them together) and
    /// starts it at rest with the inputs.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Initialization], "exiting initialization")?;
        let mut running = start(&self.params, &self.options)?;
        let inputs = held(self.inputs, &running.borrow_owner().model.params);
        running.with_dependent_mut(|_, s| s.set_inputs(inputs)).map_err(|e| e.to_string())?;
        self.running = Some(running);
        self.phase = Phase::Stepping;
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Stepping, Phase::Initialization], "terminating")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.start_time + self.running.as_ref().map_or(0.0, |r| r.borrow_dependent().time_s())
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        if let Some(i) = parameter_index(vr) {
            let spec = &SPECS[i];
            self.expect(&[Phase::Instantiated, Phase::Initialization], &format!("setting parameter '{}'", spec.name))
                .map_err(|e| format!("{e} (parameters are fixed once initialization is done)"))?;
            spec.check(value).map_err(|e| e.to_string())?;
            self.params[i] = value;
            return Ok(());
        }
        let k = match vr {
            v if v == SUPPLY_FLOW.vr => 0,
            v if v == BACK_PRESSURE.vr => 1,
            _ => return Err(format!("value reference {vr} is not a real input or parameter of this FMU")),
        };
        self.expect(&[Phase::Instantiated, Phase::Initialization, Phase::Stepping], &format!("setting input '{}'", [SUPPLY_FLOW, BACK_PRESSURE][k].name))?;
        let mut inputs = self.inputs;
        inputs[k] = Some(value);
        if let Some(running) = self.running.as_mut() {
            let held = held(inputs, &running.borrow_owner().model.params);
            running.with_dependent_mut(|_, s| s.set_inputs(held)).map_err(|e| e.to_string())?;
        } else if !value.is_finite() {
            return Err(format!("input '{}' = {value}: must be a finite number", [SUPPLY_FLOW, BACK_PRESSURE][k].name));
        }
        self.inputs = inputs;
        Ok(())
    }

    /// Reads a real variable; outputs before the drill runs are those of its start state.
    pub fn get_real(&self, vr: u32) -> Result<f64, String> {
        if let Some(i) = parameter_index(vr) {
            return Ok(self.params[i]);
        }
        if vr == TIME.vr {
            return Ok(self.time());
        }
        if vr == SUPPLY_FLOW.vr || vr == BACK_PRESSURE.vr {
            let p = Params::from_slice(&self.params).map_err(|e| e.to_string())?;
            let i = held(self.inputs, &p);
            return Ok(if vr == SUPPLY_FLOW.vr { i.supply_flow_m3_s } else { i.back_pressure_Pa });
        }
        let output = real_output(vr).ok_or_else(|| format!("value reference {vr} is not a real variable of this FMU"))?;
        self.with_stepper(|s| (output.value)(s))
    }

    pub fn get_integer(&self, vr: u32) -> Result<i64, String> {
        if vr != BLOW_COUNT.vr {
            return Err(format!("value reference {vr} is not an integer variable of this FMU"));
        }
        self.with_stepper(|s| s.blow_count() as i64)
    }

    fn with_stepper<R>(&self, f: impl Fn(&Stepper) -> R) -> Result<R, String> {
        match &self.running {
            Some(r) => Ok(f(r.borrow_dependent())),
            None => Ok(f(start(&self.params, &self.options)?.borrow_dependent())),
        }
    }

    /// Advances from `t` (which must be where the instance is) by `h`. A failure of the
    /// simulation leaves the instance failed.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.expect(&[Phase::Stepping], "doStep")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communication step {h} s must be positive"));
        }
        let now = self.time();
        if (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(format!("doStep from t = {t} s, but the instance is at t = {now} s: each step must start where the last one ended"));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop * (1.0 + 1e-12) + 1e-12 {
                return Err(format!("doStep to t = {} s goes past the experiment's stop time {stop} s", t + h));
            }
        }
        let target = t + h - self.start_time;
        let running = self.running.as_mut().expect("stepping has a running drill");
        if let Err(e) = running.with_dependent_mut(|_, s| s.step_to(target)) {
            self.phase = Phase::Failed;
            return Err(e.to_string());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::start_values;
    use rockdrill_core::params::test_drill;

    fn instance() -> Instance {
        let dir = std::env::temp_dir().join(format!("rockdrill-fmu-test-{}-{:?}", std::process::id(), std::thread::current().id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(START_VALUES), start_values(&test_drill().to_vec()).unwrap()).unwrap();
        Instance::new(&dir).unwrap()
    }

    fn vr_of(name: &str) -> u32 {
        crate::variables::FIRST_PARAMETER + SPECS.iter().position(|s| s.name == name).unwrap() as u32
    }

    #[test]
    fn a_parameter_out_of_range_is_refused_by_name() {
        let mut i = instance();
        let e = i.set_real(vr_of("piston_mass_kg"), -2.0).unwrap_err();
        assert!(e.contains("piston_mass_kg") && e.contains("(0, 1000]"), "{e}");
        assert_eq!(i.get_real(vr_of("piston_mass_kg")).unwrap(), 11.5);
    }

    #[test]
    fn a_failed_step_is_an_error_and_leaves_the_instance_failed_until_reset() {
        let mut i = instance();
        i.options.max_steps = 3;
        i.enter_initialization(0.0, None, None).unwrap();
        i.exit_initialization().unwrap();
        let e = i.do_step(0.0, 1e-2).unwrap_err();
        assert!(e.contains("simulation stopped") && e.contains("solver failed"), "{e}");
        assert_eq!(i.phase, Phase::Failed);
        assert!(i.do_step(0.0, 1e-2).unwrap_err().contains("reset it first"));
        i.reset();
        i.options = options();
        i.enter_initialization(0.0, None, None).unwrap();
        i.exit_initialization().unwrap();
        i.do_step(0.0, 1e-2).unwrap();
    }

    #[test]
    fn the_experiment_starts_at_0_or_later_and_stops_after_its_start() {
        let mut i = instance();
        for (start, stop, tol, fragment) in [(-1.0, None, None, "0 or later"), (f64::NAN, None, None, "finite"), (1.0, Some(0.5), None, "after the start"),
                                             (0.0, Some(0.0), None, "after the start"), (0.0, Some(f64::INFINITY), None, "finite"),
                                             (0.0, None, Some(-1e-4), "tolerance")] {
            let e = i.enter_initialization(start, stop, tol).unwrap_err();
            assert!(e.contains(fragment), "{start} {stop:?} {tol:?}: {e}");
            assert_eq!(i.phase, Phase::Instantiated);
        }
        i.enter_initialization(2.0, Some(2.002), Some(1e-4)).unwrap();
        i.exit_initialization().unwrap();
        i.do_step(2.0, 1e-3).unwrap();
        i.do_step(2.001, 1e-3).unwrap();
        assert!(i.do_step(2.002, 1e-3).unwrap_err().contains("past the experiment's stop time"));
    }

    #[test]
    fn geometry_rules_are_checked_at_the_end_of_initialization() {
        let mut i = instance();
        i.set_real(vr_of("front_rod_diameter_m"), 0.09).unwrap();
        i.enter_initialization(0.0, None, None).unwrap();
        let e = i.exit_initialization().unwrap_err();
        assert!(e.contains("front_collar_diameter_m"), "{e}");
    }

    #[test]
    fn steps_resume_where_they_ended_and_reset_starts_over() {
        let mut i = instance();
        i.enter_initialization(0.0, None, None).unwrap();
        i.exit_initialization().unwrap();
        i.do_step(0.0, 1e-3).unwrap();
        i.do_step(1e-3, 1e-3).unwrap();
        assert!((i.time() - 2e-3).abs() < 1e-15);
        assert!(i.do_step(0.0, 1e-3).unwrap_err().contains("must start where the last one ended"));
        let e = i.set_real(vr_of("piston_mass_kg"), 12.0).unwrap_err();
        assert!(e.contains("fixed"), "{e}");
        let ps = i.get_real(10).unwrap();
        assert!(ps > 1e5, "supply pressure after 2 ms: {ps}");
        i.reset();
        assert_eq!(i.phase, Phase::Instantiated);
        assert!(i.get_real(10).unwrap().abs() < 1e-6, "supply pressure at rest: 0 gauge");
    }
}
