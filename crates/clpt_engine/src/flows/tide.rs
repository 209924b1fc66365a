//! Tidal constituents and tidal ellipses (docs/model.md §5, issue's tidal form).
//!
//! One constituent contributes `R(θ) [a cos(ωt − φ), b sin(ωt − φ)]`: `a` the
//! semi-major axis (m/s), `b` the signed semi-minor axis (positive is
//! counter-clockwise rotation), `θ` the inclination of the major axis, `φ` the
//! phase, `ω` the angular speed. The phase is a plain lag referred to the
//! run's `t = 0`: there are no astronomical arguments or nodal factors, so
//! phases here are not comparable with published (Greenwich) tidal phases. At run time the same term is kept as cosine and
//! sine coefficient vectors, `C cos ωt + S sin ωt`, which is what a
//! least-squares fit estimates; [`Ellipse::coefficients`] and
//! [`Ellipse::from_coefficients`] convert between the two.

use crate::base::error::ScenarioError;
use crate::base::geom::{Vec2, rotation};
use serde::{Deserialize, Serialize};

/// Standard constituents: name and angular speed in degrees per hour.
pub const STANDARD_CONSTITUENTS: [(&str, f64); 12] = [
    ("M2", 28.984_104_2),
    ("S2", 30.0),
    ("N2", 28.439_729_5),
    ("K2", 30.082_137_3),
    ("K1", 15.041_068_6),
    ("O1", 13.943_035_6),
    ("P1", 14.958_931_4),
    ("Q1", 13.398_660_9),
    ("M4", 57.968_208_4),
    ("MS4", 58.984_104_2),
    ("M3", 43.476_156_3),
    ("M6", 86.952_312_7),
];

/// Angular speed (°/h) of a standard constituent, by name (case-insensitive).
pub fn speed_deg_per_h(name: &str) -> Option<f64> {
    STANDARD_CONSTITUENTS
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|&(_, s)| s)
}

/// Converts degrees per hour to radians per second.
pub fn rad_per_s_from_deg_per_h(deg_per_h: f64) -> f64 {
    deg_per_h.to_radians() / 3600.0
}

/// One tidal constituent as written in a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constituent {
    /// Name: one of [`STANDARD_CONSTITUENTS`], or any label when `period_h` is given.
    pub name: String,
    /// Semi-major axis, m/s (≥ 0).
    pub major: f64,
    /// Signed semi-minor axis, m/s (`|minor| ≤ major`; positive is counter-clockwise).
    pub minor: f64,
    /// Inclination of the major axis, degrees counter-clockwise from east.
    pub inclination_deg: f64,
    /// Phase lag, degrees, referred to the run's `t = 0` (no astronomical
    /// argument or nodal factor: not a Greenwich phase).
    pub phase_deg: f64,
    /// Period in hours; overrides the standard speed of `name` when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_h: Option<f64>,
}

impl Constituent {
    /// Angular speed, rad/s, or an error naming `field` when the name is unknown.
    pub fn omega_rad_s(&self, field: &str) -> Result<f64, ScenarioError> {
        if let Some(p) = self.period_h {
            crate::base::validate::CONSTITUENT_PERIOD.check(p, &format!("{field}.period_h"))?;
            return Ok(std::f64::consts::TAU / (p * 3600.0));
        }
        speed_deg_per_h(&self.name)
            .map(rad_per_s_from_deg_per_h)
            .ok_or_else(|| {
                ScenarioError::invalid(
                    format!("{field}.name"),
                    format!(
                        "unknown constituent {:?}; use one of {} or give period_h",
                        self.name,
                        STANDARD_CONSTITUENTS.map(|(n, _)| n).join(", ")
                    ),
                )
            })
    }

