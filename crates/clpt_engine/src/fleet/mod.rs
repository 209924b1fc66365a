//! Many vehicles at once: the SIMD kernel (constant, tidal and gridded flows, the shore) and the plans and ensembles built on it.

pub(crate) mod axis;
pub mod ensemble;
pub(crate) mod grid_kernel;
pub(crate) mod kernel;
pub(crate) mod lanes;
pub mod plan;
pub(crate) mod shore;
