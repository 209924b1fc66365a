//! The Gauss–Markov bias: its realisation has the mean, variance and
//! autocorrelation its parameters say, and the same seed gives the same bias.

use clpt_engine::base::geom::Vec2;
use clpt_engine::flows::bias::gauss_markov_series;
use clpt_engine::{Bias, BiasField};

#[test]
fn sample_statistics_match_parameters() {
    let (mean, sigma, tau, step) = (Vec2::new(-0.0764, -0.0083), 0.03, 3_600.0, 180.0);
    let n = 400_000;
    let xs = gauss_markov_series(mean, sigma, tau, step, n, 7);
    let lag = (tau / step) as usize;
    // Effective number of independent samples for an AR(1) with φ = e^{−step/τ}.
    let phi = (-step / tau).exp();
    let n_eff = n as f64 * (1.0 - phi) / (1.0 + phi);
    for c in 0..2 {
        let v: Vec<f64> = xs.iter().map(|p| p[c]).collect();
        let m = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        let cov_lag = (0..n - lag).map(|k| (v[k] - m) * (v[k + lag] - m)).sum::<f64>() / (n - lag) as f64;
        let rho = cov_lag / var;
        let se_mean = sigma / n_eff.sqrt();
        assert!(
            (m - mean[c]).abs() < 4.0 * se_mean,
            "mean {m} vs {} (se {se_mean})",
            mean[c]
        );
        assert!(
            (var / (sigma * sigma) - 1.0).abs() < 4.0 * (2.0 / n_eff).sqrt(),
            "variance ratio {}",
            var / (sigma * sigma)
        );
        assert!(
            (rho - (-1.0f64).exp()).abs() < 4.0 / n_eff.sqrt(),
            "lag-τ autocorrelation {rho} vs e^-1"
        );
    }
}

#[test]
fn same_seed_same_bias_and_other_seed_differs() {
    let b = |seed| Bias::GaussMarkov {
        mean: [0.0, 0.0],
        std_m_s: 0.02,
        tau_s: 7200.0,
        seed,
    };
    let f1 = b(3).field("bias", 86_400.0, 60.0).unwrap();
    let f2 = b(3).field("bias", 86_400.0, 60.0).unwrap();
    let f3 = b(4).field("bias", 86_400.0, 60.0).unwrap();
    assert_eq!(f1, f2);
    assert!((f1.velocity(Vec2::zeros(), 40_000.0) - f3.velocity(Vec2::zeros(), 40_000.0)).norm() > 0.0);
}

#[test]
fn sampled_bias_interpolates_linearly_and_covers_the_run() {
    let f = Bias::GaussMarkov {
        mean: [0.1, 0.0],
        std_m_s: 0.02,
        tau_s: 7200.0,
        seed: 1,
    }
    .field("bias", 3600.0, 60.0)
    .unwrap();
    let BiasField::Sampled { step_s, values } = &f else {
        panic!("sampled")
    };
    assert_eq!(*step_s, 30.0);
    assert!(values.len() as f64 * step_s >= 3600.0 + 30.0);
    let mid = f.velocity(Vec2::zeros(), 45.0);
    assert!((mid - (values[1] + values[2]) * 0.5).norm() < 1e-15);
    assert!(f.velocity(Vec2::zeros(), 3600.0).iter().all(|x| x.is_finite()));
}
