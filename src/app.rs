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
    /// The other end of a transect.
    TransectEnd,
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
    /// On a narrow window: show the controls (true) or the map (false).
    pub narrow_controls: bool,
    /// A marker under the pointer last frame (the map must not pan then).
    pub(crate) marker_hot: bool,
    /// Screen positions (points = CSS px) of the goal and start markers, last frame.
    pub marker_px: Option<([f32; 2], [f32; 2])>,
    /// Screen position of the transect-end marker last frame, when there is a transect.
    pub transect_end_px: Option<[f32; 2]>,
    /// Fit the map's view to the data on the next frame.
    pub(crate) refit_map: bool,
    pub(crate) fields: FieldBuffers,
    /// The compass arrow being dragged.
    pub(crate) compass_drag: Option<crate::compass::CompassArrow>,
    /// Standard deviation of each bias component for the ellipse and the ensemble, m/s.
    pub bias_std_m_s: f64,
    /// Draw the linear 2σ error ellipse around the predicted real position.
    pub show_ellipse: bool,
    /// Members of the Monte Carlo ensemble (0: none).
    pub ensemble_members: usize,
    /// The ensemble being computed (in slices across frames) or done.
    pub ensemble: Option<EnsembleJob>,
    /// The constant bias estimated from the fixes (sampled control).
    pub bias_estimate: Option<clpt_engine::estimate::BiasEstimate>,
    /// The field case's RMS figures (constant mean bias, harmonic forecast), m.
    pub field_rms_m: Option<(f64, f64)>,
    /// A short informational message (not an error).
    pub notice: Option<String>,
    /// A glider track the user imported, compared with the run (redone when the run changes).
    pub track: Option<clpt_engine::track::TrackComparison>,
    /// The imported track's fixes.
    pub(crate) track_fixes: Vec<clpt_engine::track::TrackFix>,
    /// A harmonic fit of a flow-error series the user imported.
    pub imported_fit: Option<(String, clpt_engine::harmonics::HarmonicFit)>,
    /// The desktop's "open a file" path field.
    pub(crate) open_path: String,
    /// A screenshot delivered by the integration, waiting to be saved as PNG.
    pub(crate) screenshot: std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<egui::ColorImage>>>>,
    /// Save the state between runs (the real app; not the tests).
    persist: bool,
    /// Time of the last save, s (egui's clock), and whether something changed since.
    last_save_s: f64,
    dirty: bool,
}

/// Most steps of a transect run for which the app computes a Monte Carlo
/// ensemble (one member, ~20 ms natively and several times that in the browser).
const TRANSECT_ENSEMBLE_MAX_STEPS: usize = 100_000;

/// Below this window width (points) the controls and the map share the screen by turns.
pub const NARROW_WIDTH_PX: f32 = 760.0;

/// Vehicle-steps of Monte Carlo per frame: a few milliseconds of work at the
/// measured speed (~86 M/s native, ~10 M/s in the browser), so the UI keeps its frame rate.
#[cfg(target_arch = "wasm32")]
const ENSEMBLE_STEPS_PER_FRAME: usize = 60_000;
#[cfg(not(target_arch = "wasm32"))]
const ENSEMBLE_STEPS_PER_FRAME: usize = 400_000;

/// What opening a link did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkOutcome {
    /// The link's scenario is shown.
    Loaded,
    /// The fragment is not a scenario link (e.g. `#dev`).
    NotALink,
    /// The link was refused; `last_error` says why.
    Refused,
}

/// Schema version of the stored state.
const STATE_VERSION: u64 = 1;

/// What survives a reload: the scenario and the view.
#[derive(serde::Serialize, serde::Deserialize)]
struct StoredState {
    version: u64,
    scenario: Scenario,
    preset: String,
    time_s: f64,
    dark_mode: bool,
}

/// A Monte Carlo ensemble computed a batch per frame, so the UI never freezes.
pub struct EnsembleJob {
    /// Members asked for.
    pub total: usize,
    /// Members computed so far.
    pub done: usize,
    /// Sample indices of the snapshots.
    pub snapshots: Vec<usize>,
    /// Member positions (east, north, m) at each snapshot.
    pub positions: Vec<(Vec<f64>, Vec<f64>)>,
    /// Why the ensemble cannot run, if it cannot.
    pub error: Option<String>,
    batch: usize,
    seed: u64,
}

