//! What survives a reload: the scenario, where it came from, the time cursor,
//! the theme, the lessons solved and a challenge being played, as versioned JSON. `platform` stores the text
//! (`localStorage` on the web, a file on the desktop); this module only turns
//! the model into text and back, so restoring can be tested with any text.

use crate::model::{Model, Source};
use clpt_engine::Scenario;
use clpt_engine::presets::PresetId;

/// Schema version of the stored state.
pub const STATE_VERSION: u64 = 1;

/// The stored form (schema [`STATE_VERSION`]).
#[derive(serde::Serialize, serde::Deserialize)]
struct StoredState {
    version: u64,
    scenario: Scenario,
    /// The source: a preset's kebab-case name, or `link`, a file name, `restored`.
    preset: String,
    time_s: f64,
    dark_mode: bool,
    /// The lesson open and those solved (absent in states saved before lessons existed).
    #[serde(default)]
    lessons: crate::state::lessons::LessonProgress,
    /// The challenge being played: made again from these on restore.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    challenge: Option<StoredChallenge>,
}

/// A challenge as stored: not its hidden bias, but what makes it again.
#[derive(serde::Serialize, serde::Deserialize)]
struct StoredChallenge {
    seed: u64,
    max_bias_m_s: f64,
    revealed: bool,
    scenario: Scenario,
}

/// The state of `model` (and the theme) as stored text.
pub fn to_text(model: &Model, dark_mode: bool) -> Option<String> {
    serde_json::to_string(&StoredState {
        version: STATE_VERSION,
        scenario: model.scenario().clone(),
        preset: model.source().stored_name(),
        time_s: model.clock().time_s,
        dark_mode,
        lessons: model.lesson_progress().clone(),
        challenge: model.challenge().map(|c| StoredChallenge {
            seed: c.seed,
            max_bias_m_s: c.max_bias_m_s,
            revealed: c.revealed,
            scenario: c.scenario.clone(),
        }),
    })
    .ok()
}

/// What restoring stored text did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Restore {
    /// The stored scenario is shown; the stored theme is dark (`true`) or light.
    Restored {
        /// The stored theme.
        dark_mode: bool,
    },
    /// The text was unreadable, of another schema, or its scenario was refused:
    /// the model is unchanged and its notice says why.
    Ignored,
}

impl Model {
    /// Takes the lesson progress of stored `text` after a link was opened
    /// (a link wins over the stored scenario, not over what a student
    /// solved): the solved lessons always, the open lesson when the stored
    /// state was showing it with the scenario now shown. Unreadable text is ignored.
    pub fn merge_lesson_progress(&mut self, text: &str) {
        #[derive(serde::Deserialize)]
        struct Partial {
            #[serde(default)]
            lessons: crate::state::lessons::LessonProgress,
            scenario: Option<serde_json::Value>,
        }
        let Ok(stored) = serde_json::from_str::<Partial>(text) else {
            return;
        };
        for id in stored.lessons.solved {
            if self.teaching.lessons.position(&id).is_some() && !self.teaching.progress.solved.contains(&id) {
                self.teaching.progress.solved.push(id);
            }
        }
        let same_scenario = stored
            .scenario
            .and_then(|v| serde_json::from_value::<Scenario>(v).ok())
            .is_some_and(|s| &s == self.scenario());
        if self.teaching.progress.current.is_none() && same_scenario {
            self.teaching.progress.current = stored
                .lessons
                .current
                .filter(|id| self.teaching.lessons.position(id).is_some());
        }
    }

    /// Restores stored state from `text`. Unreadable text, another schema and a
    /// refused scenario leave the model as it was, with a notice.
    pub fn restore(&mut self, text: &str) -> Restore {
        #[derive(serde::Deserialize)]
        struct Versioned {
            version: u64,
        }
        let version = serde_json::from_str::<Versioned>(text).map(|v| v.version);
        let state = match version {
            Ok(STATE_VERSION) => serde_json::from_str::<StoredState>(text).map_err(|_| None),
            Ok(other) => Err(Some(other)),
            Err(_) => Err(None),
        };
        let outcome = match state {
            Ok(st) => {
                let lesson = st.preset.strip_prefix("lesson/").and_then(|id| {
                    self.teaching
                        .lessons
                        .position(id)
                        .map(|i| self.teaching.lessons.lessons[i].clone())
                });
                let source = match (PresetId::from_name(&st.preset), &lesson) {
                    (Ok(id), _) => Source::Preset(id),
                    (_, Some(l)) => Source::Lesson { id: l.id.clone() },
                    _ => Source::Restored,
                };
                let source_scenario = match (&source, lesson) {
                    (Source::Preset(id), _) => id.scenario(),
                    (_, Some(l)) => l.scenario,
                    _ => st.scenario.clone(),
                };
                // Lessons no longer in the book are forgotten.
                let mut progress = st.lessons;
                progress
                    .solved
                    .retain(|id| self.teaching.lessons.position(id).is_some());
                progress.current = progress
                    .current
                    .filter(|id| self.teaching.lessons.position(id).is_some());
                if self.load_or_wait(source.clone(), st.scenario) {
                    self.restored(source, source_scenario, st.time_s);
                    self.teaching.progress = progress;
                    if let Some(c) = st.challenge {
                        self.resume_challenge(&c.scenario, c.seed, c.max_bias_m_s, c.revealed);
                    }
                    return Restore::Restored {
                        dark_mode: st.dark_mode,
                    };
                }
                self.messages.error = None;
                "The saved scenario was refused; the defaults are shown.".to_string()
            }
            Err(Some(other)) => {
                format!("Saved state of schema {other} ignored (this version uses {STATE_VERSION}).")
            }
            Err(None) => "The saved state could not be read; the defaults are shown.".to_string(),
        };
        self.messages.notice = Some(outcome);
        self.mark_saved();
        Restore::Ignored
    }
}
