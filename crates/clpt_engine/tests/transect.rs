//! Transects: vehicles that switch between two station-keeping goals on
//! arrival (the paper's second glider). Checked against the straight-line
//! kinematics of constant flow, finite differences of the real trajectory in
//! the bias (the saltation of `M` at each switch), the second-order residual
//! of the linearization, sampled-control switching, and Monte Carlo.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::estimation::uncertainty::monte_carlo;
use clpt_engine::flows::bias::Bias;
use clpt_engine::simulation::simulate::simulate;
use clpt_engine::{Scenario, presets};

fn transect() -> Scenario {
    presets::preset("transect").expect("transect preset")
}

fn with_bias(mut s: Scenario, f: [f64; 2]) -> Scenario {
    s.bias = Bias::Constant { velocity: f };
    s
}

/// Along-track speed of the flow-canceling controller on a straight leg in constant flow.
fn along_speed(s_m_s: f64, flow: Vec2, from: Vec2, to: Vec2) -> f64 {
    let t = (to - from).normalize();
    let n = Vec2::new(-t.y, t.x);
    let c = flow.dot(&n);
    (s_m_s * s_m_s - c * c).sqrt() + flow.dot(&t)
}

#[test]
fn virtual_switch_times_follow_straight_leg_kinematics() {
    // dt_s = 1800 s: one step covers ~470 m, more than the 200 m arrival
    // circle, so a step can cross the circle and end outside it again.
    for dt_s in [30.0, 1800.0] {
        let mut s = transect();
        s.dt_s = dt_s;
        check_switch_times(&s);
    }
}

fn check_switch_times(s: &Scenario) {
    let run = simulate(s).expect("runs");
    let (a, b) = (Vec2::from(s.goal), Vec2::from(s.transect_end.expect("has an end")));
    let flow = Vec2::new(0.15, 0.03);
    let r = s.arrival_radius_m;
    let r0 = (a - Vec2::from(s.start)).norm();
    let t1 = (r0 - r) / along_speed(s.speed, flow, Vec2::from(s.start), a);
    let t2 = t1 + ((b - a).norm() - 2.0 * r) / along_speed(s.speed, flow, a, b);
    let t3 = t2 + ((b - a).norm() - 2.0 * r) / along_speed(s.speed, flow, b, a);
    let sw = &run.switches_virtual_s;
    assert!(t3 < s.duration_s, "the preset covers three switches");
    assert_eq!(sw.len(), 3, "dt {} s: switches {sw:?}", s.dt_s);
    assert!((sw[0] - t1).abs() < 1.0, "first switch {} s, kinematics {t1} s", sw[0]);
    assert!((sw[1] - t2).abs() < 1.0, "second switch {} s, kinematics {t2} s", sw[1]);
    assert!((sw[2] - t3).abs() < 1.0, "third switch {} s, kinematics {t3} s", sw[2]);
    // The real vehicle also shuttles, and never holds station.
    assert!(run.switches_real_s.len() >= 2);
    assert!(run.arrival_virtual_s.is_none() && run.arrival_real_s.is_none());
    // The closed form covers the first leg only.
    let k_after = run
        .times_s
        .iter()
        .position(|&t| t > sw[0])
        .expect("sample after the switch");
    assert!(run.err_analytic_m[..k_after].iter().any(Option::is_some));
    assert!(run.err_analytic_m[k_after..].iter().all(Option::is_none));
    // The linearized error goes on past the switches.
    assert!(run.err_lin_m.iter().all(Option::is_some));
}

#[test]
fn sensitivity_through_switches_matches_finite_differences() {
    let s = transect();
    let run = simulate(&with_bias(s.clone(), [0.0, 0.0])).expect("runs");
    let sw = run.switches_virtual_s.clone();
    let delta = 1e-4;
    let plus_x = simulate(&with_bias(s.clone(), [delta, 0.0])).unwrap();
    let minus_x = simulate(&with_bias(s.clone(), [-delta, 0.0])).unwrap();
    let plus_y = simulate(&with_bias(s.clone(), [0.0, delta])).unwrap();
    let minus_y = simulate(&with_bias(s, [0.0, -delta])).unwrap();
    // Check an hour after each switch and at the end.
    let mut checks: Vec<usize> = sw
        .iter()
        .filter_map(|&t| run.times_s.iter().position(|&tk| tk >= t + 3600.0))
        .collect();
    checks.push(run.len() - 1);
    for k in checks {
        let fd = Mat2::from_columns(&[
            (plus_x.real_m[k] - minus_x.real_m[k]) / (2.0 * delta),
            (plus_y.real_m[k] - minus_y.real_m[k]) / (2.0 * delta),
        ]);
        let m = run.sensitivity_s[k].expect("M tracked");
        let rel = (fd - m).norm() / m.norm();
        assert!(
            rel < 1e-3,
            "t = {:.0} s: M = {m}, finite differences = {fd}, relative difference {rel:e}",
            run.times_s[k]
        );
    }
}

#[test]
fn linearized_error_is_second_order_accurate_after_a_switch() {
    let s = transect();
    let f0 = Vec2::new(-0.0764, -0.0083);
    let residual = |eps: f64| -> (f64, f64) {
        let run = simulate(&with_bias(s.clone(), (f0 * eps).into())).unwrap();
        let t = run.switches_virtual_s[0] + 2.0 * 3600.0;
        let k = run.times_s.iter().position(|&tk| tk >= t).unwrap();
        let lin = run.err_lin_m[k].unwrap();
        ((run.err_obs(k) - lin).norm(), lin.norm())
    };
    let (r1, e1) = residual(0.05);
    let (r2, e2) = residual(0.1);
    // Halving the bias halves the error and quarters the residual.
    assert!((e2 / e1 - 2.0).abs() < 0.05, "error ratio {}", e2 / e1);
    let ratio = r2 / r1;
    assert!(
        (3.0..5.0).contains(&ratio),
        "residual ratio {ratio} (r1 = {r1} m, r2 = {r2} m)"
    );
    assert!(r1 < 0.05 * e1, "residual {r1} m vs error {e1} m");
}

