//! The synthetic field case: a truth that 7 days cannot resolve, flow error
//! sampled per dive with noise, the window-mean (hindcast) constant bias, a
//! glider far from its goal inside the presets' frame, and RMS figures as a
//! distribution over seeds.

use clpt_engine::base::geom::Vec2;
use clpt_engine::estimation::harmonics::rayleigh_length_s;
use clpt_engine::flows::tide::{rad_per_s_from_deg_per_h, speed_deg_per_h};
use clpt_engine::presets::{FIELD_CASE_SEED, preset};
use clpt_engine::studies::field::{
    self, DIVE_S, FLOW_ERROR_NOISE_M_S, Quartiles, WINDOW_S, field_case, field_statistics, truth_constituents,
};

fn omega(name: &str) -> f64 {
    rad_per_s_from_deg_per_h(speed_deg_per_h(name).unwrap())
}

#[test]
fn the_truth_holds_constituents_seven_days_cannot_separate() {
    let names: Vec<String> = truth_constituents().into_iter().map(|c| c.name).collect();
    assert_eq!(names, ["M2", "S2", "N2", "K1", "O1"]);
    let week = 7.0 * 86_400.0;
    for (a, b) in [("M2", "S2"), ("M2", "N2"), ("K1", "O1")] {
        assert!(rayleigh_length_s(omega(a), omega(b)) > week, "{a}/{b}");
    }
    let fc = field_case(3).unwrap();
    let fitted: Vec<&str> = fc.fit.constituents.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        fitted,
        ["M2", "K1"],
        "the Rayleigh criterion's choice below the dives' Nyquist period (7 h)"
    );
    assert_eq!(fc.history.t_s.len(), 48, "7 days of 3.5 h dives");
    assert_eq!(fc.window_samples.t_s.len(), 8);
}

