//! The commands of `clpt` as a library: the binary (`src/main.rs`) parses
//! arguments and prints, and the Python package (`crates/clpt_py`) calls the
//! same functions, so both give the same numbers.

pub mod export_cmd;
pub mod field_cmd;
pub mod flow_cmd;
pub mod glider_cmd;
pub mod io;
pub mod map_cmd;
pub mod reports;
