//! The map: east/north in km with equal aspect, the model flow as arrows,
//! both trajectories, the predicted real position with its 2σ ellipse and the
//! Monte Carlo cloud, and the draggable goal, start and transect-end markers
//! (dragging a marker does not pan the map).

use super::theme::{self, radius, width};
use super::units::{fmt_lat, fmt_lat_lon, fmt_lon, km, km_of};
use crate::model::action::{Action, Actions};
use crate::model::{Marker, Model};
use clpt_engine::base::geom::Vec2;
use clpt_engine::scenario::Prepared;
use egui_plot::{Arrows, AxisHints, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints, Points};

/// Screen positions (points = CSS px) of the markers, as last drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MarkerScreen {
    /// The goal.
    pub goal: Option<[f32; 2]>,
    /// The start.
    pub start: Option<[f32; 2]>,
    /// The transect end (transects only).
    pub transect_end: Option<[f32; 2]>,
}

/// What only the map needs to remember between frames.
#[derive(Default)]
pub struct MapView {
    /// The land near the scenario's origin, triangulated (rebuilt when the origin or the land changes).
    land: Option<std::sync::Arc<super::land::LandMesh>>,
    /// A gridded model flow's land mask, as squares (rebuilt when the grid changes).
    mask: Option<std::sync::Arc<super::land::LandMesh>>,
    /// The grid the mask was last checked against: the same shared grid needs
    /// no check (a model file's mask is large; hashing it every frame cost a
    /// drag's frames about a millisecond in the browser).
    mask_grid: std::sync::Weak<clpt_engine::flows::flow::GriddedFlow>,
    /// The marker being dragged, if any.
    pub dragging: Option<Marker>,
    /// A marker was under the pointer last frame (the map must not pan then).
    hot: bool,
    /// Fit the view to the data on the next frame.
    pub refit: bool,
    /// Where the markers were drawn (none while the map is hidden).
    pub screen: MarkerScreen,
    /// The view's bounds last frame, km: `[x0, x1, y0, y1]`.
    pub bounds_km: Option<[f64; 4]>,
    /// The legend's height last frame (it is drawn below the map, outside it), points.
    legend_height: f32,
    /// Where the map's plot and its legend were drawn last frame (screen points).
    pub rects: Option<(egui::Rect, egui::Rect)>,
}

/// One entry of the map's legend: what an item is called and its colour.
struct LegendEntry {
    name: String,
    color: egui::Color32,
    /// A line (drawn as a short stroke) or markers (a dot).
    line: bool,
}

/// The legend of what the map draws, in the order drawn.
#[derive(Default)]
struct MapLegend(Vec<LegendEntry>);

impl MapLegend {
    fn line(&mut self, name: impl Into<String>, color: egui::Color32) {
        self.0.push(LegendEntry {
            name: name.into(),
            color,
            line: true,
        });
    }

    fn points(&mut self, name: impl Into<String>, color: egui::Color32) {
        self.0.push(LegendEntry {
            name: name.into(),
            color,
            line: false,
        });
    }
}

/// The legend below the map, outside it, so that it never hides a marker, a
/// track or the goal: a wrapped row of swatches and names.
fn legend_ui(ui: &mut egui::Ui, legend: &MapLegend, compact: bool) -> egui::Response {
    let style = if compact {
        egui::TextStyle::Small
    } else {
        egui::TextStyle::Body
    };
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        let h = ui.text_style_height(&style);
        let font = style.resolve(ui.style());
        for e in &legend.0 {
            // An entry (swatch and name) wraps as a whole: a new row when it does not fit.
            let text_w = ui
                .painter()
                .layout_no_wrap(e.name.clone(), font.clone(), egui::Color32::WHITE)
                .size()
                .x;
            let room = ui.max_rect().right() - ui.cursor().left();
            if room < h + 2.0 * ui.spacing().item_spacing.x + text_w {
                ui.end_row();
            }
            let (rect, _) = ui.allocate_exact_size(egui::vec2(h, h), egui::Sense::hover());
            let c = rect.center();
            if e.line {
                ui.painter().line_segment(
                    [c - egui::vec2(0.4 * h, 0.0), c + egui::vec2(0.4 * h, 0.0)],
                    egui::Stroke::new(width::MAIN, e.color),
                );
            } else {
                ui.painter().circle_filled(c, 0.25 * h, e.color);
            }
            ui.add(egui::Label::new(egui::RichText::new(&e.name).text_style(style.clone())).extend());
            ui.add_space(8.0);
        }
    })
    .response
}

