//! # clpt_glider — real glider deployments in
//!
//! Readers of the files a glider deployment comes in, from bytes in memory (the
//! browser has no filesystem), with no UI dependency:
//!
//! - IOOS glider DAC NetCDF profile files (NGDAC v2 and v3) — [`ngdac`];
//! - ERDDAP-style CSV exports of a deployment — [`erddap`];
//! - Slocum ASCII `.dba` files (`dbd2asc` output) — [`dba`];
//! - Slocum binary files (`.sbd/.tbd/.dbd/.ebd/.mbd/.nbd`), their compressed
//!   forms (`.scd/.tcd/.dcd/.ecd/.mcd/.ncd`) and the sensor-list caches they
//!   name (`.cac/.ccc`) — [`slocum`]; each decodes to the table its `.dba`
//!   text holds ([`table`]) and is read by the same rules.
//!
//! Each gives positions along the segments, the surfacing fixes and each
//! segment's depth-averaged current ([`Deployment`]); [`read_files`] combines
//! many files: sorted by time, duplicates across files removed, disagreements
//! reported as warnings, a file that cannot be read skipped with a warning
//! naming it when others of the deployment read; [`flow_error`] turns the currents into the flow
//! error against a model (`DAC − F_M`). Bad input is a [`GliderError`] whose message is one
//! line naming the file and the variable, column or line; nothing a file holds
//! makes the readers panic. How each format marks a surfacing fix is in the
//! module docs and in the project's `docs/glider-files.md`.

// Without the `reader` feature (the browser app's first download) the parsers
// are unreachable: only format detection and the sensor caches are used, and
// the outside decoder (the second module) has the rest.
#![cfg_attr(not(feature = "reader"), allow(dead_code))]

pub mod dba;
pub mod erddap;
pub mod error;
pub mod flow_error;
pub mod ngdac;
pub mod outside;
pub mod record;
pub mod run;
pub mod slocum;
pub mod table;
pub mod times;

pub use error::GliderError;
pub use flow_error::{FlowError, FlowErrorSample, flow_error};
pub use record::{Current, Deployment, Position};
pub use slocum::SensorCache;

/// A glider file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// IOOS glider DAC NetCDF (NGDAC v2/v3).
    Ngdac,
    /// ERDDAP-style CSV.
    ErddapCsv,
    /// Slocum ASCII `.dba`.
    SlocumAscii,
    /// Slocum binary (`.sbd`, `.dbd`, `.tbd`, …), plain or LZ4-compressed.
    SlocumBinary,
    /// A Slocum sensor-list cache (`<crc>.cac`, or `.ccc` compressed).
    SensorCache,
}

/// File-name endings of the binary Slocum files (and their compressed forms).
const SLOCUM_BINARY: [&str; 14] = [
    ".dbd", ".sbd", ".tbd", ".ebd", ".mbd", ".nbd", ".mlg", ".dcd", ".scd", ".tcd", ".ecd", ".mcd", ".ncd", ".mcg",
];

/// Tells the format of a file from its first bytes (and, for binary Slocum files and caches, its name).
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
    if slocum::is_cache_name(name) {
        return Ok(Format::SensorCache);
    }
    if bytes.is_empty() {
        return Err(GliderError::file(name, "the file is empty"));
    }
    if dba::looks_like_slocum(bytes) {
        return Ok(if dba::is_ascii_slocum(bytes) {
            Format::SlocumAscii
        } else {
            Format::SlocumBinary
        });
    }
    if slocum::is_compressed_binary(bytes) {
        return Ok(Format::SlocumBinary);
    }
    if SLOCUM_BINARY.iter().any(|e| lower.ends_with(e)) {
        return Err(GliderError::file(
            name,
            "a Slocum binary file by its name, but it neither begins with the `dbd_label:` header nor decompresses to one (corrupted or truncated?)",
        ));
    }
    if std::str::from_utf8(bytes).is_ok() {
        return Ok(Format::ErddapCsv);
    }
    Err(GliderError::file(
        name,
        "not a glider file this reader knows: neither NetCDF (NGDAC), an ERDDAP CSV (UTF-8 text) nor a Slocum .dba or binary file",
    ))
}

/// One data file, decoded.
#[derive(Debug, Clone)]
enum Decoded {
    Record(record::FileRecord),
    Slocum(Box<slocum::BinaryFile>),
    /// Decoded and kept by the outside decoder ([`outside`]).
    Outside(std::sync::Arc<outside::Handle>),
}

