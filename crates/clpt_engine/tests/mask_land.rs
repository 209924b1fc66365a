//! A gridded model flow's land mask counts as land: a start on it is refused
//! by name, and a vehicle carried onto it strands where the mask's coast lies
//! (halfway between the last water node and the first land node), at the time
//! the equation of motion gives.

use clpt_engine::presets::PresetId;
use clpt_engine::{ModelFlow, Scenario, simulate};

/// East-going flow of 0.15 m/s on a 1 km grid whose nodes at x ≥ 5 km are land (zero velocity).
fn masked_scenario() -> Scenario {
    let x_m: Vec<f64> = (-31..=10).map(|i| i as f64 * 1000.0).collect();
    let y_m = vec![-5000.0, 0.0, 5000.0];
    let land: Vec<Vec<bool>> = y_m.iter().map(|_| x_m.iter().map(|&x| x >= 5000.0).collect()).collect();
    let u: Vec<Vec<f64>> = land
        .iter()
        .map(|row| row.iter().map(|&l| if l { 0.0 } else { 0.15 }).collect())
        .collect();
    let v = vec![vec![0.0; x_m.len()]; y_m.len()];
    let mut s = PresetId::Simulation1.scenario();
    s.model_flow = serde_json::from_value(serde_json::json!({
        "kind": "gridded", "x_m": x_m, "y_m": y_m, "t_s": [0.0], "u": [u], "v": [v], "land": land
    }))
    .unwrap();
    s.start = [0.0, 0.0];
    s.goal = [-30_000.0, 0.0];
    // The real vehicle: −0.24 (toward the goal) + 0.15 (flow) + 0.2 (bias) = +0.11 m/s east.
    s.bias = clpt_engine::Bias::Constant { velocity: [0.2, 0.0] };
    s.duration_s = 14.0 * 3600.0;
    s
}

#[test]
fn a_vehicle_carried_onto_the_mask_strands_at_its_coast() {
    let s = masked_scenario();
    assert!(matches!(s.model_flow, ModelFlow::Gridded(_)));
    let run = simulate(&s).unwrap();
    let st = run.stranded_real.expect("the real glider strands on the mask");
    // The coast: halfway between the water node at 4 km and the land node at 5 km.
    assert!(
        (st.position_m.x - 4500.0).abs() < 1e-3 && st.position_m.y.abs() < 1e-6,
        "{st:?}"
    );
    // 4 km at 0.11 m/s, then ds/dt = 0.11 − 0.00015 s over the 500 m where the flow falls off linearly.
    let t_expected = 4000.0 / 0.11 - (1.0 / 0.00015) * (1.0 - 0.00015 * 500.0 / 0.11f64).ln();
    assert!(
        (st.t_s - t_expected).abs() < 1.0,
        "{} s, expected {t_expected} s",
        st.t_s
    );
    assert!(
        run.stranded_virtual.is_none(),
        "the virtual glider heads west, away from the land"
    );
    // It stays there.
    let last = run.len() - 1;
    assert!((run.real_m[last] - st.position_m).norm() < 1e-9);
}

#[test]
fn a_start_or_goal_on_the_mask_is_refused_by_name() {
    let mut s = masked_scenario();
    s.start = [6000.0, 0.0];
    let e = s.prepare().unwrap_err();
    assert_eq!(e.field(), "start");
    assert!(e.to_string().contains("land mask"), "{e}");
    let mut s = masked_scenario();
    s.goal = [8000.0, 1000.0];
    assert_eq!(s.prepare().unwrap_err().field(), "goal");
}
