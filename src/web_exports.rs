//! The browser build's exports for tests and scripting, reached through
//! Trunk's loader as `window.wasmBindings.*`: the scenario as JSON, the
//! markers' screen positions, play/pause, starting the app's map, the
//! frames' main-thread times, the ensemble benchmark and a predictability map
//! timed in the browser.

use wasm_bindgen::prelude::*;

/// The current scenario as JSON (test hook).
#[wasm_bindgen]
pub fn clpt_state() -> String {
    clpt_lab::hook::state_json()
}

/// The time cursor, play state, messages, source and a digest of the run, as JSON (test hook).
#[wasm_bindgen]
pub fn clpt_view() -> String {
    clpt_lab::hook::view_json()
}

/// CSS-pixel position `[x, y]` of a map marker or a named control (test hook;
/// see `clpt_lab::hook::screen_pos`).
#[wasm_bindgen]
pub fn clpt_screen_pos(name: &str) -> Option<Vec<f32>> {
    clpt_lab::hook::screen_pos(name).map(|p| p.to_vec())
}

/// When the first frame was on screen, ms from navigation start, once known
/// (test hook; see `clpt_lab::hook::first_frame_ms`).
#[wasm_bindgen]
pub fn clpt_first_frame_ms() -> Option<f64> {
    clpt_lab::hook::first_frame_ms()
}

/// Starts (`true`) or stops the time animation (test hook).
#[wasm_bindgen]
pub fn clpt_play(playing: bool) {
    clpt_lab::hook::request_play(playing);
}

/// Asks the app to compute a predictability map of its scenario as its map
/// section does (starts varied over `extent_m = [x0, x1, y0, y1]`, m; `nx × ny`
/// cells; |e| at the virtual glider's arrival), in its map worker or a slice per frame; its
/// progress is `clpt_view().map`, a refusal `clpt_view().map_error` (test
/// hook). Returns false, and asks nothing, for an extent that is not 4 numbers.
#[wasm_bindgen]
pub fn clpt_start_map(nx: usize, ny: usize, extent_m: Vec<f64>) -> bool {
    use clpt_engine::studies::predictability::{MapSpec, Metric, Vary};
    let Ok(extent_m) = <[f64; 4]>::try_from(extent_m.as_slice()) else {
        return false;
    };
    clpt_lab::hook::request_map(MapSpec {
        nx,
        ny,
        extent_m,
        vary: Vary::Start,
        metric: Metric::ErrorAtArrival,
    });
    true
}

/// Asks the app to set its Monte Carlo members to `members` (as its members
/// field does); the cloud's progress is `clpt_view().ensemble` (test hook).
#[wasm_bindgen]
pub fn clpt_set_members(members: usize) {
    clpt_lab::hook::request_members(members);
}

/// The main thread's time of each frame since the last call (up to 600
/// frames), ms: eframe's measure of the app's logic, layout, tessellation and
/// WebGL calls, without the browser's compositing (test hook).
#[wasm_bindgen]
pub fn clpt_frame_cpu_ms() -> Vec<f32> {
    clpt_lab::hook::take_frame_cpu_ms()
}

/// Runs the docs/benchmark.md ensemble workload in this browser on one thread
/// and returns the figures as JSON (`vehicle_steps_per_s`, `wall_s`, …).
#[wasm_bindgen]
pub fn clpt_bench_ensemble(vehicles: usize) -> String {
    use clpt_engine::fleet::ensemble::{self, benchmark};
    let vehicles = vehicles.clamp(1, 1_000_000);
    let params = benchmark::params();
    let table = ensemble::stage_table(&benchmark::series(), params.dt_s, params.steps);
    let mut state = benchmark::initial_state(vehicles, 2026);
    let t0 = now_ms();
    ensemble::integrate(&params, &table, &mut state);
    let wall_s = (now_ms() - t0) / 1000.0;
    let p0 = benchmark::position(&state, 0).unwrap_or_default();
    serde_json::json!({
        "vehicles": vehicles,
        "threads": 1,
        "wall_s": wall_s,
        "vehicle_steps_per_s": (vehicles * params.steps) as f64 / wall_s.max(1e-9),
        "final_position_0": [p0.x, p0.y],
    })
    .to_string()
}

/// Computes a predictability map of `scenario_json` in this browser on one
/// thread (starts varied over `extent_m = [x0, x1, y0, y1]`, `nx × ny` cells,
/// |e| at the virtual glider's arrival, no land) and returns JSON: `wall_s`,
/// `on_kernel`, `cells`, and the map as `clpt map`'s CSV (`csv`); or `error`.
#[wasm_bindgen]
pub fn clpt_bench_map(scenario_json: &str, nx: usize, ny: usize, extent_m: Vec<f64>) -> String {
    use clpt_engine::studies::predictability::{Map, MapSpec, Metric, Vary};
    let run = || -> Result<serde_json::Value, String> {
        let scenario = clpt_engine::scenario::Scenario::from_json(scenario_json).map_err(|e| e.to_string())?;
        let extent_m: [f64; 4] = extent_m
            .as_slice()
            .try_into()
            .map_err(|_| format!("extent_m: 4 numbers [x0, x1, y0, y1] (m), got {}", extent_m.len()))?;
        let spec = MapSpec {
            nx,
            ny,
            extent_m,
            vary: Vary::Start,
            metric: Metric::ErrorAtArrival,
        };
        let t0 = now_ms();
        let mut map = Map::new(&scenario, spec).map_err(|e| e.to_string())?;
        map.compute(map.cells());
        let wall_s = (now_ms() - t0) / 1000.0;
        Ok(serde_json::json!({
            "wall_s": wall_s,
            "on_kernel": map.on_kernel(),
            "cells": map.cells(),
            "csv": map.to_csv(),
        }))
    };
    run().unwrap_or_else(|e| serde_json::json!({ "error": e })).to_string()
}

/// `performance.now()`, ms (0 where the page has none).
fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}

/// The map worker's door (`web/map_worker.js`, in a Web Worker): takes a
/// request; returns the answer to post when it could not be read.
#[wasm_bindgen]
pub fn clpt_worker_receive(json: &str, bytes: Option<Vec<u8>>) -> Option<String> {
    // This wasm instance's NetCDF opener (map_worker.js loads the readers module before a NetCDF file).
    clpt_lab::shell::readers::install();
    clpt_lab::map_worker::web::worker_receive(json, bytes)
}

/// The map worker's door: computes a tick of the map; the answer to post, or
/// none when idle.
#[wasm_bindgen]
pub fn clpt_worker_tick() -> Option<String> {
    clpt_lab::map_worker::web::worker_tick()
}
