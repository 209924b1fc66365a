//! The typed error of the reader: every message is one line that names the
//! variable, attribute or option at fault and what is allowed.

/// Why a file could not be read or an option was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OceanError {
    /// The bytes are not a NetCDF file this reader can open (magic, header, sizes).
    #[error("not a readable NetCDF file: {}", clean(.0))]
    Unreadable(String),
    /// A variable is missing, malformed or of an unsupported layout.
    #[error("variable {}: {}", clean(.name), clean(.message))]
    Variable {
        /// Its name in the file.
        name: String,
        /// What was wrong and what is allowed.
        message: String,
    },
    /// The file as a whole does not have what is needed (no velocity, no grid).
    #[error("{}", clean(.0))]
    Content(String),
    /// A user option (layer, variable names, region, time window) was refused.
    #[error("{}: {}", clean(.option), clean(.message))]
    Option {
        /// The option, e.g. `layer` or `--u`.
        option: String,
        /// What was wrong and what is allowed.
        message: String,
    },
}

impl OceanError {
    /// A [`OceanError::Variable`] with the message on one line.
    pub fn variable(name: &str, message: impl Into<String>) -> Self {
        Self::Variable {
            name: name.to_string(),
            message: one_line(&message.into()),
        }
    }

    /// A [`OceanError::Option`].
    pub fn option(option: &str, message: impl Into<String>) -> Self {
        Self::Option {
            option: option.to_string(),
            message: one_line(&message.into()),
        }
    }
}

/// Joins the lines of a message (the reader's errors may span lines).
pub(crate) fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The text with control characters (a newline in a corrupt variable name)
/// shown as `\u{..}` escapes, so every message stays on one line.
pub(crate) fn clean(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}
