//! The Gauss–Newton refinement of a constant bias: its Jacobian (finite
//! differences of the simulation) equals `M` at `f = 0`, it converges
//! quadratically where the chord iteration (Jacobian frozen at `f = 0`)
//! converges linearly, and its covariance — the linearization at `f̂` —
//! matches the scatter of estimates over noisy repeats.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::estimation::estimate::{chord_refine_constant_bias, estimate_constant_bias};
use clpt_engine::estimation::gauss_newton::refine_constant_bias;
use clpt_engine::estimation::gauss_newton::{gauss_newton_constant_bias, positions_and_jacobian};
use clpt_engine::presets::preset;
use clpt_engine::{Bias, Scenario, simulate};

fn sampled(bias: Vec2, hours: f64, period_h: f64) -> Scenario {
    let mut s = preset("simulation-2").unwrap();
    s.duration_s = hours * 3600.0;
    s.surfacing_period_s = Some(period_h * 3600.0);
    s.bias = Bias::Constant {
        velocity: [bias.x, bias.y],
    };
    s
}

#[test]
fn jacobian_at_zero_bias_is_the_sensitivity_matrix() {
    let s = sampled(Vec2::zeros(), 21.0, 3.5);
    let run = simulate(&s).unwrap();
    // The fixes before the virtual vehicle's arrival (M is defined until then).
    let idx: Vec<usize> = run
        .fixes
        .iter()
        .map(|f| f.index)
        .filter(|&i| run.sensitivity_s[i].is_some())
        .collect();
    assert!(idx.len() >= 5);
    let (pos, jac) = positions_and_jacobian(&s, Vec2::zeros(), &idx).unwrap();
    for (k, (&i, j)) in idx.iter().zip(&jac).enumerate() {
        let m = run.sensitivity_s[i].unwrap();
        assert!((pos[k] - run.real_m[i]).norm() < 1e-9);
        assert!((j - m).norm() <= 1e-6 * m.norm().max(1.0), "fix {k}: J = {j}, M = {m}");
    }
}

#[test]
fn gauss_newton_converges_quadratically_the_chord_linearly() {
    let truth = Vec2::new(-0.0764, -0.0083) * 1.5;
    let s = sampled(truth, 21.0, 3.5);
    let run = simulate(&s).unwrap();
    let lin = estimate_constant_bias(&run, &run.fixes, 0.0).unwrap();
    let gn = gauss_newton_constant_bias(&s, &run, &run.fixes, lin.bias_m_s, 0.0, 6).unwrap();
    let errs: Vec<f64> = gn.iterations.iter().map(|i| (i.bias_m_s - truth).norm()).collect();
    let e0 = (lin.bias_m_s - truth).norm();
    eprintln!("linear LS error {e0:.3e}; Gauss–Newton errors {errs:?}");
    // Quadratic: each error at most C·(previous)², with one C for all steps.
    let c = errs[0] / (e0 * e0);
    assert!(errs[1] <= 2.0 * c * errs[0] * errs[0] + 1e-12, "{errs:?}");
    assert!(errs[1] < 1e-8 * truth.norm(), "{errs:?}");
    // The chord after as many iterations is still far off.
    let chord = chord_refine_constant_bias(&s, &run, &run.fixes, &lin, 2).unwrap();
    let ec = (chord.bias_m_s - truth).norm();
    assert!(ec > 1e3 * errs[1], "chord {ec:.3e} vs Gauss–Newton {:.3e}", errs[1]);
    // …and converges only linearly: its error shrinks by a roughly constant factor.
    let chord4 = chord_refine_constant_bias(&s, &run, &run.fixes, &lin, 4).unwrap();
    let ec4 = (chord4.bias_m_s - truth).norm();
    assert!(ec4 > 1e-6 * ec, "chord: {ec:.3e} after 2, {ec4:.3e} after 4");
    // The public refinement is the Gauss–Newton.
    let refined = refine_constant_bias(&s, &run, &run.fixes, &lin, 3).unwrap();
    assert!((refined.bias_m_s - truth).norm() < 1e-8 * truth.norm());
    assert!(refined.residual_rms_m < 1e-4, "{}", refined.residual_rms_m);
}

