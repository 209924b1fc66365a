//! A guarded wrapper of `netcdf-reader`: opens from bytes in memory, and reads
//! variables and hyperslabs only after checking their sizes against what the
//! file can hold, so a hostile header cannot make it allocate without bound.
//! Reader panics are caught where the platform unwinds (native); see
//! docs/netcdf.md, "Hostile files". Without the `reader` feature every file
//! is read by the reader given to [`crate::outside::set_opener`].

use crate::error::{OceanError, one_line};
use netcdf_reader::NcVariable;
#[cfg(feature = "reader")]
use netcdf_reader::{NcFile, NcFormat, NcOpenOptions, NcSliceInfo, NcSliceInfoElem};
#[cfg(feature = "reader")]
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Largest decoded read of one call, bytes (values as f64), whatever the file.
#[cfg(target_pointer_width = "64")]
const HARD_READ_CAP_BYTES: u64 = 8 << 30;
#[cfg(not(target_pointer_width = "64"))]
const HARD_READ_CAP_BYTES: u64 = 1 << 30;
/// Deflate's largest expansion is about 1032:1; a compressed NetCDF-4 file
/// cannot hold more decoded bytes than this many times its length (plus
/// chunks never written, which are bounded by the same budget here).
const NC4_EXPANSION: u64 = 1100;

/// An open NetCDF file (or a model's arrays) and the budget of its reads.
pub struct Nc {
    backend: Backend,
    byte_len: u64,
    read_budget_bytes: u64,
}

/// Where the values come from.
enum Backend {
    /// The bytes of a NetCDF file.
    #[cfg(feature = "reader")]
    File(NcFile),
    /// Arrays read on demand ([`crate::arrays`]).
    Arrays {
        variables: Vec<NcVariable>,
        reader: Box<dyn crate::arrays::ArrayReader>,
        /// The format, in words.
        format: &'static str,
    },
}

/// The reader's selection of `[start, start + count)` per dimension.
#[cfg(feature = "reader")]
pub(crate) fn selection(start: &[u64], count: &[u64]) -> NcSliceInfo {
    NcSliceInfo {
        selections: start
            .iter()
            .zip(count)
            .map(|(&s, &c)| NcSliceInfoElem::Slice {
                start: s,
                end: s.saturating_add(c),
                step: 1,
            })
            .collect(),
    }
}

/// Runs a reader call, turning a panic into an error (native only: the web
/// build aborts on panic, so there the size checks are what protects).
#[cfg(feature = "reader")]
pub(crate) fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, netcdf_reader::Error>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(one_line(&e.to_string())),
        Err(_) => Err(format!("the NetCDF reader failed while {what} (a malformed file)")),
    }
}

