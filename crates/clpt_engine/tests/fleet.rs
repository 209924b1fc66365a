//! Scenario ensembles on the vectorised kernel against the single-vehicle
//! integrator (`simulate_real_positions`, an independent nalgebra RK4 with the
//! same switching rules): every member's position at many samples, to 1e-6 m,
//! for every instruction set this CPU has — land included (a coastline, a
//! gridded flow's land mask), where members strand.

mod common;

use clpt_engine::Scenario;
use clpt_engine::base::geom::Vec2;
use clpt_engine::fleet::ensemble::Simd;
use clpt_engine::fleet::plan::{Fleet, FleetPlan};
use clpt_engine::flows::bias::BiasField;
use clpt_engine::flows::flow::tidal;
use clpt_engine::flows::tide::Constituent;
use clpt_engine::presets::preset;
use clpt_engine::scenario::{Prepared, Resources};
use clpt_engine::simulation::simulate::simulate_real_positions;

/// Biases around `mean` (a deterministic spread, so some members switch earlier than others).
fn biases(n: usize, mean: [f64; 2], spread: f64) -> Vec<Vec2> {
    (0..n)
        .map(|i| {
            let a = 2.399_963 * i as f64; // golden angle: evenly spread directions
            let r = spread * ((i as f64 + 0.5) / n as f64).sqrt();
            Vec2::new(mean[0] + r * a.cos(), mean[1] + r * a.sin())
        })
        .collect()
}

/// Runs `n` members through the kernel and each alone through the reference; returns the largest gap, m.
fn check(s: &Scenario, n: usize, spread: f64) -> (f64, usize) {
    check_prepared(&s.prepare().expect("valid scenario"), n, spread)
}

/// [`check`] for a prepared scenario (one with land).
fn check_prepared(p: &Prepared, n: usize, spread: f64) -> (f64, usize) {
    check_at(p, n, spread, 20)
}

/// [`check_prepared`] at `parts + 1` evenly spaced samples (with land, few
/// samples let members go far between them on their clearance alone).
fn check_at(p: &Prepared, n: usize, spread: f64, parts: usize) -> (f64, usize) {
    let mean = match p.bias {
        BiasField::Constant(b) => [b.x, b.y],
        _ => [0.0, 0.0],
    };
    let bs = biases(n, mean, spread);
    let last = p.times_s.len() - 1;
    let snapshots: Vec<usize> = (0..=parts).map(|i| i * last / parts).collect();
    let reference: Vec<Vec<Vec2>> = bs
        .iter()
        .map(|b| {
            let mut m = p.clone();
            m.bias = BiasField::Constant(*b);
            m.gps_noise_m = 0.0;
            simulate_real_positions(&m).expect("runs")
        })
        .collect();
    against_reference(p, &snapshots, &reference, || Fleet::new(&vec![p.start_m; n], &bs))
}

/// Runs `fleet()` through `p`'s kernel with every instruction set this CPU
/// has and checks member `i` at each sample `j` of `snapshots` against
/// `reference[i][j]` to 1e-6 m; returns the largest gap, m, and the positions checked.
fn against_reference(
    p: &Prepared,
    snapshots: &[usize],
    reference: &[Vec<Vec2>],
    fleet: impl Fn() -> Fleet,
) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut checked = 0;
    for simd in [Simd::Scalar, Simd::Baseline, Simd::Avx2, Simd::Avx512] {
        if !simd.is_supported() {
            continue;
        }
        let plan = FleetPlan::new(p).expect("kernel runs it").with_simd(simd);
        let mut fleet = fleet();
        plan.run(&mut fleet, snapshots, |j, f| {
            for (i, path) in reference.iter().enumerate() {
                let gap = (f.position(i).unwrap() - path[j]).norm();
                assert!(
                    gap < 1e-6,
                    "{simd:?} member {i} at sample {j}: {gap:e} m from the reference"
                );
                worst = worst.max(gap);
                checked += 1;
            }
        })
        .expect("runs");
    }
    (worst, checked)
}

fn transect() -> Scenario {
    preset("transect").expect("preset")
}

