//! CF time coordinates: `"<unit> since <date>"` with the calendars
//! standard/gregorian, proleptic_gregorian, julian, noleap/365_day and
//! 360_day, decoded to seconds since 1970-01-01T00:00:00Z (UTC, the
//! proleptic Gregorian calendar), and ISO 8601 formatting.
//!
//! How model calendars map onto real time (docs/netcdf.md, "Time"):
//! - standard, proleptic_gregorian, julian: the values are elapsed time, so
//!   `unix = reference + value · unit`; only the reference date is read in
//!   the file's calendar (standard: Julian before 1582-10-15, Gregorian after).
//! - noleap/365_day: the model date (year, month, day, time of day) reached by
//!   adding the value to the reference in 365-day years is read as the same
//!   date in the real calendar (every noleap date exists there).
//! - 360_day: day `d` (1–30) of month `m` is placed at the fraction
//!   `(d − 1 + time of day)/30` of the real month `m`, so the 30 model days
//!   of each month spread evenly over its real 28–31 days.

use time::format_description::well_known::Rfc3339;
use time::{Date, Month, OffsetDateTime};

const SECONDS_PER_DAY: f64 = 86_400.0;
/// Julian day number of 1970-01-01.
const UNIX_EPOCH_JDN: i64 = 2_440_588;

/// A CF calendar this reader decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Calendar {
    /// Mixed Julian/Gregorian (`standard`, `gregorian`, or no calendar attribute).
    Standard,
    /// Gregorian rules extended before 1582.
    ProlepticGregorian,
    /// Julian rules throughout.
    Julian,
    /// 365-day years (`noleap`, `365_day`).
    NoLeap,
    /// Twelve 30-day months (`360_day`).
    Day360,
}

impl Calendar {
    /// The calendar named by a CF `calendar` attribute (case-insensitive).
    pub fn parse(name: &str) -> Result<Self, String> {
        match name.trim().to_ascii_lowercase().as_str() {
            "" | "standard" | "gregorian" => Ok(Self::Standard),
            "proleptic_gregorian" => Ok(Self::ProlepticGregorian),
            "julian" => Ok(Self::Julian),
            "noleap" | "365_day" => Ok(Self::NoLeap),
            "360_day" => Ok(Self::Day360),
            other => Err(format!(
                "calendar {other:?} is not supported (supported: standard, gregorian, proleptic_gregorian, julian, noleap, 365_day, 360_day)"
            )),
        }
    }

    /// The attribute spelling of the calendar.
    pub fn name(self) -> &'static str {
        match self {
            Self::Standard => "standard",
            Self::ProlepticGregorian => "proleptic_gregorian",
            Self::Julian => "julian",
            Self::NoLeap => "noleap",
            Self::Day360 => "360_day",
        }
    }
}

/// A calendar date and time of day as written in a units string (no calendar attached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DateTimeFields {
    /// Year (astronomical: year 0 exists).
    pub year: i32,
    /// Month, 1–12.
    pub month: u8,
    /// Day of month, 1–31.
    pub day: u8,
    /// Seconds since midnight, in [0, 86400].
    pub second_of_day: f64,
    /// Offset of the written time from UTC, s (`+01:00` is 3600).
    pub utc_offset_s: f64,
}

/// A decoder of one time coordinate's values.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDecoder {
    /// Seconds per unit of the values.
    pub unit_s: f64,
    /// The reference date; `None` for units without one (read from 1970-01-01T00:00:00Z).
    pub reference: Option<DateTimeFields>,
    /// The calendar.
    pub calendar: Calendar,
}

/// Seconds per unit of a CF time unit name.
fn unit_seconds(unit: &str) -> Option<f64> {
    Some(match unit.trim().to_ascii_lowercase().as_str() {
        "milliseconds" | "millisecond" | "msecs" | "msec" | "ms" => 1e-3,
        "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
        "minutes" | "minute" | "mins" | "min" => 60.0,
        "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
        "days" | "day" | "d" => SECONDS_PER_DAY,
        _ => return None,
    })
}

