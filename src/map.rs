//! The map: east/north in km with equal aspect, the model flow as arrows,
//! both trajectories, the predicted real position, and the draggable goal
//! and start markers (dragging a marker does not pan the map).

use crate::app::{ClptApp, Marker};
use clpt_engine::geom::Vec2;
use egui::Color32;
use egui_plot::{Arrows, AxisHints, Legend, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints, Points};

/// Pointer distance (points) within which a marker can be grabbed.
const GRAB_RADIUS_PX: f32 = 14.0;

/// Colours shared by the map and the plots.
pub(crate) mod colors {
    use egui::Color32;
    pub const VIRTUAL: Color32 = Color32::from_rgb(66, 135, 245);
    pub const REAL: Color32 = Color32::from_rgb(245, 130, 48);
    pub const PREDICTED: Color32 = Color32::from_rgb(60, 180, 110);
    pub const ANALYTIC: Color32 = Color32::from_rgb(200, 80, 200);
    pub const GOAL: Color32 = Color32::from_rgb(230, 60, 60);
    pub const START: Color32 = Color32::from_rgb(150, 150, 150);
    pub const NOW: Color32 = Color32::from_rgb(230, 190, 40);
}

fn fmt_lat(lat: f64) -> String {
    format!("{:.3}°{}", lat.abs(), if lat >= 0.0 { "N" } else { "S" })
}

fn fmt_lon(lon: f64) -> String {
    format!("{:.3}°{}", lon.abs(), if lon >= 0.0 { "E" } else { "W" })
}

/// A scale bar in the lower left of the view: a round length near a fifth of its width.
fn scale_bar(bounds: &egui_plot::PlotBounds) -> Option<([[f64; 2]; 2], String)> {
    let (min, max) = (bounds.min(), bounds.max());
    let w = max[0] - min[0];
    if !(w.is_finite() && w > 0.0) {
        return None;
    }
    let target = w / 5.0;
    let p = 10f64.powf(target.log10().floor());
    let len = [10.0, 5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|l| *l <= target)
        .unwrap_or(p);
    let x0 = min[0] + 0.05 * w;
    let y0 = min[1] + 0.06 * (max[1] - min[1]);
    let label = if len >= 1.0 {
        format!("{len} km")
    } else {
        format!("{:.0} m", len * 1000.0)
    };
    Some(([[x0, y0], [x0 + len, y0]], label))
}

fn km(p: Vec2) -> [f64; 2] {
    [p.x / 1000.0, p.y / 1000.0]
}

/// Index of the sample at or before `t_s`.
pub(crate) fn sample_index(times_s: &[f64], t_s: f64) -> usize {
    times_s.partition_point(|&t| t <= t_s).saturating_sub(1)
}

/// Arrow origins and tips (km) of the model flow on a grid over the view.
struct FlowArrows {
    origins: Vec<[f64; 2]>,
    tips: Vec<[f64; 2]>,
}

fn flow_arrows(app: &ClptApp, bounds: &egui_plot::PlotBounds) -> Option<FlowArrows> {
    let flow = app
        .scenario
        .model_flow
        .field("model_flow", app.scenario.duration_s)
        .ok()?;
    let (min, max) = (bounds.min(), bounds.max());
    let (w, h) = (max[0] - min[0], max[1] - min[1]);
    if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
        return None;
    }
    let n = 14.0;
    let step = w.max(h) / n;
    // Arrow length: 1 m/s spans 0.8 grid steps.
    let scale = 0.8 * step;
    let (mut origins, mut tips) = (Vec::new(), Vec::new());
    let mut y = (min[1] / step).ceil() * step;
    while y <= max[1] {
        let mut x = (min[0] / step).ceil() * step;
        while x <= max[0] {
            let v = flow.velocity(Vec2::new(x * 1000.0, y * 1000.0), app.time_s);
            origins.push([x, y]);
            tips.push([x + v.x * scale, y + v.y * scale]);
            x += step;
        }
        y += step;
    }
    Some(FlowArrows { origins, tips })
}

