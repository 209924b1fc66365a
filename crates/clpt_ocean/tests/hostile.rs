//! Truncated, corrupted and hostile files are refused with one line, with no
//! panic and no allocation beyond what the file can hold; a property test
//! mutates the committed files' bytes for a bounded time.
//!
//! A counting allocator records the largest single allocation of each test
//! thread; the bound is what a file of that length can decode to: 8 bytes per
//! stored byte for NetCDF-3 (f64 values of at least 1-byte types), 1100 per
//! byte for NetCDF-4 (deflate expands at most ~1032:1), at least 1 MiB. For
//! NetCDF-3 the bound is 24 bytes per byte: netcdf-reader's header parser
//! reserves its dimension/attribute/variable lists by the count in the header,
//! bounded by the bytes left (one entry per 4–28 bytes) but with entries of
//! 40–140 bytes, so a corrupt count can reserve ~10× the file's length (seen:
//! 1.39 MB for a 150 kB file).

use clpt_ocean::{Layer, LoadOptions, OceanError, OceanFile};
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::{Duration, Instant};

struct Counting;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only records the request size.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|c| c.set(c.get().max(layout.size())));
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = LARGEST.try_with(|c| c.set(c.get().max(new_size)));
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

const FILES: [(&str, &[u8]); 5] = [
    ("cmems", include_bytes!("data/cmems-like-uovo.nc")),
    ("hycom", include_bytes!("data/hycom-like-water-uv.nc")),
    ("croco", include_bytes!("data/croco_his.nc")),
    ("projected", include_bytes!("data/projected.nc")),
    ("packed_mask", include_bytes!("data/packed_mask.nc")),
];

/// The allocation a file of this content and length may need.
fn allowed_bytes(bytes: &[u8]) -> usize {
    let per_byte = if bytes.starts_with(b"CDF") { 24 } else { 1100 };
    // The bytes are copied once into the reader's own buffer, and the
    // coordinates/values held as f64: the allowance covers both.
    (bytes.len() * per_byte).max(1 << 20) + bytes.len()
}

/// Opens, inspects, loads every layer and samples; returns the first error.
/// Panics only if the crate panics (the test then fails).
fn exercise(bytes: &[u8]) -> Result<(), OceanError> {
    LARGEST.with(|c| c.set(0));
    let result = (|| {
        let f = OceanFile::from_bytes(bytes)?;
        let info = f.inspect()?;
        for layer in [Layer::Surface, Layer::DepthAverage, Layer::Depth(10.0)] {
            if let Ok(field) = f.load(&LoadOptions {
                layer,
                ..LoadOptions::default()
            }) {
                let t = info.times.first_unix_s.unwrap_or(0.0);
                let (a, b, c, d) = field.bounds_deg();
                for k in 0..20 {
                    let w = k as f64 / 19.0;
                    let _ = field.velocity(t, c + w * (d - c), a + w * (b - a));
                }
            }
        }
        Ok(())
    })();
    let largest = LARGEST.with(|c| c.get());
    assert!(
        largest <= allowed_bytes(bytes),
        "allocated {largest} bytes at once for a {}-byte file",
        bytes.len()
    );
    result
}

fn assert_refused(bytes: &[u8], needle: &str) {
    let e = exercise(bytes).expect_err("must be refused");
    let msg = e.to_string();
    assert_eq!(msg.lines().count(), 1, "one line: {msg}");
    assert!(msg.contains(needle), "{needle:?} not in {msg:?}");
}

#[test]
fn the_committed_files_pass_the_exercise() {
    for (name, bytes) in FILES {
        exercise(bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn wrong_magic_and_too_short() {
    let mut b = FILES[1].1.to_vec();
    b[0] = b'X';
    assert_refused(&b, "no NetCDF signature");
    assert_refused(b"CDF", "too short");
    assert_refused(b"", "too short");
    let mut h = FILES[0].1.to_vec();
    h[1] = b'X';
    assert_refused(&h, "no NetCDF signature");
    assert_refused(b"CDF\x03\x00\x00\x00\x00\x00\x00\x00\x00", "no NetCDF signature");
}

#[test]
fn truncated_files_are_refused() {
    for (name, bytes) in FILES {
        let step = (bytes.len() / 61).max(1);
        for cut in (0..bytes.len()).step_by(step).chain([bytes.len() - 1]) {
            match exercise(&bytes[..cut]) {
                Err(e) => assert_eq!(e.to_string().lines().count(), 1),
                Ok(()) => panic!("{name} cut at {cut} of {} was accepted", bytes.len()),
            }
        }
    }
}

/// Replaces the length of the dimension `name` in a CDF-1/2 header.
fn patch_dim(bytes: &[u8], name: &str, old: u32, new: u32) -> Vec<u8> {
    let mut pat = (name.len() as u32).to_be_bytes().to_vec();
    pat.extend_from_slice(name.as_bytes());
    pat.resize(4 + name.len().div_ceil(4) * 4, 0);
    pat.extend_from_slice(&old.to_be_bytes());
    let at = bytes
        .windows(pat.len())
        .position(|w| w == pat)
        .expect("dimension in header");
    let mut out = bytes.to_vec();
    out[at + pat.len() - 4..at + pat.len()].copy_from_slice(&new.to_be_bytes());
    out
}

#[test]
fn huge_dimension_claims_are_refused_before_allocating() {
    let hycom = FILES[1].1;
    for huge in [0x7fff_ffff, 1_000_000, 17] {
        let b = patch_dim(hycom, "lon", 16, huge);
        let e = exercise(&b).expect_err("refused");
        assert_eq!(e.to_string().lines().count(), 1);
        if huge > 1000 {
            assert!(e.to_string().contains("bytes"), "{e}");
        }
    }
    let croco = FILES[2].1;
    let b = patch_dim(croco, "xi_rho", 43, 0x4000_0000);
    assert!(exercise(&b).is_err());
}

#[test]
fn data_past_the_end_is_refused() {
    // Cut inside the data section: the header's sizes now point past the end.
    for (_, bytes) in &FILES[1..3] {
        let b = &bytes[..bytes.len() * 3 / 4];
        let e = exercise(b).expect_err("refused");
        assert!(e.to_string().contains("bytes"), "{e}");
    }
}

#[test]
fn unknown_filter_zero_length_dimension() {
    assert_refused(include_bytes!("data/zstd.nc"), "uo");
    let e = exercise(include_bytes!("data/zstd.nc")).unwrap_err().to_string();
    assert!(e.to_lowercase().contains("filter"), "{e}");
    assert_refused(include_bytes!("data/empty_time.nc"), "length 0");
}

/// Total time the mutation test may take, split over the files.
const MUTATION_BUDGET: Duration = Duration::from_secs(30);

proptest! {
    #![proptest_config(ProptestConfig { cases: 50_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_bytes_never_panic_nor_over_allocate(
        file in 0..FILES.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), any::<bool>()), 1..8),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
        let start = *START.get_or_init(Instant::now);
        if start.elapsed() > MUTATION_BUDGET {
            return Ok(());
        }
        let mut b = FILES[file].1.to_vec();
        for (at, byte, in_header) in &edits {
            // Half the edits hit the first 4 kB, where the headers and the HDF5 metadata are.
            let span = if *in_header { b.len().min(4096) } else { b.len() };
            let k = at.index(span);
            b[k] = *byte;
        }
        if let Some(c) = cut {
            b.truncate(c.index(b.len()));
        }
        if let Err(e) = exercise(&b) {
            prop_assert_eq!(e.to_string().lines().count(), 1);
        }
    }
}
