//! One run of a scenario: the virtual and real vehicles, the linearized and closed-form error, and the run as a table.

pub mod output;
pub mod simulate;
