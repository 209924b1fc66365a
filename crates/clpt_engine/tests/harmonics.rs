//! Harmonic analysis: exact recovery on noise-free data, the ellipse
//! convention shared with the scenario file, the Rayleigh criterion, and
//! malformed CSV refused by line.

use clpt_engine::EngineError;
use clpt_engine::base::geom::Vec2;
use clpt_engine::estimation::harmonics::{Series, auto_constituents, fit};
use clpt_engine::flows::tide::{Constituent, HarmonicSeries};

fn constituent(name: &str, major: f64, minor: f64, inc: f64, phase: f64) -> Constituent {
    Constituent {
        name: name.into(),
        major,
        minor,
        inclination_deg: inc,
        phase_deg: phase,
        period_h: None,
    }
}

fn synthetic(cs: &[Constituent], mean: [f64; 2], t0_s: f64, hours: usize) -> Series {
    let hs = HarmonicSeries::from_constituents(cs, "test").unwrap();
    let mut s = Series::default();
    for k in 0..=hours {
        let t = t0_s + k as f64 * 3600.0;
        let v = Vec2::new(mean[0], mean[1]) + hs.value(t);
        s.t_s.push(t);
        s.u.push(v.x);
        s.v.push(v.y);
    }
    s
}

#[test]
fn recovers_synthetic_constituents_exactly() {
    let truth = [
        constituent("M2", 0.12, 0.02, 30.0, 40.0),
        constituent("K1", 0.05, -0.015, 120.0, 250.0),
        constituent("M4", 0.02, 0.005, 75.0, 300.0),
        constituent("O1", 0.03, 0.0, 10.0, 100.0),
    ];
    // 30 days of hourly data, not starting at t = 0: phases refer to t_s = 0.
    let s = synthetic(&truth, [-0.0764, -0.0083], 5.0e5, 30 * 24);
    let names: Vec<String> = truth.iter().map(|c| c.name.clone()).collect();
    let f = fit(&s, &names).unwrap();
    assert!(
        (f.mean[0] + 0.0764).abs() < 1e-12 && (f.mean[1] + 0.0083).abs() < 1e-12,
        "{:?}",
        f.mean
    );
    for (got, want) in f.constituents.iter().zip(&truth) {
        assert_eq!(got.name, want.name);
        assert!((got.major - want.major).abs() < 1e-10, "{got:?}");
        assert!((got.minor - want.minor).abs() < 1e-10, "{got:?}");
        assert!((got.inclination_deg - want.inclination_deg).abs() < 1e-7, "{got:?}");
        assert!((got.phase_deg - want.phase_deg).abs() < 1e-7, "{got:?}");
    }
    assert!(f.residual_rms_m_s < 1e-12 && f.variance_explained > 1.0 - 1e-12);
    // Forecast: the fit evaluated past the record equals the truth.
    let hs = HarmonicSeries::from_constituents(&truth, "t").unwrap();
    let t = s.t_s.last().unwrap() + 28.0 * 3600.0;
    assert!((f.value(t) - (Vec2::new(-0.0764, -0.0083) + hs.value(t))).norm() < 1e-12);
}

#[test]
fn fit_pastes_back_as_a_bias_with_shifted_origin() {
    let truth = [constituent("M2", 0.1, 0.03, 60.0, 15.0)];
    let s = synthetic(&truth, [0.01, 0.0], 0.0, 10 * 24);
    let f = fit(&s, &["M2".to_string()]).unwrap();
    let t0 = 7.0 * 86_400.0;
    let bias = f.as_bias(t0).field("bias", 86_400.0, 60.0).unwrap();
    for h in [0.0, 3.3, 11.0, 27.9] {
        let t = h * 3600.0;
        assert!(
            (bias.velocity(clpt_engine::Vec2::zeros(), t) - f.value(t0 + t)).norm() < 1e-12,
            "at {h} h"
        );
    }
}

#[test]
fn rayleigh_criterion_refuses_unresolvable_pairs() {
    let s = synthetic(&[constituent("M2", 0.1, 0.0, 0.0, 0.0)], [0.0, 0.0], 0.0, 7 * 24);
    match fit(&s, &["M2".into(), "S2".into()]) {
        Err(EngineError::Input { message, .. }) => {
            assert!(message.contains("M2") && message.contains("S2"), "{message}");
            assert!(message.contains("14.8 days"), "{message}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert!(fit(&s, &["K1".into(), "O1".into()]).is_err());
    let auto = auto_constituents(7.0 * 86_400.0, 168);
    assert!(
        auto.contains(&"M2".to_string()) && auto.contains(&"K1".to_string()),
        "{auto:?}"
    );
    assert!(
        !auto.contains(&"S2".to_string()) && !auto.contains(&"O1".to_string()),
        "{auto:?}"
    );
    // Few samples: the unknowns of a component (mean, two per constituent) stay at most half of them.
    // The NGDAC test deployment's 6 currents in 17.5 h resolve M2 and M4 by length, but fit only M2.
    assert_eq!(auto_constituents(17.5 * 3600.0, 6), vec!["M2".to_string()]);
    assert!(auto_constituents(17.5 * 3600.0, 5).is_empty());
    let all = auto_constituents(30.0 * 86_400.0, usize::MAX);
    for samples in 0..50 {
        let some = auto_constituents(30.0 * 86_400.0, samples);
        let most = (samples / 2).saturating_sub(1) / 2;
        assert_eq!(some.len(), most.min(all.len()), "{samples} samples");
        assert_eq!(
            some[..],
            all[..some.len()],
            "{samples} samples: the first by importance"
        );
    }
    let long = auto_constituents(30.0 * 86_400.0, 720);
    assert!(
        long.contains(&"S2".to_string()) && long.contains(&"O1".to_string()),
        "{long:?}"
    );
    assert!(fit(&s, &auto).is_ok());
}

#[test]
fn malformed_csv_is_refused_by_line() {
    let cases = [
        ("t_s,u\n0,1\n", 1, "missing column \"v\""),
        ("t_s,u,v\n0,0.1,0.2\n3600,abc,0.1\n", 3, "not a finite number"),
        ("t_s,u,v\n0,0.1,0.2\n3600,0.1,0.1\n1800,0.1,0.1\n", 4, "must increase"),
        ("t_s,u,v\n0,0.1,0.2\n0,0.1,0.1\n", 3, "duplicate"),
        ("t_s,u,v\n0,0.1\n", 2, "missing value"),
        ("t_s,u,v\n", 2, "no samples"),
    ];
    for (text, line, what) in cases {
        match Series::from_csv(text, "flow.csv") {
            Err(EngineError::Input { line: l, message, .. }) => {
                assert_eq!(l, line, "{message}");
                assert!(message.contains(what), "{message}");
            }
            other => panic!("expected refusal of {text:?}, got {other:?}"),
        }
    }
    // Fewer samples than unknowns.
    let s = Series::from_csv("t_s,u,v\n0,0.1,0.2\n50000,0.1,0.1\n100000,0.2,0.1\n", "flow.csv").unwrap();
    match fit(&s, &["M2".into(), "K1".into()]) {
        Err(EngineError::Input { message, .. }) => assert!(message.contains("unknowns"), "{message}"),
        other => panic!("{other:?}"),
    }
}
