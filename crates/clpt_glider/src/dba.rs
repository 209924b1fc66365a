//! Slocum glider ASCII files (`.dba`, the output of `dbd2asc`):
//!
//! ```text
//! dbd_label: DBD_ASC(dinkum_binary_data_ascii)file
//! encoding_ver: 2
//! num_ascii_tags: 14          ← the number of `key: value` header lines, these included
//! …
//! sensors_per_cycle: 5        ← columns per row
//! num_label_lines: 3          ← sensor names, units, bytes per value
//! …
//! m_present_time m_gps_lat m_gps_lon m_water_vx m_water_vy
//! timestamp lat lon m/s m/s
//! 8 8 8 4 4
//! 1796104800.0 3327.0 -7851.0 NaN NaN
//! ```
//!
//! - `m_present_time`: s since 1970-01-01T00:00:00Z; rows without it are skipped;
//!   valid times must increase strictly.
//! - `m_gps_lat`/`m_gps_lon` in NMEA `±DDMM.mmm` (degrees × 100 + minutes): a row
//!   where both are valid is a surfacing fix (dbd2asc writes a sensor only when it
//!   was updated, NaN otherwise); consecutive rows with the same fix are one fix;
//!   Slocum's "no fix" value 69696969 (69697000 when older firmware rounded it
//!   to single precision) is skipped.
//! - Positions along the segment: the dead-reckoned `m_lat`/`m_lon` (NMEA too)
//!   when present, with the fixes.
//! - `c_wpt_lat`/`c_wpt_lon` (NMEA, optional): the waypoint the glider steers
//!   to, recorded each time it changes (first seen in a file: that row's time);
//!   0, 0 is "not set yet", as a glider shows before its first goto.
//! - `m_water_vx`/`m_water_vy` (m/s east/north): the glider's depth-averaged
//!   current, computed at a surfacing for the segment that ended there;
//!   consecutive repeats are one report. A report is attributed to the segment
//!   from the last fix of the previous surfacing to the first fix of the
//!   surfacing whose first fix is the latest at or before the report (fixes
//!   more than [`SURFACING_GAP_S`] apart belong to different surfacings), and
//!   referred to that segment's middle time and the midpoint of its two fixes
//!   (as NGDAC's `time_uv`, `lat_uv`, `lon_uv`). When the glider reports
//!   again in the same surfacing (real files show a second report about a
//!   minute after the first, once more fixes came in), the first report is
//!   kept and a warning says by how much the later ones differ.

use crate::error::GliderError;
use crate::record::{Current, FileRecord, Position};
use crate::table::{RowOrigin, Sensor, SensorTable};
use crate::times::iso8601_from_unix;

/// Fixes further apart than this belong to different surfacings, s.
pub const SURFACING_GAP_S: f64 = 1800.0;
/// Slocum's value for "no valid GPS fix" in `m_gps_lat`/`m_gps_lon`.
const NO_FIX: f64 = 69_696_969.0;
/// The same value rounded to single precision, as older firmware writes it
/// (a 2008 `.mbd` of the test data has 69697000).
const NO_FIX_F32: f64 = 69_697_000.0;
/// Most header lines accepted (real files have 14–16).
const MAX_TAGS: usize = 1000;
/// Most sensors per row accepted (a full Slocum sensor list is under 2000).
const MAX_SENSORS: usize = 100_000;

/// True when `bytes` start like a Slocum file (ASCII or binary: both begin with `dbd_label:`).
pub fn looks_like_slocum(bytes: &[u8]) -> bool {
    bytes.starts_with(b"dbd_label:")
}

/// True when the Slocum header's first line says it is the ASCII form.
pub fn is_ascii_slocum(bytes: &[u8]) -> bool {
    let first = bytes.split(|&b| b == b'\n').next().unwrap_or(&[]);
    String::from_utf8_lossy(first).contains("DBD_ASC")
}

/// Converts NMEA `±DDMM.mmm` to decimal degrees; `None` when the minutes are not below 60.
pub fn degrees_from_nmea(ddmm: f64) -> Option<f64> {
    let a = ddmm.abs();
    let deg = (a / 100.0).trunc();
    let min = a - 100.0 * deg;
    (min < 60.0).then(|| ddmm.signum() * (deg + min / 60.0))
}

