//! What a glider deployment is, once read: positions along the segments, the
//! surfacing fixes, the depth-averaged currents, and the warnings of the
//! readers; and how the records of several files are combined (sorted by
//! time, duplicates removed, disagreements reported).

use crate::times::iso8601_from_unix;
use serde::{Deserialize, Serialize};

/// A position of the glider at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Position {
    /// Seconds since 1970-01-01T00:00:00Z.
    pub t_unix_s: f64,
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east (−180 to 180).
    pub lon_deg: f64,
}

/// The depth-averaged current of one underwater segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Current {
    /// Time the current is referred to (NGDAC `time_uv`: usually mid-segment), s since 1970-01-01T00:00:00Z.
    pub t_unix_s: f64,
    /// Latitude it is referred to, degrees north.
    pub lat_deg: f64,
    /// Longitude it is referred to, degrees east.
    pub lon_deg: f64,
    /// Eastward depth-averaged velocity, m/s.
    pub u_m_s: f64,
    /// Northward depth-averaged velocity, m/s.
    pub v_m_s: f64,
}

/// A glider deployment as read from one or more files, sorted by time.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Deployment {
    /// Every valid position along the segments (fixes included), by time.
    pub positions: Vec<Position>,
    /// The surfacing fixes, by time (how each format marks them: `docs/glider-files.md`).
    pub fixes: Vec<Position>,
    /// The depth-averaged currents, by time.
    pub currents: Vec<Current>,
    /// The waypoints the glider steered to (Slocum's `c_wpt_lat`/`c_wpt_lon`),
    /// each from the first time a file shows it, by time; empty when the files
    /// do not say where the glider was going.
    pub waypoints: Vec<Position>,
    /// What the readers skipped or resolved, one line each.
    pub warnings: Vec<String>,
}

impl Deployment {
    /// The waypoint in effect at `t_unix_s`: the last one shown at or before
    /// it, or the first one when the files show none before it.
    pub fn waypoint_at(&self, t_unix_s: f64) -> Option<Position> {
        let after = self.waypoints.partition_point(|w| w.t_unix_s <= t_unix_s);
        self.waypoints.get(after.saturating_sub(1)).copied()
    }
}

/// Two times closer than this are the same time, s.
pub const SAME_TIME_S: f64 = 1e-3;
/// Two coordinates closer than this are the same, degrees (≈ 0.1 mm).
pub const SAME_DEG: f64 = 1e-9;
/// Two velocities closer than this are the same, m/s.
pub const SAME_M_S: f64 = 1e-9;

/// At most this many disagreements between files are listed one by one.
const MAX_CONFLICT_LINES: usize = 20;

/// Distance between two positions, m (equirectangular; for messages).
pub fn distance_m(a: &Position, b: &Position) -> f64 {
    const R_M: f64 = 6_371_000.0;
    let lat = 0.5 * (a.lat_deg + b.lat_deg);
    let dx = (b.lon_deg - a.lon_deg).to_radians() * R_M * lat.to_radians().cos();
    let dy = (b.lat_deg - a.lat_deg).to_radians() * R_M;
    dx.hypot(dy)
}

fn same_position(a: &Position, b: &Position) -> bool {
    (a.lat_deg - b.lat_deg).abs() <= SAME_DEG && (a.lon_deg - b.lon_deg).abs() <= SAME_DEG
}

fn same_current(a: &Current, b: &Current) -> bool {
    (a.lat_deg - b.lat_deg).abs() <= SAME_DEG
        && (a.lon_deg - b.lon_deg).abs() <= SAME_DEG
        && (a.u_m_s - b.u_m_s).abs() <= SAME_M_S
        && (a.v_m_s - b.v_m_s).abs() <= SAME_M_S
}

/// The records of one file, each tagged with the file's index, before combining.
#[derive(Debug, Clone, Default)]
pub(crate) struct FileRecord {
    pub positions: Vec<Position>,
    pub fixes: Vec<Position>,
    pub currents: Vec<Current>,
    pub waypoints: Vec<Position>,
    /// Warnings about this file (without its name; the merge adds it).
    pub warnings: Vec<String>,
}

