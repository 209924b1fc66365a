//! The fuzz targets: one per parser a user reaches, each with its seeds (the
//! project's own test files and presets), its format's tokens and a check.
//! A check returns `Err` when an accepted input breaks an invariant of the
//! parsed value (a round trip that changes it, times out of order, a value
//! that is not finite); a refusal is fine, a panic is a bug.

use clpt_engine::base::geom::{GeoOrigin, Vec2};
use clpt_engine::estimation::harmonics::{self, Series};
use clpt_engine::estimation::track;
use clpt_engine::export::share;
use clpt_engine::flows::flow::{GriddedFlow, ModelFlow, ModelFlowField, OutsidePolicy};
use clpt_engine::{Scenario, presets};
use clpt_ocean::load::{LoadOptions, OceanFile};
use std::path::Path;

/// One fuzz target.
pub struct Target {
    /// The name on the command line and in `fuzz/regressions/<name>/`.
    pub name: &'static str,
    /// What it feeds the input to.
    pub about: &'static str,
    /// Seed files and folders, relative to the repository root.
    pub seed_paths: &'static [&'static str],
    /// Seeds made in code (presets, their links, a small grid).
    pub extra_seeds: fn() -> Vec<Vec<u8>>,
    /// The format's tokens, for the dictionary moves.
    pub dictionary: &'static [&'static [u8]],
    /// Parses the input and checks what was accepted: `Ok` with the outcome (the
    /// refusal's message, or "accepted"), `Err` with the invariant broken.
    pub check: fn(&[u8]) -> Result<String, String>,
}

const JSON_TOKENS: &[&[u8]] = &[
    b"{",
    b"}",
    b"[",
    b"]",
    b"\"",
    b":",
    b",",
    b"null",
    b"true",
    b"-",
    b"\"kind\"",
    b"\"constant\"",
    b"\"tidal\"",
    b"\"gridded\"",
    b"\"netcdf\"",
    b"\"harmonic\"",
    b"\"gauss_markov\"",
    b"\"speed\"",
    b"\"goal\"",
    b"\"start\"",
    b"\"dt_s\"",
    b"\"duration_s\"",
    b"\"origin\"",
    b"\"transect_end\"",
    b"\"surfacing_period_s\"",
    b"\\u0000",
];
const CSV_TOKENS: &[&[u8]] = &[
    b",",
    b"\n",
    b"\r\n",
    b"\"",
    b"\xef\xbb\xbf",
    b"t_s",
    b"x_m",
    b"y_m",
    b"lat_deg",
    b"lon_deg",
    b"u",
    b"v",
    b"NaN",
    b"inf",
    b"time",
    b"latitude",
    b"longitude",
    b"time_uv",
    b"lat_uv",
    b"lon_uv",
    b"2026-12-01T06:00:00Z",
    b"UTC",
];
const SLOCUM_TOKENS: &[&[u8]] = &[
    b"dbd_label:    DBD(dinkum_binary_data)file\n",
    b"encoding_ver:    5\n",
    b"num_ascii_tags:    14\n",
    b"sensors_per_cycle:    ",
    b"state_bytes_per_cycle:    ",
    b"total_num_sensors:    ",
    b"sensor_list_factored:    0\n",
    b"sensor_list_factored:    1\n",
    b"sensor_list_crc:    093bd5ed\n",
    b"s: T    0    0 8 m_present_time timestamp\n",
    b"s: F    1   -1 4 m_depth m\n",
    b"sa\x12\x34\x42\xf6\xe9\x79\x41\x9d\x6f\x34\x54\x7e\x69\xad",
    b"d",
    b"X",
    b"\xaa\xaa",
    b"\x55",
    b"\x00\x00",
    b"\xff\xff",
];

const GLIDER_TEXT_TOKENS: &[&[u8]] = &[
    b",",
    b"\n",
    b" ",
    b"\"",
    b"NaN",
    b"time",
    b"latitude",
    b"longitude",
    b"time_uv",
    b"lat_uv",
    b"lon_uv",
    b"u",
    b"v",
    b"UTC",
    b"degrees_north",
    b"2026-12-01T06:00:00Z",
    b"m_present_time",
    b"m_gps_lat",
    b"m_gps_lon",
    b"m_water_vx",
    b"m_water_vy",
    b"sensors_per_cycle:",
    b"num_label_lines:",
    b"3324.000",
    b"-7833.000",
    b"69696969",
];
const NETCDF_TOKENS: &[&[u8]] = &[
    b"CDF\x01",
    b"CDF\x02",
    b"\x89HDF\r\n\x1a\n",
    b"\x00\x00\x00\x0a",
    b"\x00\x00\x00\x0b",
    b"\x00\x00\x00\x0c",
    b"\x00\x00\x00\x00",
    b"\xff\xff\xff\xff",
    b"units",
    b"_FillValue",
    b"scale_factor",
    b"add_offset",
    b"time",
    b"seconds since 1970-01-01",
    b"days since 1950-01-01 00:00:00",
    b"degrees_north",
    b"degrees_east",
    b"m s-1",
    b"eastward_sea_water_velocity",
];