#[test]
fn continuous_transect_members_match_the_reference() {
    // 40 members (not a multiple of any vector width: the padding runs too).
    let (worst, checked) = check(&transect(), 37, 0.01);
    assert!(checked > 0);
    eprintln!("continuous transect: largest gap {worst:e} m");
}

#[test]
fn long_steps_that_cross_the_circle_switch_too() {
    // dt 1800 s: one step (~470 m) is longer than the 200 m circle.
    let mut s = transect();
    s.dt_s = 1800.0;
    check(&s, 19, 0.01);
}

#[test]
fn sampled_transect_members_match_the_reference() {
    let mut s = transect();
    s.surfacing_period_s = Some(3.0 * 3600.0);
    check(&s, 21, 0.01);
}

#[test]
fn tidal_transect_with_a_partial_last_step_matches_the_reference() {
    let mut s = transect();
    s.model_flow = tidal(
        [0.12, 0.02],
        [1.0e-5, 0.0],
        vec![Constituent {
            name: "M2".into(),
            major: 0.08,
            minor: 0.01,
            inclination_deg: 30.0,
            phase_deg: 40.0,
            period_h: None,
        }],
    );
    s.duration_s = 30.0 * 3600.0 + 17.0; // the last step is 17 s long
    check(&s, 23, 0.01);
}

#[test]
fn station_keeping_continuous_and_sampled_match_the_reference() {
    let s = preset("simulation-2").expect("preset");
    check(&s, 17, 0.02);
    let mut sampled = s;
    sampled.surfacing_period_s = Some(4.0 * 3600.0);
    check(&sampled, 17, 0.02);
}

#[test]
fn members_switch_at_different_times() {
    // The check above is only meaningful if the spread makes members switch at different samples.
    let s = transect();
    let p = s.prepare().unwrap();
    let bs = biases(37, [-0.0191, -0.0021], 0.01);
    let plan = FleetPlan::new(&p).unwrap();
    let mut fleet = Fleet::new(&vec![p.start_m; bs.len()], &bs);
    let all: Vec<usize> = (0..p.times_s.len()).collect();
    let mut first_switch = vec![usize::MAX; bs.len()];
    plan.run(&mut fleet, &all, |j, f| {
        for (i, leg) in f.leg.iter().enumerate() {
            if *leg >= 1 && first_switch[i] == usize::MAX {
                first_switch[i] = j;
            }
        }
    })
    .expect("runs");
    assert!(first_switch.iter().all(|&j| j < usize::MAX), "every member switches");
    let mut distinct = first_switch.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert!(distinct.len() > 5, "first switches at samples {distinct:?}");
}

