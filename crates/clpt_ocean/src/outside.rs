//! NetCDF files (NetCDF-3 and NetCDF-4/HDF5) read by a reader outside this
//! build. The browser app leaves the NetCDF reader out of the wasm a first
//! visit loads and fetches it (a second wasm module, `crates/clpt_readers`)
//! when such a file is opened (docs/netcdf.md, "NetCDF in the browser"). That
//! reader gives the file's root-group variables as arrays ([`crate::arrays`])
//! and reads their stored values on demand; the checks, the CF decoding,
//! grids and layers stay this crate's, the same as for a file it reads itself.
//!
//! With the `reader` feature this crate reads NetCDF itself, and
//! `stored::open_stored` is the reader the second module runs.

use crate::arrays::{ArrayReader, ArrayVariable, AttrValue, StoredType};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Which NetCDF format a file has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NetcdfFormat {
    /// NetCDF-3 classic (`CDF\001`).
    Classic,
    /// NetCDF-3 64-bit offset (`CDF\002`).
    Offset64,
    /// NetCDF-3 64-bit data (`CDF\005`).
    Cdf5,
    /// NetCDF-4's enhanced model (`NETCDF4`, HDF5).
    Nc4,
    /// NetCDF-4's classic model stored in HDF5 (`NETCDF4_CLASSIC`).
    Nc4Classic,
}

impl NetcdfFormat {
    /// In words, as `OceanFile::format_name` says it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Classic => "NetCDF-3 classic (CDF-1)",
            Self::Offset64 => "NetCDF-3 64-bit offset (CDF-2)",
            Self::Cdf5 => "NetCDF-3 64-bit data (CDF-5)",
            Self::Nc4 => "NetCDF-4 (HDF5)",
            Self::Nc4Classic => "NetCDF-4 classic model (HDF5)",
        }
    }
}

/// A NetCDF file opened by an outside reader: its format, its root group's
/// numeric variables, and the reader of their stored values.
pub struct OutsideDataset {
    /// The format.
    pub format: NetcdfFormat,
    /// The numeric variables of the root group (text and user-defined types are left out).
    pub variables: Vec<ArrayVariable>,
    /// Reads stored values, not yet CF-decoded.
    pub reader: Box<dyn ArrayReader>,
}

/// Opens a NetCDF file's bytes; the error is one line.
pub type Opener = dyn Fn(&[u8]) -> Result<OutsideDataset, String> + Send + Sync;

static OPENER: OnceLock<Box<Opener>> = OnceLock::new();

/// Sets the reader of NetCDF files, used from then on instead of this
/// crate's own (which a build without the `reader` feature lacks); once per
/// process, false if one was set already.
pub fn set_opener(opener: Box<Opener>) -> bool {
    OPENER.set(opener).is_ok()
}

/// True when `bytes` hold the HDF5 signature where HDF5 looks for it (byte 0, 512, 1024, …).
pub fn is_hdf5(bytes: &[u8]) -> bool {
    bytes.windows(8).step_by(512).any(|w| w == b"\x89HDF\r\n\x1a\n")
}

/// What an outside reader says of a file it refused: the reason itself for
/// an unreadable file (the opening side says "not a readable NetCDF file"
/// once), the whole message otherwise.
pub fn refusal(e: &crate::OceanError) -> String {
    match e {
        crate::OceanError::Unreadable(why) => why.clone(),
        other => other.to_string(),
    }
}

/// True when `bytes` begin with a NetCDF-3 signature (`CDF` and 1, 2 or 5).
pub fn is_netcdf3(bytes: &[u8]) -> bool {
    [b"CDF\x01", b"CDF\x02", b"CDF\x05"]
        .iter()
        .any(|m| bytes.starts_with(*m))
}

/// True when `bytes` are a NetCDF file by their signature (NetCDF-3 or HDF5).
pub fn is_netcdf(bytes: &[u8]) -> bool {
    is_netcdf3(bytes) || is_hdf5(bytes)
}

/// The reader set by [`set_opener`], if any.
pub(crate) fn opener() -> Option<&'static Opener> {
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
    format: NetcdfFormat,
    variables: Vec<WireVariable>,
}

/// A file's format and variables as text, to pass between wasm modules
/// (JSON; numbers kept bit for bit).
pub fn variables_to_wire(format: NetcdfFormat, variables: &[ArrayVariable]) -> String {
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
pub fn variables_from_wire(text: &str) -> Result<(NetcdfFormat, Vec<ArrayVariable>), String> {
    let wire: WireDataset =
        serde_json::from_str(text).map_err(|e| format!("the NetCDF reader's answer is not readable: {e}"))?;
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
