//! Real data: the open ocean-model file (what it holds, its layer and start
//! time, and "use it as the model flow"), a scenario waiting for a model file,
//! the glider deployment opened, and the GIS exports of the run.

use crate::model::Model;
use crate::model::action::{Action, Actions, GisFormat};

/// What the data section remembers between frames.
#[derive(Default)]
pub struct DataView {
    /// The layer chosen for the open model file.
    pub layer: String,
    /// The start time typed for it (empty: the file's first time).
    pub start_time: String,
    /// The velocity pair chosen, an index into the file's candidates (0: the one discovered).
    pub pair: usize,
    /// Land from the model's mask alone, the coastline left out.
    pub mask_only: bool,
    /// The model file these choices are for.
    for_file: String,
    /// The glider fix (1-based) the run is to start at.
    pub start_fix: usize,
    /// The deployment's goal as typed: latitude and longitude, degrees.
    pub goal_lat: String,
    /// See `goal_lat`.
    pub goal_lon: String,
    /// The deployment run's start fix `start_fix` was last set from.
    synced_fix: Option<usize>,
}

/// Draws the data section.
pub fn datafiles_ui(
    ui: &mut egui::Ui,
    model: &Model,
    view: &mut DataView,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    ui.strong("Ocean model and glider data");
    let waiting = model.waiting_for();
    if !waiting.is_empty() {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "A scenario is waiting for {}: open it above or drop it on the window.",
                waiting.join(", ")
            ),
        );
    }
    if let Some(file) = model.ocean_file() {
        let ins = &file.inspection;
        if view.for_file != file.name {
            view.for_file.clone_from(&file.name);
            view.layer = ins.layers.first().map_or("surface".into(), |l| l.name.clone());
            view.start_time.clear();
            view.pair = ins
                .candidates
                .iter()
                .position(|c| c.u == ins.velocity.u && c.v == ins.velocity.v)
                .unwrap_or(0);
        }
        let g = &ins.grid;
        ui.label(format!(
            "{}: {} grid of {} × {} nodes, {:.3}°–{:.3}° E, {:.3}°–{:.3}° N; velocity {} / {}",
            file.name,
            g.kind.describe(),
            g.nx,
            g.ny,
            g.lon_min_deg,
            g.lon_max_deg,
            g.lat_min_deg,
            g.lat_max_deg,
            ins.velocity.u,
            ins.velocity.v,
        ));
        let t = &ins.times;
        ui.label(format!(
            "{} times{}{}; land {:.0} % of the nodes",
            t.count,
            t.first.as_ref().map_or(String::new(), |f| format!(", {f}")),
            t.last.as_ref().map_or(String::new(), |l| format!(" to {l}")),
            100.0 * ins.land.fraction,
        ));
        for w in &ins.warnings {
            ui.label(egui::RichText::new(format!("warning: {w}")).small());
        }
        egui::ComboBox::from_label("layer")
            .selected_text(view.layer.clone())
            .show_ui(ui, |ui| {
                for l in &ins.layers {
                    ui.selectable_value(&mut view.layer, l.name.clone(), &l.name)
                        .on_hover_text(&l.detail);
                }
            });
        if ins.candidates.len() > 1 {
            let label = |c: &clpt_ocean::Pair| format!("{} / {}", c.u, c.v);
            let selected = ins
                .candidates
                .get(view.pair)
                .map_or_else(|| label(&ins.velocity), label);
            egui::ComboBox::from_label("velocity")
                .selected_text(selected)
                .show_ui(ui, |ui| {
                    for (i, c) in ins.candidates.iter().enumerate() {
                        ui.selectable_value(&mut view.pair, i, label(c))
                            .on_hover_text(format!("found by {}", c.found_by));
                    }
                });
        }
        ui.horizontal(|ui| {
            ui.label("start time");
            ui.add(
                egui::TextEdit::singleline(&mut view.start_time)
                    .hint_text(t.first.clone().unwrap_or_default())
                    .desired_width(170.0),
            )
            .on_hover_text("The file time that is the run's t = 0 (ISO 8601, UTC); empty: the file's first time");
        });
        let mask_only = ui
            .checkbox(&mut view.mask_only, "land from the model's mask alone")
            .on_hover_text(
                "The coastline then neither strands the gliders nor refuses a start or goal: \
                 for a coast the model draws otherwise than the 1:10m coastline (a fjord, a new harbour)",
            );
        landmarks.mark("mask_only", mask_only.rect);
        let use_it = ui
            .button("Use as the model flow")
            .on_hover_text("F_M becomes this layer; the map moves to the file's region, start and goal in its water");
        landmarks.mark("use_model_flow", use_it.rect);
        if use_it.clicked() {
            let start = view.start_time.trim();
            let velocity = ins
                .candidates
                .get(view.pair)
                .filter(|c| !(c.u == ins.velocity.u && c.v == ins.velocity.v))
                .map(|c| (c.u.clone(), c.v.clone()));
            actions.push(Action::UseOceanModel {
                layer: view.layer.clone(),
                start_time: (!start.is_empty()).then(|| start.to_string()),
                velocity,
                coastline: !view.mask_only,
            });
        }
    }
    if let Some(g) = model.glider() {
        ui.label(format!(
            "glider: {} file{}, {} depth-averaged currents",
            g.names.len(),
            if g.names.len() == 1 { "" } else { "s" },
            g.currents.len()
        ));
        if !g.warnings.is_empty() {
            egui::CollapsingHeader::new(format!("{} reader warnings", g.warnings.len())).show(ui, |ui| {
                for w in &g.warnings {
                    ui.label(egui::RichText::new(w).small());
                }
            });
        }
        deployment_run_ui(ui, model, view, landmarks, actions);
        let n = g.fix_times_unix_s.len();
        if n > 0 {
            view.start_fix = view.start_fix.clamp(1, n);
            ui.horizontal(|ui| {
                let label = ui.label("start at fix");
                ui.add(egui::DragValue::new(&mut view.start_fix).range(1..=n))
                    .labelled_by(label.id);
                let when = clpt_glider::times::iso8601_from_unix(g.fix_times_unix_s[view.start_fix - 1]);
                ui.label(format!("of {n} ({when})"));
                if ui
                    .button("Start the run here")
                    .on_hover_text("The deployment's run from this fix: its place the start, its time t = 0; the later fixes are compared")
                    .clicked()
                {
                    actions.push(Action::StartAtGliderFix(view.start_fix - 1));
                }
            });
        }
        if let Some(fe) = model.glider_flow_error() {
            flow_error_ui(ui, model, &fe, landmarks, actions);
        }
        if ui.button("Clear glider files").clicked() {
            actions.push(Action::ClearGlider);
        }
    }
    ui.horizontal_wrapped(|ui| {
        ui.label("Export:");
        for (label, format) in [
            ("GeoJSON", GisFormat::GeoJson),
            ("KML", GisFormat::Kml),
            ("GPX", GisFormat::Gpx),
            ("Slocum goto", GisFormat::Slocum),
        ] {
            if ui
                .button(label)
                .on_hover_text("Virtual, real and predicted tracks and the fixes (Slocum: the goal as waypoints)")
                .clicked()
            {
                actions.push(Action::ExportGis(format));
            }
        }
    });
}

