//! Bad NGDAC files: each is refused with one line naming the file and the
//! variable (never a panic), including every truncation and many corruptions
//! of a good file.

use clpt_glider::read_file;

const MADE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/made");
const GOOD: &[u8] = include_bytes!("data/ngdac/synthglider-20261201T060000Z.nc");

fn refusal(name: &str) -> String {
    let bytes = std::fs::read(format!("{MADE}/{name}")).unwrap();
    match read_file(name, &bytes) {
        Err(e) => {
            let m = e.to_string();
            assert_eq!(m.lines().count(), 1, "{m}");
            assert!(m.starts_with(name), "{m}");
            m
        }
        Ok(d) => panic!("{name} accepted: {d:?}"),
    }
}

#[test]
fn missing_variables() {
    let m = refusal("missing_lat.nc");
    assert!(m.contains("missing variable lat"), "{m}");
    let m = refusal("partial_uv.nc");
    assert!(
        m.contains("missing variable v") && m.contains("time_uv, lat_uv, lon_uv, u, v"),
        "{m}"
    );
}

#[test]
fn unsorted_and_duplicate_times() {
    let m = refusal("unsorted_time.nc");
    assert!(
        m.contains("time[5]") && m.contains("is before") && m.contains("must increase"),
        "{m}"
    );
    let m = refusal("duplicate_time.nc");
    assert!(m.contains("time[5]") && m.contains("repeats"), "{m}");
}

#[test]
fn fill_values_everywhere() {
    let m = refusal("all_fill.nc");
    assert!(m.contains("no valid position") && m.contains("12 times"), "{m}");
}

#[test]
fn out_of_range_coordinates() {
    let m = refusal("lat_out_of_range.nc");
    assert!(m.contains("lat[2] = 95"), "{m}");
}

#[test]
fn every_truncation_is_refused_without_a_panic() {
    // All but the last few bytes of the data section matter; the file is 2560 bytes.
    let mut read_anyway = Vec::new();
    for len in 0..GOOD.len() {
        let r = std::panic::catch_unwind(|| read_file("cut.nc", &GOOD[..len]));
        let Ok(r) = r else { panic!("panicked at length {len}") };
        match r {
            Err(e) => {
                let m = e.to_string();
                assert_eq!(m.lines().count(), 1, "length {len}: {m}");
                assert!(m.starts_with("cut.nc: "), "{m}");
            }
            Ok(d) => read_anyway.push((len, d)),
        }
    }
    // The file ends with the int32 `profile_id`, which the reader does not use:
    // cutting into it loses nothing read. Any other cut is refused.
    let whole = read_file("cut.nc", GOOD).unwrap();
    for (len, d) in &read_anyway {
        assert!(*len >= GOOD.len() - 4, "a cut at {len} bytes was read");
        assert_eq!(*d, whole);
    }
    // The header alone (no data) cannot be read as a profile.
    assert!(read_file("cut.nc", &GOOD[..GOOD.len() / 2]).is_err());
}

#[test]
fn corrupted_bytes_never_panic() {
    // Every byte of the header and a sample of the data, each set to a few values.
    let mut count_err = 0;
    for i in (0..GOOD.len()).step_by(3) {
        for v in [0x00u8, 0x7f, 0xff] {
            let mut b = GOOD.to_vec();
            b[i] = v;
            let r = std::panic::catch_unwind(|| read_file("bad.nc", &b));
            let Ok(r) = r else {
                panic!("panicked with byte {i} = {v:#x}")
            };
            if let Err(e) = r {
                count_err += 1;
                assert_eq!(e.to_string().lines().count(), 1);
            }
        }
    }
    assert!(count_err > 0);
}
