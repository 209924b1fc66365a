//! Land: the committed coastline assets decoded against what the Python
//! encoder recorded (`assets/coast/manifest.json`: counts, bounding box, and
//! the even–odd state of probe points computed in Python), known places on
//! land and at sea, corrupt files refused without a panic, the grid index
//! against the exact unindexed tests, and stranding on a synthetic straight
//! coast against the constant-velocity crossing time.

use clpt_engine::base::geom::{GeoOrigin, Vec2};
use clpt_engine::land::{Land, LandError, LocalLand};
use clpt_engine::scenario::{Resources, Scenario};
use clpt_engine::simulation::output::{CSV_COLUMNS, run_summary, run_to_csv};
use clpt_engine::simulation::simulate::simulate_with_resources;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

mod common;
use common::{encode, synthetic_land};

const LAND_10M: &[u8] = include_bytes!("../../../assets/coast/land-10m.bin");
const LAND_50M: &[u8] = include_bytes!("../../../assets/coast/land-50m.bin");
const LAND_110M: &[u8] = include_bytes!("../../../assets/coast/land-110m.bin");
const MANIFEST: &str = include_str!("../../../assets/coast/manifest.json");

/// The origin near Long Bay, South Carolina, about which these tests index the coast.
const NEAR_LONG_BAY: GeoOrigin = GeoOrigin {
    lat_deg: 33.5,
    lon_deg: -78.8,
};

fn land_10m() -> Arc<Land> {
    Arc::new(Land::from_bytes(LAND_10M).expect("1:10m asset decodes"))
}