impl TimeDecoder {
    /// Reads a `units` attribute (and the `calendar` one). Returns the decoder
    /// and, for units without a reference date, the warning to show.
    pub fn from_attributes(units: Option<&str>, calendar: Option<&str>) -> Result<(Self, Option<String>), String> {
        let calendar = Calendar::parse(calendar.unwrap_or(""))?;
        let Some(units) = units.map(str::trim).filter(|u| !u.is_empty()) else {
            return Ok((
                Self {
                    unit_s: 1.0,
                    reference: None,
                    calendar,
                },
                Some("the time has no units: read as seconds since 1970-01-01T00:00:00Z".into()),
            ));
        };
        let lower = units.to_ascii_lowercase();
        let Some(pos) = lower.find(" since ") else {
            let (unit_s, warning) = match unit_seconds(&lower) {
                Some(s) => (
                    s,
                    format!(
                        "time units {units:?} have no reference date: read as {units} counted from 1970-01-01T00:00:00Z"
                    ),
                ),
                None => (
                    1.0,
                    format!(
                        "time units {units:?} are not a time unit with a reference date: read as seconds since 1970-01-01T00:00:00Z"
                    ),
                ),
            };
            return Ok((
                Self {
                    unit_s,
                    reference: None,
                    calendar,
                },
                Some(warning),
            ));
        };
        let unit = &units[..pos];
        let unit_s = unit_seconds(unit).ok_or_else(|| {
            format!("time unit {unit:?} is not one of milliseconds, seconds, minutes, hours, days (units {units:?})")
        })?;
        let date = parse_cf_date(&units[pos + 7..]).map_err(|e| format!("time units {units:?}: {e}"))?;
        let dec = Self {
            unit_s,
            reference: Some(date),
            calendar,
        };
        // Refuse a reference date that the calendar does not have, now rather than per value.
        dec.reference_unix_s()?;
        Ok((dec, None))
    }

    /// Seconds since 1970-01-01T00:00:00Z of the reference date (0 without one).
    fn reference_unix_s(&self) -> Result<f64, String> {
        let Some(r) = self.reference else { return Ok(0.0) };
        let bad_model_date = || {
            format!(
                "{:04}-{:02}-{:02} is not a {} date",
                r.year,
                r.month,
                r.day,
                self.calendar.name()
            )
        };
        let day = match self.calendar {
            Calendar::NoLeap => {
                if r.month == 2 && r.day == 29 {
                    return Err("February 29 does not exist in the noleap calendar".into());
                }
                return model_to_unix(r, 0.0, 365).ok_or_else(bad_model_date);
            }
            Calendar::Day360 => {
                if r.day > 30 {
                    return Err(format!("day {} does not exist in the 360_day calendar", r.day));
                }
                return model_to_unix(r, 0.0, 360).ok_or_else(bad_model_date);
            }
            Calendar::ProlepticGregorian => gregorian_jdn(r.year, r.month, r.day)?,
            Calendar::Julian => julian_jdn(r.year, r.month, r.day)?,
            Calendar::Standard => {
                if (r.year, r.month, r.day) >= (1582, 10, 15) {
                    gregorian_jdn(r.year, r.month, r.day)?
                } else if (r.year, r.month, r.day) <= (1582, 10, 4) {
                    julian_jdn(r.year, r.month, r.day)?
                } else {
                    return Err(format!(
                        "{:04}-{:02}-{:02} does not exist in the standard calendar (1582-10-05 to 1582-10-14 were skipped)",
                        r.year, r.month, r.day
                    ));
                }
            }
        };
        Ok((day - UNIX_EPOCH_JDN) as f64 * SECONDS_PER_DAY + r.second_of_day - r.utc_offset_s)
    }

