//! IOOS glider DAC (NGDAC v2 and v3) NetCDF files: one profile per file, read
//! from bytes in memory (NetCDF-3 classic or NetCDF-4).
//!
//! - Positions: `time(time)`, `lat(time)`, `lon(time)`; an index is skipped when
//!   any of them is a fill value (`_FillValue`, `missing_value`, outside
//!   `valid_min`/`valid_max`), or when `lat_qc`/`lon_qc` flag it bad (3, 4) or
//!   missing (9). Valid times must increase strictly within a file.
//! - Surfacing fixes (the format has no "fix" flag; see `docs/glider-files.md`):
//!   when `lat_qc`/`lon_qc` mark some positions as interpolated (flag 8, as the
//!   spec's "values may be interpolated between measured GPS fixes" invites),
//!   the fixes are the valid positions not so marked. Otherwise the fixes are
//!   the first and the last valid position of the file, each only if the glider
//!   was at the surface there: `depth` (or else `pressure`, dbar ≈ m) at most
//!   [`SURFACE_DEPTH_M`], or not known at that index.
//! - The segment's depth-averaged current: `time_uv`, `lat_uv`, `lon_uv`, `u`,
//!   `v` (scalars in a profile file; any shape of equal size is read element by
//!   element), skipped where any is a fill value.

use crate::error::GliderError;
use crate::record::{Current, FileRecord, Position};
use crate::times::{CfTimeUnits, iso8601_from_unix};
use clpt_ocean::nc::Nc;

/// An end of a profile is a surfacing fix only if the glider was at most this deep there, m.
pub const SURFACE_DEPTH_M: f64 = 1.0;

/// QC flag of the IOOS flag table: interpolated value.
const QC_INTERPOLATED: f64 = 8.0;
/// QC flags that make a position unusable: bad but correctable, bad, missing.
const QC_REJECT: [f64; 3] = [3.0, 4.0, 9.0];

/// The depth-averaged-current variables, all or none.
const UV_VARS: [&str; 5] = ["time_uv", "lat_uv", "lon_uv", "u", "v"];

/// True when `bytes` start like a NetCDF file (classic `CDF\x01/\x02/\x05` or HDF5).
pub fn looks_like_netcdf(bytes: &[u8]) -> bool {
    bytes.starts_with(b"CDF\x01")
        || bytes.starts_with(b"CDF\x02")
        || bytes.starts_with(b"CDF\x05")
        || bytes.starts_with(b"\x89HDF\r\n\x1a\n")
}

struct Reader<'a> {
    nc: Nc,
    name: &'a str,
}

impl Reader<'_> {
    fn err(&self, message: impl Into<String>) -> GliderError {
        GliderError::file(self.name, message)
    }

    fn has(&self, var: &str) -> bool {
        self.nc.variable(var).is_some()
    }

    /// The variable's values, flattened, with fill values as NaN.
    fn masked(&self, var: &str) -> Result<Vec<f64>, GliderError> {
        self.nc
            .read_all(var)
            .map_err(|e| self.err(format!("cannot be read: {e}")))
    }

    /// The variable's raw values (no masking), flattened.
    fn raw(&self, var: &str) -> Result<Vec<f64>, GliderError> {
        self.nc
            .read_all_stored(var)
            .map_err(|e| self.err(format!("cannot be read: {e}")))
    }

    /// A time variable as seconds since 1970-01-01T00:00:00Z (NaN where it is a fill value).
    fn times(&self, var: &str) -> Result<Vec<f64>, GliderError> {
        let v = self
            .nc
            .variable(var)
            .ok_or_else(|| self.err(format!("missing variable {var}")))?;
        let units = v.attribute("units").and_then(|a| a.value.as_string()).ok_or_else(|| {
            self.err(format!(
                "variable {var} has no units attribute (NGDAC: \"seconds since 1970-01-01T00:00:00Z\")"
            ))
        })?;
        let cf = CfTimeUnits::parse(&units).map_err(|m| self.err(format!("variable {var}: {m}")))?;
        Ok(self.masked(var)?.into_iter().map(|x| cf.to_unix_s(x)).collect())
    }
}

