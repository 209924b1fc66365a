//! The allowed range of every number a scenario holds, and the checks that
//! use them: one source of truth for the engine's validation and for the
//! app's form (which shows the same ranges and refuses with the same words).

use crate::base::error::ScenarioError;
use crate::base::geom::{Vec2, vec2};

/// An allowed interval with its unit; the lower end may be open.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub min: f64,
    /// Upper end (always included).
    pub max: f64,
    /// True when `min` itself is not allowed.
    pub min_open: bool,
    /// Unit of both ends, e.g. `"m/s"` (empty for pure numbers).
    pub unit: &'static str,
}

impl Range {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            max,
            min_open: false,
            unit,
        }
    }

    /// `(min, max]`.
    pub const fn open_min(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            max,
            min_open: true,
            unit,
        }
    }

    /// True for a finite `v` inside the range.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v <= self.max && if self.min_open { v > self.min } else { v >= self.min }
    }

    /// The range as text, e.g. `(0, 10] m/s`.
    pub fn describe(&self) -> String {
        let open = if self.min_open { "(" } else { "[" };
        let text = format!("{open}{}, {}]", fmt_number(self.min), fmt_number(self.max));
        if self.unit.is_empty() {
            text
        } else {
            format!("{text} {}", self.unit)
        }
    }

    /// The same range in another unit: both ends divided by `per_unit`
    /// (e.g. seconds shown as hours: `per_unit = 3600`).
    pub const fn scaled(&self, per_unit: f64, unit: &'static str) -> Self {
        Self {
            min: self.min / per_unit,
            max: self.max / per_unit,
            min_open: self.min_open,
            unit,
        }
    }

    /// `Ok(v)` inside the range; otherwise an error naming `field`, the range and `v`.
    pub fn check(&self, v: f64, field: &str) -> Result<f64, ScenarioError> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(ScenarioError::invalid(
                field,
                format!("must be in {}, got {v}", self.describe()),
            ))
        }
    }
}

/// Shortest readable text for a number (no trailing zeros; exponent form for
/// very large or small magnitudes).
pub fn fmt_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-4..1e7).contains(&a) {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:e}")
    }
}

/// Through-water speed of the glider.
pub const SPEED: Range = Range::open_min(0.0, 10.0, "m/s");
/// Largest |coordinate| of the start, the goal and a transect end, m.
pub const MAX_COORD_M: f64 = 1.0e7;
/// Each coordinate of the start, the goal and a transect end.
pub const COORD: Range = Range::closed(-MAX_COORD_M, MAX_COORD_M, "m");
/// Largest duration of a run, s (60 days).
pub const MAX_DURATION_S: f64 = 60.0 * 86_400.0;
/// Length of the run.
pub const DURATION: Range = Range::open_min(0.0, MAX_DURATION_S, "s");
/// The integration step (the scenario also needs it at most `duration_s`).
pub const DT: Range = Range::open_min(0.0, MAX_DURATION_S, "s");
/// The surfacing period of sampled control (the scenario also needs it in
/// `[dt_s, duration_s]` and a multiple of `dt_s`).
pub const SURFACING_PERIOD: Range = Range::open_min(0.0, MAX_DURATION_S, "s");
/// Largest number of integration steps a scenario may ask for.
pub const MAX_STEPS: usize = 2_000_000;
/// Arrival radius around the goal.
pub const ARRIVAL_RADIUS: Range = Range::open_min(0.0, 1.0e5, "m");
/// Standard deviation of each component of a GPS fix.
pub const GPS_NOISE: Range = Range::closed(0.0, 10_000.0, "m");
/// Latitude of the geographic origin.
pub const ORIGIN_LAT: Range = Range::closed(-85.0, 85.0, "degrees");
/// Longitude of the geographic origin.
pub const ORIGIN_LON: Range = Range::closed(-180.0, 180.0, "degrees");
/// Largest speed of a model flow (constant, or a tidal mean), m/s.
pub const MAX_FLOW_SPEED_M_S: f64 = 10.0;
/// Largest speed of a bias (constant or mean), m/s.
pub const MAX_BIAS_SPEED_M_S: f64 = 5.0;
/// Largest |g| of a tidal flow's relative amplitude gradient, 1/m (1 per km).
pub const MAX_AMPLITUDE_GRADIENT_PER_M: f64 = 1.0e-3;
/// Semi-major axis of a tidal constituent.
pub const CONSTITUENT_MAJOR: Range = Range::closed(0.0, 10.0, "m/s");
/// Period of a tidal constituent given by `period_h`.
pub const CONSTITUENT_PERIOD: Range = Range::open_min(0.0, 100_000.0, "h");
/// Stationary standard deviation of a Gauss–Markov bias (each component).
pub const GAUSS_MARKOV_STD: Range = Range::closed(0.0, 5.0, "m/s");
/// Correlation time of a Gauss–Markov bias.
pub const GAUSS_MARKOV_TAU: Range = Range::open_min(0.0, 1.0e9, "s");