/// Every target.
pub fn all() -> Vec<Target> {
    vec![
        Target {
            name: "scenario_json",
            about: "Scenario::from_json, its round trip, prepare and a short run",
            seed_paths: &["assets/scenario-simulation-1.json"],
            extra_seeds: preset_json,
            dictionary: JSON_TOKENS,
            check: scenario_json,
        },
        Target {
            name: "link_fragment",
            about: "share::scenario_from_fragment (the #s1.… of a link; most inputs are its JSON payload) and its round trip",
            seed_paths: &[],
            extra_seeds: preset_fragments,
            dictionary: &[b"s1.", b"#", b"-", b"_", b"=", b"%20"],
            check: link_fragment,
        },
        Target {
            name: "track_csv",
            about: "track::read_track (t_s,x_m,y_m and t_s,lat_deg,lon_deg)",
            seed_paths: &["assets/glider-track.csv"],
            extra_seeds: local_track,
            dictionary: CSV_TOKENS,
            check: track_csv,
        },
        Target {
            name: "flow_error_csv",
            about: "harmonics::Series::from_csv (t_s,u,v) and the harmonic fit the app runs on it",
            seed_paths: &["assets/flow-error-7d.csv"],
            extra_seeds: Vec::new,
            dictionary: CSV_TOKENS,
            check: flow_error_csv,
        },
        Target {
            name: "gridded_csv",
            about: "GriddedFlow::from_csv (t_s,x_m,y_m,u,v), prepared as a scenario's model flow",
            seed_paths: &[],
            extra_seeds: small_grid,
            dictionary: CSV_TOKENS,
            check: gridded_csv,
        },
        Target {
            name: "netcdf_model",
            about: "clpt_ocean: OceanFile::from_bytes, load, to_gridded",
            seed_paths: &["crates/clpt_ocean/tests/data"],
            extra_seeds: Vec::new,
            dictionary: NETCDF_TOKENS,
            check: netcdf_model,
        },
        Target {
            name: "glider_netcdf",
            about: "clpt_glider::read_file on NGDAC profile files",
            seed_paths: &[
                "crates/clpt_glider/tests/data/ngdac",
                "crates/clpt_glider/tests/data/made",
            ],
            extra_seeds: Vec::new,
            dictionary: NETCDF_TOKENS,
            check: glider_netcdf,
        },
        Target {
            name: "glider_text",
            about: "clpt_glider::read_file on ERDDAP CSV and Slocum .dba text",
            seed_paths: &["crates/clpt_glider/tests/data/text"],
            extra_seeds: Vec::new,
            dictionary: GLIDER_TEXT_TOKENS,
            check: glider_text,
        },
        Target {
            name: "glider_slocum",
            about: "clpt_glider: Slocum binary files (plain and LZ4-compressed) and their sensor-list caches",
            seed_paths: &[
                "crates/clpt_glider/tests/data/slocum/amadeus-2014-204-05-000.sbd",
                "crates/clpt_glider/tests/data/slocum/amadeus-2014-204-05-001.tbd",
                "crates/clpt_glider/tests/data/slocum/hal_1002-2024-183-4-6.tbd",
                "crates/clpt_glider/tests/data/slocum/02450133.tcd",
            ],
            extra_seeds: Vec::new,
            dictionary: SLOCUM_TOKENS,
            check: glider_slocum,
        },
    ]
}

/// The target called `name`.
pub fn by_name(name: &str) -> Option<Target> {
    all().into_iter().find(|t| t.name == name)
}

/// The seed inputs of `target`: its files under `root` (folders read one level deep,
/// READMEs and scripts left out) and those made in code.
pub fn seeds(target: &Target, root: &Path) -> Result<Vec<Vec<u8>>, String> {
    let mut out = Vec::new();
    for rel in target.seed_paths {
        let path = root.join(rel);
        let files: Vec<_> = if path.is_dir() {
            let mut entries: Vec<_> = std::fs::read_dir(&path)
                .map_err(|e| format!("{}: {e}", path.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file() && !matches!(p.extension().and_then(|e| e.to_str()), Some("md" | "py" | "json"))
                })
                .collect();
            entries.sort();
            entries
        } else {
            vec![path]
        };
        for file in files {
            out.push(std::fs::read(&file).map_err(|e| format!("{}: {e}", file.display()))?);
        }
    }
    out.extend((target.extra_seeds)());
    if out.is_empty() {
        return Err(format!("{}: no seeds", target.name));
    }
    Ok(out)
}

