//! The "flow and bias" compass: `F_M` (blue) and `f` (orange) as arrows from
//! the centre, with the glider's speed as a circle (a cross flow outside it
//! cannot be cancelled). Dragging an arrow's tip edits the vector.

use crate::app::ClptApp;
use crate::controls::{Vector, set_vector, vector_of};
use crate::map::colors;
use egui::{Color32, Sense, Stroke, Vec2 as V2};

/// Which arrow the compass is dragging.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompassArrow {
    /// The model flow (its mean for tidal flows).
    Flow,
    /// The bias (its mean for non-constant kinds).
    Bias,
}

/// Draws the compass and applies drags.
pub fn compass_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    let size = ui.available_width().min(200.0);
    let (rect, response) = ui.allocate_exact_size(V2::splat(size), Sense::drag());
    let centre = rect.center();
    let flow = vector_of(&app.scenario, Vector::Flow);
    let bias = vector_of(&app.scenario, Vector::Bias);
    let longest = [flow, bias]
        .iter()
        .flatten()
        .map(|v| v[0].hypot(v[1]))
        .fold(app.scenario.speed, f64::max);
    // Metres per second to points: the longest arrow (or the speed) spans 80 % of the radius.
    let px_per_m_s = 0.4 * size / longest.max(0.05) as f32;
    let to_screen = |v: [f64; 2]| centre + V2::new(v[0] as f32, -(v[1] as f32)) * px_per_m_s;
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 4.0, visuals.extreme_bg_color);
    painter.circle_stroke(
        centre,
        app.scenario.speed as f32 * px_per_m_s,
        Stroke::new(1.0, visuals.weak_text_color()),
    );
    painter.line_segment(
        [centre - V2::X * 0.48 * size, centre + V2::X * 0.48 * size],
        Stroke::new(0.5, visuals.weak_text_color()),
    );
    painter.line_segment(
        [centre - V2::Y * 0.48 * size, centre + V2::Y * 0.48 * size],
        Stroke::new(0.5, visuals.weak_text_color()),
    );
    painter.text(
        rect.center_top() + V2::Y * 2.0,
        egui::Align2::CENTER_TOP,
        "N",
        egui::FontId::proportional(11.0),
        visuals.text_color(),
    );
    let arrow = |v: Option<[f64; 2]>, color: Color32| {
        if let Some(v) = v {
            let tip = to_screen(v);
            painter.arrow(centre, tip - centre, Stroke::new(2.5, color));
            painter.circle_filled(tip, 4.0, color);
        }
    };
    arrow(flow, colors::VIRTUAL);
    arrow(bias, colors::REAL);
    painter.text(
        rect.left_bottom() + V2::new(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        format!("circle: s = {} m/s", app.scenario.speed),
        egui::FontId::proportional(10.0),
        visuals.weak_text_color(),
    );

    let pointer = response.interact_pointer_pos();
    if let (true, Some(p)) = (response.drag_started(), pointer) {
        let near = |v: Option<[f64; 2]>| v.map_or(f32::INFINITY, |v| to_screen(v).distance(p));
        let (df, db) = (near(flow), near(bias));
        app.compass_drag = if df.min(db) > 16.0 {
            None
        } else if df <= db {
            Some(CompassArrow::Flow)
        } else {
            Some(CompassArrow::Bias)
        };
    }
    if let (Some(which), Some(p), true) = (app.compass_drag, pointer, response.dragged()) {
        let v = (p - centre) / px_per_m_s;
        let value = [f64::from(v.x), -f64::from(v.y)];
        let mut s = app.scenario.clone();
        set_vector(
            &mut s,
            if which == CompassArrow::Flow {
                Vector::Flow
            } else {
                Vector::Bias
            },
            value,
        );
        app.try_set_scenario(s);
    }
    if response.drag_stopped() {
        app.compass_drag = None;
    }
    response.on_hover_text("Drag the blue tip (model flow F_M) or the orange tip (bias f); north is up");
}
