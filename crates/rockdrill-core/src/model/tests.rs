//! Tests of the assembled model: its Jacobian, coordinates, declared sparsity and energy identity.
use super::*;
use crate::params::test_drill;

/// Column `j` of the Jacobian by a one-direction dual pass.
fn jvp_column(m: &Model, mode: &Mode, ys: &[f64; N_STATES], j: usize) -> [f64; N_STATES] {
    let mut dir = [0.0; N_STATES];
    dir[j] = 1.0;
    let mut jv = [0.0; N_STATES];
    m.jvp_scaled(mode, ys, &dir, &mut jv);
    jv
}

fn some_state() -> [f64; N_STATES] {
    [0.02, 3.0, 2e-3, 0.5, 13e6, 12e6, 2e6, 8e6, 1.5e6, 1.8e6, 12.5e6, 2.5e6, 80e-6, 0.5e-3, 10e-6, -0.2e-3, 1.5e-3, -1e-3]
}

#[test]
fn jvp_matches_finite_differences() {
    let m = Model::new(&test_drill()).unwrap();
    let ys = scale(&some_state());
    let mode = Mode::free();
    let mut f0 = [0.0; N_STATES];
    m.rhs_scaled(&mode, &ys, &mut f0);
    for j in 0..N_STATES {
        let jv = jvp_column(&m, &mode, &ys, j);
        let h = 1e-6 * (1.0 + ys[j].abs());
        let (mut yp, mut ym) = (ys, ys);
        yp[j] += h;
        ym[j] -= h;
        let (mut fp, mut fm) = ([0.0; N_STATES], [0.0; N_STATES]);
        m.rhs_scaled(&mode, &yp, &mut fp);
        m.rhs_scaled(&mode, &ym, &mut fm);
        for i in 0..N_STATES {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            let tol = 1e-5 * (fd.abs() + jv[i].abs()) + 1e-6 * (1.0 + f0[i].abs());
            assert!((fd - jv[i]).abs() <= tol, "d f{i} / d y{j}: dual {} fd {fd}", jv[i]);
        }
    }
}

#[test]
fn solver_coordinates_round_trip_and_their_rates_follow_the_chain_rule() {
    let m = Model::new(&test_drill()).unwrap();
    let mode = Mode::free();
    for y in states_across_the_ranges(&m, 200) {
        let ys = scale(&y);
        let back = unscale(&ys);
        for i in 0..N_STATES {
            assert!((back[i] - y[i]).abs() <= 1e-12 * y[i].abs().max(1.0), "{} {} -> {}", STATE_NAMES[i], y[i], back[i]);
        }
        // the solver's rates are the SI rates carried through the coordinates: a central
        // difference of each coordinate along its state's SI motion (each coordinate is a
        // function of its own state only)
        let e = m.evaluate(&mode, &y);
        let mut rate = [0.0; N_STATES];
        m.rhs_scaled(&mode, &ys, &mut rate);
        for i in 0..N_STATES {
            if e.dydt[i] == 0.0 {
                assert_eq!(rate[i], 0.0);
                continue;
            }
            let size = match COORDINATES[i] {
                Coordinate::Scaled(_) => y[i].abs(),
                Coordinate::LogPressure => y[i] + P_ATM,
            };
            let h = 1e-6 * size.max(1e-9) / e.dydt[i].abs();
            let (mut yp, mut ym) = (y, y);
            yp[i] += h * e.dydt[i];
            ym[i] -= h * e.dydt[i];
            let fd = (scale(&yp)[i] - scale(&ym)[i]) / (2.0 * h);
            assert!((fd - rate[i]).abs() <= 1e-6 * rate[i].abs(), "{}: {} vs {fd}", STATE_NAMES[i], rate[i]);
        }
    }
}

