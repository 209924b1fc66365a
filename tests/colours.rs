//! Colour vision deficiencies: the colours drawn together stay apart for a
//! viewer with protanopia, deuteranopia or tritanopia, and the map's colour
//! ramp keeps its order. Each deficiency is simulated with the matrices of
//! Machado, Oliveira & Fernandes (2009, severity 1.0) on linear sRGB; colours
//! are compared as CIELAB ΔE*76 (D65).

use clpt_lab::ui::theme;
use egui::Color32;

/// ΔE*76 at least this far apart: distinct at a glance for thin lines and markers.
const MIN_DELTA_E: f64 = 20.0;

const DEFICIENCIES: [(&str, [[f64; 3]; 3]); 4] = [
    ("normal vision", [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
    (
        "protanopia",
        [
            [0.152286, 1.052583, -0.204868],
            [0.114503, 0.786281, 0.099216],
            [-0.003882, -0.048116, 1.051998],
        ],
    ),
    (
        "deuteranopia",
        [
            [0.367322, 0.860646, -0.227968],
            [0.280085, 0.672501, 0.047413],
            [-0.011820, 0.042940, 0.968881],
        ],
    ),
    (
        "tritanopia",
        [
            [1.255528, -0.076749, -0.178779],
            [-0.078411, 0.930809, 0.147602],
            [0.004733, 0.691367, 0.303900],
        ],
    ),
];

fn linear(c: Color32) -> [f64; 3] {
    let f = |v: u8| {
        let v = v as f64 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c.r()), f(c.g()), f(c.b())]
}

/// CIELAB of a colour as seen with the deficiency `m`.
fn lab_seen(c: Color32, m: &[[f64; 3]; 3]) -> [f64; 3] {
    let l = linear(c);
    let s: Vec<f64> = m
        .iter()
        .map(|row| (row[0] * l[0] + row[1] * l[1] + row[2] * l[2]).clamp(0.0, 1.0))
        .collect();
    let xyz = [
        0.4124 * s[0] + 0.3576 * s[1] + 0.1805 * s[2],
        0.2126 * s[0] + 0.7152 * s[1] + 0.0722 * s[2],
        0.0193 * s[0] + 0.1192 * s[1] + 0.9505 * s[2],
    ];
    let white = [0.95047, 1.0, 1.08883];
    let f = |t: f64| {
        let d: f64 = 6.0 / 29.0;
        if t > d.powi(3) {
            t.cbrt()
        } else {
            t / (3.0 * d * d) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(xyz[0] / white[0]), f(xyz[1] / white[1]), f(xyz[2] / white[2]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

fn delta_e(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn check_apart(view: &str, colours: &[(&str, Color32)]) -> f64 {
    let mut worst = f64::INFINITY;
    for (deficiency, m) in &DEFICIENCIES {
        for (i, (na, a)) in colours.iter().enumerate() {
            for (nb, b) in &colours[i + 1..] {
                let d = delta_e(lab_seen(*a, m), lab_seen(*b, m));
                worst = worst.min(d);
                assert!(
                    d >= MIN_DELTA_E,
                    "{view}, {deficiency}: {na} and {nb} are ΔE {d:.1} apart (at least {MIN_DELTA_E})"
                );
            }
        }
    }
    worst
}

#[test]
fn the_colours_drawn_together_stay_apart_with_each_deficiency() {
    // The map: virtual and real tracks, the prediction and its 2σ ellipse, the goal.
    let map = check_apart(
        "map",
        &[
            ("virtual", theme::VIRTUAL),
            ("real", theme::REAL),
            ("predicted and the ellipse", theme::PREDICTED),
            ("goal", theme::GOAL),
        ],
    );
    // The error plot: observed, linearized, closed form, the time cursor, arrival.
    let plot = check_apart(
        "error plot",
        &[
            ("observed", theme::REAL),
            ("linearized", theme::PREDICTED),
            ("closed form", theme::ANALYTIC),
            ("now", theme::NOW),
            ("goal", theme::GOAL),
        ],
    );
    println!("smallest ΔE*76 over the deficiencies: map {map:.1}, error plot {plot:.1}");
}

#[test]
fn the_map_ramp_keeps_its_order_with_each_deficiency() {
    // A value's colour must read as more or less by its lightness alone: L* rises along the ramp.
    for (deficiency, m) in &DEFICIENCIES {
        let lightness: Vec<f64> = (0..=50)
            .map(|i| lab_seen(clpt_lab::ui::predict::colour(i as f64 / 50.0), m)[0])
            .collect();
        for w in lightness.windows(2) {
            assert!(w[1] > w[0], "{deficiency}: L* {:.2} then {:.2}", w[0], w[1]);
        }
        assert!(
            lightness[50] - lightness[0] > 50.0,
            "{deficiency}: the ramp spans L* {lightness:?}"
        );
    }
}