/// One glider data file decoded by [`decode_file`], which [`merge_decoded`]
/// joins with the others of its deployment. Decoding is the costly part: a
/// reader that keeps a deployment's files open (the app) decodes each once.
#[derive(Debug, Clone)]
pub struct DecodedFile {
    name: String,
    decoded: Decoded,
}

impl DecodedFile {
    /// The file's name as it was decoded.
    pub fn name(&self) -> &str {
        &self.name
    }
}

/// Decodes one glider data file of any known format (a Slocum binary file
/// with its sensor list from `cache` or itself); `name` is used in messages.
/// With a decoder set ([`outside::set_decoder`]) the file is decoded there.
pub fn decode_file(name: &str, bytes: &[u8], cache: &SensorCache) -> Result<DecodedFile, GliderError> {
    if let Some(d) = outside::decoder() {
        let handle = d.decode(name, bytes, &cache.lists()).map_err(GliderError::Reported)?;
        return Ok(DecodedFile {
            name: name.to_string(),
            decoded: Decoded::Outside(std::sync::Arc::new(outside::Handle(handle))),
        });
    }
    decode_here(name, bytes, cache)
}

/// [`decode_file`] with this crate's readers, whatever decoder is set (what
/// [`decode_for_outside`] runs).
#[cfg(feature = "reader")]
pub(crate) fn decode_here(name: &str, bytes: &[u8], cache: &SensorCache) -> Result<DecodedFile, GliderError> {
    let decoded = match detect_format(name, bytes)? {
        Format::Ngdac => ngdac::read(name, bytes).map(Decoded::Record),
        Format::ErddapCsv => erddap::read(name, bytes).map(Decoded::Record),
        Format::SlocumAscii => dba::read(name, bytes).map(Decoded::Record),
        Format::SlocumBinary => slocum::read_binary(name, bytes, cache).map(|b| Decoded::Slocum(Box::new(b))),
        Format::SensorCache => Err(GliderError::file(name, "a sensor-list cache, not a data file")),
    }?;
    Ok(DecodedFile {
        name: name.to_string(),
        decoded,
    })
}

/// Without the `reader` feature there is no decoder here.
#[cfg(not(feature = "reader"))]
fn decode_here(name: &str, _bytes: &[u8], _cache: &SensorCache) -> Result<DecodedFile, GliderError> {
    Err(no_reader(name))
}

/// Why a build without readers cannot read a file.
#[cfg(not(feature = "reader"))]
fn no_reader(name: &str) -> GliderError {
    GliderError::file(
        name,
        "this build has no glider reader: open the file in the desktop app or the CLI",
    )
}

/// What an outside decoder runs for [`outside::Decoder::decode`]: the file
/// decoded by this crate's readers with the sensor lists given (`(crc,
/// text)`); the error is one line.
#[cfg(feature = "reader")]
pub fn decode_for_outside(name: &str, bytes: &[u8], lists: &[(String, String)]) -> Result<DecodedFile, String> {
    let mut cache = SensorCache::new();
    for (crc, text) in lists {
        cache.add_list(crc, text).map_err(|e| e.to_string())?;
    }
    decode_here(name, bytes, &cache).map_err(|e| e.to_string())
}

/// What an outside decoder runs for [`outside::Decoder::merge`], on the files it kept.
#[cfg(feature = "reader")]
pub fn merge_for_outside(files: Vec<DecodedFile>, skipped: &[String]) -> Result<Deployment, String> {
    let errors = skipped.iter().cloned().map(GliderError::Reported).collect();
    merge_here(files, errors).map_err(|e| e.to_string())
}

/// Reads one glider file of any known format; `name` is used in messages.
pub fn read_file(name: &str, bytes: &[u8]) -> Result<Deployment, GliderError> {
    read_files([(name, bytes)])
}

/// Reads several glider files (any mix of formats) as one deployment; see
/// [`read_files_with`]. Sensor-list caches among the files are used for the
/// Slocum binary files.
pub fn read_files<'a>(files: impl IntoIterator<Item = (&'a str, &'a [u8])>) -> Result<Deployment, GliderError> {
    read_files_with(files, &SensorCache::new())
}

