//! The estimate the app and `clpt estimate` show (`estimation::shown`): its
//! ±2σ interval covers the truth in 93–97 % of 1000 seeds for a constant bias
//! with GPS noise (Gauss–Newton) and for a Gauss–Markov bias with the Kalman
//! filter, where the linear fit's covers it in almost none, whether the glider
//! steers with `F_M` or with its previous dive's current; without noise
//! Gauss–Newton is exact; residuals beyond GPS noise widen the ±.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::estimation::estimate::estimate_constant_bias;
use clpt_engine::estimation::shown::{Estimator, Method, chi2_quantile_99, estimate_bias, linear_estimate};
use clpt_engine::presets::{PAPER_BIAS_M_S, preset};
use clpt_engine::scenario::RealSteering;
use clpt_engine::simulation::simulate::simulate_prepared;
use clpt_engine::{Bias, Scenario};

/// Seeds per coverage test: the binomial standard deviation of a 95.45 %
/// coverage is then 0.66 %, so the 93–97 % band is ±3 of them (400 seeds gave
/// 92.2 % for one set of seeds and 96.8 % for another: too few).
const SEEDS: u64 = 1000;

/// Simulation I with the paper's constant bias, 3 h surfacings and 10 m GPS noise.
fn simulation_1(gps_seed: u64) -> Scenario {
    let mut s = preset("simulation-1").unwrap();
    s.surfacing_period_s = Some(3.0 * 3600.0);
    s.gps_noise_m = 10.0;
    s.gps_seed = gps_seed;
    s
}

fn covered(est: Vec2, cov: &Mat2, truth: Vec2) -> [bool; 2] {
    [0, 1].map(|c| (est[c] - truth[c]).abs() <= 2.0 * cov[(c, c)].sqrt())
}

fn share(hits: usize) -> f64 {
    hits as f64 / SEEDS as f64
}

#[test]
fn chi2_quantiles_are_within_a_percent() {
    // The 99 % points of χ² (tables): 2, 10, 30 and 100 degrees of freedom.
    for (k, q) in [(2, 9.2103), (10, 23.2093), (30, 50.8922), (100, 135.807)] {
        let got = chi2_quantile_99(k);
        assert!((got / q - 1.0).abs() < 0.01, "k = {k}: {got} vs {q}");
    }
}

#[test]
fn without_noise_gauss_newton_recovers_the_bias_the_linear_fit_misses() {
    let mut s = simulation_1(0);
    s.gps_noise_m = 0.0;
    let p = s.prepare().unwrap();
    let run = simulate_prepared(&p).unwrap();
    let truth = Vec2::from(PAPER_BIAS_M_S);
    let lin = linear_estimate(&run, 0.0).unwrap();
    let gn = estimate_bias(&p, &run, Estimator::Constant).unwrap().unwrap();
    assert_eq!(gn.method, Method::GaussNewton);
    let (e_lin, e_gn) = ((lin.bias_m_s - truth).norm(), (gn.bias_m_s - truth).norm());
    eprintln!(
        "linear fit off by {e_lin:.3e} m/s, Gauss–Newton by {e_gn:.3e} m/s in {} iterations",
        gn.iterations
    );
    assert!(e_lin > 1e-3, "the linear fit is biased here: {e_lin}");
    assert!(e_gn < 1e-7, "Gauss–Newton: {e_gn}");
    assert!(gn.iterations <= 4, "{}", gn.iterations);
}

#[test]
fn with_previous_dive_steering_gauss_newton_recovers_the_bias_too() {
    let mut s = simulation_1(0);
    s.gps_noise_m = 0.0;
    s.real_steering = RealSteering::PreviousDiveCurrent;
    let p = s.prepare().unwrap();
    let run = simulate_prepared(&p).unwrap();
    let truth = Vec2::from(PAPER_BIAS_M_S);
    let lin = linear_estimate(&run, 0.0).unwrap();
    let gn = estimate_bias(&p, &run, Estimator::Constant).unwrap().unwrap();
    let (e_lin, e_gn) = ((lin.bias_m_s - truth).norm(), (gn.bias_m_s - truth).norm());
    eprintln!("previous-dive steering: linear fit off by {e_lin:.3e} m/s, Gauss–Newton by {e_gn:.3e} m/s");
    // The linear fit is the tangent-linear model's: off by the second-order residual only.
    assert!(e_lin < 5e-3, "linear fit: {e_lin}");
    assert!(e_gn < 1e-7, "Gauss–Newton: {e_gn}");
}

#[test]
fn gauss_newton_covers_a_constant_bias_in_95_percent_of_seeds() {
    coverage_of_a_constant_bias(RealSteering::Model);
}

#[test]
fn gauss_newton_covers_a_constant_bias_in_95_percent_of_seeds_with_previous_dive_steering() {
    coverage_of_a_constant_bias(RealSteering::PreviousDiveCurrent);
}

