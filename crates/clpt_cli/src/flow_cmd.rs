//! `clpt flow inspect|sample`: what an ocean-model NetCDF file holds, and its
//! velocity at given times and places (the contract is in docs/netcdf.md, "CLI").

use clap::{Subcommand, ValueEnum};
use clpt_engine::Scenario;
use clpt_engine::simulation::simulate::{Run, simulate_prepared};
use clpt_ocean::{Inspection, Layer, OceanError, OceanFile};

/// The `flow` subcommands.
#[derive(Subcommand)]
pub enum Flow {
    /// What was found in a NetCDF file and why: velocity variables, grid, lon/lat bounds, times, layers, land, warnings.
    Inspect {
        /// The NetCDF file (NetCDF-3 or NetCDF-4).
        file: String,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: InspectFormat,
        /// The eastward (or grid x) velocity variable, overriding the discovery (with --v).
        #[arg(long)]
        u: Option<String>,
        /// The northward (or grid y) velocity variable (with --u).
        #[arg(long)]
        v: Option<String>,
    },
    /// Sample the velocity at the points of a CSV (`t_unix_s,lat_deg,lon_deg`); prints them with `u_m_s,v_m_s`
    /// (eastward, northward), empty on land, outside the grid or outside the file's times.
    Sample {
        /// The NetCDF file.
        file: String,
        /// CSV with the header `t_unix_s,lat_deg,lon_deg` (seconds since 1970-01-01T00:00:00Z, degrees).
        #[arg(long)]
        points: String,
        /// `surface`, `depth-average` or `depth:<m>`.
        #[arg(long, default_value = "surface")]
        layer: String,
        /// The eastward (or grid x) velocity variable, overriding the discovery (with --v).
        #[arg(long)]
        u: Option<String>,
        /// The northward (or grid y) velocity variable (with --u).
        #[arg(long)]
        v: Option<String>,
        /// Output format (CSV only).
        #[arg(long, value_enum, default_value = "csv")]
        format: SampleFormat,
    },
}

/// Output of `flow inspect`.
#[derive(Clone, Copy, ValueEnum)]
pub enum InspectFormat {
    /// Lines of text.
    Text,
    /// One JSON object.
    Json,
}

/// Output of `flow sample`.
#[derive(Clone, Copy, ValueEnum)]
pub enum SampleFormat {
    /// `t_unix_s,lat_deg,lon_deg,u_m_s,v_m_s`.
    Csv,
}

/// Runs a `flow` subcommand.
pub fn run(cmd: Flow) -> Result<(), String> {
    match cmd {
        Flow::Inspect { file, format, u, v } => {
            let f = open(&file)?;
            let info = f
                .inspect_with(u.as_deref(), v.as_deref())
                .map_err(|e| format!("{file}: {e}"))?;
            match format {
                InspectFormat::Json => {
                    let text = serde_json::to_string_pretty(&info).map_err(|e| e.to_string())?;
                    crate::io::emit(&format!("{text}\n"))
                }
                InspectFormat::Text => crate::io::emit(&inspection_text(&file, &info)),
            }
        }
        Flow::Sample {
            file,
            points,
            layer,
            u,
            v,
            format: SampleFormat::Csv,
        } => sample(&file, &points, &layer, u, v),
    }
}

/// Reads and opens a NetCDF file.
fn open(path: &str) -> Result<OceanFile, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    OceanFile::from_bytes(&bytes).map_err(|e| format!("{path}: {e}"))
}