fn preset_json() -> Vec<Vec<u8>> {
    presets::all()
        .into_iter()
        .map(|(_, s)| s.to_json_pretty().into_bytes())
        .collect()
}

/// The presets' link payloads (compact JSON), and two whole fragments.
fn preset_fragments() -> Vec<Vec<u8>> {
    let mut out: Vec<Vec<u8>> = presets::all()
        .into_iter()
        .filter_map(|(_, s)| serde_json::to_vec(&s).ok())
        .collect();
    out.extend(
        presets::all()
            .into_iter()
            .take(2)
            .map(|(_, s)| share::fragment_from_scenario(&s).into_bytes()),
    );
    out
}

fn local_track() -> Vec<Vec<u8>> {
    vec![b"t_s,x_m,y_m\n0,0,0\n\n3600,1200.5,-30\r\n7200,\"2400\",-61\n".to_vec()]
}

fn small_grid() -> Vec<Vec<u8>> {
    let mut text = String::from("t_s,x_m,y_m,u,v\n");
    for t in [0.0, 3600.0] {
        for y in [-5000.0, 0.0, 5000.0] {
            for x in [-5000.0, 0.0, 5000.0] {
                text.push_str(&format!("{t},{x},{y},{},{}\n", 0.1 + x * 1e-6, -0.05 + y * 1e-6));
            }
        }
    }
    vec![text.into_bytes()]
}

const ACCEPTED: &str = "accepted";

/// The input as text, or the outcome of a parser that takes text only.
fn text(input: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(input).map_err(|_| NOT_TEXT.to_string())
}

const NOT_TEXT: &str = "not UTF-8";

fn finite(v: Vec2, what: &str) -> Result<(), String> {
    if v.x.is_finite() && v.y.is_finite() {
        Ok(())
    } else {
        Err(format!("{what} is not finite: [{}, {}]", v.x, v.y))
    }
}

/// Most integration steps a fuzzed scenario is run for (more would make the run the bottleneck).
const RUN_MAX_STEPS: f64 = 20_000.0;

/// A scenario that was accepted: it survives JSON and a link unchanged, and a short run stays finite.
fn accepted_scenario(s: &Scenario) -> Result<String, String> {
    let again = Scenario::from_json(&s.to_json_pretty()).map_err(|e| format!("its own JSON is refused: {e}"))?;
    if &again != s {
        return Err("the JSON round trip changed the scenario".into());
    }
    let linked = share::scenario_from_fragment(&share::fragment_from_scenario(s))
        .map_err(|e| format!("its own link is refused: {e}"))?;
    if &linked != s {
        return Err("the link round trip changed the scenario".into());
    }
    if s.duration_s / s.dt_s > RUN_MAX_STEPS {
        return Ok(format!("{ACCEPTED}, long"));
    }
    run_outcome(s)
}

/// Simulates an accepted scenario: its observed error must stay finite.
fn run_outcome(s: &Scenario) -> Result<String, String> {
    match clpt_engine::simulate(s) {
        Ok(run) => {
            for k in 0..run.len() {
                finite(run.err_obs(k), "the observed error")?;
            }
            Ok(format!("{ACCEPTED}, run"))
        }
        Err(e) => Ok(format!("{ACCEPTED}, run refused: {e}")),
    }
}

fn scenario_json(input: &[u8]) -> Result<String, String> {
    let Ok(text) = text(input) else {
        return Ok(NOT_TEXT.into());
    };
    match Scenario::from_json(text) {
        Ok(s) => accepted_scenario(&s),
        Err(e) => Ok(e.to_string()),
    }
}

fn link_fragment(input: &[u8]) -> Result<String, String> {
    // Mutated base64 rarely decodes: most inputs are the payload (JSON), encoded here as a link
    // would be; inputs that already look like a fragment go in as they are.
    let fragment = if input.starts_with(b"s1.") || input.starts_with(b"#") {
        let Ok(text) = text(input) else {
            return Ok(NOT_TEXT.into());
        };
        text.to_string()
    } else {
        use base64::Engine as _;
        format!("s1.{}", base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(input))
    };
    match share::scenario_from_fragment(&fragment) {
        Ok(s) => accepted_scenario(&s),
        Err(e) => Ok(e.to_string()),
    }
}

