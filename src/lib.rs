//! # CLPT Lab — the app shell
//!
//! An eframe app that owns the state, draws it and calls the engine
//! (`clpt_engine`) for every number it shows. Layout: a top bar, the controls
//! on the left, the map (east/north km) in the centre and the error plot below
//! it. It builds for the desktop (`cargo run --release`) and for the browser
//! (Trunk → WASM); `hook` is what browser tests read.

mod app;
mod compass;
mod controls;
mod fields;
mod files;
pub mod hook;
mod map;
mod platform;
mod plots;
mod teach;

pub use app::{ClptApp, EnsembleJob, LinkOutcome, Marker};