/// Checks that `[x, y]` is finite; `field` is its JSON path.
pub fn check_finite_vec(v: [f64; 2], field: &str) -> Result<Vec2, ScenarioError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(vec2(v))
    } else {
        Err(ScenarioError::invalid(field, "must be two finite numbers"))
    }
}

/// Checks that `v` is finite with a speed of at most `max_m_s`; `what` names
/// the quantity in the message (e.g. `"bias speed"`).
pub fn check_velocity(v: [f64; 2], max_m_s: f64, field: &str, what: &str) -> Result<Vec2, ScenarioError> {
    let v = check_finite_vec(v, field)?;
    let speed = v.norm();
    if speed > max_m_s {
        return Err(ScenarioError::invalid(
            field,
            format!("{what} must be at most {max_m_s} m/s, got {speed:.3} m/s"),
        ));
    }
    Ok(v)
}

/// Checks a position: two finite coordinates within ±[`MAX_COORD_M`].
pub fn check_coord(v: [f64; 2], field: &str) -> Result<Vec2, ScenarioError> {
    let p = check_finite_vec(v, field)?;
    if !(COORD.contains(p.x) && COORD.contains(p.y)) {
        return Err(ScenarioError::invalid(
            field,
            format!("coordinates must be within ±{MAX_COORD_M} m, got [{}, {}]", p.x, p.y),
        ));
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_their_ends_as_declared() {
        assert!(!SPEED.contains(0.0) && SPEED.contains(1e-9) && SPEED.contains(10.0));
        assert!(!SPEED.contains(10.000001) && !SPEED.contains(f64::NAN) && !SPEED.contains(f64::INFINITY));
        assert!(GPS_NOISE.contains(0.0) && !GPS_NOISE.contains(-1e-12));
        assert_eq!(SPEED.describe(), "(0, 10] m/s");
        assert_eq!(DURATION.scaled(3600.0, "h").describe(), "(0, 1440] h");
        let e = SPEED.check(12.0, "speed").unwrap_err().to_string();
        assert!(
            e.contains("speed") && e.contains("(0, 10] m/s") && e.contains("12"),
            "{e}"
        );
    }

    #[test]
    fn velocities_and_coordinates_are_checked_by_name() {
        assert!(check_velocity([3.0, 4.0], 5.0, "bias.velocity", "bias speed").is_ok());
        let e = check_velocity([3.0, 4.1], 5.0, "bias.velocity", "bias speed").unwrap_err();
        assert_eq!(e.field(), "bias.velocity");
        assert!(check_finite_vec([f64::NAN, 0.0], "goal").is_err());
        assert!(check_coord([MAX_COORD_M, -MAX_COORD_M], "start").is_ok());
        assert_eq!(check_coord([0.0, 1.1e7], "start").unwrap_err().field(), "start");
    }

    #[test]
    fn numbers_format_compactly() {
        assert_eq!(fmt_number(0.24), "0.24");
        assert_eq!(fmt_number(-0.0764), "-0.0764");
        assert_eq!(fmt_number(50400.0), "50400");
        assert_eq!(fmt_number(1e-5), "1e-5");
        assert_eq!(fmt_number(1e7), "1e7");
    }
}