fn track_csv(input: &[u8]) -> Result<String, String> {
    let Ok(text) = text(input) else {
        return Ok(NOT_TEXT.into());
    };
    let origin = GeoOrigin {
        lat_deg: 33.4,
        lon_deg: -78.55,
    };
    let mut outcome = String::new();
    for origin in [None, Some(origin)] {
        match track::read_track(text, "fuzz.csv", origin) {
            Ok(fixes) => {
                for pair in fixes.windows(2) {
                    if pair[1].t_s.partial_cmp(&pair[0].t_s) != Some(std::cmp::Ordering::Greater) {
                        return Err(format!(
                            "fix times not increasing: {} then {}",
                            pair[0].t_s, pair[1].t_s
                        ));
                    }
                }
                for fix in &fixes {
                    finite(fix.position_m, "a fix")?;
                }
                outcome.push_str(ACCEPTED);
            }
            Err(e) => outcome.push_str(&e.to_string()),
        }
        outcome.push('|');
    }
    Ok(outcome)
}

fn flow_error_csv(input: &[u8]) -> Result<String, String> {
    let Ok(text) = text(input) else {
        return Ok(NOT_TEXT.into());
    };
    let series = match Series::from_csv(text, "fuzz.csv") {
        Ok(series) => series,
        Err(e) => return Ok(e.to_string()),
    };
    if series.t_s.len() != series.u.len() || series.u.len() != series.v.len() {
        return Err("columns of different lengths".into());
    }
    let names = series.auto_constituents();
    match harmonics::fit(&series, &names) {
        Ok(fit) => {
            for &t in series.t_s.iter().take(50) {
                finite(fit.value(t), "the fitted flow error")?;
            }
            Ok(format!("{ACCEPTED}, fitted {}", names.len()))
        }
        Err(e) => Ok(format!("{ACCEPTED}, fit refused: {e}")),
    }
}

fn gridded_csv(input: &[u8]) -> Result<String, String> {
    let Ok(text) = text(input) else {
        return Ok(NOT_TEXT.into());
    };
    let grid = match GriddedFlow::from_csv(text, "fuzz.csv") {
        Ok(grid) => grid,
        Err(e) => return Ok(e.to_string()),
    };
    let mut s = presets::preset("simulation-1").ok_or("no simulation-1 preset")?;
    s.model_flow = ModelFlow::Gridded(grid);
    s.start = [0.0, 0.0];
    s.goal = [1000.0, 1000.0];
    s.duration_s = 3600.0;
    if let Err(e) = s.prepare() {
        return Ok(format!("{ACCEPTED}, scenario refused: {e}"));
    }
    run_outcome(&s)
}

