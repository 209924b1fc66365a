//! The left panel: the preset picker and the messages, the scenario's
//! numbers (the table of `form`), the compass, sampled control, the
//! uncertainty of the bias, files, what the engine computed, and the
//! teaching text. It reads the model and pushes actions.

use super::compass::{CompassArrow, compass_ui};
use super::fields::{FieldBuffers, FieldOutcome};
use super::form::{self, Tides, bias_vector, flow_vector, rows_ui};
use crate::model::action::{Action, Actions};
use crate::model::{BIAS_STD_RANGE, MAX_ENSEMBLE_MEMBERS, Model};
use clpt_engine::base::validate::Range;
use clpt_engine::presets::{PAPER_BIAS_M_S, PresetId};
use clpt_engine::scenario::RealSteering;
use clpt_engine::{Bias, ModelFlow};

/// What only the controls need to remember between frames.
#[derive(Default)]
pub struct ControlsView {
    /// Text buffers of the numeric fields.
    pub fields: FieldBuffers,
    /// The compass arrow being dragged.
    pub compass_drag: Option<CompassArrow>,
    /// The desktop's "open a file" path field.
    pub open_path: String,
    /// The data section's choices.
    pub data: super::datafiles::DataView,
    /// The predictability map's choices.
    pub predict: super::predict::PredictView,
    /// The map's view last frame (km: x0, x1, y0, y1), the extent a map request covers.
    pub map_extent_km: Option<[f64; 4]>,
    /// The lessons section's choices.
    pub lessons: super::lessons::LessonsView,
    /// The marker the arrow keys move, and by how much.
    pub keys: KeyMoves,
}

/// Moving the goal, the start or the transect end with the keyboard: `G`,
/// `S`, `E` pick it, the arrow keys move it east/west/north/south by the step
/// (Shift: ten steps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyMoves {
    /// The marker the arrows move.
    pub marker: crate::model::Marker,
    /// The step, m.
    pub step_m: f64,
}

impl Default for KeyMoves {
    fn default() -> Self {
        Self {
            marker: crate::model::Marker::Goal,
            step_m: KEY_STEP_DEFAULT_M,
        }
    }
}

/// The keyboard's default step, m.
pub const KEY_STEP_DEFAULT_M: f64 = 500.0;
/// The steps the field allows, m.
pub const KEY_STEP_RANGE_M: std::ops::RangeInclusive<f64> = 1.0..=50_000.0;

impl KeyMoves {
    /// The marker moved by this frame's keys (none when no key of it was pressed).
    pub fn apply(&mut self, input: &egui::InputState, s: &clpt_engine::Scenario) -> Option<Action> {
        use crate::model::Marker;
        for (key, m) in [
            (egui::Key::G, Marker::Goal),
            (egui::Key::S, Marker::Start),
            (egui::Key::E, Marker::TransectEnd),
        ] {
            if input.key_pressed(key) && (m != Marker::TransectEnd || s.transect_end.is_some()) {
                self.marker = m;
            }
        }
        if self.marker == Marker::TransectEnd && s.transect_end.is_none() {
            self.marker = Marker::Goal;
        }
        let step = self.step_m * if input.modifiers.shift { 10.0 } else { 1.0 };
        let (mut dx, mut dy) = (0.0, 0.0);
        for (key, (x, y)) in [
            (egui::Key::ArrowRight, (1.0, 0.0)),
            (egui::Key::ArrowLeft, (-1.0, 0.0)),
            (egui::Key::ArrowUp, (0.0, 1.0)),
            (egui::Key::ArrowDown, (0.0, -1.0)),
        ] {
            let n = input.num_presses(key) as f64;
            dx += n * x * step;
            dy += n * y * step;
        }
        if dx == 0.0 && dy == 0.0 {
            return None;
        }
        let at = match self.marker {
            Marker::Goal => s.goal,
            Marker::Start => s.start,
            Marker::TransectEnd => s.transect_end?,
        };
        Some(Action::MoveMarker(self.marker, [at[0] + dx, at[1] + dy]))
    }
}

