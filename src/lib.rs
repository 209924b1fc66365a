//! # CLPT Lab — the app shell
//!
//! An eframe app that shows what the engine (`clpt_engine`) computes.
//! Layout: a top bar, the controls on the left, the map (east/north km) in
//! the centre and the error plots below it. It builds for the desktop
//! (`cargo run --release`) and for the browser (Trunk → WASM).
//!
//! The shape, in four layers: `state` holds plain values and pure functions
//! (lessons and their judging, files, the map worker's protocol and work);
//! `model` (no egui) owns the scenario, its run and everything derived, is
//! the only caller of the engine and changes only through
//! [`Model::apply`](model::update) with an [`Action`]; the panels in `ui` draw
//! from the model read-only and push actions; `shell` runs a frame, hands the
//! actions' effects to the platform, keeps the stored state and the browser
//! test hook.

// The layers, lowest first: a module imports only from its own layer or the
// layers before it, and no two modules import each other (tests/layering.rs;
// docs/architecture.md).
pub mod model;
pub mod shell;
pub mod state;
pub mod ui;

pub use model::action::{Action, Actions, Effect, GisFormat, LinkOutcome};
pub use model::import::needs_file_readers;
pub use model::persist::{Restore, STATE_VERSION, to_text as stored_state_text};
pub use model::{
    Clock, EnsembleJob, FieldRms, ImportedFit, ImportedTrack, Marker, Messages, Model, Source, StageRuns, Uncertainty,
};
pub use shell::app::ClptApp;
pub use shell::hook;
pub use shell::platform::{Platform, encode_png};
pub use state::jobs::{MAP_SLICE_BUDGET_MS, next_run_ms, next_slice_cells};
pub use state::land_asset::LandAsset;
pub use state::{lessons, map_worker, ocean};
pub use ui::View;
