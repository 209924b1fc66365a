//! `clpt-fuzz`: runs the fuzz targets from the project's seeds for a time or a
//! number of inputs, and saves what it finds (docs/fuzzing.md).

use clap::Parser;
use clpt_fuzz::{Budget, fuzz, input_id, quiet_panics, targets};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Fuzzes CLPT Lab's parsers (scenario JSON, links, CSVs, NetCDF, glider files).
#[derive(Parser)]
#[command(name = "clpt-fuzz")]
struct Args {
    /// Targets to run (`all` for every one; `list` prints them).
    #[arg(default_value = "all")]
    targets: Vec<String>,
    /// Seconds per target.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Most inputs per target.
    #[arg(long, default_value_t = u64::MAX)]
    iterations: u64,
    /// Seed of the mutations (the same seed gives the same inputs).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where findings are written (`<dir>/<target>/<id>.bin`).
    #[arg(long, default_value = "target/fuzz-findings")]
    findings: PathBuf,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    if args.targets.iter().any(|t| t == "list") {
        for t in targets::all() {
            println!("{:16} {}", t.name, t.about);
        }
        return ExitCode::SUCCESS;
    }
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        eprintln!("clpt-fuzz: --seconds must be a positive number, got {}", args.seconds);
        return ExitCode::from(2);
    }
    let chosen: Vec<targets::Target> = if args.targets.iter().any(|t| t == "all") {
        targets::all()
    } else {
        let mut chosen = Vec::new();
        for name in &args.targets {
            match targets::by_name(name) {
                Some(t) => chosen.push(t),
                None => {
                    let names: Vec<&str> = targets::all().iter().map(|t| t.name).collect();
                    eprintln!("clpt-fuzz: no target '{name}'; the targets are {}", names.join(", "));
                    return ExitCode::from(2);
                }
            }
        }
        chosen
    };
    quiet_panics();
    let budget = Budget {
        iterations: args.iterations,
        duration: Duration::from_secs_f64(args.seconds),
    };
    let mut failed = false;
    for target in &chosen {
        let mut seeds = match targets::seeds(target, &root) {
            Ok(seeds) => seeds,
            Err(e) => {
                eprintln!("clpt-fuzz: {e}");
                return ExitCode::from(2);
            }
        };
        // Past findings stay in the corpus: their neighbourhood is where bugs were.
        seeds.extend(read_dir_files(&root.join("fuzz/regressions").join(target.name)));
        let report = fuzz(target, seeds, budget, args.seed);
        let rate = report.executions as f64 / report.elapsed.as_secs_f64().max(1e-9);
        println!(
            "{:16} {:>9} inputs in {:5.1} s ({:>7.0}/s), {:>4} kept, {:>4} outcomes, {} findings",
            target.name,
            report.executions,
            report.elapsed.as_secs_f64(),
            rate,
            report.corpus,
            report.outcomes,
            report.findings.len()
        );
        for finding in &report.findings {
            failed = true;
            let dir = args.findings.join(target.name);
            let path = dir.join(format!("{}.bin", input_id(&finding.input)));
            let saved = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, &finding.input));
            match saved {
                Ok(()) => println!(
                    "  FOUND {} ({} bytes, saved to {})",
                    finding.what,
                    finding.input.len(),
                    path.display()
                ),
                Err(e) => println!("  FOUND {} (could not save to {}: {e})", finding.what, path.display()),
            }
        }
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

fn read_dir_files(dir: &std::path::Path) -> Vec<Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    paths.sort();
    paths.into_iter().filter_map(|p| std::fs::read(p).ok()).collect()
}
