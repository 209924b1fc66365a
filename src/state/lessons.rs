//! Guided lessons and the "find the bias" challenge, with no egui in them.
//!
//! A lesson is data (`assets/lessons.json`, or a lessons file a teacher
//! opens): a scenario, a few sentences whose `{placeholders}` show today's
//! values, and one task that is checked from the model's state after every
//! change. The challenge hides a bias drawn from a seed, gives the student
//! the real glider's fixes, and scores the student's guess by the RMS
//! distance between the predicted and the observed positions at the fixes.

use clpt_engine::estimation::track::TrackFix;
use clpt_engine::scenario::Prepared;
use clpt_engine::{Run, Scenario, Vec2};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// The lessons built into the app.
pub const BUILT_IN: &str = include_str!("../../assets/lessons.json");

/// A file of lessons: `{"lessons": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LessonBook {
    /// The lessons, in order.
    pub lessons: Vec<Lesson>,
}

/// One scene: a scenario, its text and its task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lesson {
    /// Its id in links (`#lesson/<id>`): lowercase letters, digits and `-`.
    pub id: String,
    /// The title.
    pub title: String,
    /// Paragraphs; `{name}` is replaced by a live value ([`PLACEHOLDERS`]).
    pub text: Vec<String>,
    /// What the student is asked to do.
    pub task: Task,
    /// The scenario the lesson starts from.
    pub scenario: clpt_engine::Scenario,
}

/// Which part of the error a task looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    /// `|e|`.
    #[default]
    Norm,
    /// `|e·T|`, along the virtual glider's heading to the goal.
    Along,
    /// `|e·N|`, across it.
    Cross,
}

/// A task, checked from the state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Task {
    /// The observed error at `t_s` is at least `min_m`.
    ErrorAbove {
        /// The time, s.
        t_s: f64,
        /// The least error, m.
        min_m: f64,
        /// Which part of the error.
        #[serde(default)]
        component: Component,
    },
    /// The observed error at `t_s` is below `max_m`, with the bias at least `min_bias_m_s` (so that
    /// zeroing the bias does not count).
    ErrorBelow {
        /// The time, s.
        t_s: f64,
        /// The largest error, m.
        max_m: f64,
        /// Which part of the error.
        #[serde(default)]
        component: Component,
        /// The least bias speed |f| at t = 0, m/s.
        #[serde(default)]
        min_bias_m_s: f64,
    },
    /// The real glider reaches the goal before the virtual one.
    RealArrivesFirst,
    /// The closed form's horizon `r₀/β` is at least `min_h` hours.
    HorizonAbove {
        /// The least horizon, h.
        min_h: f64,
    },
    /// The time cursor has reached `t_s` (press Play or drag the cursor).
    TimeReached {
        /// The time, s.
        t_s: f64,
    },
    /// Neither glider strands on land.
    NoStranding,
    /// On a transect, the two gliders reach the first end at least `min_h` hours apart.
    SwitchGapAbove {
        /// The least gap, h.
        min_h: f64,
    },
}

/// Whether a task is solved, and the number that says how far it is.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskStatus {
    /// The task holds now.
    pub solved: bool,
    /// The current value, in words with its unit.
    pub now: String,
}

/// The names a lesson's text may use in braces, and what they show.
pub const PLACEHOLDERS: [(&str, &str); 13] = [
    ("speed_m_s", "the glider's speed through the water s, m/s"),
    ("bias_m_s", "|f| at t = 0, m/s"),
    ("flow_m_s", "|F_M| at the start at t = 0, m/s"),
    ("e_end_m", "|e| at the end of the run, m"),
    ("e_10h_m", "|e| at 10 h (or the end), m"),
    ("r0_km", "the start's distance to the goal r₀, km"),
    ("beta_m_s", "the closed form's β, m/s (— when it does not apply)"),
    (
        "horizon_h",
        "the closed form's horizon r₀/β, h (— when it does not apply)",
    ),
    (
        "arrival_virtual_h",
        "when the virtual glider reaches the arrival circle, h (— if it does not)",
    ),
    ("surfacing_h", "the surfacing period, h (— for continuous control)"),
    (
        "switch_virtual_h",
        "when the virtual glider first switches its goal on a transect, h (— if it does not)",
    ),
    (
        "switch_real_h",
        "when the real glider first switches its goal on a transect, h (— if it does not)",
    ),
    (
        "e_switch_m",
        "|e| when the later of the two first switches a goal, m (— if one does not)",
    ),
];

