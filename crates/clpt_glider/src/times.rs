//! Times: ISO 8601 text ↔ seconds since 1970-01-01T00:00:00Z, and CF time
//! units (`seconds since 1970-01-01T00:00:00Z`, `days since 1950-01-01`, …).

use time::format_description::well_known::{Iso8601, Rfc3339};
use time::{Date, OffsetDateTime, PrimitiveDateTime, UtcOffset};

/// Seconds since 1970-01-01T00:00:00Z of an ISO 8601 date-time
/// (`2026-12-01T06:00:00Z`, with a fraction or an offset; without an offset
/// it is taken as UTC; a date alone is its midnight UTC). `None` if it is not one.
pub fn unix_from_iso8601(text: &str) -> Option<f64> {
    let s = text.trim();
    let s = s.strip_suffix(" UTC").unwrap_or(s);
    // CF units often write `1970-01-01 00:00:00`: a space for the `T`.
    let s = if s.len() > 10 && s.as_bytes().get(10) == Some(&b' ') {
        format!("{}T{}", &s[..10], s[11..].trim_start())
    } else {
        s.to_string()
    };
    let t = OffsetDateTime::parse(&s, &Iso8601::DEFAULT)
        .or_else(|_| PrimitiveDateTime::parse(&s, &Iso8601::DEFAULT).map(|p| p.assume_utc()))
        .or_else(|_| Date::parse(&s, &Iso8601::DEFAULT).map(|d| d.midnight().assume_utc()))
        .ok()?;
    Some(t.to_offset(UtcOffset::UTC).unix_timestamp_nanos() as f64 * 1e-9)
}

/// `2026-12-01T06:00:00Z` (RFC 3339, whole seconds unless there is a fraction)
/// for seconds since 1970-01-01T00:00:00Z; the number itself when it is out of range.
pub fn iso8601_from_unix(t_unix_s: f64) -> String {
    if !t_unix_s.is_finite() || t_unix_s.abs() > 1.0e11 {
        return format!("t = {t_unix_s} s");
    }
    let nanos = (t_unix_s * 1e9).round() as i128;
    OffsetDateTime::from_unix_timestamp_nanos(nanos)
        .ok()
        .and_then(|t| t.format(&Rfc3339).ok())
        .unwrap_or_else(|| format!("t = {t_unix_s} s"))
}

/// A CF time axis: `value × scale_s + epoch_unix_s` is seconds since 1970-01-01T00:00:00Z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfTimeUnits {
    /// Seconds per unit of the stored values.
    pub scale_s: f64,
    /// The reference time, s since 1970-01-01T00:00:00Z.
    pub epoch_unix_s: f64,
}

impl CfTimeUnits {
    /// Parses `UNIT since DATE` (UNIT: seconds, minutes, hours or days); the
    /// error says what was found and what is allowed.
    pub fn parse(units: &str) -> Result<Self, String> {
        let lower = units.trim().to_ascii_lowercase();
        let Some((unit, date)) = lower.split_once(" since ") else {
            return Err(format!(
                "units {units:?} is not a CF time unit (expected e.g. \"seconds since 1970-01-01T00:00:00Z\")"
            ));
        };
        let scale_s = match unit.trim() {
            "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
            "minutes" | "minute" | "mins" | "min" => 60.0,
            "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
            "days" | "day" | "d" => 86_400.0,
            other => {
                return Err(format!(
                    "units {units:?}: time unit {other:?} is not one of seconds, minutes, hours, days"
                ));
            }
        };
        // The date part is parsed from the original text (case matters for `T`/`Z` only in
        // spirit; the ISO parser accepts the upper-case form).
        let date_text = date.to_ascii_uppercase();
        let epoch_unix_s = unix_from_iso8601(&date_text)
            .ok_or_else(|| format!("units {units:?}: reference date {date:?} is not an ISO 8601 date-time"))?;
        Ok(Self { scale_s, epoch_unix_s })
    }

    /// Seconds since 1970-01-01T00:00:00Z of a stored value.
    pub fn to_unix_s(&self, value: f64) -> f64 {
        value * self.scale_s + self.epoch_unix_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_round_trip_and_forms() {
        // 2026-12-01T06:00:00Z: 20788 days after 1970-01-01, plus 6 h.
        let want = 20_788.0 * 86_400.0 + 6.0 * 3600.0;
        assert_eq!(unix_from_iso8601("2026-12-01T06:00:00Z"), Some(want));
        assert_eq!(unix_from_iso8601("2026-12-01T06:00:00"), Some(want));
        assert_eq!(unix_from_iso8601("2026-12-01 06:00:00"), Some(want));
        assert_eq!(unix_from_iso8601("2026-12-01T08:00:00+02:00"), Some(want));
        assert_eq!(unix_from_iso8601("2026-12-01T06:00:00.5Z"), Some(want + 0.5));
        assert_eq!(unix_from_iso8601("2026-12-01"), Some(want - 6.0 * 3600.0));
        assert_eq!(unix_from_iso8601("UTC"), None);
        assert_eq!(unix_from_iso8601("2026-13-01T00:00:00Z"), None);
        assert_eq!(iso8601_from_unix(want), "2026-12-01T06:00:00Z");
    }

    #[test]
    fn cf_units() {
        let u = CfTimeUnits::parse("seconds since 1970-01-01T00:00:00Z").unwrap();
        assert_eq!((u.scale_s, u.epoch_unix_s), (1.0, 0.0));
        let h = CfTimeUnits::parse("hours since 1950-01-01").unwrap();
        // 1950-01-01 is 7305 days before 1970-01-01.
        assert_eq!(h.epoch_unix_s, -7305.0 * 86_400.0);
        assert_eq!(h.to_unix_s(2.0), -7305.0 * 86_400.0 + 7200.0);
        assert!(CfTimeUnits::parse("second").is_err());
        assert!(CfTimeUnits::parse("fortnights since 1970-01-01").is_err());
    }
}
