//! `clpt field`: the synthetic field case of `clpt_engine::field`, as a
//! distribution over seeds (`--seeds N`, default 20: median and quartiles of
//! each prediction's RMS, of the vectors and of the norms), for one seed
//! (`--seed S`: every series), and swept over the truth's assumed subtidal
//! standard deviation (`--subtidal-sigma A,B,…`).

use clpt_engine::Vec2;
use clpt_engine::studies::field::{self, SUBTIDAL_STD_RANGE, field_case_with, field_statistics_with};
use serde_json::{Value, json};

/// Most seeds `--seeds` accepts.
pub const MAX_SEEDS: u64 = 1000;

fn paper() -> Value {
    json!({"rms_constant_m": 760.0, "rms_forecast_m": 1300.0})
}

/// The subtidal σ values asked for (the default when none), each checked.
fn sigmas(asked: &[f64]) -> Result<Vec<f64>, String> {
    if asked.is_empty() {
        return Ok(vec![field::SUBTIDAL_STD_M_S]);
    }
    asked
        .iter()
        .map(|&s| {
            if SUBTIDAL_STD_RANGE.contains(s) {
                Ok(s)
            } else {
                Err(format!(
                    "--subtidal-sigma must be in {}, got {s}",
                    SUBTIDAL_STD_RANGE.describe()
                ))
            }
        })
        .collect()
}

fn setup(subtidal_std_m_s: f64) -> Value {
    json!({
        "history_h": field::HISTORY_S / 3600.0,
        "window_h": field::WINDOW_S / 3600.0,
        "dive_h": field::DIVE_S / 3600.0,
        "flow_error_noise_m_s": field::FLOW_ERROR_NOISE_M_S,
        "subtidal_std_m_s": subtidal_std_m_s,
        "assumption": "the subtidal part of the truth (a Gauss–Markov process, σ = subtidal_std_m_s, τ = subtidal_tau_h) is assumed, not the paper's: it sets how far the harmonic forecast (b) can see; --subtidal-sigma sweeps it",
        "metrics": "rms_*: RMS over the fixes of |predicted − observed| (vectors); *_norm_*: of |predicted| − |observed| (norms) — the paper's figures may be either",
        "subtidal_tau_h": field::SUBTIDAL_TAU_S / 3600.0,
        "gps_noise_m": field::GPS_NOISE_M,
        "truth_constituents": field::truth_constituents().iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
    })
}

/// The field case for one seed, as pretty JSON (one subtidal σ at most).
pub fn one_seed(seed: u64, subtidal_sigma: &[f64]) -> Result<String, String> {
    let sigma = match sigmas(subtidal_sigma)?[..] {
        [s] => s,
        _ => return Err("--seed takes one --subtidal-sigma; sweep it over --seeds".into()),
    };
    let fc = field_case_with(seed, sigma).map_err(|e| e.to_string())?;
    let pts = |v: &[Vec2]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let out = json!({
        "seed": seed,
        "history_h": fc.history.record_length_s() / 3600.0,
        "fit": fc.fit,
        "phase_reference": clpt_engine::estimation::harmonics::PHASE_REFERENCE,
        "window_mean_m_s": [fc.window_mean_m_s.x, fc.window_mean_m_s.y],
        "fix_times_s": fc.fix_times_s,
        "distance_to_goal_m": fc.distance_to_goal_m,
        "observed_error_m": pts(&fc.observed_m),
        "predicted_constant_m": pts(&fc.predicted_constant_m),
        "predicted_forecast_m": pts(&fc.predicted_forecast_m),
        "predicted_dive_m": pts(&fc.predicted_dive_m),
        "predicted_truth_m": pts(&fc.predicted_truth_m),
        "rms_constant_m": fc.rms_constant_m,
        "rms_forecast_m": fc.rms_forecast_m,
        "rms_dive_m": fc.rms_dive_m,
        "rms_truth_m": fc.rms_truth_m,
        "rms_norm_constant_m": fc.rms_norm_constant_m,
        "rms_norm_forecast_m": fc.rms_norm_forecast_m,
        "setup": setup(sigma),
        "paper": paper(),
    });
    serde_json::to_string_pretty(&out)
        .map(|s| s + "\n")
        .map_err(|e| e.to_string())
}

