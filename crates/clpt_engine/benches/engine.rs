//! Engine benchmarks (`cargo bench -p clpt_engine`): one scenario end to end,
//! and the ensemble workload of BENCHMARK.md on one thread.

use clpt_engine::ensemble::{self, benchmark};
use clpt_engine::presets::preset;
use clpt_engine::{Scenario, simulate};
use divan::counter::ItemsCount;

fn main() {
    divan::main();
}

fn scenario_48h(name: &str) -> Scenario {
    let mut s = preset(name).expect("preset exists");
    s.duration_s = 48.0 * 3600.0;
    s.dt_s = 30.0;
    s
}

/// Simulation I, 48 h at 30 s: both trajectories, linearized error, closed form.
#[divan::bench]
fn scenario_simulation_1_48h(b: divan::Bencher) {
    let s = scenario_48h("simulation-1");
    b.bench(|| simulate(divan::black_box(&s)).map(|r| r.len()));
}

/// Simulation II (tidal), 48 h at 30 s.
#[divan::bench]
fn scenario_simulation_2_48h(b: divan::Bencher) {
    let s = scenario_48h("simulation-2");
    b.bench(|| simulate(divan::black_box(&s)).map(|r| r.len()));
}

/// The ensemble workload on one thread; divan reports vehicle-steps per second.
#[divan::bench(args = [10_000, 100_000], sample_count = 3, sample_size = 1)]
fn ensemble_one_thread(b: divan::Bencher, vehicles: usize) {
    let params = benchmark::params();
    let table = ensemble::stage_table(&benchmark::series(), params.dt_s, params.steps);
    let init = benchmark::initial_state(vehicles, 2026);
    b.counter(ItemsCount::new(vehicles * params.steps))
        .with_inputs(|| init.clone())
        .bench_local_refs(|state| ensemble::integrate(&params, &table, state));
}
