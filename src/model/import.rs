//! Files in: a scenario JSON, a glider track CSV, a flow-error CSV, an
//! ocean-model NetCDF file, or glider files (NGDAC NetCDF, ERDDAP CSV, Slocum
//! `.dba`, Slocum binary files and their sensor-list caches), told apart by
//! their first bytes, name and header. A refused file
//! names the problem (its line, field or variable) and keeps the current
//! scenario.

use crate::model::{Model, Source, track_summary};
use clpt_engine::Scenario;
use clpt_engine::estimation::harmonics::{self, Series};
use clpt_engine::estimation::track::read_track;

/// What kind of file a name and its first line describe.
#[derive(Debug, PartialEq, Eq)]
enum Kind {
    Scenario,
    FlowError,
    Track,
    /// ERDDAP-style CSV or Slocum `.dba` text of a glider deployment.
    GliderText,
}

/// A JSON object with a `lessons` key is a lessons file, not a scenario.
fn is_lessons_file(text: &str) -> bool {
    serde_json::from_str::<serde_json::Map<String, serde_json::Value>>(text).is_ok_and(|m| m.contains_key("lessons"))
}

fn kind_of(name: &str, text: &str) -> Option<Kind> {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".json") || text.trim_start().starts_with('{') {
        return Some(Kind::Scenario);
    }
    let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').map(str::trim).collect();
    let has = |c: &str| header.contains(&c);
    if lower.ends_with(".dba") || (has("time") && has("latitude") && has("longitude")) {
        return Some(Kind::GliderText);
    }
    if has("t_s") && has("u") && has("v") && !has("x_m") {
        Some(Kind::FlowError)
    } else if has("t_s") && ((has("x_m") && has("y_m")) || (has("lat_deg") && has("lon_deg"))) {
        Some(Kind::Track)
    } else {
        None
    }
}

/// Whether opening a file needs the file readers (in the browser, the second
/// wasm module, fetched the first time): NetCDF and glider data files; not
/// scenarios, lessons, tracks, flow-error series or sensor-list caches.
pub fn needs_file_readers(name: &str, bytes: &[u8]) -> bool {
    if clpt_ocean::outside::is_netcdf(bytes) {
        return true;
    }
    match clpt_glider::detect_format(name, bytes) {
        Ok(clpt_glider::Format::SlocumBinary | clpt_glider::Format::SlocumAscii) => true,
        Ok(clpt_glider::Format::SensorCache) => false,
        _ => std::str::from_utf8(bytes).is_ok_and(|text| kind_of(name, text) == Some(Kind::GliderText)),
    }
}

impl Model {
    /// Imports a file by its name and contents. Returns whether it was used.
    pub(crate) fn import(&mut self, name: &str, bytes: &[u8]) -> bool {
        if clpt_ocean::outside::is_netcdf(bytes) {
            return self.import_netcdf(name, bytes);
        }
        match clpt_glider::detect_format(name, bytes) {
            Ok(clpt_glider::Format::SensorCache) => return self.add_sensor_cache(name, bytes),
            Ok(clpt_glider::Format::SlocumBinary) => {
                if let Some(crc) = clpt_glider::slocum::missing_cache(bytes, &self.deployment.sensor_caches) {
                    self.deployment.waiting_for_cache.retain(|(n, _)| n != name);
                    self.deployment
                        .waiting_for_cache
                        .push((name.to_string(), bytes.to_vec()));
                    self.messages.error = Some(format!(
                        "{name}: its sensor list is in the cache file {crc}.cac (or {crc}.ccc), from the glider's cache/ folder: open it too, and {name} will be read"
                    ));
                    return false;
                }
                return self.add_glider_file(name, bytes).map_or_else(
                    |e| {
                        self.messages.error = Some(e);
                        false
                    },
                    |()| true,
                );
            }
            // Not text either: what its first bytes are not (it names the file).
            Err(e) if std::str::from_utf8(bytes).is_err() => {
                self.messages.error = Some(e.to_string());
                return false;
            }
            _ => {}
        }
        let Ok(text) = std::str::from_utf8(bytes) else {
            self.messages.error = Some(format!("{name}: not a text file (UTF-8)"));
            return false;
        };
        let result = match kind_of(name, text) {
            Some(Kind::Scenario) if is_lessons_file(text) => crate::state::lessons::LessonBook::from_json(text)
                .map_err(|e| format!("{name}: {e}"))
                .map(|book| {
                    let n = book.lessons.len();
                    let opened = self.set_lessons(book);
                    self.messages.notice = Some(format!("{name}: {n} lessons"));
                    opened
                }),
            Some(Kind::Scenario) => Scenario::from_json(text)
                .map_err(|e| format!("{name}: {e}"))
                .map(|s| self.load_or_wait(Source::File { name: name.to_string() }, s)),
            Some(Kind::GliderText) => self.add_glider_file(name, bytes).map(|()| true),
            Some(Kind::FlowError) => Series::from_csv(text, name)
                .map_err(|e| e.to_string())
                .and_then(|series| {
                    let names = series.auto_constituents();
                    harmonics::fit(&series, &names).map_err(|e| e.to_string())
                })
                .map(|fit| {
                    self.messages.notice = Some(format!(
                        "{name}: harmonic fit of {} samples ({:.1} days)",
                        fit.samples,
                        fit.record_length_h / 24.0
                    ));
                    self.set_imported_fit(name.to_string(), fit);
                    true
                }),
            Some(Kind::Track) => read_track(text, name, self.scenario().origin)
                .map_err(|e| e.to_string())
                .map(|fixes| {
                    let cmp = &self.set_track(fixes).comparison;
                    self.messages.notice = Some(format!("{name}: {}", track_summary(cmp)));
                    true
                }),
            None => Err(format!(
                "{name}: not a scenario (.json), a flow-error series (t_s,u,v) or a glider track (t_s,x_m,y_m or t_s,lat_deg,lon_deg)"
            )),
        };
        result.unwrap_or_else(|e| {
            self.messages.error = Some(e);
            false
        })
    }
}