/// Reads one NGDAC file from its bytes; `name` is used in messages.
pub(crate) fn read(name: &str, bytes: &[u8]) -> Result<FileRecord, GliderError> {
    if bytes.len() < 32 {
        return Err(GliderError::file(
            name,
            format!("{} bytes is too short for a NetCDF file (truncated?)", bytes.len()),
        ));
    }
    // Its message reads "not a readable NetCDF file: <why>".
    let nc = Nc::from_bytes(bytes).map_err(|e| GliderError::file(name, format!("{e} (truncated or corrupted?)")))?;
    let r = Reader { nc, name };
    for var in ["time", "lat", "lon"] {
        if !r.has(var) {
            return Err(r.err(format!(
                "missing variable {var}: an NGDAC glider file has time, lat and lon along the profile \
                 and time_uv, lat_uv, lon_uv, u, v for the segment"
            )));
        }
    }
    let time = r.times("time")?;
    let lat = r.masked("lat")?;
    let lon = r.masked("lon")?;
    for (var, v) in [("lat", &lat), ("lon", &lon)] {
        if v.len() != time.len() {
            return Err(r.err(format!(
                "variable {var} has {} values but time has {}: they must share the time dimension",
                v.len(),
                time.len()
            )));
        }
    }
    // Optional QC flags of the positions (raw: their own fill value is not a flag we use).
    let qc = |var: &str| -> Result<Option<Vec<f64>>, GliderError> {
        if !r.has(var) {
            return Ok(None);
        }
        let q = r.raw(var)?;
        Ok((q.len() == time.len()).then_some(q))
    };
    let (lat_qc, lon_qc) = (qc("lat_qc")?, qc("lon_qc")?);
    let flag = |q: &Option<Vec<f64>>, i: usize| q.as_ref().and_then(|q| q.get(i).copied());

    let mut rec = FileRecord::default();
    let mut index = Vec::new();
    let mut rejected_qc = 0;
    for i in 0..time.len() {
        let (t, la, lo) = (time[i], lat[i], lon[i]);
        if !(t.is_finite() && la.is_finite() && lo.is_finite()) {
            continue;
        }
        if [flag(&lat_qc, i), flag(&lon_qc, i)]
            .iter()
            .any(|f| f.is_some_and(|f| QC_REJECT.contains(&f)))
        {
            rejected_qc += 1;
            continue;
        }
        if !(-90.0..=90.0).contains(&la) {
            return Err(r.err(format!("lat[{i}] = {la} is outside [-90, 90] degrees")));
        }
        if !(-180.0..=360.0).contains(&lo) {
            return Err(r.err(format!("lon[{i}] = {lo} is outside [-180, 360] degrees")));
        }
        let lo = if lo > 180.0 { lo - 360.0 } else { lo };
        if let Some(prev) = rec.positions.last() {
            let prev_t: f64 = prev.t_unix_s;
            if t <= prev_t {
                let what = if t == prev_t { "repeats" } else { "is before" };
                return Err(r.err(format!(
                    "time[{i}] = {} {what} the previous valid time {}: times must increase within a file",
                    iso8601_from_unix(t),
                    iso8601_from_unix(prev_t)
                )));
            }
        }
        rec.positions.push(Position {
            t_unix_s: t,
            lat_deg: la,
            lon_deg: lo,
        });
        index.push(i);
    }
    if rec.positions.is_empty() {
        return Err(r.err(format!(
            "no valid position: at each of the {} times, time, lat or lon is a fill value{}",
            time.len(),
            if rejected_qc > 0 { " or flagged bad" } else { "" }
        )));
    }
    if rejected_qc > 0 {
        rec.warnings.push(format!(
            "skipped {rejected_qc} positions flagged bad or missing by lat_qc/lon_qc"
        ));
    }

    // Surfacing fixes.
    let interpolated = |i: usize| [flag(&lat_qc, i), flag(&lon_qc, i)].contains(&Some(QC_INTERPOLATED));
    if index.iter().any(|&i| interpolated(i)) {
        rec.fixes = rec
            .positions
            .iter()
            .zip(&index)
            .filter(|(_, i)| !interpolated(**i))
            .map(|(p, _)| *p)
            .collect();
    } else {
        let depth = if r.has("depth") {
            Some(r.masked("depth")?)
        } else if r.has("pressure") {
            Some(r.masked("pressure")?)
        } else {
            None
        };
        let at_surface = |i: usize| {
            depth
                .as_ref()
                .and_then(|d| d.get(i).copied())
                .filter(|d| d.is_finite())
                .is_none_or(|d| d <= SURFACE_DEPTH_M)
        };
        let n = rec.positions.len();
        let ends: &[usize] = if n == 1 { &[0] } else { &[0, n - 1] };
        for &k in ends {
            if at_surface(index[k]) {
                rec.fixes.push(rec.positions[k]);
            }
        }
    }

    // The segment's depth-averaged current.
    let present: Vec<&str> = UV_VARS.iter().copied().filter(|v| r.has(v)).collect();
    if present.is_empty() {
        rec.warnings
            .push("no depth-averaged current variables (time_uv, lat_uv, lon_uv, u, v)".to_string());
        return Ok(rec);
    }
    if present.len() < UV_VARS.len() {
        let missing: Vec<&str> = UV_VARS.iter().copied().filter(|v| !present.contains(v)).collect();
        return Err(r.err(format!(
            "missing variable {}: the depth-averaged current needs all of time_uv, lat_uv, lon_uv, u, v",
            missing.join(", ")
        )));
    }
    let t_uv = r.times("time_uv")?;
    let cols = [r.masked("lat_uv")?, r.masked("lon_uv")?, r.masked("u")?, r.masked("v")?];
    for (var, c) in ["lat_uv", "lon_uv", "u", "v"].iter().zip(&cols) {
        if c.len() != t_uv.len() {
            return Err(r.err(format!(
                "variable {var} has {} values but time_uv has {}",
                c.len(),
                t_uv.len()
            )));
        }
    }
    for i in 0..t_uv.len() {
        let (t, la, lo, u, v) = (t_uv[i], cols[0][i], cols[1][i], cols[2][i], cols[3][i]);
        if ![t, la, lo, u, v].iter().all(|x| x.is_finite()) {
            continue;
        }
        if !(-90.0..=90.0).contains(&la) {
            return Err(r.err(format!("lat_uv = {la} is outside [-90, 90] degrees")));
        }
        if !(-180.0..=360.0).contains(&lo) {
            return Err(r.err(format!("lon_uv = {lo} is outside [-180, 360] degrees")));
        }
        for (var, x) in [("u", u), ("v", v)] {
            if x.abs() > 10.0 {
                return Err(r.err(format!("{var} = {x} m/s is outside [-10, 10] m/s")));
            }
        }
        rec.currents.push(Current {
            t_unix_s: t,
            lat_deg: la,
            lon_deg: if lo > 180.0 { lo - 360.0 } else { lo },
            u_m_s: u,
            v_m_s: v,
        });
    }
    if rec.currents.is_empty() {
        rec.warnings
            .push("no depth-averaged current: time_uv, lat_uv, lon_uv, u or v is a fill value".to_string());
    }
    Ok(rec)
}
