//! The paper's setting: its bias, its glider and the geographic origin of the
//! built-in scenarios (Long Bay off South Carolina, as in its field
//! deployment), and the model flow of its Simulation II. The presets
//! (`crate::presets`) and the field case (`crate::studies::field`) start from these.

use crate::base::geom::GeoOrigin;
use crate::flows::bias::Bias;
use crate::flows::flow::ModelFlow;
use crate::flows::tide::Constituent;
use crate::scenario::{DEFAULT_ARRIVAL_RADIUS_M, Scenario};

/// Geographic origin of the presets: 33.4° N, 78.55° W, in Long Bay about
/// 45 km south-east of Myrtle Beach, SC (44.6 km from the nearest 1:10m
/// coast, so the 30 km disk around it is water). The presets' local geometry
/// (metres from this origin) is the paper's.
pub const LONG_BAY: GeoOrigin = GeoOrigin {
    lat_deg: 33.4,
    lon_deg: -78.55,
};

/// The paper's mean flow bias, m/s.
pub const PAPER_BIAS_M_S: [f64; 2] = [-0.0764, -0.0083];

/// The transect preset's bias is the paper's divided by this (small enough
/// for the linearization to hold across the goal switches; `tests/transect_gap.rs`).
pub const TRANSECT_BIAS_DIVISOR: f64 = 16.0;

/// A tidal constituent by its ellipse (major and minor axes, m/s; inclination and phase, degrees)
/// with its standard period.
pub fn constituent(name: &str, major: f64, minor: f64, inclination_deg: f64, phase_deg: f64) -> Constituent {
    Constituent {
        name: name.into(),
        major,
        minor,
        inclination_deg,
        phase_deg,
        period_h: None,
    }
}

/// The presets' common scenario: the paper's glider (0.24 m/s) 21.5 km from
/// its goal at the origin, in the paper's constant model flow and bias, for
/// 20 h at 30 s steps (no name, no description).
pub fn base() -> Scenario {
    Scenario {
        name: None,
        description: None,
        speed: 0.24,
        goal: [0.0, 0.0],
        start: [-20_000.0, 8_000.0],
        transect_end: None,
        model_flow: ModelFlow::Constant { velocity: [0.15, 0.03] },
        bias: Bias::Constant {
            velocity: PAPER_BIAS_M_S,
        },
        duration_s: 20.0 * 3600.0,
        dt_s: 30.0,
        arrival_radius_m: DEFAULT_ARRIVAL_RADIUS_M,
        origin: Some(LONG_BAY),
        surfacing_period_s: None,
        surfacing_times_s: None,
        gps_noise_m: 0.0,
        gps_seed: 1,
        real_steering: Default::default(),
        start_time: None,
        coastline: true,
    }
}

/// The tidal model flow of the paper's Simulation II: M2 and K1 ellipses whose
/// amplitude grows offshore.
pub fn simulation_2_flow() -> ModelFlow {
    ModelFlow::Tidal {
        mean: [0.10, 0.02],
        amplitude_gradient_per_m: [1.0e-5, 0.0],
        constituents: vec![
            constituent("M2", 0.08, 0.015, 30.0, 40.0),
            constituent("K1", 0.03, -0.005, 120.0, 10.0),
        ],
    }
}
