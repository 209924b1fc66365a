//! The lessons in the model: the book, the open lesson and what is solved,
//! the challenge; tasks and texts are judged on [`Shown`] values.

use super::Model;
use crate::state::lessons::{Challenge, Lesson, LessonBook, LessonProgress, Shown, TaskStatus};
use clpt_engine::Vec2;

impl Model {
    /// The lessons (built in, or from a lessons file the user opened).
    pub fn lessons(&self) -> &LessonBook {
        &self.teaching.lessons
    }

    /// Which lesson is open and which are solved.
    pub fn lesson_progress(&self) -> &LessonProgress {
        &self.teaching.progress
    }

    /// The open lesson and its index.
    pub fn current_lesson(&self) -> Option<(usize, &Lesson)> {
        let id = self.teaching.progress.current.as_deref()?;
        let i = self.teaching.lessons.position(id)?;
        Some((i, &self.teaching.lessons.lessons[i]))
    }

    /// The open lesson's task now.
    pub fn lesson_status(&self) -> Option<TaskStatus> {
        if self.lesson_waiting() {
            return None;
        }
        self.current_lesson().map(|(_, l)| l.task.status(&self.shown()))
    }

    /// The challenge being played, if one is.
    pub fn challenge(&self) -> Option<&Challenge> {
        self.teaching.challenge.as_ref()
    }

    /// How many of the track's fixes are shown: while a challenge is not
    /// revealed, the fixes that have arrived by the time cursor (they arrive
    /// as the run plays); otherwise all of them.
    pub fn fixes_shown(&self) -> usize {
        let Some(track) = self.track() else { return 0 };
        let fixes = &track.comparison.fixes;
        match &self.teaching.challenge {
            Some(c) if !c.revealed => {
                let now_s = self.clock.time_s + 1e-6;
                fixes.iter().filter(|f| f.t_s <= now_s).count()
            }
            _ => fixes.len(),
        }
    }

    /// The challenge's score: the RMS distance between the real glider
    /// predicted with the student's f and the fixes that have arrived, m
    /// (`None` before the first fix).
    pub fn challenge_rms_m(&self) -> Option<f64> {
        self.teaching.challenge.as_ref()?;
        let shown = self.fixes_shown();
        let cmp = &self.track()?.comparison;
        let run = self.run();
        let (pred, obs): (Vec<Vec2>, Vec<Vec2>) = cmp.fixes[..shown]
            .iter()
            .map(|f| (run.real_m[f.index], f.position_m))
            .unzip();
        clpt_engine::estimation::estimate::rms_difference(&pred, &obs)
    }

    /// Opens the lesson `id`: its scenario, the cursor at 0, the challenge
    /// ended. A lesson whose scenario needs a model file waits for it (a
    /// sample file is fetched by the app, [`Model::take_sample_requests`]).
    pub(crate) fn open_lesson(&mut self, id: &str) -> bool {
        let Some(i) = self.teaching.lessons.position(id) else {
            let ids: Vec<&str> = self.teaching.lessons.lessons.iter().map(|l| l.id.as_str()).collect();
            self.messages.error = Some(format!("no lesson '{id}'; the lessons are {}", ids.join(", ")));
            return false;
        };
        let lesson = self.teaching.lessons.lessons[i].clone();
        if self.teaching.challenge.take().is_some() {
            self.clear_track();
        }
        let source = crate::model::Source::Lesson { id: lesson.id.clone() };
        if !self.load_or_wait(source, lesson.scenario) && !self.lesson_waiting_for(&lesson.id) {
            return false;
        }
        self.teaching.progress.current = Some(lesson.id);
        self.mark_changed();
        true
    }

    fn lesson_waiting_for(&self, id: &str) -> bool {
        matches!(&self.doc.pending, Some((crate::model::Source::Lesson { id: p }, _)) if p == id)
    }

    /// Whether the open lesson's scenario is waiting for a model file (its
    /// text and task then wait too).
    pub fn lesson_waiting(&self) -> bool {
        self.teaching
            .progress
            .current
            .as_deref()
            .is_some_and(|id| self.lesson_waiting_for(id))
    }

