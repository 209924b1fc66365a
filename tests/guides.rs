//! The guides' pictures: `docs/guide-pilots.md` and `docs/guide-teachers.md`
//! walk through the app step by step, and each step's picture is a snapshot
//! this test makes by doing that step through the UI (and checks what the
//! step's sentence says). A change of the look that breaks a guide's picture
//! fails here; `UPDATE_SNAPSHOTS=1 cargo test --test guides` redraws them.

use clpt_engine::estimation::track::BiasFit;
use clpt_engine::export::gis;
use clpt_lab::{Action, ClptApp};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

mod common;
use common::*;

/// The pilots' guide's pictures, in its order (tests/snapshots/NAME.png).
const PILOT_PICTURES: [&str; 7] = [
    "guide_pilot_1_model_file",
    "guide_pilot_2_deployment",
    "guide_pilot_3_goal",
    "guide_pilot_4_tide",
    "guide_pilot_5_compare",
    "guide_pilot_6_map",
    "guide_pilot_7_export",
];

/// The teachers' guide's pictures, in its order.
const TEACHER_PICTURES: [&str; 7] = [
    "guide_teacher_1_lessons",
    "guide_teacher_2_lesson",
    "guide_teacher_3_solved",
    "guide_teacher_4_challenge",
    "guide_teacher_5_present",
    "guide_teacher_6_class_lessons",
    "guide_teacher_7_link",
];

/// A file of the repository.
fn repo_file(path: &str) -> Vec<u8> {
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&full).unwrap_or_else(|e| panic!("{full}: {e}"))
}

/// Takes the picture `name` (when this machine renders as the snapshots were made).
struct Camera {
    on: bool,
    results: egui_kittest::SnapshotResults,
}

impl Camera {
    fn new() -> Self {
        Self {
            on: renderer_matches(&renderer().1),
            results: egui_kittest::SnapshotResults::new(),
        }
    }

    fn picture(&mut self, h: &mut Harness<'static, ClptApp>, name: &str) {
        if self.on {
            h.run_steps(4);
            self.results.add(h.try_snapshot(name));
        }
    }
}

/// Scrolls the controls until the node labelled `label` (exactly, or else
/// containing it) is in view.
fn show(h: &mut Harness<'static, ClptApp>, label: &str) {
    let window = h.ctx.content_rect();
    for _ in 0..6 {
        // The control or text labelled exactly so, else the first whose label contains it.
        let node = h
            .query_all_by_label(label)
            .next()
            .or_else(|| h.query_all_by_label_contains(label).next())
            .unwrap_or_else(|| panic!("nothing labelled {label:?}"));
        if window.contains_rect(node.rect()) {
            break;
        }
        node.scroll_to_me();
        h.run_steps(2);
    }
    h.run_steps(4);
}