impl MapView {
    /// Forgets what was drawn (the map is hidden this frame).
    pub fn hide(&mut self) {
        self.screen = MarkerScreen::default();
        self.hot = false;
        self.rects = None;
    }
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

/// The land the map draws, which is the land the run uses: the coastline
/// (unless the scenario leaves it out for a model's mask alone) and a gridded
/// model flow's mask.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DrawnLand {
    /// The coastline's scale ("1:10m"), when the run counts it.
    pub coastline: Option<String>,
    /// Whether the model flow's land mask is drawn.
    pub model_mask: bool,
}

/// What land the map draws for the model's current run.
pub fn drawn_land(model: &Model) -> DrawnLand {
    let coastline = model.prepared().land.as_ref().and(model.land()).map(|l| l.scale_name());
    let model_mask = matches!(&model.prepared().flow, clpt_engine::ModelFlowField::Gridded(g) if g.land.is_some());
    DrawnLand { coastline, model_mask }
}

/// The land mesh for the model's land and origin, built once per pair; none
/// when the run leaves the coastline out ([`drawn_land`]).
fn land_mesh(
    model: &Model,
    cache: &mut Option<std::sync::Arc<super::land::LandMesh>>,
) -> Option<std::sync::Arc<super::land::LandMesh>> {
    drawn_land(model).coastline?;
    let (land, origin) = (model.land()?, model.scenario().origin?);
    if !cache.as_ref().is_some_and(|m| m.is_for(land, origin)) {
        *cache = Some(std::sync::Arc::new(super::land::LandMesh::new(land.clone(), origin)));
    }
    cache.clone()
}

/// The land mask of the model flow, if it is a gridded flow with one.
fn mask_mesh(
    model: &Model,
    cache: &mut Option<std::sync::Arc<super::land::LandMesh>>,
    checked: &mut std::sync::Weak<clpt_engine::flows::flow::GriddedFlow>,
) -> Option<std::sync::Arc<super::land::LandMesh>> {
    let clpt_engine::ModelFlowField::Gridded(g) = &model.prepared().flow else {
        return None;
    };
    g.land.as_ref()?;
    let same_grid = std::ptr::eq(checked.as_ptr(), std::sync::Arc::as_ptr(g));
    if !same_grid && !cache.as_ref().is_some_and(|m| m.is_mask_of(g)) {
        *cache = Some(std::sync::Arc::new(super::land::LandMesh::from_mask(g)));
    }
    *checked = std::sync::Arc::downgrade(g);
    cache.clone()
}

/// Arrow origins and tips (km) of the model flow on a grid over the view.
struct FlowArrows {
    origins: Vec<[f64; 2]>,
    tips: Vec<[f64; 2]>,
}

fn flow_arrows(p: &Prepared, time_s: f64, bounds: &egui_plot::PlotBounds) -> Option<FlowArrows> {
    let on_land = |q: Vec2| p.land.as_ref().is_some_and(|l| l.contains(q)) || p.flow.is_land(q);
    let (min, max) = (bounds.min(), bounds.max());
    let (w, h) = (max[0] - min[0], max[1] - min[1]);
    if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
        return None;
    }
    let step = w.max(h) / theme::FLOW_ARROWS_ACROSS;
    // Arrow length: 1 m/s spans 0.8 grid steps.
    let scale = 0.8 * step;
    let (mut origins, mut tips) = (Vec::new(), Vec::new());
    let mut y = (min[1] / step).ceil() * step;
    while y <= max[1] {
        let mut x = (min[0] / step).ceil() * step;
        while x <= max[0] {
            let q = Vec2::new(x * 1000.0, y * 1000.0);
            if !on_land(q) {
                let v = p.flow.velocity(q, time_s);
                origins.push([x, y]);
                tips.push([x + v.x * scale, y + v.y * scale]);
            }
            x += step;
        }
        y += step;
    }
    Some(FlowArrows { origins, tips })
}

