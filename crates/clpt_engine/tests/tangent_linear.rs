//! The linearized error is the tangent-linear model of the simulation in every
//! steering mode: `M(t) = ∂x/∂f` (a uniform, constant bias) equals central
//! finite differences of the real vehicle's simulated path at `f = 0`, equals
//! the closed form where that applies, and its residual against the observed
//! error falls by four when the bias halves (second order).

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::flows::bias::Bias;
use clpt_engine::scenario::RealSteering;
use clpt_engine::simulation::simulate::{Run, simulate};
use clpt_engine::{Scenario, presets};

const HOUR_S: f64 = 3600.0;

fn sampled(mut s: Scenario, period_h: f64, steering: RealSteering) -> Scenario {
    s.surfacing_period_s = Some(period_h * HOUR_S);
    s.real_steering = steering;
    s
}

fn with_duration(mut s: Scenario, hours: f64) -> Scenario {
    s.duration_s = hours * HOUR_S;
    s
}

fn with_bias(mut s: Scenario, f: Vec2) -> Scenario {
    s.bias = Bias::Constant { velocity: [f.x, f.y] };
    s
}

/// The steering modes, each with a bias small enough for both gliders to make
/// the same discrete decisions (surfacing switches) as at `f = 0`.
fn modes() -> Vec<(&'static str, Scenario, Vec2)> {
    let sim1 = || presets::preset("simulation-1").expect("preset");
    let sim2 = || presets::preset("simulation-2").expect("preset");
    let transect = || presets::preset("transect").expect("preset");
    let paper = Vec2::new(-0.0764, -0.0083);
    vec![
        ("continuous, constant flow", with_duration(sim1(), 11.0), paper),
        ("continuous, tidal flow", with_duration(sim2(), 14.0), paper / 4.0),
        (
            "sampled every 3 h, F_M steering, tidal flow",
            with_duration(sampled(sim2(), 3.0, RealSteering::Model), 14.0),
            paper / 4.0,
        ),
        (
            "sampled every 3 h, previous-dive steering, tidal flow",
            with_duration(sampled(sim2(), 3.0, RealSteering::PreviousDiveCurrent), 14.0),
            paper / 4.0,
        ),
        (
            "sampled every 3 h, previous-dive steering, constant flow",
            with_duration(sampled(sim1(), 3.0, RealSteering::PreviousDiveCurrent), 15.0),
            paper,
        ),
        (
            "transect, sampled every 2 h, previous-dive steering",
            with_duration(sampled(transect(), 2.0, RealSteering::PreviousDiveCurrent), 20.0),
            paper / 16.0,
        ),
        ("transect, continuous", with_duration(transect(), 20.0), paper / 16.0),
    ]
}

/// Samples at which the linearization describes the run: before either
/// glider arrives, outside the span between the two gliders' switches.
fn linear_samples(run: &Run) -> Vec<usize> {
    let arrived = [run.arrival_virtual_s, run.arrival_real_s]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
    let between = |t: f64| {
        run.switches_virtual_s
            .iter()
            .zip(&run.switches_real_s)
            .any(|(a, b)| t >= a.min(*b) && t <= a.max(*b))
    };
    (0..run.len())
        .filter(|&k| run.sensitivity_s[k].is_some() && run.times_s[k] < arrived && !between(run.times_s[k]))
        .collect()
}

#[test]
fn the_sensitivity_equals_finite_differences_of_the_simulation_in_every_mode() {
    const EPS_M_S: f64 = 1e-5;
    for (name, s, _) in modes() {
        let base = simulate(&with_bias(s.clone(), Vec2::zeros())).expect("runs");
        // With no bias the gliders fly the same path: the base point of the linearization.
        let gap = (0..base.len()).map(|k| base.err_obs(k).norm()).fold(0.0, f64::max);
        assert!(gap < 1e-9, "{name}: the gliders part by {gap} m with f = 0");
        let column = |axis: Vec2| {
            let plus = simulate(&with_bias(s.clone(), EPS_M_S * axis)).expect("runs");
            let minus = simulate(&with_bias(s.clone(), -EPS_M_S * axis)).expect("runs");
            assert_eq!(plus.switches_real_s.len(), base.switches_virtual_s.len(), "{name}");
            assert_eq!(minus.switches_real_s.len(), base.switches_virtual_s.len(), "{name}");
            (0..base.len())
                .map(|k| (plus.real_m[k] - minus.real_m[k]) / (2.0 * EPS_M_S))
                .collect::<Vec<Vec2>>()
        };
        let (cx, cy) = (column(Vec2::x()), column(Vec2::y()));
        let samples = linear_samples(&base);
        assert!(
            samples.len() > base.len() / 2,
            "{name}: {} linear samples",
            samples.len()
        );
        let (mut worst, mut largest) = (0.0f64, 0.0f64);
        for &k in &samples {
            let m = base.sensitivity_s[k].expect("linear sample");
            let fd = Mat2::from_columns(&[cx[k], cy[k]]);
            worst = worst.max((m - fd).norm());
            largest = largest.max(m.norm());
        }
        assert!(largest > 1e3, "{name}: |M| at most {largest} s");
        // A continuous transect's step is split where its chord enters the arrival circle, while the
        // saltation matrix is the jump of the continuous-time path: they agree to 3.8e-6 of |M| there.
        let tolerance = if name == "transect, continuous" { 1e-5 } else { 1e-6 };
        assert!(
            worst < tolerance * largest,
            "{name}: M differs from finite differences by {worst} s (|M| up to {largest} s)"
        );
    }
}

#[test]
fn the_residual_of_the_linearization_quarters_when_the_bias_halves_in_every_mode() {
    for (name, s, f) in modes() {
        let residual = |f: Vec2| {
            let run = simulate(&with_bias(s.clone(), f)).expect("runs");
            linear_samples(&run)
                .into_iter()
                .map(|k| (run.err_obs(k) - run.err_lin_m[k].expect("linear sample")).norm())
                .fold(0.0, f64::max)
        };
        let (full, half) = (residual(f), residual(0.5 * f));
        assert!(full > 1e-3, "{name}: residual {full} m");
        let ratio = full / half;
        assert!(
            (3.6..4.4).contains(&ratio),
            "{name}: residual {full} m at f, {half} m at f/2: ratio {ratio}"
        );
    }
}

#[test]
fn under_continuous_control_in_a_constant_flow_the_sensitivity_is_the_closed_form() {
    let s = with_bias(
        with_duration(presets::preset("simulation-1").expect("preset"), 16.0),
        Vec2::new(-0.0764, -0.0083),
    );
    let run = simulate(&s).expect("runs");
    let cf = run.closed_form.expect("the closed form applies");
    let mut checked = 0;
    for k in 1..run.len() {
        let (Some(m), t) = (run.sensitivity_s[k], run.times_s[k]) else {
            continue;
        };
        for axis in [Vec2::x(), Vec2::y()] {
            let Some(want) = cf.error(t, axis) else { continue };
            let got = m * axis;
            assert!(
                (got - want).norm() <= 1e-6 * want.norm(),
                "t = {} h: M f = {got}, eq. 27 {want}",
                t / HOUR_S
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked} comparisons");
}