    /// Seconds since 1970-01-01T00:00:00Z of a coordinate value; `None` for a
    /// non-finite value or one outside years −9999..=9999.
    pub fn to_unix_s(&self, value: f64) -> Option<f64> {
        if !value.is_finite() {
            return None;
        }
        let elapsed_s = value * self.unit_s;
        let out = match (self.calendar, self.reference) {
            (_, None) => elapsed_s,
            (Calendar::Standard | Calendar::ProlepticGregorian | Calendar::Julian, Some(_)) => {
                self.reference_unix_s().ok()? + elapsed_s
            }
            (Calendar::NoLeap, Some(r)) => model_to_unix(r, elapsed_s, 365)?,
            (Calendar::Day360, Some(r)) => model_to_unix(r, elapsed_s, 360)?,
        };
        (out.abs() < 3.2e11).then_some(out)
    }
}

/// Days in month `m` of a model year of `year_days` (365: no leap day; 360: 30 each).
fn model_month_days(year_days: i64, m: u8) -> i64 {
    if year_days == 360 {
        return 30;
    }
    [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31][usize::from(m.clamp(1, 12) - 1)]
}

/// Real time of the model date `reference + elapsed_s` in a fixed-length-year calendar.
fn model_to_unix(r: DateTimeFields, elapsed_s: f64, year_days: i64) -> Option<f64> {
    // Model day number of the reference, counted from year 0, month 1, day 1.
    let mut day0 = i64::from(r.year) * year_days + i64::from(r.day) - 1;
    for m in 1..r.month {
        day0 += model_month_days(year_days, m);
    }
    let total_s = day0 as f64 * SECONDS_PER_DAY + r.second_of_day - r.utc_offset_s + elapsed_s;
    if total_s.is_nan() || total_s.abs() >= 4.0e11 {
        return None;
    }
    let days = (total_s / SECONDS_PER_DAY).floor();
    let sod = total_s - days * SECONDS_PER_DAY;
    let days = days as i64;
    let year = days.div_euclid(year_days);
    let mut rest = days.rem_euclid(year_days);
    let mut month = 1u8;
    while month < 12 && rest >= model_month_days(year_days, month) {
        rest -= model_month_days(year_days, month);
        month += 1;
    }
    let year = i32::try_from(year).ok()?;
    let start = gregorian_jdn(year, month, 1).ok()?;
    let day_s = if year_days == 360 {
        let (ny, nm) = if month == 12 { (year + 1, 1) } else { (year, month + 1) };
        let real_days = (gregorian_jdn(ny, nm, 1).ok()? - start) as f64;
        (rest as f64 * SECONDS_PER_DAY + sod) * real_days / 30.0
    } else {
        rest as f64 * SECONDS_PER_DAY + sod
    };
    Some((start - UNIX_EPOCH_JDN) as f64 * SECONDS_PER_DAY + day_s)
}

/// Julian day number of a proleptic Gregorian date (the `time` crate's calendar).
fn gregorian_jdn(year: i32, month: u8, day: u8) -> Result<i64, String> {
    let m = Month::try_from(month).map_err(|_| format!("month {month} is not in 1–12"))?;
    Date::from_calendar_date(year, m, day)
        .map(|d| i64::from(d.to_julian_day()))
        .map_err(|_| format!("{year:04}-{month:02}-{day:02} is not a date (years −9999 to 9999)"))
}

