//! UI tests of the app shell with egui_kittest (headless, no GPU): it boots,
//! publishes the test hook, lets the user drag markers without panning the
//! map, loads presets, and refuses bad values while keeping the last good
//! scenario.

use clpt_engine::presets::PresetId;
use clpt_lab::{Action, ClptApp, Source};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable};

mod common;
use common::*;

/// The goal's and the start's screen positions, once the map is drawn.
fn marker_px(app: &ClptApp) -> Option<([f32; 2], [f32; 2])> {
    let m = app.view.map.screen;
    Some((m.goal?, m.start?))
}

fn harness() -> Harness<'static, ClptApp> {
    let mut h = Harness::builder()
        .with_size([1280.0, 720.0])
        .build_eframe(|cc| ClptApp::new(cc));
    h.run();
    h
}

/// The virtual vehicle a quarter of the way through the run (before arrival).
fn early_virtual(app: &ClptApp) -> clpt_engine::base::geom::Vec2 {
    let run = app.model.run();
    run.virtual_m[run.len() / 4]
}

#[test]
fn shell_boots_with_layout_and_hook() {
    let h = harness();
    h.get_by_label("CLPT Lab");
    h.get_by_label("Scenario");
    h.get_by_role_and_label(Role::TextInput, "speed");
    let app = h.state();
    assert!(app.model.run().len() > 1, "the default scenario simulates");
    let (goal, start) = marker_px(app).expect("markers drawn");
    assert!(goal.iter().chain(&start).all(|v| v.is_finite()));
    // The map is in the central area: right of the controls, above the error plot.
    assert!(
        goal[0] > 250.0 && goal[0] < 1280.0 && goal[1] > 30.0 && goal[1] < 720.0,
        "goal at {goal:?}"
    );
    let state: serde_json::Value = serde_json::from_str(&clpt_lab::hook::state_json()).unwrap();
    for key in ["goal", "start", "speed", "model_flow", "bias"] {
        assert!(state.get(key).is_some(), "hook state lacks {key}: {state}");
    }
    assert_eq!(clpt_lab::hook::screen_pos("goal"), Some(goal));
    assert_eq!(clpt_lab::hook::screen_pos("nothing"), None);
}

fn drag(h: &mut Harness<'static, ClptApp>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    for i in 1..=4 {
        h.hover_at(from + (to - from) * (i as f32 / 4.0));
        h.step();
    }
    h.drop_at(to);
    h.run();
}

#[test]
fn dragging_markers_moves_them_not_the_map() {
    for (which, idx) in [("goal", 0usize), ("start", 1usize)] {
        let mut h = harness();
        let before = h.state().model.scenario().clone();
        let run_before = early_virtual(h.state());
        let (g_px, s_px) = marker_px(h.state()).unwrap();
        // Pixels per km from the two markers' separation.
        let d_px = ((g_px[0] - s_px[0]).powi(2) + (g_px[1] - s_px[1]).powi(2)).sqrt() as f64;
        let d_km =
            ((before.goal[0] - before.start[0]).powi(2) + (before.goal[1] - before.start[1]).powi(2)).sqrt() / 1000.0;
        let px_per_km = d_px / d_km;
        let (grab, other) = if idx == 0 { (g_px, s_px) } else { (s_px, g_px) };
        let from = egui::pos2(grab[0], grab[1]);
        let to = from + egui::vec2(-40.0, 30.0);
        drag(&mut h, from, to);
        let after = h.state().model.scenario().clone();
        let (moved, fixed_before, fixed_after) = if idx == 0 {
            (
                (after.goal[0] - before.goal[0], after.goal[1] - before.goal[1]),
                before.start,
                after.start,
            )
        } else {
            (
                (after.start[0] - before.start[0], after.start[1] - before.start[1]),
                before.goal,
                after.goal,
            )
        };
        let want = (-40.0 / px_per_km * 1000.0, -30.0 / px_per_km * 1000.0);
        assert!(
            (moved.0 - want.0).abs() < 0.05 * want.0.abs() + 20.0,
            "{which} east moved {} m, want {}",
            moved.0,
            want.0
        );
        assert!(
            (moved.1 - want.1).abs() < 0.05 * want.1.abs() + 20.0,
            "{which} north moved {} m, want {}",
            moved.1,
            want.1
        );
        assert_eq!(fixed_before, fixed_after, "the other marker stays");
        // The map did not pan: the other marker is where it was on screen.
        let (g2, s2) = marker_px(h.state()).unwrap();
        let other_after = if idx == 0 { s2 } else { g2 };
        assert!(
            (other_after[0] - other[0]).abs() < 1.0 && (other_after[1] - other[1]).abs() < 1.0,
            "map panned: {other:?} → {other_after:?}"
        );
        assert!(
            (early_virtual(h.state()) - run_before).norm() > 100.0,
            "the run was recomputed"
        );
        assert!(h.state().view.map.dragging.is_none());
        // The marker followed the pointer.
        let (g3, s3) = marker_px(h.state()).unwrap();
        let grabbed_after = if idx == 0 { g3 } else { s3 };
        assert!(
            (grabbed_after[0] - to.x).abs() < 1.5 && (grabbed_after[1] - to.y).abs() < 1.5,
            "{which} at {grabbed_after:?}, pointer at {to:?}"
        );
    }
}

#[test]
fn presets_load_from_the_picker() {
    let mut h = harness();
    h.get_by_label("preset").click();
    h.run();
    h.get_by_label("Simulation II").click();
    h.run();
    assert_eq!(h.state().model.source(), &Source::Preset(PresetId::Simulation2));
    assert_eq!(h.state().model.scenario(), &PresetId::Simulation2.scenario());
    for id in PresetId::ALL {
        act(&mut h, Action::LoadPreset(id));
        assert_eq!(h.state().model.scenario(), &id.scenario(), "{id}");
        assert_eq!(h.state().model.messages().error, None, "{id}");
        h.run();
        assert!(marker_px(h.state()).is_some());
    }
}

#[test]
fn refused_values_keep_the_last_good_scenario() {
    let mut h = harness();
    let good = h.state().model.scenario().clone();
    h.get_by_role_and_label(Role::TextInput, "speed").focus();
    h.run();
    h.get_by_role_and_label(Role::TextInput, "speed").type_text("x");
    h.run();
    assert_eq!(
        h.get_by_role_and_label(Role::TextInput, "speed").value().as_deref(),
        Some("0.24x")
    );
    h.key_press(egui::Key::Enter);
    h.run();
    let err = h.state().model.messages().error.clone().expect("refused");
    assert!(err.contains("speed") && err.contains("m/s"), "{err}");
    assert_eq!(h.state().model.scenario(), &good);

    // A value in the field's range that the engine refuses: the start inside the arrival radius.
    let radius = h.get_by_role_and_label(Role::TextInput, "arrival radius");
    radius.focus();
    h.run();
    for _ in 0..6 {
        h.key_press(egui::Key::Backspace);
    }
    h.get_by_role_and_label(Role::TextInput, "arrival radius")
        .type_text("30000");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    let err = h.state().model.messages().error.clone().expect("refused by the engine");
    assert!(err.contains("start") && err.contains("arrival radius"), "{err}");
    assert_eq!(h.state().model.scenario(), &good);
    assert!(h.state().model.run().len() > 1);
}

