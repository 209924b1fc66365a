//! Files a scenario references and the data loaded from them. The engine
//! reads no files (it runs in the browser too): a scenario names a NetCDF
//! source, something outside the engine (the CLI, the app, through the
//! `clpt_ocean` crate) reads it and projects it onto the scenario's local
//! frame, and hands the grids over in a [`Resources`] value to
//! [`crate::Scenario::prepare_with`].

use crate::error::ScenarioError;
use crate::flow::{GriddedFlow, OutsidePolicy};
use crate::geom::GeoOrigin;
use crate::land::{Land, LocalLand, Window};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

fn default_layer() -> String {
    "surface".into()
}

/// A reference to an ocean-model NetCDF file, as written in a scenario
/// (`{"kind": "netcdf", "path": "…", "layer": "surface", "u": "…", "v": "…", "start_time": "…"}`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetcdfSource {
    /// The file, relative to the scenario file (or a name the app resolves).
    pub path: String,
    /// `surface`, `depth-average` or `depth:<m>`.
    #[serde(default = "default_layer")]
    pub layer: String,
    /// The eastward (or grid x) velocity variable; absent: found in the file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<String>,
    /// The northward (or grid y) velocity variable; absent: found in the file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<String>,
    /// The file time that is t = 0 of the run, ISO 8601 (`2026-12-01T06:00:00Z`); absent: the file's first time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_time: Option<String>,
    /// What happens when a vehicle leaves the loaded grid.
    #[serde(default, skip_serializing_if = "is_default_outside")]
    pub outside: OutsidePolicy,
}

fn is_default_outside(o: &OutsidePolicy) -> bool {
    *o == OutsidePolicy::default()
}

impl NetcdfSource {
    /// The checks that need no file: a path, a layer of the allowed forms, u and v together.
    pub fn check(&self, field: &str) -> Result<(), ScenarioError> {
        if self.path.trim().is_empty() {
            return Err(ScenarioError::invalid(
                format!("{field}.path"),
                "must name a NetCDF file",
            ));
        }
        let layer_ok = match self.layer.as_str() {
            "surface" | "depth-average" => true,
            l => l
                .strip_prefix("depth:")
                .and_then(|d| d.trim().parse::<f64>().ok())
                .is_some_and(|d| d.is_finite() && (0.0..=11_000.0).contains(&d)),
        };
        if !layer_ok {
            return Err(ScenarioError::invalid(
                format!("{field}.layer"),
                format!(
                    "must be surface, depth-average or depth:<m> with <m> in [0, 11000], got {:?}",
                    self.layer
                ),
            ));
        }
        if self.u.is_some() != self.v.is_some() {
            let missing = if self.u.is_none() { "u" } else { "v" };
            return Err(ScenarioError::invalid(
                format!("{field}.{missing}"),
                "u and v name the velocity variables together: give both or neither",
            ));
        }
        Ok(())
    }
}

/// Data a scenario uses beyond its own file, loaded by the app or the CLI
/// and handed to [`crate::Scenario::prepare_with`]: the projected grid of each
/// NetCDF source (keyed by the source as written in the scenario), and land.
#[derive(Debug, Clone, Default)]
pub struct Resources {
    /// Gridded flows in the scenario's local frame, by source.
    pub flows: BTreeMap<NetcdfSource, GriddedFlow>,
    /// Land (a decoded coastline asset, docs/coast.md). Applied to scenarios
    /// that have an `origin`: start, goal and transect end must be in the
    /// water, and a vehicle that reaches the coast is stranded there.
    pub land: Option<std::sync::Arc<crate::land::Land>>,
    /// The land indexed so far (shared by clones): see [`LandIndexes`].
    pub land_indexes: LandIndexes,
}

/// Land indexed about an origin over a window ([`LocalLand`]), kept for the
/// next scenario that needs the same: indexing a coastline over a run's reach
/// takes milliseconds, and the app prepares the same scenario again for each
/// map it starts. An index depends on nothing but its coastline, origin and
/// window, so a kept one is the one that would be built. The last
/// [`LandIndexes::KEPT`] are kept; clones share them.
#[derive(Clone, Default)]
pub struct LandIndexes(Arc<Mutex<Vec<KeptIndex>>>);

/// A kept index and the window it was asked for.
type KeptIndex = (Window, Arc<LocalLand>);

impl std::fmt::Debug for LandIndexes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LandIndexes({} kept)", self.kept())
    }
}

impl LandIndexes {
    /// How many indexes are kept at most.
    pub const KEPT: usize = 4;

    /// `land` indexed about `origin` over `window_m`: a kept index if one was
    /// built from the same three, else a new one (then kept).
    pub fn local(&self, land: &Arc<Land>, origin: GeoOrigin, window_m: Window) -> Arc<LocalLand> {
        let same = |(w, l): &KeptIndex| *w == window_m && l.origin() == origin && Arc::ptr_eq(l.land(), land);
        if let Some(hit) = self.take_kept(same) {
            return hit;
        }
        // Built without the lock: threads preparing other scenarios index at once.
        let local = Arc::new(LocalLand::new(Arc::clone(land), origin, window_m));
        if let Some(hit) = self.take_kept(same) {
            // Another thread built the same meanwhile: its index is the one kept.
            return hit;
        }
        let mut kept = self.lock();
        if kept.len() >= Self::KEPT {
            kept.remove(0);
        }
        kept.push((window_m, Arc::clone(&local)));
        local
    }

    /// The kept index `same` picks, moved to the end of the list (the most recently used).
    fn take_kept(&self, same: impl Fn(&KeptIndex) -> bool) -> Option<Arc<LocalLand>> {
        let mut kept = self.lock();
        let i = kept.iter().position(same)?;
        let hit = kept.remove(i);
        let local = Arc::clone(&hit.1);
        kept.push(hit);
        Some(local)
    }

    /// The list; a poisoned lock holds one that is still whole (it changes only by push and remove).
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<KeptIndex>> {
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// How many indexes are kept now.
    pub fn kept(&self) -> usize {
        self.lock().len()
    }
}

impl Resources {
    /// Resources with land and no model grids.
    pub fn with_land(land: std::sync::Arc<crate::land::Land>) -> Self {
        Self {
            land: Some(land),
            ..Self::default()
        }
    }

    /// The grid of a source, or the refusal naming `field` when it was not loaded.
    pub fn flow(&self, source: &NetcdfSource, field: &str) -> Result<&GriddedFlow, ScenarioError> {
        self.flows.get(source).ok_or_else(|| {
            ScenarioError::invalid(
                field,
                format!(
                    "the NetCDF file {:?} must be loaded first (the CLI and the app read it and pass its grid to the engine)",
                    source.path
                ),
            )
        })
    }
}
