//! The app's model and actions without egui: what each action does to the
//! model, *Reset* after every kind of source, refused inputs keeping the last
//! good scenario, restoring stored state, and the ensemble restarting after a
//! change.

use clpt_engine::Scenario;
use clpt_engine::presets::PresetId;
use clpt_lab::{Action, Effect, LinkOutcome, Marker, Model, Restore, STATE_VERSION, Source};

fn fragment_effect(effects: &[Effect]) -> Option<&str> {
    effects.iter().find_map(|e| match e {
        Effect::SetFragment(f) => Some(f.as_str()),
        _ => None,
    })
}

fn edited(model: &Model) -> Scenario {
    let mut s = model.scenario().clone();
    s.goal = [s.goal[0] + 1234.0, s.goal[1] - 321.0];
    s
}

#[test]
fn set_scenario_accepts_valid_and_keeps_the_last_good_one() {
    let mut m = Model::new();
    let rev = m.revision();
    let s = edited(&m);
    let effects = m.apply(Action::SetScenario(Box::new(s.clone())));
    assert_eq!(m.scenario(), &s);
    assert_ne!(m.revision(), rev);
    let f = fragment_effect(&effects).expect("the address follows the scenario");
    assert_eq!(clpt_engine::share::scenario_from_fragment(f).unwrap(), s);
    // The run is the scenario's: its virtual vehicle heads for the new goal.
    assert_eq!(m.run(), &clpt_engine::simulate(&s).unwrap());

    let mut bad = s.clone();
    bad.speed = -1.0;
    let rev = m.revision();
    let effects = m.apply(Action::SetScenario(Box::new(bad)));
    assert_eq!(m.scenario(), &s, "refused: the last good scenario stays");
    assert_eq!(m.revision(), rev);
    assert!(fragment_effect(&effects).is_none());
    let err = m.messages().error.clone().expect("a refusal message");
    assert!(err.contains("speed") && err.contains("(0, 10] m/s"), "{err}");
    // The next good input clears the message.
    let _ = m.apply(Action::SetScenario(Box::new(PresetId::Simulation2.scenario())));
    assert_eq!(m.messages().error, None);
}

#[test]
fn presets_load_with_their_source_and_the_cursor_at_mid_run() {
    let mut m = Model::new();
    for id in PresetId::ALL {
        let loads = m.loads();
        let _ = m.apply(Action::LoadPreset(id));
        assert_eq!(m.scenario(), &id.scenario(), "{id}");
        assert_eq!(m.source(), &Source::Preset(id));
        assert_eq!(m.loads(), loads + 1);
        assert_eq!(m.clock().time_s, m.scenario().duration_s * 0.5);
        assert_eq!(m.source().label(), id.title());
        assert_eq!(m.field_rms_m().is_some(), id == PresetId::FieldCase, "{id}");
    }
}

#[test]
fn markers_move_and_refusals_name_the_field() {
    let mut m = Model::new();
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [500.0, -700.0]));
    assert_eq!(m.scenario().goal, [500.0, -700.0]);
    let _ = m.apply(Action::MoveMarker(Marker::Start, [-15_000.0, 9_000.0]));
    assert_eq!(m.scenario().start, [-15_000.0, 9_000.0]);
    let _ = m.apply(Action::LoadPreset(PresetId::Transect));
    let _ = m.apply(Action::MoveMarker(Marker::TransectEnd, [-7_000.0, 9_500.0]));
    assert_eq!(m.scenario().transect_end, Some([-7_000.0, 9_500.0]));
    // The start dropped on the goal is refused by the engine, naming it.
    let good = m.scenario().clone();
    let _ = m.apply(Action::MoveMarker(Marker::Start, good.goal));
    assert_eq!(m.scenario(), &good);
    assert!(m.messages().error.as_deref().unwrap_or("").contains("start"));
    let _ = m.apply(Action::Refuse("speed: \"x\" is not a number".into()));
    assert_eq!(m.messages().error.as_deref(), Some("speed: \"x\" is not a number"));
}