impl EnsembleJob {
    /// Index of the snapshot closest to `t_s` (`times_s` are the run's sample times).
    pub fn nearest_snapshot(&self, times_s: &[f64], t_s: f64) -> Option<usize> {
        (0..self.snapshots.len()).min_by(|&a, &b| {
            let da = (times_s[self.snapshots[a]] - t_s).abs();
            let db = (times_s[self.snapshots[b]] - t_s).abs();
            da.total_cmp(&db)
        })
    }
}

/// The mean of the scenario's bias, m/s (the series' average for a series).
pub(crate) fn bias_mean(s: &Scenario) -> clpt_engine::Vec2 {
    use clpt_engine::Bias;
    match &s.bias {
        Bias::Constant { velocity } => clpt_engine::geom::vec2(*velocity),
        Bias::Harmonic { mean, .. } | Bias::GaussMarkov { mean, .. } => clpt_engine::geom::vec2(*mean),
        Bias::Series { u, v, .. } => {
            let n = u.len().max(1) as f64;
            clpt_engine::Vec2::new(u.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n)
        }
    }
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
            transect_end_px: None,
            narrow_controls: false,
            refit_map: true,
            fields: FieldBuffers::default(),
            compass_drag: None,
            bias_std_m_s: 0.02,
            show_ellipse: true,
            ensemble_members: 0,
            ensemble: None,
            bias_estimate: None,
            field_rms_m: None,
            notice: None,
            track: None,
            track_fixes: Vec::new(),
            imported_fit: None,
            open_path: String::new(),
            screenshot: Default::default(),
            persist: false,
            last_save_s: 0.0,
            dirty: false,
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
    /// The app as eframe creates it: the defaults, or the scenario of the link it was opened with.
    pub fn new(_cc: &eframe::CreationContext<'_>) -> Self {
        // Read the link before the defaults rewrite the address bar.
        let fragment = crate::platform::initial_fragment();
        let mut app = Self::default();
        if let Some(fragment) = fragment {
            app.load_fragment(&fragment);
        }
        app
    }

    /// The desktop and web app: like [`Self::new`], and it keeps its state
    /// between runs. A link wins over the stored state; stored state that is
    /// corrupt or from another schema falls back to the defaults with a notice.
    pub fn with_persistence(cc: &eframe::CreationContext<'_>) -> Self {
        let fragment = crate::platform::initial_fragment();
        let mut app = Self {
            persist: true,
            ..Self::default()
        };
        let link = fragment.map_or(LinkOutcome::NotALink, |f| app.load_fragment(&f));
        // A link wins; a refused link keeps the defaults (and its message).
        if let (LinkOutcome::NotALink, Some(text)) = (link, crate::platform::load_state()) {
            app.restore(&cc.egui_ctx, &text);
        }
        app
    }

    fn restore(&mut self, ctx: &egui::Context, text: &str) {
        match serde_json::from_str::<StoredState>(text) {
            Ok(st) if st.version == STATE_VERSION => {
                if self.try_set_scenario(st.scenario) {
                    self.preset = st.preset;
                    self.time_s = st.time_s.clamp(0.0, self.scenario.duration_s);
                    ctx.set_theme(if st.dark_mode {
                        egui::Theme::Dark
                    } else {
                        egui::Theme::Light
                    });
                } else {
                    self.notice = Some("The saved scenario was refused; the defaults are shown.".into());
                    self.last_error = None;
                }
            }
            Ok(st) => {
                self.notice = Some(format!(
                    "Saved state of schema {} ignored (this version uses {STATE_VERSION}).",
                    st.version
                ))
            }
            Err(_) => self.notice = Some("The saved state could not be read; the defaults are shown.".into()),
        }
        self.dirty = false;
    }

    fn save_if_due(&mut self, ui: &egui::Ui) {
        let now = ui.input(|i| i.time);
        if !(self.persist && self.dirty && now - self.last_save_s > 1.0) {
            return;
        }
        let st = StoredState {
            version: STATE_VERSION,
            scenario: self.scenario.clone(),
            preset: self.preset.clone(),
            time_s: self.time_s,
            dark_mode: ui.visuals().dark_mode,
        };
        if let Ok(text) = serde_json::to_string(&st) {
            crate::platform::save_state(&text);
        }
        self.last_save_s = now;
        self.dirty = false;
    }

    /// Loads the scenario of a link fragment; a malformed one keeps the current
    /// scenario and says why. Fragments that are not scenario links (`dev`) are ignored.
    pub fn load_fragment(&mut self, fragment: &str) -> LinkOutcome {
        use clpt_engine::share::{ShareError, scenario_from_fragment};
        match scenario_from_fragment(fragment) {
            Ok(s) => {
                self.preset = "link".into();
                self.fields.clear();
                self.refit_map = true;
                if self.try_set_scenario(s) {
                    self.time_s = self.scenario.duration_s * 0.5;
                    LinkOutcome::Loaded
                } else {
                    LinkOutcome::Refused
                }
            }
            Err(ShareError::Missing) => LinkOutcome::NotALink,
            Err(e) => {
                self.last_error = Some(format!("link refused: {e}"));
                LinkOutcome::Refused
            }
        }
    }

    /// The shareable link of the current scenario.
    pub fn share_link(&self) -> String {
        crate::platform::share_link(&clpt_engine::share::fragment_from_scenario(&self.scenario))
    }

    /// Replaces the scenario if it is valid and simulates; otherwise keeps the
    /// last good one and records why. Returns whether it was accepted.
    pub fn try_set_scenario(&mut self, candidate: Scenario) -> bool {
        match simulate(&candidate) {
            Ok(run) => {
                self.bias_estimate =
                    clpt_engine::estimate::estimate_constant_bias(&run, &run.fixes, candidate.gps_noise_m);
                self.scenario = candidate;
                self.track = (!self.track_fixes.is_empty())
                    .then(|| clpt_engine::track::compare_track(&run, &self.track_fixes, self.scenario.gps_noise_m));
                self.run = Some(run);
                self.last_error = None;
                self.field_rms_m = None;
                self.time_s = self.time_s.clamp(0.0, self.scenario.duration_s);
                self.restart_ensemble();
                crate::platform::set_fragment(&clpt_engine::share::fragment_from_scenario(&self.scenario));
                self.dirty = true;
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
                if ok && name == "field-case" {
                    self.field_rms_m = clpt_engine::field::field_case(clpt_engine::presets::FIELD_CASE_SEED)
                        .ok()
                        .and_then(|fc| Some((fc.rms_constant_m?, fc.rms_forecast_m?)));
                }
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
            Marker::TransectEnd => s.transect_end = Some(p_m),
        }
        self.try_set_scenario(s)
    }

    /// Starts the Monte Carlo ensemble again for the current scenario (or drops it).
    pub fn restart_ensemble(&mut self) {
        let Some(run) = &self.run else { return };
        if self.ensemble_members == 0 {
            self.ensemble = None;
            return;
        }
        let steps = run.len().saturating_sub(1).max(1);
        // Transects run member by member through the scalar integrator: about
        // 4.7 M vehicle-steps/s natively against the vectorised kernel's ~86 M/s.
        let transect = self.scenario.transect_end.is_some();
        let cost = if transect { 20 } else { 1 };
        // A transect member is one uninterrupted run: keep it within a frame's budget.
        let refused = (transect && steps > TRANSECT_ENSEMBLE_MAX_STEPS).then(|| {
            format!(
                "a transect ensemble runs each member within one frame, so it needs at most \
                 {TRANSECT_ENSEMBLE_MAX_STEPS} steps (duration_s / dt_s); this run has {steps}: \
                 raise dt_s or shorten duration_s"
            )
        });
        let mut snapshots: Vec<usize> = (0..=48).map(|i| i * steps / 48).collect();
        // Short runs repeat indices; the ensemble reports each index once.
        snapshots.dedup();
        self.ensemble = Some(EnsembleJob {
            total: self.ensemble_members,
            done: 0,
            positions: vec![(Vec::new(), Vec::new()); snapshots.len()],
            snapshots,
            error: refused,
            batch: (ENSEMBLE_STEPS_PER_FRAME / steps / cost).clamp(1, 20_000),
            seed: 1,
        });
    }

    /// Computes one batch of the ensemble, if one is pending.
    fn step_ensemble(&mut self, ui: &egui::Ui) {
        let (Some(job), Some(run)) = (self.ensemble.as_mut(), self.run.as_ref()) else {
            return;
        };
        if job.done >= job.total || job.error.is_some() {
            return;
        }
        let n = job.batch.min(job.total - job.done);
        let cov = clpt_engine::Mat2::identity() * self.bias_std_m_s * self.bias_std_m_s;
        let result = self.scenario.prepare().map_err(|e| e.to_string()).and_then(|p| {
            clpt_engine::uncertainty::monte_carlo(
                &p,
                run,
                n,
                bias_mean(&self.scenario),
                &cov,
                job.seed + job.done as u64,
                &job.snapshots,
            )
            .map_err(|e| e.to_string())
        });
        match result {
            Ok(mc) => {
                for (dst, src) in job.positions.iter_mut().zip(mc.snapshot_positions_m) {
                    dst.0.extend(src.0);
                    dst.1.extend(src.1);
                }
                job.done += n;
                ui.ctx().request_repaint();
            }
            Err(e) => job.error = Some(e),
        }
    }

    fn recompute(&mut self) {
        let s = self.scenario.clone();
        self.try_set_scenario(s);
    }

    fn advance_time(&mut self, ui: &egui::Ui) {
        if let Some(play) = hook::take_play_request() {
            self.playing = play;
        }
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
            if ui.ctx().content_rect().width() < NARROW_WIDTH_PX {
                ui.spacing_mut().slider_width = 80.0;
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
            ui.separator();
            if ui
                .button("Copy link")
                .on_hover_text("Copy a link that carries this whole scenario")
                .clicked()
            {
                ui.ctx().copy_text(self.share_link());
                self.notice = Some("Link copied to the clipboard.".into());
            }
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
        p.transect_end_px = self.transect_end_px;
        hook::publish(p);
    }
}

impl eframe::App for ClptApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.shell_ui(ui);
    }
}