/// Reads several glider files as one deployment, with the sensor lists of
/// `cache` and of the caches among the files: the records are sorted by time,
/// records repeated across files are kept once, and where files disagree at
/// the same time the first file's record is kept and a warning says so. The
/// Slocum binary files of one segment (flight and science, plain and
/// compressed) are merged by time into one table first. A file that cannot
/// be read is skipped with a warning naming it when other files read; when
/// none reads, the first one's error is returned.
pub fn read_files_with<'a>(
    files: impl IntoIterator<Item = (&'a str, &'a [u8])>,
    cache: &SensorCache,
) -> Result<Deployment, GliderError> {
    let files: Vec<(&str, &[u8])> = files.into_iter().collect();
    if files.is_empty() {
        return Err(GliderError::NoFiles);
    }
    let mut cache = cache.clone();
    let mut errors: Vec<GliderError> = Vec::new();
    let mut data = Vec::new();
    for (name, bytes) in files {
        if slocum::is_cache_name(name) {
            if let Err(e) = cache.add(name, bytes) {
                errors.push(e);
            }
        } else {
            data.push((name, bytes));
        }
    }
    if data.is_empty() {
        return Err(errors.into_iter().next().unwrap_or_else(|| {
            GliderError::file(
                "(caches)",
                "only sensor-list caches (.cac/.ccc): open the glider's data files with them",
            )
        }));
    }
    let mut decoded = Vec::new();
    for (name, bytes) in data {
        match decode_file(name, bytes, &cache) {
            Ok(d) => decoded.push(d),
            Err(e) => errors.push(e),
        }
    }
    merge_decoded(decoded, errors)
}

/// Joins decoded files into one deployment as [`read_files_with`] does;
/// `errors` are the files that could not be decoded: skipped with a warning
/// naming each when others read, the first one returned when none does.
/// Files decoded outside ([`outside`]) are joined there.
pub fn merge_decoded(files: Vec<DecodedFile>, errors: Vec<GliderError>) -> Result<Deployment, GliderError> {
    let outside: Vec<u32> = files
        .iter()
        .filter_map(|f| match &f.decoded {
            Decoded::Outside(h) => Some(h.0),
            _ => None,
        })
        .collect();
    if outside.is_empty() {
        return merge_here(files, errors);
    }
    let decoder = outside::decoder()
        .filter(|_| outside.len() == files.len())
        .ok_or_else(|| GliderError::Reported("files decoded by two different readers cannot be joined".to_string()))?;
    let skipped: Vec<String> = errors.iter().map(ToString::to_string).collect();
    decoder.merge(&outside, &skipped).map_err(GliderError::Reported)
}

/// [`merge_decoded`] with this crate's readers (what [`merge_for_outside`] runs).
#[cfg(feature = "reader")]
pub(crate) fn merge_here(files: Vec<DecodedFile>, mut errors: Vec<GliderError>) -> Result<Deployment, GliderError> {
    let (mut names, mut records) = (Vec::new(), Vec::new());
    let mut binary = Vec::new();
    for DecodedFile { name, decoded } in files {
        match decoded {
            Decoded::Record(r) => {
                names.push(name);
                records.push(r);
            }
            Decoded::Slocum(b) => binary.push((name, *b)),
            Decoded::Outside(_) => {
                errors.push(GliderError::file(&name, "decoded by another reader"));
            }
        }
    }
    for segment in slocum::segments(binary) {
        let joined = segment.file_names();
        let mut warnings = segment.warnings();
        let result = if segment.science_only() {
            warnings.push(format!(
                "segment {} has only science files: no fixes or currents (they are in its flight file, .sbd or .dbd)",
                segment.name
            ));
            Ok(record::FileRecord::default())
        } else {
            dba::records(&joined, &segment.table(), true)
        };
        match result {
            Ok(mut r) => {
                r.warnings.extend(warnings);
                names.push(joined);
                records.push(r);
            }
            Err(e) => errors.push(e),
        }
    }
    if records.is_empty() {
        return Err(errors.into_iter().next().unwrap_or(GliderError::NoFiles));
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut d = record::merge(&names, records);
    d.warnings.extend(errors.into_iter().map(|e| format!("skipped {e}")));
    Ok(d)
}

/// Without the `reader` feature there is no merging here (only of files decoded outside).
#[cfg(not(feature = "reader"))]
fn merge_here(files: Vec<DecodedFile>, errors: Vec<GliderError>) -> Result<Deployment, GliderError> {
    let first = files.first().map_or("(no files)", |f| f.name.as_str());
    Err(errors.into_iter().next().unwrap_or_else(|| no_reader(first)))
}
