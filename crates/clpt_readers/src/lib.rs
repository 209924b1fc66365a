//! The open NetCDF files of the browser's second wasm module (the bin's
//! exports call these): opened from bytes under a handle, read hyperslab by
//! hyperslab as stored values, closed when the app's file is dropped. The
//! answers are what `clpt_ocean::outside` takes on the other side.

use clpt_ocean::ArrayReader;
use clpt_ocean::outside::{refusal, variables_to_wire};
use clpt_ocean::stored::{StoredValues, open_stored};
use std::cell::RefCell;
use std::collections::HashMap;

thread_local! {
    static OPEN: RefCell<(u32, HashMap<u32, StoredValues>)> = RefCell::new((0, HashMap::new()));
}

/// Opens a NetCDF-3 or NetCDF-4 file: its handle, a space and its variables'
/// wire form (`clpt_ocean::outside::variables_to_wire`), or why not (one line).
pub fn open(bytes: Vec<u8>) -> Result<String, String> {
    let (format, variables, stored) = open_stored(bytes).map_err(|e| refusal(&e))?;
    let wire = variables_to_wire(format, &variables);
    let handle = OPEN.with(|o| {
        let mut o = o.borrow_mut();
        o.0 = o.0.wrapping_add(1);
        let h = o.0;
        o.1.insert(h, stored);
        h
    });
    Ok(format!("{handle} {wire}"))
}

/// The stored values of `[start, start + count)` of a variable of an open file.
pub fn read(handle: u32, name: &str, start: &[u64], count: &[u64]) -> Result<Vec<f64>, String> {
    OPEN.with(|o| {
        let o = o.borrow();
        let file =
            o.1.get(&handle)
                .ok_or_else(|| format!("file {handle} is not open in the readers module"))?;
        file.read(name, start, count)
    })
}

/// Forgets an open file (its bytes are freed).
pub fn close(handle: u32) {
    OPEN.with(|o| o.borrow_mut().1.remove(&handle));
}

/// How many files are open.
pub fn open_count() -> usize {
    OPEN.with(|o| o.borrow().1.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CMEMS: &[u8] = include_bytes!("../../clpt_ocean/tests/data/cmems-like-uovo.nc");

    #[test]
    fn a_file_opens_reads_and_closes_by_its_handle() {
        let answer = open(CMEMS.to_vec()).unwrap();
        let (handle, dataset) = answer.split_once(' ').unwrap();
        let handle: u32 = handle.parse().unwrap();
        let (_, vars) = clpt_ocean::outside::variables_from_wire(dataset).unwrap();
        let uo = vars.iter().find(|v| v.name == "uo").unwrap();
        let count: Vec<u64> = uo.dims.iter().map(|d| d.1.min(2)).collect();
        let start = vec![0; count.len()];
        let values = read(handle, "uo", &start, &count).unwrap();
        assert_eq!(values.len() as u64, count.iter().product::<u64>());
        // Stored values: packed int16, not scaled.
        assert!(
            values.iter().all(|v| v.fract() == 0.0 && v.abs() <= 32767.0),
            "{values:?}"
        );
        let before = open_count();
        close(handle);
        assert_eq!(open_count(), before - 1);
        assert!(read(handle, "uo", &start, &count).unwrap_err().contains("is not open"));
    }

    #[test]
    fn a_classic_file_opens_and_garbage_is_refused_by_name() {
        let classic = include_bytes!("../../clpt_ocean/tests/data/two_pairs.nc");
        let answer = open(classic.to_vec()).unwrap();
        let (handle, dataset) = answer.split_once(' ').unwrap();
        let (format, vars) = clpt_ocean::outside::variables_from_wire(dataset).unwrap();
        assert_eq!(format, clpt_ocean::outside::NetcdfFormat::Classic);
        assert!(!vars.is_empty());
        close(handle.parse().unwrap());
        // Refusals are the reason alone: the app's side says "not a readable NetCDF file" once.
        let cut = open(classic[..classic.len() * 3 / 4].to_vec()).unwrap_err();
        assert!(cut.starts_with("variable ") && cut.contains("truncated"), "{cut}");
        assert!(open(b"\x89HDF\r\n\x1a\nnot really".to_vec()).is_err());
        assert!(open(Vec::new()).unwrap_err().starts_with("0 bytes is too short"));
    }
}
