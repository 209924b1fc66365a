//! The Slocum binary reader against the independent reference: each file of
//! `data/slocum/` (real files; "Slocum glider test files from the dbdreader
//! 0.6.3 package data") decodes to the values its `.dba` in
//! `data/slocum/reference/` holds (written once by
//! `scripts/slocum_reference_dba.py` with dbdreader), and reads to the same
//! fixes, positions and currents; plain and compressed forms are identical;
//! bad files are refused by name, or skipped with a warning in a deployment.

use clpt_glider::slocum::{self, SensorCache};
use clpt_glider::table::SensorTable;
use clpt_glider::{Deployment, GliderError, dba, read_files_with};
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slocum");

fn bytes(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(DIR).join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn cache() -> SensorCache {
    let mut c = SensorCache::new();
    for e in std::fs::read_dir(Path::new(DIR).join("cache")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        c.add(&name, &std::fs::read(&p).unwrap()).unwrap();
    }
    c
}

fn data_files() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(DIR)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            // The folder's README (the files' attribution) is not a data file.
            (p.is_file() && p.extension().is_some_and(|x| x != "md"))
                .then(|| p.file_name().unwrap().to_string_lossy().to_string())
        })
        .collect();
    v.sort();
    v
}

fn reference(name: &str) -> SensorTable {
    let path = format!("reference/{name}.dba");
    dba::parse(&path, &bytes(&path)).unwrap()
}

fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// Equal sensors and values, NaN equal to NaN.
fn same_table(a: &SensorTable, b: &SensorTable) -> bool {
    a.sensors == b.sensors
        && a.rows.len() == b.rows.len()
        && a.rows
            .iter()
            .zip(&b.rows)
            .all(|(x, y)| x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(*p, *q)))
}

#[test]
fn every_file_decodes_to_its_reference_values() {
    let cache = cache();
    let files = data_files();
    assert_eq!(files.len(), 14, "{files:?}");
    for name in &files {
        let b = slocum::read_binary(name, &bytes(name), &cache).unwrap_or_else(|e| panic!("{e}"));
        let r = reference(name);
        assert_eq!(b.table.rows.len(), r.rows.len(), "{name}: cycles");
        for (j, s) in r.sensors.iter().enumerate() {
            let k = b
                .table
                .column(&s.name)
                .unwrap_or_else(|| panic!("{name}: no {}", s.name));
            assert_eq!(b.table.sensors[k].units, s.units, "{name}: {} units", s.name);
            assert_eq!(b.table.sensors[k].bytes, s.bytes, "{name}: {} bytes", s.name);
            for (i, (br, rr)) in b.table.rows.iter().zip(&r.rows).enumerate() {
                assert!(
                    same(br[k], rr[j]),
                    "{name}: {} cycle {}: {} vs reference {}",
                    s.name,
                    i + 2,
                    br[k],
                    rr[j]
                );
            }
        }
    }
}

fn deployment(files: &[&str]) -> Result<Deployment, GliderError> {
    let loaded: Vec<(String, Vec<u8>)> = files.iter().map(|n| (n.to_string(), bytes(n))).collect();
    read_files_with(loaded.iter().map(|(n, b)| (n.as_str(), b.as_slice())), &cache())
}

#[test]
fn flight_files_read_as_their_dba_does() {
    let mut with_fixes = 0;
    for name in data_files() {
        let b = slocum::read_binary(&name, &bytes(&name), &cache()).unwrap();
        if b.science {
            continue;
        }
        let path = format!("reference/{name}.dba");
        let (d, r) = match (deployment(&[&name]), clpt_glider::read_file(&path, &bytes(&path))) {
            (Ok(d), Ok(r)) => (d, r),
            (Ok(d), Err(b)) if b.to_string().contains("no valid position") => {
                // A segment spent under water: its .dba alone is refused, in a deployment it adds nothing.
                assert!(d.positions.is_empty() && d.currents.is_empty());
                assert!(
                    d.warnings.iter().any(|w| w.starts_with("no valid position")),
                    "{:?}",
                    d.warnings
                );
                continue;
            }
            (a, b) => panic!("{name}: {a:?} but its .dba: {b:?}"),
        };
        assert_eq!(d.fixes, r.fixes, "{name}: fixes");
        assert_eq!(d.positions, r.positions, "{name}: positions");
        assert_eq!(d.currents, r.currents, "{name}: currents");
        with_fixes += usize::from(!d.fixes.is_empty());
    }
    assert!(with_fixes >= 4, "the comparison covers files with fixes ({with_fixes})");
}