/// Runs frames (at most `max_frames`) until the ensemble, computed a batch per frame, is done.
fn run_until_ensemble_done(h: &mut Harness<'static, ClptApp>, max_frames: usize) {
    for _ in 0..max_frames / 5 {
        h.run_steps(5);
        if h.state().model.ensemble().is_some_and(|j| j.done >= j.total) {
            break;
        }
    }
}

#[test]
fn every_panel_renders_with_the_bundled_fonts() {
    // kittest panics on a glyph the fonts lack: open the teaching panel and
    // show each preset (sampled control, closed form or not, ensemble on).
    let mut h = harness();
    h.get_by_label("What you are seeing").click();
    h.run();
    for name in PresetId::ALL {
        act(&mut h, Action::LoadPreset(name));
        act(&mut h, Action::SetEnsembleMembers(300));
        // The ensemble is computed a batch per frame: it keeps repainting until done.
        run_until_ensemble_done(&mut h, 500);
        let app = h.state();
        let job = app.model.ensemble().expect("an ensemble was started");
        assert!(job.error.is_none(), "{name}: {:?}", job.error);
        assert_eq!(job.done, job.total, "{name}: the ensemble completes across frames");
    }
}

#[test]
fn files_import_and_refuse_by_name() {
    let mut h = harness();
    let good = h.state().model.scenario().clone();
    // A refused scenario file names the field and keeps the scenario.
    let err = import(&mut h, "bad.json", br#"{"speed": -1}"#).expect("refused");
    assert!(err.contains("bad.json") && err.contains("goal"), "{err}");
    assert_eq!(h.state().model.scenario(), &good);
    // The shipped example files load.
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario = std::fs::read(format!("{root}/assets/scenario-simulation-1.json")).unwrap();
    assert_eq!(import(&mut h, "scenario-simulation-1.json", &scenario), None);
    assert_eq!(h.state().model.scenario().duration_s, 50_400.0);
    let series = std::fs::read(format!("{root}/assets/flow-error-7d.csv")).unwrap();
    assert_eq!(import(&mut h, "flow-error-7d.csv", &series), None);
    let fit = h.state().model.imported_fit().unwrap().fit.clone();
    assert!((fit.mean[0] + 0.0764).abs() < 0.005, "{:?}", fit.mean);
    assert!(fit.constituents.iter().any(|c| c.name == "M2"));
    // The example track is in lat/lon: it needs the scenario's origin (the preset has one).
    act(&mut h, Action::LoadPreset(PresetId::Simulation1));
    let track = std::fs::read(format!("{root}/assets/glider-track.csv")).unwrap();
    assert_eq!(import(&mut h, "glider-track.csv", &track), None);
    let cmp = h.state().model.track().unwrap().comparison.clone();
    assert_eq!(cmp.fixes.len(), 5);
    assert!(cmp.bias.is_some());
    // Glider files: the flow error at the glider is shown, and its mean becomes the bias by a click.
    let dir = format!("{root}/crates/clpt_glider/tests/data/ngdac");
    for t in ["060000", "093000", "130000", "163000", "200000", "233000"] {
        let name = format!("synthglider-20261201T{t}Z.nc");
        let bytes = std::fs::read(format!("{dir}/{name}")).unwrap();
        assert_eq!(import(&mut h, &name, &bytes), None);
    }
    let fe = h.state().model.glider_flow_error().expect("a flow error");
    let mean = fe.mean_m_s.unwrap();
    h.run();
    h.get_by_label_contains(&format!(
        "flow error at the glider (its current − F_M there and then): 6 samples, mean ({:.3}, {:.3}) m/s",
        mean.x, mean.y
    ));
    // The run is the deployment's; its files do not say where the glider was going, so the panel asks
    // and nothing is estimated from the fixes until the goal is set.
    h.get_by_label_contains("The run is the deployment's: from fix 1 of 12");
    h.get_by_label_contains("Where was the glider going? Its files do not say");
    h.get_by_label_contains("The track's fixes are not this run's, so nothing is estimated from them");
    h.get_by_label_contains("Drag the goal to where the glider was going");
    assert!(h.state().model.track().unwrap().comparison.bias.is_none());
    for (label, text) in [("goal lat", "33.6"), ("goal lon", "-78.6")] {
        h.get_by_role_and_label(Role::TextInput, label).scroll_to_me();
        h.run_steps(2);
        h.get_by_role_and_label(Role::TextInput, label).focus();
        h.run_steps(2);
        h.get_by_role_and_label(Role::TextInput, label).type_text(text);
        h.run_steps(2);
    }
    click_button(&mut h, "Set goal");
    assert_eq!(h.state().model.messages().error, None);
    let origin = h.state().model.scenario().origin.unwrap();
    let goal = origin.local_from_lat_lon(33.6, -78.6);
    assert_eq!(h.state().model.scenario().goal, [goal.x, goal.y]);
    h.get_by_label_contains("goal 33.6000° N, 78.6000° W: given by you");
    assert!(h.state().model.track().unwrap().comparison.bias.is_some());
    // The run starts at the chosen fix (the first by default): its time is t = 0.
    let first = h.state().model.glider().unwrap().fix_times_unix_s[0];
    h.get_by_label_contains(&format!("of 12 ({})", clpt_glider::times::iso8601_from_unix(first)));
    click_button(&mut h, "Start the run here");
    assert_eq!(
        h.state().model.scenario().start_time.as_deref(),
        Some(clpt_glider::times::iso8601_from_unix(first).as_str())
    );
    assert_eq!(h.state().model.track().unwrap().fixes[0].t_s, 0.0);
    click_button(&mut h, "Compare predictions at the fixes");
    let c = h
        .state()
        .model
        .fix_comparison()
        .expect("computed")
        .clone()
        .expect("a comparison");
    let rms = c.predictions[0].rms_m.expect("(a) predicts");
    h.get_by_label_contains(&format!("{rms:.0} m over {} fixes", c.predictions[0].fixes_used));
    h.get_by_label_contains("(b) harmonic forecast from before");
    h.get_by_role_and_label(Role::Button, "Use the mean as the bias")
        .scroll_to_me();
    h.run_steps(4);
    h.get_by_role_and_label(Role::Button, "Use the mean as the bias")
        .click();
    h.run_steps(4);
    assert_eq!(
        h.state().model.scenario().bias,
        clpt_engine::Bias::Constant {
            velocity: [mean.x, mean.y]
        }
    );
    act(&mut h, Action::ClearGlider);
    // A malformed CSV names the line.
    let err = import(&mut h, "t.csv", b"t_s,x_m,y_m\n0,1,2\n10,oops,3\n").expect("refused");
    assert!(err.contains("line 3"), "{err}");
    assert!(import(&mut h, "notes.txt", b"hello").is_some());
    h.run();
}

#[test]
fn links_round_trip_through_the_app() {
    let mut h = harness();
    let mut s = PresetId::Simulation2.scenario();
    s.goal = [1500.0, -250.0];
    let fragment = clpt_engine::export::share::fragment_from_scenario(&s);
    let app = h.state_mut();
    assert_eq!(
        app.model.open_link(&format!("#{fragment}")),
        clpt_lab::LinkOutcome::Loaded
    );
    assert_eq!(app.model.scenario(), &s);
    assert!(app.share_link().ends_with(&fragment));
    assert_eq!(app.model.open_link("#dev"), clpt_lab::LinkOutcome::NotALink);
    assert_eq!(app.model.open_link("#s1.broken"), clpt_lab::LinkOutcome::Refused);
    assert!(app.model.messages().error.clone().unwrap().contains("link"));
    assert_eq!(app.model.scenario(), &s, "a refused link keeps the scenario");
    assert_eq!(app.model.open_link("#s9.AAAA"), clpt_lab::LinkOutcome::Refused);
    h.run();
}

#[test]
fn snapshots_of_the_main_views_in_both_themes() {
    // Rendered on the CPU (wgpu on Mesa llvmpipe) and compared with the
    // images in tests/snapshots; `UPDATE_SNAPSHOTS=1 cargo test --test app`
    // rewrites them after an intended change of the look.
    if !renderer_matches(&renderer().1) {
        return;
    }
    let mut results = egui_kittest::SnapshotResults::new();
    for (theme, tag) in [(egui::Theme::Light, "light"), (egui::Theme::Dark, "dark")] {
        let mut h = harness_sized([1280.0, 720.0], theme);
        assert_eq!(h.ctx.theme(), theme);
        h.snapshot(format!("main_{tag}"));
        act(&mut h, Action::LoadPreset(PresetId::Transect));
        h.run_steps(4);
        h.snapshot(format!("transect_{tag}"));
        // Scroll the panel to the header, open it, and scroll its text into view.
        h.get_by_label("What you are seeing").scroll_to_me();
        h.run_steps(30);
        h.get_by_label("What you are seeing").click();
        h.run_steps(30);
        h.get_by_label_contains("Transect: on arrival").scroll_to_me();
        h.run_steps(30);
        h.snapshot(format!("teaching_{tag}"));
        results.extend_harness(&mut h);

        let mut phone = harness_sized([390.0, 844.0], theme);
        phone.snapshot(format!("phone_map_{tag}"));
        phone.get_by_label("Controls").click();
        phone.run_steps(4);
        phone.snapshot(format!("phone_controls_{tag}"));
        results.extend_harness(&mut phone);
    }
    results.unwrap();
}

#[test]
fn phone_width_shows_map_or_controls_by_turns() {
    let mut h = harness_sized([390.0, 844.0], egui::Theme::Light);
    // The map has the whole width: both markers are on screen, left to right.
    let (goal, start) = marker_px(h.state()).expect("map drawn");
    for p in [goal, start] {
        assert!(
            p[0] > 0.0 && p[0] < 390.0 && p[1] > 0.0 && p[1] < 844.0,
            "marker at {p:?}"
        );
    }
    assert!(
        goal[0] - start[0] > 200.0,
        "the map spans the width: {start:?} → {goal:?}"
    );
    assert!(h.query_by_role_and_label(Role::TextInput, "speed").is_none());
    // A drag on the narrow map still moves the goal.
    let before = h.state().model.scenario().goal;
    drag(
        &mut h,
        egui::pos2(goal[0], goal[1]),
        egui::pos2(goal[0] - 30.0, goal[1] + 20.0),
    );
    assert_ne!(h.state().model.scenario().goal, before);
    // The controls view offers the fields and keeps the scenario.
    let moved = h.state().model.scenario().clone();
    h.get_by_label("Controls").click();
    h.run_steps(4);
    h.get_by_role_and_label(Role::TextInput, "speed");
    assert_eq!(h.state().model.scenario(), &moved);
    assert!(
        marker_px(h.state()).is_none(),
        "no stale marker positions while the map is hidden"
    );
    assert_eq!(clpt_lab::hook::screen_pos("goal"), None);
    h.get_by_label("Map").click();
    h.run_steps(4);
    assert!(h.query_by_role_and_label(Role::TextInput, "speed").is_none());
}

#[test]
fn dragging_the_transect_end_changes_the_switches() {
    let mut h = harness();
    act(&mut h, Action::LoadPreset(PresetId::Transect));
    h.run_steps(4);
    let before = h.state().model.scenario().clone();
    let switches_before = h.state().model.run().switches_virtual_s.clone();
    assert!(switches_before.len() >= 2);
    let end = h.state().view.map.screen.transect_end.expect("transect end drawn");
    assert_eq!(clpt_lab::hook::screen_pos("transect_end"), Some(end));
    let from = egui::pos2(end[0], end[1]);
    drag(&mut h, from, from + egui::vec2(-25.0, -25.0));
    let after = h.state().model.scenario().clone();
    let (e0, e1) = (before.transect_end.unwrap(), after.transect_end.unwrap());
    assert!(e1[0] < e0[0] - 100.0 && e1[1] > e0[1] + 100.0, "{e0:?} → {e1:?}");
    assert_eq!(after.goal, before.goal);
    let switches_after = &h.state().model.run().switches_virtual_s;
    assert!(
        (switches_after[1] - switches_before[1]).abs() > 60.0,
        "the second switch moved: {switches_before:?} → {switches_after:?}"
    );
}

#[test]
fn tidal_constituents_are_editable_and_checked() {
    let mut h = harness();
    act(&mut h, Action::LoadPreset(PresetId::Simulation2));
    h.run();
    let header = h.get_by_label("F_M tidal constituents (2)");
    header.scroll_to_me();
    h.run_steps(30);
    h.get_by_label("F_M tidal constituents (2)").click();
    h.run_steps(10);
    let z_before = early_virtual(h.state());
    set_field(&mut h, "F_M M2 semi-major", "0.2");
    let app = h.state();
    assert_eq!(app.model.messages().error, None);
    let clpt_engine::ModelFlow::Tidal { constituents, .. } = &app.model.scenario().model_flow else {
        panic!("still tidal")
    };
    assert_eq!(constituents[0].major, 0.2);
    assert!((early_virtual(app) - z_before).norm() > 10.0, "the run was recomputed");
    // |minor| > major is refused by the engine, naming the field; the scenario stays.
    let good = h.state().model.scenario().clone();
    set_field(&mut h, "F_M K1 semi-minor (+ ccw)", "0.5");
    let err = h.state().model.messages().error.clone().expect("refused");
    assert!(err.contains("constituents[1].minor"), "{err}");
    assert_eq!(h.state().model.scenario(), &good);
    // The amplitude gradient is in 1/km and refused beyond its range.
    set_field(&mut h, "amplitude gradient east", "0.5");
    let clpt_engine::ModelFlow::Tidal {
        amplitude_gradient_per_m,
        ..
    } = &h.state().model.scenario().model_flow
    else {
        panic!("still tidal")
    };
    assert!((amplitude_gradient_per_m[0] - 5e-4).abs() < 1e-12);
    set_field(&mut h, "amplitude gradient east", "7");
    let err = h.state().model.messages().error.clone().expect("refused by the field");
    assert!(err.contains("amplitude gradient east") && err.contains("1/km"), "{err}");
}

#[test]
fn ensembles_with_land_run_on_the_kernel_even_for_long_runs() {
    let mut h = harness();
    act(&mut h, Action::LoadPreset(PresetId::Transect));
    assert!(h.state().model.prepared().land.is_some(), "the coastline is loaded");
    act(&mut h, Action::SetEnsembleMembers(12));
    run_until_ensemble_done(&mut h, 100);
    let job = h.state().model.ensemble().expect("started");
    assert_eq!((job.done, job.error.clone()), (12, None));
    // 48 h at 1 s is 172,800 steps per member: the kernel strands members with
    // land, so long runs are computed too (member by member they were refused).
    let mut s = h.state().model.scenario().clone();
    s.dt_s = 1.0;
    act(&mut h, Action::SetScenario(Box::new(s)));
    assert_eq!(h.state().model.scenario().dt_s, 1.0);
    run_until_ensemble_done(&mut h, 100);
    let job = h.state().model.ensemble().expect("started again");
    assert_eq!((job.done, job.error.clone()), (12, None));
    assert_eq!(job.snapshots.last().copied(), Some(172_800));
}

#[test]
fn every_save_button_writes_what_the_app_shows() {
    let mut h = Harness::builder()
        .with_size([1280.0, 720.0])
        .renderer(renderer().0)
        .build_eframe(|cc| ClptApp::new(cc));
    h.run();
    let dir = save_dir("exports");
    h.state_mut().platform.save_dir = dir.clone();
    act(&mut h, Action::LoadPreset(PresetId::FieldCase));
    act(&mut h, Action::SetEnsembleMembers(40));
    run_until_ensemble_done(&mut h, 200);

    click_button(&mut h, "Save scenario");
    let text = std::fs::read_to_string(dir.join("clpt-scenario.json")).expect("saved scenario");
    assert_eq!(
        &clpt_engine::Scenario::from_json(&text).unwrap(),
        h.state().model.scenario()
    );

    click_button(&mut h, "Save series CSV");
    let csv = std::fs::read_to_string(dir.join("clpt-series.csv")).expect("saved series");
    assert_eq!(csv, clpt_engine::simulation::output::run_to_csv(h.state().model.run()));
    assert!(
        csv.lines().filter(|l| !l.ends_with(",,")).count() > 8,
        "fix rows are filled"
    );

    click_button(&mut h, "Save ensemble CSV");
    let csv = std::fs::read_to_string(dir.join("clpt-ensemble.csv")).expect("saved ensemble");
    let model = &h.state().model;
    let job = model.ensemble().unwrap();
    let j = job
        .nearest_snapshot(&model.run().times_s, model.clock().time_s)
        .unwrap();
    let t_s = model.run().times_s[job.snapshots[j]];
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(csv.lines().next(), Some("member,t_s,x_m,y_m"));
    assert_eq!(rows.len(), 40);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[..2], [i as f64, t_s]);
        assert_eq!([r[2], r[3]], [job.positions[j].0[i], job.positions[j].1[i]]);
    }

    click_button(&mut h, "Save PNG");
    h.run_steps(4);
    let png = std::fs::read(dir.join("clpt-lab.png")).expect("saved PNG");
    let image = image::load_from_memory(&png).expect("a PNG");
    assert_eq!((image.width(), image.height()), (1280, 720));
    let notice = h.state().model.messages().notice.clone().unwrap_or_default();
    assert!(notice.contains("clpt-lab.png"), "{notice}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn copy_link_puts_the_scenarios_link_on_the_clipboard() {
    let mut h = harness();
    h.get_by_role_and_label(Role::Button, "Copy link").click();
    h.step();
    let copied: Vec<String> = h
        .output()
        .platform_output
        .commands
        .iter()
        .filter_map(|c| match c {
            egui::OutputCommand::CopyText(t) => Some(t.clone()),
            _ => None,
        })
        .collect();
    let [link] = copied.as_slice() else {
        panic!("one copy: {copied:?}")
    };
    let scenario = clpt_engine::export::share::scenario_from_fragment(link).unwrap();
    assert_eq!(&scenario, h.state().model.scenario());
    h.run();
    assert_eq!(
        h.state().model.messages().notice.as_deref(),
        Some("Link copied to the clipboard.")
    );
}

