//! Times the app model's path for an ocean-model file natively (import, then
//! *Use as the model flow*, the path `tests/browser/netcdf-timing.mjs` times
//! in Chromium), then a Monte Carlo of MEMBERS (default 1000) on that flow —
//! on the vectorised kernel, which strands members on the file's land mask:
//! `cargo run --release --example model_file_timing FILE.nc [MEMBERS]`.
use clpt_lab::{Action, Model};
use std::time::Instant;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: model_file_timing FILE.nc");
        std::process::exit(2);
    };
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let mut m = Model::new();
    let t0 = Instant::now();
    let _ = m.apply(Action::Import {
        name: "file.nc".into(),
        bytes,
    });
    let open_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let _ = m.apply(Action::UseOceanModel {
        layer: "surface".into(),
        start_time: None,
        velocity: None,
        coastline: true,
    });
    let use_s = t1.elapsed().as_secs_f64();
    println!(
        "open_s={open_s:.3} use_s={use_s:.3} error={:?} samples={}",
        m.messages().error,
        m.run().len()
    );
    let members: usize = std::env::args().nth(2).and_then(|n| n.parse().ok()).unwrap_or(1000);
    let t2 = Instant::now();
    let _ = m.apply(Action::SetEnsembleMembers(members));
    while m.step_ensemble() {}
    let mc_s = t2.elapsed().as_secs_f64();
    let job = m.ensemble();
    let done = job.map_or(0, |j| j.done);
    let steps = m.run().len().saturating_sub(1);
    println!(
        "monte_carlo members={done} steps={steps} wall_s={mc_s:.3} vehicle_steps_per_s={:.0} error={:?}",
        (done * steps) as f64 / mc_s,
        job.and_then(|j| j.error.clone())
    );
}