#[test]
fn plain_and_compressed_forms_are_identical() {
    let cache = cache();
    for (plain, packed) in [("01600001.dbd", "01600001.dcd"), ("01600001.ebd", "01600001.ecd")] {
        let (p, c) = (bytes(plain), bytes(packed));
        assert!(slocum::is_compressed_binary(&c) && !slocum::is_compressed_binary(&p));
        assert_eq!(
            slocum::compressed::decompress(packed, &c).unwrap(),
            p,
            "{packed} decompresses to {plain} byte for byte"
        );
        let (a, b) = (
            slocum::read_binary(plain, &p, &cache).unwrap(),
            slocum::read_binary(packed, &c, &cache).unwrap(),
        );
        assert!(same_table(&a.table, &b.table), "{plain} and {packed}");
        assert!(a.table.rows.len() > 100 && a.table.sensors.len() > 100);
    }
    let mut from_cac = SensorCache::new();
    let mut from_ccc = SensorCache::new();
    for crc in ["06a36d4e", "daad1b20"] {
        from_cac
            .add(&format!("{crc}.cac"), &bytes(&format!("cache/{crc}.cac")))
            .unwrap();
        from_ccc
            .add(&format!("{crc}.ccc"), &bytes(&format!("cache/{crc}.ccc")))
            .unwrap();
    }
    let a = slocum::read_binary("01600001.dcd", &bytes("01600001.dcd"), &from_cac).unwrap();
    let b = slocum::read_binary("01600001.dcd", &bytes("01600001.dcd"), &from_ccc).unwrap();
    assert!(
        same_table(&a.table, &b.table),
        "a .ccc cache gives the list its .cac does"
    );
}

#[test]
fn a_segment_s_flight_and_science_files_merge_by_time() {
    let cache = cache();
    let f = slocum::read_binary("a.sbd", &bytes("amadeus-2014-204-05-000.sbd"), &cache).unwrap();
    let s = slocum::read_binary("a.tbd", &bytes("amadeus-2014-204-05-000.tbd"), &cache).unwrap();
    assert!(!f.science && s.science);
    assert_eq!(f.header.segment(), s.header.segment());
    let m = slocum::merge_by_time(&[&f.table, &s.table]);
    assert_eq!(
        m.sensors.len(),
        f.table.sensors.len() + s.table.sensors.len(),
        "no sensor in both"
    );
    let mut times: Vec<f64> = slocum::row_times(&f.table)
        .into_iter()
        .chain(slocum::row_times(&s.table))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    assert_eq!(
        slocum::row_times(&m),
        times,
        "one merged row per distinct time, in order"
    );
    // Each science value sits in the merged row of its time.
    let (tc, mc) = (
        s.table.column("sci_m_present_time").unwrap(),
        m.column("sci_m_present_time").unwrap(),
    );
    for (j, sensor) in s.table.sensors.iter().enumerate() {
        let k = m.column(&sensor.name).unwrap();
        for row in &s.table.rows {
            let merged = m.rows.iter().find(|r| r[mc] == row[tc]).unwrap();
            assert!(same(merged[k], row[j]), "{}", sensor.name);
        }
    }
    let both = deployment(&["amadeus-2014-204-05-000.sbd", "amadeus-2014-204-05-000.tbd"]).unwrap();
    let alone = deployment(&["amadeus-2014-204-05-000.sbd"]).unwrap();
    assert_eq!(
        (both.fixes, both.currents),
        (alone.fixes, alone.currents),
        "science adds no navigation"
    );
    let sci = deployment(&["amadeus-2014-204-05-000.tbd"]).unwrap();
    assert!(
        sci.fixes.is_empty() && sci.warnings.iter().any(|w| w.contains("only science files")),
        "{:?}",
        sci.warnings
    );
}

