//! Files in and out: open a scenario JSON, a glider track CSV or a
//! flow-error CSV (picker on the web, a path field on the desktop, or drop a
//! file on the window); save the scenario, the time series (the CSV of
//! `clpt run`), the ensemble and a PNG of the window.

use crate::app::ClptApp;
use clpt_engine::Scenario;
use clpt_engine::harmonics::{self, Series};
use clpt_engine::track::{compare_track, read_track};

/// What kind of file a name and its first line describe.
#[derive(Debug, PartialEq, Eq)]
enum Kind {
    Scenario,
    FlowError,
    Track,
}

fn kind_of(name: &str, text: &str) -> Option<Kind> {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".json") || text.trim_start().starts_with('{') {
        return Some(Kind::Scenario);
    }
    let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').map(str::trim).collect();
    let has = |c: &str| header.contains(&c);
    if has("t_s") && has("u") && has("v") && !has("x_m") {
        Some(Kind::FlowError)
    } else if has("t_s") && ((has("x_m") && has("y_m")) || (has("lat_deg") && has("lon_deg"))) {
        Some(Kind::Track)
    } else {
        None
    }
}

impl ClptApp {
    /// Imports a file by its name and contents. A refused file names the
    /// problem and keeps the current scenario. Returns whether it was used.
    pub fn import_file(&mut self, name: &str, bytes: &[u8]) -> bool {
        let Ok(text) = std::str::from_utf8(bytes) else {
            self.last_error = Some(format!("{name}: not a text file (UTF-8)"));
            return false;
        };
        match kind_of(name, text) {
            Some(Kind::Scenario) => match Scenario::from_json(text) {
                Ok(s) => {
                    self.preset = name.to_string();
                    self.refit_map = true;
                    self.try_set_scenario(s)
                }
                Err(e) => {
                    self.last_error = Some(format!("{name}: {e}"));
                    false
                }
            },
            Some(Kind::FlowError) => {
                let fit = Series::from_csv(text, name)
                    .map_err(|e| e.to_string())
                    .and_then(|series| {
                        let names = harmonics::auto_constituents(series.record_length_s());
                        harmonics::fit(&series, &names).map_err(|e| e.to_string())
                    });
                match fit {
                    Ok(f) => {
                        self.notice = Some(format!(
                            "{name}: harmonic fit of {} samples ({:.1} days)",
                            f.samples,
                            f.record_length_h / 24.0
                        ));
                        self.imported_fit = Some((name.to_string(), f));
                        true
                    }
                    Err(e) => {
                        self.last_error = Some(e);
                        false
                    }
                }
            }
            Some(Kind::Track) => match read_track(text, name, self.scenario.origin) {
                Ok(track) => {
                    let Some(run) = &self.run else { return false };
                    let cmp = compare_track(run, &track, self.scenario.gps_noise_m);
                    self.notice = Some(format!(
                        "{name}: {} fixes compared with the prediction ({} outside the run)",
                        cmp.fixes.len(),
                        cmp.outside
                    ));
                    self.track = Some(cmp);
                    self.track_fixes = track;
                    true
                }
                Err(e) => {
                    self.last_error = Some(e.to_string());
                    false
                }
            },
            None => {
                self.last_error = Some(format!(
                    "{name}: not a scenario (.json), a flow-error series (t_s,u,v) or a glider track (t_s,x_m,y_m or t_s,lat_deg,lon_deg)"
                ));
                false
            }
        }
    }

    fn save(&mut self, name: &str, mime: &str, bytes: &[u8]) {
        match crate::platform::save_file(name, mime, bytes) {
            Ok(msg) => self.notice = Some(msg),
            Err(e) => self.last_error = Some(e),
        }
    }

    /// The ensemble's member positions at the snapshot nearest the time cursor, as CSV.
    pub fn ensemble_csv(&self) -> Option<String> {
        let (job, run) = (self.ensemble.as_ref()?, self.run.as_ref()?);
        let j = job.nearest_snapshot(&run.times_s, self.time_s)?;
        let (xs, ys) = job.positions.get(j)?;
        let t = run.times_s[job.snapshots[j]];
        let mut out = String::from("member,t_s,x_m,y_m\n");
        for (i, (x, y)) in xs.iter().zip(ys).enumerate() {
            out += &format!("{i},{t},{x},{y}\n");
        }
        Some(out)
    }

