//! What the fixes and flow-error records say: the bias estimates (linear, Gauss–Newton, dive by dive, Kalman; `shown`: the one the app and CLI show), harmonic fits, track comparison and the uncertainty of the error.

pub mod dive;
pub mod estimate;
pub mod gauss_newton;
pub mod harmonics;
pub mod kalman;
pub mod shown;
pub mod track;
pub mod uncertainty;