#[test]
fn a_mission_of_three_segments_reads_as_one_deployment() {
    let names: Vec<String> = (0..3)
        .flat_map(|k| ["sbd", "tbd"].map(|e| format!("amadeus-2014-204-05-00{k}.{e}")))
        .collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let d = deployment(&refs).unwrap();
    let mut fixes = Vec::new();
    for k in [0, 2] {
        let path = format!("reference/amadeus-2014-204-05-00{k}.sbd.dba");
        fixes.extend(clpt_glider::read_file(&path, &bytes(&path)).unwrap().fixes);
    }
    assert_eq!(d.fixes, fixes, "segments 0 and 2 hold the fixes, 1 none");
    assert!(d.fixes.windows(2).all(|w| w[0].t_unix_s < w[1].t_unix_s));
}

fn error_of(name: &str, data: &[u8]) -> String {
    let m = match slocum::read_binary(name, data, &cache()) {
        Err(e) => e.to_string(),
        Ok(b) => panic!("{name} accepted: {} cycles", b.table.rows.len()),
    };
    assert!(m.starts_with(name) && m.lines().count() == 1, "{m}");
    m
}

fn replace(data: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    let i = data.windows(from.len()).position(|w| w == from).unwrap();
    let mut out = data.to_vec();
    out.splice(i..i + from.len(), to.iter().copied());
    out
}

#[test]
fn bad_files_are_refused_by_name() {
    let sbd = bytes("amadeus-2014-204-05-000.sbd");
    assert!(error_of("empty.sbd", b"").contains("empty"));
    let m = error_of("v7.sbd", &replace(&sbd, b"encoding_ver:    5", b"encoding_ver:    7"));
    assert!(m.contains("encoding_ver 7"), "{m}");
    let m = error_of(
        "known.sbd",
        &replace(&sbd, &[b's', b'a', 0x12, 0x34], &[b's', b'a', 0x12, 0x35]),
    );
    assert!(m.contains("known-bytes"), "{m}");
    let m = match slocum::read_binary("nocache.sbd", &sbd, &SensorCache::new()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("read without its cache"),
    };
    assert!(m.contains("093bd5ed.cac"), "names the cache to provide: {m}");
    let dcd = bytes("01600001.dcd");
    for cut in [1, 2, 100, dcd.len() / 2, dcd.len() - 1] {
        let m = error_of("cut.dcd", &dcd[..cut]);
        assert!(m.contains("truncated") || m.contains("not a Slocum"), "{cut}: {m}");
    }
    let mut broken = dcd.clone();
    for b in &mut broken[200..260] {
        *b = 0xff;
    }
    let m = error_of("broken.dcd", &broken);
    assert!(m.contains("chunk"), "{m}");
}

#[test]
fn bad_files_in_a_deployment_are_skipped_with_a_warning() {
    let good = ("amadeus-2014-204-05-000.sbd", bytes("amadeus-2014-204-05-000.sbd"));
    let dcd = bytes("01600001.dcd");
    let cut = ("cut.dcd", dcd[..dcd.len() / 2].to_vec());
    let empty = ("empty.tbd", Vec::new());
    let files = [&good, &cut, &empty];
    let d = read_files_with(files.iter().map(|(n, b)| (*n, b.as_slice())), &cache()).unwrap();
    let alone = deployment(&[good.0]).unwrap();
    assert_eq!(d.fixes, alone.fixes);
    for n in ["cut.dcd", "empty.tbd"] {
        assert!(
            d.warnings.iter().any(|w| w.starts_with(&format!("skipped {n}:"))),
            "{n}: {:?}",
            d.warnings
        );
    }
    let e = read_files_with([(cut.0, cut.1.as_slice())], &cache()).unwrap_err();
    assert!(e.to_string().starts_with("cut.dcd:"), "{e}");
}

