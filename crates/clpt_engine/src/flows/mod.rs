//! The model flow `F_M` and the bias `f`: their scenario-file forms and the validated fields the integrators sample, with tides.

pub mod bias;
pub mod flow;
pub mod tide;
