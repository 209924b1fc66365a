//! # CLPT Lab — the app shell
//!
//! An eframe app that shows what the engine (`clpt_engine`) computes.
//! Layout: a top bar, the controls on the left, the map (east/north km) in
//! the centre and the error plots below it. It builds for the desktop
//! (`cargo run --release`) and for the browser (Trunk → WASM).
//!
//! The shape: `model` (no egui) owns the scenario, its run and everything
//! derived, and is the only caller of the engine; `action` is the only way
//! it changes; the panels in `ui` draw from the model read-only and push
//! actions; `app` runs a frame and hands the actions' effects to `platform`.
//! `persist` is the stored state, `hook` what browser tests read.

mod action;
mod app;
pub mod hook;
mod import;
pub mod lessons;
pub mod map_worker;
mod model;
pub mod ocean;
mod persist;
mod platform;
pub mod ui;

pub use action::{Action, Actions, Effect, GisFormat, LandAsset, LinkOutcome};
pub use app::{ClptApp, View};
pub use model::{
    Clock, EnsembleJob, FieldRms, ImportedFit, ImportedTrack, MAP_SLICE_BUDGET_MS, Marker, Messages, Model, Source,
    Uncertainty, next_run_ms, next_slice_cells,
};
pub use persist::{Restore, STATE_VERSION, to_text as stored_state_text};
pub use platform::{Platform, encode_png};