#[test]
fn flow_error_samples_are_dive_means_plus_noise() {
    // Independently of the field module: the dive means of the scenario's own bias.
    let mut resid = Vec::new();
    for seed in 1..=40 {
        let fc = field_case(seed).unwrap();
        let p = fc.scenario.prepare().unwrap();
        for (k, &t_mid) in fc.window_samples.t_s.iter().enumerate() {
            let (a, b) = (t_mid - 0.5 * DIVE_S, t_mid + 0.5 * DIVE_S);
            let n = 2520;
            let h = (b - a) / n as f64;
            let mean = (0..=n)
                .map(|i| {
                    p.bias.velocity(clpt_engine::Vec2::zeros(), a + i as f64 * h)
                        * if i == 0 || i == n { 0.5 } else { 1.0 }
                })
                .fold(Vec2::zeros(), |s, v| s + v)
                * (h / (b - a));
            resid.push(fc.window_samples.u[k] - mean.x);
            resid.push(fc.window_samples.v[k] - mean.y);
        }
    }
    let n = resid.len() as f64;
    let m = resid.iter().sum::<f64>() / n;
    let sd = (resid.iter().map(|r| (r - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // 640 values: the sample std is within ±8 % of 1 cm/s at 3σ, the mean within 3σ/√n.
    assert!((sd / FLOW_ERROR_NOISE_M_S - 1.0).abs() < 0.085, "noise std {sd}");
    assert!(m.abs() < 3.0 * FLOW_ERROR_NOISE_M_S / n.sqrt(), "noise mean {m}");
}

#[test]
fn the_constant_bias_is_the_window_mean_of_the_samples() {
    let fc = field_case(FIELD_CASE_SEED).unwrap();
    let n = fc.window_samples.t_s.len() as f64;
    let mean = Vec2::new(
        fc.window_samples.u.iter().sum::<f64>() / n,
        fc.window_samples.v.iter().sum::<f64>() / n,
    );
    assert_eq!(fc.window_mean_m_s, mean);
    assert!(fc.window_samples.t_s.iter().all(|&t| t > 0.0 && t < WINDOW_S));
    // The prediction of a constant bias is M(t) f.
    for (k, &t) in fc.fix_times_s.iter().enumerate() {
        let i = fc.run.times_s.iter().position(|&x| x == t).unwrap();
        let m = fc.run.sensitivity_s[i].unwrap();
        assert!((fc.predicted_constant_m[k] - m * mean).norm() < 1e-6 * (m * mean).norm());
    }
    // The history's samples end where the window begins.
    assert!(fc.history.t_s.iter().all(|&t| t < 0.0));
    assert_eq!(fc.scenario, preset("field-case").unwrap());
}

#[test]
fn the_glider_stays_far_from_its_goal_and_inside_the_frame() {
    // docs/cli.md and docs/estimation.md: "more than 13 km from its goal for the whole window", seeds 1–60.
    for seed in 1..=60 {
        let fc = field_case(seed).unwrap();
        assert!(fc.run.arrival_real_s.is_none() && fc.run.arrival_virtual_s.is_none());
        let nearest = fc.distance_to_goal_m.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(nearest > 13_000.0, "seed {seed}: {nearest} m from the goal");
        // Far from the goal the linearization holds: with the true f(t) the
        // prediction misses by a small fraction of the error itself.
        let worst_error = fc.observed_m.iter().map(|e| e.norm()).fold(0.0, f64::max);
        let floor = fc.rms_truth_m.unwrap();
        assert!(
            floor < 0.05 * worst_error,
            "seed {seed}: floor {floor} m vs |e| ≤ {worst_error} m"
        );
        let goal = Vec2::new(fc.scenario.goal[0], fc.scenario.goal[1]);
        let far = fc
            .run
            .real_m
            .iter()
            .chain(&fc.run.virtual_m)
            .chain([&goal])
            .map(|p| p.norm())
            .fold(0.0, f64::max);
        assert!(far <= 25_000.0, "seed {seed}: {far} m from the presets' origin");
    }
}

#[test]
fn quartiles_are_numpys_default_percentiles() {
    // numpy.percentile([4, 1, 3, 2], [25, 50, 75]) = [1.75, 2.5, 3.25].
    let q = Quartiles::of(&[4.0, 1.0, 3.0, 2.0]).unwrap();
    assert_eq!((q.q1, q.median, q.q3), (1.75, 2.5, 3.25));
    let q = Quartiles::of(&[5.0]).unwrap();
    assert_eq!((q.q1, q.median, q.q3), (5.0, 5.0, 5.0));
    assert!(Quartiles::of(&[]).is_none() && Quartiles::of(&[1.0, f64::NAN]).is_none());
}

#[test]
fn statistics_over_seeds_and_the_truth_floor() {
    let st = field_statistics(1..=20).unwrap();
    assert_eq!(st.seeds.len(), 20);
    let one = field_case(7).unwrap();
    let row = st.seeds.iter().find(|r| r.seed == 7).unwrap();
    assert_eq!(Some(row.constant_m), one.rms_constant_m);
    assert_eq!(Some(row.forecast_m), one.rms_forecast_m);
    assert_eq!(Some(row.truth_m), one.rms_truth_m);
    assert_eq!(Some(row.dive_m), one.rms_dive_m);
    let col = |f: fn(&field::SeedRms) -> f64| st.seeds.iter().map(f).collect::<Vec<f64>>();
    assert_eq!(Quartiles::of(&col(|r| r.constant_m)), Some(st.constant_m));
    assert_eq!(Quartiles::of(&col(|r| r.forecast_m)), Some(st.forecast_m));
    let beats = st.seeds.iter().filter(|r| r.forecast_m < r.constant_m).count() as f64 / 20.0;
    assert_eq!(st.forecast_beats_constant, beats);
    // With the true f(t), only linearization error and GPS noise remain.
    assert!(
        st.truth_m.median < 0.5 * st.constant_m.median,
        "{:?} vs {:?}",
        st.truth_m,
        st.constant_m
    );
    assert!(st.truth_m.median < 0.5 * st.forecast_m.median);
}