/// Draws the map and handles marker drags.
pub fn map_ui(app: &mut ClptApp, ui: &mut egui::Ui) {
    let pointer = ui.input(|i| {
        (
            i.pointer.primary_pressed(),
            i.pointer.primary_down(),
            i.pointer.interact_pos(),
        )
    });
    let (pressed, down, pointer_pos) = pointer;
    let lock_pan = app.dragging.is_some() || app.marker_hot;
    let origin = app.scenario.origin;

    let mut x_axes = vec![AxisHints::new_x().label("east (km)")];
    let mut y_axes = vec![AxisHints::new_y().label("north (km)")];
    if let Some(o) = origin {
        // Latitude/longitude on the top and right axes (equirectangular about the origin).
        x_axes.push(
            AxisHints::new_x()
                .label("longitude")
                .placement(egui_plot::VPlacement::Top)
                .formatter(move |mark, _| fmt_lon(o.lat_lon_from_local(Vec2::new(mark.value * 1000.0, 0.0)).1)),
        );
        y_axes.push(
            AxisHints::new_y()
                .label("latitude")
                .placement(egui_plot::HPlacement::Right)
                .formatter(move |mark, _| fmt_lat(o.lat_lon_from_local(Vec2::new(0.0, mark.value * 1000.0)).0)),
        );
    }
    let narrow = ui.ctx().content_rect().width() < crate::app::NARROW_WIDTH_PX;
    let plot = Plot::new("map")
        .data_aspect(1.0)
        .custom_x_axes(x_axes)
        .custom_y_axes(y_axes)
        .allow_drag(!lock_pan)
        .allow_double_click_reset(false)
        .legend(
            Legend::default()
                .position(egui_plot::Corner::RightTop)
                .follow_insertion_order(true)
                .text_style(if narrow {
                    egui::TextStyle::Small
                } else {
                    egui::TextStyle::Body
                }),
        )
        .label_formatter(move |pos| {
            let (name, p) = crate::plots::hover_parts(pos);
            let mut text = format!("{name}east {:.2} km\nnorth {:.2} km", p.x, p.y);
            if let Some(o) = origin {
                let (lat, lon) = o.lat_lon_from_local(Vec2::new(p.x * 1000.0, p.y * 1000.0));
                text += &format!(
                    "\n{:.4}° {}, {:.4}° {}",
                    lat.abs(),
                    if lat >= 0.0 { "N" } else { "S" },
                    lon.abs(),
                    if lon >= 0.0 { "E" } else { "W" }
                );
            }
            Some(text)
        });
    let goal = app.scenario.goal;
    let start = app.scenario.start;
    let transect_end = app.scenario.transect_end;
    let run = app.run.as_ref();
    let k = run.map(|r| sample_index(&r.times_s, app.time_s));
    let (show_ellipse, bias_std, time_s) = (app.show_ellipse, app.bias_std_m_s, app.time_s);
    let cloud = app.ensemble.as_ref().filter(|j| j.error.is_none() && j.done > 0);
    let track = app.track.as_ref();
    let mut grab: Option<(Marker, PlotPoint)> = None;
    let mut hot = false;
    let mut px = None;
    let mut end_px = None;
    let refit = std::mem::take(&mut app.refit_map);
    let response = plot.show(ui, |plot_ui| {
        // The view fits the data only when asked (new preset, double click), so
        // a dragged marker stays under the pointer and the view never jumps.
        plot_ui.set_auto_bounds(refit);
        let bounds = plot_ui.plot_bounds();
        if let Some((seg, label)) = scale_bar(&bounds) {
            let mid = PlotPoint::new(0.5 * (seg[0][0] + seg[1][0]), seg[0][1]);
            plot_ui.line(
                Line::new("", PlotPoints::new(seg.to_vec()))
                    .color(Color32::from_gray(120))
                    .width(3.0)
                    .allow_hover(false),
            );
            plot_ui.text(egui_plot::Text::new("", mid, label).anchor(egui::Align2::CENTER_BOTTOM));
        }
        if let Some(FlowArrows { origins, tips }) = flow_arrows(app, &bounds) {
            plot_ui.arrows(
                Arrows::new("model flow F_M", origins, tips)
                    .color(Color32::from_gray(140))
                    .tip_length(6.0),
            );
        }
        if let (Some(run), Some(k)) = (run, k) {
            let drawn = || crate::plots::line_samples(run.len());
            let virt: Vec<[f64; 2]> = drawn().map(|k| km(run.virtual_m[k])).collect();
            let real: Vec<[f64; 2]> = drawn().map(|k| km(run.real_m[k])).collect();
            let pred: Vec<[f64; 2]> = drawn()
                .filter_map(|k| run.err_lin_m[k].map(|e| km(run.virtual_m[k] + e)))
                .collect();
            plot_ui.line(
                Line::new("virtual (in F_M)", PlotPoints::new(virt))
                    .color(colors::VIRTUAL)
                    .width(2.0),
            );
            plot_ui.line(
                Line::new("real (in F_M + f)", PlotPoints::new(real))
                    .color(colors::REAL)
                    .width(2.0)
                    .style(LineStyle::dashed_dense()),
            );
            plot_ui.line(
                Line::new("predicted real (virtual + linearized e)", PlotPoints::new(pred))
                    .color(colors::PREDICTED)
                    .width(1.5)
                    .style(LineStyle::dotted_dense()),
            );
            let now_v = km(run.virtual_m[k]);
            let now_r = km(run.real_m[k]);
            plot_ui.points(
                Points::new("virtual now", vec![now_v])
                    .color(colors::VIRTUAL)
                    .radius(5.0)
                    .shape(MarkerShape::Diamond),
            );
            plot_ui.points(
                Points::new("real now", vec![now_r])
                    .color(colors::REAL)
                    .radius(5.0)
                    .shape(MarkerShape::Diamond),
            );
            if let Some(e) = run.err_lin_m[k] {
                let centre = run.virtual_m[k] + e;
                plot_ui.points(
                    Points::new("predicted now", vec![km(centre)])
                        .color(colors::PREDICTED)
                        .radius(4.0)
                        .shape(MarkerShape::Cross),
                );
                if let (true, Some(m)) = (show_ellipse && bias_std > 0.0, run.sensitivity_s[k]) {
                    let cov = m * m.transpose() * (bias_std * bias_std);
                    let ring = clpt_engine::uncertainty::CovEllipse::from_cov(&cov, 2.0).outline(centre, 72);
                    let pts: Vec<[f64; 2]> = ring.into_iter().map(km).collect();
                    plot_ui.line(
                        Line::new("2σ ellipse (linear)", PlotPoints::new(pts))
                            .color(colors::PREDICTED)
                            .width(1.5),
                    );
                }
            }
            if let Some(job) = cloud {
                let nearest = job.nearest_snapshot(&run.times_s, time_s);
                if let Some((xs, ys)) = nearest.and_then(|j| job.positions.get(j)) {
                    let pts: Vec<[f64; 2]> = xs
                        .iter()
                        .zip(ys)
                        .take(20_000)
                        .map(|(x, y)| [x / 1000.0, y / 1000.0])
                        .collect();
                    let name = format!("ensemble ({} members)", job.done);
                    plot_ui.points(
                        Points::new(name, pts)
                            .color(colors::REAL.gamma_multiply(0.35))
                            .radius(1.2)
                            .filled(true),
                    );
                }
            }
        }
        if let Some(track) = track {
            let pts: Vec<[f64; 2]> = track.fixes.iter().map(|f| km(f.position_m)).collect();
            plot_ui.points(
                Points::new("your glider's fixes", pts)
                    .color(colors::REAL)
                    .radius(4.0)
                    .shape(MarkerShape::Asterisk),
            );
        }
        let goal_km = [goal[0] / 1000.0, goal[1] / 1000.0];
        let start_km = [start[0] / 1000.0, start[1] / 1000.0];
        let end_km = transect_end.map(|e| [e[0] / 1000.0, e[1] / 1000.0]);
        if let Some(end_km) = end_km {
            plot_ui.line(
                Line::new("transect", PlotPoints::new(vec![goal_km, end_km]))
                    .color(colors::GOAL.gamma_multiply(0.6))
                    .width(1.0)
                    .style(LineStyle::dashed_loose()),
            );
            plot_ui.points(
                Points::new("transect end (drag me)", vec![end_km])
                    .color(colors::GOAL)
                    .radius(7.0)
                    .shape(MarkerShape::Circle)
                    .filled(false),
            );
        }
        plot_ui.points(
            Points::new("goal (drag me)", vec![goal_km])
                .color(colors::GOAL)
                .radius(8.0)
                .shape(MarkerShape::Circle)
                .filled(true),
        );
        plot_ui.points(
            Points::new("start (drag me)", vec![start_km])
                .color(colors::START)
                .radius(7.0)
                .shape(MarkerShape::Square)
                .filled(true),
        );

        let g_px = plot_ui.screen_from_plot(PlotPoint::new(goal_km[0], goal_km[1]));
        let s_px = plot_ui.screen_from_plot(PlotPoint::new(start_km[0], start_km[1]));
        let e_px = end_km.map(|e| plot_ui.screen_from_plot(PlotPoint::new(e[0], e[1])));
        px = Some(([g_px.x, g_px.y], [s_px.x, s_px.y]));
        end_px = e_px.map(|p| [p.x, p.y]);
        if let Some(pos) = pointer_pos {
            let inside = plot_ui.response().rect.contains(pos);
            // The nearest marker within the grab radius (the goal wins a tie, then the start).
            let candidates = [
                (Marker::Goal, Some(g_px)),
                (Marker::Start, Some(s_px)),
                (Marker::TransectEnd, e_px),
            ];
            let under = candidates
                .into_iter()
                .filter_map(|(m, p)| p.map(|p| (m, pos.distance(p))))
                .filter(|&(_, d)| d <= GRAB_RADIUS_PX)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(m, _)| m);
            hot = inside && under.is_some();
            if pressed && inside && app.dragging.is_none() {
                if let Some(m) = under {
                    grab = Some((m, plot_ui.plot_from_screen(pos)));
                }
            } else if let Some(m) = app.dragging.filter(|_| down) {
                grab = Some((m, plot_ui.plot_from_screen(pos)));
            }
        }
    });
    if response.response.double_clicked() {
        app.refit_map = true;
    }
    app.marker_px = px;
    app.transect_end_px = end_px;
    app.marker_hot = hot;
    match grab {
        Some((m, p)) => {
            app.dragging = Some(m);
            app.move_marker(m, [p.x * 1000.0, p.y * 1000.0]);
        }
        None if !down => app.dragging = None,
        None => {}
    }
    if app.dragging.is_some() {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grabbing);
    } else if hot {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
    }
}
