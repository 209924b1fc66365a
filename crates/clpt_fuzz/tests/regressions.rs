//! Every input the fuzzer ever found (fuzz/regressions/<target>/) is refused
//! or accepted cleanly now, and a short deterministic fuzz of each target
//! from its seeds finds nothing.

use clpt_fuzz::{Budget, fuzz, quiet_panics, run_one, targets};
use std::path::PathBuf;
use std::time::Duration;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn past_findings_are_handled() {
    quiet_panics();
    let mut failures = Vec::new();
    let mut count = 0;
    for target in targets::all() {
        let dir = root().join("fuzz/regressions").join(target.name);
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for path in entries.filter_map(|e| e.ok().map(|e| e.path())) {
            let input = std::fs::read(&path).expect("a regression file reads");
            count += 1;
            if let Err(what) = run_one(&target, &input) {
                failures.push(format!("{}: {what}", path.display()));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {count} regressions fail:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_target_has_seeds_that_are_accepted() {
    // A seed that every parser refuses would make the fuzzer explore error paths only.
    for target in targets::all() {
        let seeds = targets::seeds(&target, &root()).expect("the seeds read");
        let accepted = seeds
            .iter()
            .filter(|s| run_one(&target, s).is_ok_and(|o| o.contains("accepted")))
            .count();
        assert!(
            accepted > 0,
            "{}: none of {} seeds is accepted",
            target.name,
            seeds.len()
        );
    }
}

#[test]
fn a_short_fuzz_of_each_target_finds_nothing() {
    quiet_panics();
    let budget = Budget {
        iterations: 1_500,
        duration: Duration::from_secs(20),
    };
    let mut found = Vec::new();
    for target in targets::all() {
        let seeds = targets::seeds(&target, &root()).expect("the seeds read");
        let report = fuzz(&target, seeds, budget, 20261214);
        assert!(
            report.outcomes > 3,
            "{}: only {} outcomes: the mutants do not reach the parser",
            target.name,
            report.outcomes
        );
        for f in report.findings {
            found.push(format!(
                "{}: {} (input {:?})",
                target.name,
                f.what,
                String::from_utf8_lossy(&f.input)
            ));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}