impl Nc {
    /// Opens the bytes of a NetCDF-3 (CDF-1, CDF-2, CDF-5) or NetCDF-4/HDF5
    /// file, with the reader set by [`crate::outside::set_opener`] if one is
    /// (a build without the `reader` feature has no other).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, OceanError> {
        if let Some(opener) = crate::outside::opener() {
            return Self::from_outside_with(bytes, opener);
        }
        #[cfg(not(feature = "reader"))]
        {
            Err(OceanError::Unreadable(
                "this build has no NetCDF reader: open the file in the desktop app or the CLI".into(),
            ))
        }
        #[cfg(feature = "reader")]
        {
            let (file, is_nc4) = open_file(bytes, NcFile::from_bytes_with_options)?;
            Ok(Self {
                backend: Backend::File(file),
                byte_len: bytes.len() as u64,
                read_budget_bytes: read_budget_bytes(bytes.len() as u64, is_nc4),
            })
        }
    }

    /// Opens a NetCDF file through an outside reader ([`crate::outside`]),
    /// after the same signature and truncation checks, with the same read
    /// budget (the outside reader checks a classic file's sizes).
    pub fn from_outside_with(
        bytes: &[u8],
        opener: impl Fn(&[u8]) -> Result<crate::outside::OutsideDataset, String>,
    ) -> Result<Self, OceanError> {
        let is_nc4 = check_signature(bytes)?;
        let ds = opener(bytes).map_err(|e| OceanError::Unreadable(one_line(&e)))?;
        Ok(Self {
            backend: Backend::Arrays {
                variables: crate::arrays::nc_variables(&ds.variables)?,
                reader: ds.reader,
                format: ds.format.name(),
            },
            byte_len: bytes.len() as u64,
            read_budget_bytes: read_budget_bytes(bytes.len() as u64, is_nc4),
        })
    }

    /// A model's arrays ([`crate::arrays::ArrayDataset`]); reads are bounded only by the hard cap.
    pub fn from_arrays(ds: crate::arrays::ArrayDataset) -> Result<Self, OceanError> {
        let variables = crate::arrays::nc_variables(&ds.variables)?;
        Ok(Self {
            backend: Backend::Arrays {
                variables,
                reader: ds.reader,
                format: "arrays (e.g. an xarray Dataset)",
            },
            byte_len: HARD_READ_CAP_BYTES,
            read_budget_bytes: HARD_READ_CAP_BYTES,
        })
    }

    /// The file's format, in words.
    pub fn format_name(&self) -> &'static str {
        match &self.backend {
            #[cfg(feature = "reader")]
            Backend::File(file) => format_of(file).name(),
            Backend::Arrays { format, .. } => format,
        }
    }

    /// The variables of the root group (none for an unreadable group table).
    pub fn variables(&self) -> &[NcVariable] {
        match &self.backend {
            #[cfg(feature = "reader")]
            Backend::File(file) => file.variables().unwrap_or(&[]),
            Backend::Arrays { variables, .. } => variables,
        }
    }

    /// A variable of the root group.
    pub fn variable(&self, name: &str) -> Option<&NcVariable> {
        self.variables().iter().find(|v| v.name == name)
    }

    /// Reads a hyperslab `[start, start + count)` per dimension as f64, with
    /// `_FillValue`/`missing_value`/valid range → NaN, then
    /// `scale_factor`/`add_offset` applied (the CF order); values in
    /// row-major order of the selection.
    pub fn read_slice(&self, name: &str, start: &[u64], count: &[u64]) -> Result<Vec<f64>, OceanError> {
        let var = self
            .variable(name)
            .ok_or_else(|| OceanError::variable(name, "is not in the file"))?;
        let shape = var.shape();
        if start.len() != shape.len() || count.len() != shape.len() {
            return Err(OceanError::variable(
                name,
                format!("has {} dimensions, {} were selected", shape.len(), start.len()),
            ));
        }
        let mut n: u64 = 1;
        for ((&s, &c), &d) in start.iter().zip(count).zip(&shape) {
            if s.checked_add(c).is_none_or(|e| e > d) {
                return Err(OceanError::variable(
                    name,
                    format!(
                        "selection [{s}, {}) is outside its dimension of {d}",
                        s.saturating_add(c)
                    ),
                ));
            }
            n = n.saturating_mul(c);
        }
        self.check_budget(name, n)?;
        if n == 0 {
            return Ok(Vec::new());
        }
        match &self.backend {
            #[cfg(feature = "reader")]
            Backend::File(file) => read_file_slice(file, name, start, count, n),
            Backend::Arrays { reader, .. } => read_arrays(reader.as_ref(), var, start, count, n),
        }
    }

    /// Reads a whole variable (as [`Nc::read_slice`]).
    pub fn read_all(&self, name: &str) -> Result<Vec<f64>, OceanError> {
        let var = self
            .variable(name)
            .ok_or_else(|| OceanError::variable(name, "is not in the file"))?;
        let shape = var.shape();
        if shape.is_empty() {
            // A scalar: the reader takes no selection for it.
            return match &self.backend {
                #[cfg(feature = "reader")]
                Backend::File(file) => guarded("reading a scalar", || file.read_variable_unpacked_masked(name))
                    .map(|arr| arr.iter().copied().take(1).collect())
                    .map_err(|e| OceanError::variable(name, e)),
                Backend::Arrays { reader, .. } => read_arrays(reader.as_ref(), var, &[], &[], 1),
            };
        }
        let start = vec![0; shape.len()];
        self.read_slice(name, &start, &shape)
    }

    /// Reads a whole variable's stored values as f64, not CF-decoded (no mask, no scaling).
    pub fn read_all_stored(&self, name: &str) -> Result<Vec<f64>, OceanError> {
        let var = self
            .variable(name)
            .ok_or_else(|| OceanError::variable(name, "is not in the file"))?;
        let shape = var.shape();
        let n = shape
            .iter()
            .try_fold(1u64, |a, &d| a.checked_mul(d))
            .unwrap_or(u64::MAX);
        self.check_budget(name, n)?;
        let arr = match &self.backend {
            #[cfg(feature = "reader")]
            Backend::File(file) => guarded("reading a variable", || file.read_variable_as_f64(name))
                .map_err(|e| OceanError::variable(name, e))?
                .iter()
                .copied()
                .collect(),
            Backend::Arrays { reader, .. } => {
                let start = vec![0; shape.len()];
                reader
                    .read(name, &start, &shape)
                    .map_err(|e| OceanError::variable(name, e))?
            }
        };
        if arr.len() as u64 != n {
            return Err(OceanError::variable(
                name,
                format!("the reader returned {} values for {n}", arr.len()),
            ));
        }
        Ok(arr)
    }

    /// Refuses a read of `n` values beyond what this file can hold.
    fn check_budget(&self, name: &str, n: u64) -> Result<(), OceanError> {
        let bytes = n.saturating_mul(8);
        if bytes > self.read_budget_bytes {
            return Err(OceanError::variable(
                name,
                format!(
                    "a read of {n} values ({bytes} bytes as f64) is more than this {}-byte file can hold",
                    self.byte_len
                ),
            ));
        }
        Ok(())
    }
}