/// The run made from the deployment: where it starts, where its goal, speed
/// and surfacings come from, and — when the files do not say where the glider
/// was going — the fields that set the goal.
fn deployment_run_ui(
    ui: &mut egui::Ui,
    model: &Model,
    view: &mut DataView,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    let Some(d) = model.deployment_run() else {
        ui.label("The run is not the deployment's: Start the run here (below) makes it so.");
        return;
    };
    if view.synced_fix != Some(d.start_fix) {
        view.synced_fix = Some(d.start_fix);
        view.start_fix = d.start_fix + 1;
    }
    let s = model.scenario();
    ui.label(format!(
        "The run is the deployment's: from fix {} of {} at {} for {:.1} h, at {:.3} m/s ({}), surfacing at the glider's {} surfacings after the start.",
        d.start_fix + 1,
        d.fixes,
        d.start_time,
        d.window_s / 3600.0,
        s.speed,
        d.speed_from,
        d.surfacings
    ));
    let origin = d.origin;
    let (lat, lon) = origin.lat_lon_from_local(clpt_engine::Vec2::new(s.goal[0], s.goal[1]));
    match &d.goal_from {
        Some(from) => {
            ui.label(format!(
                "goal {}: {from}",
                clpt_engine::scenario::format_lat_lon(lat, lon)
            ));
        }
        None => {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "Where was the glider going? Its files do not say: drag the goal on the map, or type its latitude and longitude. Until then nothing is compared with its fixes.",
            );
        }
    }
    for w in &d.warnings {
        ui.colored_label(ui.visuals().warn_fg_color, egui::RichText::new(w).small());
    }
    ui.horizontal(|ui| {
        let label = ui.label("goal lat");
        let field = ui
            .add(
                egui::TextEdit::singleline(&mut view.goal_lat)
                    .hint_text(format!("{lat:.4}"))
                    .desired_width(70.0),
            )
            .labelled_by(label.id)
            .on_hover_text("Degrees north, −90 to 90");
        landmarks.mark("deployment_goal_lat", field.rect);
        let label = ui.label("goal lon");
        let field = ui
            .add(
                egui::TextEdit::singleline(&mut view.goal_lon)
                    .hint_text(format!("{lon:.4}"))
                    .desired_width(80.0),
            )
            .labelled_by(label.id)
            .on_hover_text("Degrees east, −180 to 180");
        landmarks.mark("deployment_goal_lon", field.rect);
        let set = ui
            .button("Set goal")
            .on_hover_text("The run steers there: where the glider was going");
        landmarks.mark("set_deployment_goal", set.rect);
        if set.clicked() {
            actions.push(Action::SetDeploymentGoal {
                lat_deg: view.goal_lat.clone(),
                lon_deg: view.goal_lon.clone(),
            });
        }
    });
}