impl ClptApp {
    /// One frame of the whole app in `ui` (what eframe calls; benches call it directly).
    pub fn shell_ui(&mut self, ui: &mut egui::Ui) {
        self.advance_time(ui);
        self.step_ensemble(ui);
        self.save_if_due(ui);
        self.poll_files(ui);
        let narrow = ui.available_width() < NARROW_WIDTH_PX;
        egui::Panel::top("top_bar").show(ui, |ui| {
            self.top_bar_ui(ui);
            if narrow {
                // Phone-width windows show the controls or the map, one at a time.
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.narrow_controls, false, "Map");
                    ui.selectable_value(&mut self.narrow_controls, true, "Controls");
                });
            }
        });
        let controls = |app: &mut Self, ui: &mut egui::Ui| {
            egui::ScrollArea::vertical().show(ui, |ui| crate::controls::controls_ui(app, ui));
        };
        if !narrow {
            egui::Panel::left("controls")
                .resizable(true)
                .default_size(300.0)
                .show(ui, |ui| controls(self, ui));
        }
        let plot_h = (ui.available_height() * 0.36).clamp(140.0, 320.0);
        egui::Panel::bottom("error_plot")
            .resizable(true)
            .default_size(plot_h)
            .show(ui, |ui| {
                crate::plots::error_plot_ui(self, ui);
            });
        egui::CentralPanel::default().show(ui, |ui| {
            if narrow && self.narrow_controls {
                // The map is not drawn: its marker positions would be stale.
                (self.marker_px, self.transect_end_px, self.marker_hot) = (None, None, false);
                controls(self, ui);
            } else {
                crate::map::map_ui(self, ui);
            }
        });
        self.publish();
    }
}
