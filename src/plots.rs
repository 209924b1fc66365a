//! The error plot: |e| observed, linearized and closed form (dashed) against
//! time in hours, with the time cursor and the closed form's horizon `r₀/β`.

use crate::app::ClptApp;
use crate::map::colors;
use egui_plot::{HoverPosition, Legend, Line, LineStyle, Plot, PlotPoint, PlotPoints, VLine};

/// Name line (with a trailing newline, or empty) and position of a hover.
pub(crate) fn hover_parts(pos: &HoverPosition<'_>) -> (String, PlotPoint) {
    match pos {
        HoverPosition::NearDataPoint {
            plot_name, position, ..
        } => (format!("{plot_name}\n"), *position),
        HoverPosition::Elsewhere { position } => (String::new(), *position),
    }
}

/// Draws the error-norm plot of the current run.
pub fn error_plot_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    let Some(run) = app.run.as_ref() else {
        ui.label("No run to show.");
        return;
    };
    let t_h: Vec<f64> = run.times_s.iter().map(|t| t / 3600.0).collect();
    let series = |f: &dyn Fn(usize) -> Option<f64>| -> Vec<[f64; 2]> {
        (0..run.len()).filter_map(|k| f(k).map(|v| [t_h[k], v])).collect()
    };
    let obs = series(&|k| Some(run.err_obs(k).norm()));
    let lin = series(&|k| run.err_lin_m[k].map(|e| e.norm()));
    let ana = series(&|k| run.err_analytic_m[k].map(|e| e.norm()));
    let horizon_h = run.closed_form.and_then(|cf| cf.horizon_s()).map(|s| s / 3600.0);
    let now_h = app.time_s / 3600.0;
    let mut clicked_t: Option<f64> = None;
    Plot::new("errors")
        .x_axis_label("time (h)")
        .y_axis_label("|e| (m)")
        .legend(
            Legend::default()
                .position(egui_plot::Corner::LeftTop)
                .follow_insertion_order(true),
        )
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .include_y(0.0)
        .label_formatter(|pos| {
            let (name, p) = hover_parts(pos);
            Some(format!("{name}t = {:.2} h\n|e| = {:.1} m", p.x, p.y))
        })
        .show(ui, |plot_ui| {
            plot_ui.line(
                Line::new("observed |x − z|", PlotPoints::new(obs))
                    .color(colors::REAL)
                    .width(2.0),
            );
            plot_ui.line(
                Line::new("linearized |e|", PlotPoints::new(lin))
                    .color(colors::PREDICTED)
                    .width(2.0),
            );
            if !ana.is_empty() {
                plot_ui.line(
                    Line::new("closed form (eq. 27)", PlotPoints::new(ana))
                        .color(colors::ANALYTIC)
                        .width(2.0)
                        .style(LineStyle::dashed_loose()),
                );
            }
            plot_ui.vline(VLine::new("now", now_h).color(colors::NOW).width(2.0));
            if let Some(h) = horizon_h {
                plot_ui.vline(
                    VLine::new("horizon r₀/β", h)
                        .color(colors::ANALYTIC)
                        .style(LineStyle::dotted_loose()),
                );
            }
            if plot_ui.response().clicked() {
                clicked_t = plot_ui.pointer_coordinate().map(|p| p.x * 3600.0);
            }
        });
    if let Some(t) = clicked_t {
        app.time_s = t.clamp(0.0, app.scenario.duration_s);
    }
}
