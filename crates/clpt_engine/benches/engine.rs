//! Engine benchmarks (`cargo bench -p clpt_engine`): one scenario end to end,
//! and the ensemble workload of docs/benchmark.md on one thread.

use clpt_engine::fleet::ensemble::{self, benchmark};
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

/// Harmonic fit of 7 days of hourly data for 4 constituents.
#[divan::bench]
fn harmonic_fit_7_days_4_constituents(b: divan::Bencher) {
    use clpt_engine::estimation::harmonics::{Series, fit};
    let mut s = Series::default();
    for k in 0..=168 {
        let t = k as f64 * 3600.0;
        s.t_s.push(t);
        s.u.push(-0.07 + 0.03 * (1.405e-4 * t).cos() + 0.01 * (7.29e-5 * t).sin());
        s.v.push(0.01 * (1.405e-4 * t).sin());
    }
    let names: Vec<String> = ["M2", "K1", "M3", "M4"].iter().map(|n| n.to_string()).collect();
    b.bench(|| fit(divan::black_box(&s), &names).map(|f| f.residual_rms_m_s));
}

/// A 10,000-member Monte Carlo ensemble of the field preset (sampled control, 28 h at 30 s).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn field_case_ensemble_10k(b: divan::Bencher) {
    use clpt_engine::base::geom::{Mat2, Vec2};
    let s = preset("field-case").expect("preset");
    let p = s.prepare().expect("valid");
    let run = simulate(&s).expect("runs");
    let last = run.len() - 1;
    let cov = Mat2::identity() * 0.02 * 0.02;
    b.bench(|| {
        clpt_engine::estimation::uncertainty::monte_carlo(
            &p,
            &run,
            10_000,
            Vec2::new(-0.0764, -0.0083),
            &cov,
            1,
            &[last],
        )
        .map(|m| m.members)
    });
}

/// Monte Carlo of the transect preset (48 h at 30 s, goal switching), 100
/// members (on the vectorised kernel; before, member by member through the scalar integrator).
#[divan::bench(sample_count = 10, sample_size = 1)]
fn transect_monte_carlo_100(b: divan::Bencher) {
    use clpt_engine::base::geom::{Mat2, Vec2};
    let s = preset("transect").expect("preset");
    let p = s.prepare().expect("valid");
    let run = simulate(&s).expect("runs");
    let last = run.len() - 1;
    let cov = Mat2::identity() * 0.01 * 0.01;
    b.counter(ItemsCount::new(100 * last)).bench(|| {
        clpt_engine::estimation::uncertainty::monte_carlo(&p, &run, 100, Vec2::zeros(), &cov, 1, &[last])
            .map(|m| m.members)
    });
}

/// The 1:10m land asset (docs/coast.md), decoded once per bench.
fn land_10m() -> std::sync::Arc<clpt_engine::land::Land> {
    let bytes = include_bytes!("../../../assets/coast/land-10m.bin");
    std::sync::Arc::new(clpt_engine::land::Land::from_bytes(bytes).expect("asset decodes"))
}

/// Simulation I, 48 h at 30 s, with 1:10m land (a coast check every step of
/// both vehicles); compare with `scenario_simulation_1_48h`.
#[divan::bench]
fn scenario_simulation_1_48h_with_land(b: divan::Bencher) {
    let s = scenario_48h("simulation-1");
    let res = clpt_engine::scenario::Resources::with_land(land_10m());
    let p = s.prepare_with(&res).expect("in the water");
    b.bench(|| clpt_engine::simulation::simulate::simulate_prepared(divan::black_box(&p)).map(|r| r.len()));
}

/// Simulation I, 48 h at 30 s, without land, from the same prepared form.
#[divan::bench]
fn scenario_simulation_1_48h_prepared(b: divan::Bencher) {
    let p = scenario_48h("simulation-1").prepare().expect("valid");
    b.bench(|| clpt_engine::simulation::simulate::simulate_prepared(divan::black_box(&p)).map(|r| r.len()));
}

/// `prepare_with` land: projecting and indexing 1:10m land about the origin
/// (each time with resources that have kept no index).
#[divan::bench]
fn prepare_simulation_1_with_land(b: divan::Bencher) {
    let s = scenario_48h("simulation-1");
    let land = land_10m();
    b.with_inputs(|| clpt_engine::scenario::Resources::with_land(land.clone()))
        .bench_local_refs(|res| s.prepare_with(divan::black_box(res)).map(|p| p.times_s.len()));
}