/// Errors reading a lessons file.
#[derive(Debug, thiserror::Error)]
pub enum LessonError {
    /// Not the lessons JSON.
    #[error("lessons: {path}: {message}")]
    Parse {
        /// Where in the JSON.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A lesson breaks a rule.
    #[error("lessons[{index}] ({id}): {message}")]
    Invalid {
        /// Its position.
        index: usize,
        /// Its id.
        id: String,
        /// What is wrong.
        message: String,
    },
}

impl LessonBook {
    /// Reads and checks a lessons file: ids unique and link-safe, scenarios
    /// valid, placeholders known, task numbers finite and in range.
    pub fn from_json(text: &str) -> Result<Self, LessonError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let book: LessonBook = serde_path_to_error::deserialize(de).map_err(|e| LessonError::Parse {
            path: e.path().to_string(),
            message: e.into_inner().to_string(),
        })?;
        if book.lessons.is_empty() {
            return Err(LessonError::Parse {
                path: "lessons".into(),
                message: "no lessons".into(),
            });
        }
        for (index, l) in book.lessons.iter().enumerate() {
            let invalid = |message: String| LessonError::Invalid {
                index,
                id: l.id.clone(),
                message,
            };
            if l.id.is_empty()
                || !l
                    .id
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
            {
                return Err(invalid("id must be lowercase letters, digits and '-'".into()));
            }
            if book.lessons[..index].iter().any(|o| o.id == l.id) {
                return Err(invalid("the id is used twice".into()));
            }
            l.scenario
                .check_without_files()
                .map_err(|e| invalid(format!("scenario: {e}")))?;
            for p in &l.text {
                for name in placeholders_in(p) {
                    if !PLACEHOLDERS.iter().any(|(n, _)| *n == name) {
                        let known: Vec<&str> = PLACEHOLDERS.iter().map(|p| p.0).collect();
                        return Err(invalid(format!(
                            "unknown placeholder {{{name}}}; known: {}",
                            known.join(", ")
                        )));
                    }
                }
            }
            l.task.check_numbers(l.scenario.duration_s).map_err(invalid)?;
        }
        Ok(book)
    }

    /// The built-in lessons.
    pub fn built_in() -> Self {
        // tests/model.rs (the_built_in_lessons_read_and_each_opens_unsolved) checks that the built-in file reads.
        Self::from_json(BUILT_IN).unwrap_or_else(|e| unreachable!("assets/lessons.json: {e}"))
    }

    /// The index of the lesson `id`.
    pub fn position(&self, id: &str) -> Option<usize> {
        self.lessons.iter().position(|l| l.id == id)
    }
}

fn placeholders_in(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('{') {
        let Some(close) = rest[open..].find('}') else { break };
        out.push(&rest[open + 1..open + close]);
        rest = &rest[open + close + 1..];
    }
    out
}

/// What a lesson's task and text are judged on: the scenario shown, its
/// prepared form, its run and the time cursor (plain values, not the model).
#[derive(Debug, Clone, Copy)]
pub struct Shown<'a> {
    /// The scenario shown.
    pub scenario: &'a Scenario,
    /// Its prepared form (the flow and bias as the run uses them).
    pub prepared: &'a Prepared,
    /// Its run.
    pub run: &'a Run,
    /// The time cursor, s from the start of the run.
    pub time_s: f64,
}

impl<'a> Shown<'a> {
    /// The scenario shown.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// Its prepared form.
    pub fn prepared(&self) -> &'a Prepared {
        self.prepared
    }

    /// Its run.
    pub fn run(&self) -> &'a Run {
        self.run
    }
}

fn index_at(model: &Shown, t_s: f64) -> usize {
    let times = &model.run().times_s;
    times.partition_point(|&t| t < t_s).min(times.len() - 1)
}

