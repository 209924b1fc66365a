//! GIS exports read back with real parsers (`geojson`, `quick-xml`) and
//! compared with the run: every coordinate (back through the origin to local
//! metres) and every timestamp (against `start_time + t_s`); the Slocum
//! waypoint file against the goal and transect end; `start_time` validation.

use clpt_engine::base::geom::Vec2;
use clpt_engine::export::gis::{self, RELATIVE_TIME_NOTE, ddmm};
use clpt_engine::simulation::simulate::{Run, simulate};
use clpt_engine::{Scenario, presets};
use quick_xml::events::Event;
use time::OffsetDateTime;
use time::format_description::well_known::Rfc3339;

const START: &str = "2026-06-01T12:00:00Z";

/// The transect with sampled control (fixes), 24 h at 60 s.
fn scenario(start_time: Option<&str>) -> Scenario {
    let mut s = presets::preset("transect").unwrap();
    s.duration_s = 24.0 * 3600.0;
    s.dt_s = 60.0;
    s.surfacing_period_s = Some(3.0 * 3600.0);
    s.gps_noise_m = 10.0;
    s.start_time = start_time.map(String::from);
    s.prepare().expect("valid");
    s
}

fn local(s: &Scenario, lat: f64, lon: f64) -> Vec2 {
    s.origin.unwrap().local_from_lat_lon(lat, lon)
}

/// Positions and times of one series of the run.
fn series(run: &Run, name: &str) -> Vec<(f64, Vec2)> {
    match name {
        "virtual" => run.times_s.iter().copied().zip(run.virtual_m.iter().copied()).collect(),
        "real" => run.times_s.iter().copied().zip(run.real_m.iter().copied()).collect(),
        "predicted" => (0..run.len())
            .filter_map(|k| run.err_lin_m[k].map(|e| (run.times_s[k], run.virtual_m[k] + e)))
            .collect(),
        "fixes" => run.fixes.iter().map(|f| (f.t_s, f.position_m)).collect(),
        _ => panic!("no series {name}"),
    }
}

/// 7 decimals of a degree: within 1.2 cm.
const TOL_M: f64 = 0.012;

fn seconds_after_start(stamp: &str) -> f64 {
    let t = OffsetDateTime::parse(stamp, &Rfc3339).unwrap_or_else(|e| panic!("{stamp}: {e}"));
    (t - OffsetDateTime::parse(START, &Rfc3339).unwrap()).as_seconds_f64()
}

#[test]
fn geojson_reads_back_with_the_runs_coordinates_and_times() {
    for start in [Some(START), None] {
        let s = scenario(start);
        let run = simulate(&s).unwrap();
        let text = gis::to_geojson(&s, &run).unwrap();
        let gj: geojson::GeoJson = text.parse().expect("valid GeoJSON");
        let geojson::GeoJson::FeatureCollection(fc) = gj else {
            panic!("a FeatureCollection")
        };
        let raw: serde_json::Value = serde_json::from_str(&text).unwrap();
        if start.is_none() {
            assert_eq!(raw["time_reference"], RELATIVE_TIME_NOTE);
        }
        let (mut lines, mut fixes, mut marks) = (0, Vec::new(), Vec::new());
        for f in &fc.features {
            let props = f.properties.as_ref().unwrap();
            let name = props["name"].as_str().unwrap().to_string();
            match &f.geometry.as_ref().unwrap().value {
                geojson::Value::LineString(coords) => {
                    lines += 1;
                    let want = series(&run, &name);
                    assert_eq!(coords.len(), want.len(), "{name}");
                    let t_s = props["t_s"].as_array().unwrap();
                    for (k, (c, (t, p))) in coords.iter().zip(&want).enumerate() {
                        // RFC 7946: [longitude, latitude].
                        let q = local(&s, c[1], c[0]);
                        assert!((q - p).norm() < TOL_M, "{name}[{k}]: {q:?} vs {p:?}");
                        assert_eq!(t_s[k].as_f64().unwrap(), *t);
                    }
                    match start {
                        Some(_) => {
                            let times = props["coordTimes"].as_array().unwrap();
                            assert_eq!(times.len(), want.len());
                            for (stamp, (t, _)) in times.iter().zip(&want) {
                                assert!((seconds_after_start(stamp.as_str().unwrap()) - t).abs() < 1e-6);
                            }
                        }
                        None => assert!(!props.contains_key("coordTimes")),
                    }
                }
                geojson::Value::Point(c) if props["kind"] == "fix" => {
                    fixes.push((props.clone(), local(&s, c[1], c[0])))
                }
                geojson::Value::Point(c) => marks.push((name, local(&s, c[1], c[0]))),
                other => panic!("unexpected geometry {other:?}"),
            }
        }
        assert_eq!(lines, 3, "virtual, real and predicted tracks");
        let want = series(&run, "fixes");
        assert_eq!(fixes.len(), want.len());
        assert!(want.len() >= 8, "24 h of 3 h surfacings");
        for ((props, q), (t, p)) in fixes.iter().zip(&want) {
            assert!((q - p).norm() < TOL_M);
            assert_eq!(props["t_s"].as_f64().unwrap(), *t);
            assert_eq!(props.contains_key("time"), start.is_some());
        }
        assert_eq!(marks.len(), 2);
        assert!((marks[0].1 - Vec2::from(s.goal)).norm() < TOL_M && marks[0].0 == "goal");
        assert!((marks[1].1 - Vec2::from(s.transect_end.unwrap())).norm() < TOL_M);
    }
}

