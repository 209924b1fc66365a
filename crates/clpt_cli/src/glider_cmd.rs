//! `clpt glider …`: read real glider deployments (IOOS glider DAC NetCDF,
//! ERDDAP CSV, Slocum `.dba` and binary files with their sensor-list caches) and print their fixes and depth-averaged
//! currents, or the flow error of those currents against a model
//! (`DAC − F_M`). The formats and rules are in `docs/glider-files.md`.

use clap::{Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

/// The `glider` subcommands.
#[derive(Subcommand)]
pub enum GliderCommand {
    /// Read glider files (NGDAC NetCDF, ERDDAP CSV, Slocum .dba, Slocum binary .sbd/.tbd/.dbd/…
    /// and compressed .scd/.tcd/.dcd/…) as one deployment: fixes and depth-averaged currents
    /// sorted by time, duplicates across files removed, unreadable files skipped with a warning.
    Read {
        /// Files, or directories whose glider files are read (by name: .nc, .nc4, .cdf, .csv,
        /// .dba, the Slocum binary endings and .cac/.ccc caches); not recursively.
        #[arg(required = true)]
        files: Vec<String>,
        /// The folder of the Slocum sensor-list caches (<crc>.cac, .ccc) that factored binary
        /// files name (default: a cache/ folder in or beside the files' folder, then that folder).
        #[arg(long)]
        cache: Option<String>,
        /// Write the Slocum binary files as .dba text instead (each segment's flight and science
        /// files merged by time), as dbd2asc would.
        #[arg(long)]
        dba: bool,
        /// Output format.
        #[arg(long, value_enum, default_value = "json")]
        format: GliderFormat,
        /// Also print every position along the segments (`"positions"`).
        #[arg(long)]
        positions: bool,
    },
    /// The flow error at the glider: each depth-averaged current minus the model's current where
    /// and when it is referred to (DAC − F_M), as the `t_s,u,v` CSV the harmonic analysis reads, or JSON.
    FlowError {
        /// Glider files or directories, as for `read`.
        #[arg(required = true)]
        files: Vec<String>,
        /// The model: an ocean-model NetCDF file (its `--layer`), or a scenario JSON (its F_M;
        /// it needs an `origin`, and a `start_time` or `--start`).
        #[arg(long)]
        model: String,
        /// The NetCDF model's layer: surface, depth-average or depth:<m> (a glider's current is a depth average).
        #[arg(long, default_value = "depth-average")]
        layer: String,
        /// The NetCDF model's eastward velocity variable (with --v), overriding the discovery.
        #[arg(long, requires = "v")]
        u: Option<String>,
        /// The NetCDF model's northward velocity variable (with --u).
        #[arg(long, requires = "u")]
        v: Option<String>,
        /// The time that is t_s = 0, ISO 8601 (default: the scenario's start_time, else the first current's time).
        #[arg(long)]
        start: Option<String>,
        /// Output format.
        #[arg(long, value_enum, default_value = "csv")]
        format: FlowErrorFormat,
    },
}

/// Output formats of `clpt glider flow-error`.
#[derive(Clone, Copy, ValueEnum)]
pub enum FlowErrorFormat {
    /// `t_s,u,v` (m/s; t_s from the start), the flow-error series the harmonic analysis and the app read.
    Csv,
    /// `{"start_time", "samples": [{t_unix_s, lat_deg, lon_deg, dac_u_m_s, …, u_m_s, v_m_s}], "mean_m_s", "rms_m_s", "skipped", "warnings"}`.
    Json,
}

/// Output formats of `clpt glider read`.
#[derive(Clone, Copy, ValueEnum)]
pub enum GliderFormat {
    /// `{"fixes": [...], "currents": [...], "waypoints": [...], "warnings": [...]}`.
    Json,
}

/// File-name endings read from a directory.
const GLIDER_ENDINGS: [&str; 19] = [
    ".nc", ".nc4", ".cdf", ".csv", ".dba", ".sbd", ".tbd", ".dbd", ".ebd", ".mbd", ".nbd", ".scd", ".tcd", ".dcd",
    ".ecd", ".mcd", ".ncd", ".cac", ".ccc",
];

/// The caches of a folder: its `.cac`/`.ccc` files, read into `cache`; how many.
fn add_caches(dir: &Path, cache: &mut clpt_glider::SensorCache) -> Result<usize, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut n = 0;
    for p in entries.filter_map(|e| e.ok().map(|e| e.path())) {
        let name = p.display().to_string();
        if p.is_file() && clpt_glider::slocum::is_cache_name(&name) {
            let bytes = std::fs::read(&p).map_err(|e| format!("{name}: {e}"))?;
            cache.add(&name, &bytes).map_err(|e| e.to_string())?;
            n += 1;
        }
    }
    Ok(n)
}

