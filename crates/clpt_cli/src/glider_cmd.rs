//! `clpt glider …`: read real glider deployments (IOOS glider DAC NetCDF,
//! ERDDAP CSV, Slocum `.dba`) and print their fixes and depth-averaged
//! currents. The formats and rules are in `docs/glider-files.md`.

use clap::{Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

/// The `glider` subcommands.
#[derive(Subcommand)]
pub enum GliderCommand {
    /// Read glider files (NGDAC NetCDF, ERDDAP CSV, Slocum .dba) as one deployment:
    /// fixes and depth-averaged currents sorted by time, duplicates across files removed.
    Read {
        /// Files, or directories whose glider files are read: by name .nc, .nc4, .cdf, .csv, .dba
        /// (and binary Slocum .dbd/.sbd/.tbd, refused with a message); not recursively.
        #[arg(required = true)]
        files: Vec<String>,
        /// Output format.
        #[arg(long, value_enum, default_value = "json")]
        format: GliderFormat,
        /// Also print every position along the segments (`"positions"`).
        #[arg(long)]
        positions: bool,
    },
}

/// Output formats of `clpt glider read`.
#[derive(Clone, Copy, ValueEnum)]
pub enum GliderFormat {
    /// `{"fixes": [...], "currents": [...], "warnings": [...]}`.
    Json,
}

/// File-name endings read from a directory.
const GLIDER_ENDINGS: [&str; 11] = [
    ".nc", ".nc4", ".cdf", ".csv", ".dba", ".dbd", ".sbd", ".tbd", ".dcd", ".scd", ".tcd",
];

/// The files to read — each file argument, and the glider files of each
/// directory argument (sorted by name) — and a warning per directory with skipped files.
fn expand(args: &[String]) -> Result<(Vec<PathBuf>, Vec<String>), String> {
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for a in args {
        let p = Path::new(a);
        let meta = std::fs::metadata(p).map_err(|e| format!("{a}: {e}"))?;
        if meta.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| format!("{a}: {e}"))?
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .filter(|f| f.is_file())
                .filter(|f| !f.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
                .collect();
            let all = files.len();
            files.retain(|f| {
                let n = f
                    .file_name()
                    .map(|n| n.to_string_lossy().to_ascii_lowercase())
                    .unwrap_or_default();
                GLIDER_ENDINGS.iter().any(|e| n.ends_with(e))
            });
            if files.is_empty() {
                return Err(format!(
                    "{a}: the directory has no glider files (by name: {})",
                    GLIDER_ENDINGS.join(", ")
                ));
            }
            if files.len() < all {
                warnings.push(format!(
                    "{a}: skipped {} files that are not glider files by name ({})",
                    all - files.len(),
                    GLIDER_ENDINGS.join(", ")
                ));
            }
            files.sort();
            out.extend(files);
        } else {
            out.push(p.to_path_buf());
        }
    }
    Ok((out, warnings))
}

/// Runs a `glider` subcommand; returns the text to print.
pub fn run(cmd: GliderCommand) -> Result<String, String> {
    match cmd {
        GliderCommand::Read {
            files,
            format: GliderFormat::Json,
            positions,
        } => {
            let (paths, mut warnings) = expand(&files)?;
            let mut loaded = Vec::with_capacity(paths.len());
            for p in &paths {
                let name = p.display().to_string();
                let bytes = std::fs::read(p).map_err(|e| format!("{name}: {e}"))?;
                loaded.push((name, bytes));
            }
            let d = clpt_glider::read_files(loaded.iter().map(|(n, b)| (n.as_str(), b.as_slice())))
                .map_err(|e| e.to_string())?;
            warnings.extend(d.warnings);
            let mut out = serde_json::json!({
                "fixes": d.fixes,
                "currents": d.currents,
                "warnings": warnings,
            });
            if positions {
                out["positions"] = serde_json::to_value(&d.positions).map_err(|e| e.to_string())?;
            }
            Ok(format!("{out}\n"))
        }
    }
}
