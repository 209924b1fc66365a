//! Typed errors of the engine. Every message names the field (as a JSON path)
//! and what is allowed, so the app and the CLI can report it once, verbatim.

/// A scenario (or part of one) that cannot be read or is out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The JSON does not parse or does not have the scenario's shape.
    #[error("scenario JSON, at {path}: {message}")]
    Parse {
        /// JSON path of the offending value (`.` for the document itself).
        path: String,
        /// What serde found wrong.
        message: String,
    },
    /// A value parses but is outside its allowed range.
    #[error("{field}: {message}")]
    Invalid {
        /// JSON path of the field, e.g. `model_flow.constituents[0].minor`.
        field: String,
        /// What was found and what is allowed.
        message: String,
    },
}

impl ScenarioError {
    /// Shorthand for [`ScenarioError::Invalid`].
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The JSON path of the field the error is about.
    pub fn field(&self) -> &str {
        match self {
            Self::Parse { path, .. } => path,
            Self::Invalid { field, .. } => field,
        }
    }
}

/// Any failure of an engine computation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// The scenario was refused.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A vehicle left the domain of a gridded model flow whose fallback is `error`.
    #[error(
        "the {vehicle} vehicle left the gridded model flow's domain at t = {t_s:.0} s, position ({x_m:.0}, {y_m:.0}) m (set model_flow.outside to \"clamp\" to continue with edge values)"
    )]
    OutsideDomain {
        /// `real` or `virtual`.
        vehicle: &'static str,
        /// Time of the step, s.
        t_s: f64,
        /// East position, m.
        x_m: f64,
        /// North position, m.
        y_m: f64,
    },
    /// An input file (CSV, grid) could not be read.
    #[error("{source_name}, line {line}: {message}")]
    Input {
        /// What was being read (a file name or "CSV").
        source_name: String,
        /// 1-based line number (0 when the whole input is at fault).
        line: usize,
        /// What was wrong and what is allowed.
        message: String,
    },
}
