//! Actions: the only way the model changes. Panels push them while they draw
//! (they see the model read-only); the shell applies them once, after every
//! panel has drawn, with [`Model::apply`]. What an action needs from the
//! platform (the address bar, a download, the clipboard, a screenshot) comes
//! back as [`Effect`]s for `platform` to carry out.

use crate::model::{BIAS_STD_RANGE, MAX_ENSEMBLE_MEMBERS, Marker, Model, PLAY_RATE_H_PER_S, Source};
use clpt_engine::Scenario;
use clpt_engine::presets::PresetId;

/// Something the user (or the shell) asked for.
#[must_use = "an action does nothing until it is pushed and applied"]
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Replace the scenario with an edited one (refused if invalid).
    SetScenario(Box<Scenario>),
    /// A field refused what was typed; the message names the field and its range.
    Refuse(String),
    /// Show an informational message.
    Notify(String),
    /// Load a built-in scenario.
    LoadPreset(PresetId),
    /// Go back to the scenario as its source gave it.
    Reset,
    /// Open a link fragment (`s1.…`); other fragments are ignored.
    OpenLink(String),
    /// Ask the platform for a file: the browser's picker.
    PickFile,
    /// Read a file by path (desktop) and open it.
    OpenPath(String),
    /// Open a file by its name and contents (scenario, track or flow-error series).
    Import {
        /// The file's name.
        name: String,
        /// Its contents.
        bytes: Vec<u8>,
    },
    /// Move a marker to a position (east/north m).
    MoveMarker(Marker, [f64; 2]),
    /// Open the lesson with this id.
    OpenLesson(String),
    /// Open the next (+1) or previous (−1) lesson.
    StepLesson(isize),
    /// Close the lesson (its scenario stays).
    CloseLesson,
    /// Start the "find the bias" challenge on the current scenario.
    StartChallenge {
        /// The seed (the same seed gives the same challenge everywhere).
        seed: u64,
        /// The largest |f| of the hidden bias, m/s.
        max_bias_m_s: f64,
    },
    /// Show the challenge's hidden bias.
    RevealChallenge,
    /// End the challenge.
    EndChallenge,
    /// Put the time cursor at `t_s` (clamped to the run).
    SetTime(f64),
    /// Start or stop the animation.
    SetPlaying(bool),
    /// Simulated hours per wall-clock second while playing.
    SetPlayRate(f64),
    /// Advance the cursor by `wall_s` seconds of wall time, if playing.
    Tick {
        /// Wall-clock time since the last frame, s.
        wall_s: f64,
    },
    /// Standard deviation of each bias component for the ellipse and the ensemble, m/s.
    SetBiasStd(f64),
    /// Show or hide the 2σ ellipse.
    SetShowEllipse(bool),
    /// Number of Monte Carlo members (0: none).
    SetEnsembleMembers(usize),
    /// Put the imported harmonic fit in the scenario as its bias.
    UseFitAsBias,
    /// Download/save the scenario JSON.
    SaveScenario,
    /// Download/save the time series CSV.
    SaveSeriesCsv,
    /// Download/save the ensemble at the cursor as CSV.
    SaveEnsembleCsv,
    /// Download/save a PNG of the window.
    SavePng,
    /// Copy the link that carries the scenario.
    CopyLink,
    /// The coastline asset arrived (decoded).
    LandLoaded(LandAsset),
    /// Make the open ocean-model file the model flow (its layer, and the file
    /// time that is the run's t = 0; `None`: the file's first time).
    UseOceanModel {
        /// `surface`, `depth-average` or `depth:<m>`.
        layer: String,
        /// ISO 8601 date-time.
        start_time: Option<String>,
        /// The velocity variables `(u, v)` chosen instead of the discovered pair.
        velocity: Option<(String, String)>,
    },
    /// Forget the glider files opened so far.
    ClearGlider,
    /// Download/save the flow error at the glider (`t_s,u,v`).
    SaveGliderFlowError,
    /// Fit the harmonic analysis to the flow error at the glider (then *Use the fit as the bias*).
    FitGliderFlowError,
    /// Make the mean flow error at the glider the scenario's constant bias.
    UseGliderFlowErrorMean,
    /// Compare the run with the glider's later fixes: the observed error against the predictions.
    CompareAtFixes,
    /// Start the run at the glider's fix of this index (0: its first), its time as t = 0.
    StartAtGliderFix(usize),
    /// Download/save the tracks and fixes (or the goal as Slocum waypoints).
    ExportGis(GisFormat),
    /// Compute a predictability map (in the map worker, or a slice of cells per frame).
    StartMap(clpt_engine::studies::predictability::MapSpec),
    /// Drop the predictability map.
    CancelMap,
    /// Download/save the map as CSV.
    SaveMapCsv,
}

