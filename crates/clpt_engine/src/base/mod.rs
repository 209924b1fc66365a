//! Foundations every layer uses: the error types, 2-D geometry and the geographic frame, the allowed ranges of inputs, numeric tables.

pub mod error;
pub mod geom;
pub mod table;
pub mod validate;
