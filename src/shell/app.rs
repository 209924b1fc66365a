//! The shell: owns the model and the view state, and runs a frame — inputs
//! become actions, the panels draw (reading the model, pushing actions), the
//! actions are applied once, and their effects go to `platform`.

use crate::model::Model;
use crate::model::action::{Action, Actions, LinkOutcome};
use crate::model::persist::{self, Restore};
use crate::shell::hook;
use crate::shell::platform::{self, Platform};
use crate::ui::View;
use crate::ui::controls::{ControlsView, controls_ui};
use crate::ui::map::map_ui;
use crate::ui::{Landmarks, plots, theme, top_bar};

/// The state is saved at most this often, s (and always this long after a change).
const SAVE_EVERY_S: f64 = 1.0;

/// The whole app: the model, the view state and the platform plumbing.
pub struct ClptApp {
    /// The scenario, its run and everything derived.
    pub model: Model,
    /// What only the UI needs.
    pub view: View,
    /// Carries out effects (the desktop's save directory is public for tests).
    pub platform: Platform,
    /// Save the state between runs (the real app; not the tests).
    persist: bool,
    /// Time of the last save, s (egui's clock), and the theme saved then.
    last_save_s: f64,
    saved_dark: Option<bool>,
    /// Slow actions (and those queued after them) held until a frame has shown what they do.
    held: Vec<Action>,
    /// Whether a frame has drawn the notice of the held actions.
    held_shown: bool,
}

impl Default for ClptApp {
    fn default() -> Self {
        Self {
            model: Model::new(),
            view: View::default(),
            platform: Platform::default(),
            persist: false,
            last_save_s: 0.0,
            saved_dark: None,
            held: Vec::new(),
            held_shown: false,
        }
    }
}

/// What the app puts into egui's context once: its fonts, its visuals and, on
/// the web, the mirror of its controls for assistive technology (the
/// desktop's AccessKit comes with eframe).
fn install(ctx: &egui::Context) {
    crate::shell::fonts::install(ctx);
    theme::install_visuals(ctx);
    #[cfg(target_arch = "wasm32")]
    ctx.add_plugin(crate::shell::a11y::DomMirror);
}

