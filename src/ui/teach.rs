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
            ui.label(if model.prepared().surfacings.is_none() {
                "Green is the first-order (linearized) prediction of that error, ė = DV(z) e + f, integrated along the \
             virtual path; the gap to the orange curve is second order in f, so it grows with the bias (and near the \
             goal, where the controller's steering changes fast)."
            } else {
                "Green is the first-order (linearized) prediction of that error: the simulation's derivative in f along \
             the virtual path, with each held heading's change (from the fix, and from the dive's current when the \
             glider steers with it). The gap to the orange curve is second order in f, so it grows with the bias."
            });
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
                    let now = format!(
                        "Now: α = {}, β = {} m/s (the virtual glider's speed toward the goal), r₀ = {:.2} km.",
                        fmt_value(cf.alpha),
                        fmt_value(cf.beta_m_s),
                        cf.r0_m / 1000.0,
                    );
                    ui.label(format!("{now} {}", horizon_sentence(model, &cf)));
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
                 the arrival circle.",
                );
                ui.label(switch_order(model.run(), model.prepared().surfacings.is_some()));
            }
            if !run.fixes.is_empty() {
                ui.label(
                    "Sampled control: the glider surfaces for a GPS fix, gets a new heading and holds it underwater. \
                 The dots are what a glider team actually observes.",
                );
            }
        });
}

/// Which glider turned first on the transect, and when, from the run.
fn switch_order(run: &clpt_engine::Run, sampled: bool) -> String {
    let h = |t: &f64| t / 3600.0;
    match (run.switches_virtual_s.first(), run.switches_real_s.first()) {
        (Some(v), Some(r)) if v == r => format!(
            "Here both gliders turn at the same {}, at {:.3} h, and the linearization turns with them.",
            if sampled { "surfacing" } else { "time" },
            h(v)
        ),
        (Some(v), Some(r)) => {
            let (first, t1, second, t2) = if r < v {
                ("real", h(r), "virtual", h(v))
            } else {
                ("virtual", h(v), "real", h(r))
            };
            let after = if sampled {
                // A surfacing's switch is a yes or no: its derivative in f is zero, the jump is not small.
                "after both, the linearization (which follows the virtual glider's switches) is off by the \
                 distance covered between those surfacings"
            } else {
                "after both, the gap is again second order in f"
            };
            format!(
                "Here the {first} glider turns first, at {t1:.3} h, and the {second} one at {t2:.3} h: between the two \
                 they head for different ends, so the curves disagree there by design; {after}."
            )
        }
        (Some(v), None) => format!(
            "Here the virtual glider turns at {:.2} h and the real one not in this run, so from then on the curves \
             disagree by design.",
            h(v)
        ),
        (None, Some(r)) => format!(
            "Here the real glider turns at {:.2} h and the virtual one not in this run, so from then on the curves \
             disagree by design.",
            h(r)
        ),
        (None, None) => "Neither glider reaches its first end in this run.".to_string(),
    }
}

/// Where the closed form's curve ends, from the run: the virtual glider's
/// arrival on its circle, `(r₀ − r_a)/β`, before the formula's own horizon `r₀/β`.
fn horizon_sentence(model: &Model, cf: &clpt_engine::ClosedForm) -> String {
    let Some(horizon_s) = cf.horizon_s() else {
        return "β ≤ 0: the virtual glider makes no headway toward the goal, so the formula holds for the whole run."
            .to_string();
    };
    let r_a = model.prepared().arrival_radius_m;
    let reach_h = (cf.r0_m - r_a).max(0.0) / cf.beta_m_s / 3600.0;
    let run = model.run();
    // On a transect the virtual glider turns on its circle instead of holding station.
    let reached = match (run.arrival_virtual_s, run.switches_virtual_s.first()) {
        (Some(t), _) => Some((t, "holds station there")),
        (None, Some(&t)) => Some((t, "turns for the transect's other end")),
        (None, None) => None,
    };
    match reached {
        Some((t, then)) => format!(
            "The virtual glider reaches its {r_a:.0} m arrival circle at {:.2} h ((r₀ − r_a)/β = {reach_h:.2} h) and \
             {then}, so the curve ends then; the formula itself would run to ρ = 0 at r₀/β = {:.2} h.",
            t / 3600.0,
            horizon_s / 3600.0
        ),
        None => format!(
            "The virtual glider does not reach its {r_a:.0} m arrival circle in this run ((r₀ − r_a)/β = \
             {reach_h:.2} h; ρ = 0 at r₀/β = {:.2} h).",
            horizon_s / 3600.0
        ),
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::action::Action;
    use clpt_engine::presets::PresetId;

    fn model(id: PresetId) -> Model {
        let mut m = Model::new();
        let _ = m.apply(Action::LoadPreset(id));
        m
    }

    #[test]
    fn the_transect_text_names_the_glider_that_turns_first() {
        let m = model(PresetId::Transect);
        let run = m.run();
        let (v, r) = (run.switches_virtual_s[0], run.switches_real_s[0]);
        let text = switch_order(run, false);
        let (first, t1, t2) = if r < v { ("real", r, v) } else { ("virtual", v, r) };
        assert!(
            text.starts_with(&format!("Here the {first} glider turns first, at {:.3} h", t1 / 3600.0)),
            "{text}"
        );
        assert!(text.contains(&format!("at {:.3} h: between", t2 / 3600.0)), "{text}");
        assert!(
            text.ends_with("after both, the gap is again second order in f."),
            "{text}"
        );
        // Sampled: the gliders turn at surfacings, and at different ones the linearization cannot follow.
        let mut sampled = m.scenario().clone();
        sampled.surfacing_period_s = Some(2.0 * 3600.0);
        let run = clpt_engine::simulation::simulate::simulate(&sampled).expect("runs");
        let text = switch_order(&run, true);
        if run.switches_virtual_s[0] == run.switches_real_s[0] {
            assert!(
                text.starts_with("Here both gliders turn at the same surfacing"),
                "{text}"
            );
        } else {
            assert!(text.contains("distance covered between those surfacings"), "{text}");
        }
    }

    #[test]
    fn the_horizon_text_ends_the_curve_at_the_virtual_arrival() {
        for id in [PresetId::Simulation1, PresetId::Transect] {
            let m = model(id);
            let cf = m.run().closed_form.expect("constant flow and bias, continuous control");
            let text = horizon_sentence(&m, &cf);
            let reached = m
                .run()
                .arrival_virtual_s
                .or(m.run().switches_virtual_s.first().copied())
                .unwrap();
            assert!(
                text.contains(&format!("circle at {:.2} h", reached / 3600.0)),
                "{id:?}: {text}"
            );
            // The run's arrival is the straight-line (r₀ − r_a)/β to within a step.
            let r_a = m.prepared().arrival_radius_m;
            let reach_s = (cf.r0_m - r_a) / cf.beta_m_s;
            assert!(
                (reached - reach_s).abs() <= m.scenario().dt_s,
                "{id:?}: {reached} vs {reach_s}"
            );
            // And the curve of the closed form ends there.
            let k_last = m.run().err_analytic_m.iter().rposition(|e| e.is_some()).unwrap();
            assert!(m.run().times_s[k_last] <= reached, "{id:?}");
        }
    }
}
