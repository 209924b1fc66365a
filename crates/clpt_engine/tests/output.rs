//! The series CSV (`clpt run --format csv`, the app's *Save series CSV*)
//! read back with a CSV parser and every column compared with the run it
//! came from: values, empty cells where a value does not exist, the flags,
//! and the fix columns only at surfacings.

use clpt_engine::presets::PresetId;
use clpt_engine::simulation::output::{CSV_COLUMNS, run_to_csv};
use clpt_engine::{Run, Scenario, Vec2, simulate};
use std::collections::HashMap;

/// The CSV as rows of column name → cell text.
fn parse(csv_text: &str) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let mut rdr = csv::Reader::from_reader(csv_text.as_bytes());
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let rows = rdr
        .records()
        .map(|r| {
            let r = r.unwrap();
            header.iter().cloned().zip(r.iter().map(String::from)).collect()
        })
        .collect();
    (header, rows)
}

/// What a cell must hold: a number (compared to 1e-9 relative) or nothing.
fn expect(cell: &str, want: Option<f64>, what: &str) {
    match want {
        None => assert_eq!(cell, "", "{what}: expected an empty cell"),
        Some(w) => {
            let got: f64 = cell
                .parse()
                .unwrap_or_else(|_| panic!("{what}: {cell:?} is not a number"));
            assert!((got - w).abs() <= 1e-9 * w.abs().max(1.0), "{what}: {got} ≠ {w}");
        }
    }
}

/// Components of `v` along the tangent `t` and its left normal `N = J t`.
fn tn(v: Vec2, t: Vec2) -> (f64, f64) {
    (v.x * t.x + v.y * t.y, -v.x * t.y + v.y * t.x)
}

/// The expected value of `column` at sample `k`, computed from the run's fields.
fn expected(run: &Run, k: usize, column: &str) -> Option<f64> {
    let (x, z, t) = (run.real_m[k], run.virtual_m[k], run.tangent[k]);
    let obs = x - z;
    let lin = run.err_lin_m[k];
    let ana = run.err_analytic_m[k];
    let fix = run.fixes.iter().find(|f| f.index == k);
    let flag = |b: bool| Some(if b { 1.0 } else { 0.0 });
    match column {
        "t_s" => Some(run.times_s[k]),
        "real_x_m" => Some(x.x),
        "real_y_m" => Some(x.y),
        "virtual_x_m" => Some(z.x),
        "virtual_y_m" => Some(z.y),
        "err_obs_m" => Some(obs.x.hypot(obs.y)),
        "err_lin_m" => lin.map(|e| e.x.hypot(e.y)),
        "err_analytic_m" => ana.map(|e| e.x.hypot(e.y)),
        "err_obs_t_m" => Some(tn(obs, t).0),
        "err_obs_n_m" => Some(tn(obs, t).1),
        "err_lin_t_m" => lin.map(|e| tn(e, t).0),
        "err_lin_n_m" => lin.map(|e| tn(e, t).1),
        "err_analytic_t_m" => ana.map(|e| tn(e, t).0),
        "err_analytic_n_m" => ana.map(|e| tn(e, t).1),
        "predicted_x_m" => lin.map(|e| z.x + e.x),
        "predicted_y_m" => lin.map(|e| z.y + e.y),
        "infeasible_virtual" => flag(run.infeasible_virtual[k]),
        "infeasible_real" => flag(run.infeasible_real[k]),
        "outside_domain" => flag(run.outside_domain[k]),
        "no_headway_virtual" => flag(run.no_headway_virtual[k]),
        "no_headway_real" => flag(run.no_headway_real[k]),
        "stranded_virtual" => flag(run.stranded_virtual.is_some_and(|s| run.times_s[k] >= s.t_s)),
        "stranded_real" => flag(run.stranded_real.is_some_and(|s| run.times_s[k] >= s.t_s)),
        "fix_x_m" => fix.map(|f| f.position_m.x),
        "fix_y_m" => fix.map(|f| f.position_m.y),
        "err_fix_m" => fix.map(|f| (f.position_m - z).norm()),
        other => panic!("column {other:?} has no check here: add one"),
    }
}

