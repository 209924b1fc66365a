//! Gridded flows with land, scenarios that reference NetCDF files (resolved
//! outside the engine into `Resources`), and a spatially varying bias
//! (truth − model).

use clpt_engine::base::geom::Vec2;
use clpt_engine::flows::flow::{GriddedFlow, ModelFlow, OutsidePolicy};
use clpt_engine::simulation::simulate::simulate_prepared;
use clpt_engine::{Bias, BiasField, NetcdfSource, Resources, Scenario};

fn grid(u: f64, v: f64, land: Option<Vec<Vec<bool>>>) -> GriddedFlow {
    let x_m: Vec<f64> = (0..6).map(|i| -50_000.0 + 20_000.0 * i as f64).collect();
    let y_m: Vec<f64> = (0..5).map(|j| -40_000.0 + 20_000.0 * j as f64).collect();
    let slice = |c: f64| vec![vec![c; 6]; 5];
    GriddedFlow {
        x_m,
        y_m,
        t_s: vec![0.0],
        u: vec![slice(u)],
        v: vec![slice(v)],
        outside: OutsidePolicy::Error,
        land,
    }
}

fn source(path: &str) -> NetcdfSource {
    NetcdfSource {
        path: path.into(),
        layer: "surface".into(),
        u: None,
        v: None,
        start_time: None,
        outside: OutsidePolicy::Error,
    }
}

const SCENARIO: &str = r#"{"speed": 0.3, "start": [-20000, -10000], "goal": [10000, 5000],
  "origin": {"lat_deg": 33.3, "lon_deg": -78.6},
  "model_flow": {"kind": "netcdf", "path": "model.nc", "layer": "surface"},
  "bias": {"kind": "constant", "velocity": [0.02, -0.01]},
  "duration_s": 36000, "dt_s": 30}"#;

#[test]
fn land_mask_shape_is_checked_and_land_is_nearest_node() {
    let mut land = vec![vec![false; 6]; 5];
    land[4][0] = true;
    land[3][0] = true;
    let g = grid(0.1, 0.0, Some(land.clone()));
    let f = ModelFlow::Gridded(g).field("model_flow", 3600.0).unwrap();
    // Node (x −50 km, y 40 km) is land; the coast is halfway to the next node.
    assert!(f.is_land(Vec2::new(-50_000.0, 40_000.0)));
    assert!(f.is_land(Vec2::new(-40_001.0, 29_999.0)));
    assert!(!f.is_land(Vec2::new(-39_999.0, 30_000.0)));
    assert!(!f.is_land(Vec2::new(-50_000.0, 9_999.0)));
    // Land nodes carry zero velocity: halfway between a land and a water node the
    // bilinear value is half the water's, finite, and its Jacobian is the slope.
    let s = f.sample(Vec2::new(-40_000.0, 40_000.0), 0.0);
    assert!((s.velocity.x - 0.05).abs() < 1e-12, "{:?}", s.velocity);
    assert!((s.jacobian[(0, 0)] - 0.1 / 20_000.0).abs() < 1e-15);
    // Wrong shapes are refused, naming the field.
    let mut bad = land.clone();
    bad.pop();
    let e = ModelFlow::Gridded(grid(0.1, 0.0, Some(bad)))
        .field("model_flow", 3600.0)
        .unwrap_err();
    assert_eq!(e.field(), "model_flow.land");
    let mut bad = land;
    bad[2].push(true);
    let e = ModelFlow::Gridded(grid(0.1, 0.0, Some(bad)))
        .field("model_flow", 3600.0)
        .unwrap_err();
    assert_eq!(e.field(), "model_flow.land[2]");
    // A grid without land has none anywhere.
    let f = ModelFlow::Gridded(grid(0.1, 0.0, None))
        .field("model_flow", 3600.0)
        .unwrap();
    assert!(!f.is_land(Vec2::new(-50_000.0, 40_000.0)));
}

#[test]
fn netcdf_references_need_their_files_loaded() {
    let s = Scenario::from_json(SCENARIO).expect("parses without the file");
    let e = s.prepare().unwrap_err();
    assert_eq!(e.field(), "model_flow");
    assert!(e.to_string().contains("must be loaded"), "{e}");
    let mut res = Resources::default();
    res.flows.insert(source("model.nc"), grid(0.1, 0.05, None));
    let p = s.prepare_with(&res).unwrap();
    let run = simulate_prepared(&p).unwrap();
    // The same grid given inline runs identically.
    let mut inline = s.clone();
    inline.model_flow = ModelFlow::Gridded(grid(0.1, 0.05, None));
    let p2 = inline.prepare().unwrap();
    assert_eq!(run, simulate_prepared(&p2).unwrap());
    // The loaded grid is validated like an inline one.
    res.flows.insert(source("model.nc"), grid(12.0, 0.0, None));
    assert!(s.prepare_with(&res).unwrap_err().field().starts_with("model_flow.u"));
}