fn map_plot(model: &Model, lock_pan: bool, height: f32) -> Plot<'static> {
    let origin = model.scenario().origin;
    // The predictability map's cells, for the hover read-out.
    let heat = model.map().map(|m| (m.spec.metric.label(), m.spec, m.values.clone()));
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
    Plot::new("map")
        .data_aspect(1.0)
        .custom_x_axes(x_axes)
        .custom_y_axes(y_axes)
        .allow_drag(!lock_pan)
        .allow_double_click_reset(false)
        .height(height)
        .label_formatter(move |pos| {
            let (name, p) = super::plots::hover_parts(pos);
            let mut text = format!("{name}east {:.2} km\nnorth {:.2} km", p.x, p.y);
            if let Some(o) = origin {
                let (lat, lon) = o.lat_lon_from_local(Vec2::new(p.x * 1000.0, p.y * 1000.0));
                text += &format!("\n{}", fmt_lat_lon(lat, lon));
            }
            if let Some((label, spec, values)) = &heat
                && let Some(v) = super::predict::value_at(spec, values, [p.x, p.y])
            {
                text += &format!("\nmap: {v:.0} m — {label}");
            }
            Some(text)
        })
}

/// Draws the trajectories, the cursor's positions, the ellipse and the cloud.
fn run_ui(plot_ui: &mut egui_plot::PlotUi<'_>, model: &Model, legend: &mut MapLegend) {
    let run = model.run();
    let k = model.sample_now();
    let drawn = || super::plots::line_samples(run.len());
    let virt: Vec<[f64; 2]> = drawn().map(|k| km(run.virtual_m[k])).collect();
    let real: Vec<[f64; 2]> = drawn().map(|k| km(run.real_m[k])).collect();
    let pred: Vec<[f64; 2]> = drawn()
        .filter_map(|k| run.err_lin_m[k].map(|e| km(run.virtual_m[k] + e)))
        .collect();
    legend.line("virtual (in F_M)", theme::VIRTUAL);
    legend.line("real (in F_M + f)", theme::REAL);
    legend.line("predicted real (virtual + linearized e)", theme::PREDICTED);
    // The three positions at the time cursor share one entry: their tracks' colours tell them apart.
    legend.points("now (virtual, real, predicted)", theme::NOW_LEGEND);
    plot_ui.line(
        Line::new("virtual (in F_M)", PlotPoints::new(virt))
            .color(theme::VIRTUAL)
            .width(width::MAIN),
    );
    plot_ui.line(
        Line::new("real (in F_M + f)", PlotPoints::new(real))
            .color(theme::REAL)
            .width(width::MAIN)
            .style(LineStyle::dashed_dense()),
    );
    plot_ui.line(
        Line::new("predicted real (virtual + linearized e)", PlotPoints::new(pred))
            .color(theme::PREDICTED)
            .width(width::THIN)
            .style(LineStyle::dotted_dense()),
    );
    for (name, p, color) in [
        ("virtual now", run.virtual_m[k], theme::VIRTUAL),
        ("real now", run.real_m[k], theme::REAL),
    ] {
        plot_ui.points(
            Points::new(name, vec![km(p)])
                .color(color)
                .radius(radius::NOW)
                .shape(MarkerShape::Diamond),
        );
    }
    if let Some(e) = run.err_lin_m[k] {
        let centre = run.virtual_m[k] + e;
        plot_ui.points(
            Points::new("predicted now", vec![km(centre)])
                .color(theme::PREDICTED)
                .radius(radius::SMALL)
                .shape(MarkerShape::Cross),
        );
        let u = model.uncertainty();
        if let (true, Some(m)) = (u.show_ellipse && u.bias_std_m_s > 0.0, run.sensitivity_s[k]) {
            let cov = m * m.transpose() * (u.bias_std_m_s * u.bias_std_m_s);
            let ring = clpt_engine::estimation::uncertainty::CovEllipse::from_cov(&cov, 2.0).outline(centre, 72);
            let pts: Vec<[f64; 2]> = ring.into_iter().map(km).collect();
            legend.line("2σ ellipse (linear)", theme::PREDICTED);
            plot_ui.line(
                Line::new("2σ ellipse (linear)", PlotPoints::new(pts))
                    .color(theme::PREDICTED)
                    .width(width::THIN),
            );
        }
    }
    let cloud = model.ensemble().filter(|j| j.error.is_none() && j.done > 0);
    if let Some(job) = cloud {
        let nearest = job.nearest_snapshot(&run.times_s, model.clock().time_s);
        if let Some((xs, ys)) = nearest.and_then(|j| job.positions.get(j)) {
            let pts: Vec<[f64; 2]> = xs
                .iter()
                .zip(ys)
                .take(theme::MAX_CLOUD_POINTS)
                .map(|(x, y)| [x / 1000.0, y / 1000.0])
                .collect();
            let name = format!("ensemble ({} members)", job.done);
            legend.points(name.clone(), theme::REAL.gamma_multiply(theme::ENSEMBLE_ALPHA));
            plot_ui.points(
                Points::new(name, pts)
                    .color(theme::REAL.gamma_multiply(theme::ENSEMBLE_ALPHA))
                    .radius(radius::ENSEMBLE)
                    .filled(true),
            );
        }
    }
    if let Some(track) = model.track() {
        let shown = model.fixes_shown();
        let (name, pts): (&str, Vec<[f64; 2]>) = if track.comparison.not_this_run.is_some() {
            // Where the glider was, though its fixes are not compared with this run.
            let pts = track.fixes.iter().map(|f| km(f.position_m)).collect();
            ("your glider's fixes (not this run's)", pts)
        } else {
            let pts = track.comparison.fixes[..shown]
                .iter()
                .map(|f| km(f.position_m))
                .collect();
            ("your glider's fixes", pts)
        };
        legend.points(name, theme::REAL);
        plot_ui.points(
            Points::new(name, pts)
                .color(theme::REAL)
                .radius(radius::SMALL)
                .shape(MarkerShape::Asterisk),
        );
    }
}