fn check(s: &Scenario) -> Run {
    check_run(simulate(s).unwrap())
}

fn check_run(run: Run) -> Run {
    let (header, rows) = parse(&run_to_csv(&run));
    assert_eq!(header, CSV_COLUMNS, "the header is the documented one");
    assert_eq!(rows.len(), run.len(), "one row per sample");
    for (k, row) in rows.iter().enumerate() {
        for column in &header {
            expect(&row[column], expected(&run, k, column), &format!("row {k}, {column}"));
        }
    }
    run
}

#[test]
fn every_column_of_simulation_1_matches_the_run() {
    let mut s = PresetId::Simulation1.scenario();
    s.duration_s = 24.0 * 3600.0;
    let run = check(&s);
    // The run covers the arrival and the closed form's horizon, so both kinds of empty cell occur.
    assert!(run.err_lin_m.iter().any(Option::is_none) && run.err_lin_m.iter().any(Option::is_some));
    assert!(run.err_analytic_m.iter().any(Option::is_none));
    assert!(run.fixes.is_empty());
}

#[test]
fn fix_columns_are_filled_at_the_surfacings_only() {
    let run = check(&PresetId::FieldCase.scenario());
    assert!(run.fixes.len() >= 8, "{} fixes", run.fixes.len());
    let (_, rows) = parse(&run_to_csv(&run));
    let filled = rows.iter().filter(|r| !r["fix_x_m"].is_empty()).count();
    assert_eq!(filled, run.fixes.len());
}

#[test]
fn flags_are_written_where_they_hold() {
    let run = check(&PresetId::StrongCrossFlow.scenario());
    assert!(
        run.infeasible_virtual.iter().any(|&b| b),
        "the strong cross flow is infeasible somewhere"
    );
    // A gridded flow with the clamp policy flags the samples outside its grid.
    let mut s = PresetId::Simulation1.scenario();
    s.duration_s = 6.0 * 3600.0;
    s.model_flow = serde_json::from_value(serde_json::json!({
        "kind": "gridded", "x_m": [-15000.0, 5000.0], "y_m": [-5000.0, 10000.0], "t_s": [0.0],
        "u": [[[0.15, 0.15], [0.15, 0.15]]], "v": [[[0.03, 0.03], [0.03, 0.03]]], "outside": "clamp"
    }))
    .unwrap();
    let run = check(&s);
    assert!(run.outside_domain[0], "the start is west of the grid");
    assert!(run.outside_domain.iter().any(|&b| !b), "and the vehicles enter it");
}

#[test]
fn stranding_is_flagged_from_the_sample_it_happens() {
    // A bias of 0.49 m/s toward the coast (north-west), more than the glider's speed.
    let mut s = PresetId::Simulation1.scenario();
    s.bias = clpt_engine::Bias::Constant {
        velocity: [-0.35, 0.35],
    };
    s.duration_s = 48.0 * 3600.0;
    let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/coast/land-10m.bin")).unwrap();
    let land = clpt_engine::land::Land::from_bytes(&bytes).unwrap();
    let resources = clpt_engine::Resources::with_land(std::sync::Arc::new(land));
    let run = check_run(clpt_engine::simulation::simulate::simulate_with_resources(&s, &resources).unwrap());
    let stranded = run.stranded_real.expect("the real glider strands");
    let (_, rows) = parse(&run_to_csv(&run));
    let first = rows.iter().position(|r| r["stranded_real"] == "1").unwrap();
    assert!(run.times_s[first] >= stranded.t_s && (first == 0 || run.times_s[first - 1] < stranded.t_s));
    assert!(rows.iter().all(|r| r["stranded_virtual"] == "0"));
}
