//! The stored values of a NetCDF file read with this crate's reader (the
//! `reader` feature): what the browser's second wasm module
//! (`crates/clpt_readers`) runs for the app's wasm, which has no NetCDF
//! reader ([`crate::outside`]).

use crate::arrays::{ArrayReader, ArrayVariable, AttrValue, StoredType};
use crate::error::OceanError;
use crate::outside::NetcdfFormat;
use netcdf_reader::{NcAttrValue, NcFile, NcType};

/// The stored values of an open NetCDF file, read hyperslab by hyperslab.
pub struct StoredValues {
    file: NcFile,
}

impl ArrayReader for StoredValues {
    fn read(&self, name: &str, start: &[u64], count: &[u64]) -> Result<Vec<f64>, String> {
        let arr = if start.is_empty() {
            crate::nc::guarded("reading a scalar", || self.file.read_variable_as_f64(name))?
        } else {
            let sel = crate::nc::selection(start, count);
            crate::nc::guarded("reading a variable", || {
                self.file.read_variable_slice_as_f64(name, &sel)
            })?
        };
        Ok(arr.iter().copied().collect())
    }
}

fn stored_type(t: &NcType) -> Option<StoredType> {
    Some(match t {
        NcType::Byte => StoredType::I8,
        NcType::UByte => StoredType::U8,
        NcType::Short => StoredType::I16,
        NcType::UShort => StoredType::U16,
        NcType::Int => StoredType::I32,
        NcType::UInt => StoredType::U32,
        NcType::Int64 => StoredType::I64,
        NcType::UInt64 => StoredType::U64,
        NcType::Float => StoredType::F32,
        NcType::Double => StoredType::F64,
        _ => return None,
    })
}

fn attr_value(v: &NcAttrValue) -> Option<AttrValue> {
    let numbers = |x: Vec<f64>, t| Some(AttrValue::Numbers(x, t));
    match v {
        NcAttrValue::Chars(s) => Some(AttrValue::Text(s.clone())),
        NcAttrValue::Strings(s) if s.len() == 1 => Some(AttrValue::Text(s[0].clone())),
        NcAttrValue::Bytes(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::I8),
        NcAttrValue::UBytes(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::U8),
        NcAttrValue::Shorts(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::I16),
        NcAttrValue::UShorts(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::U16),
        NcAttrValue::Ints(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::I32),
        NcAttrValue::UInts(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::U32),
        NcAttrValue::Int64s(x) => numbers(x.iter().map(|&v| v as f64).collect(), StoredType::I64),
        NcAttrValue::UInt64s(x) => numbers(x.iter().map(|&v| v as f64).collect(), StoredType::U64),
        NcAttrValue::Floats(x) => numbers(x.iter().map(|&v| f64::from(v)).collect(), StoredType::F32),
        NcAttrValue::Doubles(x) => numbers(x.clone(), StoredType::F64),
        NcAttrValue::Strings(_) | NcAttrValue::UserDefined { .. } => None,
    }
}

/// Opens a NetCDF-3 or NetCDF-4 file with this crate's reader, under the
/// same checks as `OceanFile::from_bytes` (signature, truncation, a classic
/// file's sizes, read budget): its format, its root group's numeric
/// variables with their numeric and text attributes, and its stored values.
pub fn open_stored(bytes: Vec<u8>) -> Result<(NetcdfFormat, Vec<ArrayVariable>, StoredValues), OceanError> {
    let (file, _) = crate::nc::open_file(bytes, NcFile::from_owner)?;
    let format = crate::nc::format_of(&file);
    let variables = file
        .variables()
        .map_err(|e| OceanError::Unreadable(crate::error::one_line(&e.to_string())))?
        .iter()
        .filter_map(|v| {
            Some(ArrayVariable {
                name: v.name.clone(),
                dims: v.dimensions.iter().map(|d| (d.name.clone(), d.size)).collect(),
                dtype: stored_type(&v.dtype)?,
                attributes: v
                    .attributes
                    .iter()
                    .filter_map(|a| Some((a.name.clone(), attr_value(&a.value)?)))
                    .collect(),
            })
        })
        .collect();
    Ok((format, variables, StoredValues { file }))
}

/// The reader the browser's second module runs, with the text wire between
/// the modules ([`crate::outside::variables_to_wire`] and back): an opener
/// for [`crate::outside::set_opener`] or `OceanFile::from_outside_with` that
/// reads natively what the browser reads (the tests compare the two).
pub fn through_wire(bytes: &[u8]) -> Result<crate::outside::OutsideDataset, String> {
    use crate::outside::{refusal, variables_from_wire, variables_to_wire};
    let (format, variables, stored) = open_stored(bytes.to_vec()).map_err(|e| refusal(&e))?;
    let (format, variables) = variables_from_wire(&variables_to_wire(format, &variables))?;
    Ok(crate::outside::OutsideDataset {
        format,
        variables,
        reader: Box::new(stored),
    })
}
