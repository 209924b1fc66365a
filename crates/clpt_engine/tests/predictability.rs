//! Predictability maps: a cell equals the single run from that start (or to
//! that goal), the linear metric equals the closed form where it applies, the
//! Monte Carlo percentile lies where the Gaussian bounds put it, the maps the
//! vectorised kernel computes (of starts, and of goals) equal the cell-by-cell
//! runs (with land too), and
//! the progressive and the parallel computations agree (slices counted in
//! runs, cells on land left out of the count).

use clpt_engine::base::geom::Vec2;
use clpt_engine::control::closed_form::ClosedForm;
use clpt_engine::presets::preset;
use clpt_engine::studies::predictability::{Map, MapSpec, Metric, Vary, two_sigma};
use clpt_engine::{Scenario, simulate};

fn spec(metric: Metric, vary: Vary) -> MapSpec {
    MapSpec {
        nx: 5,
        ny: 4,
        extent_m: [-30_000.0, -10_000.0, -5_000.0, 15_000.0],
        vary,
        metric,
    }
}

/// The 1:10m coastline asset, decoded.
fn land_10m() -> std::sync::Arc<clpt_engine::land::Land> {
    std::sync::Arc::new(
        clpt_engine::land::Land::from_bytes(include_bytes!("../../../assets/coast/land-10m.bin")).unwrap(),
    )
}

fn run_at(s: &Scenario, spec: &MapSpec, ix: usize, iy: usize) -> clpt_engine::Run {
    let c = spec.centre(ix, iy);
    let mut s = s.clone();
    match spec.vary {
        Vary::Start => s.start = [c.x, c.y],
        Vary::Goal => s.goal = [c.x, c.y],
    }
    simulate(&s).expect("runs")
}

#[test]
fn a_cell_equals_the_single_run_from_that_start() {
    let s = preset("simulation-1").unwrap();
    let t_s = 10.0 * 3600.0;
    let sp = spec(Metric::ErrorAt { t_s }, Vary::Start);
    let mut map = Map::new(&s, sp).unwrap();
    map.compute(usize::MAX);
    for (ix, iy) in [(0, 0), (4, 3), (2, 1)] {
        let run = run_at(&s, &sp, ix, iy);
        let k = run.times_s.iter().position(|&t| t == t_s).unwrap();
        let got = map.values[iy * sp.nx + ix].expect("a value");
        assert!((got - run.err_obs(k).norm()).abs() < 1e-6, "cell ({ix}, {iy}): {got}");
    }
}

#[test]
fn goal_maps_and_arrival_metric_equal_the_single_run() {
    let s = preset("simulation-1").unwrap();
    let sp = spec(Metric::ErrorAtArrival, Vary::Goal);
    let mut map = Map::new(&s, sp).unwrap();
    map.compute(usize::MAX);
    let mut with_value = 0;
    for iy in 0..sp.ny {
        for ix in 0..sp.nx {
            let run = run_at(&s, &sp, ix, iy);
            let want = run
                .arrival_virtual_s
                .map(|t| run.err_obs(run.times_s.iter().position(|&tk| tk == t).unwrap()).norm());
            // The map runs on the kernel, which agrees with `simulate` to 1e-6 m.
            match (map.values[iy * sp.nx + ix], want) {
                (Some(g), Some(w)) => assert!((g - w).abs() < 1e-6, "cell ({ix}, {iy}): map {g} m, run {w} m"),
                (got, want) => assert_eq!(got, want, "cell ({ix}, {iy})"),
            }
            with_value += usize::from(want.is_some());
        }
    }
    assert!(with_value > 0, "some goals are reached within the run");
}

#[test]
fn linear_two_sigma_equals_the_closed_form() {
    let s = preset("simulation-1").unwrap();
    let (t_s, std) = (5.0 * 3600.0, 0.02);
    let sp = spec(
        Metric::Linear2Sigma {
            t_s: Some(t_s),
            bias_std_m_s: std,
        },
        Vary::Start,
    );
    let mut map = Map::new(&s, sp).unwrap();
    map.compute(usize::MAX);
    let flow = Vec2::new(0.15, 0.03);
    for iy in 0..sp.ny {
        for ix in 0..sp.nx {
            let cf = ClosedForm::new(s.speed, flow, Vec2::from(s.goal), sp.centre(ix, iy)).unwrap();
            let m = cf.sensitivity(t_s).expect("before the horizon");
            // The same 2-sigma radius, from the eigenvalues of M Mᵀ σ² written out.
            let c = m * m.transpose() * (std * std);
            let (a, b, d) = (c[(0, 0)], c[(0, 1)], c[(1, 1)]);
            let lmax = 0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt();
            let want = 2.0 * lmax.sqrt();
            assert!((two_sigma(&m, std) - want).abs() < 1e-9 * want);
            let got = map.values[iy * sp.nx + ix].unwrap();
            assert!(
                (got - want).abs() < 1e-4 * want,
                "cell ({ix}, {iy}): {got} m vs closed form {want} m"
            );
        }
    }
}