    /// Handles dropped and picked files, and a finished screenshot.
    pub(crate) fn poll_files(&mut self, ui: &egui::Ui) {
        let dropped = ui.input(|i| i.raw.dropped_files.clone());
        for f in dropped {
            let name = f
                .path()
                .file_name()
                .map_or("dropped file".into(), |n| n.to_string_lossy().into_owned());
            #[cfg(not(target_arch = "wasm32"))]
            match f.bytes() {
                Ok(b) => {
                    self.import_file(&name, &b);
                }
                Err(e) => self.last_error = Some(format!("{name}: {e}")),
            }
            #[cfg(target_arch = "wasm32")]
            {
                let file = f.clone();
                wasm_bindgen_futures::spawn_local(async move {
                    if let Ok(bytes) = file.bytes_async().await {
                        crate::platform::push_picked_file(name, bytes);
                    }
                });
            }
        }
        for (name, bytes) in crate::platform::take_picked_files() {
            self.import_file(&name, &bytes);
        }
        let shot = self.screenshot.lock().ok().and_then(|mut slot| slot.take());
        if let Some(image) = shot {
            let size = image.size;
            let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let mut png = Vec::new();
            let encoded = image::RgbaImage::from_raw(size[0] as u32, size[1] as u32, rgba)
                .ok_or_else(|| "screenshot: bad image size".to_string())
                .and_then(|img| {
                    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                        .map_err(|e| e.to_string())
                });
            match encoded {
                Ok(()) => self.save("clpt-lab.png", "image/png", &png),
                Err(e) => self.last_error = Some(e),
            }
        }
    }
}

/// The "Files" section of the controls.
pub fn files_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    ui.strong("Files");
    ui.label(
        egui::RichText::new(
            "Open a scenario (.json), a glider track or a flow-error series (.csv) — or drop one on the window.",
        )
        .small(),
    );
    if cfg!(target_arch = "wasm32") {
        if ui.button("Open file…").clicked() {
            crate::platform::pick_file();
        }
    } else {
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(&mut app.open_path)
                    .hint_text("path to a file")
                    .desired_width(150.0),
            );
            let go =
                ui.button("Open").clicked() || (edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)));
            if go {
                let path = app.open_path.trim().to_string();
                match std::fs::read(&path) {
                    Ok(bytes) => {
                        app.import_file(&path, &bytes);
                    }
                    Err(e) => app.last_error = Some(format!("{path}: {e}")),
                }
            }
        });
    }
    ui.horizontal_wrapped(|ui| {
        if ui.button("Save scenario").clicked() {
            let json = app.scenario.to_json_pretty();
            app.save("clpt-scenario.json", "application/json", json.as_bytes());
        }
        if let (true, Some(run)) = (ui.button("Save series CSV").clicked(), &app.run) {
            let csv = clpt_engine::output::run_to_csv(run);
            app.save("clpt-series.csv", "text/csv", csv.as_bytes());
        }
        if let Some(csv) = app.ensemble_csv().filter(|_| ui.button("Save ensemble CSV").clicked()) {
            app.save("clpt-ensemble.csv", "text/csv", csv.as_bytes());
        }
        if ui
            .button("Save PNG")
            .on_hover_text("The whole window as an image")
            .clicked()
        {
            let slot = app.screenshot.clone();
            let ctx = ui.ctx().clone();
            ui.ctx().request_screenshot(move |image| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(image);
                }
                ctx.request_repaint();
            });
        }
    });
    if let Some((name, fit)) = app.imported_fit.clone() {
        ui.label(format!(
            "{name}: mean ({:.4}, {:.4}) m/s, residual RMS {:.4} m/s",
            fit.mean[0], fit.mean[1], fit.residual_rms_m_s
        ));
        for c in &fit.constituents {
            ui.label(format!(
                "  {}: major {:.4}, minor {:.4} m/s, inclination {:.1}°, phase {:.1}°",
                c.name, c.major, c.minor, c.inclination_deg, c.phase_deg
            ));
        }
        if ui
            .button("Use the fit as the bias")
            .on_hover_text("Phases referred to the series' t_s = 0")
            .clicked()
        {
            let mut s = app.scenario.clone();
            s.bias = fit.as_bias(0.0);
            app.try_set_scenario(s);
        }
    }
    if let Some(b) = app.track.as_ref().and_then(|cmp| cmp.bias) {
        ui.label(format!(
            "bias from the track: ({:.4}, {:.4}) m/s from {} fixes",
            b.bias_m_s.x, b.bias_m_s.y, b.fixes_used
        ));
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