#[test]
fn the_teaching_text_states_the_along_track_terms_with_their_live_values() {
    let mut h = harness();
    h.get_by_label("What you are seeing").scroll_to_me();
    h.run_steps(10);
    h.get_by_label("What you are seeing").click();
    h.run_steps(10);
    let node = h.get_by_label_contains("Now, at t =");
    let text = node
        .accesskit_node()
        .label()
        .or_else(|| node.value())
        .unwrap_or_default();
    // The numbers, from the matrix form of eq. 27 (independent of the component formulas the panel uses).
    let model = &h.state().model;
    let cf = model.run().closed_form.expect("Simulation I has the closed form");
    let f = model.prepared().bias.as_constant().unwrap();
    let t_s = model.clock().time_s;
    let e_t = cf.error(t_s, f).unwrap().dot(&cf.t);
    let linear = t_s * f.dot(&cf.t);
    let numbers: Vec<f64> = text
        .split(|c: char| !(c.is_ascii_digit() || c == '-' || c == '.'))
        .filter_map(|w| w.trim_end_matches('.').parse().ok())
        .collect();
    // t (h), t f_T (m), the cross-track term (m), its share (%), e·T (m).
    assert_eq!(numbers.len(), 5, "{text}");
    assert!((numbers[0] - t_s / 3600.0).abs() < 0.006, "{text}");
    assert!((numbers[1] - linear).abs() <= 0.5, "{text}: t f_T = {linear}");
    assert!((numbers[2] - (e_t - linear)).abs() <= 0.5, "{text}");
    assert!(
        (numbers[3] - 100.0 * ((e_t - linear) / linear).abs()).abs() <= 0.5,
        "{text}"
    );
    assert!((numbers[4] - e_t).abs() <= 0.5, "{text}");
    // The coupling term is not negligible (8 % of t f_T at 10 h in Simulation I): "e·T grows like t f_T" was not exact.
    assert!(numbers[3] > 1.0, "{text}");
    // The linearization's gap at the cursor, in metres and as a share of |e|, from the run.
    let k = model.sample_now();
    let (obs, lin) = (model.run().err_obs(k), model.run().err_lin_m[k].expect("linearized"));
    let gap_m = (lin - obs).norm();
    h.get_by_label_contains(&format!(
        "the green and the orange error differ by {gap_m:.0} m, {:.1} % of |e| = {:.0} m.",
        100.0 * gap_m / obs.norm(),
        obs.norm()
    ));
}