/// The keyboard's marker and step.
fn keys_ui(ui: &mut egui::Ui, keys: &mut KeyMoves, transect: bool) {
    use crate::model::Marker;
    ui.horizontal_wrapped(|ui| {
        let label = ui.label("keys: arrows move the");
        egui::ComboBox::from_id_salt("key_marker")
            .selected_text(match keys.marker {
                Marker::Goal => "goal (G)",
                Marker::Start => "start (S)",
                Marker::TransectEnd => "transect end (E)",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut keys.marker, Marker::Goal, "goal (G)");
                ui.selectable_value(&mut keys.marker, Marker::Start, "start (S)");
                if transect {
                    ui.selectable_value(&mut keys.marker, Marker::TransectEnd, "transect end (E)");
                }
            })
            .response
            .labelled_by(label.id);
        let by = ui.label("by");
        ui.add(
            egui::DragValue::new(&mut keys.step_m)
                .range(KEY_STEP_RANGE_M)
                .speed(10.0)
                .suffix(" m"),
        )
        .labelled_by(by.id)
        .on_hover_text("The step of an arrow key, m (Shift: ten steps)");
    });
}

/// Draws the control panel.
pub fn controls_ui(
    ui: &mut egui::Ui,
    model: &Model,
    view: &mut ControlsView,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    let s = model.scenario();
    ui.heading("Scenario");
    ui.horizontal(|ui| {
        let current = match model.source() {
            crate::model::Source::Preset(id) => Some(*id),
            _ => None,
        };
        egui::ComboBox::from_label("preset")
            .selected_text(model.source().label())
            .show_ui(ui, |ui| {
                for id in PresetId::ALL {
                    if ui.selectable_label(current == Some(id), id.title()).clicked() {
                        actions.push(Action::LoadPreset(id));
                    }
                }
            });
        if ui
            .button("Reset")
            .on_hover_text("Go back to the scenario as it was loaded (the preset, link or file)")
            .clicked()
        {
            actions.push(Action::Reset);
        }
    });
    if let Some(d) = &s.description {
        ui.label(egui::RichText::new(d).small());
    }
    let messages = model.messages();
    if let Some(n) = &messages.notice {
        ui.label(egui::RichText::new(n).small());
    }
    if let Some(err) = &messages.error {
        ui.colored_label(
            ui.visuals().error_fg_color,
            format!("Refused: {err}. The last good scenario is kept."),
        );
    }
    super::lessons::lessons_ui(ui, model, &mut view.lessons, landmarks, actions);
    ui.separator();

    ui.strong("Vehicle");
    rows_ui(ui, &form::VEHICLE, s, &mut view.fields, actions);
    let mut transect = s.transect_end.is_some();
    if ui
        .checkbox(&mut transect, "transect: shuttle between the goal and an end")
        .on_hover_text("On arrival a vehicle switches its goal to the other end instead of holding station")
        .changed()
    {
        let mut edited = s.clone();
        // The start, or farther out along the goal-to-start line if the start is too close.
        edited.transect_end = transect.then(|| {
            let (g, st) = (edited.goal, edited.start);
            let d = ((st[0] - g[0]).powi(2) + (st[1] - g[1]).powi(2)).sqrt();
            let k = (3.0 * edited.arrival_radius_m / d.max(f64::MIN_POSITIVE)).max(1.0);
            [g[0] + k * (st[0] - g[0]), g[1] + k * (st[1] - g[1])]
        });
        actions.push(Action::SetScenario(Box::new(edited)));
    }
    rows_ui(ui, &form::TRANSECT_AND_ARRIVAL, s, &mut view.fields, actions);
    keys_ui(ui, &mut view.keys, s.transect_end.is_some());

    ui.separator();
    let flow_kind = match &s.model_flow {
        ModelFlow::Constant { .. } => "constant",
        ModelFlow::Tidal { .. } => "tidal (mean shown)",
        ModelFlow::Gridded(_) => "gridded",
        ModelFlow::Netcdf(_) => "an ocean-model file",
    };
    ui.horizontal(|ui| {
        ui.strong(format!("Model flow F_M: {flow_kind}"));
        flow_kind_ui(ui, model, actions);
    });
    rows_ui(ui, &form::FLOW, s, &mut view.fields, actions);
    form::constituents_ui(ui, s, Tides::Flow, "F_M", &mut view.fields, actions);
    let bias_kind = match &s.bias {
        Bias::Constant { .. } => "constant",
        Bias::Harmonic { .. } => "harmonic (mean shown)",
        Bias::GaussMarkov { .. } => "Gauss–Markov (mean shown)",
        Bias::Series { .. } => "a series (field record)",
        Bias::Netcdf(_) => "truth − model (a second model file)",
    };
    ui.horizontal(|ui| {
        ui.strong(format!("Bias f: {bias_kind}"));
        bias_kind_ui(ui, model, actions);
    });
    rows_ui(ui, &form::BIAS, s, &mut view.fields, actions);
    form::constituents_ui(ui, s, Tides::Bias, "f", &mut view.fields, actions);
    rows_ui(ui, &form::GAUSS_MARKOV, s, &mut view.fields, actions);
    ui.label(egui::RichText::new("Drag the arrow tips: F_M blue, f orange").small());
    compass_ui(ui, model, &mut view.compass_drag, actions);

    ui.separator();
    ui.strong("Time");
    rows_ui(ui, &form::TIME, s, &mut view.fields, actions);

    ui.separator();
    sampling_ui(ui, model, &mut view.fields, actions);
    ui.separator();
    uncertainty_ui(ui, model, &mut view.fields, actions);
    ui.separator();
    super::predict::predict_ui(ui, model, &mut view.predict, view.map_extent_km, actions);

    ui.separator();
    super::files::files_ui(ui, model, &mut view.open_path, landmarks, actions);
    ui.separator();
    super::datafiles::datafiles_ui(ui, model, &mut view.data, landmarks, actions);
    ui.separator();
    super::summary::summary_ui(ui, model);
    ui.separator();
    super::teach::teach_ui(ui, model);
}

