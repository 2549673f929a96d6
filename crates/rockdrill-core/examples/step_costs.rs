//! The floor of the core's numerics: what one right-hand side, one Jacobian (the dual pass),
//! one factorisation of the Newton matrix and one solve with it (the core's own `NewtonLu`,
//! which diffsol calls) cost, timed over
//! states of a real run, and how many of each 3 s of the reference drill take; their product is
//! the time no integrator settings can go below at this step count. The rest of a run's time is
//! the integrator's own (diffsol's and nalgebra's vector layer) and the driver's books.
//!
//!     cargo run --release -p rockdrill-core --example step_costs [-- DURATION]

use rockdrill_core::model::{scale, Mode, Model, N_STATES};
use rockdrill_core::params::test_drill;
use rockdrill_core::simulate::{simulate, Options};
use rockdrill_core::solve::newton_lu::{Columns, NewtonLu};
use std::hint::black_box;
use std::time::Instant;

/// Median of `rounds` timings of `f` over all `states`, per call (s).
fn per_call(states: &[[f64; N_STATES]], rounds: usize, mut f: impl FnMut(&[f64; N_STATES])) -> f64 {
    let mut times: Vec<f64> = (0..rounds)
        .map(|_| {
            let t0 = Instant::now();
            for s in states {
                f(s);
            }
            t0.elapsed().as_secs_f64() / states.len() as f64
        })
        .collect();
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    times[rounds / 2]
}

fn main() {
    let duration: f64 = std::env::args().nth(1).map_or(3.0, |a| a.parse().expect("DURATION in seconds"));
    // the engine benchmark's drill: the reference with the restitution contact
    let mut p = test_drill();
    p.contact_model = 1.0;
    let model = Model::new(&p).unwrap();
    let mode = Mode::free();
    // states the solver meets: a second of the run, every 0.1 ms
    let sampled = simulate(&p, &Options { duration_s: 1.0, output_interval_s: Some(1e-4), ..Options::default() }).unwrap();
    let series = sampled.series.unwrap();
    let states: Vec<[f64; N_STATES]> = (0..series.time_s.len()).map(|i| scale(&std::array::from_fn(|k| series.values[k][i]))).collect();
    let rounds = 7;
    let mut out = [0.0; N_STATES];
    let rhs = per_call(&states, rounds, |s| model.rhs_scaled(&mode, black_box(s), &mut out));
    let mut jac = [[0.0; N_STATES]; N_STATES];
    let jacobian = per_call(&states, rounds, |s| model.jacobian_scaled(&mode, black_box(s), &mut jac));
    // the Newton matrix I - c J of each state's Jacobian (by columns), factorised and solved
    let matrices: Vec<Columns> = states
        .iter()
        .map(|s| {
            model.jacobian_scaled(&mode, s, &mut jac);
            std::array::from_fn(|j| std::array::from_fn(|i| if i == j { 1.0 } else { 0.0 } - 1e-5 * jac[i][j]))
        })
        .collect();
    let mut k = 0;
    let mut lu = NewtonLu::default();
    let factor = per_call(&states, rounds, |_| {
        k = (k + 1) % matrices.len();
        lu.factor(black_box(&matrices[k]));
    });
    let mut b = [1.0; N_STATES];
    let solve = per_call(&states, rounds, |_| {
        b[0] += 1e-12;
        black_box(lu.solve(black_box(&mut b)));
    });
    // the counts of a run, and its time
    let t0 = Instant::now();
    let run = simulate(&p, &Options { duration_s: duration, ..Options::default() }).unwrap();
    let run_s = t0.elapsed().as_secs_f64();
    let s = &run.stats;
    let floor = run.rhs_evaluations as f64 * rhs + s.jacobian_evaluations as f64 * jacobian + s.jacobian_setups as f64 * factor
        + s.newton_iterations as f64 * solve;
    println!(
        "{{\"duration_s\": {duration}, \"rhs_s\": {rhs:e}, \"jacobian_s\": {jacobian:e}, \"lu_factor_s\": {factor:e}, \"lu_solve_s\": {solve:e}, \
         \"steps\": {}, \"rhs_evaluations\": {}, \"jacobian_evaluations\": {}, \"lu_factorisations\": {}, \"lu_solves\": {}, \
         \"floor_s\": {floor:e}, \"run_s\": {run_s:e}}}",
        s.steps, run.rhs_evaluations, s.jacobian_evaluations, s.jacobian_setups, s.newton_iterations
    );
}
