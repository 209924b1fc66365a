//! The printed figures that are results, not speeds, asserted with the
//! tolerance their printed digits give: the field case's RMS distribution
//! (docs/cli.md), vehicle 0's end in the ensemble workload (README), and the
//! closed-form check values. If one of these fails, the docs (or the code)
//! are no longer true.
//!
//! These are **regression pins**: the program's own output when the figures
//! were printed, re-derived here with the same functions, so they hold the
//! docs to the code, not the code to the truth. The 20-seed field-case
//! quartiles (docs/cli.md's table) were pinned on 2026-12-24 from `clpt field`
//! at 5398469 (the table was written earlier from the same output); the
//! 40-seed quartiles, vehicle 0's end and the eq. 27 / simulated values at 4950 s and
//! 11 h were first pinned in 31022e8 (2026-12-14), β and α in 58bd33f
//! (2026-12-14). The truth is checked elsewhere: seed 1 of the field case
//! against an independent numpy computation (`tests/field_reference.rs`),
//! eq. 27 against the integrated linearized error (`tests/closed_form.rs`),
//! vehicle 0 against the single-run simulator (`tests/ensemble.rs`).

use clpt_engine::fleet::ensemble::{self, benchmark};
use clpt_engine::presets::PresetId;
use clpt_engine::{Vec2, simulate};

/// `got` rounds to `printed` (to the last printed digit, `step`).
fn prints_as(got: f64, printed: f64, step: f64, what: &str) {
    assert!(
        (got - printed).abs() <= 0.5 * step + 1e-9,
        "{what}: {got} does not print as {printed} (as printed in the docs)"
    );
}

#[test]
fn field_case_rms_over_40_seeds_is_the_readmes() {
    let st = clpt_engine::studies::field::field_statistics(1..=40).unwrap();
    for (q, printed, what) in [
        (st.constant_m, [637.0, 544.0, 853.0], "(a) window mean"),
        (st.forecast_m, [3236.0, 2094.0, 4622.0], "(b) harmonic forecast"),
        (st.dive_m, [81.0, 70.0, 92.0], "(c) dive-by-dive"),
        (st.truth_m, [28.0, 19.0, 54.0], "(d) true f(t)"),
    ] {
        prints_as(q.median, printed[0], 1.0, &format!("{what} median"));
        prints_as(q.q1, printed[1], 1.0, &format!("{what} first quartile"));
        prints_as(q.q3, printed[2], 1.0, &format!("{what} third quartile"));
    }
    // "The forecast beats the window mean in 1 of the 40 seeds."
    assert_eq!((st.forecast_beats_constant * 40.0).round(), 1.0);
}

#[test]
fn field_case_rms_over_20_seeds_is_the_cli_docs_table() {
    let st = clpt_engine::studies::field::field_statistics(1..=20).unwrap();
    for (q, printed, what) in [
        (st.constant_m, [639.0, 529.0, 839.0], "(a) window mean"),
        (st.constant_norm_m, [379.0, 312.0, 488.0], "(a) window mean, norms"),
        (st.forecast_m, [3467.0, 2018.0, 5027.0], "(b) harmonic forecast"),
        (
            st.forecast_norm_m,
            [2032.0, 1036.0, 3025.0],
            "(b) harmonic forecast, norms",
        ),
        (st.dive_m, [82.0, 75.0, 97.0], "(c) dive-by-dive"),
        (st.truth_m, [32.0, 27.0, 58.0], "(d) true f(t)"),
    ] {
        prints_as(q.median, printed[0], 1.0, &format!("{what} median"));
        prints_as(q.q1, printed[1], 1.0, &format!("{what} first quartile"));
        prints_as(q.q3, printed[2], 1.0, &format!("{what} third quartile"));
    }
    // "The forecast beats the window mean in none of the 20 seeds."
    assert_eq!(st.forecast_beats_constant, 0.0);
}

#[test]
fn vehicle_0_of_the_ensemble_workload_ends_where_the_readme_says() {
    let params = benchmark::params();
    let table = ensemble::stage_table(&benchmark::series(), params.dt_s, params.steps);
    // Vehicle 0 starts due east and takes the first draw: its end does not depend on N.
    for n in [1, 7] {
        let mut state = benchmark::initial_state(n, 2026);
        ensemble::integrate(&params, &table, &mut state);
        let p = benchmark::position(&state, 0).unwrap();
        prints_as(p.x, 7628.18, 0.01, "vehicle 0 east (m)");
        prints_as(p.y, 494.34, 0.01, "vehicle 0 north (m)");
    }
}

#[test]
fn the_closed_form_check_values_hold() {
    let mut s = PresetId::Simulation1.scenario();
    s.duration_s = 12.0 * 3600.0;
    let run = simulate(&s).unwrap();
    let cf = run.closed_form.unwrap();
    prints_as(cf.beta_m_s, 0.35311, 1e-5, "β (m/s)");
    prints_as(cf.alpha, 0.37142, 1e-5, "α");
    let f = Vec2::new(-0.0764, -0.0083);
    let at = |t_s: f64| run.times_s.iter().position(|&t| t == t_s).unwrap();
    for (t_s, closed, observed) in [(4950.0, 374.5, 374.6), (11.0 * 3600.0, 2586.0, 2654.0)] {
        let step = if closed < 1000.0 { 0.1 } else { 1.0 };
        prints_as(cf.error(t_s, f).unwrap().norm(), closed, step, "eq. 27 |e| (m)");
        prints_as(run.err_obs(at(t_s)).norm(), observed, step, "simulated |x − z| (m)");
    }
}
