//! `clpt` — the CLPT Lab command line. Every failure is one line on stderr and
//! a non-zero exit code; nothing a user types can make it panic.

use clap::{Parser, Subcommand, ValueEnum};
use clpt_cli::io::{emit, load_scenario};
use clpt_cli::{export_cmd, field_cmd, flow_cmd, glider_cmd, map_cmd, reports};
use clpt_engine::fleet::ensemble::{self, benchmark};
use clpt_engine::presets;
use clpt_engine::simulation::output;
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
    /// Coastline asset (e.g. assets/coast/land-10m.bin) for scenarios with an origin:
    /// start, goal and transect end must be in the water; vehicles strand at the coast.
    #[arg(long, global = true, value_name = "FILE")]
    land: Option<String>,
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
    /// Write a run as GIS files (GeoJSON, KML, GPX) or its goal/transect as a Slocum waypoint file.
    Export(export_cmd::ExportArgs),
    /// Check a scenario file and print its summary (closed-form constants, arrival).
    Validate {
        /// Scenario JSON file (`-` reads standard input).
        scenario: String,
    },
    /// Print the link fragment (`s1.…`) that carries a scenario; append it to the web app's address after `#`.
    Link {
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
    /// The paper's field case on synthetic data: fit 7 days of flow error, simulate
    /// 28 h with sampled control, compare predictions at the fixes (RMS, m) —
    /// by default over seeds 1..=20, as median and quartiles.
    Field {
        /// One seed of the synthetic truth and noise, with every series.
        #[arg(long, conflicts_with = "seeds")]
        seed: Option<u64>,
        /// Run seeds 1..=N and print the RMS figures' median and quartiles (default 20).
        #[arg(long)]
        seeds: Option<u64>,
        /// The truth's subtidal standard deviation, m/s (an assumption; default 0.05):
        /// several, comma-separated, sweep it.
        #[arg(long, value_delimiter = ',', conflicts_with = "glider", allow_hyphen_values = true)]
        subtidal_sigma: Vec<f64>,
        /// A real deployment instead of the synthetic case: glider files or directories
        /// (with --model, --start and --hours; --goal where the files hold no waypoint).
        #[arg(long, num_args = 1.., conflicts_with = "seeds", requires_all = ["model", "start", "hours"])]
        glider: Vec<String>,
        /// The model: an ocean-model NetCDF file, or a scenario JSON with a constant or NetCDF F_M.
        #[arg(long, requires = "glider")]
        model: Option<String>,
        /// The NetCDF model's layer (a glider's current is a depth average).
        #[arg(long, default_value = "depth-average")]
        layer: String,
        /// The run starts at the first fix at or after this time, ISO 8601.
        #[arg(long, requires = "glider")]
        start: Option<String>,
        /// The window after the start, h.
        #[arg(long, requires = "glider")]
        hours: Option<f64>,
        /// The deployment's goal, LAT,LON in degrees (default: the waypoint the
        /// files hold at the start, Slocum's c_wpt_lat/c_wpt_lon).
        #[arg(long, requires = "glider", allow_hyphen_values = true)]
        goal: Option<String>,
        /// The glider's through-water speed, m/s (default: estimated from its dives).
        #[arg(long, requires = "glider")]
        speed_m_s: Option<f64>,
        /// What current the simulated gliders cancel at each surfacing: their previous
        /// dive's depth-averaged current, as a Slocum does (default), or F_M at the fix.
        #[arg(long, value_enum, default_value = "previous-dive", requires = "glider")]
        steering: Steering,
        /// The other end of a transect the glider shuttled on, LAT,LON in degrees: at
        /// the goal the run turns for it, and back (docs/model.md, transects).
        #[arg(long, requires = "glider", allow_hyphen_values = true)]
        transect_end: Option<String>,
        /// Output format (JSON).
        #[arg(long, value_enum, default_value = "json")]
        format: FieldFormat,
    },
    /// Estimate the bias from the fixes of a sampled-control scenario: Gauss–Newton
    /// for a constant bias (default) or the Kalman filter for a Gauss–Markov one.
    Estimate {
        /// Scenario JSON file with `surfacing_period_s` (`-` reads standard input).
        scenario: String,
        /// The bias model the estimate assumes.
        #[arg(long, value_enum, default_value = "constant")]
        estimator: EstimatorKind,
        /// Gauss–Markov: stationary standard deviation of each component, m/s.
        #[arg(long, default_value_t = clpt_engine::estimation::shown::DEFAULT_GAUSS_MARKOV_STD_M_S)]
        gm_std_m_s: f64,
        /// Gauss–Markov: correlation time, hours.
        #[arg(long, default_value_t = clpt_engine::estimation::shown::DEFAULT_GAUSS_MARKOV_TAU_S / 3600.0)]
        gm_tau_h: f64,
    },
    /// Harmonic analysis of a flow-error series.
    Harmonics {
        #[command(subcommand)]
        which: Harmonics,
    },
    /// Real glider deployments: read NGDAC NetCDF, ERDDAP CSV and Slocum .dba files.
    Glider {
        #[command(subcommand)]
        which: glider_cmd::GliderCommand,
    },
    /// Ocean-model currents from NetCDF files: inspect a file, sample its velocity.
    Flow {
        #[command(subcommand)]
        which: flow_cmd::Flow,
    },
    /// A predictability map: the error or its uncertainty for every start (or goal) on a grid of cells.
    Map {
        /// Scenario JSON file (`-` reads standard input).
        scenario: String,
        /// Cells east-west x south-north, e.g. 128x128.
        #[arg(long, default_value = "64x64")]
        cells: String,
        /// Region X_MIN,X_MAX,Y_MIN,Y_MAX in local metres (cell centres lie inside).
        #[arg(long, allow_hyphen_values = true)]
        extent: String,
        /// error-at-arrival, error-at:HOURS, linear-2sigma[:HOURS] (at arrival without HOURS) or mc-p95:HOURS.
        #[arg(long, default_value = "error-at-arrival")]
        metric: String,
        /// The cells are goals for the scenario's start (default: starts for its goal).
        #[arg(long)]
        vary_goal: bool,
        /// Standard deviation of each bias component for linear-2sigma and mc-p95, m/s.
        #[arg(long, default_value_t = 0.02)]
        bias_std_m_s: f64,
        /// Monte Carlo members per cell (mc-p95).
        #[arg(long, default_value_t = 200)]
        members: usize,
        /// Seed of the Monte Carlo bias draws.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Output format.
        #[arg(long, value_enum, default_value = "csv")]
        format: MapFormat,
        /// Output file (needed for png; csv goes to standard output without it).
        #[arg(long)]
        output: Option<String>,
    },
    /// Throughput benchmarks.
    Bench {
        #[command(subcommand)]
        which: Bench,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MapFormat {
    Csv,
    Png,
}

#[derive(Subcommand)]
enum Harmonics {
    /// Least-squares fit of a mean and tidal constituents to `t_s,u,v` samples (m/s).
    /// Phases are referred to t_s = 0 (no astronomical arguments or nodal factors: not Greenwich phases).
    Fit {
        /// CSV with the header `t_s,u,v` (`-` reads standard input).
        series: String,
        /// Comma-separated names (M2,K1,...) or `auto` (Rayleigh criterion for the record length,
        /// with at least two samples per unknown).
        #[arg(long, default_value = "auto")]
        constituents: String,
        /// Output format (JSON only).
        #[arg(long, value_enum, default_value = "json")]
        format: FitFormat,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum FitFormat {
    Json,
}

#[derive(Subcommand)]
enum Bench {
    /// The ensemble workload of docs/benchmark.md: N real vehicles, tidal flow, RK4, dt 60 s, 24 h.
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

/// The steering law of `clpt field --glider`'s simulated gliders.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Steering {
    /// Their previous dive's depth-averaged current (F_M before the first dive).
    PreviousDive,
    /// The model flow F_M at the fix (the paper's controller).
    Model,
}

/// Output formats of `clpt field`.
#[derive(Clone, Copy, clap::ValueEnum)]
enum FieldFormat {
    /// Pretty JSON.
    Json,
}

fn run(cli: Cli) -> Result<(), String> {
    let land = export_cmd::load_resources(cli.land.as_deref())?;
    match cli.command {
        Command::Export(args) => {
            let s = load_scenario(&args.scenario)?;
            let resources = flow_cmd::resources_for(&s, &args.scenario, &land)?;
            emit(&export_cmd::export(&s, args.format, &resources).map_err(|e| format!("{}: {e}", args.scenario))?)
        }
        Command::Run { scenario, format } => {
            let s = load_scenario(&scenario)?;
            let run = flow_cmd::simulate_scenario(&s, &scenario, &land)?;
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
            let run = flow_cmd::simulate_scenario(&s, &scenario, &land)?;
            let summary = output::run_summary(&run);
            emit(&format!(
                "{}\n",
                serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?
            ))
        }
        Command::Link { scenario } => {
            let s = load_scenario(&scenario)?;
            emit(&format!("{}\n", clpt_engine::export::share::fragment_from_scenario(&s)))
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
            let s = presets::PresetId::from_name(&name)
                .map_err(|e| e.to_string())?
                .scenario();
            emit(&format!("{}\n", s.to_json_pretty()))
        }
        Command::Field {
            seed,
            seeds,
            subtidal_sigma,
            glider,
            model,
            layer,
            start,
            hours,
            goal,
            speed_m_s,
            steering,
            transect_end,
            format: FieldFormat::Json,
        } => emit(&match (seeds, glider.is_empty()) {
            (_, false) => field_cmd::real_data(&field_cmd::RealField {
                glider,
                model: model.unwrap_or_default(),
                layer,
                start: start.unwrap_or_default(),
                hours: hours.unwrap_or(f64::NAN),
                goal,
                speed_m_s,
                steering: match steering {
                    Steering::PreviousDive => clpt_engine::scenario::RealSteering::PreviousDiveCurrent,
                    Steering::Model => clpt_engine::scenario::RealSteering::Model,
                },
                transect_end,
            })?,
            (_, true) => match seed {
                Some(seed) => field_cmd::one_seed(seed, &subtidal_sigma)?,
                None => field_cmd::many_seeds(
                    seeds.unwrap_or(clpt_engine::studies::field::DEFAULT_SEEDS),
                    &subtidal_sigma,
                )?,
            },
        }),
        Command::Map {
            scenario,
            cells,
            extent,
            metric,
            vary_goal,
            bias_std_m_s,
            members,
            seed,
            threads,
            format,
            output,
        } => {
            let s = load_scenario(&scenario)?;
            let resources = flow_cmd::resources_for(&s, &scenario, &land)?;
            let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            if !(1..=1024).contains(&threads) {
                return Err(format!("--threads must be in [1, 1024], got {threads}"));
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| e.to_string())?;
            let args = map_cmd::MapArgs {
                cells,
                extent,
                metric,
                vary_goal,
                bias_std_m_s,
                members,
                seed,
                png: format == MapFormat::Png,
                output: output.clone(),
            };
            let (csv, summary) = pool.install(|| map_cmd::run_map(&s, &args, &resources))?;
            eprintln!("clpt map: {summary}");
            match (csv, output) {
                (Some(text), Some(path)) => std::fs::write(&path, text).map_err(|e| format!("{path}: {e}")),
                (Some(text), None) => emit(&text),
                (None, _) => Ok(()),
            }
        }
        Command::Estimate {
            scenario,
            estimator,
            gm_std_m_s,
            gm_tau_h,
        } => {
            let estimator = match estimator {
                EstimatorKind::Constant => clpt_engine::estimation::shown::Estimator::Constant,
                EstimatorKind::GaussMarkov => clpt_engine::estimation::shown::Estimator::GaussMarkov {
                    std_m_s: gm_std_m_s,
                    tau_s: gm_tau_h * 3600.0,
                },
            };
            let out = reports::estimate(&load_scenario(&scenario)?, &scenario, estimator)?;
            emit(&format!(
                "{}\n",
                serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?
            ))
        }
        Command::Harmonics {
            which:
                Harmonics::Fit {
                    series,
                    constituents,
                    format: FitFormat::Json,
                },
        } => {
            let text = clpt_cli::io::read_input(&series)?;
            let out = reports::harmonics_fit(&text, &series, &constituents)?;
            emit(&format!(
                "{}\n",
                serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?
            ))
        }
        Command::Glider { which } => emit(&glider_cmd::run(which)?),
        Command::Flow { which } => flow_cmd::run(which),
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

/// The bias models `clpt estimate` offers.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum EstimatorKind {
    /// A constant bias: Gauss–Newton on the simulation.
    Constant,
    /// A Gauss–Markov bias (`--gm-std-m-s`, `--gm-tau-h`): the Kalman filter of the dives.
    GaussMarkov,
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
        "workload": "docs/benchmark.md ensemble: tidal F_M, constant bias per vehicle, RK4, dt 60 s, 24 h",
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
