//! "What the engine computed": arrivals or goal switches, the final error,
//! infeasible spans, and the closed form's constants.

use super::units::{fmt_value, hours, hours_text};
use crate::model::Model;

/// Draws the summary of the run.
pub fn summary_ui(ui: &mut egui::Ui, model: &Model) {
    let (s, run) = (model.scenario(), model.run());
    ui.strong("What the engine computed");
    if s.transect_end.is_some() {
        let list = |v: &[f64]| {
            if v.is_empty() {
                "none within the run".to_string()
            } else {
                v.iter()
                    .map(|&t| format!("{:.2}", hours(t)))
                    .collect::<Vec<_>>()
                    .join(", ")
                    + " h"
            }
        };
        ui.label(format!("virtual goal switches: {}", list(&run.switches_virtual_s)));
        ui.label(format!("real goal switches: {}", list(&run.switches_real_s)));
    } else {
        ui.label(format!("virtual arrival: {}", hours_text(run.arrival_virtual_s)));
        ui.label(format!("real arrival: {}", hours_text(run.arrival_real_s)));
    }
    let last = run.len() - 1;
    ui.label(format!("final |x − z|: {:.0} m", run.err_obs(last).norm()));
    let infeasible = run.infeasible_virtual.iter().filter(|&&b| b).count();
    if infeasible > 0 {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "cross flow exceeds the speed for {:.1} h (controller at full speed against it)",
                hours(infeasible as f64 * s.dt_s)
            ),
        );
    }
    let no_headway = run.no_headway_virtual.iter().filter(|&&b| b).count();
    if no_headway > 0 {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "the virtual glider loses ground for {:.1} h: it cancels the cross flow but β = F_M·T + w ≤ 0",
                hours(no_headway as f64 * s.dt_s)
            ),
        );
    }
    for (who, stranding) in [("virtual", run.stranded_virtual), ("real", run.stranded_real)] {
        if let Some(st) = stranding {
            let place = s.origin.map_or(String::new(), |o| {
                let (lat, lon) = o.lat_lon_from_local(st.position_m);
                format!(" at {}", super::units::fmt_lat_lon(lat, lon))
            });
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!(
                    "the {who} glider stranded on the coast at t = {:.2} h{place}",
                    hours(st.t_s)
                ),
            );
        }
    }
    match run.closed_form {
        Some(cf) => {
            ui.label(format!("α = {}", fmt_value(cf.alpha)));
            ui.label(format!("β = {} m/s", fmt_value(cf.beta_m_s)));
            ui.label(format!("r₀ = {:.2} km", cf.r0_m / 1000.0));
            ui.label(format!("horizon r₀/β = {}", hours_text(cf.horizon_s())));
        }
        None => {
            ui.label("closed form: not applicable (needs constant F_M and f, and |F_M·N| < s)");
        }
    }
}
