//! Studies built from many runs: predictability maps, the paper's field case, and real deployments compared at their fixes.

pub mod field;
pub mod field_data;
pub mod predictability;
