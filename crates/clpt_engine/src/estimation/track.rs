//! A glider's own track: a CSV of surfacing fixes (time and position, as
//! latitude/longitude about the scenario's origin or as east/north metres),
//! compared with a run — the observed error at the fixes against the
//! predicted error, and the constant bias they imply.

use crate::base::error::EngineError;
use crate::base::geom::{GeoOrigin, Vec2};
use crate::estimation::estimate::{BiasEstimate, estimate_constant_bias};
use crate::estimation::gauss_newton::gauss_newton_to;
use crate::scenario::Prepared;
use crate::simulation::simulate::{Fix, Run};

/// One fix of a glider track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackFix {
    /// Time from the start of the run, s.
    pub t_s: f64,
    /// Position in the local frame, m.
    pub position_m: Vec2,
}

/// Reads a track: header `t_s,x_m,y_m` (east/north metres) or
/// `t_s,lat_deg,lon_deg` (degrees, needs the scenario's `origin`); times
/// strictly increasing. Errors name the line.
pub fn read_track(text: &str, source_name: &str, origin: Option<GeoOrigin>) -> Result<Vec<TrackFix>, EngineError> {
    let err = |line: usize, message: String| EngineError::Input {
        source_name: source_name.to_string(),
        line,
        message,
    };
    let header = text.lines().next().unwrap_or("");
    let geographic = header.split(',').any(|h| h.trim() == "lat_deg");
    let rows = if geographic {
        let o = origin.ok_or_else(|| err(1, "a track in lat_deg,lon_deg needs a scenario with an origin".into()))?;
        crate::base::table::read_numeric(
            text,
            source_name,
            &["t_s", "lat_deg", "lon_deg"],
            "t_s,lat_deg,lon_deg or t_s,x_m,y_m",
        )?
        .into_iter()
        .map(|(line, v)| {
            // Out-of-range degrees would project to huge or infinite metres.
            if !(-90.0..=90.0).contains(&v[1]) {
                return Err(err(line, format!("lat_deg must be in [-90, 90], got {:?}", v[1])));
            }
            if !(-180.0..=360.0).contains(&v[2]) {
                return Err(err(line, format!("lon_deg must be in [-180, 360], got {:?}", v[2])));
            }
            Ok((line, v[0], o.local_from_lat_lon(v[1], v[2])))
        })
        .collect::<Result<Vec<_>, _>>()?
    } else {
        crate::base::table::read_numeric(
            text,
            source_name,
            &["t_s", "x_m", "y_m"],
            "t_s,x_m,y_m or t_s,lat_deg,lon_deg",
        )?
        .into_iter()
        .map(|(line, v)| (line, v[0], Vec2::new(v[1], v[2])))
        .collect()
    };
    let mut out: Vec<TrackFix> = Vec::with_capacity(rows.len());
    for (line, t, p) in rows {
        if let Some(prev) = out.last().filter(|prev| t <= prev.t_s) {
            return Err(err(line, format!("times must increase: t_s = {t} after {}", prev.t_s)));
        }
        out.push(TrackFix { t_s: t, position_m: p });
    }
    if out.is_empty() {
        return Err(err(2, "no fixes after the header".into()));
    }
    Ok(out)
}

/// A track compared with a run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackComparison {
    /// The fixes inside the run, at the nearest sample.
    pub fixes: Vec<Fix>,
    /// Observed error `fix − z`, m, per fix.
    pub observed_m: Vec<Vec2>,
    /// Linearized (predicted) error at the fix, m, where it exists.
    pub predicted_m: Vec<Option<Vec2>>,
    /// The constant bias the fixes imply, fitted as [`Self::bias_fit`] says.
    pub bias: Option<BiasEstimate>,
    /// How [`Self::bias`] was fitted.
    pub bias_fit: BiasFit,
    /// Fixes outside the run's time span (ignored).
    pub outside: usize,
    /// Why none of the fixes is this run's ([`belongs_to_run`]); then the
    /// fields above are empty: nothing is estimated from them.
    pub not_this_run: Option<NotThisRun>,
}

