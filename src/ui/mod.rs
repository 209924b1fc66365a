//! The panels. Each draws from the model (read-only) and its own view state,
//! and pushes actions; none changes the model. `theme` holds the look and
//! `units` the display units they share.

/// Named places on screen (a button, a plot's axis ends) that the test hook
/// publishes so browser tests can click what a person would click.
#[derive(Debug, Clone, Default)]
pub struct Landmarks(Vec<(&'static str, egui::Rect)>);

impl Landmarks {
    /// Records where `name` was drawn this frame.
    pub fn mark(&mut self, name: &'static str, rect: egui::Rect) {
        self.0.push((name, rect));
    }

    /// Forgets last frame's places.
    pub fn clear(&mut self) {
        self.0.clear();
    }

    /// Where `name` was drawn, if it was.
    pub fn get(&self, name: &str) -> Option<egui::Rect> {
        self.0.iter().rev().find(|(n, _)| *n == name).map(|(_, r)| *r)
    }
}

pub mod compass;
pub mod controls;
pub mod datafiles;
pub mod fields;
pub mod files;
pub mod focus;
pub mod form;
pub mod land;
pub mod lessons;
pub mod map;
pub mod plots;
pub mod predict;
pub mod summary;
pub mod teach;
pub mod theme;
pub mod top_bar;
pub mod units;

/// What only the UI remembers: edit buffers, drags, the narrow layout's choice.
#[derive(Default)]
pub struct View {
    /// The controls panel's state (field buffers, compass drag, path field).
    pub controls: controls::ControlsView,
    /// The map's state (drag, fit, marker positions).
    pub map: map::MapView,
    /// On a narrow window: show the controls (true) or the map (false).
    pub narrow_controls: bool,
    /// Presentation mode: no controls panel, the app zoomed for a projector.
    pub presentation: bool,
    /// The zoom factor presentation mode last set (None: it never did).
    pub(crate) presented_zoom: Option<bool>,
    /// Named places on screen this frame (for the test hook).
    pub landmarks: Landmarks,
    /// The model's load count the view last adjusted to.
    pub(crate) seen_loads: Option<u64>,
    /// The model's count of typed places the map last refitted to.
    pub(crate) seen_typed_places: Option<u64>,
    /// The keyboard focus ring.
    pub focus: focus::FocusView,
}
