//! Reader benchmarks (`cargo bench -p clpt_ocean`):
//! - open, subset and project a ~20 MB NetCDF-4 file (packed int16, deflate +
//!   shuffle, 72 hourly times × 6 depths × 220 × 260 nodes) that
//!   `scripts/make_bench_file.py` writes into the target directory on the
//!   first run (it needs python3 with netCDF4; the file is not committed);
//! - a 48 h run at 30 s on the Copernicus-like test file projected onto the
//!   scenario's local frame (a gridded real-layout field with land, and the
//!   1:10m coastline), and a Monte Carlo of 100 members on it.

use clpt_engine::Scenario;
use clpt_engine::base::geom::GeoOrigin;
use clpt_engine::flows::flow::OutsidePolicy;
use clpt_engine::simulation::simulate::simulate_prepared;
use clpt_ocean::{Layer, LoadOptions, LonLatBox, OceanFile, resolve, to_gridded};
use std::path::PathBuf;
use std::sync::OnceLock;

fn main() {
    divan::main();
}

/// 2026-12-01T00:00:00Z.
const T0_UNIX_S: f64 = 1_796_083_200.0;
const ORIGIN: GeoOrigin = GeoOrigin {
    lat_deg: 33.3,
    lon_deg: -78.6,
};

/// The bytes of the ~20 MB file, written on first use.
fn big_file() -> Option<&'static [u8]> {
    static BYTES: OnceLock<Option<Vec<u8>>> = OnceLock::new();
    BYTES
        .get_or_init(|| {
            let dir = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
            let path = dir.join("clpt-ocean-bench-20mb.nc");
            if !path.exists() {
                let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/make_bench_file.py");
                let ok = std::process::Command::new("python3")
                    .arg(&script)
                    .arg(&path)
                    .status()
                    .is_ok_and(|s| s.success());
                if !ok {
                    eprintln!(
                        "skipping the 20 MB benches: `python3 {}` failed (needs netCDF4)",
                        script.display()
                    );
                    return None;
                }
            }
            std::fs::read(&path).ok()
        })
        .as_deref()
}

/// Open the file from bytes, read the surface layer of a 1.0° × 0.8° box for
/// 48 h (hyperslabs), and project it onto local metres.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn open_subset_project_20mb(b: divan::Bencher) {
    let Some(bytes) = big_file() else { return };
    b.bench(|| {
        let f = OceanFile::from_bytes(divan::black_box(bytes)).expect("opens");
        let field = f
            .load(&LoadOptions {
                layer: Layer::Surface,
                region: Some(LonLatBox {
                    lon_min_deg: -79.0,
                    lon_max_deg: -78.0,
                    lat_min_deg: 33.0,
                    lat_max_deg: 33.8,
                }),
                time_window_unix_s: Some((T0_UNIX_S, T0_UNIX_S + 48.0 * 3600.0)),
                ..LoadOptions::default()
            })
            .expect("loads");
        to_gridded(&field, &ORIGIN, T0_UNIX_S, OutsidePolicy::Error).map(|g| g.x_m.len())
    });
}

/// The same file with the whole grid and all 72 times (what a careless reader
/// would decode), for comparison: 1/6 of the file (one depth of six).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn open_whole_surface_20mb(b: divan::Bencher) {
    let Some(bytes) = big_file() else { return };
    b.bench(|| {
        let f = OceanFile::from_bytes(divan::black_box(bytes)).expect("opens");
        f.load(&LoadOptions::default()).map(|x| x.nx)
    });
}

/// Only opening the file (header, coordinates) and describing it.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn open_20mb(b: divan::Bencher) {
    let Some(bytes) = big_file() else { return };
    b.bench(|| OceanFile::from_bytes(divan::black_box(bytes)).map(|f| f.candidates().len()));
}

/// The 48 h scenario at 30 s (5760 steps) on the Copernicus-like test file, prepared.
fn projected_cmems_48h() -> clpt_engine::scenario::Prepared {
    let text = r#"{"speed": 0.3, "start": [-8000, -6000], "goal": [8000, 4000],
      "origin": {"lat_deg": 33.3, "lon_deg": -78.6},
      "model_flow": {"kind": "netcdf", "path": "cmems.nc", "layer": "surface"},
      "bias": {"kind": "constant", "velocity": [0.03, -0.02]},
      "duration_s": 172800, "dt_s": 30}"#;
    let s = Scenario::from_json(text).expect("scenario");
    let bytes = include_bytes!("../tests/data/cmems-like-uovo.nc");
    let mut res = resolve(&s, &mut |_| Ok(bytes.to_vec())).expect("resolves");
    let coast = include_bytes!("../../../assets/coast/land-10m.bin");
    res.land = Some(std::sync::Arc::new(
        clpt_engine::land::Land::from_bytes(coast).expect("coast"),
    ));
    s.prepare_with(&res).expect("prepares")
}

/// A 48 h run at 30 s (5760 steps) on the Copernicus-like test file projected
/// onto the scenario's frame: both vehicles, linearized error and M.
#[divan::bench]
fn run_48h_on_projected_cmems(b: divan::Bencher) {
    let p = projected_cmems_48h();
    b.bench(|| simulate_prepared(divan::black_box(&p)).map(|r| r.len()));
}

/// A Monte Carlo of 100 members on the same 48 h run, on the vectorised
/// kernel with land (the file's mask and the 1:10m coastline, where members strand).
#[divan::bench(sample_count = 10, sample_size = 1)]
fn monte_carlo_100_on_projected_cmems(b: divan::Bencher) {
    let p = projected_cmems_48h();
    let run = simulate_prepared(&p).expect("runs");
    let cov = clpt_engine::Mat2::identity() * 0.02 * 0.02;
    let mean = clpt_engine::Vec2::new(0.03, -0.02);
    b.bench(|| {
        clpt_engine::estimation::uncertainty::monte_carlo(&p, &run, 100, mean, &cov, 1, &[run.len() - 1])
            .map(|m| m.members)
    });
}
