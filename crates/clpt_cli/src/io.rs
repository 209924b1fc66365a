//! Input and output shared by the commands: files or standard input in,
//! standard output out.

use clpt_engine::Scenario;
use std::io::{Read, Write};

/// The text of a file, or of standard input for `-`.
pub fn read_input(path: &str) -> Result<String, String> {
    let mut text = String::new();
    if path == "-" {
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| format!("standard input: {e}"))?;
    } else {
        text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(text)
}

/// A scenario file (or standard input), refused with the path named.
pub fn load_scenario(path: &str) -> Result<Scenario, String> {
    let text = read_input(path)?;
    Scenario::from_json(&text).map_err(|e| format!("{path}: {e}"))
}

/// Writes to stdout; a closed pipe (`clpt run … | head`) is not an error.
pub fn emit(text: &str) -> Result<(), String> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("writing output: {e}")),
        _ => Ok(()),
    }
}