fn flow_kind_ui(ui: &mut egui::Ui, model: &Model, actions: &mut Actions) {
    let s = model.scenario();
    let mean = flow_vector(s).unwrap_or([0.15, 0.03]);
    let constant = matches!(s.model_flow, ModelFlow::Constant { .. });
    if constant
        && ui
            .small_button("make tidal")
            .on_hover_text("Add M2 and K1 tidal ellipses around this mean")
            .clicked()
    {
        if let ModelFlow::Tidal {
            amplitude_gradient_per_m,
            constituents,
            ..
        } = PresetId::Simulation2.scenario().model_flow
        {
            let mut edited = s.clone();
            edited.model_flow = ModelFlow::Tidal {
                mean,
                amplitude_gradient_per_m,
                constituents,
            };
            actions.push(Action::SetScenario(Box::new(edited)));
        }
    } else if !constant
        && ui
            .small_button("make constant")
            .on_hover_text("Keep only the mean flow")
            .clicked()
    {
        let mut edited = s.clone();
        edited.model_flow = ModelFlow::Constant { velocity: mean };
        actions.push(Action::SetScenario(Box::new(edited)));
    }
}

fn bias_kind_ui(ui: &mut egui::Ui, model: &Model, actions: &mut Actions) {
    let s = model.scenario();
    let mean = bias_vector(s).unwrap_or(PAPER_BIAS_M_S);
    let current = match s.bias {
        Bias::Constant { .. } => 0,
        Bias::GaussMarkov { .. } => 1,
        _ => 2,
    };
    let mut chosen = current;
    egui::ComboBox::from_label("bias kind")
        .selected_text(["constant", "Gauss–Markov", "other"][current])
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut chosen, 0, "constant");
            ui.selectable_value(&mut chosen, 1, "Gauss–Markov");
        });
    if chosen != current {
        let mut edited = s.clone();
        edited.bias = match chosen {
            0 => Bias::Constant { velocity: mean },
            _ => Bias::GaussMarkov {
                mean,
                std_m_s: 0.02,
                tau_s: 6.0 * 3600.0,
                seed: 1,
            },
        };
        actions.push(Action::SetScenario(Box::new(edited)));
    }
}

