//! Flow biases `f(p, t)`: the part of the real ocean the model misses. All
//! kinds but `netcdf` are spatially uniform, which is what the error
//! sensitivity matrix (docs/model.md §5) and the closed form assume. A `netcdf`
//! bias is a second ocean-model file taken as the truth: `f = truth − F_M`
//! where the vehicle is; the linearized error then uses `f` along the
//! virtual path and the closed form does not apply.

use crate::base::error::ScenarioError;
use crate::base::geom::Vec2;
use crate::base::validate::{self, MAX_BIAS_SPEED_M_S, check_velocity};
use crate::flows::flow::{FlowGrids, NetcdfSource};
use crate::flows::flow::{GriddedFlow, ModelFlowField};
use crate::flows::tide::{Constituent, HarmonicSeries};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// A bias as written in a scenario file (`"kind"` selects the variant).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Bias {
    /// Uniform and steady bias.
    Constant {
        /// Bias velocity `[east, north]`, m/s.
        velocity: [f64; 2],
    },
    /// `mean + Σ_k R(θ_k)[a_k cos(ω_k t − φ_k), b_k sin(ω_k t − φ_k)]` (no gradient).
    Harmonic {
        /// Mean bias, m/s.
        mean: [f64; 2],
        /// Constituents (tidal ellipses of the bias).
        constituents: Vec<Constituent>,
    },
    /// First-order Gauss–Markov process per component:
    /// `ḟ = −(f − mean)/τ + noise`, stationary standard deviation `std_m_s`.
    GaussMarkov {
        /// Mean bias, m/s.
        mean: [f64; 2],
        /// Stationary standard deviation of each component, m/s.
        std_m_s: f64,
        /// Correlation time τ, s.
        tau_s: f64,
        /// Seed of the realisation (the same seed gives the same bias).
        #[serde(default = "default_seed")]
        seed: u64,
    },
    /// A measured or synthetic series, linear between samples and held
    /// constant outside them; times from the start of the run.
    Series {
        /// Sample times, strictly increasing, s.
        t_s: Vec<f64>,
        /// East component, m/s.
        u: Vec<f64>,
        /// North component, m/s.
        v: Vec<f64>,
    },
    /// A second ocean-model file (or the same product's analysis) as the
    /// real flow: the bias is truth − model flow where the vehicle is.
    Netcdf(NetcdfSource),
}

fn default_seed() -> u64 {
    1
}

/// A realised bias, ready to evaluate at any time of the run.
#[derive(Debug, Clone, PartialEq)]
pub enum BiasField {
    /// Uniform and steady.
    Constant(Vec2),
    /// Mean plus harmonic terms.
    Harmonic {
        /// Mean, m/s.
        mean: Vec2,
        /// The harmonic terms.
        series: HarmonicSeries,
    },
    /// A sampled realisation, linear between samples.
    Sampled {
        /// Sample spacing, s.
        step_s: f64,
        /// Values at `k · step_s`, m/s.
        values: Vec<Vec2>,
    },
    /// An irregular series, linear between samples, constant outside.
    Irregular {
        /// Sample times, s.
        t_s: Vec<f64>,
        /// Values, m/s.
        values: Vec<Vec2>,
    },
    /// Truth − model: the truth's gridded flow (edge values outside its grid,
    /// zero at its land) minus the model flow, at the vehicle's position.
    Truth {
        /// The real flow, m/s.
        truth: std::sync::Arc<GriddedFlow>,
        /// The model flow `F_M`.
        model: Box<ModelFlowField>,
    },
}

impl Bias {
    /// Validates and realises the bias for a run of `duration_s` sampled at
    /// `dt_s`; `field` is its JSON path. A NetCDF bias is refused: its file
    /// must be loaded ([`Bias::field_with`]).
    pub fn field(&self, field: &str, duration_s: f64, dt_s: f64) -> Result<BiasField, ScenarioError> {
        self.field_with(
            field,
            duration_s,
            dt_s,
            &ModelFlowField::Constant(Vec2::zeros()),
            Some(&FlowGrids::new()),
        )
    }

