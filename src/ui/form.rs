//! The scenario's numbers as a table: each row is a label, the unit it is
//! shown in, its allowed range (the engine's own, from
//! `clpt_engine::validate`) and how to read and write it. One function draws
//! any row and turns a commit into an action.

use super::fields::{FieldBuffers, FieldOutcome};
use crate::model::action::{Action, Actions};
use clpt_engine::base::validate::{self, Range};
use clpt_engine::flows::tide::Constituent;
use clpt_engine::{Bias, ModelFlow, Scenario};

/// One editable number of the scenario.
pub struct Row {
    /// Field id (keys the text buffer).
    pub id: &'static str,
    /// Label, also the name in refusal messages.
    pub label: &'static str,
    /// Engine units per shown unit (1000 for metres shown as km).
    pub per_unit: f64,
    /// Allowed range in shown units (the engine's range, scaled).
    pub range: Range,
    /// The value in engine units, if the scenario has this field.
    pub get: fn(&Scenario) -> Option<f64>,
    /// Writes a value in engine units.
    pub set: fn(&mut Scenario, f64),
}

/// A coordinate's range shown in km.
const COORD_KM: Range = Range::closed(-validate::MAX_COORD_M / 1000.0, validate::MAX_COORD_M / 1000.0, "km");
/// A model-flow component's range (the engine also bounds the speed).
const FLOW_COMPONENT: Range = Range::closed(-validate::MAX_FLOW_SPEED_M_S, validate::MAX_FLOW_SPEED_M_S, "m/s");
/// A bias component's range (the engine also bounds the speed).
const BIAS_COMPONENT: Range = Range::closed(-validate::MAX_BIAS_SPEED_M_S, validate::MAX_BIAS_SPEED_M_S, "m/s");
/// Seeds typed in the app (any integer the field can hold exactly).
const SEED: Range = Range::closed(0.0, 1e9, "");

/// The vehicle: speed, start, goal.
pub const VEHICLE: [Row; 5] = [
    Row {
        id: "speed",
        label: "speed",
        per_unit: 1.0,
        range: validate::SPEED,
        get: |s| Some(s.speed),
        set: |s, v| s.speed = v,
    },
    Row {
        id: "start.0",
        label: "start east",
        per_unit: 1000.0,
        range: COORD_KM,
        get: |s| Some(s.start[0]),
        set: |s, v| s.start[0] = v,
    },
    Row {
        id: "start.1",
        label: "start north",
        per_unit: 1000.0,
        range: COORD_KM,
        get: |s| Some(s.start[1]),
        set: |s, v| s.start[1] = v,
    },
    Row {
        id: "goal.0",
        label: "goal east",
        per_unit: 1000.0,
        range: COORD_KM,
        get: |s| Some(s.goal[0]),
        set: |s, v| s.goal[0] = v,
    },
    Row {
        id: "goal.1",
        label: "goal north",
        per_unit: 1000.0,
        range: COORD_KM,
        get: |s| Some(s.goal[1]),
        set: |s, v| s.goal[1] = v,
    },
];

/// The transect end (shown when there is one) and the arrival radius.
pub const TRANSECT_AND_ARRIVAL: [Row; 3] = [
    Row {
        id: "transect_end.0",
        label: "transect end east",
        per_unit: 1000.0,
        range: COORD_KM,
        get: |s| s.transect_end.map(|e| e[0]),
        set: |s, v| {
            if let Some(e) = &mut s.transect_end {
                e[0] = v;
            }
        },
    },
    Row {
        id: "transect_end.1",
        label: "transect end north",
        per_unit: 1000.0,
        range: COORD_KM,
        get: |s| s.transect_end.map(|e| e[1]),
        set: |s, v| {
            if let Some(e) = &mut s.transect_end {
                e[1] = v;
            }
        },
    },
    Row {
        id: "arrival",
        label: "arrival radius",
        per_unit: 1.0,
        range: validate::ARRIVAL_RADIUS,
        get: |s| Some(s.arrival_radius_m),
        set: |s, v| s.arrival_radius_m = v,
    },
];

