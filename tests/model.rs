//! The app's model and actions without egui: what each action does to the
//! model, *Reset* after every kind of source, refused inputs keeping the last
//! good scenario, restoring stored state, and the ensemble restarting after a
//! change.

use clpt_engine::Scenario;
use clpt_engine::presets::PresetId;
use clpt_lab::{Action, Effect, LinkOutcome, Marker, Model, Restore, STATE_VERSION, Source};

mod common;
use common::ngdac_files;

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
    assert_eq!(clpt_engine::export::share::scenario_from_fragment(f).unwrap(), s);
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
        if let Some(f) = m.field_rms_m() {
            // The distribution is over seeds 1..=20, and its seed 1 is the run shown.
            let seeds = &f.over_seeds.seeds;
            assert_eq!(
                seeds.iter().map(|r| r.seed).collect::<Vec<_>>(),
                (1..=20).collect::<Vec<_>>()
            );
            assert_eq!(seeds[0].constant_m, f.window_mean_m);
            assert_eq!(seeds[0].forecast_m, f.forecast_m);
        }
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
    let fragment = clpt_engine::export::share::fragment_from_scenario(&linked);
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
    assert_eq!(csv, clpt_engine::simulation::output::run_to_csv(m.run()));
    let _ = m.apply(Action::SaveEnsembleCsv);
    assert!(m.messages().error.as_deref().unwrap_or("").contains("no ensemble"));
    assert_eq!(m.apply(Action::SavePng), vec![Effect::Screenshot]);
    match m.apply(Action::CopyLink).as_slice() {
        [Effect::CopyLink(f)] => assert_eq!(
            &clpt_engine::export::share::scenario_from_fragment(f).unwrap(),
            m.scenario()
        ),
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

fn land_10m_asset() -> clpt_lab::LandAsset {
    let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/coast/land-10m.bin")).unwrap();
    clpt_lab::LandAsset::decode(bytes).unwrap()
}

fn land_10m() -> std::sync::Arc<clpt_engine::land::Land> {
    land_10m_asset().land
}

#[test]
fn with_land_a_start_ashore_is_refused_and_a_glider_driven_ashore_strands() {
    let mut m = Model::new();
    let _ = m.apply(Action::LandLoaded(land_10m_asset()));
    assert!(
        m.land().is_some() && m.prepared().land.is_some(),
        "the scenario is prepared with land"
    );
    let text = clpt_lab::ui::map::map_state_text(&m);
    assert!(text.ends_with("; land drawn: Natural Earth 1:10m land."), "{text}");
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
    let _ = m.apply(Action::LandLoaded(land_10m_asset()));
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
    let _ = m.apply(Action::LandLoaded(land_10m_asset()));
    assert!(m.prepared().land.is_some());
    assert!(
        m.messages().error.as_deref().unwrap_or("").contains("link"),
        "the refusal stays"
    );
    assert!(!m.is_dirty(), "a refused link must not overwrite the stored state");
}

fn test_file(rel: &str) -> Vec<u8> {
    std::fs::read(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

const CMEMS: &str = "crates/clpt_ocean/tests/data/cmems-like-uovo.nc";

#[test]
fn an_ocean_model_file_becomes_the_model_flow_with_its_land() {
    let mut m = Model::new();
    let _ = m.apply(Action::Import {
        name: "cmems-like-uovo.nc".into(),
        bytes: test_file(CMEMS),
    });
    assert_eq!(m.messages().error, None);
    let file = m.ocean_file().expect("inspected");
    assert_eq!(file.inspection.velocity.u, "uo");
    let (lon0, lon1) = (file.inspection.grid.lon_min_deg, file.inspection.grid.lon_max_deg);
    let _ = m.apply(Action::UseOceanModel {
        layer: "surface".into(),
        start_time: None,
        coastline: true,
        velocity: None,
    });
    assert_eq!(m.messages().error, None);
    let s = m.scenario();
    assert!(matches!(&s.model_flow, clpt_engine::ModelFlow::Netcdf(src) if src.path == "cmems-like-uovo.nc"));
    let o = s.origin.expect("an origin on the file's grid");
    assert!(o.lon_deg > lon0 && o.lon_deg < lon1, "{o:?}");
    let clpt_engine::ModelFlowField::Gridded(g) = &m.prepared().flow else {
        panic!("the file is projected onto a grid")
    };
    assert!(
        g.land.as_ref().is_some_and(|l| l.iter().flatten().any(|&b| b)),
        "with the file's land"
    );
    for p in [s.start, s.goal] {
        assert!(!g.is_land(clpt_engine::Vec2::new(p[0], p[1])), "{p:?} is in the water");
    }
    assert!(m.run().len() > 1);
    // The bias is added to the file's flow: the real glider differs from the virtual one.
    let last = m.run().len() - 1;
    assert!(m.run().err_obs(last).norm() > 1.0);
}

#[test]
fn a_model_whose_water_the_coastline_covers_runs_on_its_mask_alone_when_asked() {
    // lake_tahoe.nc: a lake model; Natural Earth's 1:10m land does not cut out lakes.
    let mut m = Model::new();
    let _ = m.apply(Action::LandLoaded(land_10m_asset()));
    let _ = m.apply(Action::Import {
        name: "lake_tahoe.nc".into(),
        bytes: test_file("crates/clpt_ocean/tests/data/lake_tahoe.nc"),
    });
    assert_eq!(m.messages().error, None);
    let before = m.scenario().clone();
    let use_it = |coastline| Action::UseOceanModel {
        layer: "surface".into(),
        start_time: None,
        velocity: None,
        coastline,
    };
    let _ = m.apply(use_it(true));
    let err = m.messages().error.clone().unwrap_or_default();
    assert!(
        err.starts_with("lake_tahoe.nc: no water found for the goal by both sources")
            && err.contains("Natural Earth 1:10m coastline puts every one of them on land")
            && err.contains("land from the model's mask alone"),
        "{err}"
    );
    assert_eq!(m.scenario(), &before, "the last good scenario is kept");

    let _ = m.apply(use_it(false));
    assert_eq!(m.messages().error, None);
    let s = m.scenario().clone();
    assert!(!s.coastline);
    let o = s.origin.expect("an origin on the lake");
    let land = land_10m();
    let clpt_engine::ModelFlowField::Gridded(g) = &m.prepared().flow else {
        panic!("the file is projected onto a grid")
    };
    for p in [s.start, s.goal] {
        let q = clpt_engine::Vec2::new(p[0], p[1]);
        let (lat, lon) = o.lat_lon_from_local(q);
        assert!(!g.is_land(q), "{p:?} is in the model's water");
        assert!(
            land.contains_lat_lon(lat, lon),
            "{lat}, {lon} is land by the coastline, so it was left out"
        );
        // Inside the lake's ellipse of the file.
        assert!(
            ((lat - 39.09) / 0.15).powi(2) + ((lon + 120.04) / 0.09).powi(2) <= 1.0,
            "{lat}, {lon}"
        );
    }
    assert!(m.prepared().land.is_none(), "no coastline in the prepared scenario");
    assert!(m.run().len() > 1);
    // The map draws the land the run uses: the mask, not the coastline over the lake.
    let drawn = clpt_lab::ui::map::drawn_land(&m);
    assert_eq!(drawn.coastline, None);
    assert!(drawn.model_mask);
    let text = clpt_lab::ui::map::map_state_text(&m);
    assert!(text.ends_with("; land drawn: the model's land mask."), "{text}");
    // The choice travels with the scenario (its link and JSON).
    let back = clpt_engine::Scenario::from_json(&s.to_json_pretty()).unwrap();
    assert!(!back.coastline);
    assert!(s.to_json_pretty().contains("\"coastline\": false"));
    assert!(
        !before.to_json_pretty().contains("coastline"),
        "the default is not written"
    );
}

#[test]
fn the_velocity_pair_chosen_is_the_one_used() {
    // two_pairs.nc: uo/vo = (0.10, 0) m/s (found by standard name) and water_u/water_v = (0, 0.20) m/s.
    let flow_at_start = |velocity: Option<(String, String)>| {
        let mut m = Model::new();
        let _ = m.apply(Action::Import {
            name: "two_pairs.nc".into(),
            bytes: test_file("crates/clpt_ocean/tests/data/two_pairs.nc"),
        });
        let ins = m.ocean_file().expect("inspected").inspection.clone();
        let _ = m.apply(Action::UseOceanModel {
            layer: "surface".into(),
            start_time: None,
            coastline: true,
            velocity: velocity.clone(),
        });
        assert_eq!(m.messages().error, None, "{velocity:?}");
        let clpt_engine::ModelFlow::Netcdf(src) = &m.scenario().model_flow else {
            panic!("a netcdf model flow")
        };
        let used = (src.u.clone(), src.v.clone());
        let s = m.scenario();
        let v = m
            .prepared()
            .flow
            .velocity(clpt_engine::Vec2::new(s.start[0], s.start[1]), 0.0);
        (ins, used, v)
    };
    let (ins, used, discovered) = flow_at_start(None);
    assert_eq!((ins.velocity.u.as_str(), ins.velocity.v.as_str()), ("uo", "vo"));
    assert_eq!(ins.candidates.len(), 2);
    assert_eq!(used, (None, None), "the discovered pair needs no override");
    assert!(
        (discovered - clpt_engine::Vec2::new(0.10, 0.0)).norm() < 1e-6,
        "{discovered}"
    );
    let (_, used, chosen) = flow_at_start(Some(("water_u".into(), "water_v".into())));
    assert_eq!(
        used,
        (Some("water_u".into()), Some("water_v".into())),
        "the scenario names the pair chosen"
    );
    assert!((chosen - clpt_engine::Vec2::new(0.0, 0.20)).norm() < 1e-6, "{chosen}");
}

/// Opens the CMEMS-like test file and uses its surface layer as the model flow.
fn use_the_cmems_surface(m: &mut Model) {
    let _ = m.apply(Action::Import {
        name: "cmems-like-uovo.nc".into(),
        bytes: test_file(CMEMS),
    });
    let _ = m.apply(Action::UseOceanModel {
        layer: "surface".into(),
        start_time: None,
        coastline: true,
        velocity: None,
    });
}

#[test]
fn a_link_to_a_model_scenario_waits_for_its_file() {
    let mut m = Model::new();
    use_the_cmems_surface(&mut m);
    let linked = m.scenario().clone();
    let fragment = clpt_engine::export::share::fragment_from_scenario(&linked);
    // Another session: the link arrives before the file.
    let mut other = Model::new();
    let before = other.scenario().clone();
    assert_eq!(other.open_link(&fragment), LinkOutcome::Refused);
    assert_eq!(other.scenario(), &before);
    assert_eq!(other.waiting_for(), vec!["cmems-like-uovo.nc".to_string()]);
    assert!(
        other
            .messages()
            .notice
            .as_deref()
            .unwrap_or("")
            .contains("cmems-like-uovo.nc")
    );
    let _ = other.apply(Action::Import {
        name: "cmems-like-uovo.nc".into(),
        bytes: test_file(CMEMS),
    });
    assert_eq!(
        other.scenario(),
        &linked,
        "the waiting scenario loads once its file is open"
    );
    assert_eq!(other.source(), &Source::Link);
    assert!(other.waiting_for().is_empty());
}

#[test]
fn each_glider_file_is_decoded_once_however_often_the_deployment_is_read() {
    let mut m = Model::new();
    let files = ngdac_files();
    for (k, (name, bytes)) in files.iter().enumerate() {
        let _ = m.apply(Action::Import {
            name: name.clone(),
            bytes: bytes.clone(),
        });
        assert_eq!(m.messages().error, None, "{name}");
        // Each addition reads the whole deployment again (its run and its track), decoding only the new file.
        assert_eq!(m.stage_runs().glider_decodes, k as u64 + 1, "after {name}");
    }
    // The same deployment as reading all the files at once.
    let all = clpt_glider::read_files(files.iter().map(|(n, b)| (n.as_str(), b.as_slice()))).unwrap();
    let once = m.glider().expect("a deployment");
    let times: Vec<f64> = all.fixes.iter().map(|f| f.t_unix_s).collect();
    assert_eq!(once.fix_times_unix_s, times);
    assert_eq!(once.currents_read, all.currents);
    // A new start fix reads the deployment again and decodes nothing.
    let _ = m.apply(Action::StartAtGliderFix(2));
    assert_eq!(m.messages().error, None);
    assert_eq!(m.deployment_run().map(|d| d.start_fix), Some(2));
    assert_eq!(m.stage_runs().glider_decodes, 6);
    // A file opened again under its name with other bytes is decoded again.
    let (name, bytes) = &files[0];
    let mut changed = bytes.clone();
    changed.extend_from_slice(&[0; 4]);
    let _ = m.apply(Action::Import {
        name: name.clone(),
        bytes: changed,
    });
    assert_eq!(m.stage_runs().glider_decodes, 7);
}

#[test]
fn a_deployments_description_stays_true_when_its_run_is_edited() {
    let mut m = Model::new();
    for (name, bytes) in ngdac_files() {
        let _ = m.apply(Action::Import { name, bytes });
    }
    let described = m.scenario().description.clone().unwrap_or_default();
    assert!(
        described.starts_with("The run starts at the glider's fix 1 of 12"),
        "{described}"
    );
    // The goal is the user's to give: the run is still the deployment's, and its description says so.
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [3_000.0, 4_000.0]));
    assert_eq!(m.messages().error, None);
    let given = m.scenario().description.clone().unwrap_or_default();
    assert!(given.contains("the goal given by you"), "{given}");
    // Moving the start makes it another run: the description says what it was made from.
    let _ = m.apply(Action::MoveMarker(Marker::Start, [500.0, -300.0]));
    assert_eq!(m.messages().error, None);
    assert!(m.deployment_run().is_none());
    let edited = m.scenario().description.clone().unwrap_or_default();
    assert!(
        edited.starts_with("Made from the glider's run from its fix 1 of 12 at ")
            && edited
                .ends_with("then edited, so it is no longer that run (the first edit: the start moved off the fix)."),
        "{edited}"
    );
    // A later edit keeps that sentence, which stays true.
    let mut s = m.scenario().clone();
    s.speed = 0.3;
    let _ = m.apply(Action::SetScenario(Box::new(s)));
    assert_eq!(m.scenario().description.as_deref(), Some(edited.as_str()));

    // On a fresh deployment run, a new speed alone is named.
    let mut m = Model::new();
    for (name, bytes) in ngdac_files() {
        let _ = m.apply(Action::Import { name, bytes });
    }
    let mut s = m.scenario().clone();
    s.speed = 0.25;
    let _ = m.apply(Action::SetScenario(Box::new(s)));
    let edited = m.scenario().description.clone().unwrap_or_default();
    assert!(
        edited.ends_with("(the first edit: the speed is 0.250 m/s)."),
        "{edited}"
    );
}

#[test]
fn glider_files_are_read_together_and_compared_with_the_run() {
    let mut m = Model::new();
    let files = ngdac_files();
    assert_eq!(files.len(), 6);
    for (name, bytes) in &files {
        let _ = m.apply(Action::Import {
            name: name.clone(),
            bytes: bytes.clone(),
        });
        assert_eq!(m.messages().error, None, "{name}");
    }
    let g = m.glider().expect("a deployment");
    assert_eq!(g.names.len(), 6);
    // One depth-averaged current per profile file, each inside the data README's analytic field's range.
    assert_eq!(g.currents.len(), 6);
    assert!(g.currents.iter().all(|c| c.2.norm() < 0.5));
    let track = m.track().expect("the fixes are kept as a track");
    assert!(!track.fixes.is_empty());
    // The run is the deployment's: origin and t = 0 at its first fix (a constant F_M covers them all),
    // the speed from its dives, sampled control at its own surfacings (fix pairs 6 min apart are one).
    let d = clpt_glider::read_files(files.iter().map(|(n, b)| (n.as_str(), b.as_slice()))).unwrap();
    let expected = clpt_glider::run::DeploymentRun::new(&d, 0, 1e9, None).unwrap();
    let s = m.scenario().clone();
    let f0 = d.fixes[0];
    assert_eq!(s.origin.map(|o| (o.lat_deg, o.lon_deg)), Some((f0.lat_deg, f0.lon_deg)));
    assert_eq!(s.start, [0.0, 0.0]);
    assert_eq!(
        s.start_time.as_deref(),
        Some(clpt_glider::times::iso8601_from_unix(f0.t_unix_s).as_str())
    );
    assert_eq!(s.duration_s, d.fixes[11].t_unix_s - f0.t_unix_s);
    assert_eq!(
        s.surfacing_times_s.as_deref(),
        Some(expected.surfacing_times_s.as_slice())
    );
    assert_eq!(s.surfacing_times_s.as_ref().map(Vec::len), Some(6));
    assert_eq!(s.speed, expected.dive_speed.unwrap().speed_m_s);
    let info = m.deployment_run().expect("the run is the deployment's").clone();
    assert_eq!((info.start_fix, info.fixes, info.surfacings), (0, 12, 6));
    // NGDAC files do not say where the glider was going: nothing is compared until the goal is set.
    assert_eq!(info.goal_from, None);
    assert_eq!(
        track.comparison.not_this_run,
        Some(clpt_engine::estimation::track::NotThisRun::GoalUnknown)
    );
    assert!(track.comparison.bias.is_none() && track.comparison.fixes.is_empty());
    let _ = m.apply(Action::CompareAtFixes);
    let refused = m.fix_comparison().expect("answered").clone().expect_err("refused");
    assert!(refused.contains("set the goal"), "{refused}");
    // A goal typed wrong is refused by its field; the run stays.
    let _ = m.apply(Action::SetDeploymentGoal {
        lat_deg: "33.6".into(),
        lon_deg: "west".into(),
    });
    let e = m.messages().error.clone().unwrap_or_default();
    assert!(e.contains("goal longitude") && e.contains("[-180, 180]"), "{e}");
    assert_eq!(m.scenario(), &s);
    // Typed right, the run steers there and its fixes are compared.
    let _ = m.apply(Action::SetDeploymentGoal {
        lat_deg: "33.6".into(),
        lon_deg: "-78.6".into(),
    });
    assert_eq!(m.messages().error, None);
    let goal = s.origin.unwrap().local_from_lat_lon(33.6, -78.6);
    assert_eq!(m.scenario().goal, [goal.x, goal.y]);
    assert_eq!(m.deployment_run().unwrap().goal_from.as_deref(), Some("given by you"));
    let track = m.track().unwrap();
    assert_eq!(track.comparison.not_this_run, None);
    assert!(track.comparison.bias.is_some() && !track.comparison.fixes.is_empty());
    // The run steers as a glider does, against its last dive's current; F_M when the user says,
    // and a new start fix keeps that choice.
    use clpt_engine::scenario::RealSteering;
    assert_eq!(m.scenario().real_steering, RealSteering::PreviousDiveCurrent);
    let mut fm = m.scenario().clone();
    fm.real_steering = RealSteering::Model;
    let _ = m.apply(Action::SetScenario(Box::new(fm)));
    let _ = m.apply(Action::StartAtGliderFix(1));
    assert_eq!(m.messages().error, None);
    assert_eq!(m.scenario().real_steering, RealSteering::Model);
    let _ = m.apply(Action::StartAtGliderFix(0));
    let mut own = m.scenario().clone();
    own.real_steering = RealSteering::PreviousDiveCurrent;
    let _ = m.apply(Action::SetScenario(Box::new(own)));

    // Another scenario: the deployment stays open but is not its run — the preset's run starts
    // ~28 km from the glider, and nothing is estimated from the fixes.
    let _ = m.apply(Action::LoadPreset(clpt_engine::presets::PresetId::Simulation1));
    assert!(m.deployment_run().is_none());
    let track = m.track().unwrap();
    let why = track.comparison.not_this_run.expect("not this run's");
    assert!(
        matches!(why, clpt_engine::estimation::track::NotThisRun::StartsAway { .. }),
        "{why}"
    );
    assert!(track.comparison.bias.is_none() && track.comparison.fixes.is_empty());
    let _ = m.apply(Action::CompareAtFixes);
    let refused = m.fix_comparison().expect("answered").clone().expect_err("refused");
    assert!(
        refused.contains(&why.to_string()) && refused.contains("Start the run here"),
        "{refused}"
    );
    // Started at the first fix, the run is the glider's again, with the goal given before.
    let _ = m.apply(Action::StartAtGliderFix(0));
    assert_eq!(m.messages().error, None);
    assert_eq!(m.scenario().goal, [goal.x, goal.y]);
    let track = m.track().unwrap();
    assert_eq!(track.comparison.not_this_run, None);
    assert!(track.comparison.bias.is_some() && !track.comparison.fixes.is_empty());
    // The flow error at the glider: each current minus F_M there and then (Simulation I's constant flow).
    let f_m = m.prepared().flow.as_constant().expect("a constant F_M");
    let currents = m.glider().unwrap().currents.clone();
    let fe = m.glider_flow_error().expect("a flow error");
    assert_eq!((fe.samples.len(), fe.skipped), (6, 0));
    for ((t, f), (tc, _, dac)) in fe.samples.iter().zip(&currents) {
        assert_eq!((*t, *f), (*tc, dac - f_m));
    }
    let mean = currents.iter().map(|c| c.2 - f_m).sum::<clpt_engine::Vec2>() / 6.0;
    assert!((fe.mean_m_s.unwrap() - mean).norm() < 1e-15);
    match m.apply(Action::SaveGliderFlowError).as_slice() {
        [Effect::Save { name, bytes, .. }] => {
            assert_eq!(*name, "flow-error-at-glider.csv");
            let series =
                clpt_engine::estimation::harmonics::Series::from_csv(std::str::from_utf8(bytes).unwrap(), "saved")
                    .unwrap();
            assert_eq!(series.t_s, fe.samples.iter().map(|s| s.0).collect::<Vec<_>>());
            assert_eq!(series.v, fe.samples.iter().map(|s| s.1.y).collect::<Vec<_>>());
        }
        other => panic!("{other:?}"),
    }
    // The predictions at the fixes after the start: (a) is the mean of the samples inside the run.
    let _ = m.apply(Action::CompareAtFixes);
    let c = m
        .fix_comparison()
        .expect("computed")
        .as_ref()
        .expect("a comparison")
        .clone();
    let duration = m.scenario().duration_s;
    let inside: Vec<clpt_engine::Vec2> = fe
        .samples
        .iter()
        .filter(|s| (0.0..=duration).contains(&s.0))
        .map(|s| s.1)
        .collect();
    assert_eq!(c.samples_in_window, inside.len());
    let mean_in = inside.iter().sum::<clpt_engine::Vec2>() / inside.len() as f64;
    assert_eq!(
        c.predictions[0].bias,
        Some(clpt_engine::Bias::Constant {
            velocity: [mean_in.x, mean_in.y]
        })
    );
    // The observed errors are the track comparison's (fix − z), for the fixes after t = 0.
    let track = m.track().unwrap();
    let observed: Vec<[f64; 2]> = track
        .comparison
        .fixes
        .iter()
        .zip(&track.comparison.observed_m)
        .filter(|(f, _)| f.t_s > 0.0)
        .map(|(_, e)| [e.x, e.y])
        .collect();
    assert_eq!(c.observed_error_m, observed);
    for p in c.predictions.iter().filter(|p| p.error.is_none()) {
        let sq: f64 = p
            .predicted_error_m
            .iter()
            .zip(&c.observed_error_m)
            .filter_map(|(pr, o)| pr.map(|pr| (pr[0] - o[0]).powi(2) + (pr[1] - o[1]).powi(2)))
            .sum();
        assert!(
            (p.rms_m.unwrap() - (sq / p.fixes_used as f64).sqrt()).abs() < 1e-9,
            "{}",
            p.name
        );
    }
    // `clpt field --glider` builds the same run from the same files (a fresh scenario placed by
    // `DeploymentRun::place`, the speed from the dives, steering with the previous dive's current)
    // and gets the same comparison.
    let d = clpt_glider::read_files(ngdac_files().iter().map(|(n, b)| (n.as_str(), b.as_slice()))).unwrap();
    let info = m.deployment_run().unwrap().clone();
    let run = clpt_glider::run::DeploymentRun::new(&d, info.start_fix, info.window_s, Some((33.6, -78.6))).unwrap();
    let mut cli = clpt_engine::Scenario {
        model_flow: m.scenario().model_flow.clone(),
        bias: clpt_engine::Bias::Constant { velocity: [0.0, 0.0] },
        speed: run.dive_speed.expect("a speed from the dives").speed_m_s,
        ..clpt_engine::scenario::paper::base()
    };
    let goal_m = run.origin().local_from_lat_lon(33.6, -78.6);
    run.place(&mut cli, goal_m, RealSteering::PreviousDiveCurrent);
    assert_eq!(cli.real_steering, m.scenario().real_steering);
    let fixes: Vec<clpt_engine::estimation::track::TrackFix> = m.track().unwrap().fixes.clone();
    let same =
        clpt_engine::studies::field_data::compare_at_fixes(&cli, &Default::default(), &fixes, &fe.samples).unwrap();
    assert_eq!(same, c, "the CLI's construction gives the app's comparison");
    // A change of the scenario drops it (it was for the old run).
    let _ = m.apply(Action::UseGliderFlowErrorMean);
    assert!(m.fix_comparison().is_none());
    assert_eq!(
        m.scenario().bias,
        clpt_engine::Bias::Constant {
            velocity: [fe.mean_m_s.unwrap().x, fe.mean_m_s.unwrap().y]
        }
    );
    let _ = m.apply(Action::FitGliderFlowError);
    assert_eq!(m.messages().error, None);
    let fit = m.imported_fit().expect("a fit");
    assert_eq!((fit.name.as_str(), fit.fit.samples), ("flow error at the glider", 6));
    let span_h = (fe.samples[5].0 - fe.samples[0].0) / 3600.0;
    assert!(
        (fit.fit.record_length_h - span_h).abs() < 1e-9,
        "{} h",
        fit.fit.record_length_h
    );
    // The run starts at a chosen fix: there, with its time as t = 0; the later fixes are compared from it.
    let t3 = m.glider().unwrap().fix_times_unix_s[3];
    let _ = m.apply(Action::StartAtGliderFix(3));
    assert_eq!(m.messages().error, None);
    let track = m.track().unwrap();
    assert_eq!(track.fixes[0].t_s, 0.0, "the chosen fix is the run's t = 0");
    assert_eq!(
        m.scenario().start,
        [track.fixes[0].position_m.x, track.fixes[0].position_m.y]
    );
    assert_eq!(
        m.scenario().start_time.as_deref(),
        Some(clpt_glider::times::iso8601_from_unix(t3).as_str())
    );
    assert_eq!(m.glider().unwrap().t0_unix_s, t3);
    let o = m.scenario().origin.unwrap();
    assert_eq!(
        (o.lat_deg, o.lon_deg),
        (d.fixes[3].lat_deg, d.fixes[3].lon_deg),
        "the origin is the start fix"
    );
    let _ = m.apply(Action::StartAtGliderFix(99));
    assert!(
        m.messages()
            .error
            .as_deref()
            .unwrap_or("")
            .contains("fix 100: the deployment has fixes 1 to 12")
    );
    let _ = m.apply(Action::ClearGlider);
    assert!(m.glider().is_none() && m.track().is_none());
}

#[test]
fn gis_exports_carry_the_run() {
    let mut m = Model::new();
    match m.apply(Action::ExportGis(clpt_lab::GisFormat::GeoJson)).as_slice() {
        [Effect::Save { name, bytes, .. }] => {
            assert_eq!(*name, "clpt-tracks.geojson");
            let v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            assert_eq!(v["type"], "FeatureCollection");
            assert!(v["features"].as_array().is_some_and(|f| !f.is_empty()));
        }
        other => panic!("{other:?}"),
    }
    match m.apply(Action::ExportGis(clpt_lab::GisFormat::Slocum)).as_slice() {
        [Effect::Save { name, bytes, .. }] => {
            assert_eq!(*name, "goto_l10.ma");
            assert!(String::from_utf8_lossy(bytes).contains("b_arg"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_predictability_map_fills_in_and_restarts_with_the_scenario() {
    use clpt_engine::studies::predictability::{MapSpec, Metric, Vary};
    let mut m = Model::new();
    let spec = MapSpec {
        nx: 3,
        ny: 2,
        extent_m: [-24_000.0, -12_000.0, 2_000.0, 10_000.0],
        vary: Vary::Start,
        metric: Metric::ErrorAtArrival,
    };
    let _ = m.apply(Action::StartMap(spec));
    let mut frames = 0;
    while m.step_map() {
        frames += 1;
        assert!(frames < 1000);
    }
    let map = m.map().expect("a map");
    assert!(map.is_done() && map.values.len() == 6);
    // A cell is the run from its centre: |x − z| when the virtual glider arrives.
    for (i, v) in map.values.iter().enumerate() {
        let c = spec.centre(i % 3, i / 3);
        let mut s = m.scenario().clone();
        s.start = [c.x, c.y];
        let run = clpt_engine::simulate(&s).unwrap();
        let k = run
            .times_s
            .iter()
            .position(|&t| Some(t) == run.arrival_virtual_s)
            .unwrap();
        assert!((v.unwrap() - run.err_obs(k).norm()).abs() < 1e-9, "cell {i}");
    }
    let csv = match m.apply(Action::SaveMapCsv).as_slice() {
        [Effect::Save { bytes, .. }] => String::from_utf8(bytes.clone()).unwrap(),
        other => panic!("{other:?}"),
    };
    assert_eq!(csv.lines().count(), 2 + 6, "a comment, the header, one row per cell");
    // A change of the scenario starts the map again, for the new scenario.
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [1000.0, 500.0]));
    assert_eq!(m.map().unwrap().values.len(), 0);
    // A bad spec is refused by name.
    let _ = m.apply(Action::StartMap(MapSpec { nx: 0, ..spec }));
    assert!(m.map().is_none() && m.map_error().unwrap_or("").contains("cells"));
}

#[test]
fn a_map_slice_fits_the_time_budget_at_the_last_slices_speed() {
    use clpt_lab::next_slice_cells;
    // 100 cells in 10 ms at a 5 ms budget: half as many next time.
    assert_eq!(next_slice_cells(100, 10.0, 5.0), 50);
    // 100 cells in 4 ms: 125 fit.
    assert_eq!(next_slice_cells(100, 4.0, 5.0), 125);
    // Much faster than the budget, or a clock too coarse to see the slice: at most twice.
    assert_eq!(next_slice_cells(100, 0.1, 5.0), 200);
    assert_eq!(next_slice_cells(100, 0.0, 5.0), 200);
    assert_eq!(next_slice_cells(100, f64::NAN, 5.0), 200);
    // Far slower: still one cell, never none.
    assert_eq!(next_slice_cells(3, 1000.0, 5.0), 1);
    assert_eq!(next_slice_cells(0, 1.0, 5.0), 1);
    // A steady speed converges on the budget: from 10 cells at 0.2 ms per cell.
    let mut cells = 10;
    for _ in 0..20 {
        cells = next_slice_cells(cells, 0.2 * cells as f64, 5.0);
    }
    assert_eq!(cells, 25);
}

#[test]
fn a_map_run_estimate_rises_at_once_and_falls_slowly() {
    use clpt_lab::next_run_ms;
    // The first slice: its time per run.
    assert_eq!(next_run_ms(None, 10, 20.0), Some(2.0));
    assert_eq!(next_run_ms(None, 0, 20.0), None);
    // Dearer runs: the new cost at once.
    assert_eq!(next_run_ms(Some(1.0), 10, 30.0), Some(3.0));
    // Cheaper runs (they stopped early): at most 15 % down per slice.
    assert_eq!(next_run_ms(Some(1.0), 10, 1.0), Some(0.85));
    assert_eq!(next_run_ms(Some(1.0), 10, 9.5), Some(0.95));
    // No runs, or a clock that saw no time: 15 % down.
    assert_eq!(next_run_ms(Some(1.0), 0, 0.0), Some(0.85));
    assert_eq!(next_run_ms(Some(1.0), 5, 0.0), Some(0.85));
    assert_eq!(next_run_ms(Some(1.0), 5, f64::NAN), Some(0.85));
    // A steady cost is reached from above geometrically: 0.85^n.
    let mut e = Some(8.0);
    for _ in 0..10 {
        e = next_run_ms(e, 100, 100.0 * 0.5);
    }
    let want = (8.0 * 0.85f64.powi(10)).max(0.5);
    assert!((e.unwrap() - want).abs() < 1e-12, "{e:?}");
}

/// Steps `m`'s map until it is done (at most 120 s), as frames would.
fn finish_map(m: &mut Model) {
    let t0 = std::time::Instant::now();
    while m.map().is_some_and(|map| !map.is_done()) {
        let _ = m.step_map();
        assert!(t0.elapsed().as_secs() < 120, "the map did not finish");
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    assert!(!m.step_map(), "a finished map needs no frames");
}

/// A wake for the map worker that counts its calls.
fn counting_wake() -> (
    clpt_lab::map_worker::Wake,
    std::sync::Arc<std::sync::atomic::AtomicUsize>,
) {
    let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let counter = calls.clone();
    let wake = std::sync::Arc::new(move || {
        counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    });
    (wake, calls)
}

/// A coastal map of the default preset with the 1:10m coastline: starts over
/// 40 km × 40 km reaching ashore north-west of the presets' origin.
fn coastal_map_spec() -> clpt_engine::studies::predictability::MapSpec {
    use clpt_engine::studies::predictability::{MapSpec, Metric, Vary};
    MapSpec {
        nx: 14,
        ny: 12,
        extent_m: [-40_000.0, 0.0, 0.0, 40_000.0],
        vary: Vary::Start,
        metric: Metric::ErrorAt { t_s: 10.0 * 3600.0 },
    }
}

fn model_with_land(worker: Option<clpt_lab::map_worker::SpawnMapWorker>) -> Model {
    let mut m = Model::new();
    if let Some(spawn) = worker {
        m.use_map_worker(spawn, counting_wake().0);
    }
    let _ = m.apply(Action::LandLoaded(land_10m_asset()));
    assert!(m.prepared().land.is_some());
    m
}

#[test]
fn a_map_computed_by_the_worker_equals_the_map_computed_in_the_frames() {
    let spec = coastal_map_spec();
    let mut local = model_with_land(None);
    let _ = local.apply(Action::StartMap(spec));
    assert!(!local.map_in_worker());
    finish_map(&mut local);
    let mut remote = model_with_land(None);
    let (wake, wakes) = counting_wake();
    remote.use_map_worker(clpt_lab::map_worker::ThreadWorker::spawn, wake);
    let _ = remote.apply(Action::StartMap(spec));
    assert!(remote.map_in_worker(), "{:?}", remote.map_worker_error());
    finish_map(&mut remote);
    assert_eq!(remote.map_worker_error(), None);
    assert!(remote.map_in_worker(), "the worker computed every cell");
    assert!(
        wakes.load(std::sync::atomic::Ordering::SeqCst) > 0,
        "each answer wakes the app"
    );
    let (a, b) = (local.map().unwrap(), remote.map().unwrap());
    assert!(a.on_kernel() && a.is_done() && b.is_done());
    let (on_land, valued) = (
        a.values.iter().filter(|v| v.is_none()).count(),
        a.values.iter().filter(|v| v.is_some()).count(),
    );
    assert!(
        on_land > 10 && valued > 10,
        "{on_land} cells without a value, {valued} with"
    );
    // The same numbers bit for bit: the worker got the scenario, the spec and the coastline as sent.
    assert_eq!(a.values, b.values);
    let first_values = a.values.clone();

    // A change of the scenario restarts the worker's map; answers to the old one are dropped.
    for m in [&mut local, &mut remote] {
        let _ = m.apply(Action::StartMap(spec));
        let _ = m.step_map();
        let _ = m.apply(Action::MoveMarker(Marker::Goal, [-6_000.0, 12_000.0]));
        assert_eq!(m.map().unwrap().values.len(), 0);
        finish_map(m);
    }
    assert!(remote.map_in_worker() && remote.map_worker_error().is_none());
    assert!(remote.map().unwrap().scenario.goal == [-6_000.0, 12_000.0]);
    assert_eq!(local.map().unwrap().values, remote.map().unwrap().values);
    assert_ne!(
        local.map().unwrap().values,
        first_values,
        "the new goal changes the map"
    );
}

#[test]
fn the_worker_gets_the_model_file_a_map_needs() {
    use clpt_engine::studies::predictability::{MapSpec, Metric, Vary};
    let open = |worker: bool| {
        let mut m = Model::new();
        if worker {
            m.use_map_worker(clpt_lab::map_worker::ThreadWorker::spawn, counting_wake().0);
        }
        use_the_cmems_surface(&mut m);
        assert_eq!(m.messages().error, None);
        m
    };
    let (mut local, mut remote) = (open(false), open(true));
    let g = local.scenario().goal;
    let spec = MapSpec {
        nx: 6,
        ny: 5,
        extent_m: [g[0] - 20_000.0, g[0] + 2_000.0, g[1] - 8_000.0, g[1] + 8_000.0],
        vary: Vary::Start,
        metric: Metric::ErrorAtArrival,
    };
    for m in [&mut local, &mut remote] {
        let _ = m.apply(Action::StartMap(spec));
        assert_eq!(m.map_error(), None);
    }
    assert!(remote.map_in_worker());
    finish_map(&mut local);
    finish_map(&mut remote);
    assert_eq!(remote.map_worker_error(), None);
    assert!(remote.map_in_worker(), "the worker computed every cell");
    let (a, b) = (local.map().unwrap(), remote.map().unwrap());
    assert!(a.values.iter().filter(|v| v.is_some()).count() > 5);
    assert_eq!(a.values, b.values);
}

/// A worker that stops working after its first answers.
struct StopsAfterFirstAnswers {
    inner: Box<dyn clpt_lab::map_worker::MapWorker>,
    answered: bool,
}

impl clpt_lab::map_worker::MapWorker for StopsAfterFirstAnswers {
    fn post(&mut self, msg: clpt_lab::map_worker::ToWorker) -> Result<(), String> {
        self.inner.post(msg)
    }
    fn take(&mut self) -> Vec<clpt_lab::map_worker::FromWorker> {
        if self.answered {
            return Vec::new();
        }
        let answers = self.inner.take();
        self.answered = !answers.is_empty();
        answers
    }
    fn broken(&self) -> Option<String> {
        self.answered.then(|| "test: the worker stopped".to_string())
    }
}

fn stops_after_first_answers(
    wake: clpt_lab::map_worker::Wake,
) -> Result<Box<dyn clpt_lab::map_worker::MapWorker>, String> {
    Ok(Box::new(StopsAfterFirstAnswers {
        inner: clpt_lab::map_worker::ThreadWorker::spawn(wake)?,
        answered: false,
    }))
}

fn never_starts(_: clpt_lab::map_worker::Wake) -> Result<Box<dyn clpt_lab::map_worker::MapWorker>, String> {
    Err("test: no workers here".into())
}

#[test]
fn a_worker_that_stops_or_never_starts_leaves_the_map_to_the_frames() {
    // Large enough that the worker's first answer (25 ms of work) is not the whole map.
    let spec = clpt_engine::studies::predictability::MapSpec {
        nx: 48,
        ny: 40,
        ..coastal_map_spec()
    };
    let mut local = model_with_land(None);
    let _ = local.apply(Action::StartMap(spec));
    finish_map(&mut local);

    let mut stops = model_with_land(Some(stops_after_first_answers));
    let _ = stops.apply(Action::StartMap(spec));
    assert!(stops.map_in_worker());
    let t0 = std::time::Instant::now();
    while stops.map_in_worker() {
        let _ = stops.step_map();
        assert!(t0.elapsed().as_secs() < 60);
    }
    let merged = stops.map().unwrap().values.len();
    assert!(
        merged > 0 && merged < spec.nx * spec.ny,
        "{merged} cells from the worker"
    );
    assert_eq!(stops.map_worker_error(), Some("test: the worker stopped"));
    finish_map(&mut stops);
    assert_eq!(stops.map().unwrap().values, local.map().unwrap().values);
    // The next map computes in the frames too.
    let _ = stops.apply(Action::StartMap(spec));
    assert!(!stops.map_in_worker());

    let mut never = model_with_land(Some(never_starts));
    let _ = never.apply(Action::StartMap(spec));
    assert!(!never.map_in_worker());
    assert_eq!(never.map_worker_error(), Some("test: no workers here"));
    finish_map(&mut never);
    assert_eq!(never.map().unwrap().values, local.map().unwrap().values);
}

/// Steps `m`'s ensemble until it is done (at most 120 s), as frames would.
fn finish_ensemble(m: &mut Model) {
    let t0 = std::time::Instant::now();
    while m.ensemble().is_some_and(|j| j.pending()) {
        let _ = m.step_ensemble();
        assert!(t0.elapsed().as_secs() < 120, "the ensemble did not finish");
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    assert!(!m.step_ensemble(), "a finished ensemble needs no frames");
}

#[test]
fn the_worker_computes_the_monte_carlo_cloud_the_frames_would() {
    let mut local = model_with_land(None);
    let mut remote = model_with_land(Some(clpt_lab::map_worker::ThreadWorker::spawn));
    for m in [&mut local, &mut remote] {
        // Toward the coast, so that some members may strand.
        let _ = m.apply(Action::SetBiasStd(0.05));
        let _ = m.apply(Action::SetEnsembleMembers(300));
    }
    assert!(!local.ensemble_in_worker());
    assert!(remote.ensemble_in_worker(), "{:?}", remote.map_worker_error());
    finish_ensemble(&mut local);
    finish_ensemble(&mut remote);
    assert!(remote.ensemble_in_worker() && remote.map_worker_error().is_none());
    let (a, b) = (local.ensemble().unwrap(), remote.ensemble().unwrap());
    assert_eq!((a.done, b.done), (300, 300));
    assert_eq!(a.positions, b.positions, "the same members bit for bit");
    // And both are the engine's ensemble in one call.
    let p = local.prepared();
    let mean = clpt_engine::Vec2::new(-0.0764, -0.0083);
    let cov = clpt_engine::base::geom::Mat2::identity() * (0.05 * 0.05);
    let mc =
        clpt_engine::estimation::uncertainty::monte_carlo(p, local.run(), 300, mean, &cov, 1, &a.snapshots).unwrap();
    assert_eq!(a.positions, mc.snapshot_positions_m);

    // A map and an ensemble at once, then a change that restarts both: the worker takes turns.
    let spec = coastal_map_spec();
    for m in [&mut local, &mut remote] {
        let _ = m.apply(Action::StartMap(spec));
        let _ = m.step_map();
        let _ = m.step_ensemble();
        let _ = m.apply(Action::SetBiasStd(0.02));
        let _ = m.apply(Action::MoveMarker(Marker::Goal, [-6_000.0, 12_000.0]));
        finish_map(m);
        finish_ensemble(m);
    }
    assert!(remote.ensemble_in_worker() && remote.map_in_worker());
    assert_eq!(
        local.ensemble().unwrap().positions,
        remote.ensemble().unwrap().positions
    );
    assert_eq!(local.map().unwrap().values, remote.map().unwrap().values);
    assert_ne!(local.ensemble().unwrap().positions, mc.snapshot_positions_m);

    // A worker that stops midway leaves the ensemble to the frames, to the same members.
    let mut stops = model_with_land(Some(stops_after_first_answers));
    let _ = stops.apply(Action::SetBiasStd(0.02));
    let _ = stops.apply(Action::MoveMarker(Marker::Goal, [-6_000.0, 12_000.0]));
    // Enough members (~9 M vehicle-steps) that the worker's first answers are not all of them.
    let _ = stops.apply(Action::SetEnsembleMembers(3000));
    let _ = local.apply(Action::SetEnsembleMembers(3000));
    assert!(stops.ensemble_in_worker());
    finish_ensemble(&mut stops);
    finish_ensemble(&mut local);
    assert!(!stops.ensemble_in_worker());
    assert_eq!(stops.map_worker_error(), Some("test: the worker stopped"));
    assert_eq!(stops.ensemble().unwrap().positions, local.ensemble().unwrap().positions);
}

#[test]
fn a_map_worker_refuses_a_map_it_was_not_given_the_coastline_for() {
    use clpt_lab::map_worker::{FromWorker, ToWorker, WorkerState};
    let scenario = Model::new().scenario().clone();
    let spec = coastal_map_spec();
    let start = |generation, with_land| ToWorker::Start {
        generation,
        scenario: Box::new(scenario.clone()),
        spec,
        with_land,
    };
    // Requests cross encoded.
    let (json, bytes) = start(7, true).encode();
    assert!(bytes.is_none());
    let mut w = WorkerState::default();
    w.receive(ToWorker::decode(&json, None).unwrap());
    match w.tick(5.0) {
        Some(FromWorker::Failed { generation: 7, error }) => assert!(error.contains("coastline"), "{error}"),
        other => panic!("{other:?}"),
    }
    assert!(w.is_idle() && w.tick(5.0).is_none());
    // Unreadable requests are named; a file without its bytes too.
    assert!(ToWorker::decode("{}", None).unwrap_err().contains("map worker request"));
    assert!(
        ToWorker::decode(r#"{"kind":"file","name":"a.nc"}"#, None)
            .unwrap_err()
            .contains("bytes")
    );
    // Without land it computes; a cancel stops it.
    w.receive(start(8, false));
    match w.tick(1.0) {
        Some(FromWorker::Values {
            generation: 8,
            first: 0,
            values,
        }) => assert!(!values.is_empty()),
        other => panic!("{other:?}"),
    }
    w.receive(ToWorker::Cancel);
    assert!(w.is_idle() && w.tick(1.0).is_none());
    // Ensembles: refused by name without the coastline asked for, or with no members;
    // else members at every snapshot, the request crossing encoded.
    let ensemble = |generation, with_land, members| ToWorker::StartEnsemble {
        generation,
        scenario: Box::new(scenario.clone()),
        with_land,
        spec: clpt_lab::map_worker::EnsembleSpec {
            members,
            bias_std_m_s: 0.02,
            seed: 1,
            snapshots: vec![0, 10, 20],
        },
    };
    for (request, why) in [
        (ensemble(9, true, 5), "coastline"),
        (ensemble(10, false, 0), "0 members"),
    ] {
        w.receive(request);
        match w.tick(5.0) {
            Some(FromWorker::EnsembleFailed { error, .. }) => assert!(error.contains(why), "{error}"),
            other => panic!("{other:?}"),
        }
    }
    let (json, _) = ensemble(11, false, 5).encode();
    w.receive(ToWorker::decode(&json, None).unwrap());
    let mut members = 0;
    while let Some(answer) = w.tick(5.0) {
        match answer {
            FromWorker::Members {
                generation: 11,
                first,
                positions,
            } => {
                assert_eq!((first, positions.len()), (members, 3));
                members += positions[0].0.len();
            }
            other => panic!("{other:?}"),
        }
    }
    assert_eq!(members, 5);
    // Answers cross encoded and back unchanged.
    let a = FromWorker::Values {
        generation: 3,
        first: 2,
        values: vec![Some(1.25), None, Some(1e-7)],
    };
    assert_eq!(FromWorker::decode(&a.encode()), Ok(a));
}

#[test]
fn the_cloud_computed_over_frames_is_the_engines_monte_carlo() {
    // The batches are timed, so their sizes vary from run to run; each member's
    // bias depends only on the seed and its index, so the cloud does not.
    let mut m = Model::new();
    let _ = m.apply(Action::SetBiasStd(0.01));
    let _ = m.apply(Action::SetEnsembleMembers(500));
    let mut frames = 1;
    while m.step_ensemble() {
        frames += 1;
    }
    assert!(frames >= 2, "computed over several frames");
    let job = m.ensemble().unwrap();
    let p = m.scenario().prepare().unwrap();
    let mean = clpt_engine::Vec2::new(-0.0764, -0.0083);
    let cov = clpt_engine::base::geom::Mat2::identity() * (0.01 * 0.01);
    let mc =
        clpt_engine::estimation::uncertainty::monte_carlo(&p, m.run(), 500, mean, &cov, 1, &job.snapshots).unwrap();
    assert_eq!(job.positions, mc.snapshot_positions_m);
}

#[test]
fn the_pooled_monte_carlo_cloud_has_the_linear_covariance() {
    // Members computed over many frames (batches) pool into one cloud whose
    // mean and covariance at a snapshot are E[e] = M μ and Cov[e] = M Σ Mᵀ.
    let mut m = Model::new();
    let _ = m.apply(Action::SetBiasStd(0.01));
    let _ = m.apply(Action::SetEnsembleMembers(4000));
    let mut batches = 0;
    while m.step_ensemble() {
        batches += 1;
    }
    assert!(batches >= 1, "computed over several frames");
    let job = m.ensemble().unwrap();
    assert_eq!(job.done, 4000);
    let run = m.run();
    let j = job.snapshots.len() / 3; // a third of the way: before the virtual arrival
    let k = job.snapshots[j];
    let sens = run.sensitivity_s[k].expect("M before arrival");
    let (xs, ys) = &job.positions[j];
    let n = xs.len() as f64;
    let z = run.virtual_m[k];
    let (ax, ay) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let (mx, my) = (ax - z.x, ay - z.y);
    let cov = |a: &[f64], ma: f64, b: &[f64], mb: f64| {
        a.iter().zip(b).map(|(p, q)| (p - ma) * (q - mb)).sum::<f64>() / (n - 1.0)
    };
    let (cxx, cyy, cxy) = (cov(xs, ax, xs, ax), cov(ys, ay, ys, ay), cov(xs, ax, ys, ay));
    let mean_f = clpt_engine::Vec2::new(-0.0764, -0.0083);
    let want_mean = sens * mean_f;
    let want = sens * sens.transpose() * (0.01 * 0.01);
    // Sampling error of a variance from n draws: sqrt(2/n) ≈ 2.2 %; allow 4 of those plus the
    // second-order (nonlinear) part, and the mean to 4 standard errors plus 2 % of |M μ|.
    let tol = 4.0 * (2.0 / n).sqrt() + 0.03;
    assert!(
        (cxx / want[(0, 0)] - 1.0).abs() < tol,
        "var x {cxx} vs {}",
        want[(0, 0)]
    );
    assert!(
        (cyy / want[(1, 1)] - 1.0).abs() < tol,
        "var y {cyy} vs {}",
        want[(1, 1)]
    );
    let scale = (want[(0, 0)] * want[(1, 1)]).sqrt();
    assert!(
        (cxy - want[(0, 1)]).abs() < tol * scale,
        "cov xy {cxy} vs {}",
        want[(0, 1)]
    );
    let se = (want[(0, 0)].max(want[(1, 1)]) / n).sqrt();
    assert!(
        (mx - want_mean.x).abs() < 4.0 * se + 0.02 * want_mean.norm(),
        "mean x {mx} vs {}",
        want_mean.x
    );
    assert!(
        (my - want_mean.y).abs() < 4.0 * se + 0.02 * want_mean.norm(),
        "mean y {my} vs {}",
        want_mean.y
    );
}

/// Every file, link and stored state the fuzzer makes goes through the app's
/// own doors (the model's restore, OpenLink and Import, as the platform calls
/// them): none panics, a refused one leaves the scenario as it was, and the
/// scenario shown is always one the engine accepts.
#[test]
fn fuzzed_doors_never_panic_and_refusals_keep_the_scenario() {
    use clpt_fuzz::mutate::Mutator;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut m = Model::new();
    let states: Vec<Vec<u8>> = PresetId::ALL
        .iter()
        .map(|id| stored(id.name(), &id.scenario(), 3600.0, STATE_VERSION).into_bytes())
        .collect();
    let links: Vec<Vec<u8>> = PresetId::ALL
        .iter()
        .map(|id| clpt_engine::export::share::fragment_from_scenario(&id.scenario()).into_bytes())
        .collect();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for rel in [
        "assets/scenario-simulation-1.json",
        "assets/glider-track.csv",
        "assets/flow-error-7d.csv",
        "crates/clpt_glider/tests/data/text/deployment.csv",
        "crates/clpt_glider/tests/data/text/unit_541-2026-335-0-0.dba",
        "crates/clpt_glider/tests/data/ngdac/synthglider-20261201T060000Z.nc",
        "crates/clpt_ocean/tests/data/packed_mask.nc",
    ] {
        let bytes = std::fs::read(root.join(rel)).expect("a seed file reads");
        files.push((rel.rsplit('/').next().unwrap_or(rel).to_string(), bytes));
    }
    let file_bytes: Vec<Vec<u8>> = files.iter().map(|f| f.1.clone()).collect();
    let dictionary: &[&[u8]] = &[b"{", b"}", b"\"", b",", b"\n", b"null", b"version", b"s1.", b"NaN"];
    let mut mutator = Mutator::new(20261214);
    let (mut refused, mut accepted) = (0, 0);
    for i in 0..600 {
        let before = m.scenario().clone();
        let (used, what) = match i % 3 {
            0 => {
                let text = String::from_utf8_lossy(&mutator.next(&states, dictionary)).into_owned();
                (matches!(m.restore(&text), Restore::Restored { .. }), "stored state")
            }
            1 => {
                let text = String::from_utf8_lossy(&mutator.next(&links, dictionary)).into_owned();
                let _ = m.apply(Action::OpenLink(format!("#{text}")));
                (m.scenario() != &before, "link")
            }
            _ => {
                let bytes = mutator.next(&file_bytes, dictionary);
                let name = files[i % files.len()].0.clone();
                let revision = m.revision();
                let _ = m.apply(Action::Import { name, bytes });
                (m.revision() != revision, "file")
            }
        };
        if used {
            accepted += 1;
        } else {
            refused += 1;
            assert_eq!(
                m.scenario(),
                &before,
                "a refused {what} (input {i}) changed the scenario"
            );
        }
        let shown = m.scenario();
        assert!(
            Scenario::from_json(&shown.to_json_pretty()).is_ok(),
            "after input {i} ({what}) the scenario shown is one the engine refuses"
        );
    }
    assert!(
        refused > 100 && accepted >= 5,
        "the mutants reach both outcomes: {accepted} used, {refused} refused"
    );
}

// ---- Lessons and the challenge -------------------------------------------------

/// Sets the constant bias of the current scenario.
fn set_bias(m: &mut Model, velocity: [f64; 2]) {
    let mut s = m.scenario().clone();
    s.bias = clpt_engine::Bias::Constant { velocity };
    let _ = m.apply(Action::SetScenario(Box::new(s)));
    assert_eq!(m.messages().error, None);
}

/// What the app does each frame for a scenario that waits for a sample
/// file: reads it from `assets/samples/` and imports it. Returns the names.
fn supply_samples(m: &mut Model) -> Vec<String> {
    let names = m.take_sample_requests();
    for name in &names {
        let bytes = test_file(&format!("assets/samples/{name}"));
        let _ = m.apply(Action::Import {
            name: name.clone(),
            bytes,
        });
    }
    names
}

#[test]
fn the_built_in_lessons_read_and_each_opens_unsolved() {
    let book =
        clpt_lab::lessons::LessonBook::from_json(clpt_lab::lessons::BUILT_IN).expect("assets/lessons.json reads");
    assert!(book.lessons.len() >= 4);
    let mut m = Model::new();
    for lesson in &book.lessons {
        let _ = m.apply(Action::OpenLesson(lesson.id.clone()));
        supply_samples(&mut m);
        assert_eq!(m.messages().error, None, "{}", lesson.id);
        assert_eq!(m.scenario(), &lesson.scenario, "{}: its scenario", lesson.id);
        assert_eq!(m.clock().time_s, 0.0);
        let status = m.lesson_status().expect("a lesson is open");
        assert!(
            !status.solved,
            "{} is solved before the student did anything: {}",
            lesson.id, status.now
        );
        assert_eq!(
            m.fragment(),
            format!("lesson/{}", lesson.id),
            "an unedited lesson links to itself"
        );
        // Every placeholder is filled with a number.
        for p in &lesson.text {
            let filled = clpt_lab::lessons::fill(p, &m);
            assert!(!filled.contains('{'), "{}: {filled}", lesson.id);
        }
    }
}

#[test]
fn lesson_tasks_are_solved_by_the_intended_move_and_not_by_others() {
    let mut m = Model::new();
    let open = |m: &mut Model, id: &str| {
        let _ = m.apply(Action::OpenLesson(id.into()));
        assert_eq!(m.messages().error, None);
    };
    let solved = |m: &Model| m.lesson_status().expect("open").solved;

    // No bias: a bias of 0.08 m/s gives more than 1 km at 10 h; 0.01 m/s does not.
    open(&mut m, "no-bias");
    set_bias(&mut m, [0.01, 0.0]);
    assert!(!solved(&m), "{:?}", m.lesson_status());
    set_bias(&mut m, [-0.08, 0.0]);
    assert!(solved(&m), "{:?}", m.lesson_status());
    assert!(m.lesson_progress().solved.contains(&"no-bias".to_string()));
    assert_eq!(m.messages().notice.as_deref(), Some("Solved: No bias, no error."));

    // Along-track: |e| = |f| t exactly (F_M = 0, f along T) before either arrives.
    open(&mut m, "along-track");
    let k = m.run().times_s.partition_point(|&t| t < 36_000.0);
    assert!(
        (m.run().err_obs(k).norm() - 0.05 * m.run().times_s[k]).abs() < 0.5,
        "{}",
        m.run().err_obs(k)
    );
    set_bias(&mut m, [0.0, 0.05]);
    assert!(!solved(&m), "a cross bias does not make the real glider first");
    set_bias(&mut m, [0.05, 0.0]);
    assert!(solved(&m), "{:?}", m.lesson_status());

    // Cross-track: the linearized formula (|f| r/s) ln(r0/r) holds; turning f along the track solves it, zeroing it does not count.
    open(&mut m, "cross-track");
    let run = m.run();
    let k = run.times_s.partition_point(|&t| t < 36_000.0);
    let r = run.virtual_m[k].norm();
    let formula = 0.05 * r / 0.24 * (20_000.0 / r).ln();
    let (_, cross_lin) = run.along_tn(k, run.err_lin_m[k].expect("linearized"));
    assert!(
        (cross_lin.abs() - formula).abs() < 0.01 * formula,
        "{cross_lin} vs {formula}"
    );
    set_bias(&mut m, [0.0, 0.0]);
    assert!(!solved(&m), "zeroing f does not count");
    set_bias(&mut m, [0.05, 0.0]);
    assert!(solved(&m), "{:?}", m.lesson_status());

    // The horizon: moving the goal away from the start lengthens it past 30 h; toward it, not.
    open(&mut m, "horizon");
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [-10_000.0, 4_000.0]));
    assert!(!solved(&m), "{:?}", m.lesson_status());
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [30_000.0, -12_000.0]));
    assert!(solved(&m), "{:?}", m.lesson_status());
    let cf = m.run().closed_form.expect("the closed form applies");
    assert!(cf.r0_m / cf.beta_m_s >= 30.0 * 3600.0);

    // Tidal: reaching 12 h solves it, 1 h does not.
    open(&mut m, "tidal");
    let _ = m.apply(Action::SetTime(3600.0));
    assert!(!solved(&m));
    let _ = m.apply(Action::SetTime(43_200.0));
    assert!(solved(&m), "{:?}", m.lesson_status());

    // Sampled control: surfacing every 3 h is not enough at 17 h, every hour is.
    open(&mut m, "sampled");
    let surfacing = |m: &mut Model, period_s: f64| {
        let mut s = m.scenario().clone();
        s.surfacing_period_s = Some(period_s);
        let _ = m.apply(Action::SetScenario(Box::new(s)));
    };
    surfacing(&mut m, 10_800.0);
    assert!(!solved(&m), "{:?}", m.lesson_status());
    surfacing(&mut m, 3_600.0);
    assert!(solved(&m), "{:?}", m.lesson_status());

    // A transect: the first switches, as the run gives them; a bias with an along-track part
    // of 0.03 m/s or so pulls them more than an hour apart, the lesson's own 1/16 of the paper's does not.
    open(&mut m, "transect");
    let first = |m: &Model| {
        (
            m.run()
                .switches_virtual_s
                .first()
                .copied()
                .expect("the virtual glider switches"),
            m.run()
                .switches_real_s
                .first()
                .copied()
                .expect("the real glider switches"),
        )
    };
    let (v, r) = first(&m);
    assert!((r - v).abs() < 3600.0, "{v} {r}");
    assert!(!solved(&m), "{:?}", m.lesson_status());
    let text = clpt_lab::lessons::fill("{switch_virtual_h} {switch_real_h} {e_switch_m}", &m);
    let k = m.run().times_s.partition_point(|&t| t < v.max(r));
    assert_eq!(
        text,
        format!(
            "{:.2} h {:.2} h {:.0} m",
            v / 3600.0,
            r / 3600.0,
            m.run().err_obs(k).norm()
        )
    );
    set_bias(&mut m, [0.03, -0.03]);
    let (v, r) = first(&m);
    assert!((r - v).abs() >= 3600.0, "{v} {r}");
    assert!(solved(&m), "{:?}", m.lesson_status());

    // A model file: the lesson waits for its sample, which the app asks for once; the real glider
    // strands on the file's land; a goal farther south-east keeps both in the water.
    let _ = m.apply(Action::OpenLesson("model-file".into()));
    assert!(m.lesson_waiting() && m.lesson_status().is_none());
    assert_eq!(m.waiting_for(), vec!["cmems-like-uovo.nc".to_string()]);
    assert_eq!(supply_samples(&mut m), vec!["cmems-like-uovo.nc".to_string()]);
    assert!(m.take_sample_requests().is_empty(), "asked for once");
    assert!(!m.lesson_waiting());
    assert_eq!(m.current_lesson().map(|(_, l)| l.id.as_str()), Some("model-file"));
    assert!(m.run().stranded_real.is_some(), "{:?}", m.lesson_status());
    assert!(
        m.run().closed_form.is_none(),
        "F_M varies: the closed form does not apply"
    );
    assert!(!solved(&m));
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [5_000.0, 12_000.0]));
    assert_eq!(m.messages().error, None);
    assert!(solved(&m), "{:?}", m.lesson_status());

    // Next and Previous walk the book; the ends hold.
    open(&mut m, "no-bias");
    let _ = m.apply(Action::StepLesson(-1));
    assert_eq!(m.current_lesson().map(|(i, _)| i), Some(0));
    let _ = m.apply(Action::StepLesson(1));
    assert_eq!(m.current_lesson().map(|(_, l)| l.id.as_str()), Some("along-track"));
    let last = m.lessons().lessons.len() - 1;
    let _ = m.apply(Action::OpenLesson(m.lessons().lessons[last].id.clone()));
    let _ = m.apply(Action::StepLesson(1));
    assert_eq!(m.current_lesson().map(|(i, _)| i), Some(last));
}

#[test]
fn lessons_open_from_links_and_progress_survives_a_reload() {
    let mut m = Model::new();
    assert_eq!(m.open_link("#lesson/cross-track"), LinkOutcome::Loaded);
    assert_eq!(m.current_lesson().map(|(_, l)| l.id.as_str()), Some("cross-track"));
    let before = m.scenario().clone();
    assert_eq!(m.open_link("#lesson/nope"), LinkOutcome::Refused);
    assert!(m.messages().error.as_deref().unwrap_or("").contains("no lesson 'nope'"));
    assert_eq!(m.scenario(), &before);
    set_bias(&mut m, [0.05, 0.0]);
    assert!(m.lesson_progress().solved.contains(&"cross-track".to_string()));
    let text = clpt_lab::stored_state_text(&m, false).expect("the state serialises");
    let mut again = Model::new();
    assert!(matches!(again.restore(&text), Restore::Restored { .. }));
    assert_eq!(again.lesson_progress(), m.lesson_progress());
    assert_eq!(
        again.source(),
        &Source::Lesson {
            id: "cross-track".into()
        }
    );
    // Reset goes back to the lesson's own scenario.
    let _ = again.apply(Action::Reset);
    assert_eq!(
        again.scenario().bias,
        clpt_engine::Bias::Constant { velocity: [0.0, 0.05] }
    );
}

#[test]
fn a_teachers_lessons_file_opens_and_a_bad_one_is_refused_by_field() {
    let mut m = Model::new();
    let mut book: serde_json::Value = serde_json::from_str(clpt_lab::lessons::BUILT_IN).unwrap();
    book["lessons"].as_array_mut().unwrap().truncate(2);
    book["lessons"][0]["id"] = "mine".into();
    let _ = m.apply(Action::Import {
        name: "class.json".into(),
        bytes: book.to_string().into_bytes(),
    });
    assert_eq!(m.messages().error, None);
    assert_eq!(m.lessons().lessons.len(), 2);
    assert_eq!(m.current_lesson().map(|(_, l)| l.id.as_str()), Some("mine"));
    let before = m.scenario().clone();
    for (edit, expect) in [
        (
            serde_json::json!({"kind": "error_above", "t_s": 1e9, "min_m": 10}),
            "task.t_s must be within",
        ),
        (serde_json::json!({"kind": "teleport"}), "lessons[0].task"),
    ] {
        let mut bad = book.clone();
        bad["lessons"][0]["task"] = edit;
        let _ = m.apply(Action::Import {
            name: "bad.json".into(),
            bytes: bad.to_string().into_bytes(),
        });
        let err = m.messages().error.clone().unwrap_or_default();
        assert!(err.contains(expect), "{err}");
        assert_eq!(m.scenario(), &before);
        assert_eq!(m.lessons().lessons.len(), 2, "the lessons open are kept");
    }
    let mut bad = book.clone();
    bad["lessons"][1]["text"][0] = "Speed {warp}".into();
    let _ = m.apply(Action::Import {
        name: "bad.json".into(),
        bytes: bad.to_string().into_bytes(),
    });
    assert!(
        m.messages()
            .error
            .as_deref()
            .unwrap_or("")
            .contains("unknown placeholder {warp}")
    );
}

#[test]
fn the_challenge_is_reproducible_and_scored_at_the_fixes() {
    let start = |seed: u64| {
        let mut m = Model::new();
        let _ = m.apply(Action::StartChallenge {
            seed,
            max_bias_m_s: 0.1,
        });
        assert_eq!(m.messages().error, None);
        m
    };
    let (a, b, other) = (start(7), start(7), start(8));
    let (ca, cb) = (a.challenge().unwrap().clone(), b.challenge().unwrap().clone());
    assert_eq!(ca.truth_m_s, cb.truth_m_s, "same seed, same hidden bias");
    assert_eq!(ca.fixes.len(), cb.fixes.len());
    assert!(
        ca.fixes
            .iter()
            .zip(&cb.fixes)
            .all(|(x, y)| x.position_m == y.position_m)
    );
    assert_ne!(ca.truth_m_s, other.challenge().unwrap().truth_m_s);
    assert!(ca.truth_m_s.norm() <= 0.1);
    // The hidden bias is not in the scenario: the guess starts at zero.
    assert_eq!(a.scenario().bias, clpt_engine::Bias::Constant { velocity: [0.0, 0.0] });
    // The fixes arrive as the run plays: none at t = 0 (the clock starts playing), the first
    // at 1 h, all by the end; the track is all of them from the start.
    let mut a = a;
    assert_eq!(a.clock().time_s, 0.0);
    assert!(a.clock().playing);
    assert_eq!(a.fixes_shown(), 0);
    assert_eq!(a.challenge_rms_m(), None, "no score before the first fix");
    let _ = a.apply(Action::SetTime(5.5 * 3600.0));
    assert_eq!(a.fixes_shown(), 5);
    let five = a.challenge_rms_m().unwrap();
    let run = a.run();
    let cmp = &a.track().unwrap().comparison;
    let by_hand = (cmp.fixes[..5]
        .iter()
        .map(|f| (run.real_m[f.index] - f.position_m).norm_squared())
        .sum::<f64>()
        / 5.0)
        .sqrt();
    assert!((five - by_hand).abs() < 1e-9, "{five} vs {by_hand}");
    let end = a.scenario().duration_s;
    let _ = a.apply(Action::SetTime(end));
    assert_eq!(a.fixes_shown(), ca.fixes.len());
    // The truth scores the GPS noise alone (RMS of a 2-D Gaussian of 20 m per axis: 28 m); zero scores worse.
    let zero = a.challenge_rms_m().unwrap();
    let mut m = start(7);
    let _ = m.apply(Action::SetTime(end));
    let truth = m.challenge().unwrap().truth_m_s;
    set_bias(&mut m, [truth.x, truth.y]);
    let best = m.challenge_rms_m().unwrap();
    let n = m.challenge().unwrap().fixes.len() as f64;
    // The sample RMS of n such distances: within 4 standard errors of 28.3 m.
    assert!(
        (best - 20.0 * 2f64.sqrt()).abs() < 4.0 * 20.0 / n.sqrt(),
        "{best} m over {n} fixes"
    );
    assert!(zero > best, "{zero} vs {best}");
    // Revealed: the least-squares estimate from the fixes is near the truth (within 0.01 m/s here).
    let _ = m.apply(Action::RevealChallenge);
    assert!(m.challenge().unwrap().revealed);
    let est = m.track().unwrap().comparison.bias.expect("an estimate").bias_m_s;
    assert!((est - truth).norm() < 0.01, "{est} vs {truth}");
    let _ = m.apply(Action::EndChallenge);
    assert!(m.challenge().is_none() && m.track().is_none());
    // A range outside 0.01–0.5 m/s is refused by name.
    let before = m.scenario().clone();
    let _ = m.apply(Action::StartChallenge {
        seed: 1,
        max_bias_m_s: 2.0,
    });
    assert!(
        m.messages()
            .error
            .as_deref()
            .unwrap_or("")
            .contains("challenge.max_bias_m_s")
    );
    assert_eq!(m.scenario(), &before);
}

#[test]
fn a_challenge_survives_a_reload_and_a_new_scenario_ends_it() {
    let mut m = Model::new();
    let _ = m.apply(Action::StartChallenge {
        seed: 11,
        max_bias_m_s: 0.2,
    });
    set_bias(&mut m, [0.02, -0.01]);
    let _ = m.apply(Action::SetTime(7_200.0));
    let text = clpt_lab::stored_state_text(&m, false).expect("serialises");
    assert!(!text.contains("truth"), "the hidden bias is not stored as such");
    let mut r = Model::new();
    assert!(matches!(r.restore(&text), Restore::Restored { .. }));
    let (c, rc) = (m.challenge().unwrap(), r.challenge().expect("the challenge is back"));
    assert_eq!((rc.seed, rc.max_bias_m_s, rc.revealed), (11, 0.2, false));
    assert_eq!(rc.truth_m_s, c.truth_m_s);
    assert!(
        rc.fixes
            .iter()
            .zip(&c.fixes)
            .all(|(x, y)| x.position_m == y.position_m && x.t_s == y.t_s)
    );
    assert_eq!(r.scenario(), m.scenario(), "the student's guess is kept");
    assert_eq!(r.fixes_shown(), 2, "the fixes of the first 2 h");
    assert_eq!(r.challenge_rms_m(), m.challenge_rms_m());
    // Revealed, it stays revealed.
    let _ = r.apply(Action::RevealChallenge);
    let text = clpt_lab::stored_state_text(&r, false).unwrap();
    let mut again = Model::new();
    let _ = again.restore(&text);
    assert!(again.challenge().unwrap().revealed);
    assert_eq!(again.fixes_shown(), c.fixes.len(), "revealed: all the fixes");
    // Loading a preset ends the challenge and drops its fixes.
    let _ = again.apply(Action::LoadPreset(PresetId::Simulation2));
    assert!(again.challenge().is_none() && again.track().is_none());
}

#[test]
fn a_link_reload_keeps_the_lessons_solved() {
    // A student solves a lesson, edits its scenario (the address becomes an s1. link) and reloads.
    let mut m = Model::new();
    let _ = m.apply(Action::OpenLesson("along-track".into()));
    set_bias(&mut m, [0.05, 0.0]);
    assert_eq!(m.lesson_progress().solved, vec!["along-track".to_string()]);
    let stored = clpt_lab::stored_state_text(&m, false).expect("serialises");
    let fragment = m.fragment();
    assert!(
        fragment.starts_with("s1."),
        "an edited lesson links to its scenario: {fragment}"
    );
    let mut reloaded = Model::new();
    assert_eq!(reloaded.open_link(&fragment), LinkOutcome::Loaded);
    reloaded.merge_lesson_progress(&stored);
    assert_eq!(
        reloaded.lesson_progress(),
        m.lesson_progress(),
        "solved and open lesson kept"
    );
    // Another scenario in the link: the solved list is kept, the lesson is not reopened over it.
    let mut other = Model::new();
    let _ = other.open_link(&clpt_engine::export::share::fragment_from_scenario(
        &PresetId::Simulation2.scenario(),
    ));
    other.merge_lesson_progress(&stored);
    assert_eq!(other.lesson_progress().solved, vec!["along-track".to_string()]);
    assert_eq!(other.lesson_progress().current, None);
    other.merge_lesson_progress("not json");
    assert_eq!(other.lesson_progress().solved.len(), 1);
}

#[test]
fn a_map_worker_refuses_a_request_whose_scenario_it_cannot_read_for_that_request_alone() {
    use clpt_lab::map_worker::{FromWorker, ToWorker, WorkerState};
    let scenario = Model::new().scenario().clone();
    let start = |generation| ToWorker::Start {
        generation,
        scenario: Box::new(scenario.clone()),
        spec: coastal_map_spec(),
        with_land: false,
    };
    // A request as it crosses, with its scenario's speed set outside the allowed range.
    let unreadable = |json: String| {
        let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
        v["scenario"]["speed"] = serde_json::json!(-1.0);
        v.to_string()
    };
    let mut w = WorkerState::default();
    assert!(w.receive_encoded(&start(1).encode().0, None).is_none());
    assert!(matches!(w.tick(1.0), Some(FromWorker::Values { generation: 1, .. })));
    // The map being computed is dropped and that request alone refused, naming the field.
    match w.receive_encoded(&unreadable(start(2).encode().0), None) {
        Some(FromWorker::Failed { generation: 2, error }) => {
            assert!(error.contains("scenario") && error.contains("speed"), "{error}")
        }
        other => panic!("{other:?}"),
    }
    assert!(w.is_idle() && w.tick(1.0).is_none());
    // The worker still computes the next request.
    assert!(w.receive_encoded(&start(3).encode().0, None).is_none());
    assert!(matches!(
        w.tick(1.0),
        Some(FromWorker::Values {
            generation: 3,
            first: 0,
            ..
        })
    ));
    // The same for a Monte Carlo request; anything else unreadable breaks the worker.
    let ensemble = ToWorker::StartEnsemble {
        generation: 4,
        scenario: Box::new(scenario.clone()),
        with_land: false,
        spec: clpt_lab::map_worker::EnsembleSpec {
            members: 5,
            bias_std_m_s: 0.02,
            seed: 1,
            snapshots: vec![0, 10],
        },
    };
    match w.receive_encoded(&unreadable(ensemble.encode().0), None) {
        Some(FromWorker::EnsembleFailed { generation: 4, error }) => assert!(error.contains("speed"), "{error}"),
        other => panic!("{other:?}"),
    }
    match w.receive_encoded(r#"{"kind":"start"}"#, None) {
        Some(FromWorker::Broken { error }) => assert!(error.contains("map worker request"), "{error}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn slocum_binary_files_wait_for_their_cache_and_read_as_the_library_does() {
    let dir = format!("{}/crates/clpt_glider/tests/data/slocum", env!("CARGO_MANIFEST_DIR"));
    let read = |n: &str| std::fs::read(format!("{dir}/{n}")).unwrap();
    let mut m = Model::new();
    let before = m.scenario().clone();
    let sbd = "amadeus-2014-204-05-000.sbd";
    let _ = m.apply(Action::Import {
        name: sbd.into(),
        bytes: read(sbd),
    });
    let e = m.messages().error.clone().expect("the cache is missing");
    assert!(e.contains("093bd5ed.cac") && e.starts_with(sbd), "{e}");
    assert!(m.glider().is_none());
    assert_eq!(m.scenario(), &before, "a refused file keeps the scenario");
    // The cache, opened after the file: the waiting file is read.
    let _ = m.apply(Action::Import {
        name: "093bd5ed.cac".into(),
        bytes: read("cache/093bd5ed.cac"),
    });
    assert_eq!(m.messages().error, None);
    let g = m.glider().expect("read once its cache is open");
    let mut cache = clpt_glider::SensorCache::new();
    cache.add("093bd5ed.cac", &read("cache/093bd5ed.cac")).unwrap();
    let want = clpt_glider::read_files_with([(sbd, read(sbd).as_slice())], &cache).unwrap();
    assert_eq!(
        g.fix_times_unix_s,
        want.fixes.iter().map(|f| f.t_unix_s).collect::<Vec<_>>()
    );
    assert_eq!(g.currents.len(), want.currents.len());
    assert!(!want.fixes.is_empty() && !want.currents.is_empty());
    // The cache stays for the session: cleared and opened again, the file reads at once.
    let _ = m.apply(Action::ClearGlider);
    assert!(m.glider().is_none());
    let _ = m.apply(Action::Import {
        name: sbd.into(),
        bytes: read(sbd),
    });
    assert_eq!(m.messages().error, None);
    assert_eq!(m.glider().unwrap().fix_times_unix_s, g_times(&want));
    // A compressed flight file with its compressed cache, the cache first.
    let _ = m.apply(Action::ClearGlider);
    let _ = m.apply(Action::Import {
        name: "06a36d4e.ccc".into(),
        bytes: read("cache/06a36d4e.ccc"),
    });
    let _ = m.apply(Action::Import {
        name: "01600001.dcd".into(),
        bytes: read("01600001.dcd"),
    });
    assert_eq!(m.messages().error, None);
    let plain = clpt_glider::read_files([
        ("01600001.dbd", read("01600001.dbd").as_slice()),
        ("06a36d4e.cac", read("cache/06a36d4e.cac").as_slice()),
    ])
    .unwrap();
    assert_eq!(m.glider().unwrap().fix_times_unix_s, g_times(&plain));
    // A corrupted compressed file is refused by name and the deployment stays.
    let mut broken = read("01600001.dcd");
    broken.truncate(broken.len() / 2);
    let _ = m.apply(Action::Import {
        name: "cut.dcd".into(),
        bytes: broken,
    });
    let e = m.messages().error.clone().expect("refused");
    assert!(e.starts_with("cut.dcd:") && e.contains("truncated"), "{e}");
    assert_eq!(m.glider().unwrap().fix_times_unix_s, g_times(&plain));
}

fn g_times(d: &clpt_glider::Deployment) -> Vec<f64> {
    d.fixes.iter().map(|f| f.t_unix_s).collect()
}

#[test]
fn the_estimate_on_a_model_file_with_the_coast_is_gauss_newton_after_a_drag_settles() {
    use clpt_engine::estimation::shown::{Estimator, Method, estimate_bias};
    let mut m = Model::new();
    let _ = m.apply(Action::LandLoaded(land_10m_asset()));
    use_the_cmems_surface(&mut m);
    let mut s = m.scenario().clone();
    s.surfacing_period_s = Some(3.0 * 3600.0);
    s.gps_noise_m = 10.0;
    let _ = m.apply(Action::SetScenario(Box::new(s)));
    assert_eq!(m.messages().error, None);
    assert!(m.prepared().land.is_some(), "the coastline applies");
    // Right after the change: the linear fit, waiting for a settled frame.
    assert_eq!(m.bias_estimate().map(|e| e.method), Some(Method::LinearFit));
    assert!(m.estimate_refining());
    // A drag frame keeps it waiting; two frames without a change run Gauss–Newton.
    let goal = m.scenario().goal;
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [goal[0] + 200.0, goal[1]]));
    assert!(m.step_estimate(), "the frame of the change asks for another");
    assert_eq!(m.bias_estimate().map(|e| e.method), Some(Method::LinearFit));
    assert!(!m.step_estimate());
    let shown = *m.bias_estimate().expect("an estimate");
    assert_eq!(shown.method, Method::GaussNewton);
    assert_eq!(m.estimate_error(), None);
    // The same as the engine's on the model's own prepared scenario: the file's grids and the coast.
    let engine = estimate_bias(m.prepared(), m.run(), Estimator::Constant)
        .unwrap()
        .unwrap();
    assert_eq!(shown, engine);
    let clpt_engine::Bias::Constant { velocity } = m.scenario().bias else {
        panic!("a constant bias on the file: {:?}", m.scenario().bias)
    };
    let truth = clpt_engine::Vec2::from(velocity);
    let sd = shown.std_m_s();
    for c in 0..2 {
        assert!((shown.bias_m_s[c] - truth[c]).abs() < 5.0 * sd[c], "{shown:?}");
    }
}

fn open_all(m: &mut Model, files: &[(String, Vec<u8>)]) {
    for (name, bytes) in files {
        let _ = m.apply(Action::Import {
            name: name.clone(),
            bytes: bytes.clone(),
        });
        assert_eq!(m.messages().error, None, "{name}");
    }
}

#[test]
fn a_deployment_and_a_model_file_make_one_run_in_either_order() {
    let glider = ngdac_files();
    // The model file first, used as F_M, then the deployment.
    let mut a = Model::new();
    use_the_cmems_surface(&mut a);
    open_all(&mut a, &glider);
    // The deployment first, then the model file.
    let mut b = Model::new();
    open_all(&mut b, &glider);
    use_the_cmems_surface(&mut b);
    assert_eq!(b.messages().error, None);
    assert_eq!(a.scenario(), b.scenario(), "the same run in either order");
    let run = a.deployment_run().expect("the run is the deployment's").clone();
    assert_eq!(b.deployment_run(), Some(&run));
    // A goal dragged is the deployment's goal too: exactly where it was put, and the fixes are compared.
    assert!(b.track().unwrap().comparison.not_this_run.is_some());
    let _ = b.apply(Action::MoveMarker(Marker::Goal, [9_000.0, 12_000.0]));
    assert_eq!(b.messages().error, None);
    assert_eq!(b.scenario().goal, [9_000.0, 12_000.0]);
    assert_eq!(b.deployment_run().unwrap().goal_from.as_deref(), Some("given by you"));
    assert_eq!(b.track().unwrap().comparison.not_this_run, None);
    assert!(
        b.scenario()
            .description
            .as_deref()
            .unwrap_or("")
            .contains("to the goal given by you")
    );

    // It starts at the first fix where the model file has a value (read here from the whole file).
    let d = clpt_glider::read_files(glider.iter().map(|(n, b)| (n.as_str(), b.as_slice()))).unwrap();
    let field = clpt_ocean::OceanFile::from_bytes(&test_file(CMEMS))
        .unwrap()
        .load(&clpt_ocean::LoadOptions::default())
        .unwrap();
    let covered: Vec<bool> = d
        .fixes
        .iter()
        .map(|f| field.velocity(f.t_unix_s, f.lat_deg, f.lon_deg).is_some())
        .collect();
    assert_eq!(Some(run.start_fix), covered.iter().position(|&c| c), "{covered:?}");
    let s = a.scenario();
    let t0 = d.fixes[run.start_fix].t_unix_s;
    match &s.model_flow {
        clpt_engine::ModelFlow::Netcdf(src) => {
            assert_eq!(
                src.start_time, s.start_time,
                "the model file is timed from the start fix"
            );
        }
        other => panic!("{other:?}"),
    }
    // The run ends at the last fix or at the file's last time, whichever is first.
    let file_end = field.times_unix_s.last().copied().unwrap();
    let last_fix = d.fixes.last().unwrap().t_unix_s;
    assert_eq!(s.duration_s, (last_fix.min(file_end) - t0).max(3600.0));

    // The flow error at the glider is the file's layer at each current, before the start too.
    let fe = a.glider_flow_error().unwrap();
    let expected: Vec<(f64, [f64; 2])> = d
        .currents
        .iter()
        .filter_map(|c| {
            let (mu, mv) = field.velocity(c.t_unix_s, c.lat_deg, c.lon_deg)?;
            Some((c.t_unix_s - t0, [c.u_m_s - mu, c.v_m_s - mv]))
        })
        .collect();
    assert!(!expected.is_empty());
    assert_eq!(fe.samples.len(), expected.len());
    for ((t, f), (te, fe)) in fe.samples.iter().zip(&expected) {
        assert_eq!(t, te);
        assert!((f.x - fe[0]).abs() < 1e-12 && (f.y - fe[1]).abs() < 1e-12);
    }
    assert_eq!(fe.skipped, d.currents.len() - expected.len());

    // A goal typed, the fixes are compared: (a) is the mean of the samples inside the run.
    let _ = a.apply(Action::SetDeploymentGoal {
        lat_deg: "33.6".into(),
        lon_deg: "-78.6".into(),
    });
    assert_eq!(a.messages().error, None);
    let _ = a.apply(Action::CompareAtFixes);
    let c = a.fix_comparison().unwrap().as_ref().expect("compared").clone();
    let inside: Vec<[f64; 2]> = expected
        .iter()
        .filter(|(t, _)| (0.0..=a.scenario().duration_s).contains(t))
        .map(|(_, f)| *f)
        .collect();
    assert_eq!(c.samples_in_window, inside.len());
    let mean = [
        inside.iter().map(|f| f[0]).sum::<f64>() / inside.len() as f64,
        inside.iter().map(|f| f[1]).sum::<f64>() / inside.len() as f64,
    ];
    match &c.predictions[0].bias {
        Some(clpt_engine::Bias::Constant { velocity }) => {
            assert!((velocity[0] - mean[0]).abs() < 1e-12 && (velocity[1] - mean[1]).abs() < 1e-12)
        }
        other => panic!("{other:?}"),
    }
    // A drag of the start reads nothing again and keeps the flow error.
    let resolves = a.stage_runs().resolves;
    let _ = a.apply(Action::MoveMarker(Marker::Start, [200.0, 100.0]));
    assert_eq!(a.stage_runs().resolves, resolves);
    assert_eq!(a.glider_flow_error().unwrap(), fe);
}

#[test]
fn slocum_files_steer_the_run_to_their_waypoint() {
    let dir = format!("{}/crates/clpt_glider/tests/data/slocum", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for e in std::fs::read_dir(format!("{dir}/cache")).unwrap() {
        let p = e.unwrap().path();
        files.push((
            p.file_name().unwrap().to_string_lossy().into(),
            std::fs::read(&p).unwrap(),
        ));
    }
    for n in [
        "amadeus-2014-204-05-000.sbd",
        "amadeus-2014-204-05-000.tbd",
        "amadeus-2014-204-05-001.sbd",
        "amadeus-2014-204-05-002.sbd",
    ] {
        files.push((n.to_string(), std::fs::read(format!("{dir}/{n}")).unwrap()));
    }
    let mut m = Model::new();
    open_all(&mut m, &files);
    let run = m.deployment_run().expect("the deployment's run").clone();
    assert!(
        run.goal_from.as_deref().unwrap_or("").contains("c_wpt_lat/c_wpt_lon"),
        "{:?}",
        run.goal_from
    );
    let s = m.scenario();
    let goal = s.origin.unwrap().local_from_lat_lon(54.28, 7.575);
    assert_eq!(s.goal, [goal.x, goal.y]);
    // Three segments: the waypoint switch inside the run is said, and the fixes are compared (the goal is the files').
    assert!(
        run.warnings.iter().any(|w| w.contains("switched waypoint")),
        "{:?}",
        run.warnings
    );
    let track = m.track().unwrap();
    assert_eq!(track.comparison.not_this_run, None);
    assert!(!track.comparison.fixes.is_empty());
}

#[test]
fn a_tracks_bias_is_gauss_newton_once_the_scenario_settles() {
    use clpt_engine::estimation::track::BiasFit;
    let mut m = Model::new();
    let _ = m.apply(Action::LoadPreset(PresetId::Simulation1));
    let run = m.run().clone();
    let mut text = String::from("t_s,x_m,y_m\n");
    for k in (0..run.len()).step_by(120).filter(|&k| run.sensitivity_s[k].is_some()) {
        text += &format!("{},{},{}\n", run.times_s[k], run.real_m[k].x, run.real_m[k].y);
    }
    let _ = m.apply(Action::Import {
        name: "own-track.csv".into(),
        bytes: text.into_bytes(),
    });
    assert_eq!(m.messages().error, None);
    let fit = |m: &Model| {
        m.track()
            .map(|t| (t.comparison.bias_fit, t.comparison.bias.map(|b| b.bias_m_s)))
    };
    let (how, linear) = fit(&m).expect("a track");
    assert_eq!(how, BiasFit::Linear, "right after the import: the linear fit");
    // Two frames without a change run Gauss–Newton from it, on the model's prepared scenario.
    assert!(m.step_estimate());
    assert!(!m.step_estimate());
    let (how, refined) = fit(&m).expect("a track");
    assert!(matches!(how, BiasFit::GaussNewton { .. }), "{how:?}");
    let mut engine = clpt_engine::estimation::track::compare_track(m.run(), &m.track().unwrap().fixes, 0.0);
    engine.refine_bias(m.prepared(), m.run(), 0.0).unwrap();
    assert_eq!(refined, engine.bias.map(|b| b.bias_m_s));
    let clpt_engine::Bias::Constant { velocity } = m.scenario().bias else {
        panic!("Simulation I has a constant bias")
    };
    let truth = clpt_engine::Vec2::new(velocity[0], velocity[1]);
    assert!((refined.unwrap() - truth).norm() < 1e-7 && (linear.unwrap() - truth).norm() > 1e-3);
    // A change of the run shows the linear fit again until it settles.
    let goal = m.scenario().goal;
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [goal[0] + 200.0, goal[1]]));
    assert_eq!(fit(&m).unwrap().0, BiasFit::Linear);
    // With the Kalman estimator the shown estimate is the best at once: a drag runs it once and the
    // track's Gauss–Newton waits for the settled frame, which does not run the Kalman filter again.
    let mut s = m.scenario().clone();
    s.surfacing_period_s = Some(3.0 * 3600.0);
    let _ = m.apply(Action::SetScenario(Box::new(s)));
    let _ = m.apply(Action::SetEstimator(
        clpt_engine::estimation::shown::Estimator::GaussMarkov {
            std_m_s: 0.03,
            tau_s: 6.0 * 3600.0,
        },
    ));
    while m.step_estimate() {}
    let before = m.stage_runs();
    let goal = m.scenario().goal;
    let _ = m.apply(Action::MoveMarker(Marker::Goal, [goal[0] - 200.0, goal[1]]));
    let moved = m.stage_runs();
    assert_eq!(moved.estimates - before.estimates, 1, "the drag's Kalman estimate");
    assert_eq!(
        moved.track_refinements, before.track_refinements,
        "no Gauss–Newton while dragging"
    );
    assert_eq!(fit(&m).unwrap().0, BiasFit::Linear);
    while m.step_estimate() {}
    let settled = m.stage_runs();
    assert_eq!(
        settled.estimates, moved.estimates,
        "the Kalman estimate is not run again"
    );
    assert_eq!(settled.track_refinements - moved.track_refinements, 1);
    assert!(matches!(fit(&m).unwrap().0, BiasFit::GaussNewton { .. }));
}

