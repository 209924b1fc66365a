//! Sampled control at given surfacing times (a deployment's own): the same
//! run as a surfacing period when the times are regular, fixes at the times
//! given (rounded to a step), headings held in between, and every bad list
//! refused by its field.

use clpt_engine::presets::PresetId;
use clpt_engine::simulation::simulate::simulate;
use clpt_engine::{Bias, Scenario};

fn paper() -> Scenario {
    let mut s = PresetId::Simulation1.scenario();
    s.surfacing_period_s = None;
    s.gps_noise_m = 0.0;
    s
}

#[test]
fn regular_times_give_the_run_of_their_period() {
    let mut by_period = paper();
    by_period.surfacing_period_s = Some(3.0 * 3600.0);
    let mut by_times = paper();
    let n = (by_times.duration_s / 10_800.0) as usize;
    by_times.surfacing_times_s = Some((1..=n).map(|k| k as f64 * 10_800.0).collect());
    let (a, b) = (simulate(&by_period).unwrap(), simulate(&by_times).unwrap());
    assert_eq!(a.fixes.len(), b.fixes.len());
    assert!(a.fixes.len() > 3);
    assert_eq!(a.real_m, b.real_m);
    assert_eq!(a.virtual_m, b.virtual_m);
    assert_eq!(a.err_lin_m, b.err_lin_m);
}

#[test]
fn irregular_times_surface_where_given_and_hold_the_heading_between() {
    let mut s = paper();
    s.bias = Bias::Constant {
        velocity: [0.04, -0.02],
    };
    let dt = s.dt_s;
    // 7575 s is not a multiple of the 30 s step: it surfaces at the nearest, 7590 s; 7580 s is the same step.
    let times = [7575.0, 7580.0, 20_000.0, 36_000.0, 70_000.0];
    s.surfacing_times_s = Some(times.to_vec());
    let run = simulate(&s).unwrap();
    let fix_t: Vec<f64> = run.fixes.iter().map(|f| f.t_s).collect();
    let expected: Vec<f64> = [0.0, 7590.0, 20_010.0, 36_000.0, 69_990.0]
        .into_iter()
        .filter(|&t| t <= s.duration_s)
        .collect();
    assert_eq!(fix_t, expected);
    // In a constant flow with the heading held, each glider moves in a straight line between surfacings:
    // its velocity is the same at every step of a dive, and it changes at a surfacing.
    let v = |k: usize| (run.real_m[k + 1] - run.real_m[k]) / dt;
    let (i0, i1) = ((7590.0 / dt) as usize, (20_010.0 / dt) as usize);
    for k in i0..i1 - 1 {
        assert!((v(k) - v(i0)).norm() < 1e-9, "step {k}: {:?} vs {:?}", v(k), v(i0));
    }
    assert!(
        (v(i1) - v(i1 - 1)).norm() > 1e-6,
        "the heading changes at the surfacing"
    );
    assert!((v(i0) - v(i0 - 1)).norm() > 1e-6);
}

#[test]
fn bad_surfacing_times_are_refused_by_their_field() {
    let refused = |times: Vec<f64>, period: Option<f64>| {
        let mut s = paper();
        s.surfacing_times_s = Some(times);
        s.surfacing_period_s = period;
        let text = serde_json::to_string(&s).unwrap();
        Scenario::from_json(&text).unwrap_err().to_string()
    };
    let e = refused(vec![3600.0, f64::MAX], None);
    assert!(e.contains("surfacing_times_s[1]") && e.contains("[0, "), "{e}");
    let e = refused(vec![-1.0], None);
    assert!(e.contains("surfacing_times_s[0]"), "{e}");
    let e = refused(vec![7200.0, 3600.0], None);
    assert!(e.contains("surfacing_times_s[1]") && e.contains("increase"), "{e}");
    let e = refused(vec![3600.0], Some(3600.0));
    assert!(e.contains("surfacing_times_s") && e.contains("not both"), "{e}");
    // An empty list is sampled control with one surfacing, at the start.
    let mut s = paper();
    s.surfacing_times_s = Some(vec![]);
    assert!(s.is_sampled());
    assert_eq!(simulate(&s).unwrap().fixes.len(), 1);
}
