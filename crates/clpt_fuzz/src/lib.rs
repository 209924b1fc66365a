//! # clpt_fuzz — every parser a user reaches, fuzzed on stable Rust
//!
//! `cargo fuzz` needs a nightly compiler and libFuzzer; the CI here builds on
//! stable, so this crate carries its own small mutation fuzzer instead
//! (docs/fuzzing.md says why and how to run it longer). Each [`targets::Target`]
//! starts from the project's own test files and presets, mutates them
//! ([`mutate`]), and feeds the mutants to its parser. Without coverage
//! instrumentation, a mutant is kept in the corpus when it gives an outcome
//! not seen before (a refusal with a new message, or an acceptance): the
//! parser's messages stand in for its branches. A panic, or an accepted input
//! that breaks an invariant, is a finding: the input is saved, and becomes a
//! regression file under `fuzz/regressions/<target>/` once fixed.

pub mod mutate;
pub mod targets;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::collections::HashSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use targets::Target;

/// Largest corpus kept per target.
pub const MAX_CORPUS: usize = 4_000;

/// How long a fuzz run goes on: whichever limit comes first.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// Most inputs tried.
    pub iterations: u64,
    /// Longest wall-clock time.
    pub duration: Duration,
}

/// A bug: the input and what went wrong.
#[derive(Debug, Clone)]
pub struct Finding {
    /// The input that caused it.
    pub input: Vec<u8>,
    /// The panic's message and place, or the invariant broken.
    pub what: String,
}

/// What a run did.
#[derive(Debug)]
pub struct Report {
    /// Inputs tried (seeds included).
    pub executions: u64,
    /// Inputs kept, seeds included.
    pub corpus: usize,
    /// Distinct outcomes seen.
    pub outcomes: usize,
    /// Distinct findings (one input each).
    pub findings: Vec<Finding>,
    /// Wall-clock time of the run.
    pub elapsed: Duration,
}

/// The message of the last panic on this thread, with its place (set by the quiet hook).
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Runs `input` through `target`: `Ok(outcome)`, or `Err` with the panic or invariant broken.
pub fn run_one(target: &Target, input: &[u8]) -> Result<String, String> {
    FUZZING.with(|f| f.set(true));
    let result = catch_unwind(AssertUnwindSafe(|| (target.check)(input)));
    FUZZING.with(|f| f.set(false));
    match result {
        Ok(Ok(outcome)) => Ok(outcome),
        Ok(Err(broken)) => Err(format!("invariant broken: {broken}")),
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            let place = LAST_PANIC.lock().map(|mut p| p.take()).unwrap_or(None);
            Err(format!(
                "panic: {message}{}",
                place.map(|p| format!(" at {p}")).unwrap_or_default()
            ))
        }
    }
}

thread_local! {
    /// Whether this thread is inside [`run_one`] (its panics are findings, not failures).
    static FUZZING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Silences the panic output of the inputs run by [`run_one`] (a fuzz run
/// expects to catch them) and records where each happened; other panics
/// (a failing test's) print as before. Call it once per process.
pub fn quiet_panics() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if FUZZING.with(std::cell::Cell::get) {
                if let (Some(loc), Ok(mut last)) = (info.location(), LAST_PANIC.lock()) {
                    *last = Some(format!("{}:{}", loc.file(), loc.line()));
                }
            } else {
                previous(info);
            }
        }));
    });
}

/// An outcome with its numbers masked, so that "line 12" and "line 13" count
/// as one, cut at the first backtick or double quote (messages quote the input) and at 80 characters.
fn outcome_key(outcome: &str) -> String {
    let mut key = String::with_capacity(outcome.len().min(80));
    let mut in_number = false;
    for c in outcome.chars().take_while(|c| !matches!(c, '`' | '"')).take(80) {
        if c.is_ascii_digit() {
            if !in_number {
                key.push('#');
            }
            in_number = true;
        } else {
            in_number = false;
            key.push(c);
        }
    }
    key
}

/// What a fuzz run has gathered so far.
struct Run<'a> {
    target: &'a Target,
    corpus: Vec<Vec<u8>>,
    outcomes: HashSet<String>,
    findings: Vec<Finding>,
    seen_findings: HashSet<String>,
    executions: u64,
}

impl Run<'_> {
    /// Runs `input`; keeps it when its outcome is new (or `keep` says so), records a finding.
    fn record(&mut self, input: Vec<u8>, keep: bool) {
        self.executions += 1;
        match run_one(self.target, &input) {
            Ok(outcome) => {
                let new = self.outcomes.insert(outcome_key(&outcome));
                if (new || keep) && self.corpus.len() < MAX_CORPUS {
                    self.corpus.push(input);
                }
            }
            Err(what) => {
                if self.seen_findings.insert(outcome_key(&what)) {
                    self.findings.push(Finding { input, what });
                }
            }
        }
    }
}

/// Fuzzes `target` from `seeds` within `budget`, reproducibly from `seed`.
pub fn fuzz(target: &Target, seeds: Vec<Vec<u8>>, budget: Budget, seed: u64) -> Report {
    let started = Instant::now();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut run = Run {
        target,
        corpus: Vec::new(),
        outcomes: HashSet::new(),
        findings: Vec::new(),
        seen_findings: HashSet::new(),
        executions: 0,
    };
    for s in seeds {
        run.record(s, true);
    }
    while run.executions < budget.iterations && started.elapsed() < budget.duration && !run.corpus.is_empty() {
        let parent = &run.corpus[rng.random_range(0..run.corpus.len())];
        // A splice partner from the corpus.
        let partner = run.corpus[rng.random_range(0..run.corpus.len())].clone();
        let child = mutate::mutate(&mut rng, parent, &[partner], target.dictionary);
        run.record(child, false);
    }
    Report {
        executions: run.executions,
        corpus: run.corpus.len(),
        outcomes: run.outcomes.len(),
        findings: run.findings,
        elapsed: started.elapsed(),
    }
}

/// A short, stable name for an input (FNV-1a of its bytes), for file names.
pub fn input_id(input: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in input {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcome_keys_mask_numbers_only() {
        assert_eq!(outcome_key("line 12: column 3"), outcome_key("line 140: column 7"));
        assert_ne!(outcome_key("line 12: missing t_s"), outcome_key("line 12: missing u"));
    }

    #[test]
    fn a_panicking_target_is_a_finding_with_its_place() {
        quiet_panics();
        let target = Target {
            name: "test_panics",
            about: "panics on a leading 'x'",
            seed_paths: &[],
            extra_seeds: Vec::new,
            dictionary: &[b"x"],
            check: |input| {
                if input.first() == Some(&b'x') {
                    panic!("found the x");
                }
                Ok(String::from_utf8_lossy(input).chars().take(1).collect())
            },
        };
        let budget = Budget {
            iterations: 20_000,
            duration: Duration::from_secs(20),
        };
        let report = fuzz(&target, vec![b"abc".to_vec()], budget, 3);
        let finding = report.findings.first().expect("the fuzzer finds the panic");
        assert_eq!(finding.input.first(), Some(&b'x'));
        assert!(
            finding.what.contains("found the x") && finding.what.contains("lib.rs:"),
            "{}",
            finding.what
        );
        assert_eq!(report.findings.len(), 1, "one place, one finding");
    }
}
