//! The shell: the eframe app that runs a frame (panels, then the actions
//! applied), the platform's side of effects (address bar, storage, files,
//! the map worker) and the browser test hook.

pub mod app;
pub mod fonts;
pub mod hook;
pub mod platform;