/// The sensor-list caches for `paths`: those of `dir` when given, else of a
/// `cache/` folder in each file's folder, of one beside that folder (a
/// dockserver's `from-glider/` and `cache/`), and of the file's own folder.
fn caches_for(paths: &[PathBuf], dir: Option<&str>) -> Result<clpt_glider::SensorCache, String> {
    let mut cache = clpt_glider::SensorCache::new();
    if let Some(d) = dir {
        if add_caches(Path::new(d), &mut cache)? == 0 {
            return Err(format!(
                "{d}: --cache names a folder without sensor-list caches (.cac, .ccc)"
            ));
        }
        return Ok(cache);
    }
    let mut folders: Vec<PathBuf> = paths
        .iter()
        .map(|p| p.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf))
        .map(|p| {
            if p.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                p
            }
        })
        .collect();
    folders.sort();
    folders.dedup();
    for f in folders {
        let beside = f.parent().map(|p| p.join("cache"));
        for d in [Some(f.join("cache")), beside, Some(f)].into_iter().flatten() {
            if d.is_dir() {
                // A folder that cannot be listed only loses its caches: a file that needs one says so.
                let _ = add_caches(&d, &mut cache);
            }
        }
    }
    Ok(cache)
}

/// The files to read — each file argument, and the glider files of each
/// directory argument (sorted by name) — and a warning per directory with skipped files.
fn expand(args: &[String]) -> Result<(Vec<PathBuf>, Vec<String>), String> {
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for a in args {
        let p = Path::new(a);
        let meta = std::fs::metadata(p).map_err(|e| format!("{a}: {e}"))?;
        if meta.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| format!("{a}: {e}"))?
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .filter(|f| f.is_file())
                .filter(|f| !f.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
                .collect();
            let all = files.len();
            files.retain(|f| {
                let n = f
                    .file_name()
                    .map(|n| n.to_string_lossy().to_ascii_lowercase())
                    .unwrap_or_default();
                GLIDER_ENDINGS.iter().any(|e| n.ends_with(e))
            });
            if files.is_empty() {
                return Err(format!(
                    "{a}: the directory has no glider files (by name: {})",
                    GLIDER_ENDINGS.join(", ")
                ));
            }
            if files.len() < all {
                warnings.push(format!(
                    "{a}: skipped {} files that are not glider files by name ({})",
                    all - files.len(),
                    GLIDER_ENDINGS.join(", ")
                ));
            }
            files.sort();
            out.extend(files);
        } else {
            out.push(p.to_path_buf());
        }
    }
    Ok((out, warnings))
}

/// Files read: their paths, their names and bytes, and the directories' warnings.
type Loaded = (Vec<PathBuf>, Vec<(String, Vec<u8>)>, Vec<String>);

/// The files of `args` (each file, and the glider files of each directory), read.
fn load(args: &[String]) -> Result<Loaded, String> {
    let (paths, warnings) = expand(args)?;
    let mut loaded = Vec::with_capacity(paths.len());
    for p in &paths {
        let name = p.display().to_string();
        let bytes = std::fs::read(p).map_err(|e| format!("{name}: {e}"))?;
        loaded.push((name, bytes));
    }
    Ok((paths, loaded, warnings))
}

/// Reads the glider files of `args` as one deployment, with the sensor-list
/// caches of `cache_dir` (default: beside the files); the warnings include the directories'.
pub(crate) fn read_deployment(args: &[String], cache_dir: Option<&str>) -> Result<clpt_glider::Deployment, String> {
    let (paths, loaded, warnings) = load(args)?;
    let cache = caches_for(&paths, cache_dir)?;
    let mut d = clpt_glider::read_files_with(loaded.iter().map(|(n, b)| (n.as_str(), b.as_slice())), &cache)
        .map_err(|e| e.to_string())?;
    let mut all = warnings;
    all.append(&mut d.warnings);
    d.warnings = all;
    Ok(d)
}