/// The field case over seeds `1..=n`, as pretty JSON; several subtidal σ
/// give a `sweep`, one distribution per σ.
pub fn many_seeds(n: u64, subtidal_sigma: &[f64]) -> Result<String, String> {
    if !(1..=MAX_SEEDS).contains(&n) {
        return Err(format!("--seeds must be in [1, {MAX_SEEDS}], got {n}"));
    }
    let sigmas = sigmas(subtidal_sigma)?;
    let stats = |sigma: f64| -> Result<Value, String> {
        let st = field_statistics_with(1..=n, sigma).map_err(|e| e.to_string())?;
        let mut out = serde_json::to_value(&st).map_err(|e| e.to_string())?;
        out["setup"] = setup(sigma);
        out["paper"] = paper();
        Ok(out)
    };
    let out = match sigmas[..] {
        [one] => stats(one)?,
        _ => json!({
            "sweep": sigmas.iter().map(|&s| stats(s)).collect::<Result<Vec<_>, _>>()?,
            "paper": paper(),
        }),
    };
    serde_json::to_string_pretty(&out)
        .map(|s| s + "\n")
        .map_err(|e| e.to_string())
}

/// What `clpt field --glider …` compares: a real deployment against a model.
pub struct RealField {
    /// The glider files (or directories).
    pub glider: Vec<String>,
    /// An ocean-model NetCDF file, or a scenario JSON with a constant or NetCDF `F_M`.
    pub model: String,
    /// The NetCDF model's layer.
    pub layer: String,
    /// The run starts at the first fix at or after this time, ISO 8601.
    pub start: String,
    /// The window, h.
    pub hours: f64,
    /// The deployment's goal, `LAT,LON` in degrees (`None`: the waypoint the files hold).
    pub goal: Option<String>,
    /// The glider's through-water speed, m/s (`None`: estimated from the dives).
    pub speed_m_s: Option<f64>,
    /// What the simulated gliders cancel at a surfacing.
    pub steering: clpt_engine::scenario::RealSteering,
    /// The other end of a transect the glider shuttled on, `LAT,LON` in degrees.
    pub transect_end: Option<String>,
}

/// Largest window `--hours` accepts, h.
pub const MAX_HOURS: f64 = 30.0 * 24.0;

fn parse_lat_lon(text: &str) -> Result<(f64, f64), String> {
    parse_lat_lon_of("--goal", text)
}

fn parse_lat_lon_of(option: &str, text: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let nums: Vec<f64> = parts.iter().filter_map(|p| p.parse::<f64>().ok()).collect();
    match nums.as_slice() {
        [lat, lon] if parts.len() == 2 && (-90.0..=90.0).contains(lat) && lon.is_finite() && lon.abs() <= 360.0 => {
            Ok((*lat, *lon))
        }
        _ => Err(format!(
            "{option} must be LAT,LON in degrees (LAT in [-90, 90], LON in [-360, 360]), got {text:?}"
        )),
    }
}

