//! Gridded model flows: exact on fields the interpolant represents, the CSV
//! layout equals the JSON layout, and leaving the domain is an error or a
//! flagged clamp, never garbage.

use clpt_engine::base::geom::Vec2;
use clpt_engine::flows::flow::{GriddedFlow, ModelFlow, OutsidePolicy};
use clpt_engine::presets::preset;
use clpt_engine::{EngineError, simulate};

fn uniform_grid(u: f64, v: f64, half_m: f64) -> GriddedFlow {
    let axis = vec![-half_m, 0.0, half_m];
    let slice = |c: f64| vec![vec![c; 3]; 3];
    GriddedFlow {
        x_m: axis.clone(),
        y_m: axis,
        t_s: vec![0.0],
        u: vec![slice(u)],
        v: vec![slice(v)],
        outside: OutsidePolicy::Error,
        land: None,
    }
}

#[test]
fn uniform_grid_reproduces_constant_flow_run() {
    let s = preset("simulation-1").unwrap();
    let mut g = s.clone();
    g.model_flow = ModelFlow::Gridded(uniform_grid(0.15, 0.03, 60_000.0));
    let (a, b) = (simulate(&s).unwrap(), simulate(&g).unwrap());
    let last = a.len() - 1;
    assert!((a.real_m[last] - b.real_m[last]).norm() < 1e-9);
    assert!((a.err_lin_m[100].unwrap() - b.err_lin_m[100].unwrap()).norm() < 1e-9);
    assert!(b.closed_form.is_none(), "gridded flows get no closed form");
}

#[test]
fn bilinear_is_exact_for_bilinear_fields() {
    let f = |x: f64, y: f64, t: f64| (0.1 + 2e-6 * x - 1e-6 * y + 1e-11 * x * y + 1e-7 * t, -0.05 + 3e-6 * y);
    let xs = vec![-10_000.0, -2_000.0, 7_000.0];
    let ys = vec![-5_000.0, 4_000.0];
    let ts = vec![0.0, 10_000.0];
    let grid = |c: usize| -> Vec<Vec<Vec<f64>>> {
        ts.iter()
            .map(|&t| {
                ys.iter()
                    .map(|&y| {
                        xs.iter()
                            .map(|&x| if c == 0 { f(x, y, t).0 } else { f(x, y, t).1 })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    };
    let (u, v) = (grid(0), grid(1));
    let g = GriddedFlow {
        x_m: xs,
        y_m: ys,
        t_s: ts,
        u,
        v,
        outside: OutsidePolicy::Error,
        land: None,
    };
    for (x, y, t) in [
        (-9_000.0, -4_000.0, 0.0),
        (1_234.0, 3_999.0, 5_000.0),
        (6_999.0, 0.0, 10_000.0),
    ] {
        let s = g.sample(Vec2::new(x, y), t);
        let want = f(x, y, t);
        assert!((s.velocity - Vec2::new(want.0, want.1)).norm() < 1e-12, "{x},{y},{t}");
        assert!((s.jacobian[(0, 0)] - (2e-6 + 1e-11 * y)).abs() < 1e-15);
        assert!((s.jacobian[(0, 1)] - (-1e-6 + 1e-11 * x)).abs() < 1e-15);
        assert!(!s.outside_domain);
    }
}

#[test]
fn csv_layout_equals_json_layout() {
    let g = uniform_grid(0.15, 0.03, 60_000.0);
    let mut text = String::from("t_s,x_m,y_m,u,v\n");
    for (iy, y) in g.y_m.iter().enumerate().rev() {
        for (ix, x) in g.x_m.iter().enumerate() {
            text += &format!("0,{x},{y},{},{}\n", g.u[0][iy][ix], g.v[0][iy][ix]);
        }
    }
    assert_eq!(GriddedFlow::from_csv(&text, "grid.csv").unwrap(), g);
}

#[test]
fn malformed_grid_csv_names_the_line() {
    let cases = [
        ("t_s,x_m,y_m,u\n0,0,0,1\n", 1, "missing column \"v\""),
        ("t_s,x_m,y_m,u,v\n0,0,0,1,1\n0,1,0,abc,1\n", 3, "not a finite number"),
        (
            "t_s,x_m,y_m,u,v\n0,0,0,1,1\n0,1,0,1,1\n0,0,1,1,1\n0,1,1,1,1\n0,1,1,2,2\n",
            0,
            "full grid",
        ),
        (
            "t_s,x_m,y_m,u,v\n0,0,0,1,1\n0,1,0,1,1\n0,0,1,1,1\n0,0,1,2,2\n",
            5,
            "duplicate node",
        ),
    ];
    for (text, line, what) in cases {
        match GriddedFlow::from_csv(text, "grid.csv") {
            Err(EngineError::Input { line: l, message, .. }) => {
                assert_eq!(l, line, "{message}");
                assert!(message.contains(what), "{message}");
            }
            other => panic!("expected an input error, got {other:?}"),
        }
    }
}

fn grid_over(x: [f64; 2], y: [f64; 2], outside: OutsidePolicy) -> GriddedFlow {
    let slice = vec![vec![0.15, 0.15], vec![0.15, 0.15]];
    let slice_v = vec![vec![0.03, 0.03], vec![0.03, 0.03]];
    GriddedFlow {
        x_m: x.to_vec(),
        y_m: y.to_vec(),
        t_s: vec![0.0],
        u: vec![slice],
        v: vec![slice_v],
        outside,
        land: None,
    }
}

#[test]
fn leaving_the_domain_errors_or_clamps_with_flags() {
    // The grid covers the start, not the goal: the vehicles must leave it.
    let mut s = preset("simulation-1").unwrap();
    s.model_flow = ModelFlow::Gridded(grid_over([-25_000.0, -10_000.0], [0.0, 15_000.0], OutsidePolicy::Error));
    match simulate(&s) {
        Err(EngineError::OutsideDomain { vehicle, t_s, x_m, .. }) => {
            assert!(vehicle == "real" || vehicle == "virtual");
            assert!(t_s > 0.0 && x_m > -10_000.0, "left at t={t_s}, x={x_m}");
        }
        Err(e) => panic!("expected OutsideDomain, got {e}"),
        Ok(_) => panic!("expected OutsideDomain, got a run"),
    }
    s.model_flow = ModelFlow::Gridded(grid_over([-25_000.0, -10_000.0], [0.0, 15_000.0], OutsidePolicy::Clamp));
    let run = simulate(&s).unwrap();
    assert!(!run.outside_domain[0] && run.outside_domain[run.len() - 1]);
    assert!(run.real_m.iter().all(|p| p.iter().all(|x| x.is_finite())));
}
