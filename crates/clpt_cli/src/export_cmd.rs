//! `clpt export` (GIS files of a run) and the `--land` coastline asset that
//! `run`, `validate` and `export` share.

use clap::{Args, ValueEnum};
use clpt_engine::Scenario;
use clpt_engine::export::gis;
use clpt_engine::land::Land;
use clpt_engine::scenario::Resources;
use clpt_engine::simulation::simulate;
use std::sync::Arc;

/// The formats `clpt export` writes.
#[derive(Clone, Copy, ValueEnum)]
pub enum ExportFormat {
    /// GeoJSON (RFC 7946): tracks, fixes, goal and transect end.
    Geojson,
    /// KML 2.2 (gx:Track with timestamps when the scenario has start_time).
    Kml,
    /// GPX 1.1 tracks and waypoints.
    Gpx,
    /// Slocum glider goto_list waypoint file (goto_l10.ma style, DDMM.mmm).
    Slocum,
}

/// Arguments of `clpt export`.
#[derive(Args)]
pub struct ExportArgs {
    /// Scenario JSON file with an `origin` (`-` reads standard input).
    pub scenario: String,
    /// Output format. Times are absolute UTC when the scenario has `start_time`
    /// (ISO 8601, t = 0 of the run); otherwise relative seconds only, and the file says so.
    #[arg(long, value_enum)]
    pub format: ExportFormat,
}

/// The resources of `--land FILE` (none without it).
pub fn load_resources(land: Option<&str>) -> Result<Resources, String> {
    let Some(path) = land else {
        return Ok(Resources::default());
    };
    let bytes = std::fs::read(path).map_err(|e| format!("--land {path}: {e}"))?;
    let land = Land::from_bytes(&bytes).map_err(|e| format!("--land {path}: {e}"))?;
    Ok(Resources::with_land(Arc::new(land)))
}

/// Runs the scenario (with the resources) and writes the export.
pub fn export(scenario: &Scenario, format: ExportFormat, resources: &Resources) -> Result<String, String> {
    if let ExportFormat::Slocum = format {
        // The waypoint file needs no run, but the scenario must still be valid (and in the water).
        scenario.prepare_with(resources).map_err(|e| e.to_string())?;
        return gis::to_slocum_goto(scenario).map_err(|e| e.to_string());
    }
    let run = simulate::simulate_with_resources(scenario, resources).map_err(|e| e.to_string())?;
    match format {
        ExportFormat::Geojson => gis::to_geojson(scenario, &run),
        ExportFormat::Kml => gis::to_kml(scenario, &run),
        ExportFormat::Gpx => gis::to_gpx(scenario, &run),
        ExportFormat::Slocum => gis::to_slocum_goto(scenario),
    }
    .map_err(|e| e.to_string())
}
