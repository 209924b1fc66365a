//! The transect preset's description, checked: the relative gap
//! `|e_obs − e_lin| / |e_obs|` between the observed and the linearized error
//! after each of its goal switches (not only the first), with its bias (1/16
//! of the paper's) and with a quarter of the paper's.

use clpt_engine::flows::bias::Bias;
use clpt_engine::presets::{self, PAPER_BIAS_M_S, TRANSECT_BIAS_DIVISOR};
use clpt_engine::simulation::simulate::{Run, simulate};

/// For each switch `i`: the largest relative gap from an hour after both
/// gliders have made switch `i` until either makes switch `i + 1` (or the end).
fn gaps_after_switches(run: &Run, duration_s: f64) -> Vec<f64> {
    let (v, r) = (&run.switches_virtual_s, &run.switches_real_s);
    assert_eq!(v.len(), r.len(), "both gliders switch as often: {v:?} {r:?}");
    (0..v.len())
        .map(|i| {
            let from = v[i].max(r[i]) + 3600.0;
            let to = match (v.get(i + 1), r.get(i + 1)) {
                (Some(a), Some(b)) => a.min(*b),
                _ => duration_s,
            };
            assert!(to > from + 3600.0, "switch {i}: a window of at least an hour");
            (0..run.len())
                .filter(|&k| (from..=to).contains(&run.times_s[k]))
                .map(|k| {
                    let obs = run.err_obs(k);
                    let lin = run.err_lin_m[k].expect("linearized error on a transect");
                    (obs - lin).norm() / obs.norm()
                })
                .fold(0.0, f64::max)
        })
        .collect()
}

fn transect_with_divisor(div: f64) -> (Run, f64) {
    let mut s = presets::preset("transect").unwrap();
    s.bias = Bias::Constant {
        velocity: [PAPER_BIAS_M_S[0] / div, PAPER_BIAS_M_S[1] / div],
    };
    (simulate(&s).unwrap(), s.duration_s)
}

#[test]
fn preset_bias_keeps_the_linearization_within_ten_percent_after_every_switch() {
    let s = presets::preset("transect").unwrap();
    let f = PAPER_BIAS_M_S.map(|c| c / TRANSECT_BIAS_DIVISOR);
    assert_eq!(
        s.bias,
        Bias::Constant { velocity: f },
        "the preset uses 1/16 of the paper's bias"
    );
    let run = simulate(&s).unwrap();
    let gaps = gaps_after_switches(&run, s.duration_s);
    assert_eq!(gaps.len(), 3, "three switches in 48 h");
    for (i, g) in gaps.iter().enumerate() {
        assert!(*g < 0.10, "after switch {}: gap {:.3}", i + 1, g);
    }
    // docs/scenario.md's three figures, each to its printed digit: 9.2 %, 8.0 % and 6.0 %.
    for (i, (g, want)) in gaps.iter().zip([9.2, 8.0, 6.0]).enumerate() {
        assert!(
            (g * 100.0 - want).abs() <= 0.05,
            "after switch {}: gap {:.2} % (docs/scenario.md: {want} %)",
            i + 1,
            g * 100.0
        );
    }
    // "arrives up to 0.9 h early".
    let early = run
        .switches_virtual_s
        .iter()
        .zip(&run.switches_real_s)
        .map(|(v, r)| (v - r) / 3600.0)
        .fold(0.0, f64::max);
    assert!((0.85..0.95).contains(&early), "real glider {early:.2} h early");
}

#[test]
fn a_quarter_of_the_paper_bias_leaves_39_percent_off() {
    let (run, d) = transect_with_divisor(4.0);
    let gaps = gaps_after_switches(&run, d);
    let worst = gaps.iter().copied().fold(0.0, f64::max);
    assert!(
        (0.385..0.395).contains(&worst),
        "largest gap {worst:.4} (gaps {gaps:?})"
    );
    let early = (run.switches_virtual_s[1] - run.switches_real_s[1]) / 3600.0;
    assert!(
        (2.85..2.95).contains(&early),
        "real glider {early:.2} h early at the second switch"
    );
}