#[test]
fn the_coastline_is_loaded_drawn_and_strands_a_glider() {
    let mut h = harness_sized([1280.0, 720.0], egui::Theme::Light);
    assert!(
        h.state().model.land().is_some(),
        "the desktop app reads assets/coast/land-10m.bin"
    );
    // A bias of 0.49 m/s toward the coast: the real glider is carried ashore near Myrtle Beach.
    let mut s = PresetId::Simulation1.scenario();
    s.bias = clpt_engine::Bias::Constant {
        velocity: [-0.35, 0.35],
    };
    s.duration_s = 48.0 * 3600.0;
    let fragment = clpt_engine::export::share::fragment_from_scenario(&s);
    assert_eq!(h.state_mut().model.open_link(&fragment), clpt_lab::LinkOutcome::Loaded);
    h.run_steps(6);
    assert!(h.state().model.run().stranded_real.is_some());
    h.get_by_label_contains("the real glider stranded on the coast at t =");
    if renderer_matches(&renderer().1) {
        let mut results = egui_kittest::SnapshotResults::new();
        h.snapshot("coast_light");
        let mut dark = harness_sized([1280.0, 720.0], egui::Theme::Dark);
        dark.state_mut().model.open_link(&fragment);
        dark.run_steps(6);
        dark.snapshot("coast_dark");
        results.extend_harness(&mut h);
        results.extend_harness(&mut dark);
        results.unwrap();
    }
}

