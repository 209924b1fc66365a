//! The `no_headway_*` flags: the cross flow is canceled but `β = F_M·T + w ≤ 0`
//! (docs/model.md §2), so the glider loses ground; distinct from the infeasible flags.

use clpt_engine::simulation::output::{CSV_COLUMNS, run_summary, run_to_csv};
use clpt_engine::{Scenario, presets, simulate};

fn head_on(flow: [f64; 2]) -> Scenario {
    Scenario::from_json(
        &serde_json::json!({
            "speed": 0.24, "goal": [0, 0], "start": [-20000, 0],
            "model_flow": {"kind": "constant", "velocity": flow},
            "bias": {"kind": "constant", "velocity": [0.0, 0.0]},
            "duration_s": 3600, "dt_s": 60
        })
        .to_string(),
    )
    .unwrap()
}

/// `β` at the start, from docs/model.md §2 (T = +x, N = +y).
fn beta(flow: [f64; 2]) -> f64 {
    flow[0] + (0.24f64 * 0.24 - flow[1] * flow[1]).sqrt()
}

#[test]
fn losing_ground_with_the_cross_flow_canceled_is_flagged() {
    for (flow, losing) in [
        ([-0.3, 0.0], true),
        ([-0.23, 0.1], true),
        ([-0.2, 0.1], false),
        ([0.1, 0.0], false),
    ] {
        assert_eq!(beta(flow) <= 0.0, losing, "β = {}", beta(flow));
        let run = simulate(&head_on(flow)).unwrap();
        assert!(
            run.infeasible_virtual.iter().all(|&b| !b),
            "{flow:?}: the cross flow can be canceled"
        );
        assert!(run.no_headway_virtual.iter().all(|&b| b == losing), "{flow:?}");
        assert!(run.no_headway_real.iter().all(|&b| b == losing), "{flow:?}");
        // Losing ground: the virtual glider ends farther from the goal than it started.
        let r_end = run.virtual_m.last().unwrap().norm();
        assert_eq!(r_end > 20_000.0, losing, "{flow:?}: ends {r_end:.0} m from the goal");
        let csv = run_to_csv(&run);
        let col = CSV_COLUMNS.iter().position(|c| *c == "no_headway_virtual").unwrap();
        let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(row[col], if losing { "1" } else { "0" });
        let n = run_summary(&run)["no_headway_samples_virtual"].as_u64().unwrap();
        assert_eq!(n as usize, if losing { run.len() } else { 0 });
    }
}

#[test]
fn strong_cross_flow_is_infeasible_not_no_headway() {
    let run = simulate(&presets::preset("strong-cross-flow").unwrap()).unwrap();
    for k in 0..run.len() {
        assert!(
            !(run.infeasible_virtual[k] && run.no_headway_virtual[k]),
            "flags are exclusive"
        );
    }
    assert!(run.infeasible_virtual.iter().any(|&b| b));
}