#[test]
fn the_clock_seeks_plays_and_wraps() {
    let mut m = Model::new();
    let d = m.scenario().duration_s;
    let _ = m.apply(Action::SetTime(3600.0));
    assert_eq!(m.clock().time_s, 3600.0);
    let _ = m.apply(Action::SetTime(d + 1e6));
    assert_eq!(m.clock().time_s, d, "clamped to the run");
    let _ = m.apply(Action::SetTime(f64::NAN));
    assert_eq!(m.clock().time_s, d, "a non-number is ignored");
    let _ = m.apply(Action::SetTime(0.0));
    let _ = m.apply(Action::Tick { wall_s: 0.05 });
    assert_eq!(m.clock().time_s, 0.0, "paused: the cursor stays");
    let _ = m.apply(Action::SetPlaying(true));
    let _ = m.apply(Action::SetPlayRate(4.0));
    let _ = m.apply(Action::Tick { wall_s: 0.05 });
    assert!((m.clock().time_s - 0.05 * 4.0 * 3600.0).abs() < 1e-9);
    let _ = m.apply(Action::SetTime(d - 1.0));
    let _ = m.apply(Action::Tick { wall_s: 0.05 });
    assert_eq!(m.clock().time_s, 0.0, "wraps at the end of the run");
    let _ = m.apply(Action::SetPlayRate(1e9));
    assert_eq!(m.clock().rate_h_per_s, 12.0);
}

#[test]
fn reset_goes_back_to_each_kind_of_source() {
    // A link.
    let mut m = Model::new();
    let mut linked = PresetId::Simulation2.scenario();
    linked.goal = [2500.0, 1500.0];
    let fragment = clpt_engine::share::fragment_from_scenario(&linked);
    assert_eq!(m.open_link(&format!("#{fragment}")), LinkOutcome::Loaded);
    assert_eq!(m.source(), &Source::Link);
    let _ = m.apply(Action::SetScenario(Box::new(edited(&m))));
    assert_ne!(m.scenario(), &linked);
    let _ = m.apply(Action::Reset);
    assert_eq!(m.scenario(), &linked);
    assert_eq!(m.messages().error, None, "Reset after a link works");

    // A file.
    let mut from_file = PresetId::StrongCrossFlow.scenario();
    from_file.duration_s = 10.0 * 3600.0;
    let _ = m.apply(Action::Import {
        name: "mine.json".into(),
        bytes: from_file.to_json_pretty().into_bytes(),
    });
    assert_eq!(
        m.source(),
        &Source::File {
            name: "mine.json".into()
        }
    );
    assert_eq!(m.source().label(), "mine.json");
    let _ = m.apply(Action::SetScenario(Box::new(edited(&m))));
    let _ = m.apply(Action::Reset);
    assert_eq!(m.scenario(), &from_file);
    assert_eq!(m.messages().error, None, "Reset after a file works");

    // A preset.
    let _ = m.apply(Action::LoadPreset(PresetId::Transect));
    let _ = m.apply(Action::SetScenario(Box::new(edited(&m))));
    let _ = m.apply(Action::Reset);
    assert_eq!(m.scenario(), &PresetId::Transect.scenario());
}

fn stored(preset: &str, scenario: &Scenario, time_s: f64, version: u64) -> String {
    serde_json::json!({
        "version": version,
        "scenario": scenario,
        "preset": preset,
        "time_s": time_s,
        "dark_mode": true,
    })
    .to_string()
}

#[test]
fn restored_state_resets_to_its_preset_or_to_itself() {
    // Stored from a preset, then edited: Reset gives the preset.
    let mut edited_sim2 = PresetId::Simulation2.scenario();
    edited_sim2.goal = [100.0, 200.0];
    let mut m = Model::new();
    let out = m.restore(&stored("simulation-2", &edited_sim2, 7200.0, STATE_VERSION));
    assert_eq!(out, Restore::Restored { dark_mode: true });
    assert_eq!(m.scenario(), &edited_sim2);
    assert_eq!(m.source(), &Source::Preset(PresetId::Simulation2));
    assert_eq!(m.clock().time_s, 7200.0);
    assert!(!m.is_dirty(), "what was just restored need not be saved again");
    let _ = m.apply(Action::Reset);
    assert_eq!(m.scenario(), &PresetId::Simulation2.scenario());

    // Stored from a link: Reset gives the restored scenario.
    let mut m = Model::new();
    let _ = m.restore(&stored("link", &edited_sim2, 1e12, STATE_VERSION));
    assert_eq!(m.source(), &Source::Restored);
    assert_eq!(m.clock().time_s, edited_sim2.duration_s, "time clamped to the run");
    let _ = m.apply(Action::SetScenario(Box::new(PresetId::Simulation1.scenario())));
    let _ = m.apply(Action::Reset);
    assert_eq!(m.scenario(), &edited_sim2);
    assert_eq!(m.messages().error, None);
}