/// How a track's constant bias was fitted.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum BiasFit {
    /// Least squares on the linearization `e = M f` along the run: Gauss–Newton's first step.
    #[default]
    Linear,
    /// Gauss–Newton on the simulation from the linear fit, the Jacobian re-taken at each iterate.
    GaussNewton {
        /// The iterations it took.
        iterations: usize,
        /// The size of its last step, m/s.
        last_step_m_s: f64,
        /// The step it stops at, m/s: [`TRACK_STEP_SHARE_OF_SD`] of the
        /// linear fit's smaller standard deviation, or
        /// [`TRACK_STEP_TOLERANCE_M_S`] when that is smaller.
        tolerance_m_s: f64,
        /// Whether the last step was below `tolerance_m_s`; if not, it
        /// stopped at [`TRACK_MAX_ITERATIONS`].
        converged: bool,
    },
}

/// The most Gauss–Newton iterations a track's bias is refined by.
pub const TRACK_MAX_ITERATIONS: usize = 20;
/// The smallest step Gauss–Newton on a track stops at, m/s.
pub const TRACK_STEP_TOLERANCE_M_S: f64 = 1e-9;
/// Gauss–Newton on a track stops once a step is below this share of the
/// estimate's smaller standard deviation (the linear fit's): a real
/// deployment's fixes leave residuals of hundreds of metres, where it
/// converges linearly (each step ~0.6 of the one before on the NGDAC
/// deployment) and steps far below the estimate's spread change nothing a
/// user can read.
pub const TRACK_STEP_SHARE_OF_SD: f64 = 0.01;

/// How far the first fix of a track may be from the virtual glider at its
/// time `t` for the track to be the run's: this many metres …
pub const START_TOLERANCE_M: f64 = 1000.0;
/// … plus `t` times this speed, m/s: the largest bias the app's fields allow
/// (|f| ≤ 0.5 m/s), which the real glider drifts from the virtual one at most.
pub const DRIFT_M_S: f64 = 0.5;

/// Why a track's fixes do not belong to a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NotThisRun {
    /// The track's first fix in the run is farther from the virtual glider than the rule allows.
    StartsAway {
        /// The distance, m.
        gap_m: f64,
        /// What the rule allows there, m.
        allowed_m: f64,
        /// The fix's time, s from the run's `t = 0`.
        t_s: f64,
    },
    /// No fix lies in the run's time span.
    NoFixInRun {
        /// The track's first fix, s from the run's `t = 0`.
        first_s: f64,
        /// Its last fix, s from the run's `t = 0`.
        last_s: f64,
    },
    /// The run's goal is not known to be the glider's: its files do not say
    /// where it was going, and none was given.
    GoalUnknown,
}

impl std::fmt::Display for NotThisRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::StartsAway { gap_m, allowed_m, t_s } => write!(
                f,
                "its first fix in the run (t = {:.2} h) is {:.1} km from the virtual glider, farther than the \
                 {:.1} km a glider that started with it could be",
                t_s / 3600.0,
                gap_m / 1000.0,
                allowed_m / 1000.0
            ),
            Self::NoFixInRun { first_s, last_s } => write!(
                f,
                "no fix lies in the run's time span (the fixes are from {:+.1} h to {:+.1} h of its t = 0)",
                first_s / 3600.0,
                last_s / 3600.0
            ),
            Self::GoalUnknown => write!(
                f,
                "the glider's files do not say where it was going, so the run's goal is a guess until you set it"
            ),
        }
    }
}

impl TrackComparison {
    /// The comparison of a track of `fixes` fixes that is not the run's: nothing compared.
    pub fn refused(why: NotThisRun, fixes: usize) -> Self {
        Self {
            fixes: Vec::new(),
            observed_m: Vec::new(),
            predicted_m: Vec::new(),
            bias: None,
            bias_fit: BiasFit::Linear,
            outside: fixes,
            not_this_run: Some(why),
        }
    }

