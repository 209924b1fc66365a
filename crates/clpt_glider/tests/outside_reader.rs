//! Glider NetCDF files read through an outside NetCDF reader (what the
//! browser build does: its second wasm module reads the file, this crate's
//! rules run on the app's side) give the same deployment, warnings and
//! refusals as read here — on every NetCDF file of tests/data (NGDAC
//! NetCDF-3 and NetCDF-4, and the made edge cases).

use clpt_ocean::outside::{OutsideDataset, set_opener};

static OPENED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// The reader the browser's second module runs, with the wire in between, counted.
fn outside(bytes: &[u8]) -> Result<OutsideDataset, String> {
    OPENED.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    clpt_ocean::stored::through_wire(bytes)
}

fn netcdf_files() -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    for dir in ["ngdac", "made"] {
        let dir = format!("{}/tests/data/{dir}", env!("CARGO_MANIFEST_DIR"));
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "nc") {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                files.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    files.sort();
    files
}

/// One test: the opener is set once for the whole process, after the files
/// were read with this crate's own reader.
#[test]
fn every_glider_netcdf_file_reads_the_same_through_the_outside_reader() {
    let files = netcdf_files();
    let read_all = || -> Vec<String> {
        files
            .iter()
            .map(|(name, bytes)| format!("{:?}", clpt_glider::read_file(name, bytes)))
            .collect()
    };
    let here = read_all();
    assert!(set_opener(Box::new(outside)));
    let there = read_all();
    assert_eq!(
        OPENED.load(std::sync::atomic::Ordering::SeqCst),
        files.len(),
        "each file went outside once"
    );
    let hdf5 = files.iter().filter(|f| clpt_ocean::outside::is_hdf5(&f.1)).count();
    assert!(
        hdf5 >= 1 && files.len() - hdf5 >= 6,
        "{hdf5} of {} files are NetCDF-4",
        files.len()
    );
    let read = here.iter().filter(|r| r.starts_with("Ok(")).count();
    assert!(read >= 8, "{read} of {} files read", files.len());
    for ((name, _), (a, b)) in files.iter().zip(here.iter().zip(&there)) {
        assert_eq!(a, b, "{name}");
    }
}
