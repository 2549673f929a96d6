//! The one file that meets diffsol (pinned =0.19.0). Builds the problem from the model's
//! closures and drives BDF or ESDIRK34 behind [`Integrator`].

use super::newton_lu::NewtonLu;
use super::{Integrator, Method, SolverSettings, Stats, StepOutcome};
use crate::model::{Event, Mode, Model, N_EVENTS, N_STATES};
use diffsol::{
    BdfState, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverStopReason, Vector,
};
use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

type M = NalgebraMat<f64>;
type LS = NewtonLu;
type V = NalgebraVec<f64>;

struct Wrapped<'a, Eqn, S> {
    solver: S,
    _eqn: PhantomData<&'a Eqn>,
}

/// diffsol builds its dense Jacobian column by column from products with unit vectors, all at
/// one state. The model gives the whole Jacobian in one multi-lane dual pass, so it is computed
/// once per (state, mode) and every product is answered from it: exact, and several times
/// cheaper than 14 one-direction passes.
struct JacobianCache {
    at: Option<([f64; N_STATES], Mode)>,
    jac: [[f64; N_STATES]; N_STATES],
    evaluations: usize,
}

impl JacobianCache {
    fn product(&mut self, model: &Model, mode: &Mode, x: &[f64], v: &[f64], out: &mut [f64]) {
        let fresh = matches!(&self.at, Some((y, m)) if y.as_slice() == x && m == mode);
        if !fresh {
            model.jacobian_scaled(mode, x, &mut self.jac);
            self.evaluations += 1;
            let mut y = [0.0; N_STATES];
            y.copy_from_slice(x);
            self.at = Some((y, *mode));
        }
        let mut nonzero = v.iter().enumerate().filter(|(_, &vj)| vj != 0.0);
        match (nonzero.next(), nonzero.next()) {
            (Some((j, &1.0)), None) => {
                for (o, row) in out.iter_mut().zip(&self.jac) {
                    *o = row[j];
                }
            }
            _ => {
                for (o, row) in out.iter_mut().zip(&self.jac) {
                    *o = row.iter().zip(v).map(|(a, b)| a * b).sum();
                }
            }
        }
    }
}

fn copy_out(v: &V, out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = v.get_index(i);
    }
}

impl<'a, Eqn, S> Integrator for Wrapped<'a, Eqn, S>
where
    Eqn: OdeEquations<T = f64, V = V> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn t(&self) -> f64 {
        self.solver.state().t
    }

    fn state(&self, y: &mut [f64]) {
        copy_out(self.solver.state().y, y);
    }

    fn step(&mut self) -> Result<StepOutcome, String> {
        match self.solver.step() {
            Ok(OdeSolverStopReason::InternalTimestep) => Ok(StepOutcome::Step),
            Ok(OdeSolverStopReason::RootFound(t, index)) => {
                Event::from_index(index).map(|e| StepOutcome::Event(t, e)).ok_or_else(|| format!("the solver found a root of event function {index}, which the model does not have"))
            }
            Ok(OdeSolverStopReason::TstopReached) => Ok(StepOutcome::Done),
            Err(e) => Err(e.to_string()),
        }
    }

    fn interpolate(&self, t: f64, y: &mut [f64]) -> Result<(), String> {
        let v = self.solver.interpolate(t).map_err(|e| e.to_string())?;
        copy_out(&v, y);
        Ok(())
    }

    fn move_back_to(&mut self, t: f64) -> Result<(), String> {
        self.solver.state_mut_back(t).map_err(|e| e.to_string())
    }

    fn restart_with(&mut self, y: &[f64], dydt: &[f64]) {
        let s = self.solver.state_mut();
        for i in 0..y.len() {
            s.y.set_index(i, y[i]);
            s.dy.set_index(i, dydt[i]);
        }
        // a jump in the state: restart with a small first step
        *s.h = s.h.abs().min(1e-6);
    }

    fn stats(&self) -> Stats {
        let s = self.solver.get_statistics();
        Stats {
            steps: s.number_of_steps,
            error_test_failures: s.number_of_error_test_failures,
            newton_iterations: s.number_of_nonlinear_solver_iterations,
            newton_failures: s.number_of_nonlinear_solver_fails,
            jacobian_setups: s.number_of_linear_solver_setups,
            jacobian_evaluations: 0, // counted by the Jacobian cache, filled in below
        }
    }
}

