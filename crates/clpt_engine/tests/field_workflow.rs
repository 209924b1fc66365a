//! Sampled control, bias estimation from fixes, uncertainty (linear,
//! Gauss–Markov Lyapunov, Monte Carlo) and the field case.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::estimation::estimate::{estimate_constant_bias, progressive_estimates, rms_difference};
use clpt_engine::estimation::gauss_newton::refine_constant_bias;
use clpt_engine::estimation::uncertainty::{
    CovEllipse, error_mean_cov, gauss_markov_covariance, member_bias, monte_carlo, monte_carlo_members,
};
use clpt_engine::presets::preset;
use clpt_engine::studies::field;
use clpt_engine::{Bias, Scenario, simulate};

fn sampled(bias: [f64; 2]) -> Scenario {
    let mut s = preset("simulation-1").unwrap();
    s.duration_s = 14.0 * 3600.0;
    s.surfacing_period_s = Some(3.5 * 3600.0);
    s.bias = Bias::Constant { velocity: bias };
    s
}

#[test]
fn sampled_control_holds_heading_between_surfacings() {
    let s = sampled([-0.0764, -0.0083]);
    let run = simulate(&s).unwrap();
    let every = (3.5 * 3600.0 / 30.0) as usize;
    let idx: Vec<usize> = run.fixes.iter().map(|f| f.index).collect();
    assert_eq!(idx, vec![0, every, 2 * every, 3 * every, 4 * every]);
    assert!(
        run.fixes.iter().all(|f| f.position_m == run.real_m[f.index]),
        "no GPS noise: the fix is the position"
    );
    // Constant flow and bias, heading held: straight lines at constant velocity between fixes.
    for k in 1..run.len() - 1 {
        if idx.contains(&k) {
            continue;
        }
        for path in [&run.real_m, &run.virtual_m] {
            let second = path[k + 1] - 2.0 * path[k] + path[k - 1];
            assert!(second.norm() < 1e-7, "k = {k}: {second}");
        }
    }
    // The real vehicle, pushed off the line by the bias, re-steers at a surfacing.
    let k = every;
    let turn = (run.real_m[k + 1] - run.real_m[k]) - (run.real_m[k] - run.real_m[k - 1]);
    assert!(
        turn.norm() > 1e-3,
        "the real vehicle re-steers at the surfacing: {turn}"
    );
    assert!(run.closed_form.is_none(), "eq. 27 is for continuous control");
}

#[test]
fn sampled_sensitivity_matches_finite_differences_of_the_simulation() {
    let d = 1e-4;
    let base = simulate(&sampled([0.0, 0.0])).unwrap();
    let col = |b: [f64; 2]| simulate(&sampled(b)).unwrap();
    let (xp, xm, yp, ym) = (col([d, 0.0]), col([-d, 0.0]), col([0.0, d]), col([0.0, -d]));
    for k in (100..base.len()).step_by(211) {
        let m = base.sensitivity_s[k].unwrap();
        let c0 = (xp.real_m[k] - xm.real_m[k]) / (2.0 * d);
        let c1 = (yp.real_m[k] - ym.real_m[k]) / (2.0 * d);
        let fd = Mat2::from_columns(&[c0, c1]);
        assert!(
            (m - fd).norm() < 1e-4 * fd.norm(),
            "t = {} s: M = {m}, FD = {fd}",
            base.times_s[k]
        );
    }
}

#[test]
fn sampled_linearization_gap_is_second_order() {
    let gap = |scale: f64| {
        let run = simulate(&sampled([-0.0764 * scale, -0.0083 * scale])).unwrap();
        (0..run.len())
            .map(|k| (run.err_obs(k) - run.err_lin_m[k].unwrap()).norm())
            .fold(0.0, f64::max)
    };
    let (g1, g2) = (gap(0.5), gap(0.25));
    assert!((3.5..4.5).contains(&(g1 / g2)), "gap ratio {}", g1 / g2);
}