#[test]
fn unusable_stored_state_keeps_the_defaults_with_a_notice() {
    let defaults = Model::new().scenario().clone();
    let mut bad = PresetId::Simulation1.scenario();
    bad.start = bad.goal;
    for (text, says) in [
        ("{not json".to_string(), "could not be read"),
        (
            stored("simulation-1", &defaults, 0.0, STATE_VERSION + 1),
            "schema 2 ignored",
        ),
        (r#"{"version": 1, "scenario": 3}"#.to_string(), "could not be read"),
        (stored("simulation-1", &bad, 0.0, STATE_VERSION), "refused"),
    ] {
        let mut m = Model::new();
        assert_eq!(m.restore(&text), Restore::Ignored, "{text}");
        assert_eq!(m.scenario(), &defaults, "{text}");
        assert_eq!(m.source(), &Source::Preset(PresetId::Simulation1));
        let notice = m.messages().notice.clone().unwrap_or_default();
        assert!(notice.contains(says), "{text}: {notice}");
        assert_eq!(m.messages().error, None, "{text}");
    }
}

#[test]
fn a_refused_import_keeps_the_scenario_and_its_source() {
    let mut m = Model::new();
    let _ = m.apply(Action::LoadPreset(PresetId::Simulation2));
    let before = (m.scenario().clone(), m.source().clone(), m.revision());
    for (name, bytes) in [
        ("bad.json", br#"{"speed": 0.2}"#.to_vec()),
        ("binary.bin", vec![0xff, 0xfe, 0x00]),
        ("t.csv", b"t_s,x_m,y_m\n0,1,2\n10,oops,3\n".to_vec()),
        ("notes.txt", b"hello".to_vec()),
    ] {
        let _ = m.apply(Action::Import {
            name: name.into(),
            bytes,
        });
        let err = m.messages().error.clone().expect("refused");
        assert!(err.contains(name), "{name}: {err}");
        assert_eq!(
            (m.scenario().clone(), m.source().clone(), m.revision()),
            before,
            "{name}"
        );
    }
}

fn run_ensemble(m: &mut Model) {
    for _ in 0..10_000 {
        if !m.step_ensemble() {
            return;
        }
    }
    panic!("the ensemble did not finish");
}

#[test]
fn the_ensemble_restarts_after_a_change() {
    let mut m = Model::new();
    let _ = m.apply(Action::SetEnsembleMembers(64));
    let job = m.ensemble().expect("started");
    assert_eq!((job.total, job.done), (64, 0));
    run_ensemble(&mut m);
    let first = m.ensemble().unwrap().positions.clone();
    assert!(first.iter().all(|(x, y)| x.len() == 64 && y.len() == 64));
    // Any change of the scenario starts it again from zero, for the new run.
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [3000.0, 0.0]));
    let job = m.ensemble().unwrap();
    assert_eq!((job.total, job.done), (64, 0));
    assert!(job.positions.iter().all(|(x, _)| x.is_empty()));
    run_ensemble(&mut m);
    let second = &m.ensemble().unwrap().positions;
    let last = second.len() - 1;
    assert_ne!(first[last], second[last], "members head for the new goal");
    // So does a change of the bias's spread; zero members drop it.
    let _ = m.apply(Action::SetBiasStd(0.05));
    assert_eq!(m.ensemble().unwrap().done, 0);
    let _ = m.apply(Action::SetEnsembleMembers(0));
    assert!(m.ensemble().is_none());
}

#[test]
fn saves_and_the_link_carry_the_current_scenario() {
    let mut m = Model::new();
    let _ = m.apply(Action::LoadPreset(PresetId::FieldCase));
    let saved = |effects: Vec<Effect>| match effects.as_slice() {
        [Effect::Save { name, bytes, .. }] => (*name, String::from_utf8(bytes.clone()).unwrap()),
        other => panic!("{other:?}"),
    };
    let (name, json) = saved(m.apply(Action::SaveScenario));
    assert_eq!(name, "clpt-scenario.json");
    assert_eq!(&Scenario::from_json(&json).unwrap(), m.scenario());
    let (name, csv) = saved(m.apply(Action::SaveSeriesCsv));
    assert_eq!(name, "clpt-series.csv");
    assert_eq!(csv, clpt_engine::output::run_to_csv(m.run()));
    let _ = m.apply(Action::SaveEnsembleCsv);
    assert!(m.messages().error.as_deref().unwrap_or("").contains("no ensemble"));
    assert_eq!(m.apply(Action::SavePng), vec![Effect::Screenshot]);
    match m.apply(Action::CopyLink).as_slice() {
        [Effect::CopyLink(f)] => assert_eq!(&clpt_engine::share::scenario_from_fragment(f).unwrap(), m.scenario()),
        other => panic!("{other:?}"),
    }
    assert_eq!(m.messages().notice.as_deref(), Some("Link copied to the clipboard."));
}

