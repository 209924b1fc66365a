//! The app's UI path, measured natively without a window: what happens when
//! the user drags the goal — the recompute (the `MoveMarker` action:
//! simulation, bias estimate, link fragment) and a whole frame at 1280×720 (the recompute, egui
//! layout of every panel, and tessellation into triangles; only the GPU upload
//! is left out). Run with `cargo bench --bench ui_path`.

use clpt_engine::presets::PresetId;
use clpt_lab::{Action, ClptApp, Effect, Marker};

fn main() {
    divan::main();
}

const PRESETS: [&str; 3] = ["simulation-1", "simulation-2", "transect"];

/// An app showing `preset`, with a settled first frame.
fn app_with(preset: &str, ctx: &egui::Context) -> ClptApp {
    let mut app = ClptApp::default();
    let id = PresetId::from_name(preset).expect("a preset");
    app.apply(ctx, [Action::LoadPreset(id)]);
    assert_eq!(app.model.messages().error, None, "preset {preset}");
    let _ = ctx.run_ui(input(), |ui| app.shell_ui(ui));
    app
}

fn input() -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 720.0))),
        ..Default::default()
    }
}

/// The goal moved by `i` tens of metres (each iteration a new scenario).
fn goal_at(preset: &str, i: usize) -> [f64; 2] {
    let g = PresetId::from_name(preset).map_or([0.0, 0.0], |p| p.scenario().goal);
    [g[0] + 10.0 * (i % 50) as f64, g[1] - 5.0 * (i % 50) as f64]
}

#[divan::bench(args = PRESETS)]
fn recompute_after_goal_drag(b: divan::Bencher, preset: &str) {
    let ctx = egui::Context::default();
    let mut app = app_with(preset, &ctx);
    let mut i = 0usize;
    b.bench_local(|| {
        i += 1;
        let effects = app.model.apply(Action::MoveMarker(Marker::Goal, goal_at(preset, i)));
        assert!(matches!(effects.as_slice(), [Effect::SetFragment(_)]), "accepted");
        effects
    });
}

#[divan::bench(args = PRESETS)]
fn frame_while_dragging_goal(b: divan::Bencher, preset: &str) {
    let ctx = egui::Context::default();
    let mut app = app_with(preset, &ctx);
    let mut i = 0usize;
    b.bench_local(|| {
        i += 1;
        app.apply(&ctx, [Action::MoveMarker(Marker::Goal, goal_at(preset, i))]);
        let out = ctx.run_ui(input(), |ui| app.shell_ui(ui));
        ctx.tessellate(out.shapes, out.pixels_per_point).len()
    });
}

/// The work one frame does while a predictability map computes without a
/// map worker (the app's fallback): the model's slice of cells (`step_map`), 128 × 128 starts over 40 × 30 km, error at
/// arrival (on the kernel; for the transect, which has no arrival, the error
/// at 10 h), with the 1:10m coastline loaded as in the app. Compare with the
/// 16 ms of a 60 Hz frame.
#[divan::bench(args = PRESETS)]
fn map_slice_per_frame(b: divan::Bencher, preset: &str) {
    use clpt_engine::studies::predictability::{MapSpec, Metric, Vary};
    let ctx = egui::Context::default();
    let mut app = app_with(preset, &ctx);
    let land = clpt_lab::LandAsset::decode(include_bytes!("../assets/coast/land-10m.bin").to_vec()).expect("asset");
    let _ = app.model.apply(Action::LandLoaded(land));
    assert!(
        app.model.prepared().land.is_some(),
        "{preset}: the coastline is applied"
    );
    let g = PresetId::from_name(preset).map_or([0.0, 0.0], |p| p.scenario().goal);
    let spec = MapSpec {
        nx: 128,
        ny: 128,
        extent_m: [g[0] - 35_000.0, g[0] + 5_000.0, g[1] - 10_000.0, g[1] + 20_000.0],
        vary: Vary::Start,
        metric: if preset == "transect" {
            Metric::ErrorAt { t_s: 10.0 * 3600.0 }
        } else {
            Metric::ErrorAtArrival
        },
    };
    let _ = app.model.apply(Action::StartMap(spec));
    assert!(
        app.model.map().is_some_and(|m| m.on_kernel()),
        "{preset}: the map runs on the kernel"
    );
    b.bench_local(|| {
        let _ = app.model.step_map();
        if app.model.map().is_some_and(|m| m.is_done()) {
            let _ = app.model.apply(Action::StartMap(spec));
        }
    });
}

/// The cases of the drag recompute by stage: a constant flow (Simulation I),
/// a model file as F_M (the sample file's surface layer) and the transect with
/// the 1:10m coastline.
const STAGED: [&str; 3] = ["constant-flow", "model-file", "transect-with-coastline"];

fn staged_app(case: &str, ctx: &egui::Context) -> ClptApp {
    let mut app = app_with(
        if case == "transect-with-coastline" {
            "transect"
        } else {
            "simulation-1"
        },
        ctx,
    );
    match case {
        "model-file" => app.apply(
            ctx,
            [
                Action::Import {
                    name: "cmems-like-uovo.nc".into(),
                    bytes: include_bytes!("../assets/samples/cmems-like-uovo.nc").to_vec(),
                },
                Action::UseOceanModel {
                    layer: "surface".into(),
                    start_time: None,
                    velocity: None,
                    coastline: true,
                },
            ],
        ),
        "transect-with-coastline" => {
            let land =
                clpt_lab::LandAsset::decode(include_bytes!("../assets/coast/land-10m.bin").to_vec()).expect("asset");
            app.apply(ctx, [Action::LandLoaded(land)]);
        }
        _ => {}
    }
    assert_eq!(app.model.messages().error, None, "{case}");
    app
}

/// A goal drag's recompute (the `MoveMarker` action) in each case, and the
/// stages it ran again, per drag (printed once the bench is done): a drag
/// inside the model file's load window reads no file.
#[divan::bench(args = STAGED)]
fn drag_recompute_by_stage(b: divan::Bencher, case: &str) {
    let ctx = egui::Context::default();
    let mut app = staged_app(case, &ctx);
    let goal = app.model.scenario().goal;
    let before = app.model.stage_runs();
    let mut drags = 0u64;
    b.bench_local(|| {
        drags += 1;
        let i = (drags % 50) as f64;
        app.model.apply(Action::MoveMarker(
            Marker::Goal,
            [goal[0] + 10.0 * i, goal[1] - 5.0 * i],
        ))
    });
    let after = app.model.stage_runs();
    let per = |a: u64, b: u64| (a - b) as f64 / drags.max(1) as f64;
    eprintln!(
        "{case}: per drag {:.2} file reads, {:.2} prepares, {:.2} simulations, {:.2} derivations ({drags} drags)",
        per(after.resolves, before.resolves),
        per(after.prepares, before.prepares),
        per(after.simulations, before.simulations),
        per(after.derives, before.derives),
    );
}

/// The simulation alone on each case's prepared scenario (the part of the
/// drag recompute that is the engine's run).
#[divan::bench(args = STAGED)]
fn simulation_by_case(b: divan::Bencher, case: &str) {
    let ctx = egui::Context::default();
    let app = staged_app(case, &ctx);
    let p = app.model.prepared().clone();
    b.bench_local(|| clpt_engine::simulation::simulate::simulate_prepared(&p).map(|r| r.len()));
}