/// The field comparison on a real deployment: the run starts at the first fix
/// at or after `start` and steers to `goal`; the observed error at the later
/// fixes inside the window against the linear predictions from (a) the mean of
/// the flow error measured in the window (the paper's constant f), (b) the
/// harmonic fit of the flow error measured before the start, (c) the flow
/// error measured dive by dive in the window, as a series. As pretty JSON.
pub fn real_data(a: &RealField) -> Result<String, String> {
    use clpt_engine::{Bias, ModelFlow, NetcdfSource, Scenario};
    if !(a.hours.is_finite() && a.hours > 0.0 && a.hours <= MAX_HOURS) {
        return Err(format!("--hours must be in (0, {MAX_HOURS}], got {}", a.hours));
    }
    let start_unix_s = clpt_glider::times::unix_from_iso8601(&a.start).ok_or_else(|| {
        format!(
            "--start: {:?} is not an ISO 8601 date-time such as 2026-12-01T06:00:00Z",
            a.start
        )
    })?;
    let d = crate::glider_cmd::read_deployment(&a.glider, None)?;
    let first = d
        .fixes
        .iter()
        .position(|f| f.t_unix_s >= start_unix_s - 1e-3)
        .ok_or_else(|| {
            format!(
                "--start: no fix at or after {} (the last is at {})",
                a.start,
                d.fixes
                    .last()
                    .map_or("—".into(), |f| clpt_glider::times::iso8601_from_unix(f.t_unix_s))
            )
        })?;
    let goal_given = a.goal.as_deref().map(parse_lat_lon).transpose()?;
    let run = clpt_glider::run::DeploymentRun::new(&d, first, a.hours * 3600.0, goal_given)?;
    let f0 = run.start;
    let t0 = f0.t_unix_s;
    let Some(goal) = run.goal else {
        return Err(
            "--goal: the glider files do not say where the glider was going (no c_wpt_lat/c_wpt_lon); \
                    give --goal LAT,LON"
                .into(),
        );
    };
    let (goal_lat, goal_lon) = (goal.lat_deg, goal.lon_deg);
    let goal_from = match goal.from {
        clpt_glider::run::GoalFrom::Given => "--goal".to_string(),
        _ => run.goal_from().unwrap_or_default(),
    };
    let switches: Vec<serde_json::Value> = run
        .switches
        .iter()
        .map(|w| json!({"t_unix_s": w.t_unix_s, "time": clpt_glider::times::iso8601_from_unix(w.t_unix_s), "lat_deg": w.lat_deg, "lon_deg": w.lon_deg}))
        .collect();
    let origin = run.origin();
    let local = |lat: f64, lon: f64| origin.local_from_lat_lon(lat, lon);
    let start_time = clpt_glider::times::iso8601_from_unix(t0);

    // The model flow: a NetCDF file's layer timed from the start fix, or a scenario's constant or NetCDF F_M.
    let model_bytes = std::fs::read(&a.model).map_err(|e| format!("{}: {e}", a.model))?;
    let (model_flow, base_path) = if clpt_glider::ngdac::looks_like_netcdf(&model_bytes) {
        let name = std::path::Path::new(&a.model)
            .file_name()
            .map_or(a.model.clone(), |n| n.to_string_lossy().into_owned());
        let dir = std::path::Path::new(&a.model)
            .parent()
            .map_or(std::path::PathBuf::from("."), std::path::Path::to_path_buf);
        (
            ModelFlow::Netcdf(NetcdfSource {
                path: name,
                layer: a.layer.clone(),
                u: None,
                v: None,
                start_time: Some(start_time.clone()),
                outside: Default::default(),
            }),
            dir.join("scenario.json").display().to_string(),
        )
    } else {
        let s = crate::io::load_scenario(&a.model)?;
        let flow = match s.model_flow {
            ModelFlow::Constant { .. } => s.model_flow,
            ModelFlow::Netcdf(mut src) => {
                src.start_time = Some(start_time.clone());
                ModelFlow::Netcdf(src)
            }
            _ => {
                return Err(format!(
                    "{}: model_flow: a tidal or gridded F_M is timed and placed from its own scenario's t = 0 and origin; \
                     give the model as a NetCDF file or a constant flow",
                    a.model
                ));
            }
        };
        (flow, a.model.clone())
    };

    // The flow error the glider measured against that model (its depth-averaged currents).
    let transect_end = match a.transect_end.as_deref().map(|t| parse_lat_lon_of("--transect-end", t)) {
        Some(end) => {
            let (lat, lon) = end?;
            let e = local(lat, lon);
            Some([e.x, e.y])
        }
        None => None,
    };
    let mut scenario = Scenario {
        name: Some(format!("Field comparison from {start_time}")),
        transect_end,
        model_flow,
        bias: Bias::Constant { velocity: [0.0, 0.0] },
        // Every other field is set by the run's placement and the speed below.
        ..clpt_engine::scenario::paper::base()
    };
    run.place(&mut scenario, local(goal_lat, goal_lon), a.steering);
    let resources = crate::flow_cmd::resources_for(&scenario, &base_path, &clpt_engine::Resources::default())?;
    // The flow error before the start falls outside the run's model grid: it is taken from the whole file.
    let fe = match clpt_glider::ngdac::looks_like_netcdf(&model_bytes) {
        true => crate::glider_cmd::against_netcdf(&a.model, &model_bytes, &a.layer, None, None, &d.currents)?,
        false => {
            let prepared = scenario.prepare_with(&resources).map_err(|e| e.to_string())?;
            crate::glider_cmd::against_prepared(&prepared, origin, t0, &d.currents, &a.model)
        }
    };
    let samples: Vec<(f64, Vec2)> = fe
        .samples
        .iter()
        .map(|s| (s.t_unix_s - t0, Vec2::new(s.u_m_s, s.v_m_s)))
        .collect();
    // The through-water speed: the dives' ground velocity minus their current, median.
    let (speed_m_s, speed_from) = match a.speed_m_s {
        Some(v) if v.is_finite() && v > 0.0 && v <= 5.0 => (v, "given".to_string()),
        Some(v) => return Err(format!("--speed-m-s must be in (0, 5], got {v}")),
        None => {
            let ds = run.dive_speed.ok_or(
                "the deployment has no current between two fixes to estimate the glider's speed from: give --speed-m-s",
            )?;
            (
                ds.speed_m_s,
                format!(
                    "median over {} dives of |fix-to-fix velocity − depth-averaged current|",
                    ds.dives
                ),
            )
        }
    };
    scenario.speed = speed_m_s;

    // The fixes after the start fix, in the run's frame and time (those inside the window are compared).
    let fixes: Vec<clpt_engine::estimation::track::TrackFix> = d.fixes[first + 1..]
        .iter()
        .map(|f| clpt_engine::estimation::track::TrackFix {
            t_s: f.t_unix_s - t0,
            position_m: local(f.lat_deg, f.lon_deg),
        })
        .collect();
    let cmp = clpt_engine::studies::field_data::compare_at_fixes(&scenario, &resources, &fixes, &samples)
        .map_err(|e| e.to_string())?;
    if cmp.fix_times_s.is_empty() {
        return Err(format!("no fix after the start fix within --hours {} h", a.hours));
    }
    let goal_m = Vec2::new(scenario.goal[0], scenario.goal[1]);
    let mut predictions = serde_json::Map::new();
    for p in &cmp.predictions {
        let value = match &p.error {
            Some(why) => json!({"error": why}),
            None => json!({
                "bias": p.bias,
                "predicted_error_m": p.predicted_error_m,
                "rms_m": p.rms_m,
                "fixes_used": p.fixes_used,
            }),
        };
        predictions.insert(p.name.to_string(), value);
    }
    let out = json!({
        "start_fix": {"t_unix_s": f0.t_unix_s, "lat_deg": f0.lat_deg, "lon_deg": f0.lon_deg},
        "start_time": start_time,
        "goal": {"lat_deg": goal_lat, "lon_deg": goal_lon, "x_m": goal_m.x, "y_m": goal_m.y},
        "goal_from": goal_from,
        "waypoint_switches_in_window": switches,
        "hours": a.hours,
        "speed_m_s": speed_m_s,
        "speed_from": speed_from,
        "scenario": scenario,
        "flow_error": {
            "samples_before_start": cmp.samples_before_start,
            "samples_in_window": cmp.samples_in_window,
            "skipped": fe.skipped,
        },
        "fix_times_s": cmp.fix_times_s,
        "observed_error_m": cmp.observed_error_m,
        "virtual_distance_to_goal_m": cmp.virtual_distance_to_goal_m,
        "predictions": predictions,
        "control": format!(
            "sampled at the glider's own {} surfacings after the start (the first fix of each; fixes at most {} s apart are one surfacing), steering {}; the predictions are the linearized error of that control",
            run.surfacing_times_s.len(),
            clpt_glider::run::SURFACING_GAP_S,
            match a.steering {
                clpt_engine::scenario::RealSteering::PreviousDiveCurrent =>
                    "against each glider's previous dive's depth-averaged current (F_M before the first dive)",
                clpt_engine::scenario::RealSteering::Model => "against F_M at the fix",
            }
        ),
        "warnings": d.warnings.iter().cloned().chain(run.switch_warnings()).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&out)
        .map(|s| s + "\n")
        .map_err(|e| e.to_string())
}
