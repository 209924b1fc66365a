//! Harmonic analysis of a flow-error series (docs/model.md §5): a least-squares fit
//! of a mean and tidal constituents to `t_s,u,v` samples, reported as tidal
//! ellipses in the scenario's convention (so a fit can be pasted back as a
//! `harmonic` bias), with the Rayleigh criterion guarding what a record of a
//! given length can resolve, and forecasting by evaluating the fit.

use crate::base::error::EngineError;
use crate::base::geom::Vec2;
use crate::flows::tide::{
    Constituent, Ellipse, HarmonicSeries, STANDARD_CONSTITUENTS, rad_per_s_from_deg_per_h, speed_deg_per_h,
};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// How the phases of a fit are referred, for every place that shows them.
pub const PHASE_REFERENCE: &str = "phases are lags of cos(ωt − φ) referred to t = 0 of the series' clock \
(for the bias: the run's t = 0); no astronomical arguments or nodal factors, so they are not Greenwich phases";

/// Rayleigh constant `R`: two frequencies are resolved when `|Δω| T ≥ 2π R`.
pub const RAYLEIGH_R: f64 = 1.0;

/// A time series of flow error (m/s) at times `t_s` (s, any origin).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Sample times, strictly increasing, s.
    pub t_s: Vec<f64>,
    /// East component, m/s.
    pub u: Vec<f64>,
    /// North component, m/s.
    pub v: Vec<f64>,
}

impl Series {
    /// Reads the CSV layout `t_s,u,v` (a header, then one sample per line;
    /// extra columns are ignored). Errors name the line.
    pub fn from_csv(text: &str, source_name: &str) -> Result<Self, EngineError> {
        let err = |line: usize, message: String| EngineError::Input {
            source_name: source_name.to_string(),
            line,
            message,
        };
        let mut s = Series::default();
        for (line, vals) in crate::base::table::read_numeric(text, source_name, &["t_s", "u", "v"], "t_s,u,v")? {
            if let Some(&prev) = s.t_s.last() {
                if vals[0] == prev {
                    return Err(err(line, format!("duplicate time t_s = {}", vals[0])));
                }
                if vals[0] < prev {
                    return Err(err(
                        line,
                        format!("times must increase: t_s = {} comes after {prev}", vals[0]),
                    ));
                }
            }
            if vals[1].abs() > 10.0 || vals[2].abs() > 10.0 {
                return Err(err(line, "u and v must be within ±10 m/s".to_string()));
            }
            s.t_s.push(vals[0]);
            s.u.push(vals[1]);
            s.v.push(vals[2]);
        }
        if s.t_s.is_empty() {
            return Err(err(2, "no samples after the header".to_string()));
        }
        Ok(s)
    }

    /// The constituents [`auto_constituents`] chooses for this series.
    pub fn auto_constituents(&self) -> Vec<String> {
        auto_constituents(self.record_length_s(), self.t_s.len())
    }

    /// Record length `T`, s.
    pub fn record_length_s(&self) -> f64 {
        match (self.t_s.first(), self.t_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// One fitted constituent.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedConstituent {
    /// Constituent name.
    pub name: String,
    /// Semi-major axis, m/s.
    pub major: f64,
    /// Signed semi-minor axis, m/s.
    pub minor: f64,
    /// Inclination, degrees in [0, 180).
    pub inclination_deg: f64,
    /// Phase, degrees in [0, 360), referred to `t_s = 0` of the series' clock
    /// ([`PHASE_REFERENCE`]: not a Greenwich phase).
    pub phase_deg: f64,
    /// Period, h.
    pub period_h: f64,
    /// Share of the series' variance this constituent carries (0–1).
    pub variance_fraction: f64,
}

/// The result of a harmonic fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HarmonicFit {
    /// Mean flow error, m/s.
    pub mean: [f64; 2],
    /// The constituents, in the order asked for.
    pub constituents: Vec<FittedConstituent>,
    /// RMS of the residual vector `|(u, v) − fit|`, m/s.
    pub residual_rms_m_s: f64,
    /// Share of the variance (about the mean) explained by the constituents.
    pub variance_explained: f64,
    /// Number of samples.
    pub samples: usize,
    /// Record length, h.
    pub record_length_h: f64,
    #[serde(skip)]
    series: HarmonicSeries,
}

impl HarmonicFit {
    /// The fitted flow error at `t_s` (same time origin as the series), m/s: the forecast.
    pub fn value(&self, t_s: f64) -> Vec2 {
        Vec2::new(self.mean[0], self.mean[1]) + self.series.value(t_s)
    }