/// The same scenario prepared again with the same resources: the index they kept is reused.
#[divan::bench]
fn prepare_simulation_1_with_land_kept(b: divan::Bencher) {
    let s = scenario_48h("simulation-1");
    let res = clpt_engine::scenario::Resources::with_land(land_10m());
    b.bench(|| s.prepare_with(divan::black_box(&res)).map(|p| p.times_s.len()));
}

/// Decoding the 1:10m asset (794 kB, 382k points).
#[divan::bench(sample_count = 20)]
fn decode_land_10m(b: divan::Bencher) {
    let bytes = include_bytes!("../../../assets/coast/land-10m.bin");
    b.bench(|| clpt_engine::land::Land::from_bytes(divan::black_box(bytes)).map(|l| l.point_count()));
}

/// 1000 `contains` and 1000 `first_crossing` queries of 10 m steps near the Long Bay coast.
#[divan::bench]
fn land_queries_near_coast_1000(b: divan::Bencher) {
    use clpt_engine::base::geom::Vec2;
    let origin = clpt_engine::presets::LONG_BAY;
    let local = clpt_engine::land::LocalLand::new(land_10m(), origin, [-150e3, -150e3, 150e3, 150e3]);
    // Points on a line crossing the coast near Myrtle Beach.
    let a = origin.local_from_lat_lon(33.5, -78.7);
    let c = origin.local_from_lat_lon(33.8, -79.0);
    let pts: Vec<Vec2> = (0..1000).map(|i| a + (c - a) * (i as f64 / 1000.0)).collect();
    let step = Vec2::new(7.0, 7.0);
    b.counter(ItemsCount::new(2000usize)).bench(|| {
        let mut n = 0usize;
        for &p in &pts {
            n += usize::from(local.contains(divan::black_box(p)));
            n += usize::from(local.first_crossing(p, p + step).is_some());
        }
        n
    });
}

/// Monte Carlo of the transect preset (48 h at 30 s, goal switching) with
/// 10,000 members on the vectorised kernel, one thread; divan reports vehicle-steps per second.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn transect_monte_carlo_10k(b: divan::Bencher) {
    use clpt_engine::base::geom::{Mat2, Vec2};
    let s = preset("transect").expect("preset");
    let p = s.prepare().expect("valid");
    let run = simulate(&s).expect("runs");
    let last = run.len() - 1;
    let cov = Mat2::identity() * 0.01 * 0.01;
    b.counter(ItemsCount::new(10_000 * last)).bench(|| {
        clpt_engine::estimation::uncertainty::monte_carlo(&p, &run, 10_000, Vec2::zeros(), &cov, 1, &[last])
            .map(|m| m.members)
    });
}

/// Monte Carlo of `preset` (station keeping) with 10,000 members in the
/// scenario's bias with 0.02 m/s spread, one thread: Simulation II's members
/// mostly arrive within the run (the kernel then skips them), Simulation I's
/// do not; divan reports vehicle-steps per second, arrived members counted.
#[divan::bench(args = ["simulation-1", "simulation-2"], sample_count = 3, sample_size = 1)]
fn station_keeping_monte_carlo_10k(b: divan::Bencher, preset_name: &str) {
    use clpt_engine::base::geom::{Mat2, Vec2};
    use clpt_engine::flows::bias::BiasField;
    let s = preset(preset_name).expect("preset");
    let p = s.prepare().expect("valid");
    let run = simulate(&s).expect("runs");
    let last = run.len() - 1;
    let mean = match p.bias {
        BiasField::Constant(b) => b,
        _ => Vec2::zeros(),
    };
    let cov = Mat2::identity() * 0.02 * 0.02;
    b.counter(ItemsCount::new(10_000 * last)).bench(|| {
        clpt_engine::estimation::uncertainty::monte_carlo(&p, &run, 10_000, mean, &cov, 1, &[last]).map(|m| m.members)
    });
}

/// The same Monte Carlo with the 1:10m coastline about the preset's origin:
/// the kernel screens every step of every member for land (compare with
/// `transect_monte_carlo_10k`).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn transect_monte_carlo_10k_with_land(b: divan::Bencher) {
    use clpt_engine::base::geom::{Mat2, Vec2};
    let s = preset("transect").expect("preset");
    let res = clpt_engine::scenario::Resources::with_land(land_10m());
    let p = s.prepare_with(&res).expect("valid");
    assert!(p.land.is_some(), "the preset has an origin");
    let run = clpt_engine::simulation::simulate::simulate_prepared(&p).expect("runs");
    let last = run.len() - 1;
    let cov = Mat2::identity() * 0.01 * 0.01;
    b.counter(ItemsCount::new(10_000 * last)).bench(|| {
        clpt_engine::estimation::uncertainty::monte_carlo(&p, &run, 10_000, Vec2::zeros(), &cov, 1, &[last])
            .map(|m| m.members)
    });
}

