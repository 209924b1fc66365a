//! NetCDF-4 (HDF5) files read by a reader outside this build. The browser app
//! leaves the HDF5 reader out of the wasm a first visit loads and fetches it
//! (a second wasm module, `crates/clpt_readers`) when such a file is opened
//! (docs/netcdf.md, "NetCDF-4 in the browser"). That reader gives the file's
//! root-group variables as arrays ([`crate::arrays`]) and reads their stored
//! values on demand; the checks, the CF decoding, grids and layers stay this
//! crate's, the same as for a file it reads itself.
//!
//! With the `netcdf4` feature this crate reads NetCDF-4 itself, and
//! `stored::open_stored` is the reader the second module runs.

use crate::arrays::{ArrayReader, ArrayVariable, AttrValue, StoredType};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Which NetCDF-4 data model a file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Netcdf4Format {
    /// The enhanced model (`NETCDF4`).
    Nc4,
    /// The classic model stored in HDF5 (`NETCDF4_CLASSIC`).
    Nc4Classic,
}

impl Netcdf4Format {
    /// In words, as `OceanFile::format_name` says it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Nc4 => "NetCDF-4 (HDF5)",
            Self::Nc4Classic => "NetCDF-4 classic model (HDF5)",
        }
    }
}

/// A NetCDF-4 file opened by an outside reader: its format, its root group's
/// numeric variables, and the reader of their stored values.
pub struct Netcdf4Dataset {
    /// The data model.
    pub format: Netcdf4Format,
    /// The numeric variables of the root group (text and user-defined types are left out).
    pub variables: Vec<ArrayVariable>,
    /// Reads stored values, not yet CF-decoded.
    pub reader: Box<dyn ArrayReader>,
}

/// Opens a NetCDF-4 file's bytes; the error is one line.
pub type Netcdf4Opener = dyn Fn(&[u8]) -> Result<Netcdf4Dataset, String> + Send + Sync;

static OPENER: OnceLock<Box<Netcdf4Opener>> = OnceLock::new();

/// Sets the reader of NetCDF-4 files for a build without the `netcdf4`
/// feature (once per process; false if one was set already).
pub fn set_opener(opener: Box<Netcdf4Opener>) -> bool {
    OPENER.set(opener).is_ok()
}

/// True when `bytes` hold the HDF5 signature where HDF5 looks for it (byte 0, 512, 1024, …).
pub fn is_hdf5(bytes: &[u8]) -> bool {
    bytes.windows(8).step_by(512).any(|w| w == b"\x89HDF\r\n\x1a\n")
}

/// The reader set by [`set_opener`], if any.
#[cfg_attr(feature = "netcdf4", allow(dead_code))]
pub(crate) fn opener() -> Option<&'static Netcdf4Opener> {
    OPENER.get().map(|b| b.as_ref())
}

/// An attribute on the wire: floats as their bits, so NaN and -0 survive.
#[derive(Serialize, Deserialize)]
enum WireAttr {
    Text(String),
    Numbers { dtype: String, bits: Vec<u64> },
}

#[derive(Serialize, Deserialize)]
struct WireVariable {
    name: String,
    dims: Vec<(String, u64)>,
    dtype: String,
    attributes: Vec<(String, WireAttr)>,
}

#[derive(Serialize, Deserialize)]
struct WireDataset {
    format: Netcdf4Format,
    variables: Vec<WireVariable>,
}

/// A file's format and variables as text, to pass between wasm modules
/// (JSON; numbers kept bit for bit).
pub fn variables_to_wire(format: Netcdf4Format, variables: &[ArrayVariable]) -> String {
    let wire = WireDataset {
        format,
        variables: variables
            .iter()
            .map(|v| WireVariable {
                name: v.name.clone(),
                dims: v.dims.clone(),
                dtype: v.dtype.numpy_name().to_string(),
                attributes: v
                    .attributes
                    .iter()
                    .map(|(n, a)| {
                        let a = match a {
                            AttrValue::Text(s) => WireAttr::Text(s.clone()),
                            AttrValue::Numbers(x, t) => WireAttr::Numbers {
                                dtype: t.numpy_name().to_string(),
                                bits: x.iter().map(|v| v.to_bits()).collect(),
                            },
                        };
                        (n.clone(), a)
                    })
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_string(&wire).unwrap_or_default()
}

/// The inverse of [`variables_to_wire`]; the error names what is wrong.
pub fn variables_from_wire(text: &str) -> Result<(Netcdf4Format, Vec<ArrayVariable>), String> {
    let wire: WireDataset =
        serde_json::from_str(text).map_err(|e| format!("the NetCDF-4 reader's answer is not readable: {e}"))?;
    let dtype = |name: &str, what: &str| {
        StoredType::from_numpy(name).ok_or_else(|| format!("{what}: unknown stored type {name:?}"))
    };
    let variables = wire
        .variables
        .into_iter()
        .map(|v| {
            let attributes = v
                .attributes
                .into_iter()
                .map(|(n, a)| {
                    let a = match a {
                        WireAttr::Text(s) => AttrValue::Text(s),
                        WireAttr::Numbers { dtype: t, bits } => AttrValue::Numbers(
                            bits.into_iter().map(f64::from_bits).collect(),
                            dtype(&t, &format!("attribute {}:{n}", v.name))?,
                        ),
                    };
                    Ok((n, a))
                })
                .collect::<Result<Vec<_>, String>>()?;
            Ok(ArrayVariable {
                dtype: dtype(&v.dtype, &format!("variable {}", v.name))?,
                name: v.name,
                dims: v.dims,
                attributes,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((wire.format, variables))
}