/// The browser fetches the file readers for NetCDF and glider data files,
/// and only for them (`clpt_lab::needs_file_readers`).
#[test]
fn only_netcdf_and_glider_files_wait_for_the_file_readers() {
    let needs = [
        ("cmems-like-uovo.nc", test_file(CMEMS)),
        ("two_pairs.nc", test_file("crates/clpt_ocean/tests/data/two_pairs.nc")),
        (
            "synthglider-20261201T060000Z.nc",
            test_file("crates/clpt_glider/tests/data/ngdac/synthglider-20261201T060000Z.nc"),
        ),
        (
            "amadeus-2014-204-05-000.sbd",
            test_file("crates/clpt_glider/tests/data/slocum/amadeus-2014-204-05-000.sbd"),
        ),
        (
            "01600001.dcd",
            test_file("crates/clpt_glider/tests/data/slocum/01600001.dcd"),
        ),
        (
            "unit_541-2026-335-0-0.dba",
            test_file("crates/clpt_glider/tests/data/text/unit_541-2026-335-0-0.dba"),
        ),
        (
            "deployment.csv",
            test_file("crates/clpt_glider/tests/data/text/deployment.csv"),
        ),
    ];
    for (name, bytes) in &needs {
        assert!(clpt_lab::needs_file_readers(name, bytes), "{name}");
    }
    let not = [
        ("scenario.json", test_file("assets/scenario-simulation-1.json")),
        ("glider-track.csv", test_file("assets/glider-track.csv")),
        ("flow-error-7d.csv", test_file("assets/flow-error-7d.csv")),
        ("lessons.json", test_file("assets/lessons.json")),
        (
            "093bd5ed.cac",
            test_file("crates/clpt_glider/tests/data/slocum/cache/093bd5ed.cac"),
        ),
        // Refused by its first bytes before any reader is needed.
        ("garbled.sbd", b"\x00\xffnot a Slocum file".to_vec()),
    ];
    for (name, bytes) in &not {
        assert!(!clpt_lab::needs_file_readers(name, bytes), "{name}");
    }
    // The refusal names the file and what its bytes are not.
    let mut m = Model::new();
    let _ = m.apply(Action::Import {
        name: "garbled.sbd".into(),
        bytes: b"\x00\xffnot a Slocum file".to_vec(),
    });
    let e = m.messages().error.clone().unwrap_or_default();
    assert!(e.starts_with("garbled.sbd: a Slocum binary file by its name"), "{e}");
}