#[test]
fn monte_carlo_percentile_lies_within_the_gaussian_bounds() {
    // Small spread: the ensemble is Gaussian to first order, with covariance
    // M Σ Mᵀ. For a 2-D Gaussian of largest variance λ, the 95th percentile of
    // the distance lies in [1.96 √λ, 2.448 √λ]: [0.98, 1.224] × the 2σ radius.
    let s = preset("simulation-1").unwrap();
    let (t_s, std) = (6.0 * 3600.0, 0.004);
    let base = spec(
        Metric::Linear2Sigma {
            t_s: Some(t_s),
            bias_std_m_s: std,
        },
        Vary::Start,
    );
    let mc = MapSpec {
        metric: Metric::MonteCarloP95 {
            t_s,
            bias_std_m_s: std,
            members: 2000,
            seed: 7,
        },
        nx: 2,
        ny: 2,
        ..base
    };
    let lin = MapSpec { nx: 2, ny: 2, ..base };
    let (mut a, mut b) = (Map::new(&s, mc).unwrap(), Map::new(&s, lin).unwrap());
    a.compute(usize::MAX);
    b.compute(usize::MAX);
    for (p95, r2) in a.values.iter().zip(&b.values) {
        let ratio = p95.unwrap() / r2.unwrap();
        assert!((0.95..1.26).contains(&ratio), "p95 / 2-sigma radius = {ratio}");
    }
}

#[test]
fn progressive_slices_equal_one_pass_and_report_progress() {
    let s = preset("simulation-2").unwrap();
    let sp = spec(Metric::ErrorAt { t_s: 3600.0 * 12.0 }, Vary::Start);
    let mut sliced = Map::new(&s, sp).unwrap();
    let mut last = 0.0;
    while !sliced.is_done() {
        let p = sliced.compute(3);
        assert!(p > last && p <= 1.0);
        last = p;
    }
    let mut whole = Map::new(&s, sp).unwrap();
    whole.compute(usize::MAX);
    assert_eq!(sliced.values, whole.values);
    #[cfg(feature = "parallel")]
    assert_eq!(
        clpt_engine::studies::predictability::compute_parallel(&s, sp)
            .unwrap()
            .values,
        whole.values
    );
}

#[test]
fn slices_count_the_runs_and_not_the_cells_on_land() {
    // The transect about its origin with the 1:10m coastline: cells on land have no run.
    let land = land_10m();
    let coast = clpt_engine::Resources::with_land(land);
    let s = preset("transect").unwrap();
    let sp = MapSpec {
        nx: 9,
        ny: 7,
        extent_m: [-60_000.0, 60_000.0, -20_000.0, 100_000.0],
        vary: Vary::Start,
        metric: Metric::ErrorAt { t_s: 10.0 * 3600.0 },
    };
    let mut sliced = Map::with_resources(&s, sp, coast.clone()).unwrap();
    assert!(sliced.on_kernel());
    let (mut calls, mut total_runs) = (0, 0);
    while !sliced.is_done() {
        let first = sliced.values.len();
        let runs = sliced.compute_runs(4);
        // Each run is a cell the single-run path gives a value (error at 10 h: every start in the water).
        let with_run = (first..sliced.values.len())
            .filter(|&i| {
                clpt_engine::studies::predictability::cell_value_with(&s, &sp, i % sp.nx, i / sp.nx, &coast).is_some()
            })
            .count();
        assert_eq!(runs, with_run, "cells {first}..{}", sliced.values.len());
        assert!(runs == 4 || sliced.is_done(), "{runs} runs before the end");
        total_runs += runs;
        calls += 1;
    }
    let cells = sp.nx * sp.ny;
    assert!(
        total_runs > 10 && total_runs < cells,
        "{total_runs} of {cells} cells in the water"
    );
    // A last call may take only the cells on land after the last run.
    assert!(
        (total_runs.div_ceil(4)..=total_runs.div_ceil(4) + 1).contains(&calls),
        "{calls} calls"
    );
    let mut whole = Map::with_resources(&s, sp, coast).unwrap();
    whole.compute(usize::MAX);
    assert_eq!(sliced.values, whole.values);
}

