//! The predictability map: where the model's prediction of the glider can be
//! trusted. Each cell is a start (or a goal) of the scenario, its colour the
//! named metric in metres; computed over the map's view by the map worker (or,
//! without one, a slice of cells per frame), drawn under the trajectories with a colour bar and a hover read-out.

use crate::model::Model;
use crate::model::action::{Action, Actions};
use clpt_engine::studies::predictability::{Map, MapSpec, Metric, Vary};
use egui::{Color32, Shape, epaint::Mesh};
use egui_plot::{PlotBounds, PlotGeometry, PlotItem, PlotItemBase, PlotPoint, PlotTransform};
use std::sync::Arc;

/// The choices of the map section.
pub struct PredictView {
    /// Which metric: 0 error at arrival, 1 error at the cursor, 2 linear 2σ at arrival.
    metric: usize,
    /// Cells along each side.
    cells: usize,
    /// Vary the goal (for the fixed start) instead of the start.
    vary_goal: bool,
}

impl Default for PredictView {
    fn default() -> Self {
        Self {
            metric: 0,
            cells: 24,
            vary_goal: false,
        }
    }
}

/// The colour of `t` in [0, 1] on the maps' ramp (dark blue → teal → yellow, after viridis).
pub fn colour(t: f64) -> Color32 {
    let [r, g, b] = clpt_engine::studies::predictability::colour_rgb(t);
    Color32::from_rgb(r, g, b)
}

/// Draws the map section: the choices, progress, the colour bar and the CSV save.
pub fn predict_ui(
    ui: &mut egui::Ui,
    model: &Model,
    view: &mut PredictView,
    extent_km: Option<[f64; 4]>,
    actions: &mut Actions,
) {
    ui.strong("Predictability map");
    let names = [
        "|x − z| at the virtual arrival",
        "|x − z| at the time cursor",
        "linear 2σ ellipse semi-major axis at the arrival",
    ];
    egui::ComboBox::from_label("metric")
        .selected_text(names[view.metric])
        .show_ui(ui, |ui| {
            for (i, n) in names.iter().enumerate() {
                ui.selectable_value(&mut view.metric, i, *n);
            }
        });
    ui.add(egui::Slider::new(&mut view.cells, 8..=64).text("cells per side"));
    ui.checkbox(&mut view.vary_goal, "cells are goals (for the start) instead of starts");
    ui.horizontal(|ui| {
        let ready = extent_km.is_some();
        if ui
            .add_enabled(ready, egui::Button::new("Compute over the view"))
            .on_hover_text(
                "Each cell runs the scenario from there (or, for goals, to there); the map fills in as it computes",
            )
            .clicked()
            && let Some([x0, x1, y0, y1]) = extent_km
        {
            let metric = match view.metric {
                0 => Metric::ErrorAtArrival,
                1 => Metric::ErrorAt {
                    t_s: model.clock().time_s,
                },
                _ => Metric::Linear2Sigma {
                    t_s: None,
                    bias_std_m_s: model.uncertainty().bias_std_m_s,
                },
            };
            actions.push(Action::StartMap(MapSpec {
                nx: view.cells,
                ny: view.cells,
                extent_m: [x0 * 1000.0, x1 * 1000.0, y0 * 1000.0, y1 * 1000.0],
                vary: if view.vary_goal { Vary::Goal } else { Vary::Start },
                metric,
            }));
        }
        if model.map().is_some() {
            if ui.button("Clear").clicked() {
                actions.push(Action::CancelMap);
            }
            if ui.button("Save map CSV").clicked() {
                actions.push(Action::SaveMapCsv);
            }
        }
    });
    if let Some(err) = model.map_error() {
        ui.colored_label(ui.visuals().error_fg_color, format!("map refused: {err}"));
    }
    let Some(map) = model.map() else { return };
    if !map.is_done() {
        let place = if model.map_in_worker() {
            "in the background"
        } else {
            "between frames"
        };
        ui.add(egui::ProgressBar::new(map.progress() as f32).text(format!(
            "{} / {} cells ({place})",
            map.values.len(),
            map.cells()
        )));
    }
    if let Some(err) = model.map_worker_error() {
        ui.label(egui::RichText::new(format!("maps compute between frames: {err}")).small());
    }
    ui.label(egui::RichText::new(map.spec.metric.label()).small());
    if let Some((lo, hi)) = map.range() {
        colour_bar_ui(ui, lo, hi);
    }
    let empty = map.values.iter().filter(|v| v.is_none()).count();
    if empty > 0 {
        ui.label(
            egui::RichText::new(format!(
                "{empty} cells have no value (on land, refused, or the glider never arrives)"
            ))
            .small(),
        );
    }
}

