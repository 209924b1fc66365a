//! The shell: the eframe app that runs a frame (panels, then the actions
//! applied), the platform's side of effects (address bar, storage, files,
//! the map worker), the browser test hook and, on the web, the bridge of
//! egui's AccessKit tree into the page (`a11y`).

#[cfg(target_arch = "wasm32")]
pub mod a11y;
pub mod app;
pub mod fonts;
pub mod hook;
pub mod platform;
#[cfg(target_arch = "wasm32")]
pub mod readers;
