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

pub mod bias;
pub mod closed_form;
pub mod controller;
pub mod dive;
pub mod ensemble;
pub mod error;
pub mod estimate;
pub mod field;
pub mod field_data;
pub mod fleet;
pub mod flow;
pub mod gauss_newton;
pub mod geom;
pub mod gis;
mod grid_kernel;
pub mod harmonics;
pub mod kalman;
mod kernel;
pub mod land;
mod lanes;
pub mod output;
pub mod predictability;
pub mod presets;
pub mod resources;
pub mod scenario;
pub mod share;
mod shore;
pub mod simulate;
pub mod table;
pub mod tide;
pub mod track;
pub mod uncertainty;
pub mod validate;

pub use bias::{Bias, BiasField};
pub use closed_form::ClosedForm;
pub use controller::StationKeeping;
pub use error::{EngineError, ScenarioError};
pub use flow::{FlowSample, ModelFlow, ModelFlowField};
pub use geom::{Mat2, Vec2};
pub use resources::{LandIndexes, NetcdfSource, Resources};
pub use scenario::Scenario;
pub use simulate::{Run, simulate};
