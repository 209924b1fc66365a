//! The dive-by-dive bias and the Gauss–Markov Kalman filter against simulated
//! truth: exact without noise, and their ±2σ covering the truth in 95.45 % of
//! seeds (400 seeds: the count must lie within 3 binomial standard deviations,
//! 381.8 ± 12.5, so a covariance twice or half as large fails); the
//! integrated Ornstein–Uhlenbeck covariances against quadrature; and the
//! constant-bias GLS, whose covariance counts GPS noise only, far below 95 %
//! when the bias varies.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::estimation::dive::{Dive, dive_bias, dive_by_dive, dives_from_run};
use clpt_engine::estimation::estimate::estimate_constant_bias;
use clpt_engine::estimation::kalman::{GaussMarkovKalman, GaussMarkovModel, filter_dives};
use clpt_engine::presets::{PAPER_BIAS_M_S, preset};
use clpt_engine::{Bias, Scenario, simulate};

const SEEDS: u64 = 400;
/// 95.45 % of 400 and 3 binomial standard deviations (√(400 · 0.9545 · 0.0455) = 4.17).
const EXPECTED: f64 = 381.8;
const TOLERANCE: f64 = 12.5;

/// A glider far from its goal in the tidal model flow, 3.5 h dives for 28 h, GPS noise 10 m.
fn scenario(bias: Bias, gps_seed: u64) -> Scenario {
    let mut s = preset("simulation-2").unwrap();
    s.start = [14_000.0, 0.0];
    s.goal = [-16_000.0, -12_000.0];
    s.duration_s = 28.0 * 3600.0;
    s.surfacing_period_s = Some(3.5 * 3600.0);
    s.gps_noise_m = 10.0;
    s.gps_seed = gps_seed;
    s.bias = bias;
    s
}

fn gauss_markov(seed: u64) -> Bias {
    Bias::GaussMarkov {
        mean: PAPER_BIAS_M_S,
        std_m_s: 0.03,
        tau_s: 6.0 * 3600.0,
        seed,
    }
}

/// The time mean of the realised bias over `[t0, t1]` (trapezoid on a 15 s grid:
/// exact for the piecewise-linear realisation on the half-step grid).
fn mean_bias(s: &Scenario, t0: f64, t1: f64) -> Vec2 {
    let p = s.prepare().unwrap();
    let n = ((t1 - t0) / 15.0).round() as usize;
    let h = (t1 - t0) / n as f64;
    let mut acc = Vec2::zeros();
    for k in 0..=n {
        let w = if k == 0 || k == n { 0.5 } else { 1.0 };
        acc += p.bias.velocity(clpt_engine::Vec2::zeros(), t0 + k as f64 * h) * w;
    }
    acc * h / (t1 - t0)
}

fn covered(est: Vec2, cov: &Mat2, truth: Vec2) -> [bool; 2] {
    [0, 1].map(|c| (est[c] - truth[c]).abs() <= 2.0 * cov[(c, c)].sqrt())
}

#[test]
fn noise_free_dives_recover_a_constant_bias_exactly() {
    let mut s = scenario(
        Bias::Constant {
            velocity: PAPER_BIAS_M_S,
        },
        1,
    );
    s.gps_noise_m = 0.0;
    let p = s.prepare().unwrap();
    let run = simulate(&s).unwrap();
    let est = dive_by_dive(&p, &run).unwrap();
    assert_eq!(est.len(), 8);
    for e in &est {
        let err = (e.bias_m_s - Vec2::new(PAPER_BIAS_M_S[0], PAPER_BIAS_M_S[1])).norm();
        // The same RK4 path as the simulation's real vehicle: round-off only.
        assert!(err < 1e-10, "dive at {} s: error {err} m/s", e.t0_s);
        assert_eq!(e.covariance, Mat2::zeros());
    }
    // The dead reckoning alone (ignoring ∫F_M) would be wrong by the model flow, ~0.1 m/s.
    let d = dives_from_run(&run)[3];
    let naive = (d.fix1_m - d.fix0_m) / (d.t1_s - d.t0_s) - d.through_water_m_s;
    assert!((naive - Vec2::new(PAPER_BIAS_M_S[0], PAPER_BIAS_M_S[1])).norm() > 0.02);
}

