//! Analytic Jacobians (of every flow kind and of the net velocity V) against
//! central finite differences.

use clpt_engine::base::geom::{Mat2, Vec2};
use clpt_engine::flows::flow::{GriddedFlow, ModelFlow, OutsidePolicy};
use clpt_engine::flows::tide::Constituent;
use clpt_engine::{ModelFlowField, StationKeeping};

fn fd_jacobian(f: impl Fn(Vec2) -> Vec2, p: Vec2, h: f64) -> Mat2 {
    let dx = (f(p + Vec2::new(h, 0.0)) - f(p - Vec2::new(h, 0.0))) / (2.0 * h);
    let dy = (f(p + Vec2::new(0.0, h)) - f(p - Vec2::new(0.0, h))) / (2.0 * h);
    Mat2::from_columns(&[dx, dy])
}

fn tidal_field() -> ModelFlowField {
    ModelFlow::Tidal {
        mean: [0.05, -0.02],
        amplitude_gradient_per_m: [1.0e-5, -4.0e-6],
        constituents: vec![
            Constituent {
                name: "M2".into(),
                major: 0.12,
                minor: 0.02,
                inclination_deg: 30.0,
                phase_deg: 40.0,
                period_h: None,
            },
            Constituent {
                name: "K1".into(),
                major: 0.04,
                minor: -0.01,
                inclination_deg: 110.0,
                phase_deg: 200.0,
                period_h: None,
            },
        ],
    }
    .field("model_flow", 86_400.0)
    .unwrap()
}

