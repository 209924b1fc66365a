//! The model's pipeline as a user meets it: every flow kind × control ×
//! coastline × what is open runs without an error, and each stage runs again
//! only when its own inputs change — counted (`Model::stage_runs`), not timed.

use clpt_engine::presets::PresetId;
use clpt_engine::studies::predictability::{MapSpec, Metric, Vary};
use clpt_engine::{ModelFlow, Scenario};
use clpt_lab::{Action, Marker, Model, StageRuns};

mod common;
use common::ngdac_files;

#[derive(Debug, Clone, Copy)]
enum FlowKind {
    Constant,
    Tidal,
    Gridded,
    ModelFile,
}

#[derive(Debug, Clone, Copy)]
enum Open {
    Nothing,
    Map,
    MonteCarlo,
    Lesson,
    GliderFiles,
}

fn file(rel: &str) -> Vec<u8> {
    std::fs::read(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn land_10m() -> clpt_lab::LandAsset {
    clpt_lab::LandAsset::decode(file("assets/coast/land-10m.bin")).expect("the coastline asset")
}

/// Simulation I's constant flow as a grid over its reach (two times covering its run).
fn gridded(s: &Scenario) -> ModelFlow {
    let (x_m, y_m) = (vec![-60_000.0, -20_000.0, 20_000.0], vec![-40_000.0, 0.0, 40_000.0]);
    let slice = |value: f64| vec![vec![value; 3]; 3];
    ModelFlow::Gridded(clpt_engine::flows::flow::GriddedFlow {
        x_m,
        y_m,
        t_s: vec![0.0, s.duration_s],
        u: vec![slice(0.15), slice(0.16)],
        v: vec![slice(0.03), slice(0.02)],
        outside: clpt_engine::flows::flow::OutsidePolicy::Clamp,
        land: None,
    })
}

fn set(m: &mut Model, edit: impl FnOnce(&mut Scenario)) {
    let mut s = m.scenario().clone();
    edit(&mut s);
    let _ = m.apply(Action::SetScenario(Box::new(s)));
}

fn open_glider_files(m: &mut Model) {
    for (name, bytes) in ngdac_files() {
        let _ = m.apply(Action::Import { name, bytes });
    }
}

/// A model in the combination, set up in the order a user would: the
/// coastline first (it loads with the page), a lesson (it brings its own
/// scenario, which the flow and control then edit), the flow, the control,
/// then a map, a cloud or glider files.
fn model_in(flow: FlowKind, sampled: bool, coastline: bool, open: Open) -> Model {
    let mut m = Model::new();
    if coastline {
        let _ = m.apply(Action::LandLoaded(land_10m()));
    }
    if matches!(open, Open::Lesson) {
        let _ = m.apply(Action::OpenLesson("cross-track".into()));
    }
    match flow {
        FlowKind::Constant => {}
        FlowKind::Tidal => set(&mut m, |s| s.model_flow = PresetId::Simulation2.scenario().model_flow),
        FlowKind::Gridded => set(&mut m, |s| s.model_flow = gridded(s)),
        FlowKind::ModelFile => {
            let _ = m.apply(Action::Import {
                name: "cmems-like-uovo.nc".into(),
                bytes: file("crates/clpt_ocean/tests/data/cmems-like-uovo.nc"),
            });
            let _ = m.apply(Action::UseOceanModel {
                layer: "surface".into(),
                start_time: None,
                coastline: true,
                velocity: None,
            });
        }
    }
    if sampled {
        set(&mut m, |s| {
            s.surfacing_period_s = Some(3.0 * 3600.0);
            s.gps_noise_m = 10.0;
        });
    }
    match open {
        Open::Nothing | Open::Lesson => {}
        Open::Map => {
            let g = m.scenario().goal;
            let _ = m.apply(Action::StartMap(MapSpec {
                nx: 3,
                ny: 2,
                extent_m: [g[0] - 6_000.0, g[0] + 6_000.0, g[1] - 4_000.0, g[1] + 4_000.0],
                vary: Vary::Goal,
                metric: Metric::ErrorAt {
                    t_s: 0.5 * m.scenario().duration_s,
                },
            }));
        }
        Open::MonteCarlo => {
            let _ = m.apply(Action::SetEnsembleMembers(24));
        }
        Open::GliderFiles => open_glider_files(&mut m),
    }
    m
}

fn grew(before: StageRuns, after: StageRuns) -> [u64; 4] {
    [
        after.resolves - before.resolves,
        after.prepares - before.prepares,
        after.simulations - before.simulations,
        after.derives - before.derives,
    ]
}

#[test]
fn every_combination_runs_and_recomputes_only_what_changed() {
    let mut checked = 0;
    for flow in [
        FlowKind::Constant,
        FlowKind::Tidal,
        FlowKind::Gridded,
        FlowKind::ModelFile,
    ] {
        for sampled in [false, true] {
            for coastline in [false, true] {
                for open in [
                    Open::Nothing,
                    Open::Map,
                    Open::MonteCarlo,
                    Open::Lesson,
                    Open::GliderFiles,
                ] {
                    let case = format!("{flow:?}, sampled {sampled}, coastline {coastline}, {open:?}");
                    let mut m = model_in(flow, sampled, coastline, open);
                    assert_eq!(m.messages().error, None, "{case}: set up");
                    let is_model_file =
                        matches!(&m.scenario().model_flow, ModelFlow::Netcdf(src) if src.path == "cmems-like-uovo.nc");
                    assert_eq!(
                        is_model_file,
                        matches!(flow, FlowKind::ModelFile),
                        "{case}: the flow kind"
                    );
                    // Glider files make the run the deployment's: it surfaces when the glider did.
                    assert_eq!(
                        m.scenario().is_sampled(),
                        sampled || matches!(open, Open::GliderFiles),
                        "{case}: the control"
                    );
                    if matches!(open, Open::GliderFiles) {
                        assert!(m.deployment_run().is_some(), "{case}: the deployment's run");
                        assert!(
                            m.scenario().surfacing_times_s.is_some(),
                            "{case}: the glider's surfacings"
                        );
                    }
                    assert_eq!(m.land().is_some(), coastline, "{case}: the coastline");

                    // A frame with nothing changed: time passes, jobs step; no stage runs.
                    let before = m.stage_runs();
                    let _ = m.apply(Action::SetTime(0.25 * m.scenario().duration_s));
                    let _ = m.apply(Action::Tick { wall_s: 0.016 });
                    for _ in 0..3 {
                        m.step_map();
                        m.step_ensemble();
                    }
                    let _ = m.lesson_status();
                    assert_eq!(grew(before, m.stage_runs()), [0; 4], "{case}: nothing changed");

                    // A goal drag inside the load window: prepared, run and derived once; no file read.
                    let g = m.scenario().goal;
                    let moved = [g[0] + 150.0, g[1] + 100.0];
                    let mut after_drag = m.scenario().clone();
                    after_drag.goal = moved;
                    assert_eq!(
                        clpt_ocean::load_window_m(m.scenario()),
                        clpt_ocean::load_window_m(&after_drag),
                        "{case}: the drag stays in the load window"
                    );
                    let before = m.stage_runs();
                    let _ = m.apply(Action::MoveMarker(Marker::Goal, moved));
                    assert_eq!(m.messages().error, None, "{case}: the drag");
                    assert_eq!(m.scenario().goal, moved, "{case}: the goal moved");
                    assert_eq!(grew(before, m.stage_runs()), [0, 1, 1, 1], "{case}: a drag");
                    for _ in 0..3 {
                        m.step_map();
                        m.step_ensemble();
                    }
                    assert_eq!(grew(before, m.stage_runs()), [0, 1, 1, 1], "{case}: jobs after a drag");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 4 * 2 * 2 * 5);
}

/// A drag that leaves the load window reads the model file again, once; a
/// refused drag changes no stage's output and keeps the last good scenario.
#[test]
fn a_model_file_is_read_again_only_when_the_load_window_changes() {
    let mut m = model_in(FlowKind::ModelFile, false, false, Open::Nothing);
    assert_eq!(m.messages().error, None);
    let resolved = m.stage_runs().resolves;
    assert!(resolved >= 1, "the file was read to use it");
    let margin_m = clpt_ocean::region_margin_m(m.scenario());
    let g = m.scenario().goal;
    // Far enough that the box's edge crosses the next multiple of the margin.
    let far = [g[0] + 1.01 * margin_m, g[1]];
    let mut moved = m.scenario().clone();
    moved.goal = far;
    assert_ne!(
        clpt_ocean::load_window_m(m.scenario()),
        clpt_ocean::load_window_m(&moved)
    );
    let before = m.stage_runs();
    let _ = m.apply(Action::MoveMarker(Marker::Goal, far));
    // Either accepted on the new window or refused (outside the file's water); the file was read once.
    assert_eq!(m.stage_runs().resolves, before.resolves + 1);
    if m.messages().error.is_some() {
        assert_eq!(m.scenario().goal, g, "a refused drag keeps the last good goal");
    } else {
        assert_eq!(m.scenario().goal, far);
    }
    // Moving back inside the first window reads it again (one grid is kept), and not twice.
    let before = m.stage_runs();
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [g[0] + 10.0, g[1]]));
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [g[0] + 20.0, g[1]]));
    assert!(m.stage_runs().resolves - before.resolves <= 1);
    assert_eq!(m.messages().error, None);
}

/// With the coastline loaded, *Use as the model flow* places the start and
/// the goal where both sources of land say water: the model file's own mask
/// and the coastline (the engine refuses a start or goal on either).
#[test]
fn a_model_file_with_the_coastline_is_placed_in_water_by_both_sources() {
    let m = model_in(FlowKind::ModelFile, false, true, Open::Nothing);
    assert_eq!(m.messages().error, None);
    let s = m.scenario();
    let origin = s.origin.expect("an origin on the file's grid");
    let land = m.land().expect("the coastline");
    let clpt_engine::ModelFlowField::Gridded(grid) = &m.prepared().flow else {
        panic!("the file is a gridded flow")
    };
    for p in [s.start, s.goal] {
        let p = clpt_engine::Vec2::new(p[0], p[1]);
        let (lat, lon) = origin.lat_lon_from_local(p);
        assert!(!land.contains_lat_lon(lat, lon), "{p:?} is off the coastline");
        assert!(!grid.is_land(p), "{p:?} is water in the model's mask");
    }
}
