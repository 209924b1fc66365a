//! A model's variables as arrays instead of file bytes (e.g. an
//! `xarray.Dataset` from Python, possibly lazy): names, dimensions,
//! attributes and stored types are given up front, values are read on demand
//! hyperslab by hyperslab. [`crate::OceanFile::from_arrays`] applies the same
//! variable discovery, CF decoding (`_Unsigned`, `_FillValue`/`missing_value`/
//! valid range, `scale_factor`/`add_offset`), grids, layers, rotation and
//! masks as to a NetCDF file (docs/python.md).

use netcdf_reader::{NcAttrValue, NcAttribute, NcDimension, NcType, NcVariable};

/// Reads the stored values of a hyperslab `[start, start + count)` of a
/// variable, row-major, as f64 and not yet CF-decoded (a packed `int16`
/// holds its integers). For a scalar both slices are empty.
pub trait ArrayReader: Send + Sync {
    /// The values, or why they could not be read (one line).
    fn read(&self, name: &str, start: &[u64], count: &[u64]) -> Result<Vec<f64>, String>;
}

/// The type a variable's values are stored in (decides how `_FillValue` and `_Unsigned` apply).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StoredType {
    /// 8-bit signed integers.
    I8,
    /// 8-bit unsigned integers.
    U8,
    /// 16-bit signed integers.
    I16,
    /// 16-bit unsigned integers.
    U16,
    /// 32-bit signed integers.
    I32,
    /// 32-bit unsigned integers.
    U32,
    /// 64-bit signed integers.
    I64,
    /// 64-bit unsigned integers.
    U64,
    /// 32-bit floats.
    F32,
    /// 64-bit floats.
    F64,
}

impl StoredType {
    /// From a numpy dtype string (`"int16"`, `"float32"`, …); `None` for others.
    pub fn from_numpy(name: &str) -> Option<Self> {
        Some(match name {
            "int8" => Self::I8,
            "uint8" => Self::U8,
            "int16" => Self::I16,
            "uint16" => Self::U16,
            "int32" => Self::I32,
            "uint32" => Self::U32,
            "int64" => Self::I64,
            "uint64" => Self::U64,
            "float32" => Self::F32,
            "float64" => Self::F64,
            _ => return None,
        })
    }

    /// Its numpy dtype string (the inverse of [`StoredType::from_numpy`]).
    pub fn numpy_name(self) -> &'static str {
        match self {
            Self::I8 => "int8",
            Self::U8 => "uint8",
            Self::I16 => "int16",
            Self::U16 => "uint16",
            Self::I32 => "int32",
            Self::U32 => "uint32",
            Self::I64 => "int64",
            Self::U64 => "uint64",
            Self::F32 => "float32",
            Self::F64 => "float64",
        }
    }

    fn nc(self) -> NcType {
        match self {
            Self::I8 => NcType::Byte,
            Self::U8 => NcType::UByte,
            Self::I16 => NcType::Short,
            Self::U16 => NcType::UShort,
            Self::I32 => NcType::Int,
            Self::U32 => NcType::UInt,
            Self::I64 => NcType::Int64,
            Self::U64 => NcType::UInt64,
            Self::F32 => NcType::Float,
            Self::F64 => NcType::Double,
        }
    }
}

/// An attribute's value.
#[derive(Debug, Clone, PartialEq)]
pub enum AttrValue {
    /// Text.
    Text(String),
    /// Numbers, with the type they are stored in (a `float32` `scale_factor` stays `float32`).
    Numbers(Vec<f64>, StoredType),
}

/// One variable: its name, dimensions (name, length), stored type and attributes.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayVariable {
    /// The name.
    pub name: String,
    /// The dimensions, slowest first: (name, length).
    pub dims: Vec<(String, u64)>,
    /// The stored type of its values.
    pub dtype: StoredType,
    /// The attributes, in order.
    pub attributes: Vec<(String, AttrValue)>,
}

