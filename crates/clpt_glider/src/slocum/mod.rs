//! Slocum binary files, as the dockserver gives them: flight files (`.sbd`,
//! `.dbd`, `.mbd`, `.nbd`), science files (`.tbd`, `.ebd`), their compressed
//! forms (`.scd`, `.dcd`, `.mcd`, `.ncd`, `.tcd`, `.ecd`) and the sensor-list
//! caches (`.cac`, `.ccc`) that factored files name. Read from bytes, so the
//! browser reads them too; a file decodes to the [`SensorTable`] its
//! `dbd2asc` text would hold, and is read by the same rules as a `.dba`
//! ([`crate::dba`]). The format as read here: the project's `docs/glider-files.md`.
//!
//! A file: an ASCII header of `key: value` lines (`num_ascii_tags` of them),
//! its sensor list unless `sensor_list_factored: 1` ([`sensors`]), then the
//! known bytes and the data cycles ([`binary`]).

pub mod binary;
pub mod compressed;
pub mod sensors;

use crate::error::GliderError;
use crate::table::SensorTable;
pub use sensors::{SensorCache, SensorList, is_cache_name};

/// The `encoding_ver` this reader knows (every Slocum firmware since 2003 writes 5).
pub const ENCODING_VER: &str = "5";
/// Most header lines accepted (real files have 14–16).
const MAX_TAGS: usize = 100;
/// Most sensors per cycle accepted.
const MAX_CARRIED: usize = 100_000;

/// The ASCII header of a binary file.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Header {
    /// `key: value` pairs, in file order.
    pub tags: Vec<(String, String)>,
}

impl Header {
    /// The value of a key.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.tags.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The segment this file belongs to (`full_filename`, else `the8x3_filename`).
    pub fn segment(&self) -> Option<&str> {
        self.get("full_filename").or_else(|| self.get("the8x3_filename"))
    }
}

/// A binary file, decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct BinaryFile {
    /// Its header.
    pub header: Header,
    /// Its sensors and one row per data cycle (the first cycle, carried over from before the file opened, dropped).
    pub table: SensorTable,
    /// Whether its time is `sci_m_present_time` (a science file) rather than `m_present_time`.
    pub science: bool,
    /// What was skipped (a cut-off last cycle), without the file's name.
    pub warnings: Vec<String>,
}

/// True when `bytes` are a plain binary Slocum file (an ASCII header saying `DBD(dinkum_binary_data)`).
pub fn is_plain_binary(bytes: &[u8]) -> bool {
    bytes.starts_with(b"dbd_label:") && !crate::dba::is_ascii_slocum(bytes)
}

/// True when `bytes` are a compressed Slocum file: their first LZ4 chunk opens a binary header.
pub fn is_compressed_binary(bytes: &[u8]) -> bool {
    compressed::first_chunk(bytes).is_some_and(|b| b.starts_with(b"dbd_label:"))
}

/// The crc of the sensor-list cache a factored binary file needs and `cache`
/// lacks (`None` when it needs none, has it, or is no binary file). Reads the
/// header only (of a compressed file, its first chunk).
pub fn missing_cache(bytes: &[u8], cache: &SensorCache) -> Option<String> {
    let first;
    let plain = if bytes.starts_with(b"dbd_label:") {
        bytes
    } else {
        first = compressed::first_chunk(bytes)?;
        &first
    };
    let (h, _) = header("", plain).ok()?;
    let crc = h.get("sensor_list_crc")?.to_ascii_lowercase();
    (h.get("sensor_list_factored") == Some("1") && cache.get(&crc).is_none()).then_some(crc)
}

