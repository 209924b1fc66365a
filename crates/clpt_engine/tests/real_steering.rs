//! The real glider steering with its own flow estimate (`real_steering:
//! previous_dive_current`): the command at each surfacing cancels the
//! depth-averaged current of the dive that just ended, computed from the two
//! fixes and the velocity held; scenarios refuse it without sampled control.

use clpt_engine::base::geom::Vec2;
use clpt_engine::scenario::RealSteering;
use clpt_engine::simulation::simulate::simulate;
use clpt_engine::{Bias, Scenario, StationKeeping, presets};

fn sampled(steering: RealSteering, gps_noise_m: f64) -> Scenario {
    let mut s = presets::preset("simulation-1").expect("preset");
    s.bias = Bias::Constant {
        velocity: [-0.05, 0.06],
    };
    s.surfacing_period_s = Some(2.0 * 3600.0);
    s.gps_noise_m = gps_noise_m;
    s.real_steering = steering;
    s
}

#[test]
fn each_command_cancels_the_current_of_the_dive_before() {
    let s = sampled(RealSteering::PreviousDiveCurrent, 10.0);
    let run = simulate(&s).unwrap();
    let p = s.prepare().unwrap();
    let f_m = p.flow.as_constant().unwrap();
    assert_eq!(run.real_commands_m_s.len(), run.fixes.len());
    let ctrl = StationKeeping::new(s.speed, Vec2::new(s.goal[0], s.goal[1]));
    let arrived = run.arrival_real_s.unwrap_or(f64::INFINITY);
    let mut checked = 0;
    for k in 0..run.fixes.len() {
        let (fix, held) = (run.fixes[k].position_m, run.real_commands_m_s[k]);
        let current = if k == 0 {
            // Before any dive the glider has only the model.
            f_m
        } else {
            let prev = &run.fixes[k - 1];
            (fix - prev.position_m) / (run.fixes[k].t_s - prev.t_s) - run.real_commands_m_s[k - 1]
        };
        if run.fixes[k].t_s > arrived {
            break;
        }
        let want = ctrl.command(fix, current).through_water;
        assert!((held - want).norm() < 1e-12, "fix {k}: held {held}, want {want}");
        checked += 1;
    }
    assert!(checked >= 3, "{checked} surfacings before the arrival");
    // Without GPS noise, in a constant flow and bias, the dive's current is exactly F_M + f.
    let s = sampled(RealSteering::PreviousDiveCurrent, 0.0);
    let run = simulate(&s).unwrap();
    let f = Vec2::new(-0.05, 0.06);
    let (a, b) = (&run.fixes[1], &run.fixes[2]);
    let dac = (b.position_m - a.position_m) / (b.t_s - a.t_s) - run.real_commands_m_s[1];
    assert!((dac - (f_m + f)).norm() < 1e-9, "{dac} vs {}", f_m + f);
}

#[test]
fn from_the_second_dive_on_the_real_glider_heads_straight_for_the_goal() {
    // In a constant flow and bias the dive current is the real flow F_M + f: cancelling its cross
    // part keeps the glider on the line from its fix to the goal. Steered by F_M alone, the
    // cross-track part of f carries it off that line.
    let off_line_m = |steering| {
        let run = simulate(&sampled(steering, 0.0)).unwrap();
        let goal = Vec2::zeros();
        let arrived = run.arrival_real_s.unwrap_or(f64::INFINITY);
        let mut worst = 0.0f64;
        for w in run.fixes.windows(2).skip(1).filter(|w| w[1].t_s < arrived) {
            let (a, b) = (w[0].position_m, w[1].position_m);
            let to_goal = (goal - a).normalize();
            let d = b - a;
            worst = worst.max((d.x * to_goal.y - d.y * to_goal.x).abs());
        }
        worst
    };
    let (own, model) = (
        off_line_m(RealSteering::PreviousDiveCurrent),
        off_line_m(RealSteering::Model),
    );
    assert!(own < 1e-6, "{own} m off the line with the glider's own current");
    assert!(model > 100.0, "{model} m off the line with F_M");
    // The first dive is the same: both start with the model.
    let (a, b) = (
        simulate(&sampled(RealSteering::PreviousDiveCurrent, 0.0)).unwrap(),
        simulate(&sampled(RealSteering::Model, 0.0)).unwrap(),
    );
    let first = a.fixes[1].index;
    assert_eq!(a.real_m[..=first], b.real_m[..=first]);
}

#[test]
fn it_needs_sampled_control_and_round_trips_in_json() {
    let mut s = sampled(RealSteering::PreviousDiveCurrent, 0.0);
    let text = s.to_json_pretty();
    assert!(text.contains("\"real_steering\": \"previous_dive_current\""), "{text}");
    assert_eq!(Scenario::from_json(&text).unwrap(), s);
    let model = sampled(RealSteering::Model, 0.0).to_json_pretty();
    assert!(!model.contains("real_steering"), "the default is not written");
    s.surfacing_period_s = None;
    let err = s.prepare().unwrap_err().to_string();
    assert!(
        err.contains("real_steering") && err.contains("surfacing_period_s"),
        "{err}"
    );
    let bad = text.replace("previous_dive_current", "psychic");
    let err = Scenario::from_json(&bad).unwrap_err().to_string();
    assert!(err.contains("real_steering"), "{err}");
}
