//! The scenario contract: the issue's minimal form is accepted as written,
//! every invalid form is refused with a message naming the field, and
//! property tests over random feasible scenarios.

use clpt_engine::presets::{PresetId, preset};
use clpt_engine::{Scenario, ScenarioError, simulate};
use proptest::prelude::*;
use serde_json::{Value, json};

/// The minimal scenario of docs/scenario.md (the shipped example file).
const MINIMAL: &str = include_str!("../../../assets/scenario-simulation-1.json");

fn base() -> Value {
    serde_json::from_str(MINIMAL).unwrap()
}

fn refused(v: &Value) -> ScenarioError {
    Scenario::from_json(&v.to_string()).expect_err(&format!("should be refused: {v}"))
}

#[test]
fn minimal_form_is_accepted_and_simulates() {
    let s = Scenario::from_json(MINIMAL).unwrap();
    assert_eq!(s.arrival_radius_m, 100.0);
    let run = simulate(&s).unwrap();
    assert_eq!(run.len(), 50400 / 30 + 1);
    assert_eq!(*run.times_s.last().unwrap(), 50400.0);
    assert_eq!(run.err_obs(0).norm(), 0.0);
}

#[test]
fn tidal_form_of_the_issue_is_accepted() {
    let mut v = base();
    v["model_flow"] = json!({"kind": "tidal", "mean": [0.05, 0.0], "amplitude_gradient_per_m": [1e-5, 0],
        "constituents": [{"name": "M2", "major": 0.12, "minor": 0.02, "inclination_deg": 30, "phase_deg": 40}]});
    v["bias"] = json!({"kind": "harmonic", "mean": [-0.07, 0.0],
        "constituents": [{"name": "K1", "major": 0.02, "minor": 0.0, "inclination_deg": 0, "phase_deg": 0}]});
    let s = Scenario::from_json(&v.to_string()).unwrap();
    let run = simulate(&s).unwrap();
    assert!(run.closed_form.is_none());
    assert!(run.err_analytic_m.iter().all(Option::is_none));
}

#[test]
fn invalid_forms_name_the_field() {
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "speed",
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("speed");
            }),
        ),
        ("speed", Box::new(|v| v["speed"] = json!("fast"))),
        ("speed", Box::new(|v| v["speed"] = json!(0))),
        ("speed", Box::new(|v| v["speed"] = json!(-0.2))),
        ("dt_s", Box::new(|v| v["dt_s"] = json!(0))),
        ("dt_s", Box::new(|v| v["dt_s"] = json!(-30))),
        ("dt_s", Box::new(|v| v["dt_s"] = json!(1e-6))),
        ("duration_s", Box::new(|v| v["duration_s"] = json!(0))),
        ("duration_s", Box::new(|v| v["duration_s"] = json!(-1))),
        ("start", Box::new(|v| v["start"] = json!([0, 0]))),
        ("start", Box::new(|v| v["start"] = json!([30, 40]))),
        ("goal", Box::new(|v| v["goal"] = json!([0, 0, 0]))),
        ("start", Box::new(|v| v["start"] = json!([1]))),
        (
            "model_flow",
            Box::new(|v| v["model_flow"] = json!({"kind": "vortex", "velocity": [0, 0]})),
        ),
        (
            "model_flow",
            Box::new(|v| v["model_flow"] = json!({"kind": "constant", "velocity": [0, 0, 1]})),
        ),
        ("bias", Box::new(|v| v["bias"] = json!({"kind": "random"}))),
        ("bias", Box::new(|v| v["bias"] = json!({"velocity": [0, 0]}))),
        (
            "bias.tau_s",
            Box::new(|v| v["bias"] = json!({"kind": "gauss_markov", "mean": [0, 0], "std_m_s": 0.01, "tau_s": 0})),
        ),
        (
            "bias.std_m_s",
            Box::new(|v| v["bias"] = json!({"kind": "gauss_markov", "mean": [0, 0], "std_m_s": -1, "tau_s": 10})),
        ),
        (
            "model_flow.constituents[0].minor",
            Box::new(|v| {
                v["model_flow"] = json!({"kind": "tidal", "mean": [0, 0],
            "constituents": [{"name": "M2", "major": 0.1, "minor": 0.2, "inclination_deg": 0, "phase_deg": 0}]})
            }),
        ),
        (
            "model_flow.constituents[0].name",
            Box::new(|v| {
                v["model_flow"] = json!({"kind": "tidal", "mean": [0, 0],
            "constituents": [{"name": "Z7", "major": 0.1, "minor": 0.0, "inclination_deg": 0, "phase_deg": 0}]})
            }),
        ),
        (
            "model_flow.t_s",
            Box::new(|v| {
                v["model_flow"] = json!({"kind": "gridded", "x_m": [0, 1], "y_m": [0, 1], "t_s": [0, 10],
            "u": [[[0, 0], [0, 0]], [[0, 0], [0, 0]]], "v": [[[0, 0], [0, 0]], [[0, 0], [0, 0]]]})
            }),
        ),
        (
            "model_flow.u[0][1]",
            Box::new(|v| {
                v["model_flow"] = json!({"kind": "gridded", "x_m": [0, 1], "y_m": [0, 1], "t_s": [0],
            "u": [[[0, 0], [0]]], "v": [[[0, 0], [0, 0]]]})
            }),
        ),
        ("arrival_radius_m", Box::new(|v| v["arrival_radius_m"] = json!(0))),
        (
            "origin.lat_deg",
            Box::new(|v| v["origin"] = json!({"lat_deg": 95, "lon_deg": 0})),
        ),
        ("spede", Box::new(|v| v["spede"] = json!(0.3))),
    ];
    for (field, edit) in cases {
        let mut v = base();
        edit(&mut v);
        let e = refused(&v);
        let msg = e.to_string();
        assert!(msg.contains(field), "message for {field} does not name it: {msg}");
    }
}