/// Reads a `.dba` file from its bytes; `name` is used in messages.
pub(crate) fn read(name: &str, bytes: &[u8]) -> Result<FileRecord, GliderError> {
    records(name, &parse(name, bytes)?, false)
}

/// Parses `.dba` text into its sensor table (every row's values checked to be numbers).
pub fn parse(name: &str, bytes: &[u8]) -> Result<SensorTable, GliderError> {
    let text = std::str::from_utf8(bytes).map_err(|e| GliderError::file(name, format!("not UTF-8 text: {e}")))?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let err = |line: usize, m: String| GliderError::line(name, line, m);

    // Header: `key: value` lines; num_ascii_tags says how many.
    let mut tags: Vec<(String, String)> = Vec::new();
    let mut n_tags = None;
    while n_tags.is_none_or(|n| tags.len() < n) {
        let (ln, l) = lines
            .next()
            .ok_or_else(|| err(tags.len() + 1, "the header ends early (truncated file?)".into()))?;
        let (k, v) = l
            .split_once(':')
            .ok_or_else(|| err(ln, format!("header line {l:?} is not `key: value`")))?;
        let (k, v) = (k.trim().to_string(), v.trim().to_string());
        if k == "num_ascii_tags" {
            let n: usize = v.parse().ok().filter(|n| (2..=MAX_TAGS).contains(n)).ok_or_else(|| {
                err(
                    ln,
                    format!("num_ascii_tags {v:?} must be a whole number in [2, {MAX_TAGS}]"),
                )
            })?;
            n_tags = Some(n);
        }
        tags.push((k, v));
        if n_tags.is_none() && tags.len() >= 3 {
            return Err(err(ln, "no num_ascii_tags in the first three header lines".into()));
        }
    }
    let tag = |k: &str| tags.iter().find(|(key, _)| key == k).map(|(_, v)| v.as_str());
    let labels: usize = match tag("num_label_lines") {
        None => 3,
        Some(v) => v.parse().ok().filter(|n| (1..=10).contains(n)).ok_or_else(|| {
            GliderError::file(name, format!("num_label_lines {v:?} must be a whole number in [1, 10]"))
        })?,
    };
    let (ln_names, names_line) = lines
        .next()
        .ok_or_else(|| err(tags.len() + 1, "no sensor-name line after the header".into()))?;
    let mut label_lines = Vec::new();
    for _ in 1..labels {
        let (_, l) = lines.next().ok_or_else(|| {
            err(
                ln_names,
                "the units and bytes lines are missing (truncated file?)".into(),
            )
        })?;
        label_lines.push(l);
    }
    let sensors: Vec<&str> = names_line.split_whitespace().collect();
    if sensors.is_empty() || sensors.len() > MAX_SENSORS {
        return Err(err(
            ln_names,
            format!("{} sensor names; expected 1 to {MAX_SENSORS}", sensors.len()),
        ));
    }
    if let Some(v) = tag("sensors_per_cycle")
        && v.parse::<usize>().ok() != Some(sensors.len())
    {
        return Err(err(
            ln_names,
            format!(
                "sensors_per_cycle is {v} but the name line lists {} sensors",
                sensors.len()
            ),
        ));
    }
    let units: Vec<&str> = label_lines
        .first()
        .map(|l| l.split_whitespace().collect())
        .unwrap_or_default();
    let sizes: Vec<&str> = label_lines
        .get(1)
        .map(|l| l.split_whitespace().collect())
        .unwrap_or_default();
    let table_sensors = sensors
        .iter()
        .enumerate()
        .map(|(i, s)| Sensor {
            name: s.to_string(),
            units: units.get(i).map_or_else(String::new, |u| u.to_string()),
            bytes: sizes.get(i).and_then(|b| b.parse().ok()).unwrap_or(8),
        })
        .collect();
    let mut rows = Vec::new();
    let mut row_lines = Vec::new();
    for (ln, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let vals: Vec<f64> = l
            .split_whitespace()
            .map(|s| s.parse::<f64>().map_err(|_| err(ln, format!("{s:?} is not a number"))))
            .collect::<Result<_, _>>()?;
        if vals.len() != sensors.len() {
            return Err(err(ln, format!("{} values for {} sensors", vals.len(), sensors.len())));
        }
        rows.push(vals);
        row_lines.push(ln);
    }
    Ok(SensorTable {
        sensors: table_sensors,
        rows,
        origin: RowOrigin::Lines {
            rows: row_lines,
            names: ln_names,
        },
    })
}

