//! "What you are seeing": the model in a few sentences, eq. 27 with the live
//! values, and what changes when the user drags — written for a student,
//! correct for a scientist.

use super::units::fmt_value;
use crate::model::Model;

/// Draws the teaching panel (inside a collapsing header).
pub fn teach_ui(ui: &mut egui::Ui, model: &Model) {
    egui::CollapsingHeader::new("What you are seeing")
        .default_open(false)
        .show(ui, |ui| {
            ui.label(
                "A glider swims at a constant speed s through the water and steers toward the goal. \
             It trusts an ocean model: it points its nose so that the model's cross-current F_M·N is cancelled, \
             and uses the rest of its speed to go toward the goal.",
            );
            ui.label(
                "The blue virtual glider lives in the model ocean F_M. The orange real glider uses the same rule, \
             but the real ocean also has the bias f that the model misses. Their separation e = x − z is the \
             prediction error: how wrong a plan made with the model would be.",
            );
            ui.label(
                "Green is the first-order (linearized) prediction of that error, ė = DV(z) e + f, integrated along the \
             virtual path; the gap to the orange curve is second order in f, so it grows with the bias (and near the \
             goal, where the controller's steering changes fast).",
            );
            ui.label(linearization_gap(model));
            ui.separator();
            let run = model.run();
            match run.closed_form {
                Some(cf) => {
                    ui.strong("Constant flow and bias: the closed form (eq. 27)");
                    ui.monospace("α = F_M·N / √(s² − (F_M·N)²)");
                    ui.monospace("β = F_M·T + √(s² − (F_M·N)²)");
                    ui.monospace("A = (T F_M^T − α T F_M^T J + β I) P");
                    ui.monospace("e(t) = [t (I − A/β) − (ρ ln(ρ/r₀) / β²) A] f,  ρ = r₀ − β t");
                    ui.label(format!(
                        "Now: α = {}, β = {} m/s (the virtual glider's speed toward the goal), r₀ = {:.2} km, \
                     so the formula holds until r₀/β = {:.2} h.",
                        fmt_value(cf.alpha),
                        fmt_value(cf.beta_m_s),
                        cf.r0_m / 1000.0,
                        cf.horizon_s().map_or(f64::INFINITY, |h| h / 3600.0)
                    ));
                    ui.monospace(format!(
                        "A = [[{}, {}], [{}, {}]] m/s",
                        fmt_value(cf.a[(0, 0)]),
                        fmt_value(cf.a[(0, 1)]),
                        fmt_value(cf.a[(1, 0)]),
                        fmt_value(cf.a[(1, 1)])
                    ));
                    ui.label(
                        "Along the track, e·T = t f_T − (F_M·N + α F_M·T) f_N (t/β + ρ ln(ρ/r₀)/β²): the along-track \
                     bias accumulates linearly, and the cross-track bias feeds in through the controller. Across the \
                     track the controller steers back: e·N = −(ρ ln(ρ/r₀)/β) f_N first grows, then returns to zero at \
                     the goal.",
                    );
                    if let Some(text) = along_track_terms(model, &cf) {
                        ui.label(text);
                    }
                }
                None => {
                    ui.label(
                    "The closed form needs a constant F_M and f, continuous control, and a cross flow the glider can \
                     cancel (|F_M·N| < s). Here the linearized error is integrated numerically instead.",
                );
                }
            }
            ui.separator();
            ui.label(
            "Drag the goal or the start: the straight virtual path, β and the horizon change at once. Drag the tips \
             in the compass to change F_M (blue) or f (orange). When the cross flow exceeds the speed the controller \
             cannot cancel it and the glider is carried off course (flagged in the summary).",
        );
            if model.scenario().transect_end.is_some() {
                ui.label(
                    "Transect: on arrival each glider turns to the other end. The closed form covers the first leg \
                 only. A glider that is behind the virtual one arrives later, so for a while the two head in opposite \
                 directions. The linearized error accounts for that to first order by a jump at each virtual switch \
                 (the dashed lines): e_after = S e_before with S = I + (V_new − V_old) n^T / (n·V_old), where \
                 V_old and V_new are the velocities toward the old and the new goal and n is the outward normal of \
                 the arrival circle. Between the two switches the real glider has not turned yet, so the curves \
                 disagree there by design; after both, the gap is again second order in f.",
                );
            }
            if !run.fixes.is_empty() {
                ui.label(
                    "Sampled control: the glider surfaces for a GPS fix, gets a new heading and holds it underwater. \
                 The dots are what a glider team actually observes.",
                );
            }
        });
}

/// The two terms of e·T at the time cursor, with their sizes, while the
/// closed form applies.
fn along_track_terms(model: &Model, cf: &clpt_engine::ClosedForm) -> Option<String> {
    let f = model.prepared().bias.as_constant()?;
    let t_s = model.clock().time_s;
    let (e_t, _) = cf.error_components(t_s, f)?;
    let linear = t_s * f.dot(&cf.t);
    let coupling = e_t - linear;
    let share = if linear != 0.0 {
        format!(" ({:.0} % of |t f_T|)", 100.0 * coupling.abs() / linear.abs())
    } else {
        String::new()
    };
    Some(format!(
        "Now, at t = {:.2} h: t f_T = {linear:.0} m and the cross-track term = {coupling:.0} m{share}, so e·T = {e_t:.0} m.",
        t_s / 3600.0
    ))
}

/// How far the linearized error is from the observed one at the time cursor, in metres and
/// as a share of the observed error.
fn linearization_gap(model: &Model) -> String {
    let run = model.run();
    let k = model.sample_now();
    let t_h = run.times_s[k] / 3600.0;
    let observed = run.err_obs(k);
    match run.err_lin_m[k] {
        Some(lin) => {
            let gap_m = (lin - observed).norm();
            let share = if observed.norm() > 1e-9 {
                format!(
                    ", {:.1} % of |e| = {:.0} m",
                    100.0 * gap_m / observed.norm(),
                    observed.norm()
                )
            } else {
                String::new()
            };
            format!("At t = {t_h:.2} h the green and the orange error differ by {gap_m:.0} m{share}.")
        }
        None => format!(
            "At t = {t_h:.2} h there is no linearized error: it ends when the virtual glider arrives or a glider strands."
        ),
    }
}
