//! Glider tracks: both CSV layouts load, malformed lines are reported by
//! number, and a track of the real vehicle's own positions gives back the
//! observed error and the bias.

use clpt_engine::EngineError;
use clpt_engine::base::geom::Vec2;
use clpt_engine::estimation::track::{compare_track, read_track};
use clpt_engine::presets::preset;
use clpt_engine::simulate;

#[test]
fn both_layouts_load_and_agree() {
    let s = preset("simulation-1").unwrap();
    let o = s.origin.unwrap();
    let pts = [
        (0.0, Vec2::new(-20_000.0, 8_000.0)),
        (10_800.0, Vec2::new(-16_000.0, 6_100.0)),
    ];
    let mut metres = String::from("t_s,x_m,y_m\n");
    let mut degrees = String::from("t_s, lat_deg, lon_deg, note\n");
    for (t, p) in pts {
        metres += &format!("{t},{},{}\n", p.x, p.y);
        let (lat, lon) = o.lat_lon_from_local(p);
        degrees += &format!("{t}, {lat}, {lon}, surfacing\n");
    }
    let a = read_track(&metres, "m.csv", None).unwrap();
    let b = read_track(&degrees, "d.csv", Some(o)).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.t_s, y.t_s);
        assert!((x.position_m - y.position_m).norm() < 1e-6);
    }
}