/// The GIS formats the app exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GisFormat {
    /// GeoJSON (RFC 7946).
    GeoJson,
    /// KML 2.2.
    Kml,
    /// GPX 1.1.
    Gpx,
    /// A Slocum goto waypoint file.
    Slocum,
}

/// A coastline asset, decoded and as its bytes (the map worker is sent
/// those), as an action carries it (compared by identity).
#[derive(Clone)]
pub struct LandAsset {
    /// The decoded coastline.
    pub land: std::sync::Arc<clpt_engine::land::Land>,
    /// The asset's bytes.
    pub bytes: std::sync::Arc<Vec<u8>>,
}

impl LandAsset {
    /// Decodes a coastline asset's bytes (`assets/coast/land-*.bin`).
    pub fn decode(bytes: Vec<u8>) -> Result<Self, clpt_engine::land::LandError> {
        let land = std::sync::Arc::new(clpt_engine::land::Land::from_bytes(&bytes)?);
        Ok(Self {
            land,
            bytes: std::sync::Arc::new(bytes),
        })
    }
}

impl PartialEq for LandAsset {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.land, &other.land)
    }
}

impl std::fmt::Debug for LandAsset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LandAsset({})", self.land.scale_name())
    }
}

/// What the platform must do after an action.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Write the scenario's fragment into the address bar (web).
    SetFragment(String),
    /// Offer a file: a download on the web, a file in the current directory on the desktop.
    Save {
        /// File name.
        name: &'static str,
        /// MIME type.
        mime: &'static str,
        /// Contents.
        bytes: Vec<u8>,
    },
    /// Put the link of this fragment on the clipboard.
    CopyLink(String),
    /// Take a screenshot of the window and save it as PNG.
    Screenshot,
    /// Show the browser's file picker (the file comes back as [`Action::Import`]).
    PickFile,
    /// Read the file at this path (desktop; it comes back as [`Action::Import`]).
    ReadFile(String),
}

/// The actions pushed during a frame.
#[derive(Debug, Default)]
pub struct Actions(Vec<Action>);

impl Actions {
    /// Queues an action.
    pub fn push(&mut self, action: Action) {
        self.0.push(action);
    }

    /// Takes the queued actions.
    pub fn take(&mut self) -> Vec<Action> {
        std::mem::take(&mut self.0)
    }

    /// True when nothing is queued.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// Files from this size on are opened after a frame that says so (parsing
/// them can take longer than a frame).
pub const SLOW_FILE_BYTES: usize = 4_000_000;

impl Action {
    /// What a slow action is doing, for the notice drawn before it runs (it
    /// blocks the frame: the browser has no threads here); `None` for the quick ones.
    pub fn busy_label(&self) -> Option<String> {
        match self {
            Action::UseOceanModel { layer, .. } => Some(format!(
                "Reading the {layer} layer of the model file and projecting it onto the map…"
            )),
            Action::Import { name, bytes } if bytes.len() >= SLOW_FILE_BYTES => {
                Some(format!("Opening {name} ({:.1} MB)…", bytes.len() as f64 / 1e6))
            }
            _ => None,
        }
    }
}

/// What opening a link did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkOutcome {
    /// The link's scenario is shown.
    Loaded,
    /// The fragment is not a scenario link (e.g. `#dev`).
    NotALink,
    /// The link was refused; the messages say why.
    Refused,
}

impl Model {
    /// Applies one action and returns what the platform must do.
    pub fn apply(&mut self, action: Action) -> Vec<Effect> {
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
            } => {
                self.use_ocean_model(&layer, start_time, velocity);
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
            Action::StartAtGliderFix(k) => self.start_at_glider_fix(k),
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
                self.glider_files.clear();
                self.glider = None;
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