/// The ensemble workload with its tidal flow sampled on a 1 km / 30 min grid
/// (61 × 61 nodes, 49 slices; bilinear × linear), 10,000 vehicles, one thread.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn gridded_ensemble_10k(b: divan::Bencher) {
    use clpt_engine::base::geom::Vec2;
    use clpt_engine::fleet::plan::{Fleet, FleetPlan};
    use clpt_engine::flows::bias::BiasField;
    use clpt_engine::flows::flow::{GriddedFlow, ModelFlow, OutsidePolicy};
    use clpt_engine::scenario::Prepared;
    let tidal = benchmark::model_flow().field("model_flow", 86_400.0).expect("valid");
    let axis: Vec<f64> = (-30..=30).map(|i| 1000.0 * f64::from(i)).collect();
    let ts: Vec<f64> = (0..=48).map(|k| 1800.0 * f64::from(k)).collect();
    let field = |c: usize| -> Vec<Vec<Vec<f64>>> {
        ts.iter()
            .map(|&t| {
                axis.iter()
                    .map(|&y| axis.iter().map(|&x| tidal.velocity(Vec2::new(x, y), t)[c]).collect())
                    .collect()
            })
            .collect()
    };
    let grid = ModelFlow::Gridded(GriddedFlow {
        x_m: axis.clone(),
        y_m: axis.clone(),
        t_s: ts.clone(),
        u: field(0),
        v: field(1),
        outside: OutsidePolicy::Clamp,
        land: None,
    });
    let mut controller = clpt_engine::StationKeeping::new(0.24, Vec2::zeros());
    controller.max_cross_fraction = 0.999;
    let p = Prepared {
        controller,
        start_m: Vec2::new(20_000.0, 0.0),
        transect_end_m: None,
        flow: grid.field("model_flow", 86_400.0).expect("valid grid"),
        bias: BiasField::Constant(Vec2::zeros()),
        times_s: (0..=benchmark::STEPS).map(|k| k as f64 * benchmark::DT_S).collect(),
        arrival_radius_m: 200.0,
        surfacings: None,
        gps_noise_m: 0.0,
        gps_seed: 1,
        real_steering: Default::default(),
        land: None,
    };
    let init = benchmark::initial_state(10_000, 2026);
    let starts: Vec<Vec2> = (0..init.len()).map(|i| Vec2::new(init.x[i], init.y[i])).collect();
    let biases: Vec<Vec2> = (0..init.len())
        .map(|i| Vec2::new(init.bias_x[i], init.bias_y[i]))
        .collect();
    let plan = FleetPlan::new(&p).expect("runs");
    b.counter(ItemsCount::new(10_000 * benchmark::STEPS))
        .with_inputs(|| Fleet::new(&starts, &biases))
        .bench_local_refs(|fleet| plan.run(fleet, &[], |_, _| {}));
}

/// The bound the AVX2 kernel's square roots set on the ensemble workload:
/// the kernel takes one `vsqrtpd` of four lanes per RK4 stage (its reciprocal
/// roots run on the FMA units), so one per vehicle-step; this runs only those,
/// eight independent chains at a time, and counts each as a vehicle-step.
/// (Nothing is counted on a CPU without AVX2.)
#[cfg(target_arch = "x86_64")]
#[divan::bench(sample_count = 20)]
fn avx2_square_root_bound(b: divan::Bencher) {
    const ROOTS: usize = 1 << 20;
    if !std::arch::is_x86_feature_detected!("avx2") {
        return;
    }
    // SAFETY: AVX2 was detected above.
    b.counter(ItemsCount::new(ROOTS))
        .bench(|| unsafe { square_roots(divan::black_box(ROOTS)) });
}

/// `roots` AVX2 square roots in eight independent chains; returns their sum (so none is dropped).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn square_roots(roots: usize) -> f64 {
    use std::arch::x86_64::*;
    let mut acc = [_mm256_set1_pd(1.0e6); 8];
    for _ in 0..roots / 8 {
        for a in &mut acc {
            // √ of a value that stays well away from 0 and 1 (the stage's w² r² is of order 1e6 m⁴/s²).
            *a = _mm256_add_pd(_mm256_sqrt_pd(*a), _mm256_set1_pd(1.0e6));
        }
    }
    let all = acc.iter().fold(_mm256_setzero_pd(), |s, a| _mm256_add_pd(s, *a));
    let mut out = [0.0; 4];
    // SAFETY: `out` holds four f64.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), all) };
    out.iter().sum()
}