#[test]
fn in_a_uniform_flow_the_estimate_is_displacement_minus_dead_reckoning_minus_drift() {
    let flow = clpt_engine::flows::flow::constant([0.15, 0.03])
        .field("f", 1e4)
        .unwrap();
    let dive = Dive {
        t0_s: 100.0,
        t1_s: 12_700.0,
        fix0_m: Vec2::new(-20_000.0, 8_000.0),
        fix1_m: Vec2::new(-17_000.0, 7_000.0),
        through_water_m_s: Vec2::new(0.2, -0.1),
    };
    let e = dive_bias(&flow, &dive, 10.0, 30.0).unwrap();
    let dt = 12_600.0;
    let want = Vec2::new(3000.0, -1000.0) / dt - Vec2::new(0.2, -0.1) - Vec2::new(0.15, 0.03);
    assert!((e.bias_m_s - want).norm() < 1e-12, "{} vs {want}", e.bias_m_s);
    // Two fixes of 10 m noise: each component's variance 2 σ² / Δt².
    let var = 2.0 * 100.0 / (dt * dt);
    assert!((e.covariance - Mat2::identity() * var).norm() < 1e-12 * var);
}

#[test]
fn dive_estimates_cover_the_dive_mean_in_95_percent_of_seeds() {
    let mut hits = [0usize; 2];
    let mut err_sum = Vec2::zeros();
    for seed in 0..SEEDS {
        let s = scenario(gauss_markov(1000 + seed), seed);
        let p = s.prepare().unwrap();
        let run = simulate(&s).unwrap();
        let est = dive_by_dive(&p, &run).unwrap();
        let e = &est[4];
        let truth = mean_bias(&s, e.t0_s, e.t1_s);
        for (h, c) in hits.iter_mut().zip(covered(e.bias_m_s, &e.covariance, truth)) {
            *h += usize::from(c);
        }
        err_sum += e.bias_m_s - truth;
    }
    for h in hits {
        assert!(
            (h as f64 - EXPECTED).abs() <= TOLERANCE,
            "±2σ covered the dive mean in {h} of {SEEDS}"
        );
    }
    let mean_err = err_sum / SEEDS as f64;
    // σ of one estimate ≈ √2 · 10 m / 12600 s = 1.1e-3 m/s; its mean over 400 seeds ≈ 5.6e-5.
    assert!(mean_err.norm() < 2.5e-4, "mean error {mean_err}");
}

#[test]
fn kalman_covers_the_bias_at_the_last_fix_and_gls_does_not() {
    let model = GaussMarkovModel {
        mean_m_s: Vec2::zeros(),
        mean_std_m_s: 0.2,
        std_m_s: 0.03,
        tau_s: 6.0 * 3600.0,
    };
    let (mut kf_hits, mut gls_hits) = ([0usize; 2], [0usize; 2]);
    let (mut kf_sq, mut gls_sq) = (0.0, 0.0);
    for seed in 0..SEEDS {
        let s = scenario(gauss_markov(5000 + seed), seed);
        let p = s.prepare().unwrap();
        let run = simulate(&s).unwrap();
        let dives = dive_by_dive(&p, &run).unwrap();
        let kf = filter_dives(model, &dives, s.gps_noise_m).unwrap();
        let last = kf.last().unwrap();
        let truth = p.bias.velocity(clpt_engine::Vec2::zeros(), last.t_s);
        for (h, c) in kf_hits.iter_mut().zip(covered(last.bias_m_s, &last.covariance, truth)) {
            *h += usize::from(c);
        }
        kf_sq += (last.bias_m_s - truth).norm_squared();
        // The constant-bias GLS from the same fixes, against the window's mean bias.
        let gls = estimate_constant_bias(&run, &run.fixes, s.gps_noise_m).unwrap();
        let window = mean_bias(&s, 0.0, s.duration_s);
        for (h, c) in gls_hits.iter_mut().zip(covered(gls.bias_m_s, &gls.covariance, window)) {
            *h += usize::from(c);
        }
        gls_sq += (gls.bias_m_s - window).norm_squared();
    }
    for h in kf_hits {
        assert!(
            (h as f64 - EXPECTED).abs() <= TOLERANCE,
            "Kalman ±2σ covered f in {h} of {SEEDS}"
        );
    }
    for h in gls_hits {
        assert!(
            h < 200,
            "GLS ±2σ covered the window mean in {h} of {SEEDS}: it should be over-confident"
        );
    }
    eprintln!(
        "coverage: Kalman {kf_hits:?}, GLS {gls_hits:?} of {SEEDS}; RMS error: Kalman {:.4} m/s (f at the last fix), GLS {:.4} m/s (window mean)",
        (kf_sq / SEEDS as f64).sqrt(),
        (gls_sq / SEEDS as f64).sqrt()
    );
}

