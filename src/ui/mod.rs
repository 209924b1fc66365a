//! The panels. Each draws from the model (read-only) and its own view state,
//! and pushes actions; none changes the model. `theme` holds the look and
//! `units` the display units they share.

pub mod compass;
pub mod controls;
pub mod fields;
pub mod files;
pub mod form;
pub mod map;
pub mod plots;
pub mod summary;
pub mod teach;
pub mod theme;
pub mod top_bar;
pub mod units;
