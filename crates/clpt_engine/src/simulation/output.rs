//! Writers for a [`Run`]: CSV (one row per sample) and column-oriented JSON.
//! The CLI's `clpt run` and the app's "export CSV" share them, so both give
//! the same columns.

use crate::base::geom::Vec2;
use crate::simulation::simulate::Run;
use serde_json::{Value, json};

/// The CSV header, in column order. The three `err_*_m` without suffix are
/// norms; `_t_m`/`_n_m` are components along `T` (toward the goal) and `N`.
/// Under sampled control, `fix_*` and `err_fix_m` (`|fix − z|`) are filled at surfacings only.
/// Flags are `0`/`1` (booleans in JSON): `infeasible_*` the cross flow cannot
/// be canceled, `no_headway_*` it is canceled but `β = F_M·T + w ≤ 0` (the
/// glider loses ground toward its goal), `stranded_*` the vehicle has reached
/// the coast and stays there (scenarios with land).
pub const CSV_COLUMNS: [&str; 26] = [
    "t_s",
    "real_x_m",
    "real_y_m",
    "virtual_x_m",
    "virtual_y_m",
    "err_obs_m",
    "err_lin_m",
    "err_analytic_m",
    "err_obs_t_m",
    "err_obs_n_m",
    "err_lin_t_m",
    "err_lin_n_m",
    "err_analytic_t_m",
    "err_analytic_n_m",
    "predicted_x_m",
    "predicted_y_m",
    "infeasible_virtual",
    "infeasible_real",
    "outside_domain",
    "fix_x_m",
    "fix_y_m",
    "err_fix_m",
    "no_headway_virtual",
    "no_headway_real",
    "stranded_virtual",
    "stranded_real",
];

/// The columns that hold flags.
const FLAG_COLUMNS: [&str; 7] = [
    "infeasible_virtual",
    "infeasible_real",
    "outside_domain",
    "no_headway_virtual",
    "no_headway_real",
    "stranded_virtual",
    "stranded_real",
];

fn cell(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// One sample's row, as strings in [`CSV_COLUMNS`] order (empty for "none").
fn row(run: &Run, k: usize) -> [String; 26] {
    let obs = run.err_obs(k);
    let lin = run.err_lin_m[k];
    let ana = run.err_analytic_m[k];
    let tn = |v: Option<Vec2>| v.map(|v| run.along_tn(k, v));
    let (ot, on) = run.along_tn(k, obs);
    let pred = lin.map(|e| run.virtual_m[k] + e);
    let flag = |b: bool| if b { "1".to_string() } else { "0".to_string() };
    let fix = run
        .fixes
        .binary_search_by_key(&k, |f| f.index)
        .ok()
        .map(|i| &run.fixes[i]);
    [
        run.times_s[k].to_string(),
        run.real_m[k].x.to_string(),
        run.real_m[k].y.to_string(),
        run.virtual_m[k].x.to_string(),
        run.virtual_m[k].y.to_string(),
        obs.norm().to_string(),
        cell(lin.map(|e| e.norm())),
        cell(ana.map(|e| e.norm())),
        ot.to_string(),
        on.to_string(),
        cell(tn(lin).map(|c| c.0)),
        cell(tn(lin).map(|c| c.1)),
        cell(tn(ana).map(|c| c.0)),
        cell(tn(ana).map(|c| c.1)),
        cell(pred.map(|p| p.x)),
        cell(pred.map(|p| p.y)),
        flag(run.infeasible_virtual[k]),
        flag(run.infeasible_real[k]),
        flag(run.outside_domain[k]),
        cell(fix.map(|f| f.position_m.x)),
        cell(fix.map(|f| f.position_m.y)),
        cell(fix.map(|f| f.observed_error(run).norm())),
        flag(run.no_headway_virtual[k]),
        flag(run.no_headway_real[k]),
        flag(run.is_stranded_virtual(k)),
        flag(run.is_stranded_real(k)),
    ]
}

/// The run as CSV text with a header.
pub fn run_to_csv(run: &Run) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::with_capacity(run.len() * 200));
    // Writing to a Vec cannot fail; errors would only come from the sink.
    let _ = w.write_record(CSV_COLUMNS);
    for k in 0..run.len() {
        let _ = w.write_record(row(run, k));
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// The run's columns ([`CSV_COLUMNS`] order) as numbers: NaN where a value
/// does not exist, flags 0 or 1. The values are those of the CSV and JSON
/// (each parsed from the same shortest round-trip text).
pub fn run_columns(run: &Run) -> Vec<(&'static str, Vec<f64>)> {
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(run.len()); CSV_COLUMNS.len()];
    for k in 0..run.len() {
        for (j, s) in row(run, k).into_iter().enumerate() {
            cols[j].push(s.parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    CSV_COLUMNS.into_iter().zip(cols).collect()
}

/// Summary figures of a run (arrival times, closed-form constants), as JSON.
pub fn run_summary(run: &Run) -> Value {
    let cf = run.closed_form.map(|cf| {
        json!({
            "alpha": cf.alpha,
            "beta_m_s": cf.beta_m_s,
            "r0_m": cf.r0_m,
            "horizon_s": cf.horizon_s(),
            "a_matrix": [[cf.a[(0, 0)], cf.a[(0, 1)]], [cf.a[(1, 0)], cf.a[(1, 1)]]],
        })
    });
    let last = run.len().saturating_sub(1);
    let strand = |s: Option<crate::simulation::simulate::Stranding>| {
        s.map(|s| json!({"t_s": s.t_s, "position_m": [s.position_m.x, s.position_m.y]}))
    };
    json!({
        "samples": run.len(),
        "arrival_virtual_s": run.arrival_virtual_s,
        "arrival_real_s": run.arrival_real_s,
        "switches_virtual_s": run.switches_virtual_s,
        "switches_real_s": run.switches_real_s,
        "final_err_obs_m": run.err_obs(last).norm(),
        "infeasible_samples_virtual": run.infeasible_virtual.iter().filter(|&&b| b).count(),
        "infeasible_samples_real": run.infeasible_real.iter().filter(|&&b| b).count(),
        "no_headway_samples_virtual": run.no_headway_virtual.iter().filter(|&&b| b).count(),
        "no_headway_samples_real": run.no_headway_real.iter().filter(|&&b| b).count(),
        "stranded_virtual": strand(run.stranded_virtual),
        "stranded_real": strand(run.stranded_real),
        "closed_form": cf,
        "fixes": run.fixes.len(),
    })
}

/// The run as a JSON object: `{"summary": {..}, "columns": [..], "series": {column: [values]}}`
/// with `null` where a value does not exist.
pub fn run_to_json(run: &Run) -> Value {
    let mut cols: Vec<Vec<Value>> = vec![Vec::with_capacity(run.len()); CSV_COLUMNS.len()];
    let is_flag: Vec<bool> = CSV_COLUMNS.iter().map(|c| FLAG_COLUMNS.contains(c)).collect();
    for k in 0..run.len() {
        for (j, s) in row(run, k).into_iter().enumerate() {
            let v = if is_flag[j] {
                Value::Bool(s == "1")
            } else {
                s.parse::<f64>().ok().map_or(Value::Null, |x| json!(x))
            };
            cols[j].push(v);
        }
    }
    let series: serde_json::Map<String, Value> = CSV_COLUMNS
        .iter()
        .zip(cols)
        .map(|(n, c)| (n.to_string(), Value::Array(c)))
        .collect();
    json!({ "summary": run_summary(run), "columns": CSV_COLUMNS, "series": series })
}
