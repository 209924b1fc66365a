//! The one error type of the readers. Every message is a single line that
//! names the file, and the variable, column or line at fault.

/// A glider file that cannot be read, or a set of files that cannot be combined.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GliderError {
    /// The whole file, or one of its variables, is at fault.
    #[error("{file}: {message}")]
    File {
        /// The file's name as given to the reader.
        file: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// One line of a text file is at fault.
    #[error("{file}, line {line}: {message}")]
    Line {
        /// The file's name as given to the reader.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// Nothing was given to read.
    #[error("no glider files to read")]
    NoFiles,
    /// Said by a reader outside this build (the browser's second module), one line naming the file.
    #[error("{0}")]
    Reported(String),
}

/// Replaces line breaks so that a message (e.g. from a library) stays one line.
fn one_line(message: impl Into<String>) -> String {
    let m: String = message.into();
    if m.contains(['\n', '\r']) {
        m.split(['\n', '\r'])
            .filter(|s| !s.trim().is_empty())
            .collect::<Vec<_>>()
            .join(" ")
    } else {
        m
    }
}

impl GliderError {
    /// A [`GliderError::File`] with its message kept on one line.
    pub fn file(file: &str, message: impl Into<String>) -> Self {
        Self::File {
            file: file.to_string(),
            message: one_line(message),
        }
    }

    /// A [`GliderError::Line`] with its message kept on one line.
    pub fn line(file: &str, line: usize, message: impl Into<String>) -> Self {
        Self::Line {
            file: file.to_string(),
            line,
            message: one_line(message),
        }
    }
}