fn sampling_ui(ui: &mut egui::Ui, model: &Model, fields: &mut FieldBuffers, actions: &mut Actions) {
    let s = model.scenario();
    ui.strong("Sampled control (GPS fixes)");
    let given_times = s.surfacing_times_s.as_ref().map(Vec::len);
    let mut sampled = s.surfacing_period_s.is_some() || given_times.is_some();
    let label = match given_times {
        // A deployment's run (or a scenario file) surfaces at its own times, not at a period.
        Some(n) => format!("surface at the {n} given times"),
        None => "surface every".to_string(),
    };
    if ui
        .checkbox(&mut sampled, label)
        .on_hover_text("Fix, new heading, hold it underwater")
        .changed()
    {
        let mut edited = s.clone();
        let period = (3.0 * 3600.0 / edited.dt_s).round().max(1.0) * edited.dt_s;
        edited.surfacing_period_s = (sampled && given_times.is_none()).then_some(period.min(edited.duration_s));
        edited.surfacing_times_s = None;
        if !sampled {
            // A glider measures its dive's current only between surfacings.
            edited.real_steering = RealSteering::Model;
        }
        actions.push(Action::SetScenario(Box::new(edited)));
    }
    rows_ui(ui, &form::SAMPLING, s, fields, actions);
    if s.surfacing_period_s.is_some() || given_times.is_some() {
        let mut own = s.real_steering == RealSteering::PreviousDiveCurrent;
        if ui
            .checkbox(&mut own, "real glider steers with its last dive's current")
            .on_hover_text(
                "At each surfacing it cancels its own depth-averaged current of the dive that just ended \
                 (fix to fix, minus the velocity held), as gliders do, instead of F_M; F_M before its first dive. \
                 The virtual glider does the same in F_M, so with no bias the two fly the same path",
            )
            .changed()
        {
            let mut edited = s.clone();
            edited.real_steering = if own {
                RealSteering::PreviousDiveCurrent
            } else {
                RealSteering::Model
            };
            actions.push(Action::SetScenario(Box::new(edited)));
        }
        if own {
            ui.label(
                egui::RichText::new(
                    "Both gliders steer with their dive currents, the virtual one's in F_M: the linearized error, \
                     the ellipse and the constant-bias estimate come from this simulation's derivative in f, which \
                     includes the dive currents.",
                )
                .small(),
            );
        }
        estimate_ui(ui, model, fields, actions);
    }
}

/// The Gauss–Markov σ the app offers, m/s.
const GM_STD: Range = clpt_engine::estimation::shown::GAUSS_MARKOV_STD_RANGE;
/// The Gauss–Markov τ the app offers, in hours.
const GM_TAU_H: Range = clpt_engine::estimation::shown::GAUSS_MARKOV_TAU_RANGE.scaled(3600.0, "h");

