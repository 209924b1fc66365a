//! # clpt_ocean — ocean-model currents from NetCDF files
//!
//! Reads the horizontal velocity of ocean-model output (Copernicus Marine,
//! HYCOM, ROMS/CROCO, projected grids) from the bytes of a NetCDF-3 or
//! NetCDF-4/HDF5 file in memory — the browser has no file system — and
//! samples it at `(t, lat, lon)` or projects it onto a scenario's local
//! east/north metres as the engine's gridded flow with a land mask.
//!
//! No UI dependency; builds for native and `wasm32-unknown-unknown`. The
//! rules (which variables, grids, layers, calendars, land, interpolation) and
//! the choice of reader are in the repository's `docs/netcdf.md`.

pub mod arrays;
pub mod cftime;
pub mod describe;
pub mod error;
pub mod field;
pub mod inspect;
pub mod load;
pub mod locate;
pub mod nc;
pub mod outside;
pub mod project;
#[cfg(feature = "reader")]
pub mod stored;

pub use arrays::{ArrayDataset, ArrayReader, ArrayVariable, AttrValue, StoredType};
pub use describe::{GridKind, Layer, Pair, Relative};
pub use error::OceanError;
pub use field::{Horizontal, OceanField};
pub use inspect::Inspection;
pub use load::{LoadOptions, LonLatBox, OceanFile};
pub use project::{
    Opened, load_window_m, region_margin_m, resolve, resolve_open_source, resolve_opened, resolve_source, to_gridded,
};