    /// The fit as a scenario bias (`{"kind": "harmonic", ...}`), with times
    /// shifted so that the bias's `t = 0` is `t0_s` of the series' clock.
    pub fn as_bias(&self, t0_s: f64) -> crate::Bias {
        let constituents = self
            .constituents
            .iter()
            .map(|c| {
                let omega = std::f64::consts::TAU / (c.period_h * 3600.0);
                let phase = (c.phase_deg - (omega * t0_s).to_degrees()).rem_euclid(360.0);
                Constituent {
                    name: c.name.clone(),
                    major: c.major,
                    minor: c.minor,
                    inclination_deg: c.inclination_deg,
                    phase_deg: phase,
                    period_h: speed_deg_per_h(&c.name).is_none().then_some(c.period_h),
                }
            })
            .collect();
        crate::Bias::Harmonic {
            mean: self.mean,
            constituents,
        }
    }
}

/// Record length needed to separate two angular speeds (rad/s), s.
pub fn rayleigh_length_s(omega_a: f64, omega_b: f64) -> f64 {
    std::f64::consts::TAU * RAYLEIGH_R / (omega_a - omega_b).abs()
}

fn omega_of(name: &str) -> Result<f64, String> {
    speed_deg_per_h(name).map(rad_per_s_from_deg_per_h).ok_or_else(|| {
        format!(
            "unknown constituent {name:?}; use one of {}",
            STANDARD_CONSTITUENTS.map(|(n, _)| n).join(", ")
        )
    })
}

/// Chooses constituents by the Rayleigh criterion for a record of `length_s`
/// and `samples` samples: in order of typical importance, each one that is
/// resolved from the mean (at least one period) and from every one already
/// chosen, while the unknowns of each component (the mean and two per
/// constituent) stay at most half the samples, so the fit has as many
/// samples again as it has unknowns to check it with.
pub fn auto_constituents(length_s: f64, samples: usize) -> Vec<String> {
    const PRIORITY: [&str; 10] = ["M2", "K1", "S2", "O1", "N2", "M4", "K2", "P1", "Q1", "MS4"];
    let mut chosen: Vec<(&str, f64)> = Vec::new();
    for name in PRIORITY {
        if 2 * (1 + 2 * (chosen.len() + 1)) > samples {
            break;
        }
        let Ok(w) = omega_of(name) else { continue };
        let resolved_from_mean = w * length_s >= std::f64::consts::TAU * RAYLEIGH_R;
        if resolved_from_mean && chosen.iter().all(|&(_, c)| rayleigh_length_s(w, c) <= length_s) {
            chosen.push((name, w));
        }
    }
    chosen.into_iter().map(|(n, _)| n.to_string()).collect()
}

/// Fits `mean + Σ C_k cos ω_k t + S_k sin ω_k t` to the series by least squares.
///
/// Refuses unknown names, a pair the record cannot separate (naming both and
/// the length needed), and fewer samples than unknowns.
pub fn fit(series: &Series, names: &[String]) -> Result<HarmonicFit, EngineError> {
    let input = |message: String| EngineError::Input {
        source_name: "harmonic fit".into(),
        line: 0,
        message,
    };
    let n = series.t_s.len();
    let length_s = series.record_length_s();
    let mut omegas = Vec::with_capacity(names.len());
    for name in names {
        omegas.push(omega_of(name).map_err(input)?);
    }
    for i in 0..names.len() {
        for j in 0..i {
            if names[i].eq_ignore_ascii_case(&names[j]) {
                return Err(input(format!("constituent {} is listed twice", names[i])));
            }
            let need = rayleigh_length_s(omegas[i], omegas[j]);
            if need > length_s {
                return Err(input(format!(
                    "{} and {} cannot be separated by a record of {:.1} days: the Rayleigh criterion needs {:.1} days",
                    names[j],
                    names[i],
                    length_s / 86_400.0,
                    need / 86_400.0
                )));
            }
        }
        let one_period = std::f64::consts::TAU * RAYLEIGH_R / omegas[i];
        if one_period > length_s {
            return Err(input(format!(
                "{} is not resolved from the mean by a record of {:.1} h: it needs {:.1} h",
                names[i],
                length_s / 3600.0,
                one_period / 3600.0
            )));
        }
    }
    let unknowns = 1 + 2 * names.len();
    if n < unknowns {
        return Err(input(format!(
            "{n} samples cannot determine {unknowns} unknowns (mean and a cosine and sine per constituent)"
        )));
    }
    let design = DMatrix::from_fn(n, unknowns, |r, c| {
        let t = series.t_s[r];
        match c {
            0 => 1.0,
            c if c % 2 == 1 => (omegas[(c - 1) / 2] * t).cos(),
            c => (omegas[(c - 1) / 2] * t).sin(),
        }
    });
    let svd = design.clone().svd(true, true);
    let solve = |y: &[f64]| -> Result<DVector<f64>, EngineError> {
        let b = DVector::from_column_slice(y);
        svd.solve(&b, 1e-12)
            .map_err(|e| input(format!("least squares failed: {e}")))
    };
    let (xu, xv) = (solve(&series.u)?, solve(&series.v)?);
    let mut hs = HarmonicSeries::default();
    let mut constituents = Vec::with_capacity(names.len());
    let var_total: f64 = {
        let mu = series.u.iter().sum::<f64>() / n as f64;
        let mv = series.v.iter().sum::<f64>() / n as f64;
        (0..n)
            .map(|k| (series.u[k] - mu).powi(2) + (series.v[k] - mv).powi(2))
            .sum::<f64>()
            / n as f64
    };
    for (k, name) in names.iter().enumerate() {
        let c = Vec2::new(xu[1 + 2 * k], xv[1 + 2 * k]);
        let s = Vec2::new(xu[2 + 2 * k], xv[2 + 2 * k]);
        let e = Ellipse::from_coefficients(c, s);
        let canonical = STANDARD_CONSTITUENTS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map_or(name.as_str(), |(n, _)| n);
        constituents.push(FittedConstituent {
            name: canonical.to_string(),
            major: e.major,
            minor: e.minor,
            inclination_deg: e.inclination_deg,
            phase_deg: e.phase_deg,
            period_h: std::f64::consts::TAU / omegas[k] / 3600.0,
            // Mean square of C cos + S sin over a period: (|C|² + |S|²) / 2.
            variance_fraction: if var_total > 0.0 {
                0.5 * (c.norm_squared() + s.norm_squared()) / var_total
            } else {
                0.0
            },
        });
        hs.omega_rad_s.push(omegas[k]);
        hs.cos_coef.push(c);
        hs.sin_coef.push(s);
    }
    let fitted_u = &design * &xu;
    let fitted_v = &design * &xv;
    let resid: f64 = (0..n)
        .map(|k| (series.u[k] - fitted_u[k]).powi(2) + (series.v[k] - fitted_v[k]).powi(2))
        .sum::<f64>()
        / n as f64;
    Ok(HarmonicFit {
        mean: [xu[0], xv[0]],
        constituents,
        residual_rms_m_s: resid.sqrt(),
        variance_explained: if var_total > 0.0 {
            (1.0 - resid / var_total).clamp(0.0, 1.0)
        } else {
            1.0
        },
        samples: n,
        record_length_h: length_s / 3600.0,
        series: hs,
    })
}