fn error_at(model: &Shown, t_s: f64, component: Component) -> (f64, f64) {
    let k = index_at(model, t_s);
    let run = model.run();
    let e = run.err_obs(k);
    let (along, cross) = run.along_tn(k, e);
    let value = match component {
        Component::Norm => e.norm(),
        Component::Along => along.abs(),
        Component::Cross => cross.abs(),
    };
    (value, run.times_s[k])
}

/// When the virtual and the real glider first switch goals, s.
fn first_switches(model: &Shown) -> (Option<f64>, Option<f64>) {
    let run = model.run();
    (
        run.switches_virtual_s.first().copied(),
        run.switches_real_s.first().copied(),
    )
}

fn bias_now(model: &Shown) -> Vec2 {
    model.prepared().bias.velocity(model.run().virtual_m[0], 0.0)
}

fn component_name(c: Component) -> &'static str {
    match c {
        Component::Norm => "|e|",
        Component::Along => "the along-track error",
        Component::Cross => "the cross-track error",
    }
}

fn hours(t_s: f64) -> String {
    format!("{:.1} h", t_s / 3600.0)
}

impl Task {
    fn check_numbers(&self, duration_s: f64) -> Result<(), String> {
        let time = |t_s: f64| {
            if t_s.is_finite() && (0.0..=duration_s).contains(&t_s) {
                Ok(())
            } else {
                Err(format!(
                    "task.t_s must be within 0 to the scenario's {duration_s} s, got {t_s}"
                ))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("task.{name} must be a finite number ≥ 0, got {v}"))
            }
        };
        match *self {
            Task::ErrorAbove { t_s, min_m, .. } => time(t_s).and(positive("min_m", min_m)),
            Task::ErrorBelow {
                t_s,
                max_m,
                min_bias_m_s,
                ..
            } => time(t_s)
                .and(positive("max_m", max_m))
                .and(positive("min_bias_m_s", min_bias_m_s)),
            Task::HorizonAbove { min_h } | Task::SwitchGapAbove { min_h } => positive("min_h", min_h),
            Task::TimeReached { t_s } => time(t_s),
            Task::RealArrivesFirst | Task::NoStranding => Ok(()),
        }
    }

    /// The task in words.
    pub fn describe(&self) -> String {
        match *self {
            Task::ErrorAbove { t_s, min_m, component } => {
                format!(
                    "Make {} at {} at least {min_m:.0} m.",
                    component_name(component),
                    hours(t_s)
                )
            }
            Task::ErrorBelow {
                t_s,
                max_m,
                component,
                min_bias_m_s,
            } => {
                let keep = if min_bias_m_s > 0.0 {
                    format!(", keeping |f| at least {min_bias_m_s} m/s")
                } else {
                    String::new()
                };
                format!(
                    "Make {} at {} smaller than {max_m:.0} m{keep}.",
                    component_name(component),
                    hours(t_s)
                )
            }
            Task::RealArrivesFirst => "Drag f so that the real glider reaches the goal first.".into(),
            Task::HorizonAbove { min_h } => {
                format!("Move the goal or the flow so that the closed form's horizon r₀/β is at least {min_h} h.")
            }
            Task::TimeReached { t_s } => format!("Press Play and watch until {}.", hours(t_s)),
            Task::NoStranding => "Move the start or the goal so that neither glider strands on land.".into(),
            Task::SwitchGapAbove { min_h } => {
                format!("Drag f so that the two gliders reach the first end at least {min_h} h apart.")
            }
        }
    }

    /// Whether the task holds for the model now.
    pub fn status(&self, model: &Shown) -> TaskStatus {
        let run = model.run();
        match *self {
            Task::ErrorAbove { t_s, min_m, component } => {
                let (e, at) = error_at(model, t_s, component);
                TaskStatus {
                    solved: e >= min_m,
                    now: format!("now {e:.0} m at {}", hours(at)),
                }
            }
            Task::ErrorBelow {
                t_s,
                max_m,
                component,
                min_bias_m_s,
            } => {
                let (e, at) = error_at(model, t_s, component);
                let f = bias_now(model).norm();
                TaskStatus {
                    solved: e < max_m && f >= min_bias_m_s,
                    now: format!("now {e:.0} m at {}, |f| = {f:.3} m/s", hours(at)),
                }
            }
            Task::RealArrivesFirst => {
                let (real, virt) = (run.arrival_real_s, run.arrival_virtual_s);
                let solved = match (real, virt) {
                    (Some(r), Some(v)) => r < v,
                    (Some(_), None) => true,
                    _ => false,
                };
                let when = |t: Option<f64>| t.map_or("not within the run".to_string(), hours);
                TaskStatus {
                    solved,
                    now: format!("real arrives {}, virtual {}", when(real), when(virt)),
                }
            }
            Task::HorizonAbove { min_h } => match run.closed_form {
                Some(cf) if cf.beta_m_s > 0.0 => {
                    let h = cf.r0_m / cf.beta_m_s / 3600.0;
                    TaskStatus {
                        solved: h >= min_h,
                        now: format!("now r₀/β = {h:.1} h"),
                    }
                }
                _ => TaskStatus {
                    solved: false,
                    now: "the closed form does not apply to this scenario".into(),
                },
            },
            Task::TimeReached { t_s } => {
                let now = model.time_s;
                TaskStatus {
                    solved: now + 1e-6 >= t_s,
                    now: format!("the cursor is at {}", hours(now)),
                }
            }
            Task::NoStranding => {
                let stranded = run.stranded_real.or(run.stranded_virtual);
                TaskStatus {
                    solved: stranded.is_none(),
                    now: stranded.map_or("no glider strands".into(), |s| {
                        format!("a glider strands at {}", hours(s.t_s))
                    }),
                }
            }
            Task::SwitchGapAbove { min_h } => match first_switches(model) {
                (Some(v), Some(r)) => {
                    let gap_h = (r - v).abs() / 3600.0;
                    TaskStatus {
                        solved: gap_h >= min_h,
                        now: format!(
                            "now {gap_h:.2} h apart (virtual {:.2} h, real {:.2} h)",
                            v / 3600.0,
                            r / 3600.0
                        ),
                    }
                }
                (v, _) => TaskStatus {
                    solved: false,
                    now: format!(
                        "the {} glider does not reach the first end within the run",
                        if v.is_none() { "virtual" } else { "real" }
                    ),
                },
            },
        }
    }
}