#[test]
fn assets_decode_to_what_the_encoder_wrote() {
    let manifest: serde_json::Value = serde_json::from_str(MANIFEST).unwrap();
    for (name, bytes, denominator) in [
        ("land-110m.bin", LAND_110M, 110_000_000),
        ("land-50m.bin", LAND_50M, 50_000_000),
        ("land-10m.bin", LAND_10M, 10_000_000),
    ] {
        let m = &manifest["files"][name];
        let land = Land::from_bytes(bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(land.scale_denominator(), denominator);
        assert_eq!(land.polygon_count() as u64, m["polygons"].as_u64().unwrap(), "{name}");
        assert_eq!(land.ring_count() as u64, m["rings"].as_u64().unwrap(), "{name}");
        assert_eq!(land.point_count() as u64, m["points"].as_u64().unwrap(), "{name}");
        assert_eq!(bytes.len() as u64, m["bytes"].as_u64().unwrap(), "{name}");
        // The bounding box of every decoded point, against the encoder's.
        let mut bb = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        let mut points = 0;
        for i in 0..land.polygon_count() {
            for ring in land.polygon_lon_lat(i).unwrap() {
                points += ring.len();
                for (lon, lat) in ring {
                    bb = [bb[0].min(lon), bb[1].min(lat), bb[2].max(lon), bb[3].max(lat)];
                }
            }
        }
        assert_eq!(points, land.point_count());
        assert!(land.polygon_lon_lat(land.polygon_count()).is_none());
        for (k, v) in bb.iter().enumerate() {
            let want = m["bbox_deg"][k].as_f64().unwrap();
            assert!((v - want).abs() < 1e-9, "{name} bbox[{k}] = {v}, encoder {want}");
        }
        // Probes: the Python even-odd state, and what the place is.
        for probe in m["probes"].as_array().unwrap() {
            let (lat, lon) = (probe["lat_deg"].as_f64().unwrap(), probe["lon_deg"].as_f64().unwrap());
            let want = probe["land"].as_bool().unwrap();
            assert_eq!(land.contains_lat_lon(lat, lon), want, "{name}: {}", probe["name"]);
            // The same through the local index about an origin 100 km away.
            let origin = GeoOrigin {
                lat_deg: (lat + 0.9).min(84.0),
                lon_deg: lon - 0.5,
            };
            let local = LocalLand::new(Arc::new(land.clone()), origin, [-300e3, -300e3, 300e3, 300e3]);
            let p = origin.local_from_lat_lon(lat, lon);
            assert_eq!(local.contains(p), want, "{name} (indexed): {}", probe["name"]);
        }
    }
}

#[test]
fn known_places_are_on_land_and_oceans_are_water() {
    let land = land_10m();
    for (lat, lon, place) in [
        (33.689, -78.887, "Myrtle Beach"),
        (34.000, -81.035, "Columbia SC"),
        (39.739, -104.990, "Denver"),
        (48.857, 2.352, "Paris"),
        (-33.869, 151.209, "Sydney"),
        (35.690, 139.692, "Tokyo"),
        (-75.0, 0.0, "Antarctica"),
        (72.0, -40.0, "Greenland"),
    ] {
        assert!(land.contains_lat_lon(lat, lon), "{place} should be on land");
    }
    for (lat, lon, place) in [
        (30.0, -40.0, "North Atlantic"),
        (0.0, -150.0, "Pacific"),
        (-40.0, 80.0, "Indian Ocean"),
        (33.3, -78.4, "Long Bay offshore"),
        (41.0, 51.0, "Caspian Sea (the layer's hole)"),
        (43.0, 34.0, "Black Sea"),
    ] {
        assert!(!land.contains_lat_lon(lat, lon), "{place} should be water");
    }
}

#[test]
fn index_agrees_with_exact_tests_near_long_bay() {
    let land = land_10m();
    let origin = NEAR_LONG_BAY;
    let local = LocalLand::new(land.clone(), origin, [-150e3, -150e3, 150e3, 150e3]);
    assert!(local.segments_m().len() > 20, "the Long Bay coast is in the window");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let (mut on_land, mut crossings) = (0, 0);
    for _ in 0..4000 {
        // Inside the window and beyond it (the fallback path).
        let p = Vec2::new(rng.random_range(-180e3..180e3), rng.random_range(-180e3..180e3));
        let (lat, lon) = origin.lat_lon_from_local(p);
        let exact = land.contains_lat_lon(lat, lon);
        assert_eq!(local.contains(p), exact, "at {p:?} = {lat} N, {lon} E");
        on_land += usize::from(exact);
        let q = p + Vec2::new(rng.random_range(-20e3..20e3), rng.random_range(-20e3..20e3));
        let a = local.first_crossing(p, q);
        let b = land.first_crossing_lat_lon(origin.lat_lon_from_local(p), origin.lat_lon_from_local(q));
        match (a, b) {
            (Some(a), Some(b)) => {
                crossings += 1;
                assert!((a - b).abs() < 1e-6, "crossing of {p:?} -> {q:?}: {a} vs {b}");
            }
            (None, None) => {}
            _ => panic!("crossing of {p:?} -> {q:?}: indexed {a:?}, exact {b:?}"),
        }
        // A segment from the water that ends on land crosses the coast.
        let end = origin.lat_lon_from_local(q);
        if !exact && land.contains_lat_lon(end.0, end.1) {
            assert!(a.is_some(), "{p:?} (water) -> {q:?} (land) must cross the coast");
        }
    }
    assert!(
        on_land > 400 && on_land < 3600,
        "{on_land} of 4000 points on land: both kinds sampled"
    );
    assert!(crossings > 200, "{crossings} segments crossed the coast");
}

fn square() -> Vec<Vec<Vec<[u32; 2]>>> {
    vec![vec![vec![[10, 10], [20, 10], [20, 20], [10, 20]]]]
}

fn set_crc(bytes: &mut [u8]) {
    let crc = crc32fast::hash(&bytes[64..]);
    bytes[60..64].copy_from_slice(&crc.to_le_bytes());
}

#[test]
fn corrupt_assets_are_refused_with_what_is_wrong() {
    let good = encode(&square(), -80.0, 30.0, 0.01);
    assert!(Land::from_bytes(&good).is_ok());
    let refuse = |b: &[u8]| Land::from_bytes(b).expect_err("refused");
    assert!(matches!(refuse(&good[..40]), LandError::TooShort { len: 40 }));
    let mut b = good.clone();
    b[0] = b'X';
    assert!(refuse(&b).to_string().contains("magic"));
    let mut b = good.clone();
    b[8] = 2;
    assert_eq!(refuse(&b), LandError::Version { found: 2 });
    let mut b = good.clone();
    let last = b.len() - 1;
    b[last] ^= 1;
    assert!(
        matches!(refuse(&b), LandError::Checksum { .. }),
        "a flipped payload bit"
    );
    // Counts the file cannot hold are refused before anything is allocated.
    let mut b = good.clone();
    b[56..60].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = refuse(&b).to_string();
    assert!(e.contains("number of points") && e.contains("cannot fit"), "{e}");
    let mut b = good.clone();
    b[32..40].copy_from_slice(&f64::NAN.to_le_bytes());
    assert!(refuse(&b).to_string().contains("lon_step_deg"));
    // Bytes left over, a ring of two points, a point off the globe.
    let mut b = good.clone();
    b.push(0);
    set_crc(&mut b);
    assert!(refuse(&b).to_string().contains("left after the last polygon"));
    let two = encode(&[vec![vec![[100_000, 100_000], [100_001, 100_001]]]], -80.0, 30.0, 1e-5);
    assert!(refuse(&two).to_string().contains("at least 3"));
    let far = encode(&[vec![vec![[1, 1], [2, 2], [40_000, 1]]]], -80.0, 30.0, 0.01);
    assert!(refuse(&far).to_string().contains("off the globe"));
    // A varint that runs past the end of the file.
    let mut b = good.clone();
    let n = b.len();
    b[n - 1] = 0x80;
    set_crc(&mut b);
    assert!(matches!(refuse(&b), LandError::Payload { .. }));
}

#[test]
fn random_damage_never_panics() {
    let good = encode(&square(), -80.0, 30.0, 0.01);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    for _ in 0..20_000 {
        let mut b = good.clone();
        for _ in 0..rng.random_range(1..4) {
            let i = rng.random_range(0..b.len());
            b[i] = rng.random();
        }
        if rng.random_bool(0.5) {
            b.truncate(rng.random_range(0..=b.len()));
        }
        if b.len() >= 64 && rng.random_bool(0.8) {
            set_crc(&mut b);
        }
        let _ = Land::from_bytes(&b);
    }
}

#[test]
fn clearance_never_reaches_the_coast_and_the_chord_screen_never_misses_it() {
    // What lets the ensemble kernel skip land checks: a clearance within which
    // no coast lies, and a screen that clears only chords meeting no coast.
    let land = land_10m();
    let origin = NEAR_LONG_BAY;
    let window = [-150e3, -150e3, 150e3, 150e3];
    let local = LocalLand::new(land.clone(), origin, window);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
    let (mut positive, mut cleared) = (0, 0);
    for _ in 0..3000 {
        let p = Vec2::new(rng.random_range(-180e3..180e3), rng.random_range(-180e3..180e3));
        let c = local.clearance_m(p);
        let inside = p.x.abs() <= 150e3 && p.y.abs() <= 150e3;
        let edge = 150e3 - p.x.abs().max(p.y.abs());
        let coast = local.distance_to_coast_m(p).unwrap_or(f64::INFINITY);
        assert!(inside || c == 0.0, "outside the window the clearance is 0, not {c}");
        assert!(
            c <= coast.min(edge.max(0.0)),
            "clearance {c} m at {p:?}: coast {coast} m, edge {edge} m"
        );
        positive += usize::from(c > 0.0);
        let q = p + Vec2::new(rng.random_range(-3e3..3e3), rng.random_range(-3e3..3e3));
        if !local.chord_may_cross(p, q) {
            cleared += 1;
            let exact = land.first_crossing_lat_lon(origin.lat_lon_from_local(p), origin.lat_lon_from_local(q));
            assert_eq!(exact, None, "cleared chord {p:?} -> {q:?} meets the coast");
        }
    }
    assert!(
        positive > 1000 && cleared > 1000,
        "{positive} positive clearances, {cleared} cleared chords"
    );
}

fn island_scenario(origin: GeoOrigin) -> Scenario {
    Scenario::from_json(
        &serde_json::json!({
            "speed": 0.24, "goal": [0, 0], "start": [-20000, 0],
            "model_flow": {"kind": "constant", "velocity": [0.15, 0.0]},
            "bias": {"kind": "constant", "velocity": [0.05, 0.0]},
            "duration_s": 36000, "dt_s": 30,
            "origin": {"lat_deg": origin.lat_deg, "lon_deg": origin.lon_deg}
        })
        .to_string(),
    )
    .unwrap()
}

/// x where the edge from `a` to `b` crosses y = 0.
fn edge_at_y0(a: Vec2, b: Vec2) -> f64 {
    a.x + (0.0 - a.y) * (b.x - a.x) / (b.y - a.y)
}

#[test]
fn stranding_on_a_straight_coast_matches_the_constant_velocity_crossing() {
    let origin = common::ORIGIN;
    // An island between start and goal; its west coast slants (x = -11 km at y = 0).
    let (land, exact) = synthetic_land(origin, &common::ISLAND);
    let coast_x = edge_at_y0(exact[3], exact[0]);
    assert!((coast_x + 11_000.0).abs() < 2.0);
    let s = island_scenario(origin);
    let res = Resources::with_land(land);
    let run = simulate_with_resources(&s, &res).expect("runs");
    // Straight along T = +x at constant speed: virtual 0.24 + 0.15, real + 0.05 more.
    let (v_virtual, v_real) = (0.39, 0.44);
    let sv = run.stranded_virtual.expect("the virtual glider reaches the island");
    let sr = run.stranded_real.expect("the real glider reaches the island");
    let tv = (coast_x + 20_000.0) / v_virtual;
    let tr = (coast_x + 20_000.0) / v_real;
    // To rounding (the index projects the grid with its own factors: ~1e-7 m here).
    assert!(
        (sv.t_s - tv).abs() < 1e-4,
        "virtual stranded at {} s, closed form {tv} s",
        sv.t_s
    );
    assert!(
        (sr.t_s - tr).abs() < 1e-4,
        "real stranded at {} s, closed form {tr} s",
        sr.t_s
    );
    assert!(
        (sv.position_m - Vec2::new(coast_x, 0.0)).norm() < 1e-4,
        "{:?}",
        sv.position_m
    );
    assert!(
        (sr.position_m - Vec2::new(coast_x, 0.0)).norm() < 1e-4,
        "{:?}",
        sr.position_m
    );
    // They stay there; the linearized error ends at the first stranding (the real one's).
    for k in 0..run.len() {
        let t = run.times_s[k];
        assert_eq!(run.is_stranded_real(k), t >= sr.t_s);
        assert_eq!(run.is_stranded_virtual(k), t >= sv.t_s);
        if t >= sr.t_s {
            assert_eq!(run.real_m[k], sr.position_m);
        }
        if t >= sv.t_s {
            assert_eq!(run.virtual_m[k], sv.position_m);
        }
        assert_eq!(run.err_lin_m[k].is_some(), t <= sr.t_s, "t = {t}");
        assert_eq!(run.sensitivity_s[k].is_some(), t <= sr.t_s, "t = {t}");
        assert!(
            run.real_m[k]
                .iter()
                .chain(run.virtual_m[k].iter())
                .all(|v| v.is_finite())
        );
    }
    assert_eq!(run.arrival_virtual_s, None);
    // CSV flags and the JSON summary.
    let csv = run_to_csv(&run);
    assert!(csv.lines().skip(1).all(|l| !l.contains("NaN") && !l.contains("inf")));
    let col = |name: &str| CSV_COLUMNS.iter().position(|c| *c == name).unwrap();
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    assert_eq!(last[col("stranded_virtual")], "1");
    assert_eq!(last[col("stranded_real")], "1");
    assert_eq!(last[col("err_lin_m")], "");
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[col("stranded_real")], "0");
    let summary = run_summary(&run);
    assert!((summary["stranded_real"]["t_s"].as_f64().unwrap() - tr).abs() < 1e-4);
    assert!((summary["stranded_virtual"]["position_m"][0].as_f64().unwrap() - coast_x).abs() < 1e-4);
}