/// One XML element: `(path of element names, attributes, text)`.
type Element = (String, Vec<(String, String)>, String);

/// The elements of an XML document, in document order.
fn xml_elements(text: &str) -> Vec<Element> {
    let mut reader = quick_xml::Reader::from_str(text);
    let (mut stack, mut out): (Vec<String>, Vec<Element>) = (Vec::new(), Vec::new());
    let mut open: Vec<usize> = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => {
                stack.push(String::from_utf8(e.name().as_ref().to_vec()).unwrap());
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.normalized_value(quick_xml::XmlVersion::Explicit1_0)
                                .unwrap()
                                .into_owned(),
                        )
                    })
                    .collect();
                out.push((stack.join("/"), attrs, String::new()));
                open.push(out.len() - 1);
            }
            Event::Text(t) => {
                if let Some(&i) = open.last() {
                    out[i].2 += &t.decode().unwrap();
                }
            }
            Event::GeneralRef(r) => {
                if let Some(&i) = open.last() {
                    let name = String::from_utf8(r.as_ref().to_vec()).unwrap();
                    out[i].2 += match name.as_str() {
                        "amp" => "&",
                        "lt" => "<",
                        "gt" => ">",
                        "quot" => "\"",
                        "apos" => "'",
                        other => panic!("entity {other}"),
                    };
                }
            }
            Event::End(_) => {
                stack.pop();
                open.pop();
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert!(stack.is_empty(), "every element closed");
    out
}