impl ClptApp {
    /// The app as eframe creates it: the defaults, or the scenario of the link it was opened with.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let mut app = Self::default();
        install(&cc.egui_ctx);
        app.platform.start_land_load(&cc.egui_ctx);
        if let Some(fragment) = platform::initial_fragment() {
            app.model.open_link(&fragment);
        }
        app
    }

    /// The desktop and web app: like [`Self::new`], and it keeps its state
    /// between runs. A link wins over the stored state; stored state that is
    /// corrupt or from another schema falls back to the defaults with a notice.
    pub fn with_persistence(cc: &eframe::CreationContext<'_>) -> Self {
        let mut app = Self {
            persist: true,
            ..Self::default()
        };
        install(&cc.egui_ctx);
        let ctx = cc.egui_ctx.clone();
        app.model.use_map_worker(
            platform::spawn_map_worker,
            std::sync::Arc::new(move || ctx.request_repaint()),
        );
        app.platform.start_land_load(&cc.egui_ctx);
        let link = platform::initial_fragment().map_or(LinkOutcome::NotALink, |f| app.model.open_link(&f));
        // A link wins; a refused link keeps the defaults (and its message).
        match (link, platform::load_state()) {
            (LinkOutcome::NotALink, Some(text)) => {
                app.restore(&cc.egui_ctx, &text);
            }
            (_, Some(text)) => app.model.merge_lesson_progress(&text),
            (_, None) => {}
        }
        app
    }

    /// Restores stored state from `text` and its theme into `ctx`.
    pub fn restore(&mut self, ctx: &egui::Context, text: &str) -> Restore {
        let outcome = self.model.restore(text);
        if let Restore::Restored { dark_mode } = outcome {
            ctx.set_theme(if dark_mode {
                egui::Theme::Dark
            } else {
                egui::Theme::Light
            });
            self.saved_dark = Some(dark_mode);
        }
        outcome
    }

    /// Applies actions as the frame does, carrying out their effects.
    pub fn apply(&mut self, ctx: &egui::Context, actions: impl IntoIterator<Item = Action>) {
        let mut pending: Vec<Action> = actions.into_iter().collect();
        // What an effect hands back (a report, a file that was read) is applied
        // in turn; a file read yields an import, whose effects yield no reads.
        while !pending.is_empty() {
            let effects = self.model.apply_all(std::mem::take(&mut pending));
            pending = effects
                .into_iter()
                .filter_map(|e| self.platform.execute(e, ctx))
                .collect();
        }
    }

    /// The shareable link of the current scenario.
    pub fn share_link(&self) -> String {
        platform::share_link(&self.model.fragment())
    }

    /// Inputs that are not widgets: the hook's play request, the clock, dropped
    /// and picked files, a finished screenshot.
    fn input_actions(&self, ui: &egui::Ui, actions: &mut Actions) {
        if let Some(play) = hook::take_play_request() {
            actions.push(Action::SetPlaying(play));
        }
        if let Some(spec) = hook::take_map_request() {
            actions.push(Action::StartMap(spec));
        }
        if let Some(members) = hook::take_members_request() {
            actions.push(Action::SetEnsembleMembers(members));
        }
        if self.model.clock().playing {
            actions.push(Action::Tick {
                wall_s: f64::from(ui.input(|i| i.stable_dt)),
            });
        }
        for f in ui.input(|i| i.raw.dropped_files.clone()) {
            let name = f
                .path()
                .file_name()
                .map_or("dropped file".into(), |n| n.to_string_lossy().into_owned());
            #[cfg(not(target_arch = "wasm32"))]
            actions.push(match f.bytes() {
                Ok(bytes) => Action::Import {
                    name,
                    bytes: bytes.to_vec(),
                },
                Err(e) => Action::Refuse(format!("{name}: {e}")),
            });
            #[cfg(target_arch = "wasm32")]
            platform::queue_file(
                name,
                async move {
                    f.bytes_async()
                        .await
                        .map(|b| b.to_vec())
                        .map_err(|_| "the browser could not read the file".to_string())
                },
                ui.ctx().clone(),
            );
        }
        for (name, read) in platform::take_picked_files() {
            actions.push(match read {
                Ok(bytes) => Action::Import { name, bytes },
                Err(why) => Action::Refuse(format!("{name}: {why}")),
            });
        }
        // Not in the first frame: decoding and indexing the coastline would delay the first paint.
        let first_frame = ui.ctx().cumulative_pass_nr() == 0;
        if first_frame {
            ui.ctx().request_repaint();
        }
        match (!first_frame).then(|| self.platform.take_land()).flatten() {
            Some(Ok(land)) => actions.push(Action::LandLoaded(land)),
            Some(Err(e)) => actions.push(Action::Notify(format!(
                "coastline not loaded ({e}): the map shows no land and vehicles do not strand"
            ))),
            None => {}
        }
    }

    /// Saves the state at most once a second, when it or the theme changed
    /// — never merely because the app started (a refused link or unreadable
    /// stored state must not overwrite what was stored).
    fn save_if_due(&mut self, ui: &egui::Ui) {
        let now = ui.input(|i| i.time);
        let dark = ui.visuals().dark_mode;
        let saved_dark = *self.saved_dark.get_or_insert(dark);
        let changed = self.model.is_dirty() || saved_dark != dark;
        if !(self.persist && changed) {
            return;
        }
        let wait_s = SAVE_EVERY_S - (now - self.last_save_s);
        if wait_s > 0.0 {
            // An idle app draws no frames: ask for one when the save is due, or the change would be lost.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f64(wait_s));
            return;
        }
        if let Some(text) = persist::to_text(&self.model, dark) {
            platform::save_state(&text);
        }
        self.model.mark_saved();
        self.saved_dark = Some(dark);
        self.last_save_s = now;
    }

    /// One frame of the whole app in `ui` (what eframe calls; benches call it directly).
    pub fn shell_ui(&mut self, ui: &mut egui::Ui) {
        if self.held_shown {
            // Their notice is on screen: run the slow actions now.
            self.held_shown = false;
            let held = std::mem::take(&mut self.held);
            self.apply(ui.ctx(), held);
        }
        crate::ui::focus::scroll_focus_into_view(ui.ctx(), &mut self.view.focus);
        let mut actions = Actions::default();
        self.input_actions(ui, &mut actions);
        for name in self.model.take_sample_requests() {
            if let Some(done) = self.platform.fetch_sample(&name, ui.ctx()) {
                actions.push(done);
            }
        }
        if let Some(report) = self.platform.save_screenshot() {
            actions.push(report);
        }
        if self.view.seen_loads != Some(self.model.loads()) {
            // A scenario came from a source: drop edit buffers and fit the map to it.
            self.view.seen_loads = Some(self.model.loads());
            self.view.controls.fields.clear();
            self.view.map.refit = true;
        }
        if self.view.seen_typed_places != Some(self.model.typed_places()) {
            // A marker went where the user typed: fit the map so that it is in view.
            self.view.seen_typed_places = Some(self.model.typed_places());
            self.view.map.refit = true;
        }

        let typing = ui.ctx().egui_wants_keyboard_input();
        if !typing && ui.input(|i| i.key_pressed(egui::Key::P)) {
            self.view.presentation = !self.view.presentation;
        }
        if !typing {
            let scenario = self.model.scenario();
            if let Some(moved) = ui.input(|i| self.view.controls.keys.apply(i, scenario)) {
                actions.push(moved);
            }
        }
        if self.view.presented_zoom != Some(self.view.presentation) {
            if self.view.presented_zoom.is_some() || self.view.presentation {
                let zoom = if self.view.presentation {
                    theme::PRESENTATION_ZOOM
                } else {
                    1.0
                };
                ui.ctx().set_zoom_factor(zoom);
            }
            self.view.presented_zoom = Some(self.view.presentation);
        }
        let model = &self.model;
        let view = &mut self.view;
        view.landmarks.clear();
        view.controls.map_extent_km = view.map.bounds_km;
        let narrow = ui.available_width() < theme::NARROW_WIDTH_PX;
        egui::Panel::top("top_bar").show(ui, |ui| {
            top_bar::top_bar_ui(
                ui,
                model,
                narrow.then_some(&mut view.narrow_controls),
                &mut view.presentation,
                &mut view.landmarks,
                &mut actions,
            );
        });
        let scrolled_controls =
            |ui: &mut egui::Ui, controls: &mut ControlsView, landmarks: &mut Landmarks, actions: &mut Actions| {
                egui::ScrollArea::vertical().show(ui, |ui| controls_ui(ui, model, controls, landmarks, actions));
            };
        if view.presentation && model.current_lesson().is_some() {
            // Beside the map and the plots, not over them: all three stay whole for the room.
            egui::Panel::left("presented_lesson")
                .resizable(true)
                .default_size(theme::PRESENTED_LESSON_WIDTH)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        crate::ui::lessons::lesson_card_ui(ui, model, &mut view.landmarks, &mut actions)
                    });
                });
        }
        if !narrow && !view.presentation {
            egui::Panel::left("controls")
                .resizable(true)
                .default_size(theme::CONTROLS_WIDTH)
                .show(ui, |ui| {
                    scrolled_controls(ui, &mut view.controls, &mut view.landmarks, &mut actions)
                });
        }
        let plot_h =
            (ui.available_height() * theme::PLOT_HEIGHT_SHARE).clamp(theme::PLOT_HEIGHT.0, theme::PLOT_HEIGHT.1);
        let plots = egui::Panel::bottom("error_plot");
        // Presenting, its share of the zoomed window each frame (a kept size in points would grow with the zoom).
        let plots = if view.presentation {
            plots.exact_size(plot_h)
        } else {
            plots.resizable(true).default_size(plot_h)
        };
        plots.show(ui, |ui| {
            plots::error_plot_ui(ui, model, &mut view.landmarks, &mut actions)
        });
        egui::CentralPanel::default().show(ui, |ui| {
            if narrow && view.narrow_controls {
                // The map is not drawn: its marker positions would be stale.
                view.map.hide();
                scrolled_controls(ui, &mut view.controls, &mut view.landmarks, &mut actions);
            } else {
                map_ui(ui, model, &mut view.map, &mut actions);
            }
        });

        let mut queued = actions.take();
        let changed = !queued.is_empty();
        // A slow action waits for one frame that says what it is doing; what follows it waits with it.
        if let Some(first_slow) = queued.iter().position(|a| a.busy_label().is_some()) {
            self.held.extend(queued.drain(first_slow..));
        }
        self.apply(ui.ctx(), queued);
        if !self.held.is_empty() {
            busy_ui(ui.ctx(), &self.held);
            self.held_shown = true;
        }
        let pending = self.model.step_ensemble() | self.model.step_map() | self.model.step_estimate();
        if changed || pending || self.held_shown || self.model.clock().playing {
            ui.ctx().request_repaint();
        }
        crate::ui::focus::focus_ring_ui(ui.ctx(), &mut self.view.focus);
        self.save_if_due(ui);
        let model = &self.model;
        hook::publish(ui.ctx(), model, &self.view);
    }
}

/// The notice of held slow actions: a spinner and what they do, over the window.
fn busy_ui(ctx: &egui::Context, held: &[Action]) {
    let labels: Vec<String> = held.iter().filter_map(Action::busy_label).collect();
    egui::Area::new(egui::Id::unique("busy"))
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .order(egui::Order::Foreground)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                for label in &labels {
                    ui.horizontal(|ui| {
                        ui.spinner();
                        ui.label(label);
                    });
                }
            });
        });
}

impl eframe::App for ClptApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        if let Some(s) = frame.info().cpu_usage {
            hook::note_frame_cpu_ms(1000.0 * s);
        }
        self.shell_ui(ui);
    }
}