fn coverage_of_a_constant_bias(steering: RealSteering) {
    let truth = Vec2::from(PAPER_BIAS_M_S);
    let (mut gn_hits, mut lin_hits, mut scaled) = ([0usize; 2], [0usize; 2], 0);
    for seed in 0..SEEDS {
        let mut s = simulation_1(seed);
        s.real_steering = steering;
        let p = s.prepare().unwrap();
        let run = simulate_prepared(&p).unwrap();
        let gn = estimate_bias(&p, &run, Estimator::Constant).unwrap().unwrap();
        let lin = estimate_constant_bias(&run, &run.fixes, s.gps_noise_m).unwrap();
        for (h, c) in gn_hits.iter_mut().zip(covered(gn.bias_m_s, &gn.covariance, truth)) {
            *h += usize::from(c);
        }
        for (h, c) in lin_hits.iter_mut().zip(covered(lin.bias_m_s, &lin.covariance, truth)) {
            *h += usize::from(c);
        }
        scaled += usize::from(gn.covariance_scale > 1.0);
    }
    eprintln!(
        "{steering:?}: ±2σ coverage over {SEEDS} seeds: Gauss–Newton {:.1} % / {:.1} %, linear fit {:.1} % / {:.1} %; ± widened in {scaled}",
        100.0 * share(gn_hits[0]),
        100.0 * share(gn_hits[1]),
        100.0 * share(lin_hits[0]),
        100.0 * share(lin_hits[1])
    );
    for h in gn_hits {
        assert!((0.93..=0.97).contains(&share(h)), "Gauss–Newton covered {h} of {SEEDS}");
    }
    assert!(
        lin_hits.iter().any(|&h| share(h) < 0.5),
        "the linear fit is biased: {lin_hits:?}"
    );
    // The residuals exceed the 99 % point of χ² in about 1 % of seeds when the noise is as stated.
    assert!(scaled <= 20, "widened in {scaled} of {SEEDS}");
}

/// A glider far from its goal in the tidal model flow, 3.5 h dives for 28 h, GPS noise 10 m
/// (the Kalman filter's own test case).
fn gauss_markov_scenario(seed: u64) -> Scenario {
    let mut s = preset("simulation-2").unwrap();
    s.start = [14_000.0, 0.0];
    s.goal = [-16_000.0, -12_000.0];
    s.duration_s = 28.0 * 3600.0;
    s.surfacing_period_s = Some(3.5 * 3600.0);
    s.gps_noise_m = 10.0;
    s.gps_seed = seed;
    s.bias = Bias::GaussMarkov {
        mean: PAPER_BIAS_M_S,
        std_m_s: 0.03,
        tau_s: 6.0 * 3600.0,
        seed: 7000 + seed,
    };
    s
}

#[test]
fn the_kalman_estimate_covers_a_gauss_markov_bias_and_the_constant_one_widens() {
    let estimator = Estimator::gauss_markov_default();
    let (mut kf_hits, mut widened) = ([0usize; 2], 0);
    for seed in 0..SEEDS {
        let s = gauss_markov_scenario(seed);
        let p = s.prepare().unwrap();
        let run = simulate_prepared(&p).unwrap();
        let kf = estimate_bias(&p, &run, estimator).unwrap().unwrap();
        assert_eq!(kf.method, Method::Kalman);
        let at = kf.at_s.unwrap();
        assert!(
            run.fixes.iter().any(|f| f.t_s == at),
            "f at a fix (the last dive's end): {at}"
        );
        let truth = p.bias.velocity(Vec2::zeros(), at);
        for (h, c) in kf_hits.iter_mut().zip(covered(kf.bias_m_s, &kf.covariance, truth)) {
            *h += usize::from(c);
        }
        if seed < 40 {
            // The constant-bias estimate on the same fixes: its residuals show the variation.
            let gn = estimate_bias(&p, &run, Estimator::Constant).unwrap().unwrap();
            widened += usize::from(gn.covariance_scale > 1.0);
        }
    }
    eprintln!(
        "Kalman ±2σ coverage over {SEEDS} seeds: {:.1} % / {:.1} %; constant-bias ± widened in {widened} of 40",
        100.0 * share(kf_hits[0]),
        100.0 * share(kf_hits[1])
    );
    for h in kf_hits {
        assert!((0.93..=0.97).contains(&share(h)), "Kalman covered {h} of {SEEDS}");
    }
    assert!(widened >= 30, "the constant-bias ± widened in only {widened} of 40");
}

#[test]
fn a_bad_estimator_is_refused_by_field() {
    let s = simulation_1(0);
    let p = s.prepare().unwrap();
    let run = simulate_prepared(&p).unwrap();
    for (e, field) in [
        (
            Estimator::GaussMarkov {
                std_m_s: -1.0,
                tau_s: 3600.0,
            },
            "estimator.std_m_s",
        ),
        (
            Estimator::GaussMarkov {
                std_m_s: 0.03,
                tau_s: f64::NAN,
            },
            "estimator.tau_s",
        ),
    ] {
        let err = estimate_bias(&p, &run, e).unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
}
