//! The station-keeping controller and the closed form of the error it gives (the paper's eq. 27).

pub mod closed_form;
pub mod controller;