    /// Refines the linear fit of the bias by Gauss–Newton on `prepared`, the
    /// scenario `run` is of (its flow, model-file grids and land), stopping
    /// when a step is below 1 % of the linear fit's smaller standard deviation
    /// or 1e-9 m/s, whichever is larger (at most 20 iterations). Without a linear
    /// fit there is nothing to refine; on an error the linear fit stays, and
    /// [`Self::bias_fit`] says it is one.
    pub fn refine_bias(&mut self, prepared: &Prepared, run: &Run, gps_noise_m: f64) -> Result<(), EngineError> {
        let Some(linear) = self.bias else {
            return Ok(());
        };
        let sd_m_s = linear.covariance[(0, 0)].min(linear.covariance[(1, 1)]).max(0.0).sqrt();
        let tolerance_m_s = (TRACK_STEP_SHARE_OF_SD * sd_m_s).max(TRACK_STEP_TOLERANCE_M_S);
        let g = gauss_newton_to(
            prepared,
            run,
            &self.fixes,
            linear.bias_m_s,
            gps_noise_m,
            TRACK_MAX_ITERATIONS,
            tolerance_m_s,
        )?;
        let last_step_m_s = g.iterations.last().map_or(0.0, |i| i.step_m_s);
        self.bias = Some(g.estimate);
        self.bias_fit = BiasFit::GaussNewton {
            iterations: g.iterations.len(),
            last_step_m_s,
            tolerance_m_s,
            converged: last_step_m_s < tolerance_m_s,
        };
        Ok(())
    }
}

/// The rule for a track's fixes to be a run's (docs/files.md): the first fix
/// at `t` in `[0, duration]` lies within [`START_TOLERANCE_M`] + `t` ×
/// [`DRIFT_M_S`] of the virtual glider at `t` — the glider started where the
/// run starts, at its `t = 0`. Then the fixes in `[0, duration]` count.
pub fn belongs_to_run(run: &Run, track: &[TrackFix]) -> Result<(), NotThisRun> {
    let t_end = run.times_s.last().copied().unwrap_or(0.0);
    let (Some(first), Some(last)) = (track.first(), track.last()) else {
        return Ok(());
    };
    let Some(f) = track.iter().find(|f| (0.0..=t_end).contains(&f.t_s)) else {
        return Err(NotThisRun::NoFixInRun {
            first_s: first.t_s,
            last_s: last.t_s,
        });
    };
    let k = run.sample_at(f.t_s);
    let gap_m = (f.position_m - run.virtual_m[k]).norm();
    let allowed_m = START_TOLERANCE_M + DRIFT_M_S * f.t_s;
    if gap_m <= allowed_m {
        Ok(())
    } else {
        Err(NotThisRun::StartsAway {
            gap_m,
            allowed_m,
            t_s: f.t_s,
        })
    }
}

/// Compares a track with a run: each fix is matched to the run's nearest
/// sample (so the run's `dt_s` should be small next to the fix spacing).
pub fn compare_track(run: &Run, track: &[TrackFix], gps_noise_m: f64) -> TrackComparison {
    let t_end = run.times_s.last().copied().unwrap_or(0.0);
    if let Err(why) = belongs_to_run(run, track) {
        return TrackComparison::refused(why, track.len());
    }
    let mut fixes = Vec::new();
    let mut outside = 0;
    for f in track {
        if f.t_s < 0.0 || f.t_s > t_end {
            outside += 1;
            continue;
        }
        let k = run.sample_at(f.t_s);
        fixes.push(Fix {
            index: k,
            t_s: run.times_s[k],
            position_m: f.position_m,
            noise_gain: Vec::new(),
        });
    }
    let observed_m = fixes.iter().map(|f| f.observed_error(run)).collect();
    let predicted_m = fixes.iter().map(|f| run.err_lin_m[f.index]).collect();
    // The track's fixes carry no feedback gains: ordinary least squares, with
    // the GPS noise as the residual's standard deviation when it is given.
    let bias = estimate_constant_bias(run, &fixes, gps_noise_m);
    TrackComparison {
        fixes,
        observed_m,
        predicted_m,
        bias,
        bias_fit: BiasFit::Linear,
        outside,
        not_this_run: None,
    }
}