/// Draws the transect, the goal and the start; returns their screen positions.
fn markers_ui(plot_ui: &mut egui_plot::PlotUi<'_>, model: &Model, legend: &mut MapLegend) -> MarkerScreen {
    let s = model.scenario();
    let (goal_km, start_km) = (km_of(s.goal), km_of(s.start));
    let end_km = s.transect_end.map(km_of);
    if let Some(end_km) = end_km {
        legend.line("transect", theme::GOAL.gamma_multiply(0.6));
        legend.points("transect end (drag me)", theme::GOAL);
        plot_ui.line(
            Line::new("transect", PlotPoints::new(vec![goal_km, end_km]))
                .color(theme::GOAL.gamma_multiply(0.6))
                .width(width::HAIRLINE)
                .style(LineStyle::dashed_loose()),
        );
        plot_ui.points(
            Points::new("transect end (drag me)", vec![end_km])
                .color(theme::GOAL)
                .radius(radius::START)
                .shape(MarkerShape::Circle)
                .filled(false),
        );
    }
    legend.points("goal (drag me)", theme::GOAL);
    legend.points("start (drag me)", theme::START);
    plot_ui.points(
        Points::new("goal (drag me)", vec![goal_km])
            .color(theme::GOAL)
            .radius(radius::GOAL)
            .shape(MarkerShape::Circle)
            .filled(true),
    );
    plot_ui.points(
        Points::new("start (drag me)", vec![start_km])
            .color(theme::START)
            .radius(radius::START)
            .shape(MarkerShape::Square)
            .filled(true),
    );
    let screen = |p: [f64; 2]| {
        let s = plot_ui.screen_from_plot(PlotPoint::new(p[0], p[1]));
        [s.x, s.y]
    };
    MarkerScreen {
        goal: Some(screen(goal_km)),
        start: Some(screen(start_km)),
        transect_end: end_km.map(screen),
    }
}

