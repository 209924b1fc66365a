//! The "flow and bias" compass: `F_M` (blue) and `f` (orange) as arrows from
//! the centre, with the glider's speed as a circle (a cross flow outside it
//! cannot be cancelled). Dragging an arrow's tip edits the vector.

use super::form::{bias_vector, flow_vector, set_bias_vector, set_flow_vector};
use super::theme;
use crate::model::Model;
use crate::model::action::{Action, Actions};
use egui::{Color32, Sense, Stroke, Vec2 as V2};

/// Which arrow the compass is dragging.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompassArrow {
    /// The model flow (its mean for tidal flows).
    Flow,
    /// The bias (its mean for non-constant kinds).
    Bias,
}

/// Draws the compass; a drag of an arrow tip pushes the edited scenario.
pub fn compass_ui(ui: &mut egui::Ui, model: &Model, drag: &mut Option<CompassArrow>, actions: &mut Actions) {
    let scenario = model.scenario();
    let size = ui.available_width().min(theme::COMPASS_SIZE);
    let (rect, response) = ui.allocate_exact_size(V2::splat(size), Sense::drag());
    let centre = rect.center();
    let flow = flow_vector(scenario);
    let bias = bias_vector(scenario);
    let longest = [flow, bias]
        .iter()
        .flatten()
        .map(|v| v[0].hypot(v[1]))
        .fold(scenario.speed, f64::max);
    // Metres per second to points: the longest arrow (or the speed) spans 80 % of the radius.
    let px_per_m_s = 0.4 * size / longest.max(0.05) as f32;
    let to_screen = |v: [f64; 2]| centre + V2::new(v[0] as f32, -(v[1] as f32)) * px_per_m_s;
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 4.0, visuals.extreme_bg_color);
    painter.circle_stroke(
        centre,
        scenario.speed as f32 * px_per_m_s,
        Stroke::new(1.0, visuals.weak_text_color()),
    );
    for axis in [V2::X, V2::Y] {
        painter.line_segment(
            [centre - axis * 0.48 * size, centre + axis * 0.48 * size],
            Stroke::new(0.5, visuals.weak_text_color()),
        );
    }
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
            painter.arrow(centre, tip - centre, Stroke::new(theme::width::COMPASS, color));
            painter.circle_filled(tip, 4.0, color);
        }
    };
    arrow(flow, theme::VIRTUAL);
    arrow(bias, theme::REAL);
    painter.text(
        rect.left_bottom() + V2::new(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        format!("circle: s = {} m/s", super::units::short(scenario.speed, 3)),
        egui::FontId::proportional(10.0),
        visuals.weak_text_color(),
    );

    let pointer = response.interact_pointer_pos();
    if let (true, Some(p)) = (response.drag_started(), pointer) {
        let near = |v: Option<[f64; 2]>| v.map_or(f32::INFINITY, |v| to_screen(v).distance(p));
        let (df, db) = (near(flow), near(bias));
        *drag = if df.min(db) > theme::COMPASS_GRAB_PX {
            None
        } else if df <= db {
            Some(CompassArrow::Flow)
        } else {
            Some(CompassArrow::Bias)
        };
    }
    if let (Some(which), Some(p), true) = (*drag, pointer, response.dragged()) {
        let v = (p - centre) / px_per_m_s;
        let value = [f64::from(v.x), -f64::from(v.y)];
        let mut s = scenario.clone();
        match which {
            CompassArrow::Flow => set_flow_vector(&mut s, value),
            CompassArrow::Bias => set_bias_vector(&mut s, value),
        }
        actions.push(Action::SetScenario(Box::new(s)));
    }
    if response.drag_stopped() {
        *drag = None;
    }
    response.on_hover_text("Drag the blue tip (model flow F_M) or the orange tip (bias f); north is up");
}