/// Builds the problem for `model` starting from scaled state `y0` at t = 0, runs `body` with a
/// live integrator that stops at `t_end`, and returns what `body` returns. `mode` is read by the
/// right-hand side and event closures; the driver changes it at events.
pub fn with_integrator<R>(
    model: &Model,
    mode: &Cell<Mode>,
    y0: &[f64; N_STATES],
    t_end: f64,
    settings: &SolverSettings,
    body: impl FnOnce(&mut dyn Integrator) -> R,
) -> Result<(R, Stats, f64, usize), String> {
    with_integrator_from(model, mode, y0, 0.0, t_end, settings, None, body).map(|(r, stats, t, nf, _)| (r, stats, t, nf))
}

/// Where a BDF run stopped: its order, step size and difference history. A run of the same
/// equations started from it goes on as if it had not stopped (ESDIRK34, a one-step method,
/// carries nothing over but the step size, which `SolverSettings::first_step` gives).
#[derive(Clone)]
pub struct History(BdfState<V>);

/// As [`with_integrator`], starting at time `t0` from `y0`, or from where an earlier run
/// stopped (`resume`, at `t0`); also returns the BDF history at the end.
#[allow(clippy::too_many_arguments)]
pub fn with_integrator_from<R>(
    model: &Model,
    mode: &Cell<Mode>,
    y0: &[f64; N_STATES],
    t0: f64,
    t_end: f64,
    settings: &SolverSettings,
    resume: Option<&History>,
    body: impl FnOnce(&mut dyn Integrator) -> R,
) -> Result<(R, Stats, f64, usize, Option<History>), String> {
    let y_init = *y0;
    let rhs_calls = Cell::new(0usize);
    let jacobian = RefCell::new(JacobianCache { at: None, jac: [[0.0; N_STATES]; N_STATES], evaluations: 0 });
    let mut problem = OdeBuilder::<M>::new()
        .t0(t0)
        .h0(settings.first_step)
        .rtol(settings.rtol)
        .atol(settings.atol.clone())
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                rhs_calls.set(rhs_calls.get() + 1);
                model.rhs_scaled(&mode.get().at(t), x, y)
            },
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                jacobian.borrow_mut().product(model, &mode.get().at(t), x, v, y)
            },
        )
        .init(move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y_init), N_STATES)
        .root(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| y.copy_from_slice(&model.event_functions(&mode.get(), t, x)),
            N_EVENTS,
        )
        .build()
        .map_err(|e| e.to_string())?;
    problem.ode_options.max_number_timesteps = settings.max_steps;
    // Stiff pressure transients and impacts: allow many step rejections before giving up.
    problem.ode_options.max_error_test_failures = 100;
    match settings.method {
        Method::Bdf => {
            let state = match resume {
                Some(h) => h.0.clone(),
                None => problem.bdf_state::<LS>().map_err(|e| e.to_string())?,
            };
            let mut solver = problem.bdf_solver::<LS>(state).map_err(|e| e.to_string())?;
            solver.set_stop_time(t_end).map_err(|e| e.to_string())?;
            let mut w = Wrapped { solver, _eqn: PhantomData };
            let r = body(&mut w);
            let (stats, t) = (Stats { jacobian_evaluations: jacobian.borrow().evaluations, ..w.stats() }, w.t());
            Ok((r, stats, t, rhs_calls.get(), Some(History(w.solver.into_state()))))
        }
        Method::Esdirk34 => {
            let mut solver = problem.esdirk34::<LS>().map_err(|e| e.to_string())?;
            solver.set_stop_time(t_end).map_err(|e| e.to_string())?;
            let mut w = Wrapped { solver, _eqn: PhantomData };
            let r = body(&mut w);
            Ok((r, Stats { jacobian_evaluations: jacobian.borrow().evaluations, ..w.stats() }, w.t(), rhs_calls.get(), None))
        }
    }
}
