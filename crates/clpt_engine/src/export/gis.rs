//! GIS export of a run (the project's `docs/gis.md`): the virtual, real and
//! predicted tracks and the GPS fixes as GeoJSON (RFC 7946), KML 2.2 and GPX
//! 1.1, and the goal or transect as a Slocum glider waypoint file
//! (`goto_l10.ma` style, DDMM.mmm coordinates).
//!
//! Positions go from the local frame to WGS84 latitude/longitude through the
//! scenario's `origin` (the equirectangular [`GeoOrigin`]); coordinates are
//! written with 7 decimals of a degree (about 1 cm). Times: with the
//! scenario's `start_time`, absolute UTC timestamps (RFC 3339); without it,
//! relative seconds from the run's start only, and each file says so.
//!
//! The writers are plain string building (the formats are small and fixed);
//! the tests read every file back with real parsers.

use crate::base::error::ScenarioError;
use crate::base::geom::{GeoOrigin, Vec2};
use crate::scenario::Scenario;
use crate::simulation::simulate::Run;
use serde_json::{Value, json};
use std::fmt::Write as _;
use time::OffsetDateTime;
use time::format_description::well_known::Rfc3339;

/// What the files say about their times when the scenario has no `start_time`.
pub const RELATIVE_TIME_NOTE: &str = "the scenario has no start_time: times are relative seconds from the run's \
start (t_s), and no absolute timestamps are written";

/// One exported series of positions.
struct Track {
    name: &'static str,
    description: &'static str,
    /// `(t_s, lat_deg, lon_deg)`.
    points: Vec<(f64, f64, f64)>,
}

/// What every writer needs: the origin, the tracks, fixes, goal and times.
struct Export {
    title: String,
    start: Option<OffsetDateTime>,
    tracks: Vec<Track>,
    /// `(t_s, lat_deg, lon_deg)`.
    fixes: Vec<(f64, f64, f64)>,
    /// `(name, lat_deg, lon_deg)`: the goal and the transect end.
    marks: Vec<(&'static str, f64, f64)>,
}

fn origin_of(s: &Scenario) -> Result<GeoOrigin, ScenarioError> {
    s.origin.ok_or_else(|| {
        ScenarioError::invalid(
            "origin",
            "a GIS export needs the scenario's geographic origin (origin.lat_deg, origin.lon_deg)",
        )
    })
}

impl Export {
    fn new(s: &Scenario, run: &Run) -> Result<Self, ScenarioError> {
        let origin = origin_of(s)?;
        let start = s.start_time_utc()?;
        let geo = |p: Vec2| origin.lat_lon_from_local(p);
        let series = |pts: &mut dyn Iterator<Item = (f64, Vec2)>| -> Vec<(f64, f64, f64)> {
            pts.map(|(t, p)| {
                let (lat, lon) = geo(p);
                (t, lat, lon)
            })
            .collect()
        };
        let times = &run.times_s;
        let tracks = vec![
            Track {
                name: "virtual",
                description: "virtual glider (model flow F_M only)",
                points: series(&mut times.iter().copied().zip(run.virtual_m.iter().copied())),
            },
            Track {
                name: "real",
                description: "real glider (model flow plus bias)",
                points: series(&mut times.iter().copied().zip(run.real_m.iter().copied())),
            },
            Track {
                name: "predicted",
                description: "predicted real position: virtual plus linearized error (while the linearization holds)",
                points: series(
                    &mut (0..run.len()).filter_map(|k| run.err_lin_m[k].map(|e| (times[k], run.virtual_m[k] + e))),
                ),
            },
        ];
        let fixes = series(&mut run.fixes.iter().map(|f| (f.t_s, f.position_m)));
        let mut marks = Vec::new();
        let (lat, lon) = geo(Vec2::from(s.goal));
        marks.push(("goal", lat, lon));
        if let Some(end) = s.transect_end {
            let (lat, lon) = geo(Vec2::from(end));
            marks.push(("transect_end", lat, lon));
        }
        Ok(Self {
            title: s.name.clone().unwrap_or_else(|| "CLPT run".into()),
            start,
            tracks,
            fixes,
            marks,
        })
    }

    /// RFC 3339 UTC timestamp of `t_s`, when the scenario has a start time.
    fn stamp(&self, t_s: f64) -> Option<String> {
        let t = self.start?.checked_add(time::Duration::seconds_f64(t_s))?;
        t.format(&Rfc3339).ok()
    }