#[test]
fn bias_estimation_recovers_a_known_bias_from_noise_free_fixes() {
    let truth = Vec2::new(-0.0764, -0.0083);
    let s = sampled([truth.x, truth.y]);
    let run = simulate(&s).unwrap();
    let linear = estimate_constant_bias(&run, &run.fixes, 0.0).unwrap();
    assert_eq!(linear.fixes_used, 4);
    // Linear least squares is off by the linearization error (second order in f) …
    assert!(
        (linear.bias_m_s - truth).norm() < 0.1 * truth.norm(),
        "{}",
        linear.bias_m_s
    );
    // … which Gauss–Newton on the simulation removes.
    let refined = refine_constant_bias(&s, &run, &run.fixes, &linear, 8).unwrap();
    assert!(
        (refined.bias_m_s - truth).norm() < 1e-6 * truth.norm(),
        "{} vs {truth}",
        refined.bias_m_s
    );
    assert!(refined.residual_rms_m < 1e-3, "{}", refined.residual_rms_m);
    // A tiny bias is inside the linear regime: linear least squares is already exact.
    let small = Vec2::new(-0.0008, 0.0003);
    let run = simulate(&sampled([small.x, small.y])).unwrap();
    let est = estimate_constant_bias(&run, &run.fixes, 0.0).unwrap();
    assert!((est.bias_m_s - small).norm() < 1e-3 * small.norm(), "{}", est.bias_m_s);
}

#[test]
fn estimate_covariance_matches_scatter_of_noisy_repeats() {
    let truth = [-0.004, 0.002];
    let sigma = 60.0;
    let mut estimates = Vec::new();
    let mut predicted = Mat2::zeros();
    let repeats = 300;
    for seed in 0..repeats {
        let mut s = sampled(truth);
        s.duration_s = 21.0 * 3600.0;
        s.surfacing_period_s = Some(1800.0);
        s.gps_noise_m = sigma;
        s.gps_seed = seed;
        let run = simulate(&s).unwrap();
        let e = estimate_constant_bias(&run, &run.fixes, sigma).unwrap();
        predicted = e.covariance;
        estimates.push(e.bias_m_s);
    }
    let n = repeats as f64;
    let mean = estimates.iter().fold(Vec2::zeros(), |a, b| a + b) / n;
    let scatter = estimates
        .iter()
        .fold(Mat2::zeros(), |a, b| a + (b - mean) * (b - mean).transpose())
        / (n - 1.0);
    let ratio = scatter.trace() / predicted.trace();
    assert!(
        (0.75..1.35).contains(&ratio),
        "scatter/predicted trace ratio {ratio}: {scatter} vs {predicted}"
    );
    let se = (predicted.trace() / n).sqrt();
    assert!(
        (mean - Vec2::new(truth[0], truth[1])).norm() < 4.0 * se,
        "mean estimate {mean}"
    );
}

#[test]
fn later_fixes_improve_the_prediction() {
    let mut s = sampled([-0.0764, -0.0083]);
    s.duration_s = 24.0 * 3600.0;
    s.surfacing_period_s = Some(3.0 * 3600.0);
    s.gps_noise_m = 20.0;
    let run = simulate(&s).unwrap();
    let steps = progressive_estimates(&run, 20.0);
    assert!(steps.len() >= 6);
    let first = steps.first().unwrap().estimate.covariance.trace();
    let last = steps.last().unwrap().estimate.covariance.trace();
    assert!(
        last < 0.2 * first,
        "covariance shrinks as fixes come in: {first} → {last}"
    );
    assert!(steps.last().unwrap().future_rms_m.is_none());
}

#[test]
fn linear_covariance_matches_monte_carlo_for_small_spread_and_departs_for_large() {
    let s = preset("simulation-1").unwrap();
    let p = s.prepare().unwrap();
    let run = simulate(&s).unwrap();
    // A mean bias small enough that linearizing about the virtual path is
    // accurate, so that what remains is the effect of the spread.
    let mean = Vec2::new(-0.0764, -0.0083) * 0.2;
    let k = run.times_s.iter().position(|&t| t == 11.0 * 3600.0).unwrap();
    let m = run.sensitivity_s[k].unwrap();
    let members = 20_000;
    let gap = |std: f64| {
        let cov = Mat2::identity() * std * std;
        let mc = monte_carlo(&p, &run, members, mean, &cov, 11, &[k]).unwrap();
        let (lin_mean, lin_cov) = error_mean_cov(&m, mean, &cov);
        let cov_gap = (mc.cov_error_m2[0] - lin_cov).norm() / lin_cov.norm();
        let mean_gap = (mc.mean_error_m[0] - lin_mean).norm() / lin_cov.trace().sqrt();
        (cov_gap, mean_gap)
    };
    let (small, large) = (gap(0.002), gap(0.1));
    // 20000 members: sampling error of a covariance ≈ sqrt(2/20000) ≈ 1 %.
    assert!(small.0 < 0.04, "small spread: relative covariance gap {}", small.0);
    assert!(
        large.0 > 3.0 * small.0,
        "the covariance gap grows with the spread: {} → {}",
        small.0,
        large.0
    );
    assert!(
        large.1 > small.1,
        "the mean's gap (in standard deviations) grows too: {} → {}",
        small.1,
        large.1
    );
}