/// The Slocum binary files of `args` as `.dba` text: one block per segment,
/// its flight and science files merged by time, in the order of the files.
fn slocum_dba(args: &[String], cache_dir: Option<&str>) -> Result<String, String> {
    use clpt_glider::slocum;
    let (paths, loaded, _) = load(args)?;
    let cache = caches_for(&paths, cache_dir)?;
    let mut decoded = Vec::new();
    for (name, bytes) in &loaded {
        if slocum::is_cache_name(name) {
            continue;
        }
        if !(slocum::is_plain_binary(bytes) || slocum::is_compressed_binary(bytes)) {
            return Err(format!(
                "{name}: --dba writes Slocum binary files only (this is not one)"
            ));
        }
        let b = slocum::read_binary(name, bytes, &cache).map_err(|e| e.to_string())?;
        decoded.push((name.clone(), b));
    }
    let segments = slocum::segments(decoded);
    if segments.is_empty() {
        return Err("no Slocum binary files to write as .dba".into());
    }
    let mut out = String::new();
    for segment in segments {
        for w in segment.warnings() {
            eprintln!("warning: {w}");
        }
        out.push_str(&segment.table().to_dba(&segment.name));
    }
    Ok(out)
}

/// Runs a `glider` subcommand; returns the text to print.
pub fn run(cmd: GliderCommand) -> Result<String, String> {
    match cmd {
        GliderCommand::Read {
            files,
            cache,
            dba: true,
            ..
        } => slocum_dba(&files, cache.as_deref()),
        GliderCommand::Read {
            files,
            format: GliderFormat::Json,
            positions,
            cache,
            dba: false,
        } => {
            let d = read_deployment(&files, cache.as_deref())?;
            let mut out = serde_json::json!({
                "fixes": d.fixes,
                "currents": d.currents,
                "waypoints": d.waypoints,
                "warnings": d.warnings,
            });
            if positions {
                out["positions"] = serde_json::to_value(&d.positions).map_err(|e| e.to_string())?;
            }
            Ok(format!("{out}\n"))
        }
        GliderCommand::FlowError {
            files,
            model,
            layer,
            u,
            v,
            start,
            format,
        } => flow_error_report(&files, &model, None, &layer, u, v, start.as_deref(), format),
    }
}

/// `glider flow-error`: the currents of `files` against the model — `open`
/// when given (a model already open, `label` naming it), else the NetCDF file
/// or scenario JSON at `label` — as the chosen format's text.
#[allow(clippy::too_many_arguments)]
pub fn flow_error_report(
    files: &[String],
    label: &str,
    open: Option<&clpt_ocean::OceanFile>,
    layer: &str,
    u: Option<String>,
    v: Option<String>,
    start: Option<&str>,
    format: FlowErrorFormat,
) -> Result<String, String> {
    let d = read_deployment(files, None)?;
    if d.currents.is_empty() {
        return Err("the glider files hold no depth-averaged currents (u, v with time_uv, lat_uv, lon_uv)".into());
    }
    let start_unix_s = match start {
        Some(t) => Some(
            clpt_glider::times::unix_from_iso8601(t)
                .ok_or_else(|| format!("--start: {t:?} is not an ISO 8601 date-time such as 2026-12-01T06:00:00Z"))?,
        ),
        None => None,
    };
    let (fe, t0) = match open {
        Some(file) => (
            against_model(label, file, layer, u, v, &d.currents)?,
            start_unix_s.unwrap_or(d.currents[0].t_unix_s),
        ),
        None => {
            let bytes = std::fs::read(label).map_err(|e| format!("{label}: {e}"))?;
            if clpt_glider::ngdac::looks_like_netcdf(&bytes) {
                let fe = against_netcdf(label, &bytes, layer, u, v, &d.currents)?;
                (fe, start_unix_s.unwrap_or(d.currents[0].t_unix_s))
            } else {
                against_scenario(label, &d.currents, start_unix_s)?
            }
        }
    };
    match format {
        FlowErrorFormat::Csv => {
            for w in d.warnings.iter().chain(&fe.skipped) {
                eprintln!("warning: {w}");
            }
            Ok(fe.to_csv(t0))
        }
        FlowErrorFormat::Json => {
            let out = serde_json::json!({
                "start_time": clpt_glider::times::iso8601_from_unix(t0),
                "samples": fe.samples,
                "mean_m_s": fe.mean_m_s().map(|(u, v)| [u, v]),
                "rms_m_s": fe.rms_m_s(),
                "skipped": fe.skipped,
                "warnings": d.warnings,
            });
            Ok(format!("{out}\n"))
        }
    }
}