    /// Opens the lesson `delta` places from the open one (the first when none is open).
    pub(crate) fn step_lesson(&mut self, delta: isize) -> bool {
        let n = self.teaching.lessons.lessons.len() as isize;
        let next = match self.current_lesson() {
            Some((i, _)) => (i as isize + delta).clamp(0, n - 1),
            None => 0,
        };
        let id = self.teaching.lessons.lessons[next as usize].id.clone();
        self.open_lesson(&id)
    }

    /// Closes the lesson (its scenario stays).
    pub(crate) fn close_lesson(&mut self) {
        self.teaching.progress.current = None;
        self.mark_changed();
    }

    /// Replaces the lessons by a lessons file's and opens its first.
    pub(crate) fn set_lessons(&mut self, book: LessonBook) -> bool {
        let first = book.lessons[0].id.clone();
        self.teaching.lessons = std::sync::Arc::new(book);
        self.teaching.progress = LessonProgress::default();
        self.open_lesson(&first)
    }

    /// Records the open lesson as solved when its task holds (after every action).
    pub(crate) fn check_lesson(&mut self) {
        let Some((_, lesson)) = self.current_lesson().filter(|_| !self.lesson_waiting()) else {
            return;
        };
        let (id, title) = (lesson.id.clone(), lesson.title.clone());
        if self.teaching.progress.solved.contains(&id) || !lesson.task.status(&self.shown()).solved {
            return;
        }
        self.teaching.progress.solved.push(id);
        self.messages.notice = Some(format!("Solved: {title}."));
        self.mark_changed();
    }

    /// Starts the challenge of `seed` on the current scenario: the bias is
    /// hidden, the student's guess starts at zero, the fixes are the track
    /// and arrive as the run plays from t = 0.
    pub(crate) fn start_challenge(&mut self, seed: u64, max_bias_m_s: f64) -> bool {
        let mut s = self.scenario().clone();
        s.bias = clpt_engine::Bias::Constant { velocity: [0.0, 0.0] };
        s.surfacing_period_s = None;
        s.gps_noise_m = 0.0;
        let challenge = match Challenge::new(&s, seed, max_bias_m_s) {
            Ok(c) => c,
            Err(e) => {
                self.messages.error = Some(e);
                return false;
            }
        };
        if !self.set_scenario(s) {
            return false;
        }
        self.set_track(challenge.fixes.clone());
        self.messages.notice = Some(format!(
            "Challenge {seed}: the ocean has a hidden constant bias (|f| ≤ {max_bias_m_s} m/s). The real glider's \
             fixes arrive once an hour as the run plays; drag f on the compass until the orange track passes \
             through them."
        ));
        self.teaching.challenge = Some(challenge);
        self.clock.time_s = 0.0;
        self.clock.playing = true;
        true
    }

    /// Makes the challenge of a stored state again (the same seed, range and
    /// scenario give the same hidden bias and fixes); the scenario shown
    /// keeps the student's guess.
    pub(crate) fn resume_challenge(
        &mut self,
        scenario: &clpt_engine::Scenario,
        seed: u64,
        max_bias_m_s: f64,
        revealed: bool,
    ) {
        match Challenge::new(scenario, seed, max_bias_m_s) {
            Ok(mut c) => {
                c.revealed = revealed;
                self.set_track(c.fixes.clone());
                self.teaching.challenge = Some(c);
            }
            Err(e) => self.messages.notice = Some(format!("The saved challenge could not be made again: {e}")),
        }
    }

    /// Shows the hidden bias (and the least-squares estimate from the fixes beside it).
    pub(crate) fn reveal_challenge(&mut self) {
        if let Some(c) = &mut self.teaching.challenge {
            c.revealed = true;
            self.mark_changed();
        }
    }

    /// Ends the challenge and drops its fixes.
    pub(crate) fn end_challenge(&mut self) {
        if self.teaching.challenge.take().is_some() {
            self.clear_track();
            self.mark_changed();
        }
    }
}

impl<'a> From<&'a Model> for Shown<'a> {
    fn from(model: &'a Model) -> Self {
        model.shown()
    }
}

impl Model {
    /// What lessons are judged on now: the scenario, its prepared form, its run and the time cursor.
    pub fn shown(&self) -> Shown<'_> {
        Shown {
            scenario: self.scenario(),
            prepared: self.prepared(),
            run: self.run(),
            time_s: self.clock.time_s,
        }
    }
}
