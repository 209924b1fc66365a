//! Units for display: metres shown as km, seconds as hours, degrees with
//! hemispheres, and compact numbers.

use clpt_engine::Vec2;

pub use clpt_engine::base::validate::fmt_number as fmt_value;

/// Metres per kilometre (the map's unit).
pub const M_PER_KM: f64 = 1000.0;
/// Seconds per hour (the time axis's unit).
pub const S_PER_H: f64 = 3600.0;

/// A position in metres as `[east, north]` km.
pub fn km(p: Vec2) -> [f64; 2] {
    [p.x / M_PER_KM, p.y / M_PER_KM]
}

/// A `[east, north]` position in metres as km.
pub fn km_of(p: [f64; 2]) -> [f64; 2] {
    [p[0] / M_PER_KM, p[1] / M_PER_KM]
}

/// Seconds as hours.
pub fn hours(t_s: f64) -> f64 {
    t_s / S_PER_H
}

/// A time in hours with two decimals, or a phrase when there is none.
pub fn hours_text(t_s: Option<f64>) -> String {
    t_s.map_or("not within the run".to_string(), |s| format!("{:.2} h", hours(s)))
}

/// Latitude with its hemisphere, e.g. `33.600°N`.
pub fn fmt_lat(lat: f64) -> String {
    format!("{:.3}°{}", lat.abs(), if lat >= 0.0 { "N" } else { "S" })
}

/// Longitude with its hemisphere, e.g. `78.700°W`.
pub fn fmt_lon(lon: f64) -> String {
    format!("{:.3}°{}", lon.abs(), if lon >= 0.0 { "E" } else { "W" })
}

/// Latitude and longitude with four decimals, e.g. `33.6000° N, 78.7000° W`.
pub fn fmt_lat_lon(lat: f64, lon: f64) -> String {
    format!(
        "{:.4}° {}, {:.4}° {}",
        lat.abs(),
        if lat >= 0.0 { "N" } else { "S" },
        lon.abs(),
        if lon >= 0.0 { "E" } else { "W" }
    )
}

/// `x` with at most `decimals` decimals and no trailing zeros (0.24, 0.3, 0.109).
pub fn short(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".into() } else { text }
}

#[cfg(test)]
mod tests {
    #[test]
    fn short_numbers_keep_their_digits_and_drop_trailing_zeros() {
        assert_eq!(super::short(0.24, 3), "0.24");
        assert_eq!(super::short(0.3, 3), "0.3");
        assert_eq!(super::short(0.10887452637755671, 3), "0.109");
        assert_eq!(super::short(2.0, 3), "2");
        assert_eq!(super::short(-0.0004, 3), "0");
    }

    use super::*;

    #[test]
    fn hemispheres_and_units() {
        assert_eq!(fmt_lat(-12.5), "12.500°S");
        assert_eq!(fmt_lon(-78.7), "78.700°W");
        assert_eq!(fmt_lat_lon(33.6, 10.0), "33.6000° N, 10.0000° E");
        assert_eq!(km(Vec2::new(1500.0, -250.0)), [1.5, -0.25]);
        assert_eq!(hours_text(Some(5400.0)), "1.50 h");
        assert_eq!(hours_text(None), "not within the run");
    }
}