#[test]
fn integrated_gauss_markov_covariances_match_quadrature() {
    let m = GaussMarkovModel {
        mean_m_s: Vec2::zeros(),
        mean_std_m_s: 0.0,
        std_m_s: 0.02,
        tau_s: 5000.0,
    };
    let (s2, tau) = (m.std_m_s * m.std_m_s, m.tau_s);
    // Conditional covariance of the OU process given g(0): σ² (e^{−|s−t|/τ} − e^{−(s+t)/τ}).
    let k = |s: f64, t: f64| s2 * ((-(s - t).abs() / tau).exp() - (-(s + t) / tau).exp());
    for delta in [600.0, 12_600.0, 40_000.0] {
        let n = 1500;
        let h = delta / n as f64;
        let mid = |i: usize| (i as f64 + 0.5) * h;
        let mut var_int = 0.0;
        for i in 0..n {
            for j in 0..n {
                var_int += k(mid(i), mid(j));
            }
        }
        var_int *= h * h;
        let cov: f64 = (0..n).map(|i| k(delta, mid(i))).sum::<f64>() * h;
        let (vg, c, vi) = m.interval_noise(delta);
        assert!((vg - k(delta, delta)).abs() < 1e-12 * s2);
        assert!((c / cov - 1.0).abs() < 1e-5, "Δ = {delta}: {c} vs {cov}");
        assert!((vi / var_int - 1.0).abs() < 1e-5, "Δ = {delta}: {vi} vs {var_int}");
    }
    // Short intervals use the series form: continuous with the closed form.
    let (_, _, a) = m.interval_noise(4.99);
    let (_, _, b) = m.interval_noise(5.01);
    assert!(a > 0.0 && b > a && (b / a - 1.0) < 0.02, "{a} {b}");
}

#[test]
fn forecast_relaxes_to_the_mean_and_its_variance_grows() {
    let model = GaussMarkovModel {
        mean_m_s: Vec2::new(0.1, 0.0),
        mean_std_m_s: 0.01,
        std_m_s: 0.03,
        tau_s: 3600.0,
    };
    let mut kf = GaussMarkovKalman::new(model, 0.0, 0.0).unwrap();
    // A precise mean over the first hour, well above the prior mean.
    kf.update_mean(3600.0, Vec2::new(0.16, 0.0), &(Mat2::identity() * 1e-8))
        .unwrap();
    let now = kf.estimate();
    assert!(now.bias_m_s.x > 0.13, "{}", now.bias_m_s);
    let later = kf.forecast(3600.0 + 20.0 * 3600.0);
    assert!(
        (later.bias_m_s.x - later.mean_m_s.x).abs() < 1e-8 * 0.1,
        "e^-20 of the anomaly is left"
    );
    assert!(later.covariance[(0, 0)] > now.covariance[(0, 0)]);
    // Far ahead: Var μ̂ + σ².
    let want = later.mean_covariance[(0, 0)] + 0.03 * 0.03;
    assert!((later.covariance[(0, 0)] / want - 1.0).abs() < 1e-6);
    assert!(kf.predict_to(0.0).is_err(), "the filter does not run backwards");
}

#[test]
fn kalman_covers_the_bias_when_gps_noise_dominates() {
    // 200 m GPS noise, a slow and weak Gauss–Markov part: the dives' noise
    // (≈ 0.022 m/s each, consecutive dives anti-correlated through their shared
    // fix) dominates, so ignoring the shared fix would misstate the covariance.
    let model = GaussMarkovModel {
        mean_m_s: Vec2::zeros(),
        mean_std_m_s: 0.2,
        std_m_s: 0.005,
        tau_s: 2.0 * 86_400.0,
    };
    let mut hits = [0usize; 2];
    for seed in 0..SEEDS {
        let mut s = scenario(
            Bias::GaussMarkov {
                mean: PAPER_BIAS_M_S,
                std_m_s: model.std_m_s,
                tau_s: model.tau_s,
                seed: 9000 + seed,
            },
            seed,
        );
        s.gps_noise_m = 200.0;
        let p = s.prepare().unwrap();
        let run = simulate(&s).unwrap();
        let dives = dive_by_dive(&p, &run).unwrap();
        let last = *filter_dives(model, &dives, s.gps_noise_m).unwrap().last().unwrap();
        let truth = p.bias.velocity(clpt_engine::Vec2::zeros(), last.t_s);
        for (h, c) in hits.iter_mut().zip(covered(last.bias_m_s, &last.covariance, truth)) {
            *h += usize::from(c);
        }
    }
    for h in hits {
        assert!(
            (h as f64 - EXPECTED).abs() <= TOLERANCE,
            "Kalman ±2σ covered f in {h} of {SEEDS}"
        );
    }
}