#[test]
fn malformed_tracks_are_reported_by_line() {
    let o = preset("simulation-1").unwrap().origin;
    let cases = [
        ("t_s,x_m\n0,1\n", 1, "missing column"),
        ("t_s,x_m,y_m\n0,1,2\n3600,x,2\n", 3, "not a finite number"),
        ("t_s,x_m,y_m\n0,1,2\n0,1,2\n", 3, "times must increase"),
        ("t_s,x_m,y_m\n0,1\n", 2, "missing value"),
        ("t_s,x_m,y_m\n", 2, "no fixes"),
        // Found by fuzzing (fuzz/regressions/track_csv): degrees out of range projected to infinite metres.
        (
            "t_s,lat_deg,lon_deg\n0,33.6,-78.7\n\n3600,00,\"1e308\"\n",
            4,
            "lon_deg must be in [-180, 360], got 1e308",
        ),
        (
            "t_s,lat_deg,lon_deg\n0,91,-78.7\n",
            2,
            "lat_deg must be in [-90, 90], got 91.0",
        ),
    ];
    for (text, line, what) in cases {
        match read_track(text, "track.csv", o) {
            Err(EngineError::Input { line: l, message, .. }) => {
                assert_eq!(l, line, "{message}");
                assert!(message.contains(what), "{message}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
    assert!(
        read_track("t_s,lat_deg,lon_deg\n0,33.6,-78.7\n", "t.csv", None).is_err(),
        "degrees need an origin"
    );
}

#[test]
fn the_real_vehicles_own_track_gives_back_the_observed_error_and_bias() {
    let mut s = preset("simulation-1").unwrap();
    s.bias = clpt_engine::Bias::Constant {
        velocity: [-0.0015, 0.0008],
    };
    let run = simulate(&s).unwrap();
    let mut text = String::from("t_s,x_m,y_m\n");
    for k in (0..run.len()).step_by(360) {
        text += &format!("{},{},{}\n", run.times_s[k], run.real_m[k].x, run.real_m[k].y);
    }
    text += "999999,0,0\n";
    let track = read_track(&text, "t.csv", None).unwrap();
    let cmp = compare_track(&run, &track, 0.0);
    assert_eq!(cmp.outside, 1);
    for (f, e) in cmp.fixes.iter().zip(&cmp.observed_m) {
        assert!((e - run.err_obs(f.index)).norm() < 1e-9);
    }
    let b = cmp.bias.unwrap().bias_m_s;
    assert!((b - Vec2::new(-0.0015, 0.0008)).norm() < 1e-3 * 0.0017, "{b}");
}

/// The membership rule: the first fix in the run lies within 1 km + t × 0.5 m/s
/// of the virtual glider; otherwise nothing is estimated from the track.
#[test]
fn a_track_is_the_runs_only_when_its_glider_started_with_the_run() {
    use clpt_engine::estimation::track::{DRIFT_M_S, NotThisRun, START_TOLERANCE_M, TrackFix, belongs_to_run};
    let s = preset("simulation-1").unwrap();
    let run = simulate(&s).unwrap();
    // The real glider's own positions every 3 h, shifted by `d` (east).
    let shifted = |d: f64, from_k: usize| -> Vec<TrackFix> {
        (from_k..run.len())
            .step_by(360)
            .map(|k| TrackFix {
                t_s: run.times_s[k],
                position_m: run.real_m[k] + Vec2::new(d, 0.0),
            })
            .collect()
    };
    assert_eq!(belongs_to_run(&run, &shifted(0.0, 0)), Ok(()));
    assert_eq!(belongs_to_run(&run, &shifted(0.99 * START_TOLERANCE_M, 0)), Ok(()));
    // 1.5 km away at t = 0: refused, with the distance and the allowance named.
    let away = shifted(1500.0, 0);
    match belongs_to_run(&run, &away) {
        Err(NotThisRun::StartsAway { gap_m, allowed_m, t_s }) => {
            assert!((gap_m - 1500.0).abs() < 1e-6, "{gap_m}");
            assert_eq!((allowed_m, t_s), (START_TOLERANCE_M, 0.0));
        }
        other => panic!("{other:?}"),
    }
    let cmp = compare_track(&run, &away, 0.0);
    assert!(cmp.fixes.is_empty() && cmp.bias.is_none() && cmp.observed_m.is_empty());
    assert_eq!(cmp.outside, away.len());
    assert!(
        cmp.not_this_run
            .unwrap()
            .to_string()
            .contains("1.5 km from the virtual glider")
    );
    // A first fix an hour in may be farther: by the drift the largest bias allows.
    let k = 120; // t = 1 h at 30 s steps
    let t = run.times_s[k];
    let allowed = START_TOLERANCE_M + DRIFT_M_S * t;
    let from_virtual = (run.real_m[k] - run.virtual_m[k]).norm();
    let inside = shifted(allowed - from_virtual - 10.0, k);
    assert_eq!(belongs_to_run(&run, &inside), Ok(()));
    assert!(compare_track(&run, &inside, 0.0).bias.is_some());
    assert!(belongs_to_run(&run, &shifted(allowed + from_virtual + 10.0, k)).is_err());
    // Fixes before the run only.
    let before: Vec<TrackFix> = [-7200.0, -3600.0]
        .iter()
        .map(|&t_s| TrackFix {
            t_s,
            position_m: run.real_m[0],
        })
        .collect();
    assert_eq!(
        belongs_to_run(&run, &before),
        Err(NotThisRun::NoFixInRun {
            first_s: -7200.0,
            last_s: -3600.0
        })
    );
}

/// A track's bias is Gauss–Newton's, not only the linear fit: with the paper's
/// bias (large enough that the linearization is off) and the real glider's
/// own noise-free positions as the track, the linear fit misses the bias by
/// more than 1 mm/s and Gauss–Newton, started from it, recovers it to 1e-7 m/s.
#[test]
fn a_tracks_bias_is_refined_by_gauss_newton_on_the_simulation() {
    use clpt_engine::estimation::track::BiasFit;
    let s = preset("simulation-1").unwrap();
    let clpt_engine::Bias::Constant { velocity } = s.bias else {
        panic!("Simulation I has a constant bias")
    };
    let truth = Vec2::new(velocity[0], velocity[1]);
    let run = simulate(&s).unwrap();
    let mut text = String::from("t_s,x_m,y_m\n");
    for k in (0..run.len()).step_by(120).filter(|&k| run.sensitivity_s[k].is_some()) {
        text += &format!("{},{},{}\n", run.times_s[k], run.real_m[k].x, run.real_m[k].y);
    }
    let track = read_track(&text, "t.csv", None).unwrap();
    let mut cmp = compare_track(&run, &track, 0.0);
    assert_eq!(cmp.bias_fit, BiasFit::Linear);
    let linear = cmp.bias.unwrap().bias_m_s;
    assert!((linear - truth).norm() > 1e-3, "the linear fit {linear} vs {truth}");
    cmp.refine_bias(&s.prepare().unwrap(), &run, 0.0).unwrap();
    let refined = cmp.bias.unwrap().bias_m_s;
    assert!(
        matches!(cmp.bias_fit, BiasFit::GaussNewton { iterations, converged: true, last_step_m_s, tolerance_m_s } if (2..20).contains(&iterations) && last_step_m_s < tolerance_m_s && tolerance_m_s < 1e-4),
        "{:?}",
        cmp.bias_fit
    );
    assert!((refined - truth).norm() < 1e-7, "Gauss–Newton {refined} vs {truth}");
}
