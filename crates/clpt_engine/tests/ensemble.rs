//! The structure-of-arrays ensemble against the single-vehicle integrator of
//! `simulate` (an independent, nalgebra-based RK4 of the same definition).

use clpt_engine::base::geom::Vec2;
use clpt_engine::fleet::ensemble::{self, Simd, benchmark};
use clpt_engine::flows::bias::BiasField;
use clpt_engine::scenario::Prepared;
use clpt_engine::simulation::simulate::simulate_prepared;
use clpt_engine::{StationKeeping, presets};

/// Final position of one benchmark vehicle by the clear single-vehicle path.
fn reference_final(start: Vec2, bias: Vec2, steps: usize) -> Vec2 {
    let mut controller = StationKeeping::new(0.24, Vec2::zeros());
    controller.max_cross_fraction = 0.999;
    let prepared = Prepared {
        controller,
        start_m: start,
        transect_end_m: None,
        flow: benchmark::model_flow().field("model_flow", 86_400.0).unwrap(),
        bias: BiasField::Constant(bias),
        times_s: (0..=steps).map(|k| k as f64 * benchmark::DT_S).collect(),
        arrival_radius_m: 200.0,
        surfacings: None,
        gps_noise_m: 0.0,
        gps_seed: 1,
        real_steering: Default::default(),
        land: None,
    };
    *simulate_prepared(&prepared).unwrap().real_m.last().unwrap()
}

/// The instruction sets this machine must have (`CLPT_EXPECT_SIMD`, a comma
/// list such as `avx2`; `scripts/test-all.sh` expects AVX2 on x86_64): a path
/// missing where it is expected fails instead of being skipped.
fn expected_simd() -> Vec<String> {
    std::env::var("CLPT_EXPECT_SIMD")
        .unwrap_or_default()
        .split(',')
        .map(|s| s.trim().to_ascii_lowercase())
        .filter(|s| !s.is_empty())
        .collect()
}

#[test]
fn expected_instruction_sets_are_present() {
    for name in expected_simd() {
        let simd = [Simd::Scalar, Simd::Baseline, Simd::Avx2, Simd::Avx512]
            .into_iter()
            .find(|s| s.name() == name)
            .unwrap_or_else(|| panic!("CLPT_EXPECT_SIMD names {name:?}, not one of scalar, baseline, avx2, avx512"));
        assert!(
            simd.is_supported(),
            "the {name} kernel is expected on this machine but not supported"
        );
    }
}

#[test]
fn ensemble_matches_single_vehicle_integrator() {
    // 64 vehicles fill whole vectors; 261 is one chunk (256) plus 5, a multiple of no lane width.
    for n in [64, 261] {
        check_against_reference(n);
    }
}

fn check_against_reference(n: usize) {
    let params = benchmark::params();
    let table = ensemble::stage_table(&benchmark::series(), params.dt_s, params.steps);
    let init = benchmark::initial_state(n, 2026);
    let reference: Vec<Vec2> = (0..n)
        .map(|i| {
            reference_final(
                Vec2::new(init.x[i], init.y[i]),
                Vec2::new(init.bias_x[i], init.bias_y[i]),
                params.steps,
            )
        })
        .collect();
    for simd in [Simd::Scalar, Simd::Baseline, Simd::Avx2, Simd::Avx512] {
        if !simd.is_supported() {
            eprintln!("{} kernel not supported here: not compared", simd.name());
            continue;
        }
        let mut state = init.clone();
        ensemble::integrate_with(simd, &params, &table, &mut state);
        let mut arrived = 0;
        for (i, r) in reference.iter().enumerate() {
            let got = Vec2::new(state.x[i], state.y[i]);
            assert!((got - r).norm() < 1e-6, "{simd:?} vehicle {i}: {got} vs {r}");
            arrived += usize::from(got.norm() <= 200.0);
        }
        // Some arrive within 24 h, some do not: both branches of the stop rule run.
        assert!(arrived > 0 && arrived < n, "arrived {arrived} of {n}");
    }
}

#[cfg(feature = "parallel")]
#[test]
fn parallel_equals_serial() {
    let params = benchmark::params();
    let table = ensemble::stage_table(&benchmark::series(), params.dt_s, params.steps);
    let init = benchmark::initial_state(1000, 9);
    let (mut a, mut b) = (init.clone(), init);
    ensemble::integrate(&params, &table, &mut a);
    ensemble::integrate_parallel(&params, &table, &mut b);
    assert_eq!(a, b);
}

#[test]
fn ensemble_handles_constant_flow_scenarios() {
    // A preset's constant flow through the generic flow-parts path.
    let s = presets::preset("simulation-1").unwrap();
    let p = s.prepare().unwrap();
    let (mean, grad, series) = ensemble::flow_parts(&p.flow).unwrap();
    let steps = 600;
    let params = ensemble::EnsembleParams {
        goal: s.goal,
        speed_m_s: s.speed,
        max_cross_fraction: 1.0,
        arrival_radius_m: s.arrival_radius_m,
        mean,
        gradient_per_m: grad,
        dt_s: s.dt_s,
        steps,
    };
    let table = ensemble::stage_table(&series, s.dt_s, steps);
    let mut st = ensemble::EnsembleState {
        x: vec![s.start[0]],
        y: vec![s.start[1]],
        bias_x: vec![-0.0764],
        bias_y: vec![-0.0083],
    };
    ensemble::integrate(&params, &table, &mut st);
    let mut short = s.clone();
    short.duration_s = steps as f64 * s.dt_s;
    let run = clpt_engine::simulate(&short).unwrap();
    let want = run.real_m.last().unwrap();
    assert!((Vec2::new(st.x[0], st.y[0]) - want).norm() < 1e-6);
}

#[test]
fn active_kernel_names_the_detected_set() {
    let simd = Simd::detect();
    assert!(simd.is_supported());
    let text = ensemble::active_kernel();
    assert!(
        text.starts_with(simd.name()),
        "{text} does not start with {}",
        simd.name()
    );
    assert!(text.contains("lanes") || text.contains("scalar"), "{text}");
}