/// A model's variables and the reader of their values.
pub struct ArrayDataset {
    /// The variables (coordinates and data alike).
    pub variables: Vec<ArrayVariable>,
    /// Reads their values.
    pub reader: Box<dyn ArrayReader>,
}

/// The variables as the NetCDF layer sees them; refuses repeated names and a
/// dimension name with two lengths.
pub(crate) fn nc_variables(vars: &[ArrayVariable]) -> Result<Vec<NcVariable>, crate::OceanError> {
    let mut dims: std::collections::BTreeMap<&str, u64> = std::collections::BTreeMap::new();
    let mut names = std::collections::BTreeSet::new();
    for v in vars {
        if !names.insert(v.name.as_str()) {
            return Err(crate::OceanError::variable(&v.name, "is given twice"));
        }
        for (d, n) in &v.dims {
            if let Some(&other) = dims.get(d.as_str())
                && other != *n
            {
                return Err(crate::OceanError::variable(
                    &v.name,
                    format!("dimension {d} has length {n} here and {other} in another variable"),
                ));
            }
            dims.insert(d, *n);
        }
    }
    Ok(vars
        .iter()
        .map(|v| NcVariable {
            name: v.name.clone(),
            dimensions: v
                .dims
                .iter()
                .map(|(name, size)| NcDimension {
                    name: name.clone(),
                    size: *size,
                    is_unlimited: false,
                })
                .collect(),
            dtype: v.dtype.nc(),
            attributes: v.attributes.iter().map(|(n, a)| attribute(n, a)).collect(),
            data_offset: 0,
            _data_size: 0,
            is_record_var: false,
            record_size: 0,
        })
        .collect())
}

fn attribute(name: &str, value: &AttrValue) -> NcAttribute {
    let value = match value {
        AttrValue::Text(s) => NcAttrValue::Chars(s.clone()),
        AttrValue::Numbers(x, t) => match t {
            StoredType::I8 => NcAttrValue::Bytes(x.iter().map(|&v| v as i8).collect()),
            StoredType::U8 => NcAttrValue::UBytes(x.iter().map(|&v| v as u8).collect()),
            StoredType::I16 => NcAttrValue::Shorts(x.iter().map(|&v| v as i16).collect()),
            StoredType::U16 => NcAttrValue::UShorts(x.iter().map(|&v| v as u16).collect()),
            StoredType::I32 => NcAttrValue::Ints(x.iter().map(|&v| v as i32).collect()),
            StoredType::U32 => NcAttrValue::UInts(x.iter().map(|&v| v as u32).collect()),
            StoredType::I64 => NcAttrValue::Int64s(x.iter().map(|&v| v as i64).collect()),
            StoredType::U64 => NcAttrValue::UInt64s(x.iter().map(|&v| v as u64).collect()),
            StoredType::F32 => NcAttrValue::Floats(x.iter().map(|&v| v as f32).collect()),
            StoredType::F64 => NcAttrValue::Doubles(x.clone()),
        },
    };
    NcAttribute {
        name: name.to_string(),
        value,
    }
}

/// CF decoding of stored values, in the reader's order: `_Unsigned`, then the
/// mask (fill, missing, valid range → NaN), then `scale_factor`/`add_offset`.
pub(crate) fn decode(var: &NcVariable, values: Vec<f64>) -> Vec<f64> {
    use netcdf_reader::{masked::MaskParams, unpack::SignParams, unpack::UnpackParams};
    let mut data = ndarray::Array1::from(values).into_dyn();
    if let Some(sign) = SignParams::from_variable(var) {
        sign.apply(&mut data);
    }
    if let Some(mask) = MaskParams::from_variable(var) {
        mask.apply(&mut data);
    }
    if let Some(unpack) = UnpackParams::from_variable(var) {
        unpack.apply(&mut data);
    }
    data.into_raw_vec_and_offset().0
}