/// Julian day number of a date in the Julian calendar.
fn julian_jdn(year: i32, month: u8, day: u8) -> Result<i64, String> {
    let leap = year.rem_euclid(4) == 0;
    let dim = [31, if leap { 29 } else { 28 }, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    if !(1..=12).contains(&month) || day == 0 || day > dim[usize::from(month - 1)] || year.abs() > 9999 {
        return Err(format!("{year:04}-{month:02}-{day:02} is not a Julian-calendar date"));
    }
    let a = (14 - i64::from(month)) / 12;
    let y = i64::from(year) + 4800 - a;
    let m = i64::from(month) + 12 * a - 3;
    Ok(i64::from(day) + (153 * m + 2) / 5 + 365 * y + y / 4 - 32083)
}

/// Reads the date of a CF units string: `Y-M-D`, optionally followed (after
/// `T` or spaces) by `h:m[:s[.frac]]`, optionally by `Z`, `UTC`, `GMT` or an
/// offset `±h[:mm]`/`±hhmm`. Hand-written because CF allows forms an ISO 8601
/// parser refuses (one-digit fields, a space before the time or the offset).
pub fn parse_cf_date(text: &str) -> Result<DateTimeFields, String> {
    let s = text.trim();
    let bad = || format!("{s:?} is not a date (expected e.g. 1950-01-01 00:00:00)");
    let (date_part, rest) = match s.find(['T', 't', ' ']) {
        Some(i) => (&s[..i], s[i + 1..].trim()),
        None => (s, ""),
    };
    let (neg, date_digits) = match date_part.strip_prefix('-') {
        Some(d) => (true, d),
        None => (false, date_part),
    };
    let mut it = date_digits.split('-');
    let num = |p: Option<&str>| -> Result<i64, String> {
        let p = p.ok_or_else(bad)?;
        if p.is_empty() || p.len() > 5 || !p.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        p.parse().map_err(|_| bad())
    };
    let year = num(it.next())? * if neg { -1 } else { 1 };
    let month = num(it.next().or(Some("1")))?;
    let day = num(it.next().or(Some("1")))?;
    if it.next().is_some() || !(1..=12).contains(&month) || !(1..=31).contains(&day) || year.abs() > 9999 {
        return Err(bad());
    }
    // Time of day and zone.
    let (time_part, zone) = split_zone(rest);
    let mut second_of_day = 0.0;
    if !time_part.is_empty() {
        let mut f = time_part.split(':');
        let h: f64 = num(f.next())? as f64;
        let m: f64 = f.next().map(|p| num(Some(p))).transpose()?.unwrap_or(0) as f64;
        let sec: f64 = match f.next() {
            Some(p) => p
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (0.0..61.0).contains(v) && !p.contains(['e', 'E', '+', '-']))
                .ok_or_else(bad)?,
            None => 0.0,
        };
        if f.next().is_some() || h > 24.0 || m > 59.0 {
            return Err(bad());
        }
        second_of_day = h * 3600.0 + m * 60.0 + sec;
    }
    let utc_offset_s = parse_zone(zone).ok_or_else(bad)?;
    Ok(DateTimeFields {
        year: year as i32,
        month: month as u8,
        day: day as u8,
        second_of_day,
        utc_offset_s,
    })
}

/// Splits `"00:00:00 +01:00"`, `"00:00:00Z"`, `"00:00:00+0100"` into the time and the zone.
fn split_zone(rest: &str) -> (&str, &str) {
    let rest = rest.trim();
    if let Some(i) = rest.find(['Z', 'z', '+', ' ', 'U', 'G']) {
        return (rest[..i].trim(), rest[i..].trim());
    }
    // A minus sign after the time starts an offset ("12:00:00-05:00").
    if let Some(i) = rest.find('-') {
        return (rest[..i].trim(), rest[i..].trim());
    }
    (rest, "")
}

/// Offset from UTC, s, of a zone suffix.
fn parse_zone(zone: &str) -> Option<f64> {
    let z = zone.trim();
    if z.is_empty() || z.eq_ignore_ascii_case("z") || z.eq_ignore_ascii_case("utc") || z.eq_ignore_ascii_case("gmt") {
        return Some(0.0);
    }
    let z = z
        .strip_prefix("UTC")
        .or_else(|| z.strip_prefix("GMT"))
        .unwrap_or(z)
        .trim();
    let (sign, body) = match z.as_bytes().first()? {
        b'+' => (1.0, &z[1..]),
        b'-' => (-1.0, &z[1..]),
        _ => return None,
    };
    let (h, m) = match body.split_once(':') {
        Some((h, m)) => (h, m),
        None if body.len() == 4 => body.split_at(2),
        None => (body, "0"),
    };
    let ok = |p: &str| !p.is_empty() && p.len() <= 2 && p.bytes().all(|b| b.is_ascii_digit());
    if !(ok(h) && ok(m)) {
        return None;
    }
    let (h, m): (f64, f64) = (h.parse().ok()?, m.parse().ok()?);
    (h <= 14.0 && m < 60.0).then_some(sign * (h * 3600.0 + m * 60.0))
}