fn lesson_id(h: &Harness<'static, ClptApp>) -> Option<String> {
    h.state().model.current_lesson().map(|(_, l)| l.id.clone())
}

#[test]
fn lessons_are_opened_and_their_tasks_checked_through_the_ui() {
    let mut h = harness();
    h.get_by_label_contains("Lessons (0 of").click();
    h.run();
    h.get_by_label_contains("1. No bias, no error").click();
    h.run();
    assert_eq!(lesson_id(&h).as_deref(), Some("no-bias"));
    h.get_by_label_contains("not yet: now 0 m at 10.0 h");
    // A bias too small leaves the task open; a larger one solves it.
    set_field(&mut h, "f east", "0.01");
    h.get_by_label_contains("not yet:");
    set_field(&mut h, "f east", "-0.08");
    h.get_by_label_contains("Solved (");
    assert!(
        h.state()
            .model
            .lesson_progress()
            .solved
            .contains(&"no-bias".to_string())
    );

    click_button(&mut h, "Next");
    assert_eq!(lesson_id(&h).as_deref(), Some("along-track"));
    set_field(&mut h, "f north", "0.05");
    h.get_by_label_contains("not yet: real arrives");
    set_field(&mut h, "f north", "0");
    set_field(&mut h, "f east", "0.05");
    h.get_by_label_contains("Solved (");

    click_button(&mut h, "Next");
    assert_eq!(lesson_id(&h).as_deref(), Some("cross-track"));
    set_field(&mut h, "f north", "0");
    assert_eq!(
        h.state().model.scenario().bias,
        clpt_engine::Bias::Constant { velocity: [0.0, 0.0] },
        "{:?}",
        h.state().model.messages()
    );
    h.get_by_label_contains("not yet:");
    set_field(&mut h, "f east", "0.05");
    assert_eq!(
        h.state().model.scenario().bias,
        clpt_engine::Bias::Constant { velocity: [0.05, 0.0] },
        "{:?}",
        h.state().model.lesson_status()
    );
    h.get_by_label_contains("Solved (");

    click_button(&mut h, "Next");
    assert_eq!(lesson_id(&h).as_deref(), Some("horizon"));
    set_field(&mut h, "goal east", "-10");
    h.get_by_label_contains("not yet: now r₀/β");
    set_field(&mut h, "goal east", "30");
    set_field(&mut h, "goal north", "-12");
    h.get_by_label_contains("Solved (");

    click_button(&mut h, "Next");
    assert_eq!(lesson_id(&h).as_deref(), Some("tidal"));
    h.get_by_label_contains("not yet: the cursor is at 0.0 h");
    click_button(&mut h, "Play");
    for _ in 0..2000 {
        h.step();
        if h.state().model.clock().time_s >= 43_200.0 {
            break;
        }
    }
    click_button(&mut h, "Pause");
    h.get_by_label_contains("Solved (");

    click_button(&mut h, "Next");
    assert_eq!(lesson_id(&h).as_deref(), Some("sampled"));
    set_field(&mut h, "surfacing period", "3");
    h.get_by_label_contains("not yet:");
    set_field(&mut h, "surfacing period", "1");
    h.get_by_label_contains("Solved (");

    click_button(&mut h, "Next");
    assert_eq!(lesson_id(&h).as_deref(), Some("transect"));
    h.get_by_label_contains("not yet: now 0.01 h apart");
    set_field(&mut h, "f east", "0.03");
    set_field(&mut h, "f north", "-0.03");
    h.get_by_label_contains("Solved (now 1.3");

    // The model-file lesson fetches its sample file (here read from assets/samples) and waits for it.
    click_button(&mut h, "Next");
    h.run_steps(4);
    assert_eq!(lesson_id(&h).as_deref(), Some("model-file"));
    assert!(!h.state().model.lesson_waiting(), "{:?}", h.state().model.messages());
    h.get_by_label_contains("surface layer of an ocean-model file, cmems-like-uovo.nc");
    h.get_by_label_contains("not yet: a glider strands at");
    // The goal the task asks to drag is in the map, and the legend is not over it.
    assert_legend_clear(h.state());
    set_field(&mut h, "goal east", "5");
    set_field(&mut h, "goal north", "12");
    h.get_by_label_contains("Solved (no glider strands)");
    assert_eq!(h.state().model.lesson_progress().solved.len(), 8);
}

#[test]
fn the_challenge_runs_from_its_seed_through_the_ui() {
    let mut h = harness();
    h.get_by_label("Find the bias (challenge)").click();
    h.run();
    set_text(&mut h, "|f| up to (m/s)", "0.9");
    click_button(&mut h, "Start the challenge");
    h.get_by_label_contains("|f| up to: 0.9 is out of range; allowed");
    assert!(h.state().model.challenge().is_none(), "a refused range starts nothing");
    set_text(&mut h, "|f| up to (m/s)", "0.1");
    set_text(&mut h, "seed", "42");
    click_button(&mut h, "Start the challenge");
    let truth = h.state().model.challenge().expect("started").truth_m_s;
    let mut model = clpt_lab::Model::new();
    let _ = model.apply(Action::StartChallenge {
        seed: 42,
        max_bias_m_s: 0.1,
    });
    assert_eq!(
        model.challenge().unwrap().truth_m_s,
        truth,
        "the seed fixes the hidden bias"
    );
    // The fixes arrive as the run plays (2 h per second here): no score until the first.
    assert!(h.state().model.clock().playing);
    act(&mut h, Action::SetPlaying(false));
    h.run_steps(2);
    h.get_by_label_contains("0 of 20 fixes have arrived; the next at 1.0 h");
    assert!(h.query_by_label_contains("Score: RMS").is_none());
    act(&mut h, Action::SetTime(3.5 * 3600.0));
    h.run_steps(2);
    h.get_by_label_contains("3 of 20 fixes have arrived");
    h.get_by_label_contains("Score: RMS distance to the 3 fixes in");
    click_button(&mut h, "Reveal");
    h.get_by_label_contains("All 20 fixes are in.");
    h.get_by_label_contains(&format!("The hidden f: ({:.3}, {:.3}) m/s", truth.x, truth.y));
}

