//! The app state and the frame: what is shown where, and when the engine is
//! called again.

use crate::fields::FieldBuffers;
use crate::hook;
use clpt_engine::presets::{self, PRESET_NAMES};
use clpt_engine::{Run, Scenario, simulate};

/// A draggable marker on the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// The station-keeping goal.
    Goal,
    /// The common start of both vehicles.
    Start,
}

/// The whole app: the last good scenario, its run, and the view state.
pub struct ClptApp {
    /// The scenario being shown (always a valid one).
    pub scenario: Scenario,
    /// Its simulation (recomputed whenever the scenario changes).
    pub run: Option<Run>,
    /// The preset the scenario came from.
    pub preset: String,
    /// The message for the last refused input (cleared by the next good one).
    pub last_error: Option<String>,
    /// The time cursor, s from the start of the run.
    pub time_s: f64,
    /// Whether the time cursor advances by itself.
    pub playing: bool,
    /// Simulated hours per second of wall time while playing.
    pub play_rate_h_per_s: f64,
    /// The marker being dragged, if any.
    pub dragging: Option<Marker>,
    /// A marker under the pointer last frame (the map must not pan then).
    pub(crate) marker_hot: bool,
    /// Screen positions (points = CSS px) of the goal and start markers, last frame.
    pub marker_px: Option<([f32; 2], [f32; 2])>,
    /// Fit the map's view to the data on the next frame.
    pub(crate) refit_map: bool,
    pub(crate) fields: FieldBuffers,
}

impl Default for ClptApp {
    fn default() -> Self {
        let preset = PRESET_NAMES[0].to_string();
        let scenario = presets::preset(&preset).unwrap_or_else(fallback_scenario);
        let mut app = Self {
            scenario,
            run: None,
            preset,
            last_error: None,
            time_s: 0.0,
            playing: false,
            play_rate_h_per_s: 2.0,
            dragging: None,
            marker_hot: false,
            marker_px: None,
            refit_map: true,
            fields: FieldBuffers::default(),
        };
        app.recompute();
        app.time_s = app.scenario.duration_s * 0.5;
        app
    }
}

fn fallback_scenario() -> Scenario {
    // Unreachable in practice (the presets are tested); keeps start-up panic-free.
    Scenario::from_json(
        r#"{"speed": 0.24, "goal": [0, 0], "start": [-20000, 8000],
            "model_flow": {"kind": "constant", "velocity": [0.15, 0.03]},
            "bias": {"kind": "constant", "velocity": [-0.0764, -0.0083]},
            "duration_s": 72000, "dt_s": 30}"#,
    )
    .unwrap_or_else(|_| unreachable!("the fallback scenario is valid"))
}

impl ClptApp {
    /// The app as eframe creates it.
    pub fn new(_cc: &eframe::CreationContext<'_>) -> Self {
        Self::default()
    }

    /// Replaces the scenario if it is valid and simulates; otherwise keeps the
    /// last good one and records why. Returns whether it was accepted.
    pub fn try_set_scenario(&mut self, candidate: Scenario) -> bool {
        match simulate(&candidate) {
            Ok(run) => {
                self.scenario = candidate;
                self.run = Some(run);
                self.last_error = None;
                self.time_s = self.time_s.clamp(0.0, self.scenario.duration_s);
                true
            }
            Err(e) => {
                self.last_error = Some(e.to_string());
                false
            }
        }
    }

    /// Loads a built-in scenario by name.
    pub fn load_preset(&mut self, name: &str) -> bool {
        match presets::preset(name) {
            Some(s) => {
                self.preset = name.to_string();
                self.fields.clear();
                self.refit_map = true;
                let ok = self.try_set_scenario(s);
                self.time_s = self.scenario.duration_s * 0.5;
                ok
            }
            None => {
                self.last_error = Some(format!("no preset {name:?}; choose one of {}", PRESET_NAMES.join(", ")));
                false
            }
        }
    }

    /// Moves a marker to `p_m` (east/north metres), if the result is valid.
    pub fn move_marker(&mut self, marker: Marker, p_m: [f64; 2]) -> bool {
        let mut s = self.scenario.clone();
        match marker {
            Marker::Goal => s.goal = p_m,
            Marker::Start => s.start = p_m,
        }
        self.try_set_scenario(s)
    }

    fn recompute(&mut self) {
        let s = self.scenario.clone();
        self.try_set_scenario(s);
    }

    fn advance_time(&mut self, ui: &egui::Ui) {
        if !self.playing {
            return;
        }
        let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
        self.time_s += dt * self.play_rate_h_per_s * 3600.0;
        if self.time_s >= self.scenario.duration_s {
            self.time_s = 0.0;
        }
        ui.ctx().request_repaint();
    }

    fn top_bar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.heading("CLPT Lab");
            ui.label("glider position error from ocean-model error");
            ui.separator();
            let dark = ui.visuals().dark_mode;
            let label = if dark { "Light theme" } else { "Dark theme" };
            if ui
                .button(label)
                .on_hover_text("Switch between light and dark colours")
                .clicked()
            {
                ui.ctx()
                    .set_theme(if dark { egui::Theme::Light } else { egui::Theme::Dark });
            }
            ui.separator();
            let play = if self.playing { "Pause" } else { "Play" };
            if ui.button(play).clicked() {
                self.playing = !self.playing;
            }
            let mut t_h = self.time_s / 3600.0;
            let max_h = self.scenario.duration_s / 3600.0;
            let slider = egui::Slider::new(&mut t_h, 0.0..=max_h)
                .text("time (h)")
                .fixed_decimals(2);
            if ui.add(slider).changed() {
                self.time_s = t_h * 3600.0;
            }
            ui.add(
                egui::Slider::new(&mut self.play_rate_h_per_s, 0.25..=12.0)
                    .logarithmic(true)
                    .text("h per s"),
            );
        });
    }

    fn publish(&self) {
        let mut p = hook::Published {
            scenario_json: serde_json::to_string(&self.scenario).unwrap_or_default(),
            last_error: self.last_error.clone(),
            ..Default::default()
        };
        if let Some((g, s)) = self.marker_px {
            p.goal_px = Some(g);
            p.start_px = Some(s);
        }
        hook::publish(p);
    }
}

impl eframe::App for ClptApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.advance_time(ui);
        egui::Panel::top("top_bar").show(ui, |ui| self.top_bar_ui(ui));
        let narrow = ui.available_width() < 760.0;
        let panel = egui::Panel::left("controls")
            .resizable(true)
            .default_size(if narrow { 220.0 } else { 300.0 });
        panel.show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| crate::controls::controls_ui(self, ui));
        });
        let plot_h = (ui.available_height() * 0.36).clamp(140.0, 320.0);
        egui::Panel::bottom("error_plot")
            .resizable(true)
            .default_size(plot_h)
            .show(ui, |ui| {
                crate::plots::error_plot_ui(self, ui);
            });
        egui::CentralPanel::default().show(ui, |ui| crate::map::map_ui(self, ui));
        self.publish();
    }
}
