//! Files a scenario references and the data loaded from them. The engine
//! reads no files (it runs in the browser too): a scenario names a NetCDF
//! source, something outside the engine (the CLI, the app, through the
//! `clpt_ocean` crate) reads it and projects it onto the scenario's local
//! frame, and hands the grids over in a [`Resources`] value to
//! [`crate::Scenario::prepare_with`].

use crate::base::error::ScenarioError;
use crate::base::geom::GeoOrigin;
use crate::flows::flow::{FlowGrids, GriddedFlow, NetcdfSource};
use crate::land::{Land, LocalLand, Window};
use std::sync::{Arc, Mutex};

/// Data a scenario uses beyond its own file, loaded by the app or the CLI
/// and handed to [`crate::Scenario::prepare_with`]: the projected grid of each
/// NetCDF source (keyed by the source as written in the scenario), and land.
#[derive(Debug, Clone, Default)]
pub struct Resources {
    /// Gridded flows in the scenario's local frame, by source.
    pub flows: FlowGrids,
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
        crate::flows::flow::grid(&self.flows, source, field)
    }
}
