//! Every preset starts, ends and travels in the water: checked against the
//! committed 1:10m land (assets/coast/land-10m.bin), over the whole
//! trajectories of both vehicles, with a margin from the coast (1:10m has
//! vertices a few km apart near Long Bay, where finer masks may differ).

use clpt_engine::base::geom::Vec2;
use clpt_engine::land::{Land, LocalLand};
use clpt_engine::presets::{self, LONG_BAY};
use clpt_engine::scenario::Resources;
use clpt_engine::simulation::simulate::simulate_with_resources;
use std::sync::Arc;

/// Closest a preset's glider may come to the 1:10m coast, m (docs/files.md: "at least 13 km").
const MARGIN_M: f64 = 13_000.0;

fn land() -> Arc<Land> {
    Arc::new(Land::from_bytes(include_bytes!("../../../assets/coast/land-10m.bin")).unwrap())
}

#[test]
fn the_disk_of_30_km_about_the_origin_is_water() {
    let local = LocalLand::new(land(), LONG_BAY, [-200e3, -200e3, 200e3, 200e3]);
    assert!(!local.contains(Vec2::zeros()));
    let d = local
        .distance_to_coast_m(Vec2::zeros())
        .expect("the coast is in the window");
    assert!(d > 30_000.0, "the coast is {d:.0} m from the origin");
    // The description's figure: 44.6 km.
    assert!((d - 44_600.0).abs() < 100.0, "{d:.0} m");
}

#[test]
fn every_preset_starts_ends_and_travels_in_the_water() {
    let res = Resources::with_land(land());
    for (name, s) in presets::all() {
        assert_eq!(s.origin, Some(LONG_BAY), "{name}");
        let p = s.prepare_with(&res).unwrap_or_else(|e| panic!("{name}: {e}"));
        let local = p.land.clone().expect("land applies: the preset has an origin");
        let run = simulate_with_resources(&s, &res).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            run.stranded_virtual.is_none() && run.stranded_real.is_none(),
            "{name} strands"
        );
        let mut closest = f64::INFINITY;
        for k in 0..run.len() {
            for (who, q) in [("real", run.real_m[k]), ("virtual", run.virtual_m[k])] {
                assert!(
                    !local.contains(q),
                    "{name}: the {who} glider is on land at t = {} s",
                    run.times_s[k]
                );
                closest = closest.min(local.distance_to_coast_m(q).unwrap_or(f64::INFINITY));
            }
        }
        for q in [Some(s.start), Some(s.goal), s.transect_end].into_iter().flatten() {
            closest = closest.min(local.distance_to_coast_m(Vec2::from(q)).unwrap_or(f64::INFINITY));
        }
        eprintln!("{name}: closest approach to the 1:10m coast {closest:.0} m");
        assert!(closest >= MARGIN_M, "{name}: {closest:.0} m from the coast");
    }
}
