//! # clpt_glider — real glider deployments in
//!
//! Readers of the files a glider deployment comes in, from bytes in memory (the
//! browser has no filesystem), with no UI dependency:
//!
//! - IOOS glider DAC NetCDF profile files (NGDAC v2 and v3) — [`ngdac`];
//! - ERDDAP-style CSV exports of a deployment — [`erddap`];
//! - Slocum ASCII `.dba` files (`dbd2asc` output) — [`dba`]. The binary
//!   `.dbd/.sbd/.tbd` forms are recognised and refused with a message saying
//!   to convert them with `dbd2asc`.
//!
//! Each gives positions along the segments, the surfacing fixes and each
//! segment's depth-averaged current ([`Deployment`]); [`read_files`] combines
//! many files: sorted by time, duplicates across files removed, disagreements
//! reported as warnings; [`flow_error`] turns the currents into the flow
//! error against a model (`DAC − F_M`). Bad input is a [`GliderError`] whose message is one
//! line naming the file and the variable, column or line; nothing a file holds
//! makes the readers panic. How each format marks a surfacing fix is in the
//! module docs and in the project's `docs/glider-files.md`.

pub mod dba;
pub mod erddap;
pub mod error;
pub mod flow_error;
pub mod ngdac;
pub mod record;
pub mod times;

pub use error::GliderError;
pub use flow_error::{FlowError, FlowErrorSample, flow_error};
pub use record::{Current, Deployment, Position};

/// A glider file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// IOOS glider DAC NetCDF (NGDAC v2/v3).
    Ngdac,
    /// ERDDAP-style CSV.
    ErddapCsv,
    /// Slocum ASCII `.dba`.
    SlocumAscii,
}

/// File-name endings of the binary Slocum files (and their compressed forms).
const SLOCUM_BINARY: [&str; 14] = [
    ".dbd", ".sbd", ".tbd", ".ebd", ".mbd", ".nbd", ".mlg", ".dcd", ".scd", ".tcd", ".ecd", ".mcd", ".ncd", ".mcg",
];

/// Tells the format of a file from its first bytes (and, for binary Slocum files, its name).
pub fn detect_format(name: &str, bytes: &[u8]) -> Result<Format, GliderError> {
    if ngdac::looks_like_netcdf(bytes) {
        return Ok(Format::Ngdac);
    }
    let lower = name.to_ascii_lowercase();
    if [".nc", ".nc4", ".cdf", ".netcdf"].iter().any(|e| lower.ends_with(e)) {
        return Err(GliderError::file(
            name,
            format!(
                "not a NetCDF file: its {} bytes do not begin with the NetCDF (CDF) or HDF5 signature (truncated or corrupted?)",
                bytes.len()
            ),
        ));
    }
    let binary_name = SLOCUM_BINARY.iter().any(|e| lower.ends_with(e));
    if dba::looks_like_slocum(bytes) {
        return if dba::is_ascii_slocum(bytes) {
            Ok(Format::SlocumAscii)
        } else {
            Err(GliderError::file(
                name,
                "a binary Slocum file (.dbd/.sbd/.tbd): this reader takes the ASCII form; convert it with dbd2asc to a .dba file",
            ))
        };
    }
    if binary_name {
        return Err(GliderError::file(
            name,
            "a binary (or compressed) Slocum file by its name: this reader takes the ASCII form; convert it with dbd2asc to a .dba file",
        ));
    }
    if bytes.is_empty() {
        return Err(GliderError::file(name, "the file is empty"));
    }
    if std::str::from_utf8(bytes).is_ok() {
        return Ok(Format::ErddapCsv);
    }
    Err(GliderError::file(
        name,
        "not a glider file this reader knows: neither NetCDF (NGDAC), an ERDDAP CSV (UTF-8 text) nor a Slocum .dba",
    ))
}

fn read_record(name: &str, bytes: &[u8]) -> Result<record::FileRecord, GliderError> {
    match detect_format(name, bytes)? {
        Format::Ngdac => ngdac::read(name, bytes),
        Format::ErddapCsv => erddap::read(name, bytes),
        Format::SlocumAscii => dba::read(name, bytes),
    }
}

/// Reads one glider file of any known format; `name` is used in messages.
pub fn read_file(name: &str, bytes: &[u8]) -> Result<Deployment, GliderError> {
    read_files([(name, bytes)])
}

/// Reads several glider files (any mix of formats) as one deployment: the
/// records are sorted by time, records repeated across files are kept once,
/// and where files disagree at the same time the first file's record is kept
/// and a warning says so. The first unreadable file stops the reading with its error.
pub fn read_files<'a>(files: impl IntoIterator<Item = (&'a str, &'a [u8])>) -> Result<Deployment, GliderError> {
    let mut names = Vec::new();
    let mut records = Vec::new();
    for (name, bytes) in files {
        records.push(read_record(name, bytes)?);
        names.push(name);
    }
    if names.is_empty() {
        return Err(GliderError::NoFiles);
    }
    Ok(record::merge(&names, records))
}
