//! What the fixes and flow-error records say: the bias estimates (linear, Gauss–Newton, dive by dive, Kalman), harmonic fits, track comparison and the uncertainty of the error.

pub mod dive;
pub mod estimate;
pub mod gauss_newton;
pub mod harmonics;
pub mod kalman;
pub mod track;
pub mod uncertainty;