    fn time_note(&self) -> String {
        match self.start.and_then(|t| t.format(&Rfc3339).ok()) {
            Some(t0) => format!("t = 0 of the run is {t0} (UTC)"),
            None => RELATIVE_TIME_NOTE.into(),
        }
    }
}

/// Degrees rounded to 7 decimals (about 1 cm).
fn deg(v: f64) -> f64 {
    (v * 1e7).round() / 1e7
}

fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// GeoJSON (RFC 7946): a FeatureCollection of the three tracks (LineStrings
/// with `t_s` and, with a start time, `coordTimes` in their properties), the
/// fixes and the goal/transect end (Points), `[lon, lat]` in WGS84.
pub fn to_geojson(s: &Scenario, run: &Run) -> Result<String, ScenarioError> {
    let ex = Export::new(s, run)?;
    let mut features = Vec::new();
    for tr in &ex.tracks {
        if tr.points.len() < 2 {
            continue;
        }
        let coords: Vec<Value> = tr.points.iter().map(|&(_, la, lo)| json!([deg(lo), deg(la)])).collect();
        let mut props = json!({
            "name": tr.name,
            "description": tr.description,
            "t_s": tr.points.iter().map(|p| p.0).collect::<Vec<_>>(),
        });
        if ex.start.is_some() {
            props["coordTimes"] = tr.points.iter().map(|p| ex.stamp(p.0)).collect::<Vec<_>>().into();
        }
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": coords},
            "properties": props,
        }));
    }
    for (i, &(t, la, lo)) in ex.fixes.iter().enumerate() {
        let mut props = json!({"name": format!("fix {i}"), "kind": "fix", "t_s": t});
        if let Some(stamp) = ex.stamp(t) {
            props["time"] = stamp.into();
        }
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [deg(lo), deg(la)]},
            "properties": props,
        }));
    }
    for &(name, la, lo) in &ex.marks {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [deg(lo), deg(la)]},
            "properties": {"name": name, "kind": name},
        }));
    }
    let fc = json!({
        "type": "FeatureCollection",
        "name": ex.title,
        "time_reference": ex.time_note(),
        "features": features,
    });
    Ok(format!("{fc}\n"))
}

/// KML 2.2: a Document with one Placemark per track (a `gx:Track` with
/// `when` timestamps when the scenario has a start time, else a LineString),
/// and Placemarks for the fixes and the goal/transect end.
pub fn to_kml(s: &Scenario, run: &Run) -> Result<String, ScenarioError> {
    let ex = Export::new(s, run)?;
    let mut k = String::new();
    k += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    k += "<kml xmlns=\"http://www.opengis.net/kml/2.2\" xmlns:gx=\"http://www.google.com/kml/ext/2.2\">\n<Document>\n";
    let _ = writeln!(k, "<name>{}</name>", xml_escape(&ex.title));
    let _ = writeln!(k, "<description>{}</description>", xml_escape(&ex.time_note()));
    for tr in &ex.tracks {
        if tr.points.len() < 2 {
            continue;
        }
        let _ = writeln!(
            k,
            "<Placemark>\n<name>{}</name>\n<description>{}</description>",
            tr.name,
            xml_escape(tr.description)
        );
        if ex.start.is_some() {
            k += "<gx:Track>\n";
            for &(t, ..) in &tr.points {
                let _ = writeln!(k, "<when>{}</when>", ex.stamp(t).unwrap_or_default());
            }
            for &(_, la, lo) in &tr.points {
                let _ = writeln!(k, "<gx:coord>{} {} 0</gx:coord>", deg(lo), deg(la));
            }
            k += "</gx:Track>\n";
        } else {
            k += "<LineString>\n<coordinates>\n";
            for &(_, la, lo) in &tr.points {
                let _ = writeln!(k, "{},{},0", deg(lo), deg(la));
            }
            k += "</coordinates>\n</LineString>\n";
        }
        k += "</Placemark>\n";
    }
    for (i, &(t, la, lo)) in ex.fixes.iter().enumerate() {
        let _ = writeln!(
            k,
            "<Placemark>\n<name>fix {i}</name>\n<description>t_s = {t}</description>"
        );
        if let Some(stamp) = ex.stamp(t) {
            let _ = writeln!(k, "<TimeStamp><when>{stamp}</when></TimeStamp>");
        }
        let _ = writeln!(
            k,
            "<Point><coordinates>{},{},0</coordinates></Point>\n</Placemark>",
            deg(lo),
            deg(la)
        );
    }
    for &(name, la, lo) in &ex.marks {
        let _ = writeln!(
            k,
            "<Placemark>\n<name>{name}</name>\n<Point><coordinates>{},{},0</coordinates></Point>\n</Placemark>",
            deg(lo),
            deg(la)
        );
    }
    k += "</Document>\n</kml>\n";
    Ok(k)
}