#[test]
fn bad_specs_are_refused_naming_the_field() {
    let s = preset("simulation-1").unwrap();
    let ok = spec(Metric::ErrorAtArrival, Vary::Start);
    let bad = [
        (MapSpec { nx: 0, ..ok }, "cells"),
        (
            MapSpec {
                extent_m: [1.0, 0.0, 0.0, 1.0],
                ..ok
            },
            "extent",
        ),
        (
            MapSpec {
                extent_m: [f64::NAN, 0.0, 0.0, 1.0],
                ..ok
            },
            "extent",
        ),
        (
            MapSpec {
                metric: Metric::ErrorAt { t_s: 1e9 },
                ..ok
            },
            "metric",
        ),
        (
            MapSpec {
                metric: Metric::Linear2Sigma {
                    t_s: None,
                    bias_std_m_s: -1.0,
                },
                ..ok
            },
            "metric",
        ),
    ];
    for (sp, field) in bad {
        let e = Map::new(&s, sp).unwrap_err().to_string();
        assert!(e.starts_with(field), "{e}");
    }
}

/// Every cell of `sp` on the kernel against the cell-by-cell run, to 1e-6 m;
/// returns how many cells have a value.
fn kernel_equals_cell_by_cell(s: &Scenario, sp: MapSpec, res: &clpt_engine::Resources) -> usize {
    let mut map = Map::with_resources(s, sp, res.clone()).unwrap();
    assert!(map.on_kernel(), "{:?} runs on the kernel", sp.metric);
    map.compute(usize::MAX);
    let mut with_value = 0;
    for iy in 0..sp.ny {
        for ix in 0..sp.nx {
            let want = clpt_engine::studies::predictability::cell_value_with(s, &sp, ix, iy, res);
            let got = map.values[iy * sp.nx + ix];
            match (got, want) {
                (Some(g), Some(w)) => assert!((g - w).abs() < 1e-6, "cell ({ix}, {iy}): kernel {g} m, run {w} m"),
                (None, None) => {}
                _ => panic!("cell ({ix}, {iy}): kernel {got:?}, run {want:?}"),
            }
            with_value += usize::from(want.is_some());
        }
    }
    with_value
}

