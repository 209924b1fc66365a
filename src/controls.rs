//! The left panel: preset picker, the scenario's numbers (each with units and
//! an allowed range), and a summary of what the engine computed.

use crate::app::ClptApp;
use crate::fields::{FieldOutcome, fmt_value};
use clpt_engine::presets::{PRESET_NAMES, preset};
use clpt_engine::tide::Constituent;
use clpt_engine::{Bias, ModelFlow, Scenario};

/// Which vector of the scenario a field edits.
#[derive(Clone, Copy)]
pub(crate) enum Vector {
    Start,
    Goal,
    TransectEnd,
    Flow,
    Bias,
}

pub(crate) fn vector_of(s: &Scenario, which: Vector) -> Option<[f64; 2]> {
    match which {
        Vector::Start => Some(s.start),
        Vector::Goal => Some(s.goal),
        Vector::TransectEnd => s.transect_end,
        Vector::Flow => match &s.model_flow {
            ModelFlow::Constant { velocity } => Some(*velocity),
            ModelFlow::Tidal { mean, .. } => Some(*mean),
            ModelFlow::Gridded(_) => None,
        },
        Vector::Bias => match &s.bias {
            Bias::Constant { velocity } => Some(*velocity),
            Bias::Harmonic { mean, .. } | Bias::GaussMarkov { mean, .. } => Some(*mean),
            Bias::Series { .. } => None,
        },
    }
}

pub(crate) fn set_vector(s: &mut Scenario, which: Vector, v: [f64; 2]) {
    match which {
        Vector::Start => s.start = v,
        Vector::Goal => s.goal = v,
        Vector::TransectEnd => s.transect_end = Some(v),
        Vector::Flow => match &mut s.model_flow {
            ModelFlow::Constant { velocity } => *velocity = v,
            ModelFlow::Tidal { mean, .. } => *mean = v,
            ModelFlow::Gridded(_) => {}
        },
        Vector::Bias => match &mut s.bias {
            Bias::Constant { velocity } => *velocity = v,
            Bias::Harmonic { mean, .. } | Bias::GaussMarkov { mean, .. } => *mean = v,
            Bias::Series { .. } => {}
        },
    }
}

/// Which list of tidal constituents a field edits.
#[derive(Clone, Copy)]
enum Tides {
    /// The tidal model flow's.
    Flow,
    /// The harmonic bias's.
    Bias,
}

fn constituents_of(s: &Scenario, which: Tides) -> Option<&Vec<Constituent>> {
    match (which, &s.model_flow, &s.bias) {
        (Tides::Flow, ModelFlow::Tidal { constituents, .. }, _) => Some(constituents),
        (Tides::Bias, _, Bias::Harmonic { constituents, .. }) => Some(constituents),
        _ => None,
    }
}

fn constituents_mut(s: &mut Scenario, which: Tides) -> Option<&mut Vec<Constituent>> {
    match (which, &mut s.model_flow, &mut s.bias) {
        (Tides::Flow, ModelFlow::Tidal { constituents, .. }, _) => Some(constituents),
        (Tides::Bias, _, Bias::Harmonic { constituents, .. }) => Some(constituents),
        _ => None,
    }
}

/// The editable numbers of a constituent: key, label, unit, range.
const CONSTITUENT_FIELDS: [(&str, &str, &str, f64, f64); 4] = [
    ("major", "semi-major", "m/s", 0.0, 10.0),
    ("minor", "semi-minor (+ ccw)", "m/s", -10.0, 10.0),
    ("inclination", "inclination", "deg", -360.0, 360.0),
    ("phase", "phase", "deg", -360.0, 360.0),
];

fn constituent_value(c: &Constituent, key: &str) -> f64 {
    match key {
        "major" => c.major,
        "minor" => c.minor,
        "inclination" => c.inclination_deg,
        _ => c.phase_deg,
    }
}