fn gridded_field() -> ModelFlowField {
    // A smooth non-linear field on a coarse grid: the interpolant's Jacobian is
    // what the finite differences must reproduce inside a cell.
    let x_m: Vec<f64> = (0..6).map(|i| -25_000.0 + 10_000.0 * i as f64).collect();
    let y_m: Vec<f64> = (0..5).map(|j| -20_000.0 + 10_000.0 * j as f64).collect();
    let t_s = vec![0.0, 43_200.0, 86_400.0];
    let field = |c: usize| -> Vec<Vec<Vec<f64>>> {
        t_s.iter()
            .map(|&t| {
                y_m.iter()
                    .map(|&y| {
                        x_m.iter()
                            .map(|&x| {
                                let a = (x / 30_000.0).sin() * (y / 25_000.0).cos() * 0.1;
                                if c == 0 {
                                    0.1 + a + t * 1e-7
                                } else {
                                    0.02 - a * 0.5 + y * 1e-6
                                }
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    };
    let g = GriddedFlow {
        x_m: x_m.clone(),
        y_m: y_m.clone(),
        t_s: t_s.clone(),
        u: field(0),
        v: field(1),
        outside: OutsidePolicy::Clamp,
        land: None,
    };
    ModelFlow::Gridded(g).field("model_flow", 86_400.0).unwrap()
}

fn fields() -> Vec<(&'static str, ModelFlowField)> {
    vec![
        (
            "constant",
            ModelFlow::Constant { velocity: [0.15, 0.03] }
                .field("model_flow", 1.0)
                .unwrap(),
        ),
        ("tidal", tidal_field()),
        ("gridded", gridded_field()),
    ]
}

#[test]
fn flow_jacobians_match_finite_differences() {
    let points = [
        Vec2::new(-13_000.0, 7_300.0),
        Vec2::new(4_100.0, -2_700.0),
        Vec2::new(11_900.0, 13_300.0),
    ];
    for (name, field) in fields() {
        for &p in &points {
            for t in [0.0, 7_777.0, 50_000.0] {
                let s = field.sample(p, t);
                let fd = fd_jacobian(|q| field.velocity(q, t), p, 1.0);
                let tol = 1e-9 + 1e-6 * fd.norm();
                assert!(
                    (s.jacobian - fd).norm() < tol,
                    "{name} at {p:?}, t={t}: {} vs {fd}",
                    s.jacobian
                );
                assert!((s.velocity - field.velocity(p, t)).norm() < 1e-15);
            }
        }
    }
}

#[test]
fn net_velocity_jacobian_matches_finite_differences() {
    let ctrl = StationKeeping::new(0.24, Vec2::new(300.0, -200.0));
    let points = [
        Vec2::new(-20_000.0, 8_000.0),
        Vec2::new(3_000.0, 9_000.0),
        Vec2::new(-1_500.0, -6_000.0),
        Vec2::new(900.0, 400.0),
    ];
    for (name, field) in fields() {
        for &p in &points {
            for t in [0.0, 20_000.0] {
                let v = |q: Vec2| ctrl.net_velocity(q, field.velocity(q, t));
                let s = field.sample(p, t);
                let dv = ctrl.net_velocity_jacobian(p, s.velocity, &s.jacobian);
                let fd = fd_jacobian(v, p, 0.5);
                let tol = 1e-10 + 1e-5 * fd.norm();
                assert!((dv - fd).norm() < tol, "{name} at {p:?}, t={t}: {dv} vs {fd}");
            }
        }
    }
}

#[test]
fn net_velocity_jacobian_when_cross_flow_is_clipped() {
    let ctrl = StationKeeping::new(0.24, Vec2::zeros());
    let flow = ModelFlow::Constant { velocity: [0.05, 0.30] }
        .field("model_flow", 1.0)
        .unwrap();
    let p = Vec2::new(-20_000.0, 500.0);
    let cmd = ctrl.command(p, flow.velocity(p, 0.0));
    assert!(!cmd.feasible);
    assert!(
        (cmd.through_water.norm() - 0.24).abs() < 1e-12,
        "full speed against the cross flow"
    );
    let s = flow.sample(p, 0.0);
    let dv = ctrl.net_velocity_jacobian(p, s.velocity, &s.jacobian);
    let fd = fd_jacobian(|q| ctrl.net_velocity(q, flow.velocity(q, 0.0)), p, 0.5);
    assert!((dv - fd).norm() < 1e-10 + 1e-5 * fd.norm(), "{dv} vs {fd}");
}

#[test]
fn controller_cancels_modeled_cross_flow() {
    let ctrl = StationKeeping::new(0.24, Vec2::zeros());
    let field = tidal_field();
    for i in 0..50 {
        let a = i as f64 * 0.37;
        let p = Vec2::new(15_000.0 * a.cos(), 15_000.0 * a.sin());
        let fm = field.velocity(p, i as f64 * 1000.0);
        let cmd = ctrl.command(p, fm);
        let fr = ctrl.frame(p).unwrap();
        assert!((cmd.through_water.norm() - 0.24).abs() < 1e-12);
        if cmd.feasible {
            let v = cmd.through_water + fm;
            assert!(v.dot(&fr.n).abs() < 1e-12, "net motion is along T");
            assert!(cmd.through_water.dot(&fr.t) > 0.0);
        }
    }
}

#[test]
fn command_jacobians_in_position_and_current_match_finite_differences() {
    let ctrl = StationKeeping::new(0.24, Vec2::new(1_000.0, -500.0));
    for (p, current) in [
        (Vec2::new(-20_000.0, 8_000.0), Vec2::new(0.15, 0.03)),
        (Vec2::new(3_000.0, 2_000.0), Vec2::new(-0.05, 0.12)),
    ] {
        let (d_x, d_c) = ctrl.command_jacobians(p, current);
        let in_position = fd_jacobian(|q| ctrl.command(q, current).through_water, p, 1.0);
        let in_current = fd_jacobian(|c| ctrl.command(p, c).through_water, current, 1e-6);
        assert!(
            (d_x - in_position).norm() < 1e-9 * (1.0 + d_x.norm()),
            "{d_x} vs {in_position}"
        );
        assert!((d_c - in_current).norm() < 1e-6, "{d_c} vs {in_current}");
        assert!(d_c.norm() > 0.5, "the command depends on the current: {d_c}");
    }
}
