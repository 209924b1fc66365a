//! The sensor list of a binary file: one line per sensor of the glider,
//! `s: T 12 3 4 m_depth m` — whether this file carries it (`T`/`F`), its
//! number in the glider's list, its column in this file (−1 when not
//! carried), its bytes per value and its name and units. A file carries the
//! list after its header unless `sensor_list_factored: 1`; then the list is
//! in the cache file `<sensor_list_crc>.cac` (or the compressed `.ccc`).

use crate::error::GliderError;
use crate::table::Sensor;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The sensors one file carries, in the file's column order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SensorList {
    /// The carried sensors, by column.
    pub carried: Vec<Sensor>,
    /// How many sensors the glider's whole list has.
    pub total: usize,
}

/// Most sensors a list may have (real gliders have under 3000).
const MAX_SENSORS: usize = 100_000;

/// Parses `lines` of `s:` sensor lines (all of them: `total` when known). `what` names the source in messages.
pub(crate) fn parse_list(what: &str, text: &str, total: Option<usize>) -> Result<SensorList, GliderError> {
    let mut carried: Vec<(usize, Sensor)> = Vec::new();
    let mut count = 0usize;
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        count += 1;
        if count > MAX_SENSORS {
            return Err(GliderError::file(what, format!("more than {MAX_SENSORS} sensors")));
        }
        let bad = |m: &str| GliderError::line(what, i + 1, format!("sensor line {line:?}: {m}"));
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 6 || f[0] != "s:" {
            return Err(bad("expected `s: T|F number column bytes name [units]`"));
        }
        let used = match f[1] {
            "T" => true,
            "F" => false,
            _ => return Err(bad("the carried flag must be T or F")),
        };
        let column: i64 = f[3].parse().map_err(|_| bad("the column is not a whole number"))?;
        let bytes: u8 = f[4]
            .parse()
            .ok()
            .filter(|b| [1, 2, 4, 8].contains(b))
            .ok_or_else(|| bad("bytes per value must be 1, 2, 4 or 8"))?;
        if used {
            let column = usize::try_from(column).map_err(|_| bad("a carried sensor needs a column ≥ 0"))?;
            carried.push((
                column,
                Sensor {
                    name: f[5].to_string(),
                    units: f.get(6).map_or_else(String::new, |u| u.to_string()),
                    bytes,
                },
            ));
        }
        if total == Some(count) {
            break;
        }
    }
    if let Some(n) = total
        && count != n
    {
        return Err(GliderError::file(
            what,
            format!("the sensor list has {count} sensors but the file says total_num_sensors: {n}"),
        ));
    }
    carried.sort_by_key(|(c, _)| *c);
    if let Some((k, (c, _))) = carried.iter().enumerate().find(|(k, (c, _))| k != c) {
        return Err(GliderError::file(
            what,
            format!(
                "carried sensor columns must be 0 to {} without gaps; found {c} at place {k}",
                carried.len().saturating_sub(1)
            ),
        ));
    }
    Ok(SensorList {
        carried: carried.into_iter().map(|(_, s)| s).collect(),
        total: count,
    })
}

/// Sensor-list caches by crc (lower-case hex), as opened or found beside the data.
#[derive(Debug, Clone, Default)]
pub struct SensorCache {
    lists: BTreeMap<String, Arc<str>>,
}

/// True when a file name is a sensor-list cache (`.cac`, or compressed `.ccc`).
pub fn is_cache_name(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    lower.ends_with(".cac") || lower.ends_with(".ccc")
}

/// The crc a cache file's name gives: its stem, e.g. `093bd5ed` of `cache/093BD5ED.CAC`.
fn crc_of_name(name: &str) -> Option<String> {
    let base = name.rsplit(['/', '\\']).next()?;
    let (stem, _) = base.rsplit_once('.')?;
    (stem.len() == 8 && stem.chars().all(|c| c.is_ascii_hexdigit())).then(|| stem.to_ascii_lowercase())
}

impl SensorCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a cache file (`<crc>.cac`, or `.ccc` compressed); returns its crc.
    pub fn add(&mut self, name: &str, bytes: &[u8]) -> Result<String, GliderError> {
        let crc = crc_of_name(name).ok_or_else(|| {
            GliderError::file(
                name,
                "a sensor-list cache is named by its crc: 8 hex digits and .cac or .ccc, e.g. 093bd5ed.cac",
            )
        })?;
        let plain = if name.to_ascii_lowercase().ends_with(".ccc") {
            super::compressed::decompress(name, bytes)?
        } else {
            bytes.to_vec()
        };
        let text = String::from_utf8(plain).map_err(|_| {
            GliderError::file(
                name,
                "a sensor-list cache is text (`s: …` lines); this one is not UTF-8",
            )
        })?;
        parse_list(name, &text, None)?;
        self.lists.insert(crc.clone(), Arc::from(text));
        Ok(crc)
    }

    /// Every list held, as `(crc, text)`: what an outside decoder is given.
    pub fn lists(&self) -> Vec<(String, String)> {
        self.lists.iter().map(|(c, t)| (c.clone(), t.to_string())).collect()
    }

    /// Adds a list by its crc and text (as [`SensorCache::lists`] gives them), checked as [`SensorCache::add`] checks a file.
    pub fn add_list(&mut self, crc: &str, text: &str) -> Result<(), GliderError> {
        let name = format!("{crc}.cac");
        let crc = crc_of_name(&name)
            .ok_or_else(|| GliderError::file(&name, "a sensor list's crc is 8 hex digits, e.g. 093bd5ed"))?;
        parse_list(&name, text, None)?;
        self.lists.insert(crc, Arc::from(text));
        Ok(())
    }

    /// The list of `crc` (any case), as text.
    pub(crate) fn get(&self, crc: &str) -> Option<&str> {
        self.lists.get(&crc.to_ascii_lowercase()).map(|s| &**s)
    }

    /// The crcs held, lower-case.
    pub fn crcs(&self) -> impl Iterator<Item = &str> {
        self.lists.keys().map(String::as_str)
    }

    /// True when no list is held.
    pub fn is_empty(&self) -> bool {
        self.lists.is_empty()
    }
}
