//! `clpt map`: a predictability map of a scenario (see
//! `clpt_engine::predictability`), computed on all cores, written as CSV or
//! as a PNG heatmap with a colour bar.

use clpt_engine::Scenario;
use clpt_engine::studies::predictability::{Map, MapSpec, Metric, Vary, compute_parallel_with};

/// Parses `NXxNY` (e.g. `128x128`).
pub fn parse_cells(text: &str) -> Result<(usize, usize), String> {
    let err = || format!("--cells: expected NXxNY with whole numbers, e.g. 128x128, got {text:?}");
    let (a, b) = text.split_once(['x', 'X']).ok_or_else(err)?;
    Ok((
        a.trim().parse().map_err(|_| err())?,
        b.trim().parse().map_err(|_| err())?,
    ))
}

/// Parses `X_MIN,X_MAX,Y_MIN,Y_MAX` in metres.
pub fn parse_extent(text: &str) -> Result<[f64; 4], String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--extent: expected X_MIN,X_MAX,Y_MIN,Y_MAX in metres, got {text:?}"))?;
    <[f64; 4]>::try_from(v)
        .map_err(|_| format!("--extent: expected four numbers X_MIN,X_MAX,Y_MIN,Y_MAX, got {text:?}"))
}

/// Parses the metric: `error-at-arrival`, `error-at:HOURS`, `linear-2sigma[:HOURS]`, `mc-p95:HOURS`.
pub fn parse_metric(text: &str, bias_std_m_s: f64, members: usize, seed: u64) -> Result<Metric, String> {
    let (name, arg) = match text.split_once(':') {
        Some((n, a)) => (n, Some(a)),
        None => (text, None),
    };
    let hours = |a: Option<&str>| -> Result<f64, String> {
        let a = a.ok_or_else(|| format!("--metric {name}: needs a time in hours, e.g. {name}:10"))?;
        a.parse::<f64>()
            .map(|h| h * 3600.0)
            .map_err(|_| format!("--metric {name}: the time must be a number of hours, got {a:?}"))
    };
    match name {
        "error-at-arrival" => Ok(Metric::ErrorAtArrival),
        "error-at" => Ok(Metric::ErrorAt { t_s: hours(arg)? }),
        "linear-2sigma" => Ok(Metric::Linear2Sigma {
            t_s: arg.map(|a| hours(Some(a))).transpose()?,
            bias_std_m_s,
        }),
        "mc-p95" => Ok(Metric::MonteCarloP95 {
            t_s: hours(arg)?,
            bias_std_m_s,
            members,
            seed,
        }),
        _ => Err(format!(
            "--metric: expected error-at-arrival, error-at:HOURS, linear-2sigma[:HOURS] or mc-p95:HOURS, got {text:?}"
        )),
    }
}

/// What `clpt map` was asked for.
pub struct MapArgs {
    pub cells: String,
    pub extent: String,
    pub metric: String,
    pub vary_goal: bool,
    pub bias_std_m_s: f64,
    pub members: usize,
    pub seed: u64,
    pub png: bool,
    pub output: Option<String>,
}

/// Builds and computes the map, each cell prepared with `resources` (land,
/// model grids); returns the CSV text (or writes the PNG) and a one-line summary.
pub fn run_map(
    s: &Scenario,
    a: &MapArgs,
    resources: &clpt_engine::Resources,
) -> Result<(Option<String>, String), String> {
    let (nx, ny) = parse_cells(&a.cells)?;
    let spec = MapSpec {
        nx,
        ny,
        extent_m: parse_extent(&a.extent)?,
        vary: if a.vary_goal { Vary::Goal } else { Vary::Start },
        metric: parse_metric(&a.metric, a.bias_std_m_s, a.members, a.seed)?,
    };
    let start = std::time::Instant::now();
    let map = compute_parallel_with(s, spec, resources.clone()).map_err(|e| e.to_string())?;
    let wall_s = start.elapsed().as_secs_f64();
    let range = map.range();
    let summary = format!(
        "{}x{} cells, {} with a value, in {wall_s:.2} s on {} threads; {}: {}",
        nx,
        ny,
        map.values.iter().flatten().count(),
        rayon::current_num_threads(),
        spec.metric.label(),
        range.map_or("no values".into(), |(lo, hi)| format!("{lo:.1} to {hi:.1}")),
    );
    if a.png {
        let path = a.output.as_deref().ok_or("--format png needs --output FILE.png")?;
        write_png(&map, path)?;
        Ok((None, summary))
    } else {
        Ok((Some(map.to_csv()), summary))
    }
}

/// The maps' colour ramp (shared with the app).
fn colour(v: f64) -> [u8; 3] {
    clpt_engine::studies::predictability::colour_rgb(v)
}

/// The heatmap (north up, each cell a square of pixels; grey where a cell has
/// no value) with a colour bar on the right, low values at the bottom.
fn write_png(map: &Map, path: &str) -> Result<(), String> {
    let (nx, ny) = (map.spec.nx, map.spec.ny);
    let scale = (512 / nx.max(ny)).max(1);
    let (w, h) = (nx * scale, ny * scale);
    let bar = 24.min(w.max(8));
    let gap = 8;
    let total_w = u32::try_from(w + gap + bar).map_err(|_| "map too large for a PNG")?;
    let total_h = u32::try_from(h).map_err(|_| "map too large for a PNG")?;
    let (lo, hi) = map.range().unwrap_or((0.0, 1.0));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut img = image::RgbImage::from_pixel(total_w, total_h, image::Rgb([255, 255, 255]));
    for (i, v) in map.values.iter().enumerate() {
        let (ix, iy) = (i % nx, i / nx);
        let rgb = v.map_or([160, 160, 160], |v| colour((v - lo) / span));
        for py in 0..scale {
            for px in 0..scale {
                let (x, y) = (ix * scale + px, (ny - 1 - iy) * scale + py);
                img.put_pixel(x as u32, y as u32, image::Rgb(rgb));
            }
        }
    }
    for y in 0..h {
        let rgb = colour(1.0 - y as f64 / (h.max(2) - 1) as f64);
        for x in 0..bar {
            img.put_pixel((w + gap + x) as u32, y as u32, image::Rgb(rgb));
        }
    }
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| format!("{path}: {e}"))
}
