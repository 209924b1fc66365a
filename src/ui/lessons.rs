//! The lessons section (the open lesson's text with today's values, its task
//! and whether it is solved, Previous/Next, the list) and the "find the bias"
//! challenge (seed, range, score, reveal). The same lesson card is shown over
//! the map in presentation mode.

use super::fields::parse_in_range;
use crate::model::Model;
use crate::model::action::{Action, Actions};
use crate::state::lessons::{CHALLENGE_BIAS, fill};

/// What the lessons section remembers between frames.
pub struct LessonsView {
    /// The challenge's seed as typed.
    pub seed: String,
    /// The challenge's largest |f| as typed, m/s.
    pub max_bias: String,
    /// Why the typed challenge was refused.
    pub refused: Option<String>,
}

impl Default for LessonsView {
    fn default() -> Self {
        Self {
            seed: "1".into(),
            max_bias: "0.1".into(),
            refused: None,
        }
    }
}

/// The open lesson: title, text, task and its state, Previous/Next.
pub fn lesson_card_ui(ui: &mut egui::Ui, model: &Model, landmarks: &mut super::Landmarks, actions: &mut Actions) {
    let Some((i, lesson)) = model.current_lesson() else {
        return;
    };
    let n = model.lessons().lessons.len();
    ui.strong(format!("Lesson {} of {n}: {}", i + 1, lesson.title));
    match model.lesson_status() {
        Some(status) => {
            for p in &lesson.text {
                ui.label(fill(p, model));
            }
            ui.label(egui::RichText::new(format!("Task: {}", lesson.task.describe())).strong());
            let solved_before = model.lesson_progress().solved.contains(&lesson.id);
            let task = if status.solved {
                ui.colored_label(
                    egui::Color32::from_rgb(0x2e, 0x9d, 0x4f),
                    format!("Solved ({})", status.now),
                )
            } else if solved_before {
                ui.label(format!("solved before; {}", status.now))
            } else {
                ui.label(format!("not yet: {}", status.now))
            };
            landmarks.mark("lesson_task", task.rect);
        }
        None => {
            ui.horizontal(|ui| {
                ui.add(egui::Spinner::new());
                ui.label(format!(
                    "This lesson needs the ocean-model file {}; it opens when the file arrives.",
                    model.waiting_for().join(", ")
                ));
            });
        }
    }
    ui.horizontal(|ui| {
        if ui.add_enabled(i > 0, egui::Button::new("Previous")).clicked() {
            actions.push(Action::StepLesson(-1));
        }
        let next = ui.add_enabled(i + 1 < n, egui::Button::new("Next"));
        landmarks.mark("lesson_next", next.rect);
        if next.clicked() {
            actions.push(Action::StepLesson(1));
        }
        if ui
            .button("Close")
            .on_hover_text("Leave the lesson; its scenario stays")
            .clicked()
        {
            actions.push(Action::CloseLesson);
        }
    });
}

/// Draws the lessons section and the challenge.
pub fn lessons_ui(
    ui: &mut egui::Ui,
    model: &Model,
    view: &mut LessonsView,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    let progress = model.lesson_progress();
    let book = model.lessons();
    egui::CollapsingHeader::new(format!(
        "Lessons ({} of {} solved)",
        progress.solved.len(),
        book.lessons.len()
    ))
    .default_open(progress.current.is_some())
    .show(ui, |ui| {
        if model.current_lesson().is_some() {
            lesson_card_ui(ui, model, landmarks, actions);
            ui.separator();
        }
        for (i, l) in book.lessons.iter().enumerate() {
            let mark = if progress.solved.contains(&l.id) {
                " (solved)"
            } else {
                ""
            };
            let open = progress.current.as_deref() == Some(l.id.as_str());
            let r = ui.selectable_label(open, format!("{}. {}{mark}", i + 1, l.title));
            if i == 0 {
                landmarks.mark("lesson_first", r.rect);
            }
            if r.on_hover_text(format!("link: #lesson/{}", l.id)).clicked() {
                actions.push(Action::OpenLesson(l.id.clone()));
            }
        }
        ui.label(
            egui::RichText::new("A teacher's own lessons: open a JSON file of the same form as assets/lessons.json.")
                .small(),
        );
    });
    egui::CollapsingHeader::new("Find the bias (challenge)")
        .default_open(model.challenge().is_some())
        .show(ui, |ui| challenge_ui(ui, model, view, actions));
}