/// Members computed in batches of any size are those of one call, bit for
/// bit; the members' biases have the asked mean and covariance (to their
/// sampling error) and depend on the seed.
#[test]
fn monte_carlo_members_do_not_depend_on_the_batches() {
    let s = preset("simulation-1").unwrap();
    let p = s.prepare().unwrap();
    let run = simulate(&s).unwrap();
    let snaps = [run.len() / 3, run.len() - 1];
    let mean = Vec2::new(-0.0764, -0.0083);
    let cov = Mat2::new(4e-4, 1e-4, 1e-4, 2e-4);
    let whole = monte_carlo(&p, &run, 30, mean, &cov, 5, &snaps).unwrap();
    let mut joined = vec![(Vec::new(), Vec::new()); snaps.len()];
    for range in [0..7, 7..8, 8..30] {
        let part = monte_carlo_members(&p, &run, range, mean, &cov, 5, &snaps).unwrap();
        for (dst, src) in joined.iter_mut().zip(part.snapshot_positions_m) {
            dst.0.extend(src.0);
            dst.1.extend(src.1);
        }
    }
    assert_eq!(joined, whole.snapshot_positions_m);
    let n = 20_000;
    let draws: Vec<Vec2> = (0..n).map(|i| member_bias(5, i, mean, &cov)).collect();
    let m = draws.iter().sum::<Vec2>() / n as f64;
    let c = draws
        .iter()
        .fold(Mat2::zeros(), |a, b| a + (b - m) * (b - m).transpose())
        / (n - 1) as f64;
    // Standard errors: of the mean σ/√n (≤ 1.5e-4 m/s), of a covariance entry ≲ σ²·√(2/n) (≤ 4.1e-6).
    assert!((m - mean).norm() < 6e-4, "sample mean {m}");
    assert!((c - cov).abs().max() < 2e-5, "sample covariance {c}");
    let other: Vec<Vec2> = (0..10).map(|i| member_bias(6, i, mean, &cov)).collect();
    assert!(
        other.iter().zip(&draws).all(|(a, b)| a != b),
        "another seed, other draws"
    );
}

#[test]
fn monte_carlo_under_sampled_control_matches_the_simulation() {
    let s = sampled([-0.0764, -0.0083]);
    let p = s.prepare().unwrap();
    let run = simulate(&s).unwrap();
    let last = run.len() - 1;
    let mc = monte_carlo(&p, &run, 3, Vec2::new(-0.0764, -0.0083), &Mat2::zeros(), 1, &[last]).unwrap();
    let want = run.real_m[last] - run.virtual_m[last];
    assert!(
        (mc.mean_error_m[0] - want).norm() < 1e-6,
        "{} vs {want}",
        mc.mean_error_m[0]
    );
}

#[test]
fn gauss_markov_lyapunov_matches_sampled_realisations() {
    let mut s = preset("simulation-1").unwrap();
    s.duration_s = 12.0 * 3600.0;
    s.dt_s = 60.0;
    let (sigma, tau, mean) = (0.02, 4.0 * 3600.0, Vec2::new(-0.05, 0.01));
    let p = s.prepare().unwrap();
    let run = simulate(&s).unwrap();
    let lyap = gauss_markov_covariance(&p, &run, mean, sigma, tau);
    let k = lyap.len() - 1;
    let mut errs = Vec::new();
    for seed in 0..400 {
        s.bias = Bias::GaussMarkov {
            mean: [mean.x, mean.y],
            std_m_s: sigma,
            tau_s: tau,
            seed,
        };
        errs.push(simulate(&s).unwrap().err_lin_m[k].unwrap());
    }
    let n = errs.len() as f64;
    let m_s = errs.iter().fold(Vec2::zeros(), |a, b| a + b) / n;
    let c_s = errs
        .iter()
        .fold(Mat2::zeros(), |a, b| a + (b - m_s) * (b - m_s).transpose())
        / (n - 1.0);
    let (m_l, c_l) = lyap[k];
    assert!(
        (c_s.trace() / c_l.trace() - 1.0).abs() < 0.2,
        "sample {c_s} vs Lyapunov {c_l}"
    );
    assert!(
        (m_s - m_l).norm() < 4.0 * (c_l.trace() / n).sqrt(),
        "mean {m_s} vs {m_l}"
    );
    // τ → ∞: a random constant bias, Cov = σ² M Mᵀ.
    let lyap_inf = gauss_markov_covariance(&p, &run, mean, sigma, 1e12);
    let m = run.sensitivity_s[k].unwrap();
    let c_const = m * m.transpose() * sigma * sigma;
    assert!(
        (lyap_inf[k].1 - c_const).norm() < 1e-3 * c_const.norm(),
        "{} vs {c_const}",
        lyap_inf[k].1
    );
}

