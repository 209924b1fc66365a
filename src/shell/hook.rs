//! The test hook: what the app publishes for browser tests (and anyone
//! scripting the page). The web binary exports it as
//! `window.wasmBindings.clpt_state()` (the scenario as JSON, with
//! `last_error`), `clpt_view()` (the time cursor, play state, messages,
//! source and a digest of the run) and `clpt_screen_pos(name)` (CSS-pixel
//! positions of the map's markers and of named controls). The scenario is
//! serialised only when it changes, and the view is built only in a frame
//! where what it shows changed (an action, a stage, a job's progress), not
//! every frame.

use crate::model::Model;
use crate::ui::View;
use crate::ui::map::MarkerScreen;
use std::cell::{Cell, RefCell};

/// What the published view is made from: a frame in which none of it
/// changed rebuilds nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ViewKey {
    stages: crate::model::StageRuns,
    map_cells_done: Option<usize>,
    ensemble_done: Option<(usize, bool)>,
    map_worker_error: bool,
    map_error: bool,
}

impl ViewKey {
    fn of(model: &Model) -> Self {
        Self {
            stages: model.stage_runs(),
            map_cells_done: model.map().map(|m| m.values.len()),
            ensemble_done: model.ensemble().map(|j| (j.done, j.error.is_some())),
            map_worker_error: model.map_worker_error().is_some(),
            map_error: model.map_error().is_some(),
        }
    }
}

/// What the app published last.
#[derive(Debug, Clone, Default)]
struct Published {
    scenario_json: String,
    revision: Option<u64>,
    view_key: Option<ViewKey>,
    /// How many times the view was built (a frame with nothing changed builds none).
    view_builds: u64,
    markers: MarkerScreen,
    landmarks: crate::ui::Landmarks,
    view: serde_json::Value,
    last_error: Option<String>,
}

thread_local! {
    static PUBLISHED: RefCell<Published> = RefCell::new(Published::default());
    static PLAY_REQUEST: Cell<Option<bool>> = const { Cell::new(None) };
    static MAP_REQUEST: Cell<Option<clpt_engine::studies::predictability::MapSpec>> = const { Cell::new(None) };
    static MEMBERS_REQUEST: Cell<Option<usize>> = const { Cell::new(None) };
    /// The main thread's time of the app's last frames (eframe's `cpu_usage`:
    /// the app's logic, layout, tessellation and paint calls), ms, oldest first.
    static FRAME_CPU_MS: RefCell<std::collections::VecDeque<f32>> = const { RefCell::new(std::collections::VecDeque::new()) };
    /// The app's context, to wake it for a request (an idle app draws no frames).
    static CONTEXT: RefCell<Option<egui::Context>> = const { RefCell::new(None) };
    /// When the first frame was on screen (ms from navigation start), once known.
    static FIRST_FRAME_MS: Cell<Option<f64>> = const { Cell::new(None) };
    static FIRST_FRAME_TIMED: Cell<bool> = const { Cell::new(false) };
}

/// When the app's first frame was on screen, in ms from navigation start
/// (`performance.now()`), once known; `None` off the web. It is the start of
/// the animation frame after the one the app first drew in: by then the
/// browser has finished that frame, its compositing included.
pub fn first_frame_ms() -> Option<f64> {
    FIRST_FRAME_MS.with(Cell::get)
}