#[test]
fn without_land_or_origin_nothing_strands() {
    let origin = GeoOrigin {
        lat_deg: 33.4,
        lon_deg: -78.55,
    };
    let (land, _) = synthetic_land(
        origin,
        &[
            Vec2::new(-12_000.0, -5_000.0),
            Vec2::new(-6_000.0, -5_000.0),
            Vec2::new(-6_000.0, 5_000.0),
            Vec2::new(-10_000.0, 5_000.0),
        ],
    );
    let mut s = island_scenario(origin);
    let plain = simulate_with_resources(&s, &Resources::default()).unwrap();
    assert!(
        plain.stranded_real.is_none() && plain.real_m.last().unwrap().x > -6_000.0,
        "sails past the island"
    );
    s.origin = None;
    let res = Resources::with_land(land);
    assert!(
        s.prepare_with(&res).unwrap().land.is_none(),
        "no origin: no place on Earth, no land"
    );
    let run = simulate_with_resources(&s, &res).unwrap();
    assert_eq!(run, plain);
}

#[test]
fn start_goal_and_transect_end_on_land_are_refused_by_name_and_place() {
    let res = Resources::with_land(land_10m());
    let origin = GeoOrigin {
        lat_deg: 33.4,
        lon_deg: -78.55,
    };
    let myrtle = origin.local_from_lat_lon(33.689, -78.887);
    let base = || {
        let mut s = clpt_engine::presets::preset("simulation-1").unwrap();
        s.origin = Some(origin);
        s
    };
    let mut s = base();
    s.start = [myrtle.x, myrtle.y];
    let e = s.prepare_with(&res).expect_err("start on land").to_string();
    assert!(e.starts_with("start: ") && e.contains("on land"), "{e}");
    assert!(e.contains("33.6890° N, 78.8870° W") && e.contains("1:10m"), "{e}");
    let mut s = base();
    s.goal = [myrtle.x, myrtle.y];
    let e = s.prepare_with(&res).expect_err("goal on land").to_string();
    assert!(e.starts_with("goal: ") && e.contains("33.6890° N, 78.8870° W"), "{e}");
    let mut s = base();
    s.transect_end = Some([myrtle.x, myrtle.y]);
    let e = s.prepare_with(&res).expect_err("end on land").to_string();
    assert!(e.starts_with("transect_end: "), "{e}");
    // The same scenario in the water is accepted, and without land too.
    assert!(base().prepare_with(&res).is_ok());
    let mut s = base();
    s.start = [myrtle.x, myrtle.y];
    assert!(s.prepare().is_ok(), "plain prepare() has no land");
}