/// A lesson's text with its placeholders replaced by the model's values.
pub fn fill<'a>(text: &str, shown: impl Into<Shown<'a>>) -> String {
    let shown = shown.into();
    let model = &shown;
    let run = model.run();
    let s = model.scenario();
    let last = run.len() - 1;
    let cf = run.closed_form.filter(|c| c.beta_m_s > 0.0);
    let value = |name: &str| -> Option<String> {
        Some(match name {
            "speed_m_s" => format!("{:.2} m/s", s.speed),
            "bias_m_s" => format!("{:.3} m/s", bias_now(model).norm()),
            "flow_m_s" => format!(
                "{:.3} m/s",
                model.prepared().flow.velocity(run.virtual_m[0], 0.0).norm()
            ),
            "e_end_m" => format!("{:.0} m", run.err_obs(last).norm()),
            "e_10h_m" => format!("{:.0} m", error_at(model, 36_000.0, Component::Norm).0),
            "r0_km" => {
                let r0 = (Vec2::new(s.goal[0], s.goal[1]) - Vec2::new(s.start[0], s.start[1])).norm();
                format!("{:.1} km", r0 / 1000.0)
            }
            "beta_m_s" => cf.map_or("—".into(), |c| format!("{:.3} m/s", c.beta_m_s)),
            "horizon_h" => cf.map_or("—".into(), |c| format!("{:.1} h", c.r0_m / c.beta_m_s / 3600.0)),
            "arrival_virtual_h" => run
                .arrival_virtual_s
                .map_or("—".into(), |t| format!("{:.2} h", t / 3600.0)),
            "surfacing_h" => s
                .surfacing_period_s
                .map_or("—".into(), |p| format!("{:.1} h", p / 3600.0)),
            "switch_virtual_h" => first_switches(model)
                .0
                .map_or("—".into(), |t| format!("{:.2} h", t / 3600.0)),
            "switch_real_h" => first_switches(model)
                .1
                .map_or("—".into(), |t| format!("{:.2} h", t / 3600.0)),
            "e_switch_m" => match first_switches(model) {
                (Some(v), Some(r)) => format!("{:.0} m", error_at(model, v.max(r), Component::Norm).0),
                _ => "—".into(),
            },
            _ => return None,
        })
    };
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        match rest[open..].find('}') {
            Some(close) => {
                let name = &rest[open + 1..open + close];
                match value(name) {
                    Some(v) => out.push_str(&v),
                    None => out.push_str(&rest[open..=open + close]),
                }
                rest = &rest[open + close + 1..];
            }
            None => {
                out.push_str(&rest[open..]);
                rest = "";
            }
        }
    }
    out.push_str(rest);
    out
}