/// Asks the browser for the next animation frame and notes its time.
#[cfg(target_arch = "wasm32")]
fn time_first_frame() {
    use wasm_bindgen::JsCast as _;
    let now = || web_sys::window().and_then(|w| w.performance()).map(|p| p.now());
    let callback = wasm_bindgen::closure::Closure::once_into_js(move || FIRST_FRAME_MS.with(|c| c.set(now())));
    if let Some(window) = web_sys::window() {
        let _ = window.request_animation_frame(callback.unchecked_ref());
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn time_first_frame() {}

/// Asks the app to start (`true`) or stop the animation on its next frame,
/// and asks for that frame.
pub fn request_play(playing: bool) {
    PLAY_REQUEST.with(|c| c.set(Some(playing)));
    wake();
}

/// The pending play request, if any (taken by the app).
pub fn take_play_request() -> Option<bool> {
    PLAY_REQUEST.with(Cell::take)
}

/// Asks the app to start a predictability map over `spec` on its next frame
/// (as the map section's *Compute* button does), and asks for that frame.
pub fn request_map(spec: clpt_engine::studies::predictability::MapSpec) {
    MAP_REQUEST.with(|c| c.set(Some(spec)));
    wake();
}

/// The pending map request, if any (taken by the app).
pub fn take_map_request() -> Option<clpt_engine::studies::predictability::MapSpec> {
    MAP_REQUEST.with(Cell::take)
}

/// Asks the app to set its Monte Carlo members to `members` on its next
/// frame (as the members field does), and asks for that frame.
pub fn request_members(members: usize) {
    MEMBERS_REQUEST.with(|c| c.set(Some(members)));
    wake();
}

/// The pending members request, if any (taken by the app).
pub fn take_members_request() -> Option<usize> {
    MEMBERS_REQUEST.with(Cell::take)
}

/// How many frames' times [`take_frame_cpu_ms`] returns at most.
const FRAME_TIMES_KEPT: usize = 600;

/// Notes the main thread's time of the previous frame, ms.
pub fn note_frame_cpu_ms(ms: f32) {
    FRAME_CPU_MS.with(|q| {
        let mut q = q.borrow_mut();
        if q.len() == FRAME_TIMES_KEPT {
            q.pop_front();
        }
        q.push_back(ms);
    });
}

/// The main thread's time of the app's last frames (up to 600), ms, oldest
/// first, and forgets them (so a caller sees the frames since its last call).
pub fn take_frame_cpu_ms() -> Vec<f32> {
    FRAME_CPU_MS.with(|q| q.borrow_mut().drain(..).collect())
}

/// Asks the app for a frame (an idle app draws none).
fn wake() {
    CONTEXT.with(|c| {
        if let Some(ctx) = c.borrow().as_ref() {
            ctx.request_repaint();
        }
    });
}

/// A digest of the run: enough to tell runs apart and check what is shown.
fn run_digest(model: &Model) -> serde_json::Value {
    let run = model.run();
    let last = run.len() - 1;
    let pair = |v: clpt_engine::Vec2| [v.x, v.y];
    serde_json::json!({
        "samples": run.len(),
        "duration_s": run.times_s[last],
        "final_real_m": pair(run.real_m[last]),
        "final_virtual_m": pair(run.virtual_m[last]),
        "arrival_virtual_s": run.arrival_virtual_s,
        "fixes": run.fixes.len(),
    })
}

/// Publishes a frame: markers, named places, the clock and the messages every
/// frame; the scenario and the run digest when the scenario changed.
/// The deployment, its run, the flow error at the glider, its harmonic fit
/// and the predictions at the fixes, as the panels show them.
fn glider_digest(model: &Model) -> serde_json::Value {
    let Some(g) = model.glider() else {
        return serde_json::Value::Null;
    };
    let fe = model.glider_flow_error();
    let track = model.track().map(|t| &t.comparison);
    serde_json::json!({
        "files": g.names.len(),
        "fix_times_unix_s": g.fix_times_unix_s,
        "currents": g.currents_read.iter().map(|c| [c.t_unix_s, c.lat_deg, c.lon_deg, c.u_m_s, c.v_m_s]).collect::<Vec<_>>(),
        "warnings": g.warnings,
        "run": model.deployment_run().map(|d| serde_json::json!({
            "start_fix": d.start_fix,
            "start_time": d.start_time,
            "goal_from": d.goal_from,
            "speed_from": d.speed_from,
            "surfacings": d.surfacings,
            "window_s": d.window_s,
        })),
        "flow_error": fe.map(|fe| serde_json::json!({
            "samples": fe.samples.len(),
            "skipped": fe.skipped,
            "mean_m_s": fe.mean_m_s.map(|m| [m.x, m.y]),
            "rms_m_s": fe.rms_m_s,
        })),
        "not_this_run": track.and_then(|c| c.not_this_run).map(|w| w.to_string()),
        "track_bias_m_s": track.and_then(|c| c.bias.as_ref()).map(|b| [b.bias_m_s.x, b.bias_m_s.y]),
        "fit": model.imported_fit().map(|f| serde_json::json!({
            "name": f.name,
            "samples": f.fit.samples,
            "mean": f.fit.mean,
            "constituents": f.fit.constituents.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        })),
        "fix_comparison": model.fix_comparison().map(|c| match c {
            Ok(c) => serde_json::json!({
                "fix_times_s": c.fix_times_s,
                "observed_error_m": c.observed_error_m,
                "predictions": c.predictions.iter().map(|p| serde_json::json!({
                    "name": p.name,
                    "rms_m": p.rms_m,
                    "error": p.error,
                    "fixes_used": p.fixes_used,
                })).collect::<Vec<_>>(),
            }),
            Err(e) => serde_json::json!({"error": e}),
        }),
    })
}

pub fn publish(ctx: &egui::Context, model: &Model, view: &View) {
    if !FIRST_FRAME_TIMED.with(|t| t.replace(true)) {
        time_first_frame();
    }
    CONTEXT.with(|c| c.borrow_mut().clone_from(&Some(ctx.clone())));
    PUBLISHED.with(|cell| {
        let mut p = cell.borrow_mut();
        if p.revision != Some(model.revision()) {
            p.scenario_json = serde_json::to_string(model.scenario()).unwrap_or_default();
            p.revision = Some(model.revision());
            p.view["run"] = run_digest(model);
        }
        p.markers = view.map.screen;
        p.landmarks.clone_from(&view.landmarks);
        let key = ViewKey::of(model);
        if p.view_key == Some(key) {
            return;
        }
        p.view_key = Some(key);
        p.view_builds += 1;
        let clock = model.clock();
        let messages = model.messages();
        p.view["time_s"] = clock.time_s.into();
        p.view["playing"] = clock.playing.into();
        p.view["notice"] = serde_json::json!(messages.notice);
        p.view["last_error"] = serde_json::json!(messages.error);
        p.view["source"] = model.source().stored_name().into();
        p.view["revision"] = model.revision().into();
        p.view["land"] = serde_json::json!(model.land().map(|l| l.scale_name()));
        p.view["ocean_file"] = serde_json::json!(model.ocean_file().map(|f| f.name.as_str()));
        p.view["map"] = serde_json::json!(model.map().map(|m| serde_json::json!({
            "cells": m.cells(),
            "computed": m.values.len(),
            "with_value": m.values.iter().filter(|v| v.is_some()).count(),
            "on_kernel": m.on_kernel(),
            "last_slice_ms": model.map_slice_ms(),
            "in_worker": model.map_in_worker(),
            "values_sum_m": m.values.iter().flatten().sum::<f64>(),
        })));
        p.view["ensemble"] = serde_json::json!(model.ensemble().map(|j| {
            let last = j.positions.last();
            let sum = |v: Option<&Vec<f64>>| v.map_or(0.0, |v| v.iter().sum::<f64>());
            serde_json::json!({
                "done": j.done,
                "total": j.total,
                "error": j.error,
                "in_worker": model.ensemble_in_worker(),
                "last_sum_m": [sum(last.map(|p| &p.0)), sum(last.map(|p| &p.1))],
            })
        }));
        p.view["glider"] = glider_digest(model);
        let stages = model.stage_runs();
        p.view["stages"] = serde_json::json!({
            "resolves": stages.resolves,
            "prepares": stages.prepares,
            "simulations": stages.simulations,
            "derives": stages.derives,
            "glider_decodes": stages.glider_decodes,
        });
        p.view["map_worker_error"] = serde_json::json!(model.map_worker_error());
        p.view["map_error"] = serde_json::json!(model.map_error());
        if p.last_error != messages.error {
            p.last_error.clone_from(&messages.error);
        }
    });
}

/// How many times the published view has been built: it is built again only
/// in a frame where what it shows changed.
pub fn view_builds() -> u64 {
    PUBLISHED.with(|p| p.borrow().view_builds)
}

/// The scenario JSON as last published, with the last error message.
pub fn state_json() -> String {
    PUBLISHED.with(|cell| {
        let p = cell.borrow();
        match serde_json::from_str::<serde_json::Value>(&p.scenario_json) {
            Ok(mut v) => {
                v["last_error"] = serde_json::json!(p.last_error);
                v.to_string()
            }
            Err(_) => "null".to_string(),
        }
    })
}

/// The time cursor (`time_s`), `playing`, `notice`, `last_error`, `source`,
/// `revision`, the coastline in use (`land`: its scale, or null before it
/// has loaded), the open ocean-model file (`ocean_file`: its name, or null) and the run's digest (`run`: samples, duration, final
/// positions, virtual arrival, fixes), the predictability map (`map`: its
/// `cells`, those `computed` and `with_value`, `on_kernel`, the time its last
/// slice or merge took, `last_slice_ms`, `in_worker`, the sum of its values
/// `values_sum_m`; or null), why the last map was refused (`map_error`), why
/// the map worker stopped or could not start (`map_worker_error`), and the
/// Monte Carlo cloud (`ensemble`: `done`, `total`, `error`, `in_worker`, the
/// sums of its members' east and north positions at the last snapshot
/// `last_sum_m`; or null), and how often each stage of the model's pipeline
/// has run (`stages`: `resolves` — model files read —, `prepares`,
/// `simulations`, `derives`, `glider_decodes`) as JSON.
pub fn view_json() -> String {
    PUBLISHED.with(|cell| cell.borrow().view.to_string())
}

/// Screen position (CSS px) of a map marker (`"goal"`, `"start"`,
/// `"transect_end"`) or of a named place (`"play"`, `"time_slider"`,
/// `"copy_link"`, `"open_file"`, `"save_png"` — its centre —, `"plot_t0"`, `"plot_t_end"`:
/// the time axis's ends on the |e| plot), once drawn.
pub fn screen_pos(name: &str) -> Option<[f32; 2]> {
    PUBLISHED.with(|cell| {
        let p = cell.borrow();
        match name {
            "goal" => p.markers.goal,
            "start" => p.markers.start,
            "transect_end" => p.markers.transect_end,
            other => p.landmarks.get(other).map(|r| [r.center().x, r.center().y]),
        }
    })
}
