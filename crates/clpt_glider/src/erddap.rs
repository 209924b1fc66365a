//! ERDDAP-style CSV of a glider deployment (e.g. a `tabledap` `.csv` request
//! on a glider DAC dataset):
//!
//! - a header with `time` (ISO 8601), `latitude`, `longitude` (degrees), and
//!   optionally all of `time_uv` (ISO 8601), `lat_uv`, `lon_uv`, `u`, `v` (m/s);
//!   other columns are ignored;
//! - optionally ERDDAP's units row right after the header (`UTC,degrees_north,…`):
//!   the first row is taken as units when its `time` is not a date-time and
//!   its `latitude` is not a number;
//! - one row per observation. Empty cells and `NaN` are missing values. Rows
//!   must be in time order; rows that repeat a time with the same position are
//!   one position (ERDDAP repeats a profile's position on each of its rows), a
//!   repeated time with another position is an error.
//!
//! The CSV carries no flag telling a GPS fix from an interpolated position, so
//! **every distinct position is taken as a fix**: export the positions to be
//! compared with predictions (e.g. one row per profile, or the surface rows).
//! A current is every distinct valid `(time_uv, lat_uv, lon_uv, u, v)`.

use crate::error::GliderError;
use crate::record::{Current, FileRecord, Position, SAME_DEG, SAME_TIME_S};
use crate::times::{iso8601_from_unix, unix_from_iso8601};

const UV_COLS: [&str; 5] = ["time_uv", "lat_uv", "lon_uv", "u", "v"];

/// A cell: missing (empty or NaN), or its text.
fn cell(rec: &csv::StringRecord, i: usize) -> Option<&str> {
    rec.get(i)
        .map(str::trim)
        .filter(|s| !s.is_empty() && !s.eq_ignore_ascii_case("nan"))
}