#[test]
fn sampled_transect_switches_at_surfacings() {
    let mut s = transect();
    s.surfacing_period_s = Some(3600.0);
    let run = simulate(&s).expect("runs");
    assert!(run.switches_virtual_s.len() >= 2, "{:?}", run.switches_virtual_s);
    assert!(run.switches_real_s.len() >= 2, "{:?}", run.switches_real_s);
    for &t in run.switches_virtual_s.iter().chain(&run.switches_real_s) {
        assert!((t / 3600.0 - (t / 3600.0).round()).abs() < 1e-9, "switch at {t} s");
    }
    // Each real switch: the straight line between its last two fixes passed
    // within the arrival radius of the end it was heading for.
    let r = s.arrival_radius_m;
    let ends = [Vec2::from(s.goal), Vec2::from(s.transect_end.unwrap())];
    for (leg, &t) in run.switches_real_s.iter().enumerate() {
        let j = run.fixes.iter().position(|f| f.t_s == t).expect("a fix at the switch");
        let (a, b) = (run.fixes[j - 1].position_m, run.fixes[j].position_m);
        let g = ends[leg % 2];
        let u = b - a;
        let along = ((g - a).dot(&u) / u.norm_squared()).clamp(0.0, 1.0);
        let miss = (a + u * along - g).norm();
        assert!(
            miss <= r + 1e-6,
            "switch {leg} at {t} s: the dive passed {miss} m from the goal"
        );
    }
    // Each virtual switch happens near an end of the transect (within one dive of it).
    let (a, b) = (Vec2::from(s.goal), Vec2::from(s.transect_end.unwrap()));
    let dive_m = 3600.0 * (s.speed + 0.16);
    for &t in &run.switches_virtual_s {
        let k = run.times_s.iter().position(|&tk| tk >= t).unwrap();
        let z = run.virtual_m[k];
        let d = (z - a).norm().min((z - b).norm());
        assert!(d < dive_m, "switch at {t} s is {d} m from both ends");
    }
}

#[test]
fn monte_carlo_on_a_transect_agrees_with_the_linear_ellipse() {
    // About a zero-mean bias M is the Jacobian of the real position in f, so
    // the ensemble's covariance must match M Σ Mᵀ (to sampling error).
    let s = with_bias(transect(), [0.0, 0.0]);
    let p = s.prepare().unwrap();
    let run = simulate(&s).unwrap();
    let k = run
        .times_s
        .iter()
        .position(|&t| t >= run.switches_virtual_s[0] + 3600.0)
        .unwrap();
    let std = 0.004;
    let cov_f = Mat2::identity() * std * std;
    let mean = Vec2::zeros();
    let mc = monte_carlo(&p, &run, 400, mean, &cov_f, 7, &[k]).expect("transect Monte Carlo runs");
    assert_eq!(mc.indices, vec![k]);
    let m = run.sensitivity_s[k].unwrap();
    let cov_lin = m * cov_f * m.transpose();
    let cov_mc = mc.cov_error_m2[0];
    let rel = (cov_mc - cov_lin).norm() / cov_lin.norm();
    assert!(
        rel < 0.25,
        "covariance: MC {cov_mc}, linear {cov_lin}, relative difference {rel}"
    );
    let mean_obs = run.err_obs(k);
    let mean_err = (mc.mean_error_m[0] - mean_obs).norm();
    assert!(
        mean_err < 3.0 * (cov_lin.trace() / 400.0).sqrt() + 0.02 * mean_obs.norm(),
        "MC mean {} vs run {mean_obs}",
        mc.mean_error_m[0]
    );
}

#[test]
fn transect_end_is_validated() {
    let mut s = transect();
    s.transect_end = Some([s.goal[0] + 150.0, s.goal[1]]);
    let err = s.prepare().expect_err("too short").to_string();
    assert!(err.contains("transect_end") && err.contains("200"), "{err}");
    s.transect_end = Some([f64::NAN, 0.0]);
    assert!(s.prepare().expect_err("NaN").to_string().contains("transect_end"));
    s.transect_end = Some([2.0e7, 0.0]);
    assert!(s.prepare().expect_err("far").to_string().contains("transect_end"));
    // Round trip through JSON keeps the end.
    let t = transect();
    let back = Scenario::from_json(&t.to_json_pretty()).unwrap();
    assert_eq!(back.transect_end, t.transect_end);
}

#[test]
fn real_only_positions_equal_the_full_simulation() {
    let mut sampled = transect();
    sampled.surfacing_period_s = Some(1800.0);
    sampled.gps_noise_m = 15.0;
    let cases = [transect(), sampled, presets::preset("simulation-2").unwrap()];
    for s in cases {
        let p = s.prepare().unwrap();
        let full = clpt_engine::simulation::simulate::simulate_prepared(&p).unwrap().real_m;
        let real = clpt_engine::simulation::simulate::simulate_real_positions(&p).unwrap();
        assert_eq!(full, real, "{:?}", s.name);
    }
}