/// Reads the header lines at the start of `plain`; returns the header and where it ends.
fn header(name: &str, plain: &[u8]) -> Result<(Header, usize), GliderError> {
    let mut tags = Vec::new();
    let mut at = 0usize;
    let mut wanted: Option<usize> = None;
    while wanted.is_none_or(|n| tags.len() < n) {
        let end = plain[at..].iter().take(4096).position(|&b| b == b'\n').ok_or_else(|| {
            GliderError::file(
                name,
                format!("header line {} has no end (truncated file?)", tags.len() + 1),
            )
        })?;
        let line = std::str::from_utf8(&plain[at..at + end])
            .map_err(|_| GliderError::file(name, format!("header line {} is not text", tags.len() + 1)))?;
        let (k, v) = line.split_once(':').ok_or_else(|| {
            GliderError::file(
                name,
                format!("header line {} {line:?} is not `key: value`", tags.len() + 1),
            )
        })?;
        let (k, v) = (k.trim().to_string(), v.trim().to_string());
        if k == "num_ascii_tags" {
            wanted = Some(v.parse().ok().filter(|n| (3..=MAX_TAGS).contains(n)).ok_or_else(|| {
                GliderError::file(
                    name,
                    format!("num_ascii_tags {v:?} must be a whole number in [3, {MAX_TAGS}]"),
                )
            })?);
        }
        tags.push((k, v));
        at += end + 1;
        if wanted.is_none() && tags.len() >= 3 {
            return Err(GliderError::file(
                name,
                "no num_ascii_tags in the first three header lines",
            ));
        }
    }
    Ok((Header { tags }, at))
}

