//! The "Files" section: open a scenario, a glider track or a flow-error
//! series (picker on the web, a path field on the desktop, or a drop on the
//! window); save the scenario, the series, the ensemble and a PNG; and what
//! an imported series or track says.

use crate::model::Model;
use crate::model::action::{Action, Actions};
use clpt_engine::estimation::track::BiasFit;

/// Draws the files section.
pub fn files_ui(
    ui: &mut egui::Ui,
    model: &Model,
    open_path: &mut String,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    ui.strong("Files");
    ui.label(
        egui::RichText::new(
            "Open a scenario (.json), a glider track or a flow-error series (.csv), an ocean-model file (.nc) or \
             glider files (NGDAC .nc, ERDDAP .csv, Slocum .dba, or Slocum .sbd/.tbd/.dbd/… and compressed .scd/.tcd/… \
             with their cache/*.cac) — or drop them on the window.",
        )
        .small(),
    );
    if cfg!(target_arch = "wasm32") {
        let open = ui.button("Open file…");
        if ui.clip_rect().contains_rect(open.rect) {
            landmarks.mark("open_file", open.rect);
        }
        if open.clicked() {
            actions.push(Action::PickFile);
        }
    } else {
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(open_path)
                    .hint_text("path to a file")
                    .desired_width(150.0),
            );
            let go =
                ui.button("Open").clicked() || (edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)));
            if go {
                actions.push(Action::OpenPath(open_path.clone()));
            }
        });
    }
    ui.horizontal_wrapped(|ui| {
        if ui.button("Save scenario").clicked() {
            actions.push(Action::SaveScenario);
        }
        if ui.button("Save series CSV").clicked() {
            actions.push(Action::SaveSeriesCsv);
        }
        if model.ensemble().is_some() && ui.button("Save ensemble CSV").clicked() {
            actions.push(Action::SaveEnsembleCsv);
        }
        let png = ui.button("Save PNG").on_hover_text("The whole window as an image");
        if ui.clip_rect().contains_rect(png.rect) {
            landmarks.mark("save_png", png.rect);
        }
        if png.clicked() {
            actions.push(Action::SavePng);
        }
    });
    if let Some(imported) = model.imported_fit() {
        let fit = &imported.fit;
        let names: Vec<&str> = fit.constituents.iter().map(|c| c.name.as_str()).collect();
        ui.label(format!(
            "{}: harmonic fit, constant term ({:.4}, {:.4}) m/s (fitted with {}: not the samples' mean), residual RMS {:.4} m/s",
            imported.name,
            fit.mean[0],
            fit.mean[1],
            if names.is_empty() { "no constituent".to_string() } else { names.join(", ") },
            fit.residual_rms_m_s
        ));
        for c in &fit.constituents {
            ui.label(format!(
                "  {}: major {:.4}, minor {:.4} m/s, inclination {:.1}°, phase {:.1}° (from t_s = 0, not Greenwich)",
                c.name, c.major, c.minor, c.inclination_deg, c.phase_deg
            ));
        }
        if ui
            .button("Use the fit as the bias")
            .on_hover_text("Phases referred to the series' t_s = 0")
            .clicked()
        {
            actions.push(Action::UseFitAsBias);
        }
    }
    // During a challenge the estimate would give the answer away: it is shown when revealed.
    let hidden = model.challenge().is_some_and(|c| !c.revealed);
    if let Some(why) = model.track().and_then(|t| t.comparison.not_this_run) {
        let offer = if why == clpt_engine::estimation::track::NotThisRun::GoalUnknown {
            "Drag the goal to where the glider was going, or type its latitude and longitude (below)."
        } else if model.glider().is_some() {
            "Start the run here (below, at a fix) puts the run on the glider."
        } else {
            "Move the start to where the glider was at the run's t = 0, or open a track whose t_s = 0 is the run's start."
        };
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!("The track's fixes are not this run's, so nothing is estimated from them: {why}. {offer}"),
        );
    }
    if let Some(c) = model.track().map(|t| &t.comparison).filter(|_| !hidden)
        && let Some(b) = c.bias
    {
        let how = bias_fit_text(c.bias_fit);
        ui.label(format!(
            "bias from the track: ({:.4}, {:.4}) m/s from {} fixes ({how})",
            b.bias_m_s.x, b.bias_m_s.y, b.fixes_used
        ));
    }
}

/// How a track's bias was fitted, in words: which fit, and for Gauss–Newton
/// whether it converged or where it stopped.
fn bias_fit_text(fit: BiasFit) -> String {
    match fit {
        BiasFit::Linear => {
            "the linear fit e = M f along this run; Gauss–Newton follows once the scenario stops changing".to_string()
        }
        BiasFit::GaussNewton {
            iterations,
            last_step_m_s,
            tolerance_m_s,
            converged: true,
        } => format!(
            "Gauss–Newton on the simulation from the linear fit, converged in {iterations} iteration{}{}",
            if iterations == 1 { "" } else { "s" },
            if tolerance_m_s > clpt_engine::estimation::track::TRACK_STEP_TOLERANCE_M_S {
                format!(
                    ": its last step, {last_step_m_s:.1e} m/s, is under {:.0} % of the fit's smaller standard deviation",
                    100.0 * clpt_engine::estimation::track::TRACK_STEP_SHARE_OF_SD
                )
            } else {
                " (its last step under 1e-9 m/s)".to_string()
            }
        ),
        // The bias is shown to 1e-4 m/s: a last step under half of that changes no digit shown.
        BiasFit::GaussNewton {
            iterations,
            last_step_m_s,
            converged: false,
            ..
        } if last_step_m_s < 5e-5 => format!(
            "Gauss–Newton on the simulation from the linear fit, stopped at its limit of {iterations} \
             iterations; its last step, {last_step_m_s:.1e} m/s, is below the digits shown"
        ),
        BiasFit::GaussNewton {
            iterations,
            last_step_m_s,
            converged: false,
            ..
        } => format!(
            "Gauss–Newton on the simulation from the linear fit, stopped at its limit of {iterations} \
             iterations with a last step of {last_step_m_s:.1e} m/s: the estimate has not settled"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fit_says_whether_gauss_newton_converged_and_where_it_stopped() {
        let gn = |iterations, last_step_m_s, tolerance_m_s, converged| {
            bias_fit_text(BiasFit::GaussNewton {
                iterations,
                last_step_m_s,
                tolerance_m_s,
                converged,
            })
        };
        assert!(gn(3, 1e-10, 1e-9, true).ends_with("converged in 3 iterations (its last step under 1e-9 m/s)"));
        assert!(gn(1, 1e-10, 1e-9, true).ends_with("converged in 1 iteration (its last step under 1e-9 m/s)"));
        let t = gn(12, 2.3e-5, 3e-5, true);
        assert!(
            t.ends_with("converged in 12 iterations: its last step, 2.3e-5 m/s, is under 1 % of the fit's smaller standard deviation"),
            "{t}"
        );
        let t = gn(20, 3.1e-7, 1e-9, false);
        assert!(
            t.ends_with("limit of 20 iterations; its last step, 3.1e-7 m/s, is below the digits shown"),
            "{t}"
        );
        let t = gn(20, 2e-4, 1e-9, false);
        assert!(
            t.ends_with("with a last step of 2.0e-4 m/s: the estimate has not settled"),
            "{t}"
        );
    }
}