#[test]
fn kml_reads_back_with_the_runs_coordinates_and_times() {
    for start in [Some(START), None] {
        let mut s = scenario(start);
        s.name = Some("Transect <A & B>".into());
        let run = simulate(&s).unwrap();
        let els = xml_elements(&gis::to_kml(&s, &run).unwrap());
        let text_of = |path: &str| -> Vec<String> { els.iter().filter(|e| e.0 == path).map(|e| e.2.clone()).collect() };
        assert_eq!(text_of("kml/Document/name"), vec!["Transect <A & B>".to_string()]);
        // Placemarks in order: the three tracks, the fixes, goal and end.
        let names = text_of("kml/Document/Placemark/name");
        assert_eq!(&names[..3], ["virtual", "real", "predicted"]);
        let fixes = series(&run, "fixes");
        assert_eq!(names.len(), 3 + fixes.len() + 2);
        // Split the track coordinates per placemark by counting: each track is the run's series.
        let mut offset = 0;
        let (coords, whens): (Vec<String>, Vec<String>) = match start {
            Some(_) => (
                text_of("kml/Document/Placemark/gx:Track/gx:coord"),
                text_of("kml/Document/Placemark/gx:Track/when"),
            ),
            None => {
                let blocks = text_of("kml/Document/Placemark/LineString/coordinates");
                assert_eq!(blocks.len(), 3);
                (
                    blocks
                        .iter()
                        .flat_map(|b| b.split_whitespace().map(String::from).collect::<Vec<_>>())
                        .collect(),
                    Vec::new(),
                )
            }
        };
        for name in ["virtual", "real", "predicted"] {
            let want = series(&run, name);
            for (k, (t, p)) in want.iter().enumerate() {
                let c = &coords[offset + k];
                let v: Vec<f64> = c.split([' ', ',']).map(|x| x.parse().unwrap()).collect();
                let q = local(&s, v[1], v[0]);
                assert!((q - p).norm() < TOL_M, "{name}[{k}]");
                if start.is_some() {
                    assert!((seconds_after_start(&whens[offset + k]) - t).abs() < 1e-6);
                }
            }
            offset += want.len();
        }
        assert_eq!(offset, coords.len());
        let points = text_of("kml/Document/Placemark/Point/coordinates");
        assert_eq!(points.len(), fixes.len() + 2);
        let stamps = text_of("kml/Document/Placemark/TimeStamp/when");
        assert_eq!(stamps.len(), if start.is_some() { fixes.len() } else { 0 });
        for (i, (t, p)) in fixes.iter().enumerate() {
            let v: Vec<f64> = points[i].split(',').map(|x| x.parse().unwrap()).collect();
            assert!((local(&s, v[1], v[0]) - p).norm() < TOL_M);
            if start.is_some() {
                assert!((seconds_after_start(&stamps[i]) - t).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn gpx_reads_back_with_the_runs_coordinates_and_times() {
    for start in [Some(START), None] {
        let s = scenario(start);
        let run = simulate(&s).unwrap();
        let text = gis::to_gpx(&s, &run).unwrap();
        let els = xml_elements(&text);
        assert!(els[0].0 == "gpx" && els[0].1.iter().any(|(k, v)| k == "version" && v == "1.1"));
        let trk_names: Vec<&str> = els
            .iter()
            .filter(|e| e.0 == "gpx/trk/name")
            .map(|e| e.2.as_str())
            .collect();
        assert_eq!(trk_names, ["virtual", "real", "predicted"]);
        let attr = |e: &Element, k: &str| -> f64 { e.1.iter().find(|a| a.0 == k).unwrap().1.parse().unwrap() };
        let trkpts: Vec<Vec2> = els
            .iter()
            .filter(|e| e.0 == "gpx/trk/trkseg/trkpt")
            .map(|e| local(&s, attr(e, "lat"), attr(e, "lon")))
            .collect();
        let times: Vec<String> = els
            .iter()
            .filter(|e| e.0 == "gpx/trk/trkseg/trkpt/time")
            .map(|e| e.2.clone())
            .collect();
        let rel: Vec<f64> = els
            .iter()
            .filter(|e| e.0 == "gpx/trk/trkseg/trkpt/extensions/clpt:t_s")
            .map(|e| e.2.parse().unwrap())
            .collect();
        let want: Vec<(f64, Vec2)> = ["virtual", "real", "predicted"]
            .iter()
            .flat_map(|n| series(&run, n))
            .collect();
        assert_eq!(trkpts.len(), want.len());
        assert_eq!(rel.len(), want.len());
        assert_eq!(times.len(), if start.is_some() { want.len() } else { 0 });
        for (k, (t, p)) in want.iter().enumerate() {
            assert!((trkpts[k] - p).norm() < TOL_M, "trkpt {k}");
            assert_eq!(rel[k], *t);
            if start.is_some() {
                assert!((seconds_after_start(&times[k]) - t).abs() < 1e-6);
            }
        }
        // Waypoints: goal, transect end, then the fixes.
        let wpts: Vec<&Element> = els.iter().filter(|e| e.0 == "gpx/wpt").collect();
        let fixes = series(&run, "fixes");
        assert_eq!(wpts.len(), 2 + fixes.len());
        assert!((local(&s, attr(wpts[0], "lat"), attr(wpts[0], "lon")) - Vec2::from(s.goal)).norm() < TOL_M);
        for (w, (_, p)) in wpts[2..].iter().zip(&fixes) {
            assert!((local(&s, attr(w, "lat"), attr(w, "lon")) - p).norm() < TOL_M);
        }
        let desc = &els.iter().find(|e| e.0 == "gpx/metadata/desc").unwrap().2;
        if start.is_none() {
            assert_eq!(desc, RELATIVE_TIME_NOTE);
        }
    }
}

/// `DDMM.mmm` back to degrees.
fn from_ddmm(text: &str) -> f64 {
    let v: f64 = text.parse().unwrap();
    let a = v.abs();
    let d = (a / 100.0).floor();
    (d + (a - 100.0 * d) / 60.0).copysign(v)
}

#[test]
fn slocum_waypoints_are_the_goal_and_transect_end_in_ddmm() {
    assert_eq!(ddmm(-78.55), "-7833.000");
    assert_eq!(ddmm(33.4), "3324.000");
    assert_eq!(
        ddmm(33.999_999_9),
        "3400.000",
        "minutes that round to 60 carry into the degrees"
    );
    assert_eq!(ddmm(-0.5), "-30.000");
    assert_eq!(ddmm(12.0 + 7.5 / 60.0), "1207.500");
    for name in ["transect", "simulation-1"] {
        let s = presets::preset(name).unwrap();
        let text = gis::to_slocum_goto(&s).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "behavior_name=goto_list");
        let arg = |key: &str| -> f64 {
            let l = lines
                .iter()
                .find(|l| l.trim_start().starts_with(&format!("b_arg: {key}")))
                .unwrap();
            l.split('#')
                .next()
                .unwrap()
                .split_whitespace()
                .last()
                .unwrap()
                .parse()
                .unwrap()
        };
        let a = lines.iter().position(|l| *l == "<start:waypoints>").unwrap();
        let b = lines.iter().position(|l| *l == "<end:waypoints>").unwrap();
        let wpts: Vec<(f64, f64)> = lines[a + 1..b]
            .iter()
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                let v: Vec<&str> = l.split('#').next().unwrap().split_whitespace().collect();
                (from_ddmm(v[1]), from_ddmm(v[0]))
            })
            .collect();
        assert_eq!(arg("num_waypoints(nodim)") as usize, wpts.len());
        assert_eq!(arg("list_when_wpt_dist(m)"), s.arrival_radius_m);
        let mut want = vec![Vec2::from(s.goal)];
        want.extend(s.transect_end.map(Vec2::from));
        assert_eq!(wpts.len(), want.len(), "{name}");
        assert_eq!(arg("num_legs_to_run(nodim)"), if want.len() > 1 { -1.0 } else { -2.0 });
        for ((lat, lon), p) in wpts.iter().zip(&want) {
            // 0.001 minute of arc is under 2 m.
            assert!((local(&s, *lat, *lon) - p).norm() < 2.0, "{name}: {lat}, {lon}");
        }
    }
}

#[test]
fn start_time_is_validated_and_exports_need_an_origin() {
    let mut s = scenario(Some("2026-06-01T14:00:00+02:00"));
    assert_eq!(
        s.start_time_utc().unwrap().unwrap(),
        OffsetDateTime::parse(START, &Rfc3339).unwrap(),
        "offsets are converted to UTC"
    );
    for bad in [
        "2026-13-01T00:00:00Z",
        "2026-06-01T12:00:00",
        "yesterday",
        "1800-01-01T00:00:00Z",
    ] {
        s.start_time = Some(bad.into());
        let e = s.prepare().expect_err(bad);
        assert_eq!(e.field(), "start_time", "{bad}: {e}");
    }
    let mut s = scenario(None);
    let run = simulate(&s).unwrap();
    s.origin = None;
    for e in [
        gis::to_geojson(&s, &run).unwrap_err(),
        gis::to_kml(&s, &run).unwrap_err(),
        gis::to_gpx(&s, &run).unwrap_err(),
        gis::to_slocum_goto(&s).unwrap_err(),
    ] {
        assert_eq!(e.field(), "origin");
    }
}