    /// As [`Bias::field`], with the model flow (a NetCDF bias is truth minus
    /// it) and the loaded grids. With `None`, a NetCDF source is only checked
    /// for what needs no file and stands in as a zero bias.
    pub fn field_with(
        &self,
        field: &str,
        duration_s: f64,
        dt_s: f64,
        model: &ModelFlowField,
        grids: Option<&FlowGrids>,
    ) -> Result<BiasField, ScenarioError> {
        match self {
            Self::Constant { velocity } => {
                let v = check_velocity(
                    *velocity,
                    MAX_BIAS_SPEED_M_S,
                    &format!("{field}.velocity"),
                    "bias speed",
                )?;
                Ok(BiasField::Constant(v))
            }
            Self::Harmonic { mean, constituents } => {
                let mean = check_velocity(*mean, MAX_BIAS_SPEED_M_S, &format!("{field}.mean"), "bias speed")?;
                let series = HarmonicSeries::from_constituents(constituents, &format!("{field}.constituents"))?;
                Ok(BiasField::Harmonic { mean, series })
            }
            Self::GaussMarkov {
                mean,
                std_m_s,
                tau_s,
                seed,
            } => {
                let mean = check_velocity(*mean, MAX_BIAS_SPEED_M_S, &format!("{field}.mean"), "bias speed")?;
                validate::GAUSS_MARKOV_STD.check(*std_m_s, &format!("{field}.std_m_s"))?;
                validate::GAUSS_MARKOV_TAU.check(*tau_s, &format!("{field}.tau_s"))?;
                // Half-step samples: RK4's stage times fall on them exactly.
                let step_s = dt_s * 0.5;
                let n = (duration_s / step_s).ceil() as usize + 2;
                Ok(BiasField::Sampled {
                    step_s,
                    values: gauss_markov_series(mean, *std_m_s, *tau_s, step_s, n, *seed),
                })
            }
            Self::Series { t_s, u, v } => {
                if t_s.is_empty() || t_s.len() != u.len() || t_s.len() != v.len() {
                    return Err(ScenarioError::invalid(
                        format!("{field}.t_s"),
                        format!(
                            "t_s, u and v need the same, non-zero length; got {}, {}, {}",
                            t_s.len(),
                            u.len(),
                            v.len()
                        ),
                    ));
                }
                if t_s.iter().any(|t| !t.is_finite()) || t_s.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(ScenarioError::invalid(
                        format!("{field}.t_s"),
                        "must be finite and strictly increasing",
                    ));
                }
                if let Some(k) = (0..u.len())
                    .find(|&k| !(u[k].is_finite() && v[k].is_finite() && u[k].hypot(v[k]) <= MAX_BIAS_SPEED_M_S))
                {
                    return Err(ScenarioError::invalid(
                        format!("{field}.u[{k}]"),
                        "u and v must be finite with a speed of at most 5 m/s",
                    ));
                }
                let values = u.iter().zip(v).map(|(&a, &b)| Vec2::new(a, b)).collect();
                Ok(BiasField::Irregular {
                    t_s: t_s.clone(),
                    values,
                })
            }
            Self::Netcdf(source) => {
                // The truth is a flow: validated and land-zeroed as a model flow is.
                let truth =
                    match crate::flows::flow::ModelFlow::Netcdf(source.clone()).field_with(field, duration_s, grids)? {
                        ModelFlowField::Gridded(g) => g,
                        _ => return Ok(BiasField::Constant(Vec2::zeros())),
                    };
                // Edge values outside the truth's grid: a copy only when its policy differs.
                let truth = if truth.outside == crate::flows::flow::OutsidePolicy::Clamp {
                    truth
                } else {
                    std::sync::Arc::new(GriddedFlow {
                        outside: crate::flows::flow::OutsidePolicy::Clamp,
                        ..(*truth).clone()
                    })
                };
                Ok(BiasField::Truth {
                    truth,
                    model: Box::new(model.clone()),
                })
            }
        }
    }
}

/// `n` samples, `step_s` apart, of a stationary first-order Gauss–Markov
/// process per component (exact discretisation: `f_{k+1} − μ = φ (f_k − μ) + σ√(1−φ²) ξ`,
/// `φ = e^{−step/τ}`), starting from the stationary distribution.
pub fn gauss_markov_series(mean: Vec2, std_m_s: f64, tau_s: f64, step_s: f64, n: usize, seed: u64) -> Vec<Vec2> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let phi = (-step_s / tau_s).exp();
    let kick = std_m_s * (1.0 - phi * phi).max(0.0).sqrt();
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let mut dev = Vec2::new(normal(), normal()) * std_m_s;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        out.push(mean + dev);
        dev = dev * phi + Vec2::new(normal(), normal()) * kick;
    }
    out
}

impl BiasField {
    /// `f(p, t)`, m/s (independent of `p` except for a `netcdf` truth).
    pub fn velocity(&self, p: Vec2, t_s: f64) -> Vec2 {
        match self {
            Self::Constant(v) => *v,
            Self::Harmonic { mean, series } => mean + series.value(t_s),
            Self::Sampled { step_s, values } => {
                let x = (t_s / step_s).max(0.0);
                let k = (x.floor() as usize).min(values.len().saturating_sub(2));
                let w = (x - k as f64).clamp(0.0, 1.0);
                values[k] * (1.0 - w) + values[(k + 1).min(values.len() - 1)] * w
            }
            Self::Irregular { t_s: ts, values } => {
                let j = ts.partition_point(|&x| x <= t_s);
                if j == 0 {
                    values[0]
                } else if j >= ts.len() {
                    values[ts.len() - 1]
                } else {
                    let w = (t_s - ts[j - 1]) / (ts[j] - ts[j - 1]);
                    values[j - 1] * (1.0 - w) + values[j] * w
                }
            }
            Self::Truth { truth, model } => truth.sample(p, t_s).velocity - model.velocity(p, t_s),
        }
    }

    /// The bias when it is uniform and steady (the closed form's condition);
    /// `None` for every other kind, a `netcdf` truth included.
    pub fn as_constant(&self) -> Option<Vec2> {
        match self {
            Self::Constant(v) => Some(*v),
            _ => None,
        }
    }
}
