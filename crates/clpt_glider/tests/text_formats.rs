//! The ERDDAP CSV and Slocum `.dba` readers on the hand-written files of
//! `data/text/` (their layout and every expected value are worked out in
//! `data/text/README.md`), and their refusals.

use clpt_glider::dba::degrees_from_nmea;
use clpt_glider::times::unix_from_iso8601;
use clpt_glider::{Format, GliderError, detect_format, read_file};

const CSV: &[u8] = include_bytes!("data/text/deployment.csv");
const DBA: &[u8] = include_bytes!("data/text/unit_541-2026-335-0-0.dba");
/// 2026-12-01T06:00:00Z.
const T0: f64 = 1_796_104_800.0;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn erddap_csv_positions_fixes_and_currents() {
    assert_eq!(detect_format("deployment.csv", CSV).unwrap(), Format::ErddapCsv);
    let d = read_file("deployment.csv", CSV).unwrap();
    let times: Vec<f64> = d.positions.iter().map(|p| p.t_unix_s - T0).collect();
    assert_eq!(times, vec![0.0, 12_240.0, 12_600.0, 24_840.0]);
    assert_eq!((d.positions[1].lat_deg, d.positions[1].lon_deg), (33.4533, -78.839));
    assert_eq!(d.fixes, d.positions, "every distinct CSV position is a fix");
    assert_eq!(d.currents.len(), 2);
    let c = &d.currents[0];
    assert_eq!(c.t_unix_s, T0 + 6120.0);
    assert_eq!(
        (c.lat_deg, c.lon_deg, c.u_m_s, c.v_m_s),
        (33.45165, -78.8445, 0.112, -0.046)
    );
    assert_eq!(d.currents[1].t_unix_s, T0 + 18_720.0);
    assert_eq!((d.currents[1].u_m_s, d.currents[1].v_m_s), (0.249, -0.007));
    assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
    assert!(d.warnings[0].contains("skipped 1 rows"));
}

#[test]
fn erddap_csv_without_units_row_or_currents() {
    let text = "time,latitude,longitude\n2026-12-01T06:00:00Z,33.45,-78.85\n2026-12-01T07:00:00Z,33.46,281.0\n";
    let d = read_file("plain.csv", text.as_bytes()).unwrap();
    assert_eq!(d.positions.len(), 2);
    assert_eq!(
        d.positions[1].lon_deg,
        281.0 - 360.0,
        "0–360 longitudes are folded to ±180"
    );
    assert!(d.currents.is_empty());
}

fn csv_error(text: &str) -> String {
    match read_file("bad.csv", text.as_bytes()) {
        Err(e) => {
            let m = e.to_string();
            assert_eq!(m.lines().count(), 1, "{m}");
            m
        }
        Ok(d) => panic!("accepted: {d:?}"),
    }
}

#[test]
fn erddap_csv_refusals_name_the_line_and_column() {
    let m = csv_error("time,lat,longitude\n2026-12-01T06:00:00Z,33,-78\n");
    assert!(m.contains("line 1") && m.contains("missing column latitude"), "{m}");
    let m = csv_error("time,latitude,longitude,u,v\n2026-12-01T06:00:00Z,33,-78,0.1,0.1\n");
    assert!(m.contains("missing column time_uv, lat_uv, lon_uv"), "{m}");
    let m = csv_error("time,latitude,longitude\n2026-12-01T06:00:00Z,33,-78\n2026-12-01T05:00:00Z,33,-78\n");
    assert!(m.contains("line 3") && m.contains("time order"), "{m}");
    let m = csv_error("time,latitude,longitude\n2026-12-01T06:00:00Z,33,-78\n2026-12-01T06:00:00Z,33.1,-78\n");
    assert!(m.contains("line 3") && m.contains("repeats line 2"), "{m}");
    let m = csv_error("time,latitude,longitude\n2026-12-01T06:00:00Z,33,-78\n2026-12-01 at noon,33,-78\n");
    assert!(
        m.contains("line 3") && m.contains("column time") && m.contains("ISO 8601"),
        "{m}"
    );
    let m = csv_error("time,latitude,longitude\n2026-12-01T06:00:00Z,93,-78\n");
    assert!(m.contains("line 2") && m.contains("[-90, 90]"), "{m}");
    let m = csv_error("time,latitude,longitude\n2026-12-01T06:00:00Z,north,-78\n");
    assert!(m.contains("line 2") && m.contains("column latitude"), "{m}");
    let m = csv_error("time,latitude,longitude\n,NaN,NaN\n");
    assert!(m.contains("no valid position"), "{m}");
    let m = csv_error("time,latitude,longitude\n2026-12-01T06:00:00Z,33\n");
    assert!(m.contains("line 2"), "{m}");
}