/// The model flow's constant velocity or tidal mean.
pub const FLOW: [Row; 2] = [
    Row {
        id: "flow.0",
        label: "F_M east",
        per_unit: 1.0,
        range: FLOW_COMPONENT,
        get: |s| flow_vector(s).map(|v| v[0]),
        set: |s, x| set_component(s, flow_vector, set_flow_vector, 0, x),
    },
    Row {
        id: "flow.1",
        label: "F_M north",
        per_unit: 1.0,
        range: FLOW_COMPONENT,
        get: |s| flow_vector(s).map(|v| v[1]),
        set: |s, x| set_component(s, flow_vector, set_flow_vector, 1, x),
    },
];

/// The bias's constant velocity or mean.
pub const BIAS: [Row; 2] = [
    Row {
        id: "bias.0",
        label: "f east",
        per_unit: 1.0,
        range: BIAS_COMPONENT,
        get: |s| bias_vector(s).map(|v| v[0]),
        set: |s, x| set_component(s, bias_vector, set_bias_vector, 0, x),
    },
    Row {
        id: "bias.1",
        label: "f north",
        per_unit: 1.0,
        range: BIAS_COMPONENT,
        get: |s| bias_vector(s).map(|v| v[1]),
        set: |s, x| set_component(s, bias_vector, set_bias_vector, 1, x),
    },
];

/// A Gauss–Markov bias's spread, correlation time and seed.
pub const GAUSS_MARKOV: [Row; 3] = [
    Row {
        id: "gm.std",
        label: "f std",
        per_unit: 1.0,
        range: validate::GAUSS_MARKOV_STD,
        get: |s| match s.bias {
            Bias::GaussMarkov { std_m_s, .. } => Some(std_m_s),
            _ => None,
        },
        set: |s, v| {
            if let Bias::GaussMarkov { std_m_s, .. } = &mut s.bias {
                *std_m_s = v;
            }
        },
    },
    Row {
        id: "gm.tau",
        label: "f correlation time",
        per_unit: 3600.0,
        range: validate::GAUSS_MARKOV_TAU.scaled(3600.0, "h"),
        get: |s| match s.bias {
            Bias::GaussMarkov { tau_s, .. } => Some(tau_s),
            _ => None,
        },
        set: |s, v| {
            if let Bias::GaussMarkov { tau_s, .. } = &mut s.bias {
                *tau_s = v;
            }
        },
    },
    Row {
        id: "gm.seed",
        label: "f seed",
        per_unit: 1.0,
        range: SEED,
        get: |s| match s.bias {
            Bias::GaussMarkov { seed, .. } => Some(seed as f64),
            _ => None,
        },
        set: |s, v| {
            if let Bias::GaussMarkov { seed, .. } = &mut s.bias {
                *seed = v as u64;
            }
        },
    },
];

/// The run's length and step.
pub const TIME: [Row; 2] = [
    Row {
        id: "duration",
        label: "duration",
        per_unit: 3600.0,
        range: validate::DURATION.scaled(3600.0, "h"),
        get: |s| Some(s.duration_s),
        set: |s, v| s.duration_s = v,
    },
    Row {
        id: "dt",
        label: "step dt",
        per_unit: 1.0,
        range: validate::DT,
        get: |s| Some(s.dt_s),
        set: |s, v| s.dt_s = v,
    },
];

/// Sampled control: the surfacing period and the GPS noise (shown when sampled).
pub const SAMPLING: [Row; 2] = [
    Row {
        id: "surfacing",
        label: "surfacing period",
        per_unit: 3600.0,
        range: validate::SURFACING_PERIOD.scaled(3600.0, "h"),
        get: |s| s.surfacing_period_s,
        set: |s, v| s.surfacing_period_s = Some(v),
    },
    Row {
        id: "gps",
        label: "GPS noise (std)",
        per_unit: 1.0,
        range: validate::GPS_NOISE,
        get: |s| s.surfacing_period_s.map(|_| s.gps_noise_m),
        set: |s, v| s.gps_noise_m = v,
    },
];