/// Reads an ERDDAP CSV from its bytes; `name` is used in messages.
pub(crate) fn read(name: &str, bytes: &[u8]) -> Result<FileRecord, GliderError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(bytes);
    let headers = rdr
        .headers()
        .map_err(|e| GliderError::line(name, 1, format!("cannot read the CSV header: {e}")))?
        .clone();
    let col = |h: &str| headers.iter().position(|x| x == h);
    let (Some(it), Some(ilat), Some(ilon)) = (col("time"), col("latitude"), col("longitude")) else {
        let missing: Vec<&str> = ["time", "latitude", "longitude"]
            .into_iter()
            .filter(|h| col(h).is_none())
            .collect();
        return Err(GliderError::line(
            name,
            1,
            format!(
                "missing column {}: an ERDDAP glider CSV has time, latitude, longitude (and optionally time_uv, lat_uv, lon_uv, u, v)",
                missing.join(", ")
            ),
        ));
    };
    let uv_idx: Vec<Option<usize>> = UV_COLS.iter().map(|h| col(h)).collect();
    let uv: Option<Vec<usize>> = uv_idx.iter().copied().collect();
    if uv.is_none() && uv_idx.iter().any(Option::is_some) {
        let missing: Vec<&str> = UV_COLS
            .iter()
            .zip(&uv_idx)
            .filter(|(_, i)| i.is_none())
            .map(|(h, _)| *h)
            .collect();
        return Err(GliderError::line(
            name,
            1,
            format!(
                "missing column {}: the depth-averaged current needs all of time_uv, lat_uv, lon_uv, u, v",
                missing.join(", ")
            ),
        ));
    }

    let mut rec = FileRecord::default();
    let mut last_line = 0usize;
    let (mut skipped, mut rows) = (0usize, 0usize);
    for (k, r) in rdr.records().enumerate() {
        let line = k + 2;
        let r = r.map_err(|e| GliderError::line(name, line, format!("not a CSV row: {e}")))?;
        let line = r.position().map_or(line, |p| p.line() as usize);
        let number = |i: usize, what: &str| -> Result<Option<f64>, GliderError> {
            match cell(&r, i) {
                None => Ok(None),
                Some(s) => s
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .map(Some)
                    .ok_or_else(|| GliderError::line(name, line, format!("column {what}: {s:?} is not a number"))),
            }
        };
        let time = |i: usize, what: &str| -> Result<Option<f64>, GliderError> {
            match cell(&r, i) {
                None => Ok(None),
                Some(s) => unix_from_iso8601(s).map(Some).ok_or_else(|| {
                    GliderError::line(
                        name,
                        line,
                        format!("column {what}: {s:?} is not an ISO 8601 time such as 2026-12-01T06:00:00Z"),
                    )
                }),
            }
        };
        if k == 0 {
            let t_is_time = cell(&r, it).is_some_and(|s| unix_from_iso8601(s).is_some());
            let lat_is_number = cell(&r, ilat).is_some_and(|s| s.parse::<f64>().is_ok());
            if !t_is_time && !lat_is_number && cell(&r, it).is_some() {
                continue; // ERDDAP's units row
            }
        }
        rows += 1;
        let (t, la, lo) = (time(it, "time")?, number(ilat, "latitude")?, number(ilon, "longitude")?);
        if let (Some(t), Some(la), Some(lo)) = (t, la, lo) {
            if !(-90.0..=90.0).contains(&la) {
                return Err(GliderError::line(
                    name,
                    line,
                    format!("latitude {la} is outside [-90, 90]"),
                ));
            }
            if !(-180.0..=360.0).contains(&lo) {
                return Err(GliderError::line(
                    name,
                    line,
                    format!("longitude {lo} is outside [-180, 360]"),
                ));
            }
            let p = Position {
                t_unix_s: t,
                lat_deg: la,
                lon_deg: if lo > 180.0 { lo - 360.0 } else { lo },
            };
            match rec.positions.last() {
                Some(prev) if t < prev.t_unix_s - SAME_TIME_S => {
                    return Err(GliderError::line(
                        name,
                        line,
                        format!(
                            "time {} is before the previous row's {} (line {last_line}): rows must be in time order",
                            iso8601_from_unix(t),
                            iso8601_from_unix(prev.t_unix_s)
                        ),
                    ));
                }
                Some(prev) if (t - prev.t_unix_s).abs() < SAME_TIME_S => {
                    if (prev.lat_deg - p.lat_deg).abs() > SAME_DEG || (prev.lon_deg - p.lon_deg).abs() > SAME_DEG {
                        return Err(GliderError::line(
                            name,
                            line,
                            format!(
                                "time {} repeats line {last_line}'s with another position ({}, {} against {}, {})",
                                iso8601_from_unix(t),
                                p.lat_deg,
                                p.lon_deg,
                                prev.lat_deg,
                                prev.lon_deg
                            ),
                        ));
                    }
                }
                _ => {
                    rec.positions.push(p);
                    last_line = line;
                }
            }
        } else {
            skipped += 1;
        }
        if let Some(uv) = &uv {
            let t = time(uv[0], "time_uv")?;
            let vals = [
                number(uv[1], "lat_uv")?,
                number(uv[2], "lon_uv")?,
                number(uv[3], "u")?,
                number(uv[4], "v")?,
            ];
            if let (Some(t), [Some(la), Some(lo), Some(u), Some(v)]) = (t, vals) {
                if !(-90.0..=90.0).contains(&la) || !(-180.0..=360.0).contains(&lo) {
                    return Err(GliderError::line(
                        name,
                        line,
                        format!("lat_uv, lon_uv = {la}, {lo} is outside [-90, 90] × [-180, 360]"),
                    ));
                }
                if u.abs() > 10.0 || v.abs() > 10.0 {
                    return Err(GliderError::line(
                        name,
                        line,
                        format!("u, v = {u}, {v} m/s is outside [-10, 10] m/s"),
                    ));
                }
                let c = Current {
                    t_unix_s: t,
                    lat_deg: la,
                    lon_deg: if lo > 180.0 { lo - 360.0 } else { lo },
                    u_m_s: u,
                    v_m_s: v,
                };
                // ERDDAP repeats a segment's current on every row of its profiles.
                if rec.currents.last() != Some(&c) {
                    rec.currents.push(c);
                }
            }
        }
    }
    if rec.positions.is_empty() {
        return Err(GliderError::file(
            name,
            format!("no valid position: none of the {rows} rows has a time, latitude and longitude"),
        ));
    }
    if skipped > 0 {
        rec.warnings
            .push(format!("skipped {skipped} rows without a time, latitude or longitude"));
    }
    rec.fixes = rec.positions.clone();
    Ok(rec)
}