#[test]
fn opening_files_goes_through_the_platform() {
    let mut m = Model::new();
    assert_eq!(m.apply(Action::PickFile), vec![Effect::PickFile]);
    assert_eq!(
        m.apply(Action::OpenPath("  data/a.json ".into())),
        vec![Effect::ReadFile("data/a.json".into())]
    );
    assert!(m.apply(Action::OpenPath("   ".into())).is_empty());
    assert!(m.messages().error.as_deref().unwrap_or("").contains("path"));
}

fn land_10m() -> std::sync::Arc<clpt_engine::land::Land> {
    let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/coast/land-10m.bin")).unwrap();
    std::sync::Arc::new(clpt_engine::land::Land::from_bytes(&bytes).unwrap())
}

#[test]
fn with_land_a_start_ashore_is_refused_and_a_glider_driven_ashore_strands() {
    let mut m = Model::new();
    let _ = m.apply(Action::LandLoaded(clpt_lab::LandAsset(land_10m())));
    assert!(
        m.land().is_some() && m.prepared().land.is_some(),
        "the scenario is prepared with land"
    );
    let good = m.scenario().clone();
    // Myrtle Beach, 31.3 km west and 32.1 km north of the presets' origin.
    let _ = m.apply(Action::MoveMarker(Marker::Start, [-31_284.0, 32_135.0]));
    assert_eq!(m.scenario(), &good);
    let err = m.messages().error.clone().unwrap_or_default();
    assert!(err.starts_with("start:") && err.contains("is on land"), "{err}");
    // A bias of 0.49 m/s toward the coast, more than the glider's 0.24 m/s.
    let mut s = good.clone();
    s.bias = clpt_engine::Bias::Constant {
        velocity: [-0.35, 0.35],
    };
    s.duration_s = 48.0 * 3600.0;
    let _ = m.apply(Action::SetScenario(Box::new(s)));
    let st = m.run().stranded_real.expect("the real glider strands");
    let last = m.run().len() - 1;
    assert!(
        (m.run().real_m[last] - st.position_m).norm() < 1e-9,
        "and stays where it stranded"
    );
}

#[test]
fn land_arriving_under_a_scenario_ashore_keeps_it_with_a_notice() {
    let mut m = Model::new();
    let mut ashore = m.scenario().clone();
    ashore.start = [-31_284.0, 32_135.0];
    let _ = m.apply(Action::SetScenario(Box::new(ashore.clone())));
    assert_eq!(m.scenario(), &ashore, "accepted while no land is loaded");
    let _ = m.apply(Action::LandLoaded(clpt_lab::LandAsset(land_10m())));
    assert_eq!(m.scenario(), &ashore);
    assert!(m.prepared().land.is_none());
    let notice = m.messages().notice.clone().unwrap_or_default();
    assert!(
        notice.contains("on land") && notice.contains("without land"),
        "{notice}"
    );
    assert_eq!(m.messages().error, None);
}

#[test]
fn the_example_glider_track_is_in_the_water() {
    let land = land_10m();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/glider-track.csv")).unwrap();
    let fixes: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (c[1], c[2])
        })
        .collect();
    assert_eq!(fixes.len(), 5);
    for (lat, lon) in fixes {
        assert!(!land.contains_lat_lon(lat, lon), "{lat}, {lon} is on land");
    }
}

#[test]
fn land_arriving_keeps_an_earlier_refusal_and_asks_for_no_save() {
    let mut m = Model::new();
    assert_eq!(m.open_link("#s1.broken"), LinkOutcome::Refused);
    assert!(!m.is_dirty());
    let _ = m.apply(Action::LandLoaded(clpt_lab::LandAsset(land_10m())));
    assert!(m.prepared().land.is_some());
    assert!(
        m.messages().error.as_deref().unwrap_or("").contains("link"),
        "the refusal stays"
    );
    assert!(!m.is_dirty(), "a refused link must not overwrite the stored state");
}