/// The tidal flow of `simulation-2` sampled on a 2 km grid every 30 min (48 h):
/// a gridded flow whose interpolant differs from the analytic one, so the
/// kernel's gathers and weights are what is checked.
fn gridded_from_tidal(s: &Scenario, policy: clpt_engine::flows::flow::OutsidePolicy, half_m: f64) -> Scenario {
    use clpt_engine::flows::flow::{GriddedFlow, ModelFlow};
    let p = s.prepare().unwrap();
    let xs: Vec<f64> = (0..=((2.0 * half_m / 2000.0) as usize))
        .map(|i| -half_m + 2000.0 * i as f64)
        .collect();
    let ys = xs.clone();
    let ts: Vec<f64> = (0..=96).map(|k| 1800.0 * k as f64).collect();
    let field = |c: usize| -> Vec<Vec<Vec<f64>>> {
        ts.iter()
            .map(|&t| {
                ys.iter()
                    .map(|&y| {
                        xs.iter()
                            .map(|&x| {
                                // A cross term makes the field non-bilinear in space.
                                let v = p.flow.velocity(Vec2::new(x, y), t);
                                let bump = 0.02 * (x / 9000.0).sin() * (y / 7000.0).cos();
                                if c == 0 { v.x + bump } else { v.y - bump }
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    };
    let mut g = s.clone();
    g.model_flow = ModelFlow::Gridded(GriddedFlow {
        x_m: xs.clone(),
        y_m: ys.clone(),
        t_s: ts.clone(),
        u: field(0),
        v: field(1),
        outside: policy,
        land: None,
    });
    g
}

#[test]
fn gridded_station_keeping_and_transect_match_the_reference() {
    use clpt_engine::flows::flow::OutsidePolicy;
    let s = preset("simulation-2").expect("preset");
    check(&gridded_from_tidal(&s, OutsidePolicy::Error, 30_000.0), 13, 0.02);
    let mut t = transect();
    t.model_flow = s.model_flow.clone();
    check(&gridded_from_tidal(&t, OutsidePolicy::Error, 30_000.0), 13, 0.01);
    let mut sampled = t;
    sampled.surfacing_period_s = Some(3.0 * 3600.0);
    check(&gridded_from_tidal(&sampled, OutsidePolicy::Error, 30_000.0), 13, 0.01);
}

#[test]
fn gridded_flow_on_irregular_axes_matches_the_reference() {
    use clpt_engine::flows::flow::{ModelFlow, OutsidePolicy};
    // The same field on axes moved off uniform spacing (by up to 300 m): the
    // kernel's lane-by-lane interpolant, not its vector cell search, is checked.
    let s = preset("simulation-2").expect("preset");
    let mut g = gridded_from_tidal(&s, OutsidePolicy::Error, 30_000.0);
    let ModelFlow::Gridded(grid) = &mut g.model_flow else {
        unreachable!()
    };
    let n = grid.x_m.len();
    for (i, x) in grid.x_m.iter_mut().enumerate().skip(1).take(n - 2) {
        *x += 300.0 * (i as f64).sin();
    }
    for (i, y) in grid.y_m.iter_mut().enumerate().skip(1).take(n - 2) {
        *y -= 250.0 * (0.7 * i as f64).cos();
    }
    let (worst, checked) = check(&g, 13, 0.02);
    assert!(checked > 0);
    eprintln!("irregular axes: largest gap {worst:e} m");
}

#[test]
fn gridded_edges_clamp_or_fail_as_the_reference_does() {
    use clpt_engine::EngineError;
    use clpt_engine::flows::flow::OutsidePolicy;
    // A 12 km grid: the start (-20 km, 8 km) is outside it.
    let s = preset("simulation-2").expect("preset");
    check(&gridded_from_tidal(&s, OutsidePolicy::Clamp, 12_000.0), 9, 0.02);
    let failing = gridded_from_tidal(&s, OutsidePolicy::Error, 12_000.0);
    let p = failing.prepare().unwrap();
    let plan = FleetPlan::new(&p).unwrap();
    let mut fleet = Fleet::new(&[p.start_m; 3], &[Vec2::zeros(); 3]);
    let got = plan.run(&mut fleet, &[], |_, _| {});
    assert!(
        matches!(got, Err(EngineError::OutsideDomain { t_s, .. }) if t_s == 0.0),
        "{got:?}"
    );
}

#[test]
fn steering_with_the_previous_dive_current_matches_the_reference() {
    // The kernel's members estimate their dive current from their own positions, as the reference does.
    let mut s = preset("simulation-2").expect("preset");
    s.surfacing_period_s = Some(3.0 * 3600.0);
    s.real_steering = clpt_engine::scenario::RealSteering::PreviousDiveCurrent;
    check(&s, 17, 0.02);
    let mut t = transect();
    t.surfacing_period_s = Some(3.0 * 3600.0);
    t.real_steering = clpt_engine::scenario::RealSteering::PreviousDiveCurrent;
    check(&t, 19, 0.01);
}

/// How many of the members with biases `bs` strand, switch goals, and both
/// (the reference's own record).
fn fates(p: &Prepared, bs: &[Vec2]) -> (usize, usize, usize) {
    let (mut stranded, mut switched, mut both) = (0, 0, 0);
    for b in bs {
        let mut m = p.clone();
        m.bias = BiasField::Constant(*b);
        m.gps_noise_m = 0.0;
        let run = clpt_engine::simulation::simulate::simulate_prepared(&m).expect("runs");
        let (st, sw) = (run.stranded_real.is_some(), !run.switches_real_s.is_empty());
        stranded += usize::from(st);
        switched += usize::from(sw);
        both += usize::from(st && sw);
    }
    (stranded, switched, both)
}

/// The island of tests/land.rs off Long Bay, between the start and a goal to its north-east.
fn island() -> Prepared {
    let origin = common::ORIGIN;
    let (land, _) = common::synthetic_land(origin, &common::ISLAND);
    let s = Scenario::from_json(
        &serde_json::json!({
            "speed": 0.24, "goal": [0, 8000], "start": [-20000, 0],
            "model_flow": {"kind": "constant", "velocity": [0.15, 0.0]},
            "bias": {"kind": "constant", "velocity": [0.0, 0.0]},
            "duration_s": 36000, "dt_s": 30,
            "origin": {"lat_deg": origin.lat_deg, "lon_deg": origin.lon_deg}
        })
        .to_string(),
    )
    .unwrap();
    s.prepare_with(&Resources::with_land(land)).expect("prepares with land")
}

#[test]
fn members_strand_on_a_coastline_where_the_reference_does() {
    let p = island();
    let n = 41;
    let (stranded, _, _) = fates(&p, &biases(n, [0.0, 0.0], 0.12));
    assert!(
        stranded > 0 && stranded < n,
        "{stranded} of {n} members strand: the check needs both fates"
    );
    check_prepared(&p, n, 0.12);
    check_at(&p, n, 0.12, 1);
    let mut sampled = p.clone();
    sampled.surfacings = Some(clpt_engine::scenario::Surfacings::Every(360));
    let (stranded, _, _) = fates(&sampled, &biases(n, [0.0, 0.0], 0.12));
    assert!(stranded > 0 && stranded < n, "sampled: {stranded} of {n} strand");
    check_prepared(&sampled, n, 0.12);
}

/// The gridded flow clamped at its edges (members with a north bias leave its 10 km of y).
fn clamped(mut s: Scenario) -> Scenario {
    if let clpt_engine::ModelFlow::Gridded(g) = &mut s.model_flow {
        g.outside = clpt_engine::flows::flow::OutsidePolicy::Clamp;
    }
    s
}

#[test]
fn members_strand_on_a_land_mask_where_the_reference_does() {
    // Real members drift east onto the mask's coast at 4.5 km, or west toward the goal, by their bias.
    let s = clamped(common::masked_scenario());
    let p = s.prepare().unwrap();
    let n = 29;
    let bs = biases(n, [0.09, 0.0], 0.15);
    let (stranded, _, _) = fates(&p, &bs);
    assert!(stranded > 0 && stranded < n, "{stranded} of {n} members strand");
    check_prepared(&p, n, 0.15);
    check_at(&p, n, 0.15, 1);
    let mut sampled = s;
    sampled.surfacing_period_s = Some(2.0 * 3600.0);
    check_prepared(&sampled.prepare().unwrap(), n, 0.15);
}

#[test]
fn transect_members_by_a_masked_coast_switch_or_strand_as_the_reference_does() {
    // The goal's arrival circle reaches over the mask's coast (x = 4.5 km);
    // members come from the north with steps of 30 min (~600 m) and are
    // carried east by their biases: some enter the circle and turn back,
    // others strand.
    let mut s = clamped(common::masked_scenario());
    s.start = [3500.0, 6000.0];
    s.goal = [4300.0, 0.0];
    s.arrival_radius_m = 300.0;
    s.transect_end = Some([-20_000.0, 0.0]);
    s.dt_s = 1800.0;
    s.duration_s = 20.0 * 3600.0;
    let p = s.prepare().unwrap();
    let n = 61;
    let bs = biases(n, [0.05, 0.0], 0.2);
    let (stranded, switched, both) = fates(&p, &bs);
    eprintln!("{stranded} strand, {switched} switch, {both} both");
    assert!(stranded > 0 && switched > 0, "{stranded} strand, {switched} switch");
    check_prepared(&p, n, 0.2);
}

#[test]
fn a_step_that_meets_the_coast_before_the_arrival_circle_strands() {
    // A thin island wall 100 m west of the goal's 300 m circle; steps of 30 min
    // (~700 m) east: the step that crosses the wall would also enter the circle,
    // and the coast, met first, wins (no switch).
    let origin = common::ORIGIN;
    let wall = [
        Vec2::new(-450.0, -1_000.0),
        Vec2::new(-400.0, -1_000.0),
        Vec2::new(-400.0, 1_000.0),
        Vec2::new(-450.0, 1_000.0),
    ];
    let (land, _) = common::synthetic_land(origin, &wall);
    let s = Scenario::from_json(
        &serde_json::json!({
            "speed": 0.24, "goal": [0, 0], "start": [-5000, 0], "transect_end": [-5000, 3000],
            "arrival_radius_m": 300,
            "model_flow": {"kind": "constant", "velocity": [0.15, 0.0]},
            "bias": {"kind": "constant", "velocity": [0.0, 0.0]},
            "duration_s": 36000, "dt_s": 1800,
            "origin": {"lat_deg": origin.lat_deg, "lon_deg": origin.lon_deg}
        })
        .to_string(),
    )
    .unwrap();
    let p = s.prepare_with(&Resources::with_land(land)).expect("prepares");
    let n = 13;
    let bs = biases(n, [0.0, 0.0], 0.05);
    assert_eq!(
        fates(&p, &bs),
        (n, 0, 0),
        "every member strands on the wall, none switches"
    );
    check_prepared(&p, n, 0.05);
}

#[test]
fn a_fleet_filled_field_by_field_runs_as_one_built_by_new() {
    let p = preset("simulation-1").expect("preset").prepare().expect("valid");
    let plan = FleetPlan::new(&p).expect("kernel runs it");
    let starts = [p.start_m, p.start_m + Vec2::new(500.0, -300.0)];
    let bs = biases(2, [-0.07, -0.01], 0.02);
    let mut by_new = Fleet::new(&starts, &bs);
    let mut by_hand = Fleet::default();
    for (s, b) in starts.iter().zip(&bs) {
        by_hand.x.push(s.x);
        by_hand.y.push(s.y);
        by_hand.bias_x.push(b.x);
        by_hand.bias_y.push(b.y);
        by_hand.leg.push(0);
        by_hand.moving.push(1.0);
    }
    plan.run(&mut by_new, &[], |_, _| {}).expect("runs");
    plan.run(&mut by_hand, &[], |_, _| {}).expect("runs");
    assert_eq!(by_hand.x, by_new.x);
    assert_eq!(by_hand.y, by_new.y);
    assert_ne!(by_new.x, vec![starts[0].x, starts[1].x], "the vehicles moved");

    // A list one short is refused with its name, not a panic.
    by_hand.moving.pop();
    let err = plan.run(&mut by_hand, &[], |_, _| {}).expect_err("unequal lists");
    assert!(err.to_string().contains("fleet.moving has 1 entries"), "{err}");
}

/// Members with their own goals (continuous and sampled control, some
/// reaching theirs and holding station there) against the reference run to
/// each member's goal; a transect refuses such a fleet.
#[test]
fn members_with_their_own_goals_match_the_reference() {
    let s = preset("simulation-1").expect("preset");
    let mut sampled = s.clone();
    sampled.surfacing_period_s = Some(2.0 * 3600.0);
    // Goals at 6 to 30 km from the start in every direction: the near ones are reached within the 20 h.
    let goals: Vec<Vec2> = (0..11)
        .map(|i| {
            let a = 2.399_963 * i as f64;
            let r = 6_000.0 + 2_400.0 * i as f64;
            Vec2::new(s.start[0] + r * a.cos(), s.start[1] + r * a.sin())
        })
        .collect();
    for scenario in [&s, &sampled] {
        let p = scenario.prepare().expect("valid");
        let bs = biases(goals.len(), [-0.07, -0.01], 0.03);
        let last = p.times_s.len() - 1;
        let snapshots: Vec<usize> = (0..=10).map(|i| i * last / 10).collect();
        let reference: Vec<Vec<Vec2>> = goals
            .iter()
            .zip(&bs)
            .map(|(g, b)| {
                let mut m = scenario.clone();
                m.goal = [g.x, g.y];
                let mut m = m.prepare().expect("valid");
                m.bias = BiasField::Constant(*b);
                simulate_real_positions(&m).expect("runs")
            })
            .collect();
        let holding = reference
            .iter()
            .zip(&goals)
            .filter(|(path, g)| (path[last] - **g).norm() <= p.arrival_radius_m)
            .count();
        assert!(
            holding > 0 && holding < goals.len(),
            "{holding} members reach their goals"
        );
        let starts = vec![p.start_m; goals.len()];
        let (_, checked) = against_reference(&p, &snapshots, &reference, || Fleet::with_goals(&starts, &bs, &goals));
        assert!(checked >= 11 * goals.len(), "{checked} positions checked");
    }
    let t = transect().prepare().expect("valid");
    let mut fleet = Fleet::with_goals(&[t.start_m], &[Vec2::zeros()], &[Vec2::new(1_000.0, 0.0)]);
    let err = FleetPlan::new(&t)
        .expect("plan")
        .run(&mut fleet, &[], |_, _| {})
        .expect_err("a transect has one goal per leg");
    assert!(err.to_string().contains("station-keeping scenario"), "{err}");
}

#[test]
fn a_run_stopped_at_a_snapshot_leaves_the_fleet_there() {
    use std::ops::ControlFlow;
    let p = preset("simulation-2").expect("preset").prepare().unwrap();
    let plan = FleetPlan::new(&p).unwrap();
    let bs = biases(9, [0.05, -0.02], 0.03);
    let starts = vec![p.start_m; bs.len()];
    let k = p.times_s.len() / 3;
    let snapshots = [k / 2, k, p.times_s.len() - 1];
    let mut full = Fleet::new(&starts, &bs);
    let mut at_k = Vec::new();
    plan.run(&mut full, &snapshots, |j, f| {
        if j == k {
            at_k = (0..bs.len()).map(|i| f.position(i)).collect();
        }
    })
    .unwrap();
    let mut stopped = Fleet::new(&starts, &bs);
    let mut seen = Vec::new();
    plan.run_while(&mut stopped, &snapshots, |j, _| {
        seen.push(j);
        if j == k {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(seen, [k / 2, k], "no snapshot after the break");
    let here: Vec<_> = (0..bs.len()).map(|i| stopped.position(i)).collect();
    assert_eq!(here, at_k, "the stopped fleet is where the full run was at sample {k}");
    assert_ne!(here, (0..bs.len()).map(|i| full.position(i)).collect::<Vec<_>>());
}

#[test]
fn a_run_stopped_early_still_fails_where_a_vehicle_leaves_a_failing_grid() {
    use clpt_engine::EngineError;
    use clpt_engine::flows::flow::OutsidePolicy;
    use std::ops::ControlFlow;
    // A bias of 1 m/s to the west carries the real vehicle off the 30 km grid hours after the start.
    let s = preset("simulation-2").expect("preset");
    let west = [Vec2::new(-1.0, 0.0)];
    let stop_at_first = |_: usize, _: &Fleet| ControlFlow::Break(());
    let failing = gridded_from_tidal(&s, OutsidePolicy::Error, 30_000.0)
        .prepare()
        .unwrap();
    let mut fleet = Fleet::new(&[failing.start_m], &west);
    let got = FleetPlan::new(&failing)
        .unwrap()
        .run_while(&mut fleet, &[1], stop_at_first);
    assert!(
        matches!(got, Err(EngineError::OutsideDomain { t_s, .. }) if t_s > 3600.0),
        "{got:?}"
    );
    let clamped = gridded_from_tidal(&s, OutsidePolicy::Clamp, 30_000.0)
        .prepare()
        .unwrap();
    let mut fleet = Fleet::new(&[clamped.start_m], &west);
    FleetPlan::new(&clamped)
        .unwrap()
        .run_while(&mut fleet, &[1], stop_at_first)
        .unwrap();
    let x = fleet.position(0).unwrap().x;
    assert!(
        (x - clamped.start_m.x).abs() < 100.0,
        "stopped after one step at x = {x} m"
    );
}

/// Members that arrive early and keep station: the kernel skips the vectors
/// whose vehicles have all arrived, and they must stay exactly where the
/// reference keeps them (its arrival rule) at every later sample.
#[test]
fn members_that_arrive_early_stay_where_the_reference_keeps_them() {
    let s = preset("simulation-2").expect("preset");
    let p = s.prepare().expect("valid");
    let n = 64;
    let (worst, checked) = check_at(&p, n, 0.02, 40);
    assert!(checked >= n * 41, "{checked} positions checked");
    assert!(worst < 1e-6);
    // That path is exercised: most members arrive before the last sample, and
    // whole vectors of them (neighbouring members have neighbouring biases) well before it.
    let bs = biases(n, [-0.0764, -0.0083], 0.02);
    let last = p.times_s.len() - 1;
    let half = last / 2;
    let plan = FleetPlan::new(&p).unwrap();
    let mut fleet = Fleet::new(&vec![p.start_m; n], &bs);
    let mut arrived_by_half = 0;
    plan.run(&mut fleet, &[half], |_, f| {
        arrived_by_half = (0..n)
            .filter(|&i| (f.position(i).unwrap() - p.controller.goal_m).norm() <= p.arrival_radius_m)
            .count();
    })
    .unwrap();
    assert!(
        arrived_by_half >= n / 2,
        "{arrived_by_half} of {n} arrived by sample {half}"
    );
}

/// `run_while_mut`: vehicles the caller stops keep their place bit for bit
/// from then on, in every instruction set, while the others go on as in the
/// full run.
#[test]
fn vehicles_stopped_by_the_caller_keep_their_place_and_the_others_run_on() {
    use std::ops::ControlFlow;
    let p = preset("simulation-1").expect("preset").prepare().unwrap();
    let n = 40;
    let bs = biases(n, [0.05, -0.02], 0.03);
    let starts = vec![p.start_m; n];
    let last = p.times_s.len() - 1;
    let k = last / 4;
    let stopped = |i: usize| (i / 4).is_multiple_of(2); // whole vectors of four, and some in between
    for simd in [Simd::Scalar, Simd::Baseline, Simd::Avx2, Simd::Avx512] {
        if !simd.is_supported() {
            continue;
        }
        let plan = FleetPlan::new(&p).unwrap().with_simd(simd);
        let mut full = Fleet::new(&starts, &bs);
        plan.run(&mut full, &[], |_, _| {}).unwrap();
        let mut fleet = Fleet::new(&starts, &bs);
        let mut at_k = Vec::new();
        plan.run_while_mut(&mut fleet, &[k, last], |j, f| {
            if j == k {
                at_k = (0..n).map(|i| f.position(i).unwrap()).collect();
                for i in (0..n).filter(|&i| stopped(i)) {
                    f.moving[i] = 0.0;
                }
            }
            ControlFlow::Continue(())
        })
        .unwrap();
        for (i, &here) in at_k.iter().enumerate() {
            let end = fleet.position(i).unwrap();
            if stopped(i) {
                assert_eq!(end, here, "{simd:?} vehicle {i} stopped at sample {k}");
                assert_ne!(
                    end,
                    full.position(i).unwrap(),
                    "{simd:?} vehicle {i} would have moved on"
                );
            } else {
                assert_eq!(
                    end,
                    full.position(i).unwrap(),
                    "{simd:?} vehicle {i} runs on as in the full run"
                );
            }
        }
    }
}

#[test]
fn members_surfacing_at_irregular_times_move_as_the_reference_does() {
    // A deployment's own surfacings: 2.1 h, 3.4 h, 5 h, 9.75 h, … apart, the real gliders steering
    // with F_M and with their previous dive's current.
    let mut s = clpt_engine::presets::PresetId::Simulation1.scenario();
    s.surfacing_period_s = None;
    s.surfacing_times_s = Some(vec![7560.0, 19_800.0, 37_800.0, 50_000.0, 61_000.0]);
    let (gap, checked) = check(&s, 17, 0.1);
    assert!(checked > 0 && gap < 1e-6, "{gap} m over {checked}");
    s.real_steering = clpt_engine::scenario::RealSteering::PreviousDiveCurrent;
    let (gap, checked) = check(&s, 17, 0.1);
    assert!(checked > 0 && gap < 1e-6, "previous dive: {gap} m over {checked}");
}