/// ISO 8601 (RFC 3339) text of a Unix time, UTC, to the second
/// (`2026-12-01T06:00:00Z`); fractions of a second are kept when present.
pub fn iso8601(t_unix_s: f64) -> String {
    let whole = t_unix_s.floor();
    let nanos = ((t_unix_s - whole) * 1e9).round() as i64;
    let nanos_i128 = (whole as i128) * 1_000_000_000 + i128::from(nanos);
    match OffsetDateTime::from_unix_timestamp_nanos(nanos_i128)
        .ok()
        .and_then(|d| d.format(&Rfc3339).ok())
    {
        Some(s) => s,
        None => format!("{t_unix_s} s since 1970-01-01T00:00:00Z"),
    }
}

/// Parses an RFC 3339 date-time (`2026-12-01T06:00:00Z`, an offset allowed) to a Unix time.
pub fn parse_iso8601(text: &str) -> Result<f64, String> {
    let d = OffsetDateTime::parse(text.trim(), &Rfc3339)
        .map_err(|e| format!("{text:?} is not an ISO 8601 date-time like 2026-12-01T06:00:00Z ({e})"))?;
    Ok(d.unix_timestamp() as f64 + f64::from(d.nanosecond()) * 1e-9)
}

/// An ISO 8601 duration (`PT6H`, `P1DT3H`, `PT30M`, `PT1.5S`) of a positive number of seconds.
pub fn iso8601_duration(seconds: f64) -> String {
    if !(seconds.is_finite() && seconds > 0.0) {
        return "PT0S".into();
    }
    let whole = seconds.floor();
    let frac = seconds - whole;
    let total = whole as u64;
    let (d, h, m, s) = (total / 86_400, (total % 86_400) / 3600, (total % 3600) / 60, total % 60);
    let mut out = String::from("P");
    if d > 0 {
        out += &format!("{d}D");
    }
    if h > 0 || m > 0 || s > 0 || frac > 0.0 || d == 0 {
        out.push('T');
        if h > 0 {
            out += &format!("{h}H");
        }
        if m > 0 {
            out += &format!("{m}M");
        }
        if s > 0 || frac > 0.0 || (h == 0 && m == 0) {
            if frac > 1e-9 {
                out += &format!("{}S", (s as f64 + frac));
            } else {
                out += &format!("{s}S");
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dec(units: &str, cal: &str) -> TimeDecoder {
        TimeDecoder::from_attributes(Some(units), Some(cal)).unwrap().0
    }

    #[test]
    fn gregorian_hours_since_1950() {
        // 2026-12-01T00:00Z is 1_796_083_200 s since 1970 (date -u -d 2026-12-01 +%s).
        let d = dec("hours since 1950-01-01 00:00:00", "gregorian");
        let hours = (1_796_083_200.0 + 631_152_000.0) / 3600.0; // 1950→1970 is 7305 days.
        assert_eq!(d.to_unix_s(hours), Some(1_796_083_200.0));
        assert_eq!(iso8601(1_796_083_200.0), "2026-12-01T00:00:00Z");
    }

    #[test]
    fn reference_forms_and_offsets() {
        for (u, want) in [
            ("seconds since 1970-01-01T00:00:00Z", 0.0),
            ("seconds since 1970-1-1", 0.0),
            ("seconds since 1970-01-01 00:00:00.0", 0.0),
            ("seconds since 1970-01-01 01:00:00 +01:00", 0.0),
            ("seconds since 1970-01-01T01:00:00+0100", 0.0),
            ("seconds since 1969-12-31 19:00:00-05:00", 0.0),
            ("seconds since 1970-01-01 00:00:00 UTC", 0.0),
            ("days since 1970-01-02", 86_400.0),
            ("minutes since 1970-01-01 00:01", 60.0),
        ] {
            assert_eq!(dec(u, "standard").to_unix_s(0.0), Some(want), "{u}");
        }
        for bad in [
            "hours since yesterday",
            "fortnights since 1970-01-01",
            "hours since 1970-13-01",
        ] {
            assert!(TimeDecoder::from_attributes(Some(bad), None).is_err(), "{bad}");
        }
    }

    #[test]
    fn julian_and_standard_before_1582() {
        // 1582-10-04 (Julian) is followed by 1582-10-15 (Gregorian): one day apart.
        let a = dec("days since 1582-10-04", "standard").to_unix_s(1.0).unwrap();
        let b = dec("days since 1582-10-15", "standard").to_unix_s(0.0).unwrap();
        assert_eq!(a, b);
        // The same label is 10 days later in the Julian than in the proleptic Gregorian calendar.
        let j = dec("days since 1582-10-15", "julian").to_unix_s(0.0).unwrap();
        assert_eq!(j - b, 10.0 * 86_400.0);
        assert!(TimeDecoder::from_attributes(Some("days since 1582-10-10"), Some("standard")).is_err());
    }

    #[test]
    fn noleap_skips_february_29() {
        // 2024 is a leap year; in noleap, 59 days after Jan 1 is Mar 1.
        let d = dec("days since 2024-01-01", "noleap");
        let mar1 = dec("days since 2024-03-01", "proleptic_gregorian")
            .to_unix_s(0.0)
            .unwrap();
        assert_eq!(d.to_unix_s(59.0), Some(mar1));
        // 365 model days after 2023-06-01 is 2024-06-01.
        let jun = dec("days since 2024-06-01", "standard").to_unix_s(0.0).unwrap();
        assert_eq!(dec("days since 2023-06-01", "365_day").to_unix_s(365.0), Some(jun));
    }

    #[test]
    fn day360_months_spread_over_real_months() {
        let d = dec("days since 2026-02-01", "360_day");
        let feb1 = dec("days since 2026-02-01", "standard").to_unix_s(0.0).unwrap();
        let mar1 = dec("days since 2026-03-01", "standard").to_unix_s(0.0).unwrap();
        // Half of the model month is half of the real February (28 days).
        assert_eq!(d.to_unix_s(15.0), Some(feb1 + 14.0 * 86_400.0));
        assert_eq!(d.to_unix_s(30.0), Some(mar1));
        assert!(TimeDecoder::from_attributes(Some("days since 2026-02-30"), Some("360_day")).is_ok());
        assert!(TimeDecoder::from_attributes(Some("days since 2026-02-30"), Some("standard")).is_err());
    }

    #[test]
    fn units_without_reference_warn() {
        let (d, w) = TimeDecoder::from_attributes(Some("second"), None).unwrap();
        assert_eq!(d.to_unix_s(259_200.0), Some(259_200.0));
        assert!(w.unwrap().contains("1970-01-01T00:00:00Z"));
        assert!(TimeDecoder::from_attributes(Some("s"), Some("all_leap")).is_err());
    }

    #[test]
    fn iso_round_trip_and_durations() {
        let t = parse_iso8601("2026-12-01T06:00:00Z").unwrap();
        assert_eq!(t, 1_796_083_200.0 + 6.0 * 3600.0);
        assert_eq!(iso8601(t), "2026-12-01T06:00:00Z");
        assert_eq!(parse_iso8601("2026-12-01T07:00:00+01:00").unwrap(), t);
        assert!(parse_iso8601("2026-12-01").is_err());
        assert_eq!(iso8601_duration(21_600.0), "PT6H");
        assert_eq!(iso8601_duration(86_400.0 + 1800.0), "P1DT30M");
        assert_eq!(iso8601_duration(30.0), "PT30S");
    }
}
