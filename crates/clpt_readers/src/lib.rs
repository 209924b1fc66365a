//! The file readers of the browser's second wasm module (the bin's exports
//! call these). NetCDF files: opened from bytes under a handle, read
//! hyperslab by hyperslab as stored values, closed when the app's file is
//! dropped; the answers are what `clpt_ocean::outside` takes on the other
//! side. Glider files: decoded under a handle, joined by handle into a
//! deployment (JSON), forgotten when the app drops them
//! (`clpt_glider::outside`).

use clpt_ocean::ArrayReader;
use clpt_ocean::outside::{refusal, variables_to_wire};
use clpt_ocean::stored::{StoredValues, open_stored};
use std::cell::RefCell;
use std::collections::HashMap;

thread_local! {
    static OPEN: RefCell<(u32, HashMap<u32, StoredValues>)> = RefCell::new((0, HashMap::new()));
    static GLIDER: RefCell<(u32, HashMap<u32, clpt_glider::DecodedFile>)> = RefCell::new((0, HashMap::new()));
}

/// Decodes a glider data file with the sensor lists given (`(crc, text)`):
/// its handle, or why not (one line naming the file).
pub fn glider_decode(name: &str, bytes: &[u8], lists: &[(String, String)]) -> Result<u32, String> {
    let decoded = clpt_glider::decode_for_outside(name, bytes, lists)?;
    Ok(GLIDER.with(|g| {
        let mut g = g.borrow_mut();
        g.0 = g.0.wrapping_add(1);
        let h = g.0;
        g.1.insert(h, decoded);
        h
    }))
}

/// Joins decoded glider files (`skipped`: the files that could not be
/// decoded, one line each) into a deployment, as JSON; or why not.
pub fn glider_merge(handles: &[u32], skipped: &[String]) -> Result<String, String> {
    let files = GLIDER.with(|g| {
        let g = g.borrow();
        handles
            .iter()
            .map(|h| {
                g.1.get(h)
                    .cloned()
                    .ok_or_else(|| format!("glider file {h} is not open in the readers module"))
            })
            .collect::<Result<Vec<_>, String>>()
    })?;
    let deployment = clpt_glider::merge_for_outside(files, skipped)?;
    serde_json::to_string(&deployment).map_err(|e| format!("the deployment could not be written: {e}"))
}

/// Forgets a decoded glider file.
pub fn glider_close(handle: u32) {
    GLIDER.with(|g| g.borrow_mut().1.remove(&handle));
}

/// How many glider files are kept.
pub fn glider_count() -> usize {
    GLIDER.with(|g| g.borrow().1.len())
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
    fn glider_files_decode_join_and_close_by_their_handles() {
        let dba = include_bytes!("../../clpt_glider/tests/data/text/unit_541-2026-335-0-0.dba");
        let h = glider_decode("unit_541-2026-335-0-0.dba", dba, &[]).unwrap();
        let json = glider_merge(&[h], &["empty.sbd: the file is empty".to_string()]).unwrap();
        let here = clpt_glider::read_file("unit_541-2026-335-0-0.dba", dba).unwrap();
        let mut there: clpt_glider::Deployment = serde_json::from_str(&json).unwrap();
        assert_eq!(
            there.warnings.pop().as_deref(),
            Some("skipped empty.sbd: the file is empty")
        );
        assert_eq!(there, here);
        assert!(
            glider_decode("empty.sbd", &[], &[])
                .unwrap_err()
                .starts_with("empty.sbd: ")
        );
        let before = glider_count();
        glider_close(h);
        assert_eq!(glider_count(), before - 1);
        assert!(glider_merge(&[h], &[]).unwrap_err().contains("is not open"));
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