impl Model {
    /// A NetCDF file: a glider's (NGDAC profile files) or an ocean model's.
    fn import_netcdf(&mut self, name: &str, bytes: &[u8]) -> bool {
        let as_glider = self.add_glider_file(name, bytes);
        let result = match as_glider {
            Ok(()) => Ok(()),
            Err(glider) => self
                .import_ocean(name, bytes)
                .map_err(|ocean| format!("{ocean} (read as glider files: {glider})")),
        };
        result.map_or_else(
            |e| {
                self.messages.error = Some(e);
                false
            },
            |()| true,
        )
    }

    /// Keeps a Slocum sensor-list cache for the binary files that name it
    /// (opened with it, before or after), and reads the deployment again if one is open.
    fn add_sensor_cache(&mut self, name: &str, bytes: &[u8]) -> bool {
        let crc = match self.deployment.sensor_caches.add(name, bytes) {
            Ok(crc) => crc,
            Err(e) => {
                self.messages.error = Some(e.to_string());
                return false;
            }
        };
        self.messages.notice = Some(format!(
            "{name}: sensor list {crc} kept for the Slocum files that name it"
        ));
        let (ready, waiting): (Vec<_>, Vec<_>) = std::mem::take(&mut self.deployment.waiting_for_cache)
            .into_iter()
            .partition(|(_, b)| clpt_glider::slocum::missing_cache(b, &self.deployment.sensor_caches).is_none());
        self.deployment.waiting_for_cache = waiting;
        if ready.is_empty() {
            if !self.deployment.glider_files.is_empty()
                && let Err(e) = self.import_glider()
            {
                self.messages.error = Some(e);
            }
            return true;
        }
        self.messages.error = None;
        for (n, b) in ready {
            if let Err(e) = self.add_glider_file(&n, &b) {
                self.messages.error = Some(e);
            }
        }
        true
    }

    /// Adds a glider file to those opened so far and reads them together as
    /// one deployment, which the run becomes ([`Model::run_on_deployment`]);
    /// a file the reader refuses is dropped again. When the run cannot be the
    /// deployment's, it stays, the deployment is compared with it, and the
    /// notice says why.
    fn add_glider_file(&mut self, name: &str, bytes: &[u8]) -> Result<(), String> {
        let decoded =
            clpt_glider::decode_file(name, bytes, &self.deployment.sensor_caches).map_err(|e| e.to_string())?;
        self.stage_runs.glider_decodes += 1;
        clpt_glider::merge_decoded(vec![decoded.clone()], Vec::new()).map_err(|e| e.to_string())?;
        self.deployment.glider_files.retain(|d| d.name() != name);
        self.deployment.glider_files.push(decoded);
        let why = match self.run_on_deployment(None) {
            Ok(()) => return Ok(()),
            Err(why) => why,
        };
        if let Err(e) = self.import_glider() {
            // No fixes yet: science files or a segment without a GPS fix,
            // opened (or arriving, in the browser) before the flight files
            // that hold the fixes. Kept for them; any other refusal drops it.
            if self.read_deployment().is_ok_and(|d| d.fixes.is_empty()) {
                self.messages.notice = Some(format!(
                    "{name}: kept; the glider files so far have no surfacing fix: open the flight files (.sbd, .dbd or the NetCDF profiles) with them"
                ));
                return Ok(());
            }
            self.deployment.glider_files.retain(|d| d.name() != name);
            return Err(e);
        }
        let read = self.messages.notice.take().unwrap_or_default();
        self.messages.notice = Some(format!("{read}; the run stays where it was: {why}"));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_are_told_apart() {
        assert_eq!(kind_of("a.json", "{}"), Some(Kind::Scenario));
        assert_eq!(kind_of("a.csv", "t_s,u,v\n0,1,2"), Some(Kind::FlowError));
        assert_eq!(kind_of("a.csv", "t_s, x_m, y_m\n"), Some(Kind::Track));
        assert_eq!(kind_of("a.csv", "t_s,lat_deg,lon_deg\n"), Some(Kind::Track));
        assert_eq!(kind_of("a.csv", "a,b\n"), None);
    }
}
