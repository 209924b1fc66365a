//! Built-in scenarios: the paper's simulations and teaching cases, placed at a
//! geographic origin in Long Bay off South Carolina, as in the paper's field
//! deployment, far enough offshore that every preset starts, ends and travels
//! in the water (checked against the 1:10m land in `tests/presets_water.rs`).

use crate::flows::bias::Bias;
use crate::flows::flow::ModelFlow;
use crate::scenario::Scenario;
use crate::scenario::paper;
pub use crate::scenario::paper::{LONG_BAY, PAPER_BIAS_M_S, TRANSECT_BIAS_DIVISOR};

/// A built-in scenario. Its kebab-case [`name`](PresetId::name) is how the
/// CLI, links, stored state and files refer to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PresetId {
    /// The paper's Simulation I: constant flow and bias (the closed form applies).
    Simulation1,
    /// The paper's Simulation II: the same bias in a tidal model flow.
    Simulation2,
    /// The paper's field comparison on synthetic data (sampled control, GPS fixes).
    FieldCase,
    /// A cross flow stronger than the glider's speed.
    StrongCrossFlow,
    /// The paper's second glider, shuttling along a transect.
    Transect,
}

/// A name that is not one of the built-in scenarios.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no preset {name:?}; choose one of {}", PresetId::names().join(", "))]
pub struct UnknownPreset {
    /// The name that was asked for.
    pub name: String,
}

impl PresetId {
    /// Every preset, in menu order.
    pub const ALL: [PresetId; 5] = [
        PresetId::Simulation1,
        PresetId::Simulation2,
        PresetId::FieldCase,
        PresetId::StrongCrossFlow,
        PresetId::Transect,
    ];

    /// The kebab-case name (`simulation-1`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Simulation1 => "simulation-1",
            Self::Simulation2 => "simulation-2",
            Self::FieldCase => "field-case",
            Self::StrongCrossFlow => "strong-cross-flow",
            Self::Transect => "transect",
        }
    }

    /// Every name, in menu order.
    pub fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|p| p.name()).collect()
    }

    /// The preset of a kebab-case name.
    pub fn from_name(name: &str) -> Result<Self, UnknownPreset> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| UnknownPreset { name: name.to_string() })
    }

    /// The scenario of this preset.
    pub fn scenario(self) -> Scenario {
        build(self)
    }

    /// The title shown in menus (the scenario's `name`).
    pub fn title(self) -> &'static str {
        match self {
            Self::Simulation1 => "Simulation I",
            Self::Simulation2 => "Simulation II",
            Self::FieldCase => crate::studies::field::TITLE,
            Self::StrongCrossFlow => "Strong cross flow",
            Self::Transect => "Transect",
        }
    }
}

impl std::fmt::Display for PresetId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for PresetId {
    type Err = UnknownPreset;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::from_name(s)
    }
}

/// Seed of the synthetic flow-error record of the `field-case` preset.
pub const FIELD_CASE_SEED: u64 = 1;

/// A built-in scenario by its kebab-case name, or `None` if there is none of that name.
pub fn preset(name: &str) -> Option<Scenario> {
    PresetId::from_name(name).ok().map(PresetId::scenario)
}

fn build(id: PresetId) -> Scenario {
    let base = paper::base();
    match id {
        PresetId::Simulation1 => Scenario {
            name: Some(PresetId::Simulation1.title().into()),
            description: Some(
                "The paper's Simulation I: constant model flow (0.15, 0.03) m/s and constant bias (-0.0764, -0.0083) m/s. \
                 The closed form (eq. 27) applies until the virtual glider reaches the goal."
                    .into(),
            ),
            ..base
        },
        PresetId::Simulation2 => Scenario {
            name: Some(PresetId::Simulation2.title().into()),
            description: Some(
                "The paper's Simulation II: the same bias in a tidal model flow (M2 and K1 ellipses, amplitude growing offshore). \
                 The linearized error is integrated along the virtual path; no closed form applies."
                    .into(),
            ),
            model_flow: paper::simulation_2_flow(),
            duration_s: 48.0 * 3600.0,
            ..base
        },
        PresetId::StrongCrossFlow => Scenario {
            name: Some(PresetId::StrongCrossFlow.title().into()),
            description: Some(
                "A cross flow of 0.30 m/s exceeds the glider's 0.24 m/s: the controller cannot cancel it, spends its full speed \
                 against it and is carried off course. The infeasible span is flagged."
                    .into(),
            ),
            start: [-20_000.0, 0.0],
            model_flow: ModelFlow::Constant { velocity: [0.05, 0.30] },
            duration_s: 24.0 * 3600.0,
            ..base
        },
        PresetId::Transect => Scenario {
            name: Some(PresetId::Transect.title().into()),
            description: Some(
                "The paper's second glider: it starts 1 km inside the shore end of an 11 km cross-shore transect \
                 and shuttles along it, switching its station-keeping goal to the other end each time it arrives. \
                 The closed form covers the first leg; at each switch the linearized error jumps by the saltation \
                 matrix, because the real glider arrives earlier or later than the virtual one. The bias is 1/16 \
                 of the paper's, so the linearized error stays close to the observed one: from an hour after both \
                 gliders have switched until either switches again it is within 10 % of it (at most 9.2 %). In the \
                 first hour after a switch, and while the real glider has already turned for the other end (it \
                 arrives up to 0.9 h early), the two differ more. With a quarter of the paper's bias the gap \
                 reaches 39 % and the real glider arrives 2.9 h early."
                    .into(),
            ),
            start: [-6_000.0, 8_000.0],
            transect_end: Some([-6_600.0, 8_800.0]),
            bias: Bias::Constant {
                velocity: [
                    PAPER_BIAS_M_S[0] / TRANSECT_BIAS_DIVISOR,
                    PAPER_BIAS_M_S[1] / TRANSECT_BIAS_DIVISOR,
                ],
            },
            duration_s: 48.0 * 3600.0,
            ..base
        },
        PresetId::FieldCase => crate::studies::field::truth_scenario(FIELD_CASE_SEED).1,
    }
}

/// All built-in scenarios with their names.
pub fn all() -> Vec<(&'static str, Scenario)> {
    PresetId::ALL.iter().map(|&p| (p.name(), p.scenario())).collect()
}