fn challenge_ui(ui: &mut egui::Ui, model: &Model, view: &mut LessonsView, actions: &mut Actions) {
    let Some(c) = model.challenge() else {
        ui.label(
            "The app hides a constant bias f, drawn from the seed, and shows the real glider's fixes in it as they \
             arrive, one an hour (GPS noise 20 m per axis). Drag f on the compass until the predicted real track \
             passes through the fixes.",
        );
        ui.horizontal(|ui| {
            let seed = ui.label("seed");
            ui.add(egui::TextEdit::singleline(&mut view.seed).desired_width(80.0))
                .labelled_by(seed.id);
            let max = ui.label("|f| up to (m/s)");
            ui.add(egui::TextEdit::singleline(&mut view.max_bias).desired_width(50.0))
                .labelled_by(max.id);
        });
        if ui
            .button("Start the challenge")
            .on_hover_text("The same seed gives the same hidden bias and fixes on every machine")
            .clicked()
        {
            let seed = view.seed.trim().parse::<u64>().map_err(|_| {
                format!(
                    "seed: a whole number from 0 to {}, got '{}'",
                    u64::MAX,
                    view.seed.trim()
                )
            });
            let max = parse_in_range(&view.max_bias, "|f| up to", &CHALLENGE_BIAS);
            match (seed, max) {
                (Ok(seed), Ok(max_bias_m_s)) => {
                    view.refused = None;
                    actions.push(Action::StartChallenge { seed, max_bias_m_s });
                }
                (Err(e), _) | (_, Err(e)) => view.refused = Some(e),
            }
        }
        if let Some(e) = &view.refused {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        return;
    };
    ui.label(format!(
        "Challenge {}: hidden |f| ≤ {} m/s, {} fixes.",
        c.seed,
        c.max_bias_m_s,
        c.fixes.len()
    ));
    let shown = model.fixes_shown();
    if c.revealed || shown == c.fixes.len() {
        ui.label(format!("All {} fixes are in.", c.fixes.len()));
    } else if let Some(next) = c.fixes.get(shown) {
        ui.label(format!(
            "{shown} of {} fixes have arrived; the next at {:.1} h (press Play or drag the time cursor).",
            c.fixes.len(),
            next.t_s / 3600.0
        ));
    }
    let guess = model.prepared().bias.velocity(model.run().virtual_m[0], 0.0);
    ui.label(format!("Your f: ({:.3}, {:.3}) m/s", guess.x, guess.y));
    if let Some(rms) = model.challenge_rms_m() {
        ui.strong(format!(
            "Score: RMS distance to the {shown} fixes in {rms:.0} m (the GPS noise alone, 20 m per axis, gives about 28 m)"
        ));
    }
    if c.revealed {
        ui.label(format!(
            "The hidden f: ({:.3}, {:.3}) m/s",
            c.truth_m_s.x, c.truth_m_s.y
        ));
        if let Some(est) = model.track().and_then(|t| t.comparison.bias) {
            ui.label(format!(
                "Least squares from the fixes (linearized, e = M f): ({:.3}, {:.3}) m/s",
                est.bias_m_s.x, est.bias_m_s.y
            ));
        }
        let miss = (guess - c.truth_m_s).norm();
        ui.label(format!("Your f is {miss:.3} m/s from the hidden one."));
    }
    ui.horizontal(|ui| {
        if !c.revealed && ui.button("Reveal").clicked() {
            actions.push(Action::RevealChallenge);
        }
        if ui.button("End the challenge").clicked() {
            actions.push(Action::EndChallenge);
        }
    });
}