fn netcdf_model(input: &[u8]) -> Result<String, String> {
    let file = match OceanFile::from_bytes(input) {
        Ok(file) => file,
        Err(e) => return Ok(e.to_string()),
    };
    let field = match file.load(&LoadOptions::default()) {
        Ok(field) => field,
        Err(e) => return Ok(format!("{}: {e}", file.format_name())),
    };
    let n = field.slices().max(1) * field.ny * field.nx;
    if field.u_east_m_s.len() != n || field.v_north_m_s.len() != n {
        return Err(format!(
            "{} u and {} v values for {n} nodes",
            field.u_east_m_s.len(),
            field.v_north_m_s.len()
        ));
    }
    for pair in field.times_unix_s.windows(2) {
        if pair[1].partial_cmp(&pair[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(format!("times not increasing: {} then {}", pair[0], pair[1]));
        }
    }
    let (lon_min, lon_max, lat_min, lat_max) = field.bounds_deg();
    if ![lon_min, lon_max, lat_min, lat_max].iter().all(|b| b.is_finite()) {
        return Ok(format!("{ACCEPTED}, no finite bounds"));
    }
    let origin = GeoOrigin {
        lat_deg: ((lat_min + lat_max) / 2.0).clamp(-89.0, 89.0),
        lon_deg: (lon_min + lon_max) / 2.0,
    };
    let t0 = field.times_unix_s.first().copied().unwrap_or(0.0);
    match clpt_ocean::project::to_gridded(&field, &origin, t0, OutsidePolicy::Clamp) {
        Ok(grid) => {
            let flow = ModelFlowField::Gridded(std::sync::Arc::new(grid));
            let centre = Vec2::new(0.0, 0.0);
            let sample = flow.velocity(centre, 0.0);
            if !flow.is_land(centre) {
                finite(sample, "the velocity at the centre, in water")?;
            }
            Ok(format!("{ACCEPTED}, projected"))
        }
        Err(e) => Ok(format!("{ACCEPTED}, projection refused: {e}")),
    }
}

fn deployment(name: &str, input: &[u8]) -> Result<String, String> {
    let d = match clpt_glider::read_files_with([(name, input)], slocum_cache()) {
        Ok(d) => d,
        Err(e) => return Ok(e.to_string()),
    };
    for (what, list) in [("positions", &d.positions), ("fixes", &d.fixes)] {
        for pair in list.windows(2) {
            if pair[1]
                .t_unix_s
                .partial_cmp(&pair[0].t_unix_s)
                .is_none_or(|o| o == std::cmp::Ordering::Less)
            {
                return Err(format!(
                    "{what} not sorted by time: {} then {}",
                    pair[0].t_unix_s, pair[1].t_unix_s
                ));
            }
        }
        for p in list.iter() {
            if !(p.t_unix_s.is_finite() && (-90.0..=90.0).contains(&p.lat_deg) && (-180.0..=180.0).contains(&p.lon_deg))
            {
                return Err(format!("{what}: a position out of range: {p:?}"));
            }
        }
    }
    for c in &d.currents {
        if !(c.t_unix_s.is_finite() && c.u_m_s.is_finite() && c.v_m_s.is_finite()) {
            return Err(format!("a current that is not finite: {c:?}"));
        }
    }
    Ok(format!(
        "{ACCEPTED}, {} fixes {} currents {} warnings",
        d.fixes.len().min(3),
        d.currents.len().min(3),
        d.warnings.len().min(3)
    ))
}

fn glider_netcdf(input: &[u8]) -> Result<String, String> {
    deployment("fuzz.nc", input)
}

fn glider_text(input: &[u8]) -> Result<String, String> {
    Ok(format!(
        "{}|{}",
        deployment("fuzz.csv", input)?,
        deployment("fuzz.dba", input)?
    ))
}

/// The sensor-list caches the `glider_slocum` seeds name.
fn slocum_cache() -> &'static clpt_glider::SensorCache {
    static CACHE: std::sync::OnceLock<clpt_glider::SensorCache> = std::sync::OnceLock::new();
    CACHE.get_or_init(|| {
        let mut cache = clpt_glider::SensorCache::new();
        for (name, bytes) in [
            (
                "093bd5ed.cac",
                &include_bytes!("../../clpt_glider/tests/data/slocum/cache/093bd5ed.cac")[..],
            ),
            (
                "39b2c12e.cac",
                &include_bytes!("../../clpt_glider/tests/data/slocum/cache/39b2c12e.cac")[..],
            ),
            (
                "6f9a08d3.cac",
                &include_bytes!("../../clpt_glider/tests/data/slocum/cache/6f9a08d3.cac")[..],
            ),
        ] {
            // The test data's caches read; a failure here would fail every input alike.
            let _ = cache.add(name, bytes);
        }
        cache
    })
}

/// A Slocum binary file: its table is rectangular; a compressed input reads
/// as its decompressed bytes do; the deployment keeps the invariants of [`deployment`];
/// and the same input as a cache file is refused or kept, never a panic.
fn glider_slocum(input: &[u8]) -> Result<String, String> {
    use clpt_glider::slocum;
    let cache = slocum_cache();
    let outcome = match slocum::read_binary("fuzz.sbd", input, cache) {
        Ok(b) => {
            if let Some(r) = b.table.rows.iter().find(|r| r.len() != b.table.sensors.len()) {
                return Err(format!(
                    "a row of {} values for {} sensors",
                    r.len(),
                    b.table.sensors.len()
                ));
            }
            if !input.starts_with(b"dbd_label:") {
                let plain = slocum::compressed::decompress("fuzz.scd", input)
                    .map_err(|e| format!("read as compressed, but decompressing alone fails: {e}"))?;
                let again = slocum::read_binary("fuzz.sbd", &plain, cache)
                    .map_err(|e| format!("the compressed form reads, its plain bytes do not: {e}"))?;
                if again.table.rows.len() != b.table.rows.len() {
                    return Err("plain and compressed forms read differently".into());
                }
            }
            format!("{ACCEPTED}, {} sensors", b.table.sensors.len().min(3))
        }
        Err(e) => e.to_string(),
    };
    let mut scratch = clpt_glider::SensorCache::new();
    let as_cache = scratch
        .add("0badcafe.ccc", input)
        .map_or_else(|e| e.to_string(), |_| ACCEPTED.to_string());
    Ok(format!("{outcome}|{as_cache}|{}", deployment("fuzz.sbd", input)?))
}