#[test]
fn covariance_at_the_estimate_matches_the_scatter_of_noisy_repeats() {
    // A strong bias (1.5 × the paper's), 21 fixes with 60 m noise: the GLS's
    // linearization at f = 0 (sensitivity and noise feedback) understates the
    // scatter of its estimates: trace ratio 1.35 over 1000 repeats (1.50 over
    // these 400), Gauss–Newton's at f̂ 1.02 (1.12 here).
    let truth = Vec2::new(-0.0764, -0.0083) * 1.5;
    let sigma = 60.0;
    let repeats = 400;
    let (mut gn_est, mut gls_est) = (Vec::new(), Vec::new());
    let (mut gn_cov, mut gls_cov) = (Mat2::zeros(), Mat2::zeros());
    for seed in 0..repeats {
        let mut s = sampled(truth, 21.0, 1.0);
        s.gps_noise_m = sigma;
        s.gps_seed = seed;
        let run = simulate(&s).unwrap();
        let lin = estimate_constant_bias(&run, &run.fixes, sigma).unwrap();
        let gn = refine_constant_bias(&s, &run, &run.fixes, &lin, 3).unwrap();
        gn_est.push(gn.bias_m_s);
        gls_est.push(lin.bias_m_s);
        gn_cov += gn.covariance / repeats as f64;
        gls_cov += lin.covariance / repeats as f64;
    }
    let n = repeats as f64;
    let scatter = |e: &[Vec2]| {
        let mean = e.iter().fold(Vec2::zeros(), |a, b| a + b) / n;
        let c = e
            .iter()
            .fold(Mat2::zeros(), |a, b| a + (b - mean) * (b - mean).transpose())
            / (n - 1.0);
        (mean, c)
    };
    let (gn_mean, gn_scatter) = scatter(&gn_est);
    let (_, gls_scatter) = scatter(&gls_est);
    let gn_ratio = gn_scatter.trace() / gn_cov.trace();
    let gls_ratio = gls_scatter.trace() / gls_cov.trace();
    eprintln!("scatter/covariance trace: Gauss–Newton {gn_ratio:.3}, GLS {gls_ratio:.3}");
    // 400 repeats: a sample covariance's trace is within ±18 % at ~2.5σ.
    assert!(
        (0.82..1.18).contains(&gn_ratio),
        "Gauss–Newton scatter/covariance trace ratio {gn_ratio}"
    );
    assert!(
        (gn_ratio - 1.0).abs() < (gls_ratio - 1.0).abs(),
        "GN {gn_ratio} vs GLS {gls_ratio}"
    );
    assert!(
        (gn_mean - truth).norm() < 4.0 * (gn_cov.trace() / n).sqrt(),
        "mean {gn_mean} vs {truth}"
    );
}

#[test]
fn noise_feedback_at_zero_bias_equals_the_simulations_gains() {
    // The simulation tracks ∂(x − z)(t_k)/∂n_j along the virtual path, which is
    // the real path at f = 0: the feedback recomputed along the real path must agree.
    let mut s = sampled(Vec2::zeros(), 14.0, 2.0);
    s.gps_noise_m = 10.0;
    let noisy = simulate(&s).unwrap();
    s.gps_noise_m = 0.0;
    let clean = simulate(&s).unwrap();
    let idx: Vec<usize> = noisy.fixes.iter().map(|f| f.index).collect();
    let gains = clpt_engine::estimation::gauss_newton::noise_gains(&s.prepare().unwrap(), &clean, Vec2::zeros(), &idx);
    assert_eq!(gains.len(), noisy.fixes.len());
    let mut largest = 0.0f64;
    for (k, (row, fix)) in gains.iter().zip(&noisy.fixes).enumerate() {
        assert_eq!(row.len(), fix.noise_gain.len(), "fix {k}");
        for (g, want) in row.iter().zip(&fix.noise_gain) {
            largest = largest.max(want.norm());
            assert!(
                (g - want).norm() <= 1e-6 * want.norm().max(1e-3),
                "fix {k}: {g} vs {want}"
            );
        }
    }
    assert!(
        largest > 0.1,
        "the feedback is not negligible here: largest gain {largest}"
    );
}
