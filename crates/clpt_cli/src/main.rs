//! `clpt` — the CLPT Lab command line. Every failure is one line on stderr and
//! a non-zero exit code; nothing a user types can make it panic.

use clap::{Parser, Subcommand, ValueEnum};
use clpt_engine::ensemble::{self, benchmark};
use clpt_engine::{Scenario, output, presets, simulate};
use std::io::{Read, Write};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "clpt",
    version,
    about = "CLPT Lab: glider position error from ocean-model error"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Csv,
    Json,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and print its time series.
    Run {
        /// Scenario JSON file (`-` reads standard input).
        scenario: String,
        /// Output format.
        #[arg(long, value_enum, default_value = "csv")]
        format: Format,
    },
    /// Check a scenario file and print its summary (closed-form constants, arrival).
    Validate {
        /// Scenario JSON file (`-` reads standard input).
        scenario: String,
    },
    /// List the built-in scenarios.
    Presets,
    /// Print a built-in scenario as scenario JSON.
    Preset {
        /// Name, as listed by `clpt presets`.
        name: String,
    },
    /// Throughput benchmarks.
    Bench {
        #[command(subcommand)]
        which: Bench,
    },
}

#[derive(Subcommand)]
enum Bench {
    /// The ensemble workload of BENCHMARK.md: N real vehicles, tidal flow, RK4, dt 60 s, 24 h.
    Ensemble {
        /// Number of vehicles.
        #[arg(long, default_value_t = 10_000)]
        vehicles: usize,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Seed of the bias draws.
        #[arg(long, default_value_t = 2026)]
        seed: u64,
    },
}

fn read_input(path: &str) -> Result<String, String> {
    let mut text = String::new();
    if path == "-" {
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| format!("standard input: {e}"))?;
    } else {
        text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(text)
}

fn load_scenario(path: &str) -> Result<Scenario, String> {
    let text = read_input(path)?;
    Scenario::from_json(&text).map_err(|e| format!("{path}: {e}"))
}

/// Writes to stdout; a closed pipe (`clpt run … | head`) is not an error.
fn emit(text: &str) -> Result<(), String> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("writing output: {e}")),
        _ => Ok(()),
    }
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Run { scenario, format } => {
            let s = load_scenario(&scenario)?;
            let run = simulate(&s).map_err(|e| e.to_string())?;
            match format {
                Format::Csv => emit(&output::run_to_csv(&run)),
                Format::Json => {
                    let mut v = output::run_to_json(&run);
                    v["scenario"] = serde_json::to_value(&s).map_err(|e| e.to_string())?;
                    emit(&format!("{v}\n"))
                }
            }
        }
        Command::Validate { scenario } => {
            let s = load_scenario(&scenario)?;
            let run = simulate(&s).map_err(|e| e.to_string())?;
            let summary = output::run_summary(&run);
            emit(&format!(
                "{}\n",
                serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?
            ))
        }
        Command::Presets => {
            let mut text = String::new();
            for (name, s) in presets::all() {
                let hours = s.duration_s / 3600.0;
                text += &format!("{name:<20} {} ({hours:.0} h)\n", s.name.as_deref().unwrap_or(name));
            }
            emit(&text)
        }
        Command::Preset { name } => {
            let s = presets::preset(&name).ok_or_else(|| {
                format!(
                    "no preset {name:?}; choose one of: {}",
                    presets::PRESET_NAMES.join(", ")
                )
            })?;
            emit(&format!("{}\n", s.to_json_pretty()))
        }
        Command::Bench {
            which:
                Bench::Ensemble {
                    vehicles,
                    threads,
                    seed,
                },
        } => bench_ensemble(vehicles, threads, seed),
    }
}

fn bench_ensemble(vehicles: usize, threads: Option<usize>, seed: u64) -> Result<(), String> {
    if !(1..=10_000_000).contains(&vehicles) {
        return Err(format!("--vehicles must be in [1, 10000000], got {vehicles}"));
    }
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=1024).contains(&threads) {
        return Err(format!("--threads must be in [1, 1024], got {threads}"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let setup_start = Instant::now();
    let params = benchmark::params();
    let table = ensemble::stage_table(&benchmark::series(), params.dt_s, params.steps);
    let mut state = benchmark::initial_state(vehicles, seed);
    let setup_s = setup_start.elapsed().as_secs_f64();
    let start = Instant::now();
    if threads == 1 {
        ensemble::integrate(&params, &table, &mut state);
    } else {
        pool.install(|| ensemble::integrate_parallel(&params, &table, &mut state));
    }
    let wall_s = start.elapsed().as_secs_f64();
    let arrived = (0..state.len())
        .filter(|&i| state.x[i].hypot(state.y[i]) <= params.arrival_radius_m)
        .count();
    let p0 = benchmark::position(&state, 0).unwrap_or_default();
    let steps = vehicles as f64 * params.steps as f64;
    let out = serde_json::json!({
        "workload": "BENCHMARK.md ensemble: tidal F_M, constant bias per vehicle, RK4, dt 60 s, 24 h",
        "vehicles": vehicles,
        "threads": threads,
        "simd": ensemble::Simd::detect().name(),
        "steps": params.steps,
        "seed": seed,
        "vehicle_steps_per_s": steps / wall_s,
        "wall_s": wall_s,
        "setup_s": setup_s,
        "arrived_fraction": arrived as f64 / vehicles as f64,
        "final_position_0": [p0.x, p0.y],
    });
    emit(&format!("{out}\n"))
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("clpt: internal error: {info}");
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("clpt: error: {msg}");
            ExitCode::FAILURE
        }
    }
}