/// The files of a Slocum deployment read the same whatever order they are
/// opened (or, in the browser, arrive) in: a science file, or a segment
/// without a GPS fix, opened before the flight files is kept for them.
#[test]
fn a_slocum_deployment_reads_the_same_in_any_order_its_files_arrive() {
    let dir = format!("{}/crates/clpt_glider/tests/data/slocum", env!("CARGO_MANIFEST_DIR"));
    let read = |n: &str| std::fs::read(format!("{dir}/{n}")).unwrap();
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("amadeus-2014-204-05-00"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 7);
    let open = |order: &[String]| {
        let mut m = Model::new();
        for e in std::fs::read_dir(format!("{dir}/cache")).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            let _ = m.apply(Action::Import {
                bytes: read(&format!("cache/{name}")),
                name,
            });
        }
        let mut notices = Vec::new();
        for name in order {
            let _ = m.apply(Action::Import {
                name: name.clone(),
                bytes: read(name),
            });
            assert_eq!(m.messages().error, None, "{name} in {order:?}");
            notices.push(m.messages().notice.clone().unwrap_or_default());
        }
        let g = m.glider().expect("the deployment").clone();
        (g.names.len(), g.fix_times_unix_s, g.currents.len(), notices)
    };
    let (n, fixes, currents, _) = open(&files);
    assert_eq!(n, 7);
    assert!(fixes.len() >= 2 && currents >= 1);
    let reversed: Vec<String> = files.iter().rev().cloned().collect();
    assert!(reversed[0].ends_with(".tbd"), "a science file first: {reversed:?}");
    let fixless_first: Vec<String> = files
        .iter()
        .filter(|f| f.contains("-001."))
        .chain(files.iter().filter(|f| !f.contains("-001.")))
        .cloned()
        .collect();
    for order in [reversed, fixless_first] {
        let (n2, fixes2, currents2, notices) = open(&order);
        assert_eq!((n2, &fixes2, currents2), (7, &fixes, currents), "{order:?}");
        assert!(
            notices[0].contains("kept; the glider files so far have no surfacing fix"),
            "{}",
            notices[0]
        );
    }
}