/// Runs frames until the map worker's map is done (at most `frames`).
fn run_until_map_done(h: &mut Harness<'static, ClptApp>, frames: usize) {
    for _ in 0..frames {
        if h.state().model.map().is_some_and(|m| m.is_done()) {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
    }
    panic!("the predictability map did not finish in {frames} frames");
}

#[test]
fn the_pilots_guide_step_by_step() {
    let mut camera = Camera::new();
    let mut h = harness_sized([1280.0, 720.0], egui::Theme::Light);
    let dir = save_dir("guide-pilot");
    h.state_mut().platform.save_dir = dir.clone();

    // 1. Open the model file: the panel describes its grid, times and land.
    let err = import(
        &mut h,
        "cmems-like-uovo.nc",
        &repo_file("crates/clpt_ocean/tests/data/cmems-like-uovo.nc"),
    );
    assert_eq!(err, None);
    h.run_steps(2);
    show(&mut h, "Use as the model flow");
    h.get_by_label_contains("% of the nodes");
    camera.picture(&mut h, PILOT_PICTURES[0]);

    // 2. Open the deployment's files and make the model file F_M: the run is the deployment's.
    for (name, bytes) in ngdac_files() {
        assert_eq!(import(&mut h, &name, &bytes), None, "{name}");
    }
    click_button(&mut h, "Use as the model flow");
    h.run_steps(4);
    assert_eq!(h.state().model.messages().error, None);
    assert!(matches!(
        h.state().model.scenario().model_flow,
        clpt_engine::ModelFlow::Netcdf(_)
    ));
    let run = h.state().model.deployment_run().expect("the run is the deployment's");
    assert_eq!(run.goal_from, None, "NGDAC files name no goal");
    show(&mut h, "The run is the deployment's");
    h.get_by_label_contains("Where was the glider going?");
    camera.picture(&mut h, PILOT_PICTURES[1]);

    // 3. Type the goal: the fixes are compared and the flow error at the glider shows.
    set_text(&mut h, "goal lat", "33.6");
    set_text(&mut h, "goal lon", "-78.6");
    click_button(&mut h, "Set goal");
    assert_eq!(h.state().model.messages().error, None);
    let run = h.state().model.deployment_run().expect("still the deployment's run");
    assert_eq!(run.goal_from.as_deref(), Some("given by you"));
    h.run_steps(2);
    let (map_rect, _) = h.state().view.map.rects.expect("the map is drawn");
    let goal = h.state().view.map.screen.goal.expect("the goal is drawn");
    assert!(
        map_rect.contains(egui::pos2(goal[0], goal[1])),
        "the map refits to the typed goal: {goal:?} in {map_rect:?}"
    );
    // The track's Gauss–Newton converges slowly on this deployment (residuals of ~700 m): it stops once a
    // step is under 1 % of the linear fit's smaller standard deviation, and says so.
    let fit = h.state().model.track().map(|t| t.comparison.bias_fit);
    let Some(BiasFit::GaussNewton {
        iterations,
        last_step_m_s,
        tolerance_m_s,
        converged: true,
    }) = fit
    else {
        panic!("{fit:?}")
    };
    assert!(
        iterations < 20 && last_step_m_s < tolerance_m_s && tolerance_m_s > 1e-6,
        "{fit:?}"
    );
    h.get_by_label_contains(&format!(
        "converged in {iterations} iterations: its last step, {last_step_m_s:.1e} m/s, is under 1 % of the fit's smaller standard deviation"
    ));
    show(&mut h, "flow error at the glider (its current − F_M");
    camera.picture(&mut h, PILOT_PICTURES[2]);

    // 4. Fit its tide.
    click_button(&mut h, "Fit harmonics");
    h.run_steps(4);
    assert!(h.state().model.imported_fit().is_some(), "the harmonic fit is made");
    // Its constant term is not the samples' mean (the flow-error line's), and says so.
    h.get_by_label_contains("harmonic fit, constant term (");
    h.get_by_label_contains("(fitted with M2: not the samples' mean)");
    show(&mut h, "Fit harmonics");
    camera.picture(&mut h, PILOT_PICTURES[3]);

    // 5. Compare the predictions at the fixes.
    click_button(&mut h, "Compare predictions at the fixes");
    h.run_steps(4);
    let compared = match h.state().model.fix_comparison() {
        Some(Ok(c)) => c.fix_times_s.len(),
        other => panic!("no comparison: {other:?}"),
    };
    assert_eq!(compared, 11, "fixes compared");
    h.get_by_label_contains("no flow-error sample before the start");
    show(&mut h, "(b) harmonic forecast from before");
    h.get_by_label_contains(&format!("At {compared} fixes after the start"));
    camera.picture(&mut h, PILOT_PICTURES[4]);

    // 6. Map the predictability over the view: the error at the time cursor, from each cell as the start.
    act(&mut h, Action::SetTime(10.0 * 3600.0));
    show(&mut h, "Compute over the view");
    h.get_by_label("metric").click();
    h.run_steps(4);
    h.get_by_label("|x − z| at the time cursor").click();
    h.run_steps(4);
    click_button(&mut h, "Compute over the view");
    run_until_map_done(&mut h, 3000);
    let map = h.state().model.map().expect("a map");
    let valued = map.values.iter().filter(|v| v.is_some()).count();
    eprintln!("the map: {valued} of {} cells have a value", map.cells());
    assert!(valued > map.cells() / 2, "{valued} of {} cells", map.cells());
    assert!(matches!(
        map.spec.metric,
        clpt_engine::studies::predictability::Metric::ErrorAt { t_s } if t_s == 10.0 * 3600.0
    ));
    show(&mut h, "Compute over the view");
    camera.picture(&mut h, PILOT_PICTURES[5]);

    // 7. Export the goal as the glider's waypoint file.
    click_button(&mut h, "Slocum goto");
    let goto = std::fs::read_to_string(dir.join("goto_l10.ma")).expect("the goto file is written");
    assert_eq!(
        goto,
        gis::to_slocum_goto(h.state().model.scenario()).expect("a goto file")
    );
    // 33.6° N 78.6° W is 33° 36.000′, −78° 36.000′: DDMM.mmm as the glider reads it.
    assert!(goto.contains("-7836.000") && goto.contains("3336.000"), "{goto}");
    show(&mut h, "Slocum goto");
    camera.picture(&mut h, PILOT_PICTURES[6]);
    let _ = std::fs::remove_dir_all(&dir);
    camera.results.unwrap();
}

#[test]
fn the_teachers_guide_step_by_step() {
    let mut camera = Camera::new();
    let mut h = harness_sized([1280.0, 720.0], egui::Theme::Light);

    // 1. The lessons, in order.
    h.get_by_label_contains("Lessons (0 of 8").click();
    h.run_steps(4);
    h.get_by_label_contains("1. No bias, no error");
    h.get_by_label_contains("8. ");
    camera.picture(&mut h, TEACHER_PICTURES[0]);

    // 2. A lesson open: its text with today's values, its task not yet done.
    h.get_by_label_contains("1. No bias, no error").click();
    h.run_steps(4);
    h.get_by_label_contains("not yet: now 0 m at 10.0 h");
    show(&mut h, "1. No bias, no error");
    camera.picture(&mut h, TEACHER_PICTURES[1]);

    // 3. The student's change solves it, and the app says so.
    set_field(&mut h, "f east", "-0.08");
    show(&mut h, "Solved (");
    camera.picture(&mut h, TEACHER_PICTURES[2]);

    // 4. The challenge: a hidden bias from a seed, scored against the fixes as they arrive.
    act(&mut h, Action::CloseLesson);
    show(&mut h, "Find the bias (challenge)");
    h.get_by_label("Find the bias (challenge)").click();
    h.run_steps(4);

    set_text(&mut h, "|f| up to (m/s)", "0.1");
    set_text(&mut h, "seed", "42");
    click_button(&mut h, "Start the challenge");
    act(&mut h, Action::SetPlaying(false));
    act(&mut h, Action::SetTime(3.5 * 3600.0));
    h.run_steps(4);
    show(&mut h, "Score: RMS distance to the 3 fixes in");
    camera.picture(&mut h, TEACHER_PICTURES[3]);
    act(&mut h, Action::EndChallenge);

    // 5. Presentation mode with a lesson: the map, the error plot and the lesson side by side.
    act(&mut h, Action::OpenLesson("cross-track".into()));
    h.run_steps(4);
    h.key_press(egui::Key::P);
    h.run_steps(6);
    assert!(h.state().view.presentation);
    h.get_by_label_contains("Lesson 3 of");
    camera.picture(&mut h, TEACHER_PICTURES[4]);
    h.key_press(egui::Key::P);
    h.run_steps(6);
    act(&mut h, Action::CloseLesson);

    // 6. A class's own lessons file replaces the built-in lessons.
    let err = import(
        &mut h,
        "class-lessons.json",
        &repo_file("docs/examples/class-lessons.json"),
    );
    assert_eq!(err, None);
    h.run_steps(4);
    // The list is still open from step 1; it now lists the class's lessons.
    show(&mut h, "Lessons (0 of 2");
    if h.query_by_label_contains("1. Double the bias").is_none() {
        h.get_by_label_contains("Lessons (0 of 2").click();
        h.run_steps(4);
    }
    h.get_by_label_contains("1. Double the bias, double the error?").click();
    h.run_steps(4);
    h.get_by_label_contains("not yet: now 857 m at 10.0 h");
    // Doubling the cross-track bias doubles the error at 10 h; a little more solves the task.
    set_field(&mut h, "f north", "0.06");
    h.get_by_label_contains("not yet: now 1715 m at 10.0 h");
    set_field(&mut h, "f north", "0.08");
    show(&mut h, "Solved (");
    camera.picture(&mut h, TEACHER_PICTURES[5]);

    // 7. Share a link: the whole scenario, on the clipboard.
    h.get_by_role_and_label(Role::Button, "Copy link").click();
    h.run_steps(2);
    // What it copies is the whole scenario (tests/app.rs checks the clipboard itself).
    let opened = clpt_engine::export::share::scenario_from_fragment(&h.state().share_link()).expect("the link opens");
    assert_eq!(&opened, h.state().model.scenario());
    show(&mut h, "Link copied to the clipboard.");
    camera.picture(&mut h, TEACHER_PICTURES[6]);
    camera.results.unwrap();
}

/// The guides show exactly the pictures their tests make, in order, and each picture exists.
#[test]
fn the_guides_show_the_pictures_their_tests_make() {
    for (guide, pictures) in [
        ("docs/guide-pilots.md", &PILOT_PICTURES),
        ("docs/guide-teachers.md", &TEACHER_PICTURES),
    ] {
        let text = String::from_utf8(repo_file(guide)).expect("UTF-8");
        let shown: Vec<&str> = text
            .split("](../tests/snapshots/")
            .skip(1)
            .filter_map(|rest| rest.split(".png)").next())
            .collect();
        assert_eq!(shown, pictures.to_vec(), "{guide}'s pictures");
        for p in pictures {
            assert!(
                !repo_file(&format!("tests/snapshots/{p}.png")).is_empty(),
                "{p}.png is empty"
            );
        }
    }
}

/// The teachers' guide names every live value a lesson's text may use.
#[test]
fn the_teachers_guide_lists_every_placeholder() {
    let text = String::from_utf8(repo_file("docs/guide-teachers.md")).expect("UTF-8");
    for (name, _) in clpt_lab::state::lessons::PLACEHOLDERS {
        assert!(
            text.contains(&format!("| `{name}` |")),
            "{name} is not in the guide's table"
        );
    }
    let rows = text.lines().filter(|l| l.starts_with("| `")).count();
    assert_eq!(
        rows,
        clpt_lab::state::lessons::PLACEHOLDERS.len(),
        "one row per placeholder"
    );
}