#[test]
fn kept_indexes_are_found_by_coastline_origin_and_window_and_the_least_used_goes_first() {
    let land = land_10m();
    let long_bay = NEAR_LONG_BAY;
    let monterey = GeoOrigin {
        lat_deg: 36.8,
        lon_deg: -122.0,
    };
    let near = [-60e3, -60e3, 60e3, 60e3];
    let far = [-150e3, -150e3, 150e3, 150e3];
    let kept = clpt_engine::LandIndexes::default();
    let a = kept.local(&land, long_bay, near);
    assert!(
        Arc::ptr_eq(&a, &kept.local(&land, long_bay, near)),
        "the same three: the kept index"
    );
    assert_eq!(
        *a,
        LocalLand::new(land.clone(), long_bay, near),
        "a kept index is the one built afresh"
    );
    let b = kept.local(&land, monterey, near);
    let c = kept.local(&land, long_bay, far);
    // The same coastline decoded again is another coastline to the cache (it compares addresses).
    let land_again = land_10m();
    let d = kept.local(&land_again, long_bay, near);
    for (other, what) in [(&b, "origin"), (&c, "window"), (&d, "coastline")] {
        assert!(!Arc::ptr_eq(&a, other), "another {what}: another index");
    }
    assert_eq!(*d, *a, "the same coastline's index is the same by value");
    assert_eq!(kept.kept(), clpt_engine::LandIndexes::KEPT);
    // `a` used again, then a fifth: `b`, the least recently used, is dropped.
    assert!(Arc::ptr_eq(&a, &kept.local(&land, long_bay, near)));
    let _e = kept.local(&land, monterey, far);
    assert_eq!(kept.kept(), clpt_engine::LandIndexes::KEPT);
    assert!(Arc::ptr_eq(&a, &kept.local(&land, long_bay, near)), "`a` was kept");
    assert!(Arc::ptr_eq(&c, &kept.local(&land, long_bay, far)), "`c` was kept");
    assert!(
        !Arc::ptr_eq(&b, &kept.local(&land, monterey, near)),
        "`b` was dropped and built again"
    );
    // Clones share what is kept.
    let shared = kept.clone();
    assert!(Arc::ptr_eq(&a, &shared.local(&land, long_bay, near)));
}

#[test]
fn threads_indexing_the_same_land_at_once_keep_one_index() {
    let land = land_10m();
    let origin = NEAR_LONG_BAY;
    let window = [-150e3, -150e3, 150e3, 150e3];
    let kept = clpt_engine::LandIndexes::default();
    let (a, b) = std::thread::scope(|s| {
        let ta = s.spawn(|| kept.local(&land, origin, window));
        let tb = s.spawn(|| kept.local(&land, origin, window));
        (ta.join().unwrap(), tb.join().unwrap())
    });
    assert_eq!(*a, *b);
    assert_eq!(kept.kept(), 1, "one index kept for the two");
    let again = kept.local(&land, origin, window);
    assert!(Arc::ptr_eq(&again, &a) || Arc::ptr_eq(&again, &b));
}