/// Draws `rows` that the scenario has, pushing an edited scenario or a refusal.
pub fn rows_ui(ui: &mut egui::Ui, rows: &[Row], s: &Scenario, buffers: &mut FieldBuffers, actions: &mut Actions) {
    for row in rows {
        let Some(value) = (row.get)(s) else { continue };
        let out = buffers.number_ui(ui, row.id, row.label, value / row.per_unit, &row.range);
        commit(out, s, actions, |s, v| (row.set)(s, v * row.per_unit));
    }
}

/// Turns a field's outcome into an action: an edited copy of `s`, or the refusal.
pub fn commit(out: FieldOutcome, s: &Scenario, actions: &mut Actions, apply: impl FnOnce(&mut Scenario, f64)) {
    match out {
        FieldOutcome::Idle => {}
        FieldOutcome::Refused(msg) => actions.push(Action::Refuse(msg)),
        FieldOutcome::Value(v) => {
            let mut edited = s.clone();
            apply(&mut edited, v);
            actions.push(Action::SetScenario(Box::new(edited)));
        }
    }
}

fn set_component(
    s: &mut Scenario,
    get: fn(&Scenario) -> Option<[f64; 2]>,
    set: fn(&mut Scenario, [f64; 2]),
    axis: usize,
    x: f64,
) {
    if let Some(mut v) = get(s) {
        v[axis] = x;
        set(s, v);
    }
}

/// The model flow's constant velocity or tidal mean, m/s (none for a grid).
pub fn flow_vector(s: &Scenario) -> Option<[f64; 2]> {
    match &s.model_flow {
        ModelFlow::Constant { velocity } => Some(*velocity),
        ModelFlow::Tidal { mean, .. } => Some(*mean),
        ModelFlow::Gridded(_) | ModelFlow::Netcdf(_) => None,
    }
}

/// Writes the model flow's constant velocity or tidal mean, m/s.
pub fn set_flow_vector(s: &mut Scenario, v: [f64; 2]) {
    match &mut s.model_flow {
        ModelFlow::Constant { velocity } => *velocity = v,
        ModelFlow::Tidal { mean, .. } => *mean = v,
        ModelFlow::Gridded(_) | ModelFlow::Netcdf(_) => {}
    }
}

/// The bias's constant velocity or mean, m/s (none for a series).
pub fn bias_vector(s: &Scenario) -> Option<[f64; 2]> {
    match &s.bias {
        Bias::Constant { velocity } => Some(*velocity),
        Bias::Harmonic { mean, .. } | Bias::GaussMarkov { mean, .. } => Some(*mean),
        Bias::Series { .. } | Bias::Netcdf(_) => None,
    }
}

/// Writes the bias's constant velocity or mean, m/s.
pub fn set_bias_vector(s: &mut Scenario, v: [f64; 2]) {
    match &mut s.bias {
        Bias::Constant { velocity } => *velocity = v,
        Bias::Harmonic { mean, .. } | Bias::GaussMarkov { mean, .. } => *mean = v,
        Bias::Series { .. } | Bias::Netcdf(_) => {}
    }
}

/// Which list of tidal constituents a field edits.
#[derive(Clone, Copy)]
pub enum Tides {
    /// The tidal model flow's.
    Flow,
    /// The harmonic bias's.
    Bias,
}

impl Tides {
    /// The constituents of the tidal flow or the harmonic bias, if it has them.
    pub fn of(self, s: &Scenario) -> Option<&Vec<Constituent>> {
        match (self, &s.model_flow, &s.bias) {
            (Self::Flow, ModelFlow::Tidal { constituents, .. }, _) => Some(constituents),
            (Self::Bias, _, Bias::Harmonic { constituents, .. }) => Some(constituents),
            _ => None,
        }
    }

    fn of_mut(self, s: &mut Scenario) -> Option<&mut Vec<Constituent>> {
        match (self, &mut s.model_flow, &mut s.bias) {
            (Self::Flow, ModelFlow::Tidal { constituents, .. }, _) => Some(constituents),
            (Self::Bias, _, Bias::Harmonic { constituents, .. }) => Some(constituents),
            _ => None,
        }
    }
}