#[test]
fn nmea_degrees_minutes() {
    // DD + MM.mmm / 60, sign kept.
    assert!(close(degrees_from_nmea(3327.0).unwrap(), 33.45));
    assert!(close(degrees_from_nmea(-7851.0).unwrap(), -78.85));
    assert!(close(degrees_from_nmea(-7850.28).unwrap(), -(78.0 + 50.28 / 60.0)));
    assert!(close(degrees_from_nmea(45.5).unwrap(), 45.5 / 60.0), "under one degree");
    assert_eq!(degrees_from_nmea(3375.0), None, "75 minutes is not a minute value");
}

#[test]
fn slocum_dba_fixes_positions_and_currents() {
    assert_eq!(detect_format("unit_541.dba", DBA).unwrap(), Format::SlocumAscii);
    let d = read_file("unit_541.dba", DBA).unwrap();
    let fix_t: Vec<f64> = d.fixes.iter().map(|f| f.t_unix_s - T0).collect();
    assert_eq!(fix_t, vec![0.0, 60.0, 12_600.0, 12_690.0, 25_200.0]);
    assert!(close(d.fixes[0].lat_deg, 33.45) && close(d.fixes[0].lon_deg, -78.85));
    assert!(close(d.fixes[2].lat_deg, 33.454) && close(d.fixes[2].lon_deg, -78.838));
    let pos_t: Vec<f64> = d.positions.iter().map(|p| p.t_unix_s - T0).collect();
    assert_eq!(
        pos_t,
        vec![0.0, 60.0, 1800.0, 6200.0, 12_600.0, 12_690.0, 19_200.0, 25_200.0]
    );
    assert!(close(d.positions[2].lat_deg, 33.0 + 27.1 / 60.0), "dead-reckoned m_lat");
    assert_eq!(d.currents.len(), 2, "{:?}", d.currents);
    let (a, b) = (&d.currents[0], &d.currents[1]);
    assert_eq!(a.t_unix_s, T0 + 6330.0, "middle of A's last fix and B's first");
    assert!(close(a.lat_deg, 0.5 * (d.fixes[1].lat_deg + d.fixes[2].lat_deg)));
    assert!(close(a.lon_deg, 0.5 * (d.fixes[1].lon_deg + d.fixes[2].lon_deg)));
    assert_eq!((a.u_m_s, a.v_m_s), (0.112, -0.046));
    assert_eq!(b.t_unix_s, T0 + 18_945.0);
    assert_eq!((b.u_m_s, b.v_m_s), (0.100, 0.039));
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
}

fn dba_error(text: &str) -> String {
    match read_file("bad.dba", text.as_bytes()) {
        Err(e) => {
            let m = e.to_string();
            assert_eq!(m.lines().count(), 1, "{m}");
            m
        }
        Ok(d) => panic!("accepted: {d:?}"),
    }
}

const HEAD: &str =
    "dbd_label: DBD_ASC(dinkum_binary_data_ascii)file\nencoding_ver: 2\nnum_ascii_tags: 4\nsensors_per_cycle: 3\n";

