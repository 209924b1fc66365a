//! The error plots, on a shared time axis in hours: |e| observed, linearized
//! and closed form (dashed) with the time cursor and the closed form's horizon
//! `r₀/β`; and the components along `T` (toward the goal) and `N`. Under
//! sampled control the fixes are dots and the RMS of linearized − observed
//! at the fixes is shown.

use crate::app::ClptApp;
use crate::map::colors;
use clpt_engine::estimate::rms_difference;
use egui_plot::{HoverPosition, Legend, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints, Points, VLine};

/// Name line (with a trailing newline, or empty) and position of a hover.
/// Most points drawn per series: beyond about twice a plot's width in pixels
/// more points add no detail, only layout and tessellation time.
const MAX_LINE_POINTS: usize = 800;

/// The sample indices drawn for a series of `n` samples: evenly strided, always with the last.
pub(crate) fn line_samples(n: usize) -> impl Iterator<Item = usize> {
    let stride = n.div_ceil(MAX_LINE_POINTS).max(1);
    let last = n.checked_sub(1).filter(|l| l % stride != 0);
    (0..n).step_by(stride).chain(last)
}

pub(crate) fn hover_parts(pos: &HoverPosition<'_>) -> (String, PlotPoint) {
    match pos {
        HoverPosition::NearDataPoint {
            plot_name, position, ..
        } => (format!("{plot_name}\n"), *position),
        HoverPosition::Elsewhere { position } => (String::new(), *position),
    }
}

/// The RMS of linearized − observed error at the fixes, m.
pub(crate) fn fix_rms_m(app: &ClptApp) -> Option<f64> {
    let run = app.run.as_ref()?;
    let (pred, obs): (Vec<_>, Vec<_>) = run
        .fixes
        .iter()
        .filter(|f| f.t_s > 0.0)
        .filter_map(|f| run.err_lin_m[f.index].map(|e| (e, f.observed_error(run))))
        .unzip();
    rms_difference(&pred, &obs)
}

/// Draws both error plots.
pub fn error_plot_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    if app.run.is_none() {
        ui.label("No run to show.");
        return;
    }
    if let Some(rms) = fix_rms_m(app) {
        let mut text = format!(
            "RMS of linearized − observed error at the {} fixes: {rms:.0} m",
            app.run.as_ref().map_or(0, |r| r.fixes.len().saturating_sub(1))
        );
        if let Some((a, b)) = app.field_rms_m {
            text += &format!(
                "   ·   field case: constant mean bias {a:.0} m, harmonic forecast {b:.0} m (paper: 7.6·10² and 1.3·10³)"
            );
        }
        ui.label(egui::RichText::new(text).small());
    }
    let wide = ui.available_width() > 700.0;
    let mut clicked_t = None;
    if wide {
        ui.columns(2, |cols| {
            clicked_t = norm_plot_ui(app, &mut cols[0]).or(component_plot_ui(app, &mut cols[1]));
        });
    } else {
        clicked_t = norm_plot_ui(app, ui);
    }
    if let Some(t) = clicked_t {
        app.time_s = t.clamp(0.0, app.scenario.duration_s);
    }
}

fn time_plot(id: &str, y_label: &str) -> Plot<'static> {
    Plot::new(id.to_string())
        .x_axis_label("time (h)")
        .y_axis_label(y_label.to_string())
        .legend(
            Legend::default()
                .position(egui_plot::Corner::LeftTop)
                .follow_insertion_order(true),
        )
        .link_axis(egui::Id::unique("error_time"), [true, false])
        .link_cursor(egui::Id::unique("error_time"), [true, false])
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .include_y(0.0)
}