/// The marker nearest `pos` within the grab radius (the goal wins a tie, then the start).
fn marker_under(screen: &MarkerScreen, pos: egui::Pos2) -> Option<Marker> {
    [
        (Marker::Goal, screen.goal),
        (Marker::Start, screen.start),
        (Marker::TransectEnd, screen.transect_end),
    ]
    .into_iter()
    .filter_map(|(m, p)| p.map(|p| (m, pos.distance(egui::pos2(p[0], p[1])))))
    .filter(|&(_, d)| d <= theme::GRAB_RADIUS_PX)
    .min_by(|a, b| a.1.total_cmp(&b.1))
    .map(|(m, _)| m)
}

/// Draws the map; a marker drag pushes [`Action::MoveMarker`].
pub fn map_ui(ui: &mut egui::Ui, model: &Model, view: &mut MapView, actions: &mut Actions) {
    let (pressed, down, pointer_pos) = ui.input(|i| {
        (
            i.pointer.primary_pressed(),
            i.pointer.primary_down(),
            i.pointer.interact_pos(),
        )
    });
    let lock_pan = view.dragging.is_some() || view.hot;
    let narrow = ui.ctx().content_rect().width() < theme::NARROW_WIDTH_PX;
    let refit = std::mem::take(&mut view.refit);
    let time_s = model.clock().time_s;
    let mut grab: Option<(Marker, PlotPoint)> = None;
    let mut hot = false;
    let mut screen = MarkerScreen::default();
    let dragging = view.dragging;
    let land = land_mesh(model, &mut view.land);
    let mut view_bounds = None;
    let mask = mask_mesh(model, &mut view.mask, &mut view.mask_grid);
    let dark = ui.visuals().dark_mode;
    let mut legend = MapLegend::default();
    // The map takes the panel's height but the legend's (last frame's), which goes below it.
    let gap = ui.spacing().item_spacing.y;
    let map_h = (ui.available_height() - view.legend_height - gap).max(theme::MAP_MIN_HEIGHT);
    let response = map_plot(model, lock_pan, map_h).show(ui, |plot_ui| {
        // The view fits the data only when asked (new scenario, double click), so
        // a dragged marker stays under the pointer and the view never jumps.
        plot_ui.set_auto_bounds(refit);
        let bounds = plot_ui.plot_bounds();
        let stroke = egui::Stroke::new(width::HAIRLINE, theme::themed(theme::COAST, dark));
        for mesh in [mask, land].into_iter().flatten() {
            plot_ui.add(super::land::LandItem::new(
                mesh,
                theme::themed(theme::LAND, dark),
                stroke,
            ));
        }
        if let Some(heat) = model.map().and_then(super::predict::HeatItem::new) {
            plot_ui.add(heat);
        }
        let (bmin, bmax) = (bounds.min(), bounds.max());
        view_bounds = Some([bmin[0], bmax[0], bmin[1], bmax[1]]);
        if let Some((seg, label)) = scale_bar(&bounds) {
            let mid = PlotPoint::new(0.5 * (seg[0][0] + seg[1][0]), seg[0][1]);
            plot_ui.line(
                Line::new("", PlotPoints::new(seg.to_vec()))
                    .color(theme::SCALE_BAR)
                    .width(width::SCALE_BAR)
                    .allow_hover(false),
            );
            plot_ui.text(egui_plot::Text::new("", mid, label).anchor(egui::Align2::CENTER_BOTTOM));
        }
        if let Some(FlowArrows { origins, tips }) = flow_arrows(model.prepared(), time_s, &bounds) {
            legend.line("model flow F_M", theme::FLOW_ARROWS);
            plot_ui.arrows(
                Arrows::new("model flow F_M", origins, tips)
                    .color(theme::FLOW_ARROWS)
                    .tip_length(6.0),
            );
        }
        if let Some(glider) = model.glider().filter(|g| !g.currents.is_empty()) {
            // The same scale as the model flow's arrows: 1 m/s spans 0.8 of their spacing.
            let (min, max) = (bounds.min(), bounds.max());
            let scale = 0.8 * (max[0] - min[0]).max(max[1] - min[1]) / theme::FLOW_ARROWS_ACROSS;
            let origins: Vec<[f64; 2]> = glider.currents.iter().map(|c| km(c.1)).collect();
            let tips: Vec<[f64; 2]> = glider
                .currents
                .iter()
                .map(|c| [c.1.x / 1000.0 + c.2.x * scale, c.1.y / 1000.0 + c.2.y * scale])
                .collect();
            legend.line("glider depth-averaged currents", theme::REAL);
            plot_ui.arrows(
                Arrows::new("glider depth-averaged currents", origins, tips)
                    .color(theme::REAL)
                    .tip_length(6.0),
            );
        }
        run_ui(plot_ui, model, &mut legend);
        screen = markers_ui(plot_ui, model, &mut legend);
        if let Some(pos) = pointer_pos {
            let inside = plot_ui.response().rect.contains(pos);
            let under = marker_under(&screen, pos);
            hot = inside && under.is_some();
            if pressed && inside && dragging.is_none() {
                if let Some(m) = under {
                    grab = Some((m, plot_ui.plot_from_screen(pos)));
                }
            } else if let Some(m) = dragging.filter(|_| down) {
                grab = Some((m, plot_ui.plot_from_screen(pos)));
            }
        }
    });
    // What the map shows, as text: assistive technology reads it (the browser's mirror, the desktop's AccessKit).
    response
        .response
        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, map_state_text(model)));
    if response.response.double_clicked() {
        view.refit = true;
    }
    // Small text on a narrow window and when zoomed for a projector.
    let compact = narrow || ui.ctx().zoom_factor() > 1.0;
    let legend_rect = legend_ui(ui, &legend, compact).rect;
    view.legend_height = legend_rect.height();
    view.rects = Some((response.response.rect, legend_rect));
    view.screen = screen;
    view.hot = hot;
    view.bounds_km = view_bounds;
    match grab {
        Some((m, p)) => {
            view.dragging = Some(m);
            actions.push(Action::MoveMarker(m, [p.x * 1000.0, p.y * 1000.0]));
        }
        None if !down => view.dragging = None,
        None => {}
    }
    if view.dragging.is_some() {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grabbing);
    } else if hot {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
    }
}