fn inspection_text(file: &str, i: &Inspection) -> String {
    let mut s = format!("{file}: {}\n", i.format);
    let p = &i.velocity;
    s += &format!(
        "velocity: {}/{} (found by {}; {})\n",
        p.u,
        p.v,
        p.found_by,
        match p.relative {
            clpt_ocean::Relative::EastNorth => "eastward/northward",
            clpt_ocean::Relative::Grid => "grid-relative, rotated to east/north",
        }
    );
    if let Some(b) = &i.barotropic {
        s += &format!("barotropic: {}/{} (found by {})\n", b.u, b.v, b.found_by);
    }
    let g = &i.grid;
    s += &format!(
        "grid: {}, {} × {} nodes (ny × nx), {}/{}\n",
        g.kind.describe(),
        g.ny,
        g.nx,
        g.lat_variable,
        g.lon_variable
    );
    s += &format!(
        "bounds: lon {} to {} °E, lat {} to {} °N\n",
        g.lon_min_deg, g.lon_max_deg, g.lat_min_deg, g.lat_max_deg
    );
    let t = &i.times;
    match (&t.first, &t.last) {
        (Some(a), Some(b)) => {
            s += &format!(
                "times: {} from {a} to {b}, step {} ({} calendar{})\n",
                t.count,
                t.step.as_deref().unwrap_or("none (steady)"),
                t.calendar,
                t.units.as_deref().map(|u| format!(", units {u:?}")).unwrap_or_default()
            );
        }
        _ => s += "times: none (steady)\n",
    }
    for l in &i.layers {
        s += &format!("layer {}: {}\n", l.name, l.detail);
    }
    s += &format!(
        "land: {:.1} % of the nodes ({})\n",
        100.0 * i.land.fraction,
        i.land.from
    );
    for w in &i.warnings {
        s += &format!("warning: {w}\n");
    }
    for n in &i.notes {
        s += &format!("note: {n}\n");
    }
    s
}

fn sample(file: &str, points: &str, layer: &str, u: Option<String>, v: Option<String>) -> Result<(), String> {
    let layer: Layer = layer.parse().map_err(|e: OceanError| e.to_string())?;
    let text = crate::io::read_input(points)?;
    let rows = clpt_engine::base::table::read_numeric(
        &text,
        points,
        &["t_unix_s", "lat_deg", "lon_deg"],
        "t_unix_s,lat_deg,lon_deg",
    )
    .map_err(|e| e.to_string())?;
    for (line, r) in &rows {
        if r[1].abs() > 90.0 {
            return Err(format!("{points}, line {line}: lat_deg {} must be in [-90, 90]", r[1]));
        }
    }
    let f = open(file)?;
    let points: Vec<[f64; 3]> = rows.iter().map(|(_, r)| [r[0], r[1], r[2]]).collect();
    let velocities = sample_points(&f, &points, layer, u, v).map_err(|e| format!("{file}: {e}"))?;
    let mut out = String::from("t_unix_s,lat_deg,lon_deg,u_m_s,v_m_s\n");
    for ((_, r), vel) in rows.iter().zip(velocities) {
        out += &match vel {
            Some((u, v)) => format!("{},{},{},{u},{v}\n", r[0], r[1], r[2]),
            None => format!("{},{},{},,\n", r[0], r[1], r[2]),
        };
    }
    crate::io::emit(&out)
}

/// The velocity (east, north, m/s) of a model at each point `[t_unix_s,
/// lat_deg, lon_deg]`, `None` on land, outside the grid or outside the
/// model's times; only the box and the time window of the points are read.
pub fn sample_points(
    f: &OceanFile,
    points: &[[f64; 3]],
    layer: Layer,
    u: Option<String>,
    v: Option<String>,
) -> Result<Vec<Option<(f64, f64)>>, OceanError> {
    let points: Vec<(f64, f64, f64)> = points.iter().map(|r| (r[0], r[1], r[2])).collect();
    f.velocities_at(layer, u, v, &points)
}

/// The resources of a scenario: the NetCDF files it references (paths
/// relative to the scenario file; to the working directory for `-`), and the
/// land of `with` (`--land`).
pub fn resources_for(
    s: &Scenario,
    scenario_path: &str,
    with: &clpt_engine::Resources,
) -> Result<clpt_engine::Resources, String> {
    let base = match std::path::Path::new(scenario_path).parent() {
        Some(p) if scenario_path != "-" => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mut resources = clpt_ocean::resolve(s, &mut |p: &str| {
        let full = base.join(p);
        std::fs::read(&full).map_err(|e| format!("{}: {e}", full.display()))
    })
    .map_err(|e| format!("{scenario_path}: {e}"))?;
    resources.land.clone_from(&with.land);
    Ok(resources)
}

/// Simulates a scenario with its resources (see [`resources_for`]).
pub fn simulate_scenario(s: &Scenario, scenario_path: &str, with: &clpt_engine::Resources) -> Result<Run, String> {
    let resources = resources_for(s, scenario_path, with)?;
    let prepared = s
        .prepare_with(&resources)
        .map_err(|e| format!("{scenario_path}: {e}"))?;
    simulate_prepared(&prepared).map_err(|e| e.to_string())
}