#[test]
fn caches_opened_with_the_files_are_used() {
    let sbd = bytes("amadeus-2014-204-05-000.sbd");
    let cac = bytes("cache/093bd5ed.cac");
    let d = clpt_glider::read_files([("x.sbd", sbd.as_slice()), ("cache/093BD5ED.cac", cac.as_slice())]).unwrap();
    assert_eq!(d.fixes, deployment(&["amadeus-2014-204-05-000.sbd"]).unwrap().fixes);
    assert!(!d.fixes.is_empty());
    let e = clpt_glider::read_files([("x.sbd", sbd.as_slice())]).unwrap_err();
    assert!(e.to_string().contains("093bd5ed.cac"), "{e}");
}

#[test]
fn a_table_written_as_dba_reads_back_the_same() {
    let b = slocum::read_binary("m.mbd", &bytes("ammonite-2008-028-01-000.mbd"), &cache()).unwrap();
    let text = b.table.to_dba("m.mbd");
    let back = dba::parse("m.dba", text.as_bytes()).unwrap();
    assert!(same_table(&back, &b.table));
    assert!(b.table.rows.len() > 1000);
}

/// A little-endian file written here, with values of every size (the real
/// files hold no 2-byte sensor and are all big-endian).
fn made_file(big: bool, cycles: &[(u8, &[(usize, f64)])]) -> Vec<u8> {
    let sensors = [
        (8u8, "m_present_time", "timestamp"),
        (1, "x_one", "enum"),
        (2, "x_two", "nodim"),
        (4, "x_four", "m"),
    ];
    let mut out = "dbd_label:    DBD(dinkum_binary_data)file\nencoding_ver:    5\nnum_ascii_tags:    9\nfull_filename:    made-0\ntotal_num_sensors:    5\nsensors_per_cycle:    4\nstate_bytes_per_cycle:    1\nsensor_list_crc:    0badcafe\nsensor_list_factored:    0\n"
    .as_bytes()
    .to_vec();
    out.extend_from_slice(b"s: F    0   -1 4 x_unused m\n");
    for (i, (b, n, u)) in sensors.iter().enumerate() {
        out.extend_from_slice(format!("s: T    {}    {i} {b} {n} {u}\n", i + 1).as_bytes());
    }
    let put = |out: &mut Vec<u8>, x: &[u8]| {
        let mut x = x.to_vec();
        if !big {
            x.reverse();
        }
        out.extend_from_slice(&x);
    };
    out.extend_from_slice(b"sa");
    put(&mut out, &0x1234u16.to_be_bytes());
    put(&mut out, &123.456f32.to_be_bytes());
    put(&mut out, &123_456_789.123_45f64.to_be_bytes());
    for (states, values) in cycles {
        out.push(b'd');
        out.push(*states);
        for &(k, v) in *values {
            match sensors[k].0 {
                8 => put(&mut out, &v.to_be_bytes()),
                4 => put(&mut out, &(v as f32).to_be_bytes()),
                2 => put(&mut out, &(v as i16).to_be_bytes()),
                _ => out.push(v as i8 as u8),
            }
        }
    }
    out.push(b'X');
    out
}

#[test]
fn values_of_every_size_in_either_byte_order() {
    // States, two bits per sensor from the top: 2 new, 1 same as before, 0 not updated.
    let cycles: [(u8, &[(usize, f64)]); 3] = [
        (0b10_10_10_10, &[(0, 100.0), (1, -3.0), (2, -300.0), (3, 1.5)]),
        (0b10_01_10_00, &[(0, 101.0), (2, 30_000.0)]),
        (0b10_00_01_10, &[(0, 102.5), (3, -0.25)]),
    ];
    for big in [true, false] {
        let b = slocum::read_binary("made.sbd", &made_file(big, &cycles), &SensorCache::new()).unwrap();
        let rows: Vec<Vec<String>> = b
            .table
            .rows
            .iter()
            .map(|r| r.iter().map(|v| format!("{v}")).collect())
            .collect();
        assert_eq!(
            rows,
            [["101", "-3", "30000", "NaN"], ["102.5", "NaN", "30000", "-0.25"]].map(|r| r.map(String::from).to_vec()),
            "big-endian {big}: the first cycle dropped, `same` repeats the last value"
        );
        assert!(b.warnings.is_empty());
    }
    let mut cut = made_file(true, &cycles);
    cut.truncate(cut.len() - 3);
    let b = slocum::read_binary("cut.sbd", &cut, &SensorCache::new()).unwrap();
    assert_eq!(b.table.rows.len(), 1, "the cut-off last cycle is left out");
    assert!(b.warnings[0].contains("cycle 3 is cut off"), "{:?}", b.warnings);
}

