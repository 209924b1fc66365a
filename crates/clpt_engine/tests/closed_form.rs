//! The closed form (docs/model.md §4) against the numerically integrated linearized
//! error, its lemma, its check values, and the second-order gap to the
//! nonlinear simulation.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::presets::preset;
use clpt_engine::{ClosedForm, Scenario, simulate};

fn sim1() -> Scenario {
    let mut s = preset("simulation-1").unwrap();
    s.duration_s = 17.0 * 3600.0;
    s
}

fn paper_cf() -> ClosedForm {
    ClosedForm::new(
        0.24,
        Vec2::new(0.15, 0.03),
        Vec2::zeros(),
        Vec2::new(-20_000.0, 8_000.0),
    )
    .unwrap()
}

#[test]
fn closed_form_matches_integrated_linearized_error() {
    let run = simulate(&sim1()).unwrap();
    let cf = run.closed_form.expect("constant flow and bias: closed form applies");
    let horizon = cf.horizon_s().unwrap();
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for k in 1..run.len() {
        let t = run.times_s[k];
        if t > 0.9 * horizon {
            break;
        }
        let lin = run.err_lin_m[k].expect("linearized error before arrival");
        let ana = run.err_analytic_m[k].expect("closed form before its horizon");
        let rel = (lin - ana).norm() / ana.norm();
        worst = worst.max(rel);
        compared += 1;
    }
    assert!(compared > 1500, "compared {compared} samples");
    assert!(worst < 1e-6, "worst relative difference {worst:e}");
}

#[test]
fn sensitivity_matrix_matches_closed_form_bracket() {
    let run = simulate(&sim1()).unwrap();
    let cf = run.closed_form.unwrap();
    for k in (1..run.len()).step_by(97) {
        let t = run.times_s[k];
        if t > 0.9 * cf.horizon_s().unwrap() {
            break;
        }
        let m = run.sensitivity_s[k].unwrap();
        let m_cf = cf.sensitivity(t).unwrap();
        assert!((m - m_cf).norm() / m_cf.norm() < 1e-6, "t = {t}: {m} vs {m_cf}");
    }
}

#[test]
fn lemma_a_squared_is_beta_a() {
    for (flow, start) in [
        (Vec2::new(0.15, 0.03), Vec2::new(-20_000.0, 8_000.0)),
        (Vec2::new(-0.1, 0.2), Vec2::new(5_000.0, 3_000.0)),
        (Vec2::new(0.0, 0.0), Vec2::new(1_000.0, -9_000.0)),
    ] {
        let cf = ClosedForm::new(0.24, flow, Vec2::new(100.0, 50.0), start).unwrap();
        let a2 = cf.a * cf.a;
        assert!(
            (a2 - cf.beta_m_s * cf.a).norm() < 1e-14 * (1.0 + a2.norm()),
            "{a2} vs {}",
            cf.beta_m_s * cf.a
        );
    }
}

#[test]
fn math_md_check_values() {
    let cf = paper_cf();
    assert!((cf.beta_m_s - 0.35311).abs() < 5e-6, "beta {}", cf.beta_m_s);
    assert!((cf.alpha - 0.37142).abs() < 5e-6, "alpha {}", cf.alpha);
    let f = Vec2::new(-0.0764, -0.0083);
    // docs/model.md §4 checks at 4950 s (1.375 h): at 4968 s (1.38 h) |e| is already 375.8 m.
    let e1 = cf.error(4950.0, f).unwrap().norm();
    let e2 = cf.error(11.0 * 3600.0, f).unwrap().norm();
    assert!((e1 - 374.5).abs() < 0.1, "|e(1.38 h)| = {e1}");
    assert!((e2 - 2586.0).abs() < 1.0, "|e(11 h)| = {e2}");

    // The nonlinear simulation's |x − z| at the same times.
    let run = simulate(&sim1()).unwrap();
    let at = |t_h: f64| {
        let k = run
            .times_s
            .iter()
            .position(|&t| (t - t_h * 3600.0).abs() < 1e-6)
            .unwrap();
        run.err_obs(k).norm()
    };
    assert!((at(1.375) - 374.6).abs() < 0.1, "observed {}", at(1.375));
    assert!((at(11.0) - 2654.0).abs() < 2.0, "observed {}", at(11.0));
}

#[test]
fn components_agree_with_matrix_form_and_limit() {
    let cf = paper_cf();
    let f = Vec2::new(-0.0764, -0.0083);
    let h = cf.horizon_s().unwrap();
    for i in 1..100 {
        let t = h * i as f64 / 100.0;
        let e = cf.error(t, f).unwrap();
        let (et, en) = cf.error_components(t, f).unwrap();
        assert!((e.dot(&cf.t) - et).abs() < 1e-9 * (1.0 + e.norm()));
        assert!((e.dot(&cf.n) - en).abs() < 1e-9 * (1.0 + e.norm()));
    }
    let near = cf.error(h * (1.0 - 1e-9), f).unwrap();
    let lim = cf.error_at_horizon(f);
    assert!((near - lim).norm() < 1e-3, "{near} vs {lim}");
    assert!(lim.dot(&cf.n).abs() < 1e-9, "normal component vanishes at the horizon");
    assert!(cf.error(h, f).is_none() && cf.error(h + 1.0, f).is_none());
}

#[test]
fn paper_sign_typo_changes_the_answer() {
    // The paper's eq. 16 prints +α T F_Mᵀ J. The lemma A² = βA holds for either
    // sign (P T = 0), so only the error itself tells them apart: the printed
    // sign misses the integrated linearization by several per cent.
    let cf = paper_cf();
    let j = clpt_engine::base::geom::rot90();
    let p = Mat2::identity() - cf.t * cf.t.transpose();
    let tf = cf.t * cf.flow.transpose();
    let wrong_a = (tf + cf.alpha * tf * j + cf.beta_m_s * Mat2::identity()) * p;
    let f = Vec2::new(-0.0764, -0.0083);
    let run = simulate(&sim1()).unwrap();
    let k = run.times_s.iter().position(|&t| t == 39_600.0).unwrap();
    let (t, b) = (39_600.0, cf.beta_m_s);
    let rho = cf.r0_m - b * t;
    let wrong_m = t * (Mat2::identity() - wrong_a / b) - (rho * (rho / cf.r0_m).ln() / (b * b)) * wrong_a;
    let lin = run.err_lin_m[k].unwrap();
    let rel_wrong = ((wrong_m * f) - lin).norm() / lin.norm();
    let rel_right = (cf.error(t, f).unwrap() - lin).norm() / lin.norm();
    assert!(rel_wrong > 0.02, "printed sign differs by only {rel_wrong}");
    assert!(rel_right < 1e-9, "corrected sign differs by {rel_right}");
}

#[test]
fn observed_minus_linearized_is_second_order() {
    let gap = |scale: f64| {
        let mut s = sim1();
        s.duration_s = 11.0 * 3600.0;
        s.bias = clpt_engine::Bias::Constant {
            velocity: [-0.0764 * scale, -0.0083 * scale],
        };
        let run = simulate(&s).unwrap();
        (0..run.len())
            .map(|k| (run.err_obs(k) - run.err_lin_m[k].unwrap()).norm())
            .fold(0.0, f64::max)
    };
    let (g1, g2, g4) = (gap(1.0), gap(0.5), gap(0.25));
    let (r1, r2) = (g1 / g2, g2 / g4);
    assert!((3.6..4.4).contains(&r1), "gap ratio {r1} ({g1} / {g2})");
    assert!((3.8..4.2).contains(&r2), "gap ratio {r2} ({g2} / {g4})");
}
