//! The plain binary form (`.dbd`, `.sbd`, `.mbd`, `.nbd`, `.tbd`, `.ebd`)
//! after its ASCII header and sensor list: the known-bytes check, then data
//! cycles until the end tag.
//!
//! - Known bytes: `s`, `a`, the 2-byte integer 0x1234, the 4-byte float
//!   123.456 and the 8-byte float 123456789.12345, in the glider's byte
//!   order; reading 0x1234 back as 0x3412 means the other order.
//! - A cycle: the tag `d`, then `state_bytes_per_cycle` bytes of 2-bit states,
//!   one per carried sensor, first sensor in the highest two bits of the first
//!   byte: 2 = a new value follows, 1 = updated with the same value as
//!   before, 0 = not updated. Then the new values, in column order: 1 byte
//!   (signed integer), 2 bytes (signed integer), 4 bytes (float) or 8 bytes
//!   (double).
//! - The tag `X` ends the data (many real files end after their last whole
//!   cycle without it).

use super::sensors::SensorList;
use crate::error::GliderError;
use crate::table::{RowOrigin, SensorTable};

/// Where the data of a file end short of its end tag, and why (for a warning).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cycles {
    pub table: SensorTable,
    pub warning: Option<String>,
}

/// Reads the known bytes at `data[0..16]`; returns whether the glider wrote big-endian.
fn byte_order(name: &str, data: &[u8]) -> Result<bool, GliderError> {
    let bad = |m: String| {
        GliderError::file(
            name,
            format!("known-bytes check failed: {m} (not a Slocum binary file, or corrupted)"),
        )
    };
    let k = data
        .get(..16)
        .ok_or_else(|| bad(format!("the file ends {} bytes after its sensor list", data.len())))?;
    if &k[..2] != b"sa" {
        return Err(bad(format!("expected `sa`, found bytes {:02x} {:02x}", k[0], k[1])));
    }
    let big = match [k[2], k[3]] {
        [0x12, 0x34] => true,
        [0x34, 0x12] => false,
        [a, b] => return Err(bad(format!("the integer 0x1234 reads as 0x{a:02x}{b:02x}"))),
    };
    let f4: [u8; 4] = [k[4], k[5], k[6], k[7]];
    let f8: [u8; 8] = [k[8], k[9], k[10], k[11], k[12], k[13], k[14], k[15]];
    let (f, d) = if big {
        (f32::from_be_bytes(f4), f64::from_be_bytes(f8))
    } else {
        (f32::from_le_bytes(f4), f64::from_le_bytes(f8))
    };
    if f != 123.456_f32 {
        return Err(bad(format!("the float 123.456 reads as {f}")));
    }
    if d != 123_456_789.123_45_f64 {
        return Err(bad(format!("the double 123456789.12345 reads as {d}")));
    }
    Ok(big)
}

/// Decodes the known bytes and the cycles of `data` (what follows the sensor
/// list). The first cycle is dropped: a file opens with every sensor's last
/// value, carried over from before it was opened.
pub(crate) fn cycles(name: &str, data: &[u8], list: &SensorList, state_bytes: usize) -> Result<Cycles, GliderError> {
    let big = byte_order(name, data)?;
    let n = list.carried.len();
    let sizes: Vec<usize> = list.carried.iter().map(|s| usize::from(s.bytes)).collect();
    let mut last = vec![f64::NAN; n];
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut at = 16usize;
    let mut cycle = 0usize;
    let mut warning = None;
    let value = |b: &[u8]| -> f64 {
        match (b.len(), big) {
            (1, _) => f64::from(b[0] as i8),
            (2, true) => f64::from(i16::from_be_bytes([b[0], b[1]])),
            (2, false) => f64::from(i16::from_le_bytes([b[0], b[1]])),
            (4, true) => f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]])),
            (4, false) => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            (_, true) => f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
            (_, false) => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    };
    // Many real files end after a whole cycle without the end tag: that is no loss.
    while let Some(&tag) = data.get(at) {
        match tag {
            b'X' => break,
            b'd' => {}
            other => {
                warning = Some(format!(
                    "byte {at} is 0x{other:02x} where a cycle (d) or the end (X) should begin (corrupted?); read the {cycle} cycles before it"
                ));
                break;
            }
        }
        let Some(states) = data.get(at + 1..at + 1 + state_bytes) else {
            warning = Some(format!(
                "cycle {} is cut off at byte {at} (file cut off?); read the {cycle} cycles before it",
                cycle + 1
            ));
            break;
        };
        let mut p = at + 1 + state_bytes;
        let mut row = vec![f64::NAN; n];
        let mut complete = true;
        for (k, cell) in row.iter_mut().enumerate() {
            match (states[k / 4] >> (6 - 2 * (k % 4))) & 3 {
                2 => {
                    let Some(b) = data.get(p..p + sizes[k]) else {
                        complete = false;
                        break;
                    };
                    last[k] = value(b);
                    *cell = last[k];
                    p += sizes[k];
                }
                1 => *cell = last[k],
                _ => {}
            }
        }
        if !complete {
            warning = Some(format!(
                "cycle {} is cut off at byte {at} (file cut off?); read the {cycle} cycles before it",
                cycle + 1
            ));
            break;
        }
        cycle += 1;
        if cycle > 1 {
            rows.push(row);
        }
        at = p;
    }
    Ok(Cycles {
        table: SensorTable {
            sensors: list.carried.clone(),
            rows,
            origin: RowOrigin::Cycles { first_cycle: 2 },
        },
        warning,
    })
}
