//! The look in one place: colours, marker radii, line widths, sizes and the
//! narrow-layout breakpoint shared by every panel.

use egui::Color32;

/// The virtual vehicle (in `F_M`).
pub const VIRTUAL: Color32 = Color32::from_rgb(66, 135, 245);
/// The real vehicle (in `F_M + f`) and what is observed of it.
pub const REAL: Color32 = Color32::from_rgb(245, 130, 48);
/// The linearized prediction.
pub const PREDICTED: Color32 = Color32::from_rgb(60, 180, 110);
/// The closed form (eq. 27).
pub const ANALYTIC: Color32 = Color32::from_rgb(200, 80, 200);
/// The goal and the transect.
pub const GOAL: Color32 = Color32::from_rgb(230, 60, 60);
/// The start.
pub const START: Color32 = Color32::from_rgb(150, 150, 150);
/// The time cursor: a mid grey, apart from the tracks' colours with each
/// colour vision deficiency (`tests/colours.rs`; the yellow it replaced was
/// ΔE 13 from the observed error's orange with deuteranopia).
pub const NOW: Color32 = Color32::from_gray(128);
/// The map legend's swatch for the positions at the time cursor (each drawn in its track's colour).
pub const NOW_LEGEND: Color32 = Color32::from_gray(110);
/// The model-flow arrows on the map.
pub const FLOW_ARROWS: Color32 = Color32::from_gray(140);
/// The scale bar.
pub const SCALE_BAR: Color32 = Color32::from_gray(120);
/// Land on the map: light and dark themes.
pub const LAND: [Color32; 2] = [Color32::from_rgb(226, 220, 202), Color32::from_rgb(64, 61, 54)];
/// The coastline: light and dark themes.
pub const COAST: [Color32; 2] = [Color32::from_rgb(128, 116, 92), Color32::from_rgb(150, 140, 118)];

/// A colour pair `[light, dark]` for the current theme.
pub fn themed(pair: [Color32; 2], dark_mode: bool) -> Color32 {
    pair[usize::from(dark_mode)]
}

/// How strongly the ensemble cloud's points are drawn (0–1).
pub const ENSEMBLE_ALPHA: f32 = 0.35;

/// Below this window width (points) the controls and the map share the screen by turns.
pub const NARROW_WIDTH_PX: f32 = 760.0;
/// The app's zoom in presentation mode: text, markers and strokes 1.5 times larger.
pub const PRESENTATION_ZOOM: f32 = 1.5;
/// Pointer distance (points) within which a map marker can be grabbed.
pub const GRAB_RADIUS_PX: f32 = 14.0;
/// Pointer distance (points) within which a compass arrow tip can be grabbed.
pub const COMPASS_GRAB_PX: f32 = 16.0;

/// Marker radii on the map, points.
pub mod radius {
    /// The goal.
    pub const GOAL: f32 = 8.0;
    /// The start and the transect end.
    pub const START: f32 = 7.0;
    /// The vehicles at the time cursor.
    pub const NOW: f32 = 5.0;
    /// The predicted real position at the cursor, and fixes.
    pub const SMALL: f32 = 4.0;
    /// One ensemble member.
    pub const ENSEMBLE: f32 = 1.2;
}

/// Line widths, points.
pub mod width {
    /// Trajectories and the main error curves.
    pub const MAIN: f32 = 2.0;
    /// Secondary curves (predicted track, ellipse, N components).
    pub const THIN: f32 = 1.5;
    /// The transect line.
    pub const HAIRLINE: f32 = 1.0;
    /// The scale bar.
    pub const SCALE_BAR: f32 = 3.0;
    /// Compass arrows.
    pub const COMPASS: f32 = 2.5;
}

/// Default width of the controls panel, points.
pub const CONTROLS_WIDTH: f32 = 300.0;
/// Width of the lesson's column beside the map in presentation mode, points.
pub const PRESENTED_LESSON_WIDTH: f32 = 250.0;
/// Smallest height of the map, points (its legend goes below it).
pub const MAP_MIN_HEIGHT: f32 = 120.0;
/// Share of the window height given to the error plots, and its bounds (points).
pub const PLOT_HEIGHT_SHARE: f32 = 0.36;
/// Smallest and largest default height of the error plots, points.
pub const PLOT_HEIGHT: (f32, f32) = (140.0, 320.0);
/// Above this width (points) the two error plots stand side by side.
pub const PLOTS_SIDE_BY_SIDE_PX: f32 = 700.0;
/// Width of a numeric field, points.
pub const FIELD_WIDTH: f32 = 72.0;
/// Slider width on a narrow window, points.
pub const NARROW_SLIDER_WIDTH: f32 = 80.0;
/// Largest side of the compass, points.
pub const COMPASS_SIZE: f32 = 200.0;
/// Flow arrows across the longer side of the map view.
pub const FLOW_ARROWS_ACROSS: f64 = 14.0;
/// Most points drawn per series: beyond about twice a plot's width in pixels
/// more points add no detail, only layout and tessellation time.
pub const MAX_LINE_POINTS: usize = 800;
/// Most ensemble members drawn on the map.
pub const MAX_CLOUD_POINTS: usize = 20_000;

/// The WCAG 2 contrast ratio of two opaque colours, 1 to 21 (text needs ≥ 4.5).
pub fn contrast_ratio(a: Color32, b: Color32) -> f32 {
    let luminance = |c: Color32| {
        let lin = |v: u8| {
            let v = f32::from(v) / 255.0;
            if v <= 0.040_45 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * lin(c.r()) + 0.7152 * lin(c.g()) + 0.0722 * lin(c.b())
    };
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// The smallest contrast of text against its background the themes keep (WCAG AA).
pub const MIN_TEXT_CONTRAST: f32 = 4.5;

/// The app's changes to egui's visuals of a theme, for text contrast of at
/// least [`MIN_TEXT_CONTRAST`] against the panels: egui's weak text (text at
/// 60 % opacity, 2.9:1 in the light theme), warning and error colours (2.8:1
/// and 3.8:1 there) and links are made darker (light) or lighter (dark).
pub fn adjust_visuals(v: &mut egui::Visuals) {
    if v.dark_mode {
        v.weak_text_color = Some(Color32::from_gray(135));
        v.warn_fg_color = Color32::from_rgb(255, 150, 40);
        v.error_fg_color = Color32::from_rgb(255, 100, 100);
        v.hyperlink_color = Color32::from_rgb(110, 180, 255);
    } else {
        v.weak_text_color = Some(Color32::from_gray(100));
        v.warn_fg_color = Color32::from_rgb(170, 70, 0);
        v.error_fg_color = Color32::from_rgb(190, 0, 0);
        v.hyperlink_color = Color32::from_rgb(0, 95, 190);
    }
}

/// Installs [`adjust_visuals`] in both themes of `ctx`.
pub fn install_visuals(ctx: &egui::Context) {
    for theme in [egui::Theme::Light, egui::Theme::Dark] {
        ctx.style_mut_of(theme, |style| adjust_visuals(&mut style.visuals));
    }
}