/// A hyperslab of `n` values read by this crate's reader, CF-decoded by it.
#[cfg(feature = "reader")]
fn read_file_slice(file: &NcFile, name: &str, start: &[u64], count: &[u64], n: u64) -> Result<Vec<f64>, OceanError> {
    let sel = selection(start, count);
    let arr = guarded("reading a variable", || {
        file.read_variable_slice_unpacked_masked(name, &sel)
    })
    .map_err(|e| OceanError::variable(name, e))?;
    if arr.len() as u64 != n {
        return Err(OceanError::variable(
            name,
            format!("the reader returned {} values for a selection of {n}", arr.len()),
        ));
    }
    Ok(arr.iter().copied().collect())
}

/// A hyperslab of `n` values from a model's arrays, CF-decoded as a file's would be.
fn read_arrays(
    reader: &dyn crate::arrays::ArrayReader,
    var: &NcVariable,
    start: &[u64],
    count: &[u64],
    n: u64,
) -> Result<Vec<f64>, OceanError> {
    let raw = reader
        .read(&var.name, start, count)
        .map_err(|e| OceanError::variable(&var.name, e))?;
    if raw.len() as u64 != n {
        return Err(OceanError::variable(
            &var.name,
            format!("the arrays gave {} values for a selection of {n}", raw.len()),
        ));
    }
    Ok(crate::arrays::decode(var, raw))
}

/// Checks a file's signature (and, for HDF5, its length); returns whether it
/// is NetCDF-4.
fn check_signature(bytes: &[u8]) -> Result<bool, OceanError> {
    let byte_len = bytes.len() as u64;
    if byte_len < 8 {
        return Err(OceanError::Unreadable(format!(
            "{byte_len} bytes is too short for a NetCDF header"
        )));
    }
    if !crate::outside::is_netcdf(bytes) {
        return Err(OceanError::Unreadable(
            "no NetCDF signature (CDF\\001, CDF\\002, CDF\\005 or the HDF5 signature)".into(),
        ));
    }
    let is_nc4 = !crate::outside::is_netcdf3(bytes);
    if is_nc4 {
        check_hdf5_eof(bytes)?;
    }
    Ok(is_nc4)
}

/// Opens a file with this crate's reader (`open` gets the bytes and the
/// options bounding its reads) after the checks of [`check_signature`], and
/// checks a classic file's sizes; the file and whether it is NetCDF-4.
#[cfg(feature = "reader")]
pub(crate) fn open_file<B: AsRef<[u8]>>(
    bytes: B,
    open: impl FnOnce(B, NcOpenOptions) -> Result<NcFile, netcdf_reader::Error>,
) -> Result<(NcFile, bool), OceanError> {
    let byte_len = bytes.as_ref().len() as u64;
    let is_nc4 = check_signature(bytes.as_ref())?;
    let options = open_options(read_budget_bytes(byte_len, is_nc4));
    let file = guarded("opening the file", || open(bytes, options)).map_err(OceanError::Unreadable)?;
    if !is_nc4 {
        check_classic_sizes(&file, byte_len)?;
    }
    Ok((file, is_nc4))
}

/// The format of a file this crate's reader opened.
#[cfg(feature = "reader")]
pub(crate) fn format_of(file: &NcFile) -> crate::outside::NetcdfFormat {
    use crate::outside::NetcdfFormat as F;
    match file.format() {
        NcFormat::Classic => F::Classic,
        NcFormat::Offset64 => F::Offset64,
        NcFormat::Cdf5 => F::Cdf5,
        NcFormat::Nc4 => F::Nc4,
        NcFormat::Nc4Classic => F::Nc4Classic,
    }
}