/// Where a student is in the lessons (kept across reloads).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LessonProgress {
    /// The lesson open (its id), if one is.
    #[serde(default)]
    pub current: Option<String>,
    /// The ids of the lessons solved.
    #[serde(default)]
    pub solved: Vec<String>,
}

/// Allowed range of the challenge's hidden bias speed, m/s.
pub const CHALLENGE_BIAS: clpt_engine::base::validate::Range =
    clpt_engine::base::validate::Range::closed(0.01, 0.5, "m/s");
/// Interval of the challenge's fixes, s.
pub const CHALLENGE_FIX_INTERVAL_S: f64 = 3600.0;
/// GPS noise of the challenge's fixes (one standard deviation per axis), m.
pub const CHALLENGE_GPS_NOISE_M: f64 = 20.0;

/// The "find the bias" challenge: a hidden constant bias and the fixes it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Challenge {
    /// The seed that fixes the hidden bias and the fixes' noise.
    pub seed: u64,
    /// The largest |f| the hidden bias may have, m/s.
    pub max_bias_m_s: f64,
    /// The hidden bias, m/s (shown once revealed).
    pub truth_m_s: Vec2,
    /// The real glider's fixes under the hidden bias (hourly, with GPS noise).
    pub fixes: Vec<TrackFix>,
    /// Whether the truth is shown.
    pub revealed: bool,
    /// The scenario the fixes were made in (its bias is ignored): the
    /// challenge is made again from it, its seed and range after a reload.
    pub scenario: clpt_engine::Scenario,
}

impl Challenge {
    /// The challenge of `seed` for `scenario` (its own bias ignored): the same seed gives the
    /// same hidden bias and fixes on every machine (PCG64, seeded).
    pub fn new(scenario: &clpt_engine::Scenario, seed: u64, max_bias_m_s: f64) -> Result<Self, String> {
        CHALLENGE_BIAS
            .check(max_bias_m_s, "challenge.max_bias_m_s")
            .map_err(|e| e.to_string())?;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        // Uniform over the disc |f| ≤ max (the radius as the square root of a uniform draw).
        let radius = max_bias_m_s * rng.random::<f64>().sqrt();
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        let truth = Vec2::new(radius * angle.cos(), radius * angle.sin());
        let mut real = scenario.clone();
        real.bias = clpt_engine::Bias::Constant {
            velocity: [truth.x, truth.y],
        };
        real.surfacing_period_s = None;
        real.gps_noise_m = 0.0;
        let run = clpt_engine::simulate(&real).map_err(|e| format!("the challenge's run: {e}"))?;
        let normal = rand_distr::Normal::new(0.0, CHALLENGE_GPS_NOISE_M).map_err(|e| e.to_string())?;
        let mut fixes = Vec::new();
        let mut t = CHALLENGE_FIX_INTERVAL_S;
        while t <= scenario.duration_s + 1e-9 {
            let k = run.times_s.partition_point(|&x| x < t - 1e-9).min(run.len() - 1);
            let p = run.real_m[k];
            fixes.push(TrackFix {
                t_s: run.times_s[k],
                position_m: Vec2::new(p.x + rng.sample(normal), p.y + rng.sample(normal)),
            });
            t += CHALLENGE_FIX_INTERVAL_S;
        }
        Ok(Self {
            seed,
            max_bias_m_s,
            truth_m_s: truth,
            fixes,
            revealed: false,
            scenario: scenario.clone(),
        })
    }
}