/// Turns a sensor table (of a `.dba` or a binary file) into fixes, positions
/// and currents. A table without any valid position is refused, or, with
/// `empty_ok` (a segment of a binary deployment, spent under water), gives no
/// records and a warning.
pub(crate) fn records(name: &str, table: &SensorTable, empty_ok: bool) -> Result<FileRecord, GliderError> {
    let err = |row: usize, m: String| table.row_error(name, row, m);
    let col = |s: &str| table.column(s);
    let need = |s: &str| {
        col(s).ok_or_else(|| {
            table.sensor_error(
                name,
                format!("missing sensor {s}: a Slocum flight file needs m_present_time, m_gps_lat, m_gps_lon (and m_water_vx, m_water_vy for currents)"),
            )
        })
    };
    let (it, iglat, iglon) = (need("m_present_time")?, need("m_gps_lat")?, need("m_gps_lon")?);
    let water = match (col("m_water_vx"), col("m_water_vy")) {
        (Some(x), Some(y)) => Some((x, y)),
        (None, None) => None,
        _ => {
            return Err(table.sensor_error(name, "m_water_vx and m_water_vy must both be present or both absent"));
        }
    };
    let dr = col("m_lat").zip(col("m_lon"));
    let waypoint = col("c_wpt_lat").zip(col("c_wpt_lon"));

    let mut rec = FileRecord::default();
    let mut dr_positions: Vec<Position> = Vec::new();
    let mut reports: Vec<(f64, f64, f64)> = Vec::new();
    let mut prev_t: Option<f64> = None;
    let mut rows = 0usize;
    for (ln, vals) in table.rows.iter().enumerate() {
        rows += 1;
        let t = vals[it];
        if !t.is_finite() {
            continue;
        }
        if let Some(p) = prev_t.filter(|&p| t <= p) {
            let what = if t == p { "repeats" } else { "is before" };
            return Err(err(
                ln,
                format!(
                    "m_present_time {} {what} the previous row's {}: times must increase",
                    iso8601_from_unix(t),
                    iso8601_from_unix(p)
                ),
            ));
        }
        prev_t = Some(t);
        let nmea = |i: usize, s: &str, limit: f64| -> Result<Option<f64>, GliderError> {
            let x = vals[i];
            if !x.is_finite() || x == NO_FIX || x == NO_FIX_F32 {
                return Ok(None);
            }
            degrees_from_nmea(x)
                .filter(|d| d.abs() <= limit)
                .map(Some)
                .ok_or_else(|| {
                    err(
                        ln,
                        format!(
                            "{s} = {x} is not a ±DDMM.mmm {} within ±{limit}°",
                            if limit == 90.0 { "latitude" } else { "longitude" }
                        ),
                    )
                })
        };
        if let (Some(la), Some(lo)) = (nmea(iglat, "m_gps_lat", 90.0)?, nmea(iglon, "m_gps_lon", 180.0)?) {
            let p = Position {
                t_unix_s: t,
                lat_deg: la,
                lon_deg: lo,
            };
            if rec.fixes.last().is_none_or(|q| (q.lat_deg, q.lon_deg) != (la, lo)) {
                rec.fixes.push(p);
            }
        }
        if let Some((ila, ilo)) = dr
            && let (Some(la), Some(lo)) = (nmea(ila, "m_lat", 90.0)?, nmea(ilo, "m_lon", 180.0)?)
        {
            dr_positions.push(Position {
                t_unix_s: t,
                lat_deg: la,
                lon_deg: lo,
            });
        }
        if let Some((ila, ilo)) = waypoint
            && let (Some(la), Some(lo)) = (nmea(ila, "c_wpt_lat", 90.0)?, nmea(ilo, "c_wpt_lon", 180.0)?)
            && (la, lo) != (0.0, 0.0)
            && rec.waypoints.last().is_none_or(|q| (q.lat_deg, q.lon_deg) != (la, lo))
        {
            rec.waypoints.push(Position {
                t_unix_s: t,
                lat_deg: la,
                lon_deg: lo,
            });
        }
        if let Some((ix, iy)) = water {
            let (u, v) = (vals[ix], vals[iy]);
            if u.is_finite() && v.is_finite() {
                if u.abs() > 10.0 || v.abs() > 10.0 {
                    return Err(err(
                        ln,
                        format!("m_water_vx, m_water_vy = {u}, {v} m/s is outside [-10, 10] m/s"),
                    ));
                }
                if reports.last().is_none_or(|&(_, pu, pv)| (pu, pv) != (u, v)) {
                    reports.push((t, u, v));
                }
            }
        }
    }
    if rec.fixes.is_empty() && dr_positions.is_empty() {
        let m = format!("no valid position: none of the {rows} rows has m_gps_lat and m_gps_lon (or m_lat and m_lon)");
        if !empty_ok {
            return Err(GliderError::file(name, m));
        }
        rec.warnings.push(m);
        return Ok(FileRecord {
            warnings: rec.warnings,
            ..FileRecord::default()
        });
    }

    // Surfacings: runs of fixes with gaps of at most SURFACING_GAP_S.
    let mut surfacings: Vec<(Position, Position)> = Vec::new();
    for f in &rec.fixes {
        match surfacings.last_mut() {
            Some((_, last)) if f.t_unix_s - last.t_unix_s <= SURFACING_GAP_S => *last = *f,
            _ => surfacings.push((*f, *f)),
        }
    }
    let mut unattributed = 0;
    // (surfacing, reports after the first, largest difference from the first, m/s)
    let mut revised: Vec<(usize, usize, f64)> = Vec::new();
    let mut last_k = None;
    for (t, u, v) in reports {
        let k = surfacings.partition_point(|(first, _)| first.t_unix_s <= t);
        // Surfacing k − 1 is the one whose first fix is the latest at or before the report.
        let Some((prev, this)) = k
            .checked_sub(2)
            .and_then(|j| Some((surfacings.get(j)?.1, surfacings.get(j + 1)?.0)))
        else {
            unattributed += 1;
            continue;
        };
        if last_k == Some(k)
            && let Some(first) = rec.currents.last()
        {
            let d = (u - first.u_m_s).hypot(v - first.v_m_s);
            match revised.last_mut() {
                Some((rk, n, most)) if *rk == k => {
                    *n += 1;
                    *most = most.max(d);
                }
                _ => revised.push((k, 1, d)),
            }
            continue;
        }
        last_k = Some(k);
        rec.currents.push(Current {
            t_unix_s: 0.5 * (prev.t_unix_s + this.t_unix_s),
            lat_deg: 0.5 * (prev.lat_deg + this.lat_deg),
            lon_deg: 0.5 * (prev.lon_deg + this.lon_deg),
            u_m_s: u,
            v_m_s: v,
        });
    }
    if unattributed > 0 {
        rec.warnings.push(format!(
            "skipped {unattributed} depth-averaged currents (m_water_vx/vy) reported before a second surfacing: no segment to refer them to"
        ));
    }
    for (k, n, most) in revised {
        let at = surfacings.get(k - 1).map_or(f64::NAN, |s| s.0.t_unix_s);
        rec.warnings.push(format!(
            "kept the first of {} reports of the depth-averaged current in the surfacing of {} (the later {} from it by up to {most:.4} m/s)",
            n + 1,
            iso8601_from_unix(at),
            if n == 1 { "one differs" } else { "ones differ" },
        ));
    }
    // Fixes first, so that at a shared time the fix is kept over the dead-reckoned position.
    let mut positions = rec.fixes.clone();
    positions.extend(dr_positions);
    positions.sort_by(|a, b| a.t_unix_s.total_cmp(&b.t_unix_s));
    positions.dedup_by(|b, a| a.t_unix_s == b.t_unix_s);
    rec.positions = positions;
    Ok(rec)
}