#[test]
fn maps_on_the_kernel_equal_the_cell_by_cell_runs() {
    let none = clpt_engine::Resources::default();
    // 9 × 7 cells; cell (8, 3) is centred on the goal of Simulation I, inside its arrival radius: no value.
    let grid = |metric| MapSpec {
        nx: 9,
        ny: 7,
        extent_m: [-34_000.0, 2_000.0, -14_000.0, 14_000.0],
        vary: Vary::Start,
        metric,
    };
    let s = preset("simulation-1").unwrap();
    let at = Metric::ErrorAt { t_s: 10.0 * 3600.0 };
    assert_eq!(
        kernel_equals_cell_by_cell(&s, grid(at), &none),
        62,
        "all but the cell on the goal"
    );
    let arrived = kernel_equals_cell_by_cell(&s, grid(Metric::ErrorAtArrival), &none);
    assert!(arrived > 10 && arrived < 63, "{arrived} cells arrive");
    let mut sampled = s.clone();
    sampled.surfacing_period_s = Some(3.0 * 3600.0);
    assert!(kernel_equals_cell_by_cell(&sampled, grid(Metric::ErrorAtArrival), &none) > 10);
    // Both gliders steering with their previous dive's current, in the tidal flow where that differs from F_M.
    let mut own = preset("simulation-2").unwrap();
    own.surfacing_period_s = Some(3.0 * 3600.0);
    own.real_steering = clpt_engine::scenario::RealSteering::PreviousDiveCurrent;
    assert_eq!(kernel_equals_cell_by_cell(&own, grid(at), &none), 62);
    let transect = preset("transect").unwrap();
    let t_grid = MapSpec {
        extent_m: [-40_000.0, -10_000.0, -5_000.0, 15_000.0],
        ..grid(at)
    };
    assert!(kernel_equals_cell_by_cell(&transect, t_grid, &none) > 50);
    // With the 1:10m coastline about the transect's origin: cells on land have no value.
    let land = land_10m();
    let coast = clpt_engine::Resources::with_land(land);
    let on_coast = MapSpec {
        extent_m: [-60_000.0, 60_000.0, -20_000.0, 100_000.0],
        ..grid(at)
    };
    let valued = kernel_equals_cell_by_cell(&transect, on_coast, &coast);
    assert!(valued > 10 && valued < 63, "{valued} of 63 cells in the water");
    // Goal maps of station keeping: continuous and sampled control, and with the coastline.
    // Cell (3, 5) is centred on Simulation I's start (-20, 8) km: no value.
    let goals = |metric| MapSpec {
        vary: Vary::Goal,
        ..grid(metric)
    };
    let goal_at = kernel_equals_cell_by_cell(&s, goals(at), &none);
    assert_eq!(goal_at, 62, "all but the cell on the start");
    let goal_arrived = kernel_equals_cell_by_cell(&s, goals(Metric::ErrorAtArrival), &none);
    assert!(goal_arrived > 10 && goal_arrived < 63, "{goal_arrived} goals reached");
    assert!(kernel_equals_cell_by_cell(&sampled, goals(Metric::ErrorAtArrival), &none) > 10);
    let mut coastal = transect.clone();
    coastal.transect_end = None;
    let coastal_goals = MapSpec {
        vary: Vary::Goal,
        ..on_coast
    };
    let valued = kernel_equals_cell_by_cell(&coastal, coastal_goals, &coast);
    assert!(valued > 10 && valued < 63, "{valued} of 63 goals in the water");
    // Other maps go cell by cell: goals of a transect, the linear metric.
    assert!(!Map::new(&transect, goals(at)).unwrap().on_kernel());
    let linear = grid(Metric::Linear2Sigma {
        t_s: None,
        bias_std_m_s: 0.02,
    });
    assert!(!Map::new(&s, linear).unwrap().on_kernel());
}

#[test]
fn a_map_indexes_its_land_once_and_only_when_it_computes_cells() {
    use std::sync::Arc;
    let land = land_10m();
    let coast = clpt_engine::Resources::with_land(land.clone());
    let s = preset("transect").unwrap();
    // The scenario prepared again reuses the index it built, which is the one built afresh.
    let a = s.prepare_with(&coast).unwrap();
    let b = s.prepare_with(&coast).unwrap();
    let fresh = s
        .prepare_with(&clpt_engine::Resources::with_land(land.clone()))
        .unwrap();
    let (la, lb, lf) = (
        a.land.as_ref().unwrap(),
        b.land.as_ref().unwrap(),
        fresh.land.as_ref().unwrap(),
    );
    assert!(Arc::ptr_eq(la, lb));
    assert!(!Arc::ptr_eq(la, lf));
    assert_eq!(a, fresh);
    assert_eq!(coast.land_indexes.kept(), 1);
    let sp = MapSpec {
        nx: 6,
        ny: 5,
        extent_m: [-60_000.0, 60_000.0, -20_000.0, 100_000.0],
        vary: Vary::Start,
        metric: Metric::ErrorAt { t_s: 10.0 * 3600.0 },
    };
    let mut map = Map::with_resources(&s, sp, coast.clone()).unwrap();
    assert!(map.on_kernel());
    assert_eq!(
        coast.land_indexes.kept(),
        1,
        "a map not computed yet indexes no land over its cells"
    );
    map.compute_runs(1);
    assert_eq!(
        coast.land_indexes.kept(),
        2,
        "its first cells index the land over every cell's reach"
    );
    map.compute(usize::MAX);
    let mut again = Map::with_resources(&s, sp, coast.clone()).unwrap();
    again.compute(usize::MAX);
    assert_eq!(coast.land_indexes.kept(), 2, "the same map again indexes nothing new");
    let mut afresh = Map::with_resources(&s, sp, clpt_engine::Resources::with_land(land)).unwrap();
    afresh.compute(usize::MAX);
    assert_eq!(map.values, afresh.values);
    assert_eq!(again.values, afresh.values);
    assert!(
        map.values.iter().filter(|v| v.is_some()).count() > 10,
        "cells in the water have values"
    );
}