/// The flow error against an ocean-model file's layer, read over the currents' box and times only.
pub(crate) fn against_netcdf(
    path: &str,
    bytes: &[u8],
    layer: &str,
    u: Option<String>,
    v: Option<String>,
    currents: &[clpt_glider::Current],
) -> Result<clpt_glider::FlowError, String> {
    let file = clpt_ocean::OceanFile::from_bytes(bytes).map_err(|e| format!("{path}: {e}"))?;
    against_model(path, &file, layer, u, v, currents)
}

/// The flow error against an open model's layer, read over the currents' box and times only.
fn against_model(
    path: &str,
    file: &clpt_ocean::OceanFile,
    layer: &str,
    u: Option<String>,
    v: Option<String>,
    currents: &[clpt_glider::Current],
) -> Result<clpt_glider::FlowError, String> {
    let layer: clpt_ocean::Layer = layer
        .parse()
        .map_err(|e: clpt_ocean::OceanError| format!("--layer: {e}"))?;
    let points: Vec<(f64, f64, f64)> = currents.iter().map(|c| (c.t_unix_s, c.lat_deg, c.lon_deg)).collect();
    let values = file
        .velocities_at(layer, u, v, &points)
        .map_err(|e| format!("{path}: {e}"))?;
    let mut at = values.into_iter();
    Ok(clpt_glider::flow_error(currents, |_| {
        at.next()
            .flatten()
            .ok_or_else(|| format!("{path} has no current there (land, outside the grid or its times)"))
    }))
}

/// The flow error against a scenario's F_M, with the currents placed about its
/// `origin` and timed from `start` (else its `start_time`). Returns the start too.
fn against_scenario(
    path: &str,
    currents: &[clpt_glider::Current],
    start_unix_s: Option<f64>,
) -> Result<(clpt_glider::FlowError, f64), String> {
    let s = crate::io::load_scenario(path)?;
    let origin = s
        .origin
        .ok_or_else(|| format!("{path}: origin: the scenario needs one to place the glider's lat/lon currents"))?;
    let t0 = match start_unix_s {
        Some(t) => t,
        None => s
            .start_time_utc()
            .map_err(|e| format!("{path}: {e}"))?
            .map(|t| t.unix_timestamp_nanos() as f64 * 1e-9)
            .ok_or_else(|| {
                format!("{path}: start_time: the scenario needs one (or give --start) to time the currents")
            })?,
    };
    let resources = crate::flow_cmd::resources_for(&s, path, &clpt_engine::Resources::default())?;
    let prepared = s.prepare_with(&resources).map_err(|e| format!("{path}: {e}"))?;
    Ok((against_prepared(&prepared, origin, t0, currents, path), t0))
}

/// The flow error against a prepared scenario's F_M: each current placed about
/// `origin` and timed from `t0_unix_s`; a skipped one's reason starts with `what`.
pub(crate) fn against_prepared(
    prepared: &clpt_engine::scenario::Prepared,
    origin: clpt_engine::base::geom::GeoOrigin,
    t0_unix_s: f64,
    currents: &[clpt_glider::Current],
    what: &str,
) -> clpt_glider::FlowError {
    clpt_glider::flow_error(currents, |c| {
        prepared
            .flow
            .velocity_where_known(origin.local_from_lat_lon(c.lat_deg, c.lon_deg), c.t_unix_s - t0_unix_s)
            .map(|v| (v.x, v.y))
            .map_err(|why| format!("{what}: {why}"))
    })
}