/// The map's legend lies outside the map's plot, and the markers inside it
/// (so the legend hides none of them); returns the plot's rect.
fn assert_legend_clear(app: &ClptApp) -> egui::Rect {
    let (plot, legend) = app.view.map.rects.expect("the map drawn");
    assert!(
        !plot.intersects(legend.shrink(0.5)),
        "the legend {legend:?} overlaps the map {plot:?}"
    );
    let (goal, start) = marker_px(app).expect("markers");
    for (name, p) in [("goal", goal), ("start", start)] {
        assert!(
            plot.contains(egui::pos2(p[0], p[1])),
            "{name} at {p:?} outside the map {plot:?}"
        );
    }
    plot
}

#[test]
fn presentation_mode_hides_the_controls_zooms_and_keeps_dragging() {
    let mut h = harness_sized([1280.0, 720.0], egui::Theme::Light);
    act(&mut h, Action::OpenLesson("cross-track".into()));
    h.run_steps(4);
    let (goal_before, _) = marker_px(h.state()).expect("markers");
    h.key_press(egui::Key::P);
    h.run_steps(6);
    assert!(h.state().view.presentation);
    assert_eq!(h.ctx.zoom_factor(), clpt_lab::ui::theme::PRESENTATION_ZOOM);
    assert!(
        h.query_by_role_and_label(Role::TextInput, "speed").is_none(),
        "the controls are hidden"
    );
    h.get_by_label_contains("Lesson 3 of");
    // The lesson sits beside the map, not over it; the legend below it. What each gets of the window:
    let plot = assert_legend_clear(h.state());
    let lesson = h.get_by_label_contains("Lesson 3 of").rect();
    assert!(
        lesson.max.x <= plot.min.x,
        "the lesson {lesson:?} is beside the map {plot:?}"
    );
    let window = h.ctx.content_rect();
    let share = |r: egui::Rect| 100.0 * r.area() / window.area();
    eprintln!(
        "presentation: the map's plot {:.0} % of the window ({:.0} × {:.0} points at zoom {}), the lesson's column {:.0} % of its width",
        share(plot),
        plot.width(),
        plot.height(),
        h.ctx.zoom_factor(),
        100.0 * plot.min.x / window.width(),
    );
    assert!(
        share(plot) >= 25.0,
        "the map keeps at least 25 % of the window: {:.0} %",
        share(plot)
    );
    // Dragging still works: the goal follows the pointer.
    let (goal, _) = marker_px(h.state()).expect("markers drawn in presentation mode");
    let before = h.state().model.scenario().goal;
    let to = egui::pos2(goal[0] - 60.0, goal[1] + 40.0);
    drag(&mut h, egui::pos2(goal[0], goal[1]), to);
    assert_ne!(h.state().model.scenario().goal, before, "the goal moved");
    let _ = goal_before;
    if renderer_matches(&renderer().1) {
        let mut results = egui_kittest::SnapshotResults::new();
        h.snapshot("present_light");
        let mut dark = harness_sized([1280.0, 720.0], egui::Theme::Dark);
        act(&mut dark, Action::OpenLesson("cross-track".into()));
        dark.run_steps(4);
        dark.get_by_label("Present").click();
        dark.run_steps(6);
        dark.snapshot("present_dark");
        results.extend_harness(&mut h);
        results.extend_harness(&mut dark);
        results.unwrap();
    }
    // And back: the zoom returns to 1 and the controls return.
    h.key_press(egui::Key::P);
    h.run_steps(6);
    assert_eq!(h.ctx.zoom_factor(), 1.0);
    h.get_by_role_and_label(Role::TextInput, "speed");
}

#[test]
fn the_real_glider_can_steer_with_its_own_dive_current() {
    let mut h = harness();
    act(&mut h, Action::LoadPreset(PresetId::FieldCase));
    h.run();
    h.get_by_label_contains("bias from the fixes:");
    let label = "real glider steers with its last dive's current";
    h.get_by_label(label).scroll_to_me();
    h.run_steps(4);
    h.get_by_label(label).click();
    h.run_steps(4);
    let s = h.state().model.scenario().clone();
    assert_eq!(
        s.real_steering,
        clpt_engine::scenario::RealSteering::PreviousDiveCurrent
    );
    h.get_by_label_contains("Both gliders steer with their dive currents");
    // The constant-bias estimate follows the glider's own controller: shown, and it is the engine's.
    h.get_by_label_contains("bias from the fixes:");
    let p = h.state().model.prepared().clone();
    let want = clpt_engine::estimation::shown::estimate_bias(
        &p,
        h.state().model.run(),
        clpt_engine::estimation::shown::Estimator::Constant,
    )
    .expect("estimates")
    .expect("informative fixes");
    let shown = h.state().model.bias_estimate().expect("an estimate").bias_m_s;
    assert!((shown - want.bias_m_s).norm() < 1e-12, "{shown} vs {}", want.bias_m_s);
    // The time-varying one takes the dives as flown: it is shown, at the last dive's end.
    h.get_by_label("varies in time (Kalman)").click();
    h.run_steps(4);
    h.get_by_label_contains("bias from the fixes at ");
    h.get_by_label_contains("± is 1σ of the Kalman filter of");
    h.get_by_label("constant (Gauss–Newton)").click();
    h.run_steps(4);
    h.get_by_label_contains("bias from the fixes:");
    // Turning sampled control off turns the glider's own steering off with it (it needs surfacings).
    h.get_by_label("surface every").click();
    h.run_steps(4);
    let s = h.state().model.scenario();
    assert_eq!(s.surfacing_period_s, None);
    assert_eq!(s.real_steering, clpt_engine::scenario::RealSteering::Model);
    assert_eq!(h.state().model.messages().error, None);
}

#[test]
fn a_deployment_run_shows_its_surfacings_and_its_steering() {
    let mut h = harness();
    for (name, bytes) in common::ngdac_files() {
        assert_eq!(import(&mut h, &name, &bytes), None, "{name}");
    }
    h.run_steps(2);
    let n = h
        .state()
        .model
        .scenario()
        .surfacing_times_s
        .as_ref()
        .expect("the glider's times")
        .len();
    // Sampled at the glider's own times (not a period), steering against its last dive's current.
    let sampled = format!("surface at the {n} given times");
    h.get_by_label(&sampled).scroll_to_me();
    h.run_steps(4);
    assert_eq!(
        h.get_by_label(&sampled).accesskit_node().toggled(),
        Some(egui::accesskit::Toggled::True)
    );
    let own = h.get_by_label("real glider steers with its last dive's current");
    assert_eq!(own.accesskit_node().toggled(), Some(egui::accesskit::Toggled::True));
    // F_M at the fix instead, by the box.
    own.click();
    h.run_steps(4);
    assert_eq!(
        h.state().model.scenario().real_steering,
        clpt_engine::scenario::RealSteering::Model
    );
    assert!(
        h.state().model.scenario().surfacing_times_s.is_some(),
        "still the glider's times"
    );
}