#[test]
fn non_finite_numbers_are_refused() {
    for text in [
        MINIMAL.replace("0.24", "NaN"),
        MINIMAL.replace("0.24", "1e999"),
        MINIMAL.replace("50400", "Infinity"),
        "{".to_string(),
        String::new(),
    ] {
        assert!(Scenario::from_json(&text).is_err(), "accepted {text}");
    }
}

#[test]
fn presets_are_valid_and_round_trip() {
    for id in PresetId::ALL {
        let (name, s) = (id.name(), id.scenario());
        let back = Scenario::from_json(&s.to_json_pretty()).unwrap();
        assert_eq!(s, back, "{name}");
        let run = simulate(&s).unwrap();
        assert!(
            run.real_m
                .iter()
                .chain(&run.virtual_m)
                .all(|p| p.iter().all(|x| x.is_finite())),
            "{name}"
        );
    }
    assert!(preset("no-such").is_none());
    let e = PresetId::from_name("no-such").unwrap_err().to_string();
    assert!(e.contains("no-such") && e.contains("simulation-1, simulation-2"), "{e}");
    for id in PresetId::ALL {
        assert_eq!(PresetId::from_name(id.name()), Ok(id));
        assert_eq!(preset(id.name()), Some(id.scenario()));
    }
}

#[test]
fn arrival_holds_station_and_is_reported() {
    let mut s = preset("simulation-1").unwrap();
    s.duration_s = 30.0 * 3600.0;
    let run = simulate(&s).unwrap();
    let cf = run.closed_form.unwrap();
    let t_arr = run.arrival_virtual_s.expect("virtual arrives");
    let expected = (cf.r0_m - s.arrival_radius_m) / cf.beta_m_s;
    assert!((t_arr - expected).abs() <= s.dt_s, "arrival {t_arr} vs {expected}");
    assert!(run.arrival_real_s.is_some());
    let last = run.len() - 1;
    assert_eq!(run.times_s[last], s.duration_s);
    assert!(run.virtual_m[last].norm() <= s.arrival_radius_m);
    assert!(run.real_m[last].norm() <= s.arrival_radius_m);
    // Held: the position no longer changes after arrival.
    let k = run.times_s.iter().position(|&t| t > t_arr + 3600.0).unwrap();
    assert_eq!(run.virtual_m[k], run.virtual_m[last]);
    assert!(run.err_lin_m[last].is_none());
}

