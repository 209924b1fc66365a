//! # clpt_engine — controlled Lagrangian particle tracking (CLPT) error
//!
//! The science core of CLPT Lab, with no UI dependency. A glider moves at a
//! constant through-water speed and steers to a goal with a flow-canceling
//! station-keeping controller that trusts a *modeled* flow `F_M`. The real
//! ocean is `F_M + f`. This crate simulates the virtual vehicle (in `F_M`) and
//! the real one (in `F_M + f`), and computes their separation three ways:
//! observed (`x − z`), linearized (integrating `ė = DV e + f` along the virtual
//! path) and, for constant flow and bias, in closed form (the paper's eq. 27).
//!
//! Units are SI throughout: metres in a local east/north frame, seconds, m/s.
//! The mathematics is in `docs/model.md`; module docs cite its sections.

// The layers, lowest first: a module imports only from its own layer or the
// layers before it, and no two modules import each other (tests/layering.rs
// in the app's package checks both; README "How it is built").
pub mod base;
pub mod control;
pub mod estimation;
pub mod export;
pub mod fleet;
pub mod flows;
pub mod land;
pub mod presets;
pub mod scenario;
pub mod simulation;
pub mod studies;

pub use base::error::{EngineError, ScenarioError};
pub use base::geom::{Mat2, Vec2};
pub use control::closed_form::ClosedForm;
pub use control::controller::StationKeeping;
pub use flows::bias::{Bias, BiasField};
pub use flows::flow::{FlowSample, ModelFlow, ModelFlowField, NetcdfSource};
pub use scenario::Scenario;
pub use scenario::resources::{LandIndexes, Resources};
pub use simulation::simulate::{Run, simulate};