/// The keyboard moves the goal, the start and the transect end: `G`/`S`/`E`
/// pick one, each arrow press moves it by the step (Shift: ten steps), as a
/// drag would (the same action), and a typed field keeps its keys.
#[test]
fn the_goal_start_and_transect_end_move_with_the_keyboard() {
    let mut h = harness();
    act(&mut h, Action::LoadPreset(PresetId::Transect));
    h.run_steps(2);
    let step = clpt_lab::ui::controls::KEY_STEP_DEFAULT_M;
    let s0 = h.state().model.scenario().clone();
    let end0 = s0.transect_end.expect("a transect");
    h.key_press(egui::Key::ArrowRight);
    h.run();
    h.key_press(egui::Key::ArrowRight);
    h.run();
    h.key_press(egui::Key::ArrowDown);
    h.run();
    let s = h.state().model.scenario().clone();
    assert_eq!(
        s.goal,
        [s0.goal[0] + 2.0 * step, s0.goal[1] - step],
        "the goal by default"
    );
    assert_eq!((s.start, s.transect_end), (s0.start, s0.transect_end));
    h.key_press(egui::Key::S);
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::ArrowLeft);
    h.run();
    assert_eq!(
        h.state().model.scenario().start,
        [s0.start[0] - 10.0 * step, s0.start[1]]
    );
    h.key_press(egui::Key::E);
    h.key_press(egui::Key::ArrowUp);
    h.run();
    assert_eq!(h.state().model.scenario().transect_end, Some([end0[0], end0[1] + step]));
    // The run follows, as after a drag.
    let run = h.state().model.run();
    assert_eq!(run.virtual_m[0].x, s0.start[0] - 10.0 * step);
    // While a text field has the keyboard, the arrows are its own.
    let before = h.state().model.scenario().clone();
    let field = h.get_by_role_and_label(Role::TextInput, "speed");
    field.focus();
    h.run();
    h.key_press(egui::Key::ArrowLeft);
    h.run();
    assert_eq!(h.state().model.scenario().goal, before.goal);
    assert_eq!(h.state().model.scenario().transect_end, before.transect_end);
}

/// Text keeps a WCAG contrast of at least 4.5:1 in both themes the app
/// installs: normal, weak, strong, warning, error and link text against the
/// panels and windows, a text field's text against its background, and a
/// button's text against the button.
#[test]
fn text_contrast_is_at_least_4_5_to_1_in_both_themes() {
    use clpt_lab::ui::theme::{MIN_TEXT_CONTRAST, contrast_ratio};
    for theme in [egui::Theme::Light, egui::Theme::Dark] {
        let h = harness_sized([640.0, 480.0], theme);
        let v = h.ctx.style_of(theme).visuals.clone();
        let w = &v.widgets;
        let pairs = [
            ("text on a panel", v.text_color(), v.panel_fill),
            ("text in a window", v.text_color(), v.window_fill),
            ("weak text on a panel", v.weak_text_color(), v.panel_fill),
            ("strong text on a panel", v.strong_text_color(), v.panel_fill),
            ("a warning on a panel", v.warn_fg_color, v.panel_fill),
            ("an error on a panel", v.error_fg_color, v.panel_fill),
            ("a link on a panel", v.hyperlink_color, v.panel_fill),
            ("typed text in a field", v.text_color(), v.text_edit_bg_color()),
            ("a button's text", w.inactive.text_color(), w.inactive.weak_bg_fill),
            (
                "a hovered button's text",
                w.hovered.text_color(),
                w.hovered.weak_bg_fill,
            ),
        ];
        for (what, fg, bg) in pairs {
            let r = contrast_ratio(fg, bg);
            eprintln!("{theme:?}: {what}: {r:.2}:1");
            assert!(r >= MIN_TEXT_CONTRAST, "{theme:?}: {what}: {r:.2}:1 ({fg:?} on {bg:?})");
        }
    }
    // The formula against known pairs: black on white is 21:1, a colour on itself 1:1.
    assert!((contrast_ratio(egui::Color32::BLACK, egui::Color32::WHITE) - 21.0).abs() < 1e-3);
    assert!((contrast_ratio(egui::Color32::from_gray(119), egui::Color32::WHITE) - 4.48).abs() < 0.01);
}

/// Presses Tab (at most 300 times) until `target` has the keyboard focus.
fn tab_to(h: &mut Harness<'static, ClptApp>, target: &str) {
    for _ in 0..300 {
        if h.get_by_label_contains(target).is_focused() {
            return;
        }
        h.key_press(egui::Key::Tab);
        h.run_steps(2);
    }
    panic!("Tab never reaches {target:?}");
}

#[test]
fn a_lesson_is_solved_with_the_keyboard_alone() {
    let mut h = harness();
    // Tab to the lessons, open them and the horizon lesson with Enter.
    tab_to(&mut h, "Lessons (0 of");
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    tab_to(&mut h, "4. The logarithm near the goal");
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    assert_eq!(lesson_id(&h).as_deref(), Some("horizon"));
    h.get_by_label_contains("not yet: now r₀/β");
    // Escape leaves the list; G picks the goal, Shift+arrows move it 5 km at a time.
    h.key_press(egui::Key::Escape);
    h.key_press(egui::Key::G);
    h.run_steps(2);
    let goal0 = h.state().model.scenario().goal;
    let mut presses = 0;
    while !h
        .state()
        .model
        .lesson_progress()
        .solved
        .contains(&"horizon".to_string())
        && presses < 20
    {
        h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::ArrowRight);
        h.run_steps(2);
        presses += 1;
    }
    let step = 10.0 * clpt_lab::ui::controls::KEY_STEP_DEFAULT_M;
    assert_eq!(
        h.state().model.scenario().goal,
        [goal0[0] + presses as f64 * step, goal0[1]],
        "only the keys moved the goal"
    );
    assert!(
        presses < 20,
        "the horizon passed 30 h after {presses} steps of {step} m"
    );
    h.get_by_label_contains("Solved (");
}