    /// Checks ranges; `field` is the JSON path of this constituent.
    pub fn validate(&self, field: &str) -> Result<(), ScenarioError> {
        self.omega_rad_s(field)?;
        for (name, v) in [
            ("major", self.major),
            ("minor", self.minor),
            ("inclination_deg", self.inclination_deg),
            ("phase_deg", self.phase_deg),
        ] {
            if !v.is_finite() {
                return Err(ScenarioError::invalid(
                    format!("{field}.{name}"),
                    "must be a finite number",
                ));
            }
        }
        crate::base::validate::CONSTITUENT_MAJOR.check(self.major, &format!("{field}.major"))?;
        if self.minor.abs() > self.major {
            return Err(ScenarioError::invalid(
                format!("{field}.minor"),
                format!("|minor| must not exceed major ({}), got {}", self.major, self.minor),
            ));
        }
        Ok(())
    }

    /// The ellipse parameters of this constituent.
    pub fn ellipse(&self) -> Ellipse {
        Ellipse {
            major: self.major,
            minor: self.minor,
            inclination_deg: self.inclination_deg,
            phase_deg: self.phase_deg,
        }
    }
}

/// Tidal ellipse parameters of one constituent (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Semi-major axis, m/s.
    pub major: f64,
    /// Signed semi-minor axis, m/s.
    pub minor: f64,
    /// Inclination, degrees.
    pub inclination_deg: f64,
    /// Phase lag, degrees, referred to `t = 0` (not a Greenwich phase).
    pub phase_deg: f64,
}

impl Ellipse {
    /// Cosine and sine coefficient vectors `(C, S)` with
    /// `R(θ)[a cos(ωt−φ), b sin(ωt−φ)] = C cos ωt + S sin ωt`.
    pub fn coefficients(&self) -> (Vec2, Vec2) {
        let (sp, cp) = self.phase_deg.to_radians().sin_cos();
        let r = rotation(self.inclination_deg.to_radians());
        let c = r * Vec2::new(self.major * cp, -self.minor * sp);
        let s = r * Vec2::new(self.major * sp, self.minor * cp);
        (c, s)
    }

    /// The ellipse of `C cos ωt + S sin ωt`, normalised to `major ≥ |minor|`,
    /// inclination in `[0, 180)` and phase in `[0, 360)`. For a circle
    /// (`|minor| = major`) the inclination is not defined by the motion and is
    /// reported as 0.
    pub fn from_coefficients(c: Vec2, s: Vec2) -> Self {
        // u + iv = W⁺ e^{iωt} + W⁻ e^{−iωt}
        let wp = ((c.x + s.y) * 0.5, (c.y - s.x) * 0.5);
        let wm = ((c.x - s.y) * 0.5, (c.y + s.x) * 0.5);
        let (ap, am) = (wp.0.hypot(wp.1), wm.0.hypot(wm.1));
        let major = ap + am;
        let minor = ap - am;
        let scale = major.max(f64::MIN_POSITIVE);
        let ep = wp.1.atan2(wp.0);
        let em = wm.1.atan2(wm.0);
        let (mut theta, mut phi) = if am <= 1e-12 * scale {
            (0.0, -ep)
        } else if ap <= 1e-12 * scale {
            (0.0, em)
        } else {
            ((ep + em) * 0.5, (em - ep) * 0.5)
        };
        // θ and θ+π describe the same ellipse with φ shifted by π.
        let pi = std::f64::consts::PI;
        theta = theta.rem_euclid(2.0 * pi);
        if theta >= pi {
            theta -= pi;
            phi += pi;
        }
        let mut inclination_deg = theta.to_degrees();
        if inclination_deg >= 180.0 {
            // θ just below π rounds to 180°: the same ellipse is (θ − 180°, φ + 180°).
            inclination_deg -= 180.0;
            phi += pi;
        }
        let mut phase_deg = phi.to_degrees().rem_euclid(360.0);
        if phase_deg >= 360.0 {
            phase_deg -= 360.0;
        }
        Self {
            major,
            minor,
            inclination_deg,
            phase_deg,
        }
    }
}

/// A sum of harmonic terms `Σ_k C_k cos ω_k t + S_k sin ω_k t` (m/s): the
/// run-time form of a list of constituents.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HarmonicSeries {
    /// Angular speeds, rad/s.
    pub omega_rad_s: Vec<f64>,
    /// Cosine coefficient of each term, m/s.
    pub cos_coef: Vec<Vec2>,
    /// Sine coefficient of each term, m/s.
    pub sin_coef: Vec<Vec2>,
}