#[test]
fn netcdf_fields_are_checked_without_the_file() {
    for (patch, field) in [
        (r#""path": """#, "model_flow.path"),
        (r#""path": "m.nc", "layer": "bottom""#, "model_flow.layer"),
        (r#""path": "m.nc", "layer": "depth:-5""#, "model_flow.layer"),
        (r#""path": "m.nc", "u": "uo""#, "model_flow.v"),
        (r#""path": "m.nc", "v": "vo""#, "model_flow.u"),
    ] {
        let text = SCENARIO.replace(r#""path": "model.nc", "layer": "surface""#, patch);
        let e = Scenario::from_json(&text).unwrap_err();
        assert_eq!(e.field(), field, "{patch}: {e}");
    }
    let unknown = SCENARIO.replace(r#""layer": "surface""#, r#""layer": "surface", "colour": 1"#);
    assert!(Scenario::from_json(&unknown).is_err());
    // Round trip of the reference.
    let s = Scenario::from_json(SCENARIO).unwrap();
    assert_eq!(Scenario::from_json(&s.to_json_pretty()).unwrap(), s);
}

#[test]
fn a_uniform_truth_minus_model_equals_the_constant_bias() {
    // Truth grid = model + (0.02, −0.01) everywhere: f(p, t) is that constant,
    // so the run equals the constant-bias run, except that the closed form,
    // which needs a bias known to be constant, is not offered.
    let text = SCENARIO.replace(
        r#""bias": {"kind": "constant", "velocity": [0.02, -0.01]}"#,
        r#""bias": {"kind": "netcdf", "path": "truth.nc"}"#,
    );
    let s = Scenario::from_json(&text).unwrap();
    let mut res = Resources::default();
    res.flows.insert(source("model.nc"), grid(0.1, 0.05, None));
    res.flows.insert(source("truth.nc"), grid(0.12, 0.04, None));
    let p = s.prepare_with(&res).unwrap();
    assert!(matches!(p.bias, BiasField::Truth { .. }));
    assert_eq!(p.bias.as_constant(), None);
    let f = p.bias.velocity(Vec2::new(1234.0, -567.0), 100.0);
    assert!((f - Vec2::new(0.02, -0.01)).norm() < 1e-15);
    let run = simulate_prepared(&p).unwrap();
    assert!(run.closed_form.is_none() && run.err_analytic_m.iter().all(Option::is_none));
    let mut constant = Scenario::from_json(SCENARIO).unwrap();
    constant.bias = Bias::Constant {
        velocity: [0.02, -0.01],
    };
    let rc = simulate_prepared(&constant.prepare_with(&res).unwrap()).unwrap();
    for k in 0..run.len() {
        assert!((run.real_m[k] - rc.real_m[k]).norm() < 1e-8);
        assert!((run.err_lin_m[k].unwrap() - rc.err_lin_m[k].unwrap()).norm() < 1e-8);
    }
}

#[test]
fn a_sheared_truth_is_sampled_where_each_vehicle_is() {
    // Truth − model grows eastward: f = (0, 1e-6 · x) m/s. The linearized error
    // integrates f along the virtual path; the observed error sees f along
    // the real one; for this small shear they agree to second order.
    let text = SCENARIO.replace(
        r#""bias": {"kind": "constant", "velocity": [0.02, -0.01]}"#,
        r#""bias": {"kind": "netcdf", "path": "truth.nc"}"#,
    );
    let s = Scenario::from_json(&text).unwrap();
    let model = grid(0.1, 0.05, None);
    let mut truth = grid(0.1, 0.05, None);
    for row in &mut truth.v[0] {
        for (i, val) in row.iter_mut().enumerate() {
            *val = 0.05 + 1e-6 * (-50_000.0 + 20_000.0 * i as f64);
        }
    }
    let mut res = Resources::default();
    res.flows.insert(source("model.nc"), model);
    res.flows.insert(source("truth.nc"), truth);
    let p = s.prepare_with(&res).unwrap();
    for x in [-30_000.0, 0.0, 25_000.0] {
        assert!((p.bias.velocity(Vec2::new(x, 0.0), 0.0) - Vec2::new(0.0, 1e-6 * x)).norm() < 1e-15);
    }
    let run = simulate_prepared(&p).unwrap();
    let k = run.len() / 2;
    let (obs, lin) = (run.err_obs(k), run.err_lin_m[k].unwrap());
    assert!(obs.norm() > 50.0, "the shear must move the real vehicle: {obs:?}");
    assert!((obs - lin).norm() < 0.05 * obs.norm(), "obs {obs:?}, lin {lin:?}");
}
