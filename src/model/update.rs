//! The one writer: [`Model::apply`] changes the model for an action and
//! returns the effects the platform carries out.

use super::action::{Action, Effect, GisFormat, LinkOutcome};
use super::{BIAS_STD_RANGE, MAX_ENSEMBLE_MEMBERS, Marker, Model, PLAY_RATE_H_PER_S, Source};

impl Model {
    /// Applies one action and returns what the platform must do.
    pub fn apply(&mut self, action: Action) -> Vec<Effect> {
        self.stage_runs.updates += 1;
        let before = self.revision();
        let mut effects = Vec::new();
        match action {
            Action::SetScenario(s) => {
                self.set_scenario(*s);
            }
            Action::Refuse(msg) => self.messages.error = Some(msg),
            Action::Notify(msg) => self.messages.notice = Some(msg),
            Action::LoadPreset(id) => {
                self.load(Source::Preset(id), id.scenario());
            }
            Action::Reset => {
                self.reset();
            }
            Action::OpenLink(fragment) => {
                self.open_link(&fragment);
            }
            Action::PickFile => effects.push(Effect::PickFile),
            Action::OpenPath(path) => {
                let path = path.trim();
                if path.is_empty() {
                    self.messages.error = Some("open: type the path of a file first".into());
                } else {
                    effects.push(Effect::ReadFile(path.to_string()));
                }
            }
            Action::Import { name, bytes } => {
                self.import(&name, &bytes);
            }
            Action::MoveMarker(Marker::Goal, p_m) if self.deployment_run().is_some() => {
                // The deployment's goal is where the user puts it: the run is compared from now on.
                if let Err(e) = self.set_deployment_goal_at(p_m) {
                    self.messages.error = Some(e);
                }
            }
            Action::SetDeploymentGoal { lat_deg, lon_deg } => {
                let parse = |text: &str, what: &str, max: f64| {
                    text.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.abs() <= max)
                        .ok_or_else(|| format!("goal {what}: type a number in [-{max}, {max}] degrees, got {text:?}"))
                };
                let result = parse(&lat_deg, "latitude", 90.0)
                    .and_then(|la| parse(&lon_deg, "longitude", 180.0).map(|lo| (la, lo)))
                    .and_then(|(la, lo)| self.set_deployment_goal(la, lo));
                match result {
                    Ok(()) => self.doc.typed_places += 1,
                    Err(e) => self.messages.error = Some(e),
                }
            }
            Action::MoveMarker(marker, p_m) => {
                let mut s = self.scenario().clone();
                match marker {
                    Marker::Goal => s.goal = p_m,
                    Marker::Start => s.start = p_m,
                    Marker::TransectEnd => s.transect_end = Some(p_m),
                }
                self.set_scenario(s);
            }
            Action::SetTime(t_s) => {
                if t_s.is_finite() {
                    self.clock.time_s = t_s.clamp(0.0, self.scenario().duration_s);
                    self.mark_changed();
                }
            }
            Action::SetPlaying(p) => self.clock.playing = p,
            Action::SetPlayRate(r) => {
                if r.is_finite() {
                    self.clock.rate_h_per_s = r.clamp(*PLAY_RATE_H_PER_S.start(), *PLAY_RATE_H_PER_S.end());
                }
            }
            Action::Tick { wall_s } => self.tick(wall_s),
            Action::SetBiasStd(v) => {
                if BIAS_STD_RANGE.contains(v) {
                    self.uncertainty.bias_std_m_s = v;
                    self.restart_ensemble();
                }
            }
            Action::SetShowEllipse(on) => self.uncertainty.show_ellipse = on,
            Action::SetEnsembleMembers(n) => {
                self.uncertainty.ensemble_members = n.min(MAX_ENSEMBLE_MEMBERS);
                self.restart_ensemble();
            }
            Action::SetEstimator(e) => {
                if let Err(msg) = e.check() {
                    self.messages.error = Some(msg.to_string());
                } else if e != self.uncertainty.estimator {
                    self.uncertainty.estimator = e;
                    self.start_estimate();
                }
            }
            Action::UseFitAsBias => {
                if let Some(fit) = self.imported_fit() {
                    let mut s = self.scenario().clone();
                    s.bias = fit.fit.as_bias(0.0);
                    self.set_scenario(s);
                }
            }
            Action::SaveScenario => effects.push(Effect::Save {
                name: "clpt-scenario.json",
                mime: "application/json",
                bytes: self.scenario().to_json_pretty().into_bytes(),
            }),
            Action::SaveSeriesCsv => effects.push(Effect::Save {
                name: "clpt-series.csv",
                mime: "text/csv",
                bytes: clpt_engine::simulation::output::run_to_csv(self.run()).into_bytes(),
            }),
            Action::SaveEnsembleCsv => match self.ensemble_csv() {
                Some(csv) => effects.push(Effect::Save {
                    name: "clpt-ensemble.csv",
                    mime: "text/csv",
                    bytes: csv.into_bytes(),
                }),
                None => self.messages.error = Some("no ensemble to save: set ensemble members above 0".into()),
            },
            Action::SavePng => effects.push(Effect::Screenshot),
            Action::LandLoaded(asset) => self.set_land(asset),
            Action::UseOceanModel {
                layer,
                start_time,
                velocity,
                coastline,
            } => {
                self.use_ocean_model(&layer, start_time, velocity, coastline);
            }
            Action::SaveGliderFlowError => match self.glider_flow_error() {
                Some(fe) if !fe.samples.is_empty() => effects.push(Effect::Save {
                    name: "flow-error-at-glider.csv",
                    mime: "text/csv",
                    bytes: fe.to_csv().into_bytes(),
                }),
                _ => self.messages.error = Some("no flow error at the glider: open glider files with currents".into()),
            },
            Action::FitGliderFlowError => self.fit_glider_flow_error(),
            Action::CompareAtFixes => self.compare_at_fixes(),
            Action::StartAtGliderFix(k) => {
                if let Err(e) = self.run_on_deployment(Some(k)) {
                    self.messages.error = Some(e);
                }
            }
            Action::UseGliderFlowErrorMean => {
                if let Some(mean) = self.glider_flow_error().and_then(|fe| fe.mean_m_s) {
                    let mut s = self.scenario().clone();
                    s.bias = clpt_engine::Bias::Constant {
                        velocity: [mean.x, mean.y],
                    };
                    self.set_scenario(s);
                }
            }
            Action::ClearGlider => {
                self.deployment.glider_files.clear();
                self.deployment.glider = None;
                self.deployment.deployment_run = None;
                self.deployment.deployment_goal = None;
                self.deployment.glider_fe_from_file = None;
                self.clear_track();
            }
            Action::StartMap(spec) => self.start_map(spec),
            Action::CancelMap => self.cancel_map(),
            Action::SaveMapCsv => match self.map() {
                Some(map) => effects.push(Effect::Save {
                    name: "clpt-map.csv",
                    mime: "text/csv",
                    bytes: map.to_csv().into_bytes(),
                }),
                None => self.messages.error = Some("no map to save: compute one first".into()),
            },
            Action::ExportGis(format) => match self.gis_export(format) {
                Ok((name, mime, text)) => effects.push(Effect::Save {
                    name,
                    mime,
                    bytes: text.into_bytes(),
                }),
                Err(e) => self.messages.error = Some(e),
            },
            Action::CopyLink => {
                effects.push(Effect::CopyLink(self.fragment()));
                self.messages.notice = Some("Link copied to the clipboard.".into());
            }
            Action::OpenLesson(id) => {
                self.open_lesson(&id);
            }
            Action::StepLesson(delta) => {
                self.step_lesson(delta);
            }
            Action::CloseLesson => self.close_lesson(),
            Action::StartChallenge { seed, max_bias_m_s } => {
                self.start_challenge(seed, max_bias_m_s);
            }
            Action::RevealChallenge => self.reveal_challenge(),
            Action::EndChallenge => self.end_challenge(),
        }
        self.check_lesson();
        if self.revision() != before {
            effects.push(Effect::SetFragment(self.fragment()));
        }
        effects
    }

    /// Applies actions in order and collects their effects.
    pub fn apply_all(&mut self, actions: impl IntoIterator<Item = Action>) -> Vec<Effect> {
        actions.into_iter().flat_map(|a| self.apply(a)).collect()
    }

    /// The link fragment of the current scenario: `s1.…`, or `lesson/<id>`
    /// while a lesson's scenario is shown as the lesson gave it.
    pub fn fragment(&self) -> String {
        if let (Source::Lesson { id }, true) = (self.source(), self.is_as_loaded()) {
            return format!("lesson/{id}");
        }
        clpt_engine::export::share::fragment_from_scenario(self.scenario())
    }

    /// Loads the scenario of a link fragment; a malformed one keeps the current
    /// scenario and says why. Fragments that are not scenario links (`dev`) are ignored.
    pub fn open_link(&mut self, fragment: &str) -> LinkOutcome {
        use clpt_engine::export::share::{ShareError, scenario_from_fragment};
        if let Some(id) = fragment.trim_start_matches('#').strip_prefix("lesson/") {
            return if self.open_lesson(id) {
                LinkOutcome::Loaded
            } else {
                LinkOutcome::Refused
            };
        }
        match scenario_from_fragment(fragment) {
            Ok(s) => {
                if self.load_or_wait(Source::Link, s) {
                    LinkOutcome::Loaded
                } else {
                    LinkOutcome::Refused
                }
            }
            Err(ShareError::Missing) => LinkOutcome::NotALink,
            Err(e) => {
                self.messages.error = Some(format!("link refused: {e}"));
                LinkOutcome::Refused
            }
        }
    }

    /// The export of the run in a GIS format: file name, MIME type, text.
    fn gis_export(&self, format: GisFormat) -> Result<(&'static str, &'static str, String), String> {
        use clpt_engine::export::gis;
        let (s, run) = (self.scenario(), self.run());
        let out = match format {
            GisFormat::GeoJson => ("clpt-tracks.geojson", "application/geo+json", gis::to_geojson(s, run)),
            GisFormat::Kml => (
                "clpt-tracks.kml",
                "application/vnd.google-earth.kml+xml",
                gis::to_kml(s, run),
            ),
            GisFormat::Gpx => ("clpt-tracks.gpx", "application/gpx+xml", gis::to_gpx(s, run)),
            GisFormat::Slocum => ("goto_l10.ma", "text/plain", gis::to_slocum_goto(s)),
        };
        let (name, mime, text) = out;
        text.map(|t| (name, mime, t)).map_err(|e| format!("{name}: {e}"))
    }

    fn tick(&mut self, wall_s: f64) {
        if !self.clock.playing || !wall_s.is_finite() {
            return;
        }
        self.clock.time_s += wall_s.clamp(0.0, 0.1) * self.clock.rate_h_per_s * 3600.0;
        if self.clock.time_s >= self.scenario().duration_s {
            self.clock.time_s = 0.0;
        }
    }
}