fn norm_plot_ui(app: &ClptApp, ui: &mut egui::Ui) -> Option<f64> {
    let run = app.run.as_ref()?;
    let t_h: Vec<f64> = run.times_s.iter().map(|t| t / 3600.0).collect();
    let series = |f: &dyn Fn(usize) -> Option<f64>| -> Vec<[f64; 2]> {
        line_samples(run.len())
            .filter_map(|k| f(k).map(|v| [t_h[k], v]))
            .collect()
    };
    let sampled = !run.fixes.is_empty();
    let obs = series(&|k| Some(run.err_obs(k).norm()));
    let lin = series(&|k| run.err_lin_m[k].map(|e| e.norm()));
    let ana = series(&|k| run.err_analytic_m[k].map(|e| e.norm()));
    let fixes: Vec<[f64; 2]> = run
        .fixes
        .iter()
        .map(|f| [f.t_s / 3600.0, f.observed_error(run).norm()])
        .collect();
    let horizon_h = run.closed_form.and_then(|cf| cf.horizon_s()).map(|s| s / 3600.0);
    let switches_h: Vec<f64> = run.switches_virtual_s.iter().map(|s| s / 3600.0).collect();
    let track: Vec<[f64; 2]> = app.track.as_ref().map_or(Vec::new(), |c| {
        c.fixes
            .iter()
            .zip(&c.observed_m)
            .map(|(f, e)| [f.t_s / 3600.0, e.norm()])
            .collect()
    });
    let now_h = app.time_s / 3600.0;
    let mut clicked = None;
    time_plot("errors", "|e| (m)")
        .label_formatter(|pos| {
            let (name, p) = hover_parts(pos);
            Some(format!("{name}t = {:.2} h\n|e| = {:.1} m", p.x, p.y))
        })
        .show(ui, |plot_ui| {
            let obs_name = if sampled {
                "true |x − z| (not observable between fixes)"
            } else {
                "observed |x − z|"
            };
            plot_ui.line(Line::new(obs_name, PlotPoints::new(obs)).color(colors::REAL).width(2.0));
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
            if sampled {
                plot_ui.points(
                    Points::new("GPS fixes |fix − z|", fixes)
                        .color(colors::REAL)
                        .radius(4.0)
                        .shape(MarkerShape::Circle)
                        .filled(true),
                );
            }
            if !track.is_empty() {
                plot_ui.points(
                    Points::new("your glider: |fix − z|", track)
                        .color(colors::REAL)
                        .radius(4.0)
                        .shape(MarkerShape::Asterisk),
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
            for &h in &switches_h {
                plot_ui.vline(
                    VLine::new("goal switch (virtual)", h)
                        .color(colors::GOAL)
                        .style(LineStyle::dashed_loose()),
                );
            }
            if plot_ui.response().clicked() {
                clicked = plot_ui.pointer_coordinate().map(|p| p.x * 3600.0);
            }
        });
    clicked
}

fn component_plot_ui(app: &ClptApp, ui: &mut egui::Ui) -> Option<f64> {
    let run = app.run.as_ref()?;
    let t_h: Vec<f64> = run.times_s.iter().map(|t| t / 3600.0).collect();
    let comp = |f: &dyn Fn(usize) -> Option<clpt_engine::Vec2>, which: usize| -> Vec<[f64; 2]> {
        line_samples(run.len())
            .filter_map(|k| {
                f(k).map(|v| {
                    let (t, n) = run.along_tn(k, v);
                    [t_h[k], if which == 0 { t } else { n }]
                })
            })
            .collect()
    };
    let obs = |k: usize| Some(run.err_obs(k));
    let lin = |k: usize| run.err_lin_m[k];
    let ana = |k: usize| run.err_analytic_m[k];
    let now_h = app.time_s / 3600.0;
    let mut clicked = None;
    time_plot("components", "e along T, N (m)")
        .label_formatter(|pos| {
            let (name, p) = hover_parts(pos);
            Some(format!("{name}t = {:.2} h\ne = {:.1} m", p.x, p.y))
        })
        .show(ui, |plot_ui| {
            plot_ui.line(
                Line::new("observed · T", PlotPoints::new(comp(&obs, 0)))
                    .color(colors::REAL)
                    .width(2.0),
            );
            plot_ui.line(
                Line::new("observed · N", PlotPoints::new(comp(&obs, 1)))
                    .color(colors::REAL)
                    .width(1.5)
                    .style(LineStyle::dotted_dense()),
            );
            plot_ui.line(
                Line::new("linearized · T", PlotPoints::new(comp(&lin, 0)))
                    .color(colors::PREDICTED)
                    .width(2.0),
            );
            plot_ui.line(
                Line::new("linearized · N", PlotPoints::new(comp(&lin, 1)))
                    .color(colors::PREDICTED)
                    .width(1.5)
                    .style(LineStyle::dotted_dense()),
            );
            if run.closed_form.is_some() {
                plot_ui.line(
                    Line::new("closed form · T", PlotPoints::new(comp(&ana, 0)))
                        .color(colors::ANALYTIC)
                        .style(LineStyle::dashed_loose()),
                );
                plot_ui.line(
                    Line::new("closed form · N", PlotPoints::new(comp(&ana, 1)))
                        .color(colors::ANALYTIC)
                        .style(LineStyle::dashed_dense()),
                );
            }
            plot_ui.vline(VLine::new("now", now_h).color(colors::NOW).width(2.0));
            if plot_ui.response().clicked() {
                clicked = plot_ui.pointer_coordinate().map(|p| p.x * 3600.0);
            }
        });
    clicked
}

#[cfg(test)]
mod tests {
    use super::line_samples;

    #[test]
    fn line_samples_are_bounded_strided_and_keep_the_ends() {
        for n in [0usize, 1, 2, 1499, 1500, 1501, 2401, 5761, 100_000] {
            let idx: Vec<usize> = line_samples(n).collect();
            assert!(idx.len() <= super::MAX_LINE_POINTS + 1, "n = {n}: {} points", idx.len());
            if n == 0 {
                assert!(idx.is_empty());
                continue;
            }
            assert_eq!(idx[0], 0);
            assert_eq!(*idx.last().unwrap(), n - 1, "n = {n}");
            assert!(idx.windows(2).all(|w| w[1] > w[0]), "n = {n}: increasing");
            if n <= super::MAX_LINE_POINTS {
                assert_eq!(idx.len(), n, "short series are drawn whole");
            }
        }
    }
}