/// One editable number of a constituent.
struct ConstituentRow {
    key: &'static str,
    label: &'static str,
    range: Range,
    get: fn(&Constituent) -> f64,
    set: fn(&mut Constituent, f64),
}

/// Angles typed in the app, degrees (the engine takes any finite angle).
const ANGLE: Range = Range::closed(-360.0, 360.0, "deg");

const CONSTITUENT_ROWS: [ConstituentRow; 4] = [
    ConstituentRow {
        key: "major",
        label: "semi-major",
        range: validate::CONSTITUENT_MAJOR,
        get: |c| c.major,
        set: |c, v| c.major = v,
    },
    ConstituentRow {
        key: "minor",
        label: "semi-minor (+ ccw)",
        range: Range::closed(-validate::CONSTITUENT_MAJOR.max, validate::CONSTITUENT_MAJOR.max, "m/s"),
        get: |c| c.minor,
        set: |c, v| c.minor = v,
    },
    ConstituentRow {
        key: "inclination",
        label: "inclination",
        range: ANGLE,
        get: |c| c.inclination_deg,
        set: |c, v| c.inclination_deg = v,
    },
    ConstituentRow {
        key: "phase",
        label: "phase",
        range: ANGLE,
        get: |c| c.phase_deg,
        set: |c, v| c.phase_deg = v,
    },
];

/// The relative amplitude gradient of a tidal flow, shown per km.
const GRADIENT_PER_KM: Range = Range::closed(
    -validate::MAX_AMPLITUDE_GRADIENT_PER_M * 1000.0,
    validate::MAX_AMPLITUDE_GRADIENT_PER_M * 1000.0,
    "1/km",
);

/// The constituents of the tidal flow or the harmonic bias, each number editable.
pub fn constituents_ui(
    ui: &mut egui::Ui,
    s: &Scenario,
    which: Tides,
    prefix: &str,
    buffers: &mut FieldBuffers,
    actions: &mut Actions,
) {
    let Some(list) = which.of(s) else { return };
    egui::CollapsingHeader::new(format!("{prefix} tidal constituents ({})", list.len()))
        .id_salt(("constituents", prefix))
        .show(ui, |ui| {
            ui.label(
                egui::RichText::new(
                    "Ellipses of velocity: semi-axes in m/s (minor > 0 turns counter-clockwise), \
                     inclination from east and phase in degrees. Phases are referred to t = 0 of the run, \
                     with no astronomical arguments or nodal factors: they are not Greenwich phases.",
                )
                .small(),
            );
            for (i, c) in list.iter().enumerate() {
                for row in &CONSTITUENT_ROWS {
                    let out = buffers.number_ui(
                        ui,
                        &format!("{prefix}.{i}.{}", row.key),
                        &format!("{prefix} {} {}", c.name, row.label),
                        (row.get)(c),
                        &row.range,
                    );
                    commit(out, s, actions, |s, v| {
                        if let Some(c) = which.of_mut(s).and_then(|cs| cs.get_mut(i)) {
                            (row.set)(c, v);
                        }
                    });
                }
            }
            if let (
                Tides::Flow,
                ModelFlow::Tidal {
                    amplitude_gradient_per_m: g,
                    ..
                },
            ) = (which, &s.model_flow)
            {
                for (c, axis) in ["east", "north"].into_iter().enumerate() {
                    let out = buffers.number_ui(
                        ui,
                        &format!("{prefix}.gradient.{c}"),
                        &format!("amplitude gradient {axis}"),
                        g[c] * 1000.0,
                        &GRADIENT_PER_KM,
                    );
                    commit(out, s, actions, |s, v| {
                        if let ModelFlow::Tidal {
                            amplitude_gradient_per_m,
                            ..
                        } = &mut s.model_flow
                        {
                            amplitude_gradient_per_m[c] = v / 1000.0;
                        }
                    });
                }
            }
        });
}
