//! The error plots, on a shared time axis in hours: |e| observed, linearized
//! and closed form (dashed) with the time cursor and the closed form's horizon
//! `r₀/β`; and the components along `T` (toward the goal) and `N`. Under
//! sampled control the fixes are dots and the RMS of linearized − observed
//! at the fixes is shown. A click on a plot moves the time cursor there.

use super::theme::{self, radius, width};
use super::units::hours;
use crate::model::Model;
use crate::model::action::{Action, Actions};
use egui_plot::{HoverPosition, Legend, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints, Points, VLine};

/// The sample indices drawn for a series of `n` samples: evenly strided, always with the last.
pub fn line_samples(n: usize) -> impl Iterator<Item = usize> {
    let stride = n.div_ceil(theme::MAX_LINE_POINTS).max(1);
    let last = n.checked_sub(1).filter(|l| l % stride != 0);
    (0..n).step_by(stride).chain(last)
}

/// Name line (with a trailing newline, or empty) and position of a hover.
pub fn hover_parts(pos: &HoverPosition<'_>) -> (String, PlotPoint) {
    match pos {
        HoverPosition::NearDataPoint {
            plot_name, position, ..
        } => (format!("{plot_name}\n"), *position),
        HoverPosition::Elsewhere { position } => (String::new(), *position),
    }
}

/// Draws both error plots.
pub fn error_plot_ui(ui: &mut egui::Ui, model: &Model, landmarks: &mut super::Landmarks, actions: &mut Actions) {
    if let Some(rms) = model.fix_rms_m() {
        let mut text = format!(
            "RMS of linearized − observed error at the {} fixes: {rms:.0} m",
            model.run().fixes.len().saturating_sub(1)
        );
        if let Some(f) = model.field_rms_m() {
            let st = &f.over_seeds;
            let q = |q: &clpt_engine::studies::field::Quartiles| format!("{:.0} [{:.0}, {:.0}]", q.median, q.q1, q.q3);
            text += &format!(
                "   ·   field case, this run (seed {}): window-mean bias {:.0} m, harmonic forecast {:.0} m, true f(t) \
                 {:.0} m; over seeds 1–{}, median [quartiles] of the vectors' RMS: {} m, {} m, {} m, and of the norms' \
                 RMS (|predicted| − |observed|): {} m, {} m (the paper, real data, does not say which: 7.6·10² and \
                 1.3·10³ m). The truth's subtidal part, σ {} m/s over τ {:.0} days, is assumed: it sets the forecast's \
                 figure (clpt field --subtidal-sigma sweeps it).",
                clpt_engine::presets::FIELD_CASE_SEED,
                f.window_mean_m,
                f.forecast_m,
                f.truth_m,
                st.seeds.len(),
                q(&st.constant_m),
                q(&st.forecast_m),
                q(&st.truth_m),
                q(&st.constant_norm_m),
                q(&st.forecast_norm_m),
                st.subtidal_std_m_s,
                clpt_engine::studies::field::SUBTIDAL_TAU_S / 86_400.0
            );
        }
        ui.label(egui::RichText::new(text).small());
    }
    let clicked_s = if ui.available_width() > theme::PLOTS_SIDE_BY_SIDE_PX {
        let mut clicked = None;
        ui.columns(2, |cols| {
            clicked = norm_plot_ui(&mut cols[0], model, landmarks).or(component_plot_ui(&mut cols[1], model));
        });
        clicked
    } else {
        norm_plot_ui(ui, model, landmarks)
    };
    if let Some(t) = clicked_s {
        actions.push(Action::SetTime(t));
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

/// The cursor line; returns the clicked time, s, if the plot was clicked.
fn cursor_ui(plot_ui: &mut egui_plot::PlotUi<'_>, now_h: f64) -> Option<f64> {
    plot_ui.vline(VLine::new("now", now_h).color(theme::NOW).width(width::MAIN));
    if plot_ui.response().clicked() {
        plot_ui.pointer_coordinate().map(|p| p.x * 3600.0)
    } else {
        None
    }
}

fn norm_plot_ui(ui: &mut egui::Ui, model: &Model, landmarks: &mut super::Landmarks) -> Option<f64> {
    let run = model.run();
    let t_h: Vec<f64> = run.times_s.iter().map(|&t| hours(t)).collect();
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
        .map(|f| [hours(f.t_s), f.observed_error(run).norm()])
        .collect();
    let horizon_h = run.closed_form.and_then(|cf| cf.horizon_s()).map(hours);
    let track: Vec<[f64; 2]> = model.track().map_or(Vec::new(), |t| {
        let c = &t.comparison;
        c.fixes
            .iter()
            .zip(&c.observed_m)
            .take(model.fixes_shown())
            .map(|(f, e)| [hours(f.t_s), e.norm()])
            .collect()
    });
    let now_h = hours(model.clock().time_s);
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
            plot_ui.line(
                Line::new(obs_name, PlotPoints::new(obs))
                    .color(theme::REAL)
                    .width(width::MAIN),
            );
            plot_ui.line(
                Line::new("linearized |e|", PlotPoints::new(lin))
                    .color(theme::PREDICTED)
                    .width(width::MAIN),
            );
            if !ana.is_empty() {
                plot_ui.line(
                    Line::new("closed form (eq. 27)", PlotPoints::new(ana))
                        .color(theme::ANALYTIC)
                        .width(width::MAIN)
                        .style(LineStyle::dashed_loose()),
                );
            }
            if sampled {
                plot_ui.points(
                    Points::new("GPS fixes |fix − z|", fixes)
                        .color(theme::REAL)
                        .radius(radius::SMALL)
                        .shape(MarkerShape::Circle)
                        .filled(true),
                );
            }
            if !track.is_empty() {
                plot_ui.points(
                    Points::new("your glider: |fix − z|", track)
                        .color(theme::REAL)
                        .radius(radius::SMALL)
                        .shape(MarkerShape::Asterisk),
                );
            }
            // The predictions at the glider's fixes, when compared (the glider files' panel).
            if let Some(Ok(c)) = model.fix_comparison() {
                for (p, shape) in c
                    .predictions
                    .iter()
                    .zip([MarkerShape::Square, MarkerShape::Diamond, MarkerShape::Up])
                {
                    let pts: Vec<[f64; 2]> = c
                        .fix_times_s
                        .iter()
                        .zip(&p.predicted_error_m)
                        .filter_map(|(t, e)| e.map(|e| [hours(*t), e[0].hypot(e[1])]))
                        .collect();
                    if !pts.is_empty() {
                        let name = match (p.name, p.rms_m) {
                            ("window_mean", Some(r)) => format!("(a) mean flow error: RMS {r:.0} m"),
                            ("harmonic_forecast", Some(r)) => format!("(b) harmonic forecast: RMS {r:.0} m"),
                            (_, Some(r)) => format!("(c) dive by dive: RMS {r:.0} m"),
                            _ => continue,
                        };
                        plot_ui.points(
                            Points::new(name, pts)
                                .color(theme::PREDICTED)
                                .radius(radius::SMALL)
                                .shape(shape),
                        );
                    }
                }
            }
            // The cursor first, so it is drawn under the horizon and switch lines as before.
            clicked = cursor_ui(plot_ui, now_h);
            // Where t = 0 and t = duration lie on the time axis (for tests that click to seek).
            for (name, t_h) in [("plot_t0", 0.0), ("plot_t_end", hours(run.times_s[run.len() - 1]))] {
                let p = plot_ui.screen_from_plot(PlotPoint::new(t_h, 0.0));
                landmarks.mark(name, egui::Rect::from_center_size(p, egui::Vec2::ZERO));
            }
            if let Some(h) = horizon_h {
                plot_ui.vline(
                    VLine::new("horizon r₀/β", h)
                        .color(theme::ANALYTIC)
                        .style(LineStyle::dotted_loose()),
                );
            }
            for &s in &run.switches_virtual_s {
                plot_ui.vline(
                    VLine::new("goal switch (virtual)", hours(s))
                        .color(theme::GOAL)
                        .style(LineStyle::dashed_loose()),
                );
            }
        });
    clicked
}