/// The bias estimated from the fixes: the estimator, the estimate, and what its ± assumes.
fn estimate_ui(ui: &mut egui::Ui, model: &Model, fields: &mut FieldBuffers, actions: &mut Actions) {
    use clpt_engine::estimation::shown::{Estimator, Method};
    let s = model.scenario();
    let current = model.uncertainty().estimator;
    ui.horizontal(|ui| {
        ui.label("bias model of the estimate:");
        let mut varies = matches!(current, Estimator::GaussMarkov { .. });
        let before = varies;
        ui.radio_value(&mut varies, false, "constant (Gauss–Newton)")
            .on_hover_text("Gauss–Newton on the simulation, from the linear fit e = M f");
        ui.radio_value(&mut varies, true, "varies in time (Kalman)")
            .on_hover_text("Kalman filter of the dive-by-dive estimates, for a Gauss–Markov bias (σ, τ)");
        if varies != before {
            actions.push(Action::SetEstimator(if varies {
                Estimator::gauss_markov_default()
            } else {
                Estimator::Constant
            }));
        }
    });
    if let Estimator::GaussMarkov { std_m_s, tau_s } = current {
        match fields.number_ui(ui, "estimator_std", "Gauss–Markov σ", std_m_s, &GM_STD) {
            FieldOutcome::Value(v) => actions.push(Action::SetEstimator(Estimator::GaussMarkov { std_m_s: v, tau_s })),
            FieldOutcome::Refused(msg) => actions.push(Action::Refuse(msg)),
            FieldOutcome::Idle => {}
        }
        match fields.number_ui(ui, "estimator_tau", "Gauss–Markov τ", tau_s / 3600.0, &GM_TAU_H) {
            FieldOutcome::Value(v) => actions.push(Action::SetEstimator(Estimator::GaussMarkov {
                std_m_s,
                tau_s: v * 3600.0,
            })),
            FieldOutcome::Refused(msg) => actions.push(Action::Refuse(msg)),
            FieldOutcome::Idle => {}
        }
    }
    if let Some(err) = model.estimate_error() {
        ui.colored_label(ui.visuals().warn_fg_color, err);
    }
    if let Some(est) = model.bias_estimate() {
        let [sx, sy] = est.std_m_s();
        let at = est.at_s.map(|t| format!(" at {:.2} h", t / 3600.0)).unwrap_or_default();
        ui.label(format!(
            "bias from the fixes{at}: ({:.4} ± {sx:.4}, {:.4} ± {sy:.4}) m/s",
            est.bias_m_s.x, est.bias_m_s.y
        ));
        let mut text = est.assumption(s.gps_noise_m);
        if est.method == Method::LinearFit && model.estimate_refining() {
            text.push_str(" — Gauss–Newton follows when the change stops");
        }
        ui.label(egui::RichText::new(text).small());
    }
}

/// Ensemble member counts typed in the app.
const MEMBERS: Range = Range::closed(0.0, MAX_ENSEMBLE_MEMBERS as f64, "");

fn uncertainty_ui(ui: &mut egui::Ui, model: &Model, fields: &mut FieldBuffers, actions: &mut Actions) {
    let u = model.uncertainty();
    ui.strong("Uncertainty of the bias");
    match fields.number_ui(ui, "bias_std", "f std (each axis)", u.bias_std_m_s, &BIAS_STD_RANGE) {
        FieldOutcome::Value(v) => actions.push(Action::SetBiasStd(v)),
        FieldOutcome::Refused(msg) => actions.push(Action::Refuse(msg)),
        FieldOutcome::Idle => {}
    }
    let mut show = u.show_ellipse;
    if ui
        .checkbox(&mut show, "2σ error ellipse (linear: M Σ_f M^T)")
        .on_hover_text(
            "The ellipse of Mahalanobis radius 2 about the predicted real position: it holds 86.5 % of a 2-D \
             Gaussian (1 − e^−2), where ±2σ on one axis holds 95.4 %",
        )
        .changed()
    {
        actions.push(Action::SetShowEllipse(show));
    }
    match fields.number_ui(ui, "members", "ensemble members", u.ensemble_members as f64, &MEMBERS) {
        FieldOutcome::Value(v) => actions.push(Action::SetEnsembleMembers(v as usize)),
        FieldOutcome::Refused(msg) => actions.push(Action::Refuse(msg)),
        FieldOutcome::Idle => {}
    }
    let s = model.scenario();
    if let (Some(_), true, Some(_)) = (s.surfacing_period_s, s.gps_noise_m > 0.0, model.ensemble()) {
        ui.label(
            egui::RichText::new(format!(
                "The Monte Carlo members steer from exact fixes: it leaves out the GPS noise ({} m), so its \
                 spread is smaller than a deployment's.",
                s.gps_noise_m
            ))
            .small(),
        );
    }
    if let Some(job) = model.ensemble() {
        if let Some(err) = &job.error {
            ui.colored_label(ui.visuals().warn_fg_color, format!("ensemble: {err}"));
        } else {
            let frac = job.done as f32 / job.total.max(1) as f32;
            let place = if job.pending() && model.ensemble_in_worker() {
                " (in the background)"
            } else {
                ""
            };
            ui.add(
                egui::ProgressBar::new(frac).text(format!("Monte Carlo {} / {} members{place}", job.done, job.total)),
            );
        }
    }
}