/// The reader's options: its NetCDF-4 reads bounded by the file's budget
/// (a classic file is bounded by its own size, checked here).
#[cfg(feature = "reader")]
fn open_options(budget_bytes: u64) -> NcOpenOptions {
    let budget = usize::try_from(budget_bytes).unwrap_or(usize::MAX);
    NcOpenOptions {
        max_read_bytes: budget,
        max_chunk_bytes: budget.min(NcOpenOptions::default().max_chunk_bytes),
        ..NcOpenOptions::default()
    }
}

/// In a classic file every variable's data lies uncompressed in the file:
/// refuse a header whose variables claim more bytes than there are.
#[cfg(feature = "reader")]
fn check_classic_sizes(file: &NcFile, byte_len: u64) -> Result<(), OceanError> {
    let variables = file.variables().unwrap_or(&[]);
    // Records: the record dimension's length (the header's record count).
    let numrecs = variables
        .iter()
        .find(|v| v.is_record_var)
        .and_then(|v| v.dimensions.first())
        .map_or(0, |d| d.size);
    for v in variables {
        let elems = elements(v).ok_or_else(|| {
            OceanError::Unreadable(format!("variable {}: its dimensions overflow a 64-bit count", v.name))
        })?;
        let size = v.dtype.size().unwrap_or(1) as u64;
        let end = if v.is_record_var {
            let last = numrecs.saturating_sub(1).saturating_mul(v.record_size);
            v.data_offset.saturating_add(last).saturating_add(v.record_size)
        } else {
            v.data_offset.saturating_add(elems.saturating_mul(size))
        };
        if elems > 0 && end > byte_len {
            return Err(OceanError::Unreadable(format!(
                "variable {} claims data up to byte {end} but the file has {} bytes (truncated or corrupt)",
                v.name, byte_len
            )));
        }
    }
    Ok(())
}

/// The most a file of `byte_len` bytes can decode to, bytes (as f64).
fn read_budget_bytes(byte_len: u64, is_nc4: bool) -> u64 {
    let factor = if is_nc4 { NC4_EXPANSION } else { 8 };
    byte_len.saturating_mul(factor).clamp(1 << 20, HARD_READ_CAP_BYTES)
}

/// Refuses an HDF5 file shorter than the end-of-file address its superblock
/// records (a truncated download), as the HDF5 library does.
fn check_hdf5_eof(bytes: &[u8]) -> Result<(), OceanError> {
    const SIG: &[u8; 8] = b"\x89HDF\r\n\x1a\n";
    let Some(base) = (0..bytes.len()).step_by(512).find(|&o| bytes[o..].starts_with(SIG)) else {
        return Ok(());
    };
    let sb = &bytes[base..];
    let read = |at: usize, n: usize| -> Option<u64> {
        let b = sb.get(at..at + n)?;
        Some(b.iter().rev().fold(0u64, |a, &x| (a << 8) | u64::from(x)))
    };
    let version = sb.get(8).copied().unwrap_or(0);
    // (offset of the size-of-offsets byte, offset of the end-of-file address within
    // the address fields, in units of the offset size, and where those fields start).
    let eof = match version {
        0 | 1 => {
            let os = usize::from(sb.get(13).copied().unwrap_or(8));
            let start = if version == 0 { 24 } else { 28 };
            (os == 4 || os == 8).then(|| read(start + 2 * os, os)).flatten()
        }
        2 | 3 => {
            let os = usize::from(sb.get(9).copied().unwrap_or(8));
            (os == 4 || os == 8).then(|| read(12 + 2 * os, os)).flatten()
        }
        _ => None,
    };
    match eof {
        Some(e) if e != u64::MAX && e > (bytes.len() - base) as u64 => Err(OceanError::Unreadable(format!(
            "the HDF5 superblock says the file is {e} bytes long but it has {} (truncated)",
            bytes.len() - base
        ))),
        _ => Ok(()),
    }
}

/// The number of values of a variable, `None` on overflow.
pub fn elements(v: &NcVariable) -> Option<u64> {
    v.dimensions.iter().try_fold(1u64, |a, d| a.checked_mul(d.size))
}

/// A text attribute of a variable.
pub fn attr_str(v: &NcVariable, name: &str) -> Option<String> {
    v.attribute(name)
        .and_then(|a| a.value.as_string())
        .map(|s| s.trim().to_string())
}

/// A numeric attribute of a variable (its first value).
pub fn attr_f64(v: &NcVariable, name: &str) -> Option<f64> {
    v.attribute(name).and_then(|a| a.value.as_f64())
}