#[test]
fn slocum_dba_refusals() {
    let ok = format!("{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n8 8 8\n1796104800 3327 -7851\n");
    assert_eq!(read_file("ok.dba", ok.as_bytes()).unwrap().fixes.len(), 1);
    let m = dba_error(&format!(
        "{HEAD}m_present_time m_lat m_gps_lon\nts lat lon\n8 8 8\n1 2 3\n"
    ));
    assert!(m.contains("missing sensor m_gps_lat"), "{m}");
    let m = dba_error(&format!(
        "{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n8 8 8\n1796104800 3327\n"
    ));
    assert!(m.contains("line 8") && m.contains("2 values for 3 sensors"), "{m}");
    let m = dba_error(&format!(
        "{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n8 8 8\n1796104800 3327 -7851\n1796104700 3327 -7851\n"
    ));
    assert!(m.contains("line 9") && m.contains("is before"), "{m}");
    let m = dba_error(&format!(
        "{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n8 8 8\n1796104800 3327 -7851\n1796104800 3328 -7851\n"
    ));
    assert!(m.contains("line 9") && m.contains("repeats"), "{m}");
    let m = dba_error(&format!(
        "{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n8 8 8\n1796104800 3375 -7851\n"
    ));
    assert!(m.contains("m_gps_lat") && m.contains("DDMM"), "{m}");
    let m = dba_error(&format!(
        "{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n8 8 8\n1796104800 NaN NaN\n"
    ));
    assert!(m.contains("no valid position"), "{m}");
    let m = dba_error(&format!("{HEAD}m_present_time m_gps_lat m_gps_lon\nts lat lon\n"));
    assert!(m.contains("truncated"), "{m}");
    let m =
        dba_error("dbd_label: DBD_ASC(dinkum_binary_data_ascii)file\nencoding_ver: 2\nnum_ascii_tags: 99999999999\n");
    assert!(m.contains("num_ascii_tags"), "{m}");
    let m = dba_error(&format!("{HEAD}m_present_time m_gps_lat\nts lat\n8 8\n"));
    assert!(m.contains("sensors_per_cycle is 3"), "{m}");
}

#[test]
fn broken_binary_slocum_files_are_refused_by_name() {
    let bin = b"dbd_label:    DBD(dinkum_binary_data)file\nencoding_ver:    5\n\x00\x01\x02";
    assert_eq!(detect_format("01230000.sbd", bin).unwrap(), Format::SlocumBinary);
    let e = read_file("01230000.sbd", bin).unwrap_err();
    assert!(e.to_string().starts_with("01230000.sbd: header line 3"), "{e}");
    let e = read_file("01230000.tcd", b"\x10\x20\xff\xfe").unwrap_err();
    assert!(e.to_string().contains("Slocum binary file by its name"), "{e}");
    assert!(matches!(
        read_file("x.bin", &[0xff, 0xfe, 0x00]),
        Err(GliderError::File { .. })
    ));
    assert!(matches!(
        clpt_glider::read_files(std::iter::empty()),
        Err(GliderError::NoFiles)
    ));
}

#[test]
fn iso_times_of_the_csv_are_utc_seconds() {
    assert_eq!(unix_from_iso8601("2026-12-01T06:00:00Z"), Some(T0));
}

#[test]
fn files_that_disagree_keep_the_first_and_say_so() {
    let a = "time,latitude,longitude\n2026-12-01T06:00:00Z,33.45,-78.85\n2026-12-01T07:00:00Z,33.46,-78.84\n";
    let b = "time,latitude,longitude\n2026-12-01T07:00:00Z,33.47,-78.84\n2026-12-01T08:00:00Z,33.48,-78.83\n";
    let d = clpt_glider::read_files([("a.csv", a.as_bytes()), ("b.csv", b.as_bytes())]).unwrap();
    let lats: Vec<f64> = d.positions.iter().map(|p| p.lat_deg).collect();
    assert_eq!(lats, vec![33.45, 33.46, 33.48], "a.csv's position at 07:00 is kept");
    let w: Vec<&String> = d.warnings.iter().filter(|w| w.contains("disagree")).collect();
    // One line for the positions and one for the fixes (the same rows in a CSV).
    assert_eq!(w.len(), 2, "{:?}", d.warnings);
    assert!(
        w[0].contains("a.csv and b.csv disagree on the position at 2026-12-01T07:00:00Z (1112 m apart)"),
        "{}",
        w[0]
    );
    assert!(!d.warnings.iter().any(|w| w.contains("duplicate")), "{:?}", d.warnings);
}