#[test]
fn a_current_reported_twice_in_a_surfacing_keeps_the_first_report() {
    // From the reference table: the reports of m_water_vx/vy after the first
    // surfacing (fixes over 30 min after the first one), in order.
    let r = reference("amadeus-2014-204-05-000.sbd");
    let (t, lat, u, v) = ["m_present_time", "m_gps_lat", "m_water_vx", "m_water_vy"]
        .map(|n| r.column(n).unwrap())
        .into();
    let first_fix = r
        .rows
        .iter()
        .find(|row| row[lat].is_finite() && row[lat] < 9000.0)
        .unwrap()[t];
    let reports: Vec<(f64, f64)> = r
        .rows
        .iter()
        .filter(|row| row[t] > first_fix + 1800.0 && row[u].is_finite())
        .map(|row| (row[u], row[v]))
        .collect();
    assert_eq!(reports.len(), 2, "the file reports the current twice: {reports:?}");
    let d = deployment(&["amadeus-2014-204-05-000.sbd"]).unwrap();
    assert_eq!(d.currents.len(), 1);
    assert_eq!((d.currents[0].u_m_s, d.currents[0].v_m_s), reports[0]);
    let diff = (reports[1].0 - reports[0].0).hypot(reports[1].1 - reports[0].1);
    assert!(
        d.warnings
            .iter()
            .any(|w| w.contains("kept the first of 2 reports") && w.contains(&format!("{diff:.4} m/s"))),
        "{:?}",
        d.warnings
    );
}

#[test]
fn flight_files_give_the_waypoints_the_glider_steered_to() {
    let names = [
        "amadeus-2014-204-05-000.sbd",
        "amadeus-2014-204-05-000.tbd",
        "amadeus-2014-204-05-001.sbd",
        "amadeus-2014-204-05-001.tbd",
        "amadeus-2014-204-05-002.sbd",
        "amadeus-2014-204-05-002.tbd",
    ];
    let d = deployment(&names).unwrap();
    // The independent reader's values: the distinct, set (non-zero) c_wpt_lat/lon of the flight files' reference .dba.
    let mut want: Vec<(f64, f64)> = Vec::new();
    for name in names.iter().filter(|n| n.ends_with(".sbd")) {
        let t = reference(name);
        let (la, lo) = (t.column("c_wpt_lat").unwrap(), t.column("c_wpt_lon").unwrap());
        for row in &t.rows {
            let p = (row[la], row[lo]);
            if p.0.is_finite() && p.1.is_finite() && p != (0.0, 0.0) && want.last() != Some(&p) {
                want.push(p);
            }
        }
    }
    let deg = |x: f64| x.signum() * ((x.abs() / 100.0).trunc() + (x.abs() % 100.0) / 60.0);
    let got: Vec<(f64, f64)> = d.waypoints.iter().map(|w| (w.lat_deg, w.lon_deg)).collect();
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!(
            (g.0 - deg(w.0)).abs() < 1e-12 && (g.1 - deg(w.1)).abs() < 1e-12,
            "{g:?} vs {w:?}"
        );
    }
    // 54.28° N 7.575° E, then 54.288° N 7.467° E.
    assert_eq!(got.len(), 2);
    assert!(
        (got[0].0 - 54.28).abs() < 1e-9 && (got[0].1 - 7.575).abs() < 1e-9,
        "{got:?}"
    );
    assert!(
        (got[1].0 - 54.288).abs() < 1e-3 && (got[1].1 - 7.467).abs() < 1e-3,
        "{got:?}"
    );
    // In effect at a time: the last shown at or before it.
    let second = d.waypoints[1].t_unix_s;
    assert_eq!(d.waypoint_at(second - 1.0), Some(d.waypoints[0]));
    assert_eq!(d.waypoint_at(second), Some(d.waypoints[1]));
}