/// A horizontal colour bar from `lo` to `hi` metres.
fn colour_bar_ui(ui: &mut egui::Ui, lo: f64, hi: f64) {
    let width = ui.available_width().min(220.0);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 12.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let steps = 32;
    for i in 0..steps {
        let x0 = rect.left() + rect.width() * i as f32 / steps as f32;
        let x1 = rect.left() + rect.width() * (i + 1) as f32 / steps as f32;
        let r = egui::Rect::from_x_y_ranges(x0..=x1, rect.y_range());
        painter.rect_filled(r, 0.0, colour((i as f64 + 0.5) / steps as f64));
    }
    ui.horizontal(|ui| {
        ui.label(egui::RichText::new(format!("{lo:.0} m")).small());
        ui.add_space((width - 90.0).max(0.0));
        ui.label(egui::RichText::new(format!("{hi:.0} m")).small());
    });
}

/// The value of the map cell under a point (km), if it has one.
pub fn value_at(spec: &MapSpec, values: &[Option<f64>], p_km: [f64; 2]) -> Option<f64> {
    let [x0, x1, y0, y1] = spec.extent_m;
    let (fx, fy) = ((p_km[0] * 1000.0 - x0) / (x1 - x0), (p_km[1] * 1000.0 - y0) / (y1 - y0));
    if !(0.0..1.0).contains(&fx) || !(0.0..1.0).contains(&fy) {
        return None;
    }
    let (ix, iy) = ((fx * spec.nx as f64) as usize, (fy * spec.ny as f64) as usize);
    values.get(iy * spec.nx + ix).copied().flatten()
}

/// The computed cells as coloured quads (km), with the colour range.
pub struct HeatItem {
    base: PlotItemBase,
    quads: Arc<Vec<([f64; 4], Color32)>>,
}

impl HeatItem {
    /// The cells of `map` computed so far.
    pub fn new(map: &Map) -> Option<Self> {
        let (lo, hi) = map.range()?;
        let span = (hi - lo).max(f64::MIN_POSITIVE);
        let [x0, x1, y0, y1] = map.spec.extent_m;
        let (dx, dy) = ((x1 - x0) / map.spec.nx as f64, (y1 - y0) / map.spec.ny as f64);
        let quads = map
            .values
            .iter()
            .enumerate()
            .filter_map(|(i, v)| {
                let v = (*v)?;
                let (ix, iy) = ((i % map.spec.nx) as f64, (i / map.spec.nx) as f64);
                let cell = [x0 + ix * dx, x0 + (ix + 1.0) * dx, y0 + iy * dy, y0 + (iy + 1.0) * dy].map(|m| m / 1000.0);
                Some((cell, colour((v - lo) / span).gamma_multiply(0.75)))
            })
            .collect();
        Some(Self {
            base: PlotItemBase::new(String::new()),
            quads: Arc::new(quads),
        })
    }
}

impl PlotItem for HeatItem {
    fn shapes(&self, _ui: &egui::Ui, transform: &PlotTransform, shapes: &mut Vec<Shape>) {
        let mut mesh = Mesh::default();
        for ([x0, x1, y0, y1], c) in self.quads.iter() {
            let p = |x: f64, y: f64| transform.position_from_point(&PlotPoint::new(x, y));
            let rect = egui::Rect::from_two_pos(p(*x0, *y0), p(*x1, *y1));
            mesh.add_colored_rect(rect, *c);
        }
        shapes.push(Shape::mesh(mesh));
    }

    fn initialize(&mut self, _x_range: std::ops::RangeInclusive<f64>) {}

    fn allow_hover(&self) -> bool {
        false
    }

    fn color(&self) -> Color32 {
        Color32::TRANSPARENT
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        PlotGeometry::None
    }

    fn bounds(&self) -> PlotBounds {
        PlotBounds::NOTHING
    }

    fn base(&self) -> &PlotItemBase {
        &self.base
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        &mut self.base
    }
}

#[cfg(test)]
mod tests {
    use super::colour;

    #[test]
    fn the_colour_scale_runs_from_dark_to_light() {
        let luma = |t: f64| {
            let c = colour(t);
            0.299 * f64::from(c.r()) + 0.587 * f64::from(c.g()) + 0.114 * f64::from(c.b())
        };
        let l: Vec<f64> = (0..=20).map(|i| luma(f64::from(i) / 20.0)).collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "{l:?}");
        assert_eq!(colour(-1.0), colour(0.0));
        assert_eq!(colour(2.0), colour(1.0));
    }
}