/// GPX 1.1: waypoints for the goal/transect end and the fixes, one track per
/// series; `time` elements (UTC) when the scenario has a start time. Every
/// point also carries its relative time as `<extensions><clpt:t_s>`.
pub fn to_gpx(s: &Scenario, run: &Run) -> Result<String, ScenarioError> {
    let ex = Export::new(s, run)?;
    let mut g = String::new();
    g += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    g += "<gpx version=\"1.1\" creator=\"CLPT Lab\" xmlns=\"http://www.topografix.com/GPX/1/1\" \
          xmlns:clpt=\"https://example.invalid/clpt-lab/gpx/1\">\n";
    let _ = writeln!(
        g,
        "<metadata><name>{}</name><desc>{}</desc>{}</metadata>",
        xml_escape(&ex.title),
        xml_escape(&ex.time_note()),
        ex.stamp(0.0).map(|t| format!("<time>{t}</time>")).unwrap_or_default()
    );
    let point = |g: &mut String, tag: &str, t: f64, la: f64, lo: f64, name: Option<&str>| {
        let _ = write!(g, "<{tag} lat=\"{}\" lon=\"{}\">", deg(la), deg(lo));
        if let Some(stamp) = ex.stamp(t) {
            let _ = write!(g, "<time>{stamp}</time>");
        }
        if let Some(n) = name {
            let _ = write!(g, "<name>{}</name>", xml_escape(n));
        }
        let _ = writeln!(g, "<extensions><clpt:t_s>{t}</clpt:t_s></extensions></{tag}>");
    };
    for &(name, la, lo) in &ex.marks {
        let _ = writeln!(
            g,
            "<wpt lat=\"{}\" lon=\"{}\"><name>{name}</name></wpt>",
            deg(la),
            deg(lo)
        );
    }
    for (i, &(t, la, lo)) in ex.fixes.iter().enumerate() {
        point(&mut g, "wpt", t, la, lo, Some(&format!("fix {i}")));
    }
    for tr in &ex.tracks {
        if tr.points.len() < 2 {
            continue;
        }
        let _ = writeln!(
            g,
            "<trk><name>{}</name><desc>{}</desc><trkseg>",
            tr.name,
            xml_escape(tr.description)
        );
        for &(t, la, lo) in &tr.points {
            point(&mut g, "trkpt", t, la, lo, None);
        }
        g += "</trkseg></trk>\n";
    }
    g += "</gpx>\n";
    Ok(g)
}

/// A coordinate in the Slocum `DDMM.mmm` form: degrees × 100 plus minutes,
/// signed (west and south negative), minutes to 3 decimals.
pub fn ddmm(deg_value: f64) -> String {
    let thousandths = (deg_value.abs() * 60_000.0).round() as u64;
    let (d, m) = (thousandths / 60_000, thousandths % 60_000);
    let sign = if deg_value < 0.0 && thousandths > 0 { "-" } else { "" };
    format!("{sign}{}.{:03}", d * 100 + m / 1000, m % 1000)
}

/// A Slocum glider `goto_list` behaviour file (`goto_l10.ma` style): the goal
/// (station keeping: one waypoint, traversed once) or the transect (goal then
/// transect end, looped), `list_when_wpt_dist` = the arrival radius.
pub fn to_slocum_goto(s: &Scenario) -> Result<String, ScenarioError> {
    let origin = origin_of(s)?;
    let mut wpts = vec![("goal", origin.lat_lon_from_local(Vec2::from(s.goal)))];
    if let Some(end) = s.transect_end {
        wpts.push(("transect end", origin.lat_lon_from_local(Vec2::from(end))));
    }
    let (legs, legs_note) = if wpts.len() > 1 {
        (-1, "loop forever (transect)")
    } else {
        (-2, "traverse the list once (station keeping at the goal)")
    };
    let mut m = String::new();
    m += "behavior_name=goto_list\n";
    let _ = writeln!(m, "# goto_l10.ma written by CLPT Lab (clpt export --format slocum)");
    let _ = writeln!(
        m,
        "# scenario: {}",
        s.name.as_deref().unwrap_or("unnamed").replace('\n', " ")
    );
    m += "# coordinates DDMM.mmm (degrees*100 + minutes), west and south negative\n";
    m += "<start:b_arg>\n";
    let _ = writeln!(m, "    b_arg: num_legs_to_run(nodim) {legs}  # {legs_note}");
    m += "    b_arg: start_when(enum) 0  # BAW_IMMEDIATELY\n";
    m += "    b_arg: list_stop_when(enum) 7  # BAW_WHEN_WPT_DIST\n";
    let _ = writeln!(
        m,
        "    b_arg: list_when_wpt_dist(m) {}  # the scenario's arrival radius (at least 10 m, the behaviour's minimum)",
        s.arrival_radius_m.max(10.0)
    );
    m += "    b_arg: initial_wpt(enum) 0  # the goal first\n";
    let _ = writeln!(m, "    b_arg: num_waypoints(nodim) {}", wpts.len());
    m += "<end:b_arg>\n<start:waypoints>\n#  LON         LAT\n";
    for (name, (lat, lon)) in wpts {
        let _ = writeln!(m, "{:>12} {:>11}  # {name}", ddmm(lon), ddmm(lat));
    }
    m += "<end:waypoints>\n";
    Ok(m)
}