#[test]
fn strong_cross_flow_is_flagged_and_finite() {
    let s = preset("strong-cross-flow").unwrap();
    let run = simulate(&s).unwrap();
    assert!(run.closed_form.is_none(), "closed form needs |F_M·N| < s");
    assert!(run.infeasible_virtual[0] && run.infeasible_real[0]);
    let all = run.real_m.iter().chain(&run.virtual_m);
    assert!(all.clone().all(|p| p.iter().all(|x| x.is_finite())));
    assert!(run.err_lin_m.iter().flatten().all(|e| e.iter().all(|x| x.is_finite())));
}

fn feasible_scenario() -> impl Strategy<Value = Scenario> {
    (
        0.15f64..0.5,
        (-30_000.0f64..30_000.0, -30_000.0f64..30_000.0),
        (0.0f64..std::f64::consts::TAU, 0.0f64..0.6),
        (0.0f64..std::f64::consts::TAU, 0.0f64..0.3),
        (3_600.0f64..40_000.0, prop_oneof![Just(30.0), Just(60.0), Just(120.0)]),
    )
        .prop_filter("start away from goal", |(_, (x, y), ..)| x.hypot(*y) > 2_000.0)
        .prop_map(|(speed, (x, y), (fa, fr), (ba, br), (dur, dt))| {
            let flow = [fr * speed * fa.cos(), fr * speed * fa.sin()];
            let bias = [br * speed * ba.cos(), br * speed * ba.sin()];
            let mut s = preset("simulation-1").unwrap();
            s.speed = speed;
            s.start = [x, y];
            s.model_flow = clpt_engine::ModelFlow::Constant { velocity: flow };
            s.bias = clpt_engine::Bias::Constant { velocity: bias };
            s.duration_s = dur;
            s.dt_s = dt;
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_feasible_scenarios_behave(s in feasible_scenario()) {
        let back = Scenario::from_json(&serde_json::to_string(&s).unwrap()).unwrap();
        prop_assert_eq!(&back, &s);
        let run = simulate(&s).unwrap();
        let n = (s.duration_s / s.dt_s - 1e-9).ceil() as usize + 1;
        prop_assert_eq!(run.len(), n);
        prop_assert_eq!(*run.times_s.last().unwrap(), s.duration_s);
        prop_assert!(run.times_s.windows(2).all(|w| w[1] > w[0]));
        for k in 0..run.len() {
            prop_assert!(run.real_m[k].iter().chain(run.virtual_m[k].iter()).all(|x| x.is_finite()));
        }
        // The closed form, where it applies, agrees with the integrated
        // linearization well inside its horizon.
        if let Some(cf) = run.closed_form {
            let f = clpt_engine::base::geom::vec2(match s.bias { clpt_engine::Bias::Constant { velocity } => velocity, _ => unreachable!() });
            let limit = cf.horizon_s().map_or(f64::INFINITY, |h| 0.8 * h);
            for k in 1..run.len() {
                if run.times_s[k] > limit { break; }
                if let (Some(lin), Some(ana)) = (run.err_lin_m[k], cf.error(run.times_s[k], f)) {
                    prop_assert!((lin - ana).norm() <= 1e-6 * ana.norm() + 1e-9, "t={} lin={} ana={}", run.times_s[k], lin, ana);
                }
            }
        }
        // Observed error stays bounded by the bias displacement plus the arrival-radius slack.
        let fmax = match s.bias { clpt_engine::Bias::Constant { velocity } => velocity[0].hypot(velocity[1]), _ => 0.0 };
        let bound = 3.0 * fmax * s.duration_s + 2.0 * s.arrival_radius_m + 1.0;
        prop_assert!((0..run.len()).all(|k| run.err_obs(k).norm() <= bound));
    }
}