/// Sorts `(file, item)` by time (stably: ties keep the input order), drops
/// exact duplicates and keeps the first of items that disagree at the same
/// time. Returns the items, how many exact duplicates were dropped, and one
/// line per disagreement.
fn merge_sorted<T: Copy>(
    mut items: Vec<(usize, T)>,
    time: impl Fn(&T) -> f64,
    same: impl Fn(&T, &T) -> bool,
    describe: impl Fn(&T, &T) -> String,
    names: &[&str],
    what: &str,
) -> (Vec<T>, usize, Vec<String>) {
    items.sort_by(|a, b| time(&a.1).total_cmp(&time(&b.1)));
    let mut out: Vec<(usize, T)> = Vec::with_capacity(items.len());
    let (mut dropped, mut conflicts) = (0, Vec::new());
    for (file, item) in items {
        if let Some((kept_file, kept)) = out.last().filter(|(_, k)| (time(k) - time(&item)).abs() < SAME_TIME_S) {
            if same(kept, &item) {
                dropped += 1;
            } else {
                conflicts.push(format!(
                    "{} and {} disagree on the {what} at {} ({}); kept the one from {}",
                    names.get(*kept_file).copied().unwrap_or("?"),
                    names.get(file).copied().unwrap_or("?"),
                    iso8601_from_unix(time(&item)),
                    describe(kept, &item),
                    names.get(*kept_file).copied().unwrap_or("?"),
                ));
            }
            continue;
        }
        out.push((file, item));
    }
    (out.into_iter().map(|(_, t)| t).collect(), dropped, conflicts)
}

/// Combines the records of several files (`names[i]` is file `i`'s name).
pub(crate) fn merge(names: &[&str], files: Vec<FileRecord>) -> Deployment {
    let mut warnings = Vec::new();
    // The same warning from many files is reported once, with the files named.
    let mut grouped: Vec<(String, Vec<usize>)> = Vec::new();
    let (mut positions, mut fixes, mut currents, mut waypoints) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (i, f) in files.into_iter().enumerate() {
        for w in f.warnings {
            match grouped.iter_mut().find(|(m, _)| *m == w) {
                Some((_, idx)) => idx.push(i),
                None => grouped.push((w, vec![i])),
            }
        }
        positions.extend(f.positions.into_iter().map(|p| (i, p)));
        fixes.extend(f.fixes.into_iter().map(|p| (i, p)));
        currents.extend(f.currents.into_iter().map(|c| (i, c)));
        waypoints.extend(f.waypoints.into_iter().map(|w| (i, w)));
    }
    for (message, idx) in grouped {
        let shown: Vec<&str> = idx
            .iter()
            .take(3)
            .map(|&i| names.get(i).copied().unwrap_or("?"))
            .collect();
        let more = if idx.len() > 3 {
            format!(" and {} more", idx.len() - 3)
        } else {
            String::new()
        };
        let files = if idx.len() == 1 { "" } else { "s" };
        warnings.push(format!("{message} (file{files} {}{more})", shown.join(", ")));
    }
    let pos_describe = |a: &Position, b: &Position| format!("{:.0} m apart", distance_m(a, b));
    let (positions, dup_p, conf_p) = merge_sorted(
        positions,
        |p| p.t_unix_s,
        same_position,
        pos_describe,
        names,
        "position",
    );
    let (fixes, dup_f, conf_f) = merge_sorted(fixes, |p| p.t_unix_s, same_position, pos_describe, names, "fix");
    let (currents, dup_c, conf_c) = merge_sorted(
        currents,
        |c| c.t_unix_s,
        same_current,
        |a, b| {
            format!(
                "u, v = ({:.4}, {:.4}) and ({:.4}, {:.4}) m/s",
                a.u_m_s, a.v_m_s, b.u_m_s, b.v_m_s
            )
        },
        names,
        "depth-averaged current",
    );
    let (mut waypoints, _, conf_w) = merge_sorted(
        waypoints,
        |p| p.t_unix_s,
        same_position,
        pos_describe,
        names,
        "waypoint",
    );
    // Each file shows the waypoint at its first row: the same waypoint again is no change.
    waypoints.dedup_by(|b, a| same_position(b, a));
    for (n, what) in [
        (dup_p, "positions"),
        (dup_f, "fixes"),
        (dup_c, "depth-averaged currents"),
    ] {
        if n > 0 {
            warnings.push(format!("removed {n} duplicate {what} found in more than one file"));
        }
    }
    let conflicts: Vec<String> = conf_p.into_iter().chain(conf_f).chain(conf_c).chain(conf_w).collect();
    if conflicts.len() > MAX_CONFLICT_LINES {
        let more = conflicts.len() - MAX_CONFLICT_LINES;
        warnings.extend(conflicts.into_iter().take(MAX_CONFLICT_LINES));
        warnings.push(format!("… and {more} more disagreements between files"));
    } else {
        warnings.extend(conflicts);
    }
    Deployment {
        positions,
        fixes,
        currents,
        waypoints,
        warnings,
    }
}
