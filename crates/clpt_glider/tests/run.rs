//! A deployment as a run: the start fix, the goal from the files' waypoint
//! (or given), the glider's own surfacings and its speed from the dives,
//! checked on the NGDAC and Slocum test files against values worked out here.

use clpt_glider::run::{DeploymentRun, GoalFrom, SURFACING_GAP_S};
use clpt_glider::slocum::SensorCache;
use clpt_glider::{Deployment, read_files, read_files_with};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");

fn ngdac() -> Deployment {
    let dir = format!("{DATA}/ngdac");
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "nc"))
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    files.sort();
    read_files(files.iter().map(|(n, b)| (n.as_str(), b.as_slice()))).unwrap()
}

fn amadeus() -> Deployment {
    let mut cache = SensorCache::new();
    for e in std::fs::read_dir(format!("{DATA}/slocum/cache")).unwrap() {
        let p = e.unwrap().path();
        cache
            .add(&p.display().to_string(), &std::fs::read(&p).unwrap())
            .unwrap();
    }
    let names = ["amadeus-2014-204-05-000.sbd", "amadeus-2014-204-05-000.tbd"];
    let files: Vec<(String, Vec<u8>)> = names
        .iter()
        .map(|n| (n.to_string(), std::fs::read(format!("{DATA}/slocum/{n}")).unwrap()))
        .collect();
    read_files_with(files.iter().map(|(n, b)| (n.as_str(), b.as_slice())), &cache).unwrap()
}

#[test]
fn an_ngdac_run_surfaces_when_the_glider_did_and_needs_a_goal() {
    let d = ngdac();
    // Fixes come in pairs 6 min apart (a segment's last, the next one's first): one surfacing each.
    let run = DeploymentRun::new(&d, 1, 14.0 * 3600.0, None).unwrap();
    assert_eq!(run.start, d.fixes[1]);
    assert!(
        run.goal.is_none() && run.goal_from().is_none(),
        "NGDAC files hold no waypoint"
    );
    let t0 = d.fixes[1].t_unix_s;
    let mut expected = Vec::new();
    for w in d.fixes.windows(2) {
        let t = w[1].t_unix_s - t0;
        if w[1].t_unix_s - w[0].t_unix_s > SURFACING_GAP_S && t > 0.0 && t <= 14.0 * 3600.0 {
            expected.push(t);
        }
    }
    assert_eq!(run.surfacing_times_s, expected);
    assert_eq!(run.surfacing_times_s, vec![12_600.0, 25_200.0, 37_800.0, 50_400.0]);

    let given = DeploymentRun::new(&d, 1, 3600.0, Some((33.6, -78.6))).unwrap();
    assert_eq!(given.goal.unwrap().from, GoalFrom::Given);
    assert!(given.surfacing_times_s.is_empty(), "no surfacing in the first hour");

    // The speed: |ground − current| per dive, with the ground velocity from an
    // independent equirectangular projection at each dive's own latitude.
    let mut speeds: Vec<f64> = d
        .currents
        .iter()
        .map(|c| {
            let before = d.fixes.iter().rev().find(|f| f.t_unix_s < c.t_unix_s).unwrap();
            let after = d.fixes.iter().find(|f| f.t_unix_s > c.t_unix_s).unwrap();
            let r = 6_371_000.0f64;
            let lat = (0.5 * (before.lat_deg + after.lat_deg)).to_radians();
            let dt = after.t_unix_s - before.t_unix_s;
            let ve = r * lat.cos() * (after.lon_deg - before.lon_deg).to_radians() / dt;
            let vn = r * (after.lat_deg - before.lat_deg).to_radians() / dt;
            (ve - c.u_m_s).hypot(vn - c.v_m_s)
        })
        .collect();
    speeds.sort_by(f64::total_cmp);
    let median = 0.5 * (speeds[2] + speeds[3]);
    let ds = run.dive_speed.unwrap();
    assert_eq!(ds.dives, 6);
    assert!(
        (ds.speed_m_s - median).abs() < 1e-3 * median,
        "{} vs {median}",
        ds.speed_m_s
    );
    assert!(
        DeploymentRun::new(&d, 12, 3600.0, None)
            .unwrap_err()
            .contains("fixes 1 to 12")
    );
}

#[test]
fn a_slocum_run_steers_to_the_waypoint_and_lists_the_switch() {
    let d = amadeus();
    let run = DeploymentRun::new(&d, 0, 2.0 * 3600.0, None).unwrap();
    let g = run.goal.unwrap();
    assert_eq!((g.lat_deg, g.lon_deg), (54.28, 7.575));
    let GoalFrom::Waypoint { shown_unix_s } = g.from else {
        panic!("{:?}", g.from)
    };
    let after = shown_unix_s - d.fixes[0].t_unix_s;
    assert!(after > 0.0 && after < 10.0, "{after} s");
    assert!(run.goal_from().unwrap().contains("after the start fix"));
    // The switch to 54.288° N 7.467° E at 18:14:23 UTC lies inside two hours.
    assert_eq!(run.switches.len(), 1);
    assert!((run.switches[0].lat_deg - 54.288_333).abs() < 1e-5);
    assert!(run.switch_warnings()[0].contains("switched waypoint"));
    // One surfacing of many fixes 5 s apart at the start, the next one an hour later.
    assert_eq!(run.surfacing_times_s.len(), 1);
    let next = d
        .fixes
        .iter()
        .find(|f| f.t_unix_s - d.fixes[0].t_unix_s > SURFACING_GAP_S)
        .unwrap();
    assert_eq!(run.surfacing_times_s[0], next.t_unix_s - d.fixes[0].t_unix_s);
    assert!((run.surfacing_times_s[0] - 3673.9).abs() < 1.0);
}