fn set_constituent_value(c: &mut Constituent, key: &str, v: f64) {
    match key {
        "major" => c.major = v,
        "minor" => c.minor = v,
        "inclination" => c.inclination_deg = v,
        _ => c.phase_deg = v,
    }
}

impl ClptApp {
    /// The constituents of the tidal flow or the harmonic bias, each number editable.
    fn constituents_ui(&mut self, ui: &mut egui::Ui, which: Tides, prefix: &str) {
        let Some(list) = constituents_of(&self.scenario, which).cloned() else {
            return;
        };
        egui::CollapsingHeader::new(format!("{prefix} tidal constituents ({})", list.len()))
            .id_salt(("constituents", prefix))
            .show(ui, |ui| {
                ui.label(
                    egui::RichText::new(
                        "Ellipses of velocity: semi-axes in m/s (minor > 0 turns counter-clockwise), \
                         inclination from east and Greenwich phase in degrees.",
                    )
                    .small(),
                );
                for (i, c) in list.iter().enumerate() {
                    for (key, label, unit, min, max) in CONSTITUENT_FIELDS {
                        let out = self.fields.number_ui(
                            ui,
                            &format!("{prefix}.{i}.{key}"),
                            &format!("{prefix} {} {label}", c.name),
                            unit,
                            constituent_value(c, key),
                            min,
                            max,
                        );
                        self.commit(out, |s, v| {
                            if let Some(c) = constituents_mut(s, which).and_then(|cs| cs.get_mut(i)) {
                                set_constituent_value(c, key, v);
                            }
                        });
                    }
                }
                if let (
                    Tides::Flow,
                    ModelFlow::Tidal {
                        amplitude_gradient_per_m,
                        ..
                    },
                ) = (which, &self.scenario.model_flow)
                {
                    let g = *amplitude_gradient_per_m;
                    for (c, axis) in ["east", "north"].into_iter().enumerate() {
                        let out = self.fields.number_ui(
                            ui,
                            &format!("{prefix}.gradient.{c}"),
                            &format!("amplitude gradient {axis}"),
                            "1/km",
                            g[c] * 1000.0,
                            -1.0,
                            1.0,
                        );
                        self.commit(out, |s, v| {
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

    fn commit(&mut self, outcome: FieldOutcome, apply: impl FnOnce(&mut Scenario, f64)) {
        match outcome {
            FieldOutcome::Idle => {}
            FieldOutcome::Refused(msg) => self.last_error = Some(msg),
            FieldOutcome::Value(v) => {
                let mut s = self.scenario.clone();
                apply(&mut s, v);
                self.try_set_scenario(s);
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn vector_ui(
        &mut self,
        ui: &mut egui::Ui,
        which: Vector,
        id: &str,
        label: &str,
        unit: &str,
        scale: f64,
        limit: f64,
    ) {
        let Some(v) = vector_of(&self.scenario, which) else {
            return;
        };
        for (c, axis) in ["east", "north"].into_iter().enumerate() {
            let field = format!("{label} {axis}");
            let out = self
                .fields
                .number_ui(ui, &format!("{id}.{c}"), &field, unit, v[c] / scale, -limit, limit);
            self.commit(out, |s, x| {
                if let Some(mut w) = vector_of(s, which) {
                    w[c] = x * scale;
                    set_vector(s, which, w);
                }
            });
        }
    }
}

/// Draws the control panel.
pub fn controls_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    ui.heading("Scenario");
    ui.horizontal(|ui| {
        let current = app.preset.clone();
        let shown = preset(&current).and_then(|s| s.name).unwrap_or(current.clone());
        egui::ComboBox::from_label("preset")
            .selected_text(shown)
            .show_ui(ui, |ui| {
                for name in PRESET_NAMES {
                    let label = preset(name).and_then(|s| s.name).unwrap_or(name.to_string());
                    if ui.selectable_label(current == name, label).clicked() {
                        app.load_preset(name);
                    }
                }
            });
        if ui.button("Reset").on_hover_text("Reload the chosen preset").clicked() {
            let name = app.preset.clone();
            app.load_preset(&name);
        }
    });
    if let Some(d) = &app.scenario.description {
        ui.label(egui::RichText::new(d).small());
    }
    if let Some(n) = &app.notice {
        ui.label(egui::RichText::new(n).small());
    }
    if let Some(err) = &app.last_error {
        ui.colored_label(
            ui.visuals().error_fg_color,
            format!("Refused: {err}. The last good scenario is kept."),
        );
    }
    ui.separator();

    ui.strong("Vehicle");
    let out = app
        .fields
        .number_ui(ui, "speed", "speed", "m/s", app.scenario.speed, 0.01, 10.0);
    app.commit(out, |s, v| s.speed = v);
    app.vector_ui(ui, Vector::Start, "start", "start", "km", 1000.0, 10_000.0);
    app.vector_ui(ui, Vector::Goal, "goal", "goal", "km", 1000.0, 10_000.0);
    let mut transect = app.scenario.transect_end.is_some();
    if ui
        .checkbox(&mut transect, "transect: shuttle between the goal and an end")
        .on_hover_text("On arrival a vehicle switches its goal to the other end instead of holding station")
        .changed()
    {
        let mut s = app.scenario.clone();
        // The start, or farther out along the goal-to-start line if the start is too close.
        s.transect_end = transect.then(|| {
            let (g, st) = (s.goal, s.start);
            let d = ((st[0] - g[0]).powi(2) + (st[1] - g[1]).powi(2)).sqrt();
            let k = (3.0 * s.arrival_radius_m / d.max(f64::MIN_POSITIVE)).max(1.0);
            [g[0] + k * (st[0] - g[0]), g[1] + k * (st[1] - g[1])]
        });
        app.try_set_scenario(s);
    }
    app.vector_ui(
        ui,
        Vector::TransectEnd,
        "transect_end",
        "transect end",
        "km",
        1000.0,
        10_000.0,
    );
    let out = app.fields.number_ui(
        ui,
        "arrival",
        "arrival radius",
        "m",
        app.scenario.arrival_radius_m,
        1.0,
        100_000.0,
    );
    app.commit(out, |s, v| s.arrival_radius_m = v);

    ui.separator();
    let flow_kind = match &app.scenario.model_flow {
        ModelFlow::Constant { .. } => "constant",
        ModelFlow::Tidal { .. } => "tidal (mean shown)",
        ModelFlow::Gridded(_) => "gridded",
    };
    ui.horizontal(|ui| {
        ui.strong(format!("Model flow F_M: {flow_kind}"));
        flow_kind_ui(app, ui);
    });
    app.vector_ui(ui, Vector::Flow, "flow", "F_M", "m/s", 1.0, 10.0);
    app.constituents_ui(ui, Tides::Flow, "F_M");
    let bias_kind = match &app.scenario.bias {
        Bias::Constant { .. } => "constant",
        Bias::Harmonic { .. } => "harmonic (mean shown)",
        Bias::GaussMarkov { .. } => "Gauss–Markov (mean shown)",
        Bias::Series { .. } => "a series (field record)",
    };
    ui.horizontal(|ui| {
        ui.strong(format!("Bias f: {bias_kind}"));
        bias_kind_ui(app, ui);
    });
    app.vector_ui(ui, Vector::Bias, "bias", "f", "m/s", 1.0, 5.0);
    app.constituents_ui(ui, Tides::Bias, "f");
    if let Bias::GaussMarkov {
        std_m_s, tau_s, seed, ..
    } = app.scenario.bias.clone()
    {
        let out = app.fields.number_ui(ui, "gm.std", "f std", "m/s", std_m_s, 0.0, 5.0);
        app.commit(out, |s, v| {
            if let Bias::GaussMarkov { std_m_s, .. } = &mut s.bias {
                *std_m_s = v;
            }
        });
        let out = app
            .fields
            .number_ui(ui, "gm.tau", "f correlation time", "h", tau_s / 3600.0, 0.01, 10_000.0);
        app.commit(out, |s, v| {
            if let Bias::GaussMarkov { tau_s, .. } = &mut s.bias {
                *tau_s = v * 3600.0;
            }
        });
        let out = app.fields.number_ui(ui, "gm.seed", "f seed", "", seed as f64, 0.0, 1e9);
        app.commit(out, |s, v| {
            if let Bias::GaussMarkov { seed, .. } = &mut s.bias {
                *seed = v as u64;
            }
        });
    }
    ui.label(egui::RichText::new("Drag the arrow tips: F_M blue, f orange").small());
    crate::compass::compass_ui(app, ui);

    ui.separator();
    ui.strong("Time");
    let out = app.fields.number_ui(
        ui,
        "duration",
        "duration",
        "h",
        app.scenario.duration_s / 3600.0,
        0.1,
        1440.0,
    );
    app.commit(out, |s, v| s.duration_s = v * 3600.0);
    let out = app
        .fields
        .number_ui(ui, "dt", "step dt", "s", app.scenario.dt_s, 0.1, 3600.0);
    app.commit(out, |s, v| s.dt_s = v);

    ui.separator();
    sampling_ui(app, ui);
    ui.separator();
    uncertainty_ui(app, ui);

    ui.separator();
    crate::files::files_ui(app, ui);
    ui.separator();
    summary_ui(app, ui);
    ui.separator();
    crate::teach::teach_ui(app, ui);
}

fn flow_kind_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    let mean = vector_of(&app.scenario, Vector::Flow).unwrap_or([0.15, 0.03]);
    let constant = matches!(app.scenario.model_flow, ModelFlow::Constant { .. });
    if constant
        && ui
            .small_button("make tidal")
            .on_hover_text("Add M2 and K1 tidal ellipses around this mean")
            .clicked()
    {
        let mut s = app.scenario.clone();
        if let Some(ModelFlow::Tidal {
            amplitude_gradient_per_m,
            constituents,
            ..
        }) = preset("simulation-2").map(|p| p.model_flow)
        {
            s.model_flow = ModelFlow::Tidal {
                mean,
                amplitude_gradient_per_m,
                constituents,
            };
            app.try_set_scenario(s);
        }
    } else if !constant
        && ui
            .small_button("make constant")
            .on_hover_text("Keep only the mean flow")
            .clicked()
    {
        let mut s = app.scenario.clone();
        s.model_flow = ModelFlow::Constant { velocity: mean };
        app.try_set_scenario(s);
    }
}

fn bias_kind_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    let mean = vector_of(&app.scenario, Vector::Bias).unwrap_or(clpt_engine::presets::PAPER_BIAS_M_S);
    let current = match app.scenario.bias {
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
        let mut s = app.scenario.clone();
        s.bias = match chosen {
            0 => Bias::Constant { velocity: mean },
            _ => Bias::GaussMarkov {
                mean,
                std_m_s: 0.02,
                tau_s: 6.0 * 3600.0,
                seed: 1,
            },
        };
        app.fields.clear();
        app.try_set_scenario(s);
    }
}

fn sampling_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    ui.strong("Sampled control (GPS fixes)");
    let mut sampled = app.scenario.surfacing_period_s.is_some();
    if ui
        .checkbox(&mut sampled, "surface every")
        .on_hover_text("Fix, new heading, hold it underwater")
        .changed()
    {
        let mut s = app.scenario.clone();
        let period = (3.0 * 3600.0 / s.dt_s).round().max(1.0) * s.dt_s;
        s.surfacing_period_s = sampled.then_some(period.min(s.duration_s));
        app.try_set_scenario(s);
    }
    if let Some(period) = app.scenario.surfacing_period_s {
        let out = app
            .fields
            .number_ui(ui, "surfacing", "surfacing period", "h", period / 3600.0, 0.01, 240.0);
        app.commit(out, |s, v| s.surfacing_period_s = Some(v * 3600.0));
        let out = app.fields.number_ui(
            ui,
            "gps",
            "GPS noise (std)",
            "m",
            app.scenario.gps_noise_m,
            0.0,
            10_000.0,
        );
        app.commit(out, |s, v| s.gps_noise_m = v);
        if let Some(est) = app.bias_estimate {
            let sd = |i: usize| est.covariance[(i, i)].max(0.0).sqrt();
            ui.label(format!(
                "bias from the fixes: ({:.4} ± {:.4}, {:.4} ± {:.4}) m/s",
                est.bias_m_s.x,
                sd(0),
                est.bias_m_s.y,
                sd(1)
            ));
        }
    }
}

fn uncertainty_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    ui.strong("Uncertainty of the bias");
    let out = app
        .fields
        .number_ui(ui, "bias_std", "f std (each axis)", "m/s", app.bias_std_m_s, 0.0, 1.0);
    if let crate::fields::FieldOutcome::Value(v) = out {
        app.bias_std_m_s = v;
        app.restart_ensemble();
    } else if let crate::fields::FieldOutcome::Refused(msg) = out {
        app.last_error = Some(msg);
    }
    ui.checkbox(&mut app.show_ellipse, "2σ error ellipse (linear: M Σ_f M^T)");
    let out = app.fields.number_ui(
        ui,
        "members",
        "ensemble members",
        "",
        app.ensemble_members as f64,
        0.0,
        100_000.0,
    );
    if let crate::fields::FieldOutcome::Value(v) = out {
        app.ensemble_members = v as usize;
        app.restart_ensemble();
    } else if let crate::fields::FieldOutcome::Refused(msg) = out {
        app.last_error = Some(msg);
    }
    if let Some(job) = &app.ensemble {
        if let Some(err) = &job.error {
            ui.colored_label(ui.visuals().warn_fg_color, format!("ensemble: {err}"));
        } else {
            let frac = job.done as f32 / job.total.max(1) as f32;
            ui.add(egui::ProgressBar::new(frac).text(format!("Monte Carlo {} / {} members", job.done, job.total)));
        }
    }
}

fn summary_ui(app: &ClptApp, ui: &mut egui::Ui) {
    let Some(run) = &app.run else { return };
    ui.strong("What the engine computed");
    let hours = |s: Option<f64>| s.map_or("not within the run".to_string(), |s| format!("{:.2} h", s / 3600.0));
    if app.scenario.transect_end.is_some() {
        let list = |v: &[f64]| {
            if v.is_empty() {
                "none within the run".to_string()
            } else {
                v.iter()
                    .map(|t| format!("{:.2}", t / 3600.0))
                    .collect::<Vec<_>>()
                    .join(", ")
                    + " h"
            }
        };
        ui.label(format!("virtual goal switches: {}", list(&run.switches_virtual_s)));
        ui.label(format!("real goal switches: {}", list(&run.switches_real_s)));
    } else {
        ui.label(format!("virtual arrival: {}", hours(run.arrival_virtual_s)));
        ui.label(format!("real arrival: {}", hours(run.arrival_real_s)));
    }
    let last = run.len() - 1;
    ui.label(format!("final |x − z|: {:.0} m", run.err_obs(last).norm()));
    let infeasible = run.infeasible_virtual.iter().filter(|&&b| b).count();
    if infeasible > 0 {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "cross flow exceeds the speed for {:.1} h (controller at full speed against it)",
                infeasible as f64 * app.scenario.dt_s / 3600.0
            ),
        );
    }
    match run.closed_form {
        Some(cf) => {
            ui.label(format!("α = {}", fmt_value(cf.alpha)));
            ui.label(format!("β = {} m/s", fmt_value(cf.beta_m_s)));
            ui.label(format!("r₀ = {:.2} km", cf.r0_m / 1000.0));
            ui.label(format!("horizon r₀/β = {}", hours(cf.horizon_s())));
        }
        None => {
            ui.label("closed form: not applicable (needs constant F_M and f, and |F_M·N| < s)");
        }
    }
}
