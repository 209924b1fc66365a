//! Scenario links: round trips (property test), compactness, and every
//! malformed or old form refused with a message.

use clpt_engine::export::share::{ShareError, fragment_from_scenario, scenario_from_fragment};
use clpt_engine::presets::{PresetId, preset};
use clpt_engine::{Bias, ModelFlow};
use proptest::prelude::*;

#[test]
fn presets_round_trip_and_are_compact() {
    for id in PresetId::ALL {
        let (name, s) = (id.name(), id.scenario());
        let f = fragment_from_scenario(&s);
        assert!(f.starts_with("s1."), "{f}");
        assert!(
            f.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_' || b == b'.'),
            "URL-safe: {f}"
        );
        assert_eq!(scenario_from_fragment(&format!("#{f}")).unwrap(), s, "{name}");
        // Compact: the base64 of the compact JSON, no more.
        let json_len = serde_json::to_string(&s).unwrap().len();
        assert!(
            f.len() <= 3 + json_len.div_ceil(3) * 4,
            "{name}: fragment {} vs JSON {json_len} bytes",
            f.len()
        );
    }
}

#[test]
fn malformed_and_old_fragments_are_refused() {
    let good = fragment_from_scenario(&preset("simulation-1").unwrap());
    assert_eq!(scenario_from_fragment(""), Err(ShareError::Missing));
    assert_eq!(scenario_from_fragment("#dev"), Err(ShareError::Missing));
    assert!(matches!(scenario_from_fragment("s0.AAAA"), Err(ShareError::Version { found }) if found == "s0"));
    assert!(matches!(
        scenario_from_fragment("s2.AAAA"),
        Err(ShareError::Version { .. })
    ));
    assert!(matches!(scenario_from_fragment("s1.!!!"), Err(ShareError::Encoding(_))));
    let cut = &good[..good.len() / 2];
    assert!(
        matches!(
            scenario_from_fragment(cut),
            Err(ShareError::Encoding(_) | ShareError::Scenario(_))
        ),
        "a truncated link"
    );
    // Valid encoding of JSON that is not a valid scenario: the field is named.
    let mut bad = preset("simulation-1").unwrap();
    bad.speed = -1.0;
    let f = format!("s1.{}", {
        use base64::Engine as _;
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(serde_json::to_vec(&bad).unwrap())
    });
    let e = scenario_from_fragment(&f).unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
    for err in [
        ShareError::Missing,
        ShareError::Version { found: "s0".into() },
        ShareError::Encoding("x".into()),
    ] {
        assert!(!err.to_string().is_empty());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_scenarios_round_trip(
        speed in 0.05f64..2.0,
        sx in -50_000.0f64..50_000.0, sy in -50_000.0f64..50_000.0,
        fu in -0.3f64..0.3, fv in -0.3f64..0.3, bu in -0.2f64..0.2, bv in -0.2f64..0.2,
        hours in 1.0f64..72.0, tidal in any::<bool>(), gm in any::<bool>(),
    ) {
        prop_assume!(sx.hypot(sy) > 500.0);
        let mut s = preset(if tidal { "simulation-2" } else { "simulation-1" }).unwrap();
        s.speed = speed;
        s.start = [sx, sy];
        s.duration_s = hours * 3600.0;
        match &mut s.model_flow {
            ModelFlow::Constant { velocity } => *velocity = [fu, fv],
            ModelFlow::Tidal { mean, .. } => *mean = [fu, fv],
            ModelFlow::Gridded(_) | ModelFlow::Netcdf(_) => {}
        }
        s.bias = if gm { Bias::GaussMarkov { mean: [bu, bv], std_m_s: 0.01, tau_s: 3600.0, seed: 9 } } else { Bias::Constant { velocity: [bu, bv] } };
        let back = scenario_from_fragment(&fragment_from_scenario(&s)).unwrap();
        prop_assert_eq!(back, s);
    }
}