/// Pseudo-random states over (and a little beyond) every range the model has a law for:
/// both stops of piston and spool, cavitation to high pressure, accumulator contacts.
fn states_across_the_ranges(m: &Model, n: usize) -> Vec<[f64; N_STATES]> {
    let p = &m.params;
    let ranges = [
        (-2e-3, p.max_stroke_m + 3e-3), (-9.0, 9.0), (-0.5e-3, m.valve.stroke + 0.5e-3), (-5.0, 5.0),
        (-0.09e6, 30e6), (-0.09e6, 30e6), (-0.09e6, 30e6), (-0.09e6, 30e6), (-0.09e6, 30e6), (-0.09e6, 10e6),
        (-0.09e6, 30e6), (-0.09e6, 30e6),
        (0.0, p.hp_volume_m3), (-5e-3, 5e-3), (0.0, p.lp_volume_m3), (-5e-3, 5e-3), (-8e-3, 8e-3), (-8e-3, 8e-3),
    ];
    let mut seed = 2024u64;
    (0..n)
        .map(|_| {
            ranges.map(|(lo, hi)| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
            })
        })
        .collect()
}

#[test]
fn coloured_jacobian_equals_the_directional_products_in_every_mode() {
    for passages in [PASSAGES_INERTIAL, PASSAGES_NONE, PASSAGES_RESISTIVE] {
        coloured_jacobian_check(&Model::new(&Params { passage_model: passages, passage_flow_law: 1.0, ..test_drill() }).unwrap());
    }
}

fn coloured_jacobian_check(m: &Model) {
    let pistons = [PistonMode::Free, PistonMode::Held { release_time: 1.0, rebound_velocity: 1.5 }, PistonMode::Resting];
    let valves = [ValveMode::Dynamic, ValveMode::IdealReturn, ValveMode::IdealImpact];
    let mut states = states_across_the_ranges(m, 300);
    states.push(some_state());
    let mut jac = [[0.0; N_STATES]; N_STATES];
    for y in &states {
        let ys = scale(y);
        for piston in pistons {
            for valve in valves {
                let mode = Mode { piston, valve };
                m.jacobian_scaled(&mode, &ys, &mut jac);
                for j in 0..N_STATES {
                    let jv = jvp_column(m, &mode, &ys, j);
                    for i in 0..N_STATES {
                        if !READS[i].contains(&j) {
                            assert_eq!(jv[i], 0.0, "f{i} depends on y{j}, which sparsity::READS leaves out ({mode:?}, {y:?})");
                        }
                        let tol = 1e-13 * (1.0 + jv[i].abs());
                        assert!((jac[i][j] - jv[i]).abs() <= tol, "J[{i}][{j}] = {} vs {}", jac[i][j], jv[i]);
                    }
                }
            }
        }
    }
}

#[test]
fn node_powers_close_the_instantaneous_identity() {
    for passages in [PASSAGES_INERTIAL, PASSAGES_RESISTIVE] {
        power_identity_check(&Model::new(&Params { passage_model: passages, ..test_drill() }).unwrap());
    }
}

fn power_identity_check(m: &Model) {
    // P_in = d/dt(stored) + losses + compression, at an arbitrary state (physics-notes §4.2)
    let y = some_state();
    let mode = Mode::free();
    let e = m.evaluate(&mode, &y);
    let dt = 1e-9;
    let mut y2 = y;
    for i in 0..N_STATES {
        y2[i] += e.dydt[i] * dt;
    }
    let mut y1 = y;
    for i in 0..N_STATES {
        y1[i] -= e.dydt[i] * dt;
    }
    let d_stored = (m.stored_energy(&mode, &y2).total() - m.stored_energy(&mode, &y1).total()) / (2.0 * dt);
    let losses: f64 = POWER_TERMS.iter().zip(e.powers).filter(|(t, _)| t.1 == crate::outputs::EnergyKind::Loss).map(|(_, w)| w).sum();
    let balance = e.powers[P_INPUT] - d_stored - losses - e.powers[P_COMPRESSION];
    assert!(balance.abs() < 1e-6 * e.powers[P_INPUT], "residual {balance} W of {} W", e.powers[P_INPUT]);
}

#[test]
fn frozen_piston_does_not_move() {
    let m = Model::new(&test_drill()).unwrap();
    let e = m.evaluate(&Mode { piston: PistonMode::Resting, valve: ValveMode::Dynamic }, &some_state());
    assert_eq!(e.dydt[X], 0.0);
    assert_eq!(e.dydt[V], 0.0);
}