/// The map's state in a sentence: the markers, and at the time cursor where
/// the virtual and the real glider are and the error between them (observed
/// and linearized), in km and m.
pub fn map_state_text(model: &Model) -> String {
    let s = model.scenario();
    let run = model.run();
    let k = run.sample_at(model.clock().time_s);
    let at = |p: [f64; 2]| format!("({:.2}, {:.2}) km", p[0] / 1000.0, p[1] / 1000.0);
    let v = |p: Vec2| at([p.x, p.y]);
    let (z, x) = (run.virtual_m[k], run.real_m[k]);
    let mut text = format!("Map: start {}, goal {}", at(s.start), at(s.goal));
    if let Some(end) = s.transect_end {
        text += &format!(", transect end {}", at(end));
    }
    text += &format!(
        "; at t = {:.2} h the virtual glider is at {}, the real one at {}, |e| = {:.0} m",
        run.times_s[k] / 3600.0,
        v(z),
        v(x),
        (x - z).norm()
    );
    if let Some(e) = run.err_lin_m[k] {
        text += &format!(" (linearized {:.0} m)", e.norm());
    }
    let drawn = drawn_land(model);
    let land: Vec<String> = drawn
        .coastline
        .map(|scale| format!("Natural Earth {scale} land"))
        .into_iter()
        .chain(drawn.model_mask.then(|| "the model's land mask".to_string()))
        .collect();
    if !land.is_empty() {
        text += &format!("; land drawn: {}", land.join(" and "));
    }
    text + "."
}
