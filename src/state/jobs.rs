//! How the map and the Monte Carlo cloud pace their work (slices sized from
//! the clock, in the frames or in the worker) and the mean bias a cloud is
//! drawn around: plain functions the model and the map worker share.

use clpt_engine::{Bias, Scenario, Vec2};

/// The time a frame's slice of the map aims at, ms: the rest of a frame takes
/// ~6.5 ms of the main thread in headless Chromium (median, README), so a
/// frame stays within 16 ms.
pub const MAP_SLICE_BUDGET_MS: f64 = 5.0;

/// The part of [`MAP_SLICE_BUDGET_MS`] one job gets in a frame: all of it, or
/// half when the map and the Monte Carlo both compute.
pub(crate) fn work_budget_ms(other_job_pending: bool) -> f64 {
    if other_job_pending {
        0.5 * MAP_SLICE_BUDGET_MS
    } else {
        MAP_SLICE_BUDGET_MS
    }
}

/// The cells of the next slice after `cells` took `took_ms`: as many as fit in
/// `budget_ms` at that speed, but at most twice as many (one fast slice — or a
/// clock too coarse to see it — does not jump far) and at least one.
pub fn next_slice_cells(cells: usize, took_ms: f64, budget_ms: f64) -> usize {
    let most = cells.max(1).saturating_mul(2);
    if took_ms.is_nan() || took_ms <= 0.0 {
        return most;
    }
    let fit = cells as f64 * budget_ms / took_ms;
    if fit >= most as f64 {
        most
    } else {
        (fit as usize).max(1)
    }
}

/// How much an estimate of a map run's time may fall per slice: a slice that
/// ran cheaper (its runs stopped early, all arrived) lowers it by at most this
/// factor, so the next slice, of runs that may go the whole duration, grows by
/// at most 1/0.85 ≈ 1.18 times instead of doubling.
const RUN_ESTIMATE_FALL: f64 = 0.85;

/// The time one map run is expected to take, ms, after `runs` took `took_ms`,
/// from `previous_ms` (none before the first slice): that slice's time per
/// run if higher, else the previous estimate lowered by at most
/// [`RUN_ESTIMATE_FALL`]. A slice of no runs, or a clock too coarse to see
/// it, lowers the estimate by that factor.
pub fn next_run_ms(previous_ms: Option<f64>, runs: usize, took_ms: f64) -> Option<f64> {
    let per_run = (runs > 0 && took_ms > 0.0).then(|| took_ms / runs as f64);
    match (previous_ms, per_run) {
        (None, per_run) => per_run,
        (Some(p), None) => Some(RUN_ESTIMATE_FALL * p),
        (Some(p), Some(r)) => Some(r.max(RUN_ESTIMATE_FALL * p)),
    }
}

/// The mean of a scenario's bias, m/s (the record's average for a series);
/// none for a truth − model (netcdf) bias, which varies in space.
pub fn bias_mean(s: &Scenario) -> Option<Vec2> {
    match &s.bias {
        Bias::Constant { velocity } => Some(clpt_engine::base::geom::vec2(*velocity)),
        Bias::Harmonic { mean, .. } | Bias::GaussMarkov { mean, .. } => Some(clpt_engine::base::geom::vec2(*mean)),
        Bias::Series { u, v, .. } => {
            let n = u.len().max(1) as f64;
            Some(Vec2::new(u.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n))
        }
        Bias::Netcdf(_) => None,
    }
}