impl HarmonicSeries {
    /// Builds the series of a list of constituents; `field` is their JSON path.
    pub fn from_constituents(list: &[Constituent], field: &str) -> Result<Self, ScenarioError> {
        let mut out = Self::default();
        for (k, c) in list.iter().enumerate() {
            let f = format!("{field}[{k}]");
            c.validate(&f)?;
            let (cc, ss) = c.ellipse().coefficients();
            out.omega_rad_s.push(c.omega_rad_s(&f)?);
            out.cos_coef.push(cc);
            out.sin_coef.push(ss);
        }
        Ok(out)
    }

    /// The value of the series at `t_s`, m/s.
    pub fn value(&self, t_s: f64) -> Vec2 {
        let mut v = Vec2::zeros();
        for k in 0..self.omega_rad_s.len() {
            let (s, c) = (self.omega_rad_s[k] * t_s).sin_cos();
            v += self.cos_coef[k] * c + self.sin_coef[k] * s;
        }
        v
    }

    /// An upper bound of `|value(t)|` over all t, m/s.
    pub fn amplitude_bound(&self) -> f64 {
        (0..self.omega_rad_s.len())
            .map(|k| self.cos_coef[k].norm().hypot(self.sin_coef[k].norm()))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_coefficient_round_trip() {
        let cases = [
            (0.12, 0.02, 30.0, 40.0),
            (0.12, -0.05, 150.0, 300.0),
            (0.3, 0.0, 0.0, 0.0),
            (0.2, 0.199, 95.0, 181.0),
            (0.05, -0.01, 179.5, 359.0),
            (0.03, 0.01, 0.0, 28.647_889_756_541_16),
            (0.03, 0.01, 1e-14, 100.0),
        ];
        for (a, b, th, ph) in cases {
            let e = Ellipse {
                major: a,
                minor: b,
                inclination_deg: th,
                phase_deg: ph,
            };
            let (c, s) = e.coefficients();
            let back = Ellipse::from_coefficients(c, s);
            assert!((back.major - a).abs() < 1e-12, "{back:?}");
            assert!((back.minor - b).abs() < 1e-12, "{back:?}");
            assert!((back.inclination_deg - th).abs() < 1e-9, "{back:?}");
            assert!((back.phase_deg - ph).abs() < 1e-9, "{back:?}");
        }
    }

    #[test]
    fn coefficients_reproduce_the_ellipse_formula() {
        let e = Ellipse {
            major: 0.12,
            minor: 0.02,
            inclination_deg: 30.0,
            phase_deg: 40.0,
        };
        let (c, s) = e.coefficients();
        let w = 1.4e-4;
        for i in 0..50 {
            let t = i as f64 * 997.0;
            let psi = w * t - 40f64.to_radians();
            let direct = rotation(30f64.to_radians()) * Vec2::new(0.12 * psi.cos(), 0.02 * psi.sin());
            let series = c * (w * t).cos() + s * (w * t).sin();
            assert!((direct - series).norm() < 1e-14);
        }
    }

    #[test]
    fn equivalent_ellipse_normalises_inclination() {
        // θ + 180°, φ + 180° is the same motion: it must come back in [0, 180).
        let e = Ellipse {
            major: 0.1,
            minor: 0.03,
            inclination_deg: 200.0,
            phase_deg: 10.0,
        };
        let (c, s) = e.coefficients();
        let back = Ellipse::from_coefficients(c, s);
        assert!((back.inclination_deg - 20.0).abs() < 1e-9);
        assert!((back.phase_deg - 190.0).abs() < 1e-9);
    }

    #[test]
    fn unknown_constituent_names_field() {
        let c = Constituent {
            name: "X9".into(),
            major: 0.1,
            minor: 0.0,
            inclination_deg: 0.0,
            phase_deg: 0.0,
            period_h: None,
        };
        let e = c.validate("model_flow.constituents[0]").unwrap_err();
        assert_eq!(e.field(), "model_flow.constituents[0].name");
    }
}