/// The flow error at the glider, `DAC − F_M`: its numbers, a plot of both
/// components over time, and what can be done with it.
fn flow_error_ui(
    ui: &mut egui::Ui,
    model: &Model,
    fe: &crate::state::ocean::GliderFlowError,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    let (Some(mean), Some(rms)) = (fe.mean_m_s, fe.rms_m_s) else {
        ui.label(format!(
            "flow error at the glider: none of the {} currents is where F_M has a value (its land, outside its grid or times)",
            fe.skipped
        ));
        return;
    };
    ui.label(format!(
        "flow error at the glider (its current − F_M there and then): {} samples, mean ({:.3}, {:.3}) m/s, RMS |f| {:.3} m/s{}",
        fe.samples.len(),
        mean.x,
        mean.y,
        rms,
        if fe.skipped > 0 {
            format!("; {} currents where F_M has no value left out", fe.skipped)
        } else {
            String::new()
        }
    ));
    if let clpt_engine::ModelFlow::Netcdf(src) = &model.scenario().model_flow
        && src.layer != "depth-average"
    {
        ui.label(
            egui::RichText::new(format!(
                "F_M is the file's {} layer; a glider's current is a depth average (the depth-average layer compares like with like).",
                src.layer
            ))
            .small(),
        );
    }
    let hours = |t_s: f64| t_s / 3600.0;
    let east: Vec<[f64; 2]> = fe.samples.iter().map(|(t, f)| [hours(*t), f.x]).collect();
    let north: Vec<[f64; 2]> = fe.samples.iter().map(|(t, f)| [hours(*t), f.y]).collect();
    egui_plot::Plot::new("flow_error_at_glider")
        .height(110.0)
        .x_axis_label("t (h)")
        .y_axis_label("f (m/s)")
        .legend(egui_plot::Legend::default())
        .allow_scroll(false)
        .show(ui, |plot_ui| {
            plot_ui.line(egui_plot::Line::new("f east", east.clone()));
            plot_ui.points(egui_plot::Points::new("f east samples", east).radius(2.5));
            plot_ui.line(egui_plot::Line::new("f north", north.clone()));
            plot_ui.points(egui_plot::Points::new("f north samples", north).radius(2.5));
        });
    ui.horizontal_wrapped(|ui| {
        if ui.button("Save flow error CSV").clicked() {
            actions.push(Action::SaveGliderFlowError);
        }
        let fit = ui
            .button("Fit harmonics")
            .on_hover_text("The harmonic analysis of the series; then 'Use the fit as the bias'");
        landmarks.mark("fit_glider_flow_error", fit.rect);
        if fit.clicked() {
            actions.push(Action::FitGliderFlowError);
        }
        if ui.button("Use the mean as the bias").clicked() {
            actions.push(Action::UseGliderFlowErrorMean);
        }
        let compare = ui.button("Compare predictions at the fixes").on_hover_text(
            "The observed error at the glider's fixes after the run's start against the linear predictions from \
             the flow error: its mean in the run, the harmonic fit of the record before the start, the samples as a series",
        );
        landmarks.mark("compare_at_fixes", compare.rect);
        if compare.clicked() {
            actions.push(Action::CompareAtFixes);
        }
    });
    match model.fix_comparison() {
        Some(Ok(c)) => {
            ui.label(format!(
                "At {} fixes after the start ({} flow-error samples before it, {} in the run); the comparison assumes \
                 the glider steered to this goal:",
                c.fix_times_s.len(),
                c.samples_before_start,
                c.samples_in_window
            ));
            egui::Grid::new("fix_comparison").striped(true).show(ui, |ui| {
                ui.strong("prediction");
                ui.strong("RMS predicted − observed");
                ui.end_row();
                for p in &c.predictions {
                    let name = match p.name {
                        "window_mean" => "(a) mean flow error in the run",
                        "harmonic_forecast" => "(b) harmonic forecast from before",
                        _ => "(c) flow error dive by dive",
                    };
                    ui.label(name);
                    match (&p.error, p.rms_m) {
                        (Some(why), _) => ui.label(egui::RichText::new(why).small()),
                        (None, Some(rms)) => ui.label(format!("{rms:.0} m over {} fixes", p.fixes_used)),
                        (None, None) => ui.label("no fix before the virtual glider arrives"),
                    };
                    ui.end_row();
                }
            });
        }
        Some(Err(e)) => {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        None => {}
    }
}