#[test]
fn the_map_reads_as_text_with_the_run_at_the_cursor() {
    let mut h = harness();
    act(&mut h, Action::LoadPreset(PresetId::Simulation1));
    act(&mut h, Action::SetTime(5.0 * 3600.0));
    h.run_steps(2);
    let model = &h.state().model;
    assert!(
        model.prepared().land.is_some(),
        "the desktop app's run has the coastline"
    );
    let run = model.run();
    let k = run.sample_at(5.0 * 3600.0);
    let (z, x) = (run.virtual_m[k], run.real_m[k]);
    let s = model.scenario();
    let expected = format!(
        "Map: start ({:.2}, {:.2}) km, goal ({:.2}, {:.2}) km; at t = 5.00 h the virtual glider is at ({:.2}, {:.2}) km, \
         the real one at ({:.2}, {:.2}) km, |e| = {:.0} m (linearized {:.0} m); land drawn: Natural Earth 1:10m land.",
        s.start[0] / 1000.0,
        s.start[1] / 1000.0,
        s.goal[0] / 1000.0,
        s.goal[1] / 1000.0,
        z.x / 1000.0,
        z.y / 1000.0,
        x.x / 1000.0,
        x.y / 1000.0,
        (x - z).norm(),
        run.err_lin_m[k].unwrap().norm()
    );
    assert!((x - z).norm() > 100.0, "Simulation I has an error to read");
    h.get_by_role_and_label(Role::Image, &expected);
}

/// The enabled controls that egui lets the keyboard focus, as the AccessKit
/// tree lists them: (node id, role and label).
fn focusable_controls(h: &Harness<'static, ClptApp>) -> Vec<(String, String)> {
    h.root()
        .children_recursive()
        .filter(|n| {
            let a = n.accesskit_node();
            a.data().supports_action(egui::accesskit::Action::Focus) && !a.is_disabled() && !a.is_hidden()
        })
        .map(|n| {
            let a = n.accesskit_node();
            (
                format!("{:?}", a.id()),
                format!("{:?} {:?}", a.role(), a.label().unwrap_or_default()),
            )
        })
        .collect()
}

#[test]
fn every_control_is_reached_by_tab_and_the_focus_is_ringed() {
    use clpt_lab::ui::focus::{RING, RING_GAP, RING_WIDTH};
    use clpt_lab::ui::theme::contrast_ratio;
    let mut h = harness();
    let controls = focusable_controls(&h);
    assert!(controls.len() >= 50, "the tree lists the controls: {controls:?}");
    assert!(h.state().view.focus.ring.is_none(), "no ring before a key");
    let mut reached: Vec<String> = Vec::new();
    for _ in 0..(3 * controls.len()) {
        h.key_press(egui::Key::Tab);
        // A control its panel clips is scrolled into view in the next frame, and drawn there in the one after.
        h.run_steps(3);
        let node = h
            .root()
            .children_recursive()
            .find(|n| n.accesskit_node().is_focused())
            .expect("Tab leaves a control focused");
        let id = format!("{:?}", node.accesskit_node().id());
        let what = format!("{:?}", node.accesskit_node().label());
        // The ring is drawn around the whole control, just outside it.
        let ring = h
            .state()
            .view
            .focus
            .ring
            .unwrap_or_else(|| panic!("no ring around {what}"));
        let rect = node.rect();
        assert!(
            ring.contains_rect(rect) && ring.shrink(RING_GAP + RING_WIDTH + 1.0).area() <= rect.area(),
            "the ring {ring:?} is around {what} at {rect:?}"
        );
        if reached.first() == Some(&id) {
            break;
        }
        reached.push(id);
    }
    let missing: Vec<&String> = controls
        .iter()
        .filter(|(id, _)| !reached.contains(id))
        .map(|(_, what)| what)
        .collect();
    assert!(missing.is_empty(), "Tab never reaches {missing:?}");
    eprintln!(
        "Tab reaches all {} controls in a cycle of {}",
        controls.len(),
        reached.len()
    );
    // A pointer press hides the ring until the next key.
    h.get_by_label("Play").click();
    h.run_steps(2);
    assert!(h.state().view.focus.ring.is_none(), "a click hides the ring");
    h.key_press(egui::Key::Tab);
    h.run_steps(2);
    assert!(h.state().view.focus.ring.is_some(), "a key shows it again");
    // The ring stands out from the panels in both themes (WCAG 1.4.11: 3:1).
    for (theme, colour) in [(egui::Theme::Light, RING[0]), (egui::Theme::Dark, RING[1])] {
        let v = h.ctx.style_of(theme).visuals.clone();
        for (on, bg) in [
            ("panel", v.panel_fill),
            ("window", v.window_fill),
            ("field", v.text_edit_bg_color()),
        ] {
            let r = contrast_ratio(colour, bg);
            assert!(r >= 3.0, "{theme:?}: the focus ring on a {on}: {r:.2}:1");
        }
    }
}

/// The snapshots' tolerance (kittest.toml: 4 pixels over a YIQ distance of
/// 0.6) is tight enough that one changed digit in a label fails the
/// comparison: the main view, its scenario description differing in one
/// digit and in nothing else, compared with kittest's own comparison.
#[test]
fn one_changed_digit_in_a_label_fails_the_snapshot_comparison() {
    if !renderer_matches(&renderer().1) {
        return;
    }
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        // kittest then adopts every image instead of comparing it.
        eprintln!("UPDATE_SNAPSHOTS is set: nothing is compared");
        return;
    }
    let picture = |description: &str| {
        let mut h = harness_sized([1280.0, 720.0], egui::Theme::Light);
        let mut s = h.state().model.scenario().clone();
        s.description = Some(description.into());
        act(&mut h, Action::SetScenario(Box::new(s)));
        h.run_steps(4);
        h.get_by_label_contains(description);
        h.render().expect("rendered")
    };
    let before = picture("The gliders are 1234 m apart at 10 h.");
    let after = picture("The gliders are 1235 m apart at 10 h.");
    let dir = save_dir("one-digit");
    before.save(dir.join("one_digit.png")).expect("the stored image");
    let options = egui_kittest::SnapshotOptions::new().output_path(&dir);
    // The same picture passes, so what fails below is the digit.
    egui_kittest::try_image_snapshot_options(&before, "one_digit", &options).expect("an unchanged image passes");
    match egui_kittest::try_image_snapshot_options(&after, "one_digit", &options) {
        Err(egui_kittest::SnapshotError::Diff { diff, .. }) => {
            eprintln!("one digit changed: {diff} pixels over the threshold");
            assert!(diff > 0, "{diff} pixels");
        }
        other => panic!("one changed digit passed the comparison: {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A frame with nothing changed does no engine work and builds no test-hook
/// view; a change rebuilds it once, with the new value.
#[test]
fn a_frame_with_nothing_changed_rebuilds_nothing() {
    use clpt_lab::shell::hook;
    let mut h = harness();
    h.run_steps(4);
    let (builds, stages) = (hook::view_builds(), h.state().model.stage_runs());
    h.run_steps(10);
    assert_eq!(hook::view_builds(), builds, "still frames build no view");
    assert_eq!(h.state().model.stage_runs(), stages, "still frames run no stage");
    act(&mut h, Action::SetTime(3600.0));
    h.run_steps(5);
    assert_eq!(hook::view_builds(), builds + 1, "one change, one build");
    let published: serde_json::Value = serde_json::from_str(&hook::view_json()).expect("the view is JSON");
    assert_eq!(published["time_s"], 3600.0);
}
