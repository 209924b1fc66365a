//! The reports of `clpt estimate` and `clpt harmonics fit` as JSON values
//! (the CLI prints them; the Python package returns them).

use clpt_engine::Scenario;
use clpt_engine::estimation::harmonics;
use clpt_engine::estimation::shown::Estimator;
use serde_json::Value;

/// `clpt estimate`: the bias estimated from the fixes of scenario `s` (read
/// from `path`, named in errors) with `estimator`, and the linear fit after each fix.
pub fn estimate(s: &Scenario, path: &str, estimator: Estimator) -> Result<Value, String> {
    if !s.is_sampled() {
        return Err(format!(
            "{path}: surfacing_period_s: bias estimation needs fixes, so a sampled-control scenario"
        ));
    }
    estimator
        .check()
        .map_err(|e| format!("{e} (--gm-std-m-s in [0, 1] m/s, --gm-tau-h in [0.1, 1000] h)"))?;
    let p = s.prepare().map_err(|e| format!("{path}: {e}"))?;
    let run = clpt_engine::simulation::simulate::simulate_prepared(&p).map_err(|e| e.to_string())?;
    let best = clpt_engine::estimation::shown::estimate_bias(&p, &run, estimator)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("{path}: no fix carries information on the bias (the run is too short?)"))?;
    let c = best.covariance;
    let method = match best.method {
        clpt_engine::estimation::shown::Method::GaussNewton => "gauss_newton",
        clpt_engine::estimation::shown::Method::LinearFit => "linear_fit",
        clpt_engine::estimation::shown::Method::Kalman => "kalman",
    };
    let estimate = serde_json::json!({
        "method": method,
        "bias_m_s": [best.bias_m_s.x, best.bias_m_s.y],
        "std_m_s": best.std_m_s(),
        "covariance_m2_s2": [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
        "at_s": best.at_s,
        "fixes_used": best.fixes_used,
        "residual_rms_m": best.residual_rms_m,
        "chi2_per_dof": best.chi2_per_dof,
        "covariance_scale": best.covariance_scale,
        "iterations": best.iterations,
        "assumes": best.assumption(s.gps_noise_m),
    });
    let steps: Vec<serde_json::Value> = clpt_engine::estimation::estimate::progressive_estimates(&run, s.gps_noise_m)
        .into_iter()
        .map(|p| {
            let c = p.estimate.covariance;
            serde_json::json!({
                "t_s": p.t_s,
                "bias_m_s": [p.estimate.bias_m_s.x, p.estimate.bias_m_s.y],
                "std_m_s": [c[(0, 0)].max(0.0).sqrt(), c[(1, 1)].max(0.0).sqrt()],
                "covariance_m2_s2": [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
                "future_rms_m": p.future_rms_m,
            })
        })
        .collect();
    Ok(serde_json::json!({
        "fixes": run.fixes.len(),
        "gps_noise_m": s.gps_noise_m,
        "estimate": estimate,
        "linear_fit_after_each_fix": steps,
    }))
}

/// `clpt harmonics fit`: a mean and tidal constituents (`auto` or comma-separated
/// names) fitted to the `t_s,u,v` CSV `text` (from `path`, named in errors).
pub fn harmonics_fit(text: &str, path: &str, constituents: &str) -> Result<Value, String> {
    let series = harmonics::Series::from_csv(text, path).map_err(|e| e.to_string())?;
    let names: Vec<String> = if constituents.trim().eq_ignore_ascii_case("auto") {
        series.auto_constituents()
    } else {
        constituents
            .split(',')
            .map(|n| n.trim().to_string())
            .filter(|n| !n.is_empty())
            .collect()
    };
    if names.is_empty() {
        return Err(format!(
            "no constituent can be resolved by a record of {:.1} h (M2 needs at least 12.4 h)",
            series.record_length_s() / 3600.0
        ));
    }
    let fit = harmonics::fit(&series, &names).map_err(|e| e.to_string())?;
    let mut v = serde_json::to_value(&fit).map_err(|e| e.to_string())?;
    // Ready to paste into a scenario as its bias (phases referred to t_s = 0).
    v["bias"] = serde_json::to_value(fit.as_bias(0.0)).map_err(|e| e.to_string())?;
    v["phase_reference"] = harmonics::PHASE_REFERENCE.into();
    Ok(v)
}
