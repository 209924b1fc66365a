//! Actions: the only way the model changes. Panels push them while they draw
//! (they see the model read-only); the shell applies them once, after every
//! panel has drawn, with [`Model::apply`](crate::model::Model::apply). What an action needs from the
//! platform (the address bar, a download, the clipboard, a screenshot) comes
//! back as [`Effect`]s for `platform` to carry out.

use crate::model::Marker;
use crate::state::land_asset::LandAsset;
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
    /// The bias model the estimate from the fixes assumes.
    SetEstimator(clpt_engine::estimation::shown::Estimator),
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
        /// Whether the coastline counts as land (`false`: the model's mask alone).
        coastline: bool,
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
    /// Make the run the deployment's from its fix of this index (0: its first), its time as t = 0.
    StartAtGliderFix(usize),
    /// Where the deployment's glider was going, as typed (degrees north, east).
    SetDeploymentGoal {
        /// Latitude, as typed.
        lat_deg: String,
        /// Longitude, as typed.
        lon_deg: String,
    },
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
            Action::LoadPreset(clpt_engine::presets::PresetId::FieldCase) => Some(format!(
                "Running the field case over seeds 1–{}…",
                clpt_engine::studies::field::DEFAULT_SEEDS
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