/// Reads one binary file (plain or compressed) from its bytes; a factored
/// file's sensor list comes from `cache`. `name` is used in messages.
pub fn read_binary(name: &str, bytes: &[u8], cache: &SensorCache) -> Result<BinaryFile, GliderError> {
    if bytes.is_empty() {
        return Err(GliderError::file(name, "the file is empty"));
    }
    let decompressed;
    let plain: &[u8] = if bytes.starts_with(b"dbd_label:") {
        bytes
    } else if compressed::first_chunk(bytes).is_some() {
        decompressed = compressed::decompress(name, bytes)?;
        &decompressed
    } else {
        return Err(GliderError::file(
            name,
            "not a Slocum binary file: it neither begins with `dbd_label:` nor with an LZ4-compressed chunk",
        ));
    };
    let (header, mut at) = header(name, plain)?;
    let tag = |k: &str| {
        header
            .get(k)
            .ok_or_else(|| GliderError::file(name, format!("the header has no {k}")))
    };
    let label = tag("dbd_label")?;
    if !label.contains("DBD(dinkum_binary_data)") {
        return Err(GliderError::file(
            name,
            format!("dbd_label {label:?}: a binary Slocum file says DBD(dinkum_binary_data)file"),
        ));
    }
    let ver = tag("encoding_ver")?;
    if ver != ENCODING_VER {
        return Err(GliderError::file(
            name,
            format!("encoding_ver {ver}: this reader knows encoding_ver {ENCODING_VER} only"),
        ));
    }
    let number = |k: &str, max: usize| -> Result<usize, GliderError> {
        let v = tag(k)?;
        v.parse()
            .ok()
            .filter(|n| *n <= max)
            .ok_or_else(|| GliderError::file(name, format!("{k} {v:?} must be a whole number in [0, {max}]")))
    };
    let per_cycle = number("sensors_per_cycle", MAX_CARRIED)?;
    let state_bytes = number("state_bytes_per_cycle", MAX_CARRIED)?;
    if state_bytes != per_cycle.div_ceil(4) {
        return Err(GliderError::file(
            name,
            format!(
                "state_bytes_per_cycle {state_bytes} does not fit sensors_per_cycle {per_cycle} (2 bits each: {} bytes)",
                per_cycle.div_ceil(4)
            ),
        ));
    }
    let total = number("total_num_sensors", MAX_CARRIED).ok();
    let crc = tag("sensor_list_crc")?.to_ascii_lowercase();
    let list = match tag("sensor_list_factored")? {
        "1" => {
            let text = cache.get(&crc).ok_or_else(|| {
                GliderError::file(
                    name,
                    format!("its sensor list is in the cache file {crc}.cac (or {crc}.ccc), which is not open: open it with the file, or put it in a cache/ folder beside the files"),
                )
            })?;
            sensors::parse_list(&format!("{crc}.cac"), text, total)?
        }
        "0" => {
            let total = total.ok_or_else(|| GliderError::file(name, "the header has no total_num_sensors"))?;
            let mut end = at;
            for _ in 0..total {
                end += plain[end..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .ok_or_else(|| GliderError::file(name, "the sensor list ends early (truncated file?)"))?
                    + 1;
            }
            let text = std::str::from_utf8(&plain[at..end])
                .map_err(|_| GliderError::file(name, "the sensor list is not text (corrupted?)"))?;
            let list = sensors::parse_list(name, text, Some(total))?;
            at = end;
            list
        }
        other => {
            return Err(GliderError::file(
                name,
                format!("sensor_list_factored {other:?} must be 0 or 1"),
            ));
        }
    };
    if list.carried.len() != per_cycle {
        return Err(GliderError::file(
            name,
            format!(
                "sensors_per_cycle is {per_cycle} but its sensor list ({crc}) carries {}",
                list.carried.len()
            ),
        ));
    }
    let cycles = binary::cycles(name, &plain[at..], &list, state_bytes)?;
    let science =
        cycles.table.column("m_present_time").is_none() && cycles.table.column("sci_m_present_time").is_some();
    Ok(BinaryFile {
        header,
        table: cycles.table,
        science,
        warnings: cycles.warning.into_iter().collect(),
    })
}

/// The binary files of one segment (flight and science, plain or compressed), flight files first.
#[derive(Debug, Clone)]
pub struct Segment {
    /// The segment's name (`full_filename`).
    pub name: String,
    /// Its files' names and contents.
    pub files: Vec<(String, BinaryFile)>,
}

impl Segment {
    /// Its files' names, joined by ` + `.
    pub fn file_names(&self) -> String {
        self.files
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join(" + ")
    }

    /// True when it has science files only (no navigation).
    pub fn science_only(&self) -> bool {
        self.files.iter().all(|(_, b)| b.science)
    }

    /// Its files' tables merged by time ([`merge_by_time`]).
    pub fn table(&self) -> SensorTable {
        let tables: Vec<&SensorTable> = self.files.iter().map(|(_, b)| &b.table).collect();
        merge_by_time(&tables)
    }

    /// Its files' warnings, each naming its file.
    pub fn warnings(&self) -> Vec<String> {
        self.files
            .iter()
            .flat_map(|(n, b)| b.warnings.iter().map(move |w| format!("{n}: {w}")))
            .collect()
    }
}

/// Groups decoded files by segment, in the order each segment first appears.
pub fn segments(files: Vec<(String, BinaryFile)>) -> Vec<Segment> {
    let mut out: Vec<Segment> = Vec::new();
    for (name, b) in files {
        let key = b.header.segment().unwrap_or(&name).to_string();
        match out.iter_mut().find(|s| s.name == key) {
            Some(s) => s.files.push((name, b)),
            None => out.push(Segment {
                name: key,
                files: vec![(name, b)],
            }),
        }
    }
    for s in &mut out {
        s.files.sort_by_key(|(_, b)| b.science);
    }
    out
}

/// The time of each row of a table: `m_present_time`, else `sci_m_present_time`.
pub fn row_times(table: &SensorTable) -> Vec<f64> {
    let t = table.column("m_present_time");
    let s = table.column("sci_m_present_time");
    table
        .rows
        .iter()
        .map(|r| {
            t.map(|i| r[i])
                .filter(|x| x.is_finite())
                .or_else(|| s.map(|i| r[i]))
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// Merges the tables of one segment (its flight and science files) by time:
/// the union of their sensors (first table's first), rows sorted by time, rows
/// of different tables at the same time joined into one. A sensor both carry
/// takes the first table's value where it has one.
pub fn merge_by_time(tables: &[&SensorTable]) -> SensorTable {
    if let [one] = tables {
        return (*one).clone();
    }
    let mut sensors: Vec<crate::table::Sensor> = Vec::new();
    let mut maps: Vec<Vec<usize>> = Vec::new();
    for t in tables {
        maps.push(
            t.sensors
                .iter()
                .map(|s| match sensors.iter().position(|x| x.name == s.name) {
                    Some(i) => i,
                    None => {
                        sensors.push(s.clone());
                        sensors.len() - 1
                    }
                })
                .collect(),
        );
    }
    let mut keyed: Vec<(f64, usize, usize)> = Vec::new();
    for (k, t) in tables.iter().enumerate() {
        keyed.extend(row_times(t).into_iter().enumerate().map(|(i, time)| (time, k, i)));
    }
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut last_time = f64::NAN;
    for (time, k, i) in keyed {
        if time != last_time || rows.is_empty() {
            rows.push(vec![f64::NAN; sensors.len()]);
            last_time = time;
        }
        let row = rows.last_mut().expect("a row was pushed");
        for (j, &v) in tables[k].rows[i].iter().enumerate() {
            let cell = &mut row[maps[k][j]];
            if cell.is_nan() {
                *cell = v;
            }
        }
    }
    SensorTable {
        sensors,
        rows,
        origin: crate::table::RowOrigin::Merged,
    }
}