/// The error at a sample index, where it exists.
type ErrorAt<'a> = &'a dyn Fn(usize) -> Option<clpt_engine::Vec2>;

fn component_plot_ui(ui: &mut egui::Ui, model: &Model) -> Option<f64> {
    let run = model.run();
    let t_h: Vec<f64> = run.times_s.iter().map(|&t| hours(t)).collect();
    let comp = |f: ErrorAt<'_>, along_t: bool| -> Vec<[f64; 2]> {
        line_samples(run.len())
            .filter_map(|k| {
                f(k).map(|v| {
                    let (t, n) = run.along_tn(k, v);
                    [t_h[k], if along_t { t } else { n }]
                })
            })
            .collect()
    };
    let obs = |k: usize| Some(run.err_obs(k));
    let lin = |k: usize| run.err_lin_m[k];
    let ana = |k: usize| run.err_analytic_m[k];
    let now_h = hours(model.clock().time_s);
    let mut clicked = None;
    time_plot("components", "e along T, N (m)")
        .label_formatter(|pos| {
            let (name, p) = hover_parts(pos);
            Some(format!("{name}t = {:.2} h\ne = {:.1} m", p.x, p.y))
        })
        .show(ui, |plot_ui| {
            let curves: [(&str, ErrorAt<'_>, egui::Color32); 2] =
                [("observed", &obs, theme::REAL), ("linearized", &lin, theme::PREDICTED)];
            for (name, f, color) in curves {
                plot_ui.line(
                    Line::new(format!("{name} · T"), PlotPoints::new(comp(f, true)))
                        .color(color)
                        .width(width::MAIN),
                );
                plot_ui.line(
                    Line::new(format!("{name} · N"), PlotPoints::new(comp(f, false)))
                        .color(color)
                        .width(width::THIN)
                        .style(LineStyle::dotted_dense()),
                );
            }
            if run.closed_form.is_some() {
                plot_ui.line(
                    Line::new("closed form · T", PlotPoints::new(comp(&ana, true)))
                        .color(theme::ANALYTIC)
                        .style(LineStyle::dashed_loose()),
                );
                plot_ui.line(
                    Line::new("closed form · N", PlotPoints::new(comp(&ana, false)))
                        .color(theme::ANALYTIC)
                        .style(LineStyle::dashed_dense()),
                );
            }
            clicked = cursor_ui(plot_ui, now_h);
        });
    clicked
}

#[cfg(test)]
mod tests {
    use super::line_samples;
    use crate::ui::theme::MAX_LINE_POINTS;

    #[test]
    fn line_samples_are_bounded_strided_and_keep_the_ends() {
        for n in [0usize, 1, 2, 1499, 1500, 1501, 2401, 5761, 100_000] {
            let idx: Vec<usize> = line_samples(n).collect();
            assert!(idx.len() <= MAX_LINE_POINTS + 1, "n = {n}: {} points", idx.len());
            if n == 0 {
                assert!(idx.is_empty());
                continue;
            }
            assert_eq!(idx[0], 0);
            assert_eq!(*idx.last().unwrap(), n - 1, "n = {n}");
            assert!(idx.windows(2).all(|w| w[1] > w[0]), "n = {n}: increasing");
            if n <= MAX_LINE_POINTS {
                assert_eq!(idx.len(), n, "short series are drawn whole");
            }
        }
    }
}