#[test]
fn covariance_ellipse_axes_are_the_eigenvalues() {
    let r = clpt_engine::base::geom::rotation(0.6);
    let cov = r * Mat2::from_diagonal(&Vec2::new(9.0, 4.0)) * r.transpose();
    let e = CovEllipse::from_cov(&cov, 2.0);
    assert!((e.semi_major_m - 6.0).abs() < 1e-12 && (e.semi_minor_m - 4.0).abs() < 1e-12);
    assert!((e.angle_rad - 0.6).abs() < 1e-12);
    let pts = e.outline(Vec2::new(1.0, 2.0), 64);
    // Every outline point has Mahalanobis distance 2.
    let inv = cov.try_inverse().unwrap();
    for q in pts {
        let d = q - Vec2::new(1.0, 2.0);
        assert!(((d.transpose() * inv * d)[(0, 0)].sqrt() - 2.0).abs() < 1e-9);
    }
}

#[test]
fn rms_difference_definition_on_a_hand_made_series() {
    let pred = [Vec2::new(3.0, 0.0), Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)];
    let obs = [Vec2::new(0.0, 4.0), Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)];
    // |(3, −4)| = 5, then 0, 0: sqrt(25 / 3).
    assert!((rms_difference(&pred, &obs).unwrap() - (25.0f64 / 3.0).sqrt()).abs() < 1e-15);
    assert!(rms_difference(&[], &[]).is_none());
}

#[test]
fn field_case_reports_rms_figures_from_its_series() {
    let fc = field::field_case(1).unwrap();
    assert_eq!(fc.fix_times_s.len(), 8, "28 h at 3.5 h: 8 fixes after the start");
    let a = rms_difference(&fc.predicted_constant_m, &fc.observed_m).unwrap();
    let b = rms_difference(&fc.predicted_forecast_m, &fc.observed_m).unwrap();
    let c = rms_difference(&fc.predicted_truth_m, &fc.observed_m).unwrap();
    let d = rms_difference(&fc.predicted_dive_m, &fc.observed_m).unwrap();
    assert_eq!(fc.rms_constant_m, Some(a));
    assert_eq!(fc.rms_forecast_m, Some(b));
    assert_eq!(fc.rms_truth_m, Some(c));
    assert_eq!(fc.rms_dive_m, Some(d));
    assert!(
        [a, b, c, d].iter().all(|x| *x > 1.0 && *x < 20_000.0),
        "{a} {b} {c} {d}"
    );
    assert_eq!(fc.scenario, preset("field-case").unwrap());
}

#[test]
fn many_surfacings_fall_back_to_ordinary_least_squares() {
    // 30 days, surfacing every 30 min: more fixes than the gains are tracked for.
    let mut s = sampled([-0.001, 0.0005]);
    s.duration_s = 30.0 * 86_400.0;
    s.dt_s = 300.0;
    s.surfacing_period_s = Some(1800.0);
    s.gps_noise_m = 10.0;
    let run = simulate(&s).unwrap();
    assert!(run.fixes.len() > clpt_engine::simulation::simulate::MAX_GAIN_FIXES);
    assert!(run.fixes.iter().all(|f| f.noise_gain.is_empty()));
    let est = estimate_constant_bias(&run, &run.fixes, 10.0).unwrap();
    assert!(est.bias_m_s.iter().all(|x| x.is_finite()));
}
