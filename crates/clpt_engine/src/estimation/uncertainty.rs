//! Uncertainty of the predicted position (docs/model.md §5): for a random constant
//! bias `f ~ N(μ, Σ_f)`, `E[e] = M μ` and `Cov[e] = M Σ_f Mᵀ` (an ellipse
//! around the predicted real position); for a Gauss–Markov bias the
//! covariance of the augmented state `[e; f]` by the Lyapunov equation; and a
//! seeded Monte Carlo ensemble of real vehicles to check both.

use crate::base::error::EngineError;
use crate::base::geom::{Mat2, Vec2};
use crate::fleet::ensemble::{self, EnsembleParams, EnsembleState};
use crate::fleet::plan::{Fleet, FleetPlan};
use crate::scenario::Prepared;
use crate::simulation::simulate::Run;
use nalgebra::{Matrix4, Vector4};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Mean and covariance of the error for `f ~ N(mean, cov)` given `M`.
pub fn error_mean_cov(m: &Mat2, mean_f: Vec2, cov_f: &Mat2) -> (Vec2, Mat2) {
    (m * mean_f, m * cov_f * m.transpose())
}

/// An ellipse of a 2×2 covariance at `k` standard deviations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CovEllipse {
    /// Semi-major axis, m.
    pub semi_major_m: f64,
    /// Semi-minor axis, m.
    pub semi_minor_m: f64,
    /// Angle of the major axis from east, counter-clockwise, rad.
    pub angle_rad: f64,
}

impl CovEllipse {
    /// The `k`-sigma ellipse of `cov` (symmetric positive semi-definite).
    pub fn from_cov(cov: &Mat2, k: f64) -> Self {
        let (a, b, c) = (cov[(0, 0)], 0.5 * (cov[(0, 1)] + cov[(1, 0)]), cov[(1, 1)]);
        let mean = 0.5 * (a + c);
        let d = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        let (l1, l2) = ((mean + d).max(0.0), (mean - d).max(0.0));
        Self {
            semi_major_m: k * l1.sqrt(),
            semi_minor_m: k * l2.sqrt(),
            angle_rad: 0.5 * (2.0 * b).atan2(a - c),
        }
    }

    /// `n` points on the ellipse centred at `centre` (for drawing), m.
    pub fn outline(&self, centre: Vec2, n: usize) -> Vec<Vec2> {
        let (s, c) = self.angle_rad.sin_cos();
        (0..=n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                let (u, v) = (self.semi_major_m * t.cos(), self.semi_minor_m * t.sin());
                centre + Vec2::new(c * u - s * v, s * u + c * v)
            })
            .collect()
    }
}

/// A symmetric square root `L` with `L Lᵀ = cov` (eigen-decomposition, so a
/// singular covariance is fine).
fn sqrt_cov(cov: &Mat2) -> Mat2 {
    let eig = nalgebra::SymmetricEigen::new(0.5 * (cov + cov.transpose()));
    let d = Mat2::from_diagonal(&eig.eigenvalues.map(|l| l.max(0.0).sqrt()));
    eig.eigenvectors * d * eig.eigenvectors.transpose()
}

/// The statistics of a Monte Carlo ensemble at chosen samples.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarlo {
    /// Members.
    pub members: usize,
    /// Sample indices of the snapshots (into the run's times).
    pub indices: Vec<usize>,
    /// Sample mean of `x_i − z` at each snapshot, m.
    pub mean_error_m: Vec<Vec2>,
    /// Sample covariance of `x_i − z` at each snapshot, m².
    pub cov_error_m2: Vec<Mat2>,
    /// Member positions at each snapshot (east, north), m.
    pub snapshot_positions_m: Vec<(Vec<f64>, Vec<f64>)>,
    /// Member positions at the end of the run, m.
    pub last_positions_m: EnsembleState,
}

/// The ensemble parameters of a prepared scenario, or why it cannot run as one.
pub fn ensemble_params(p: &Prepared) -> Result<(EnsembleParams, Vec<[f64; 6]>), EngineError> {
    let unsupported = |m: &str| EngineError::Input {
        source_name: "Monte Carlo".into(),
        line: 0,
        message: m.into(),
    };
    let (mean, gradient_per_m, series) = ensemble::flow_parts(&p.flow)
        .ok_or_else(|| unsupported("gridded model flows are not supported by the ensemble"))?;
    if p.transect_end_m.is_some() {
        return Err(unsupported(
            "transects are run member by member, not by the ensemble kernel",
        ));
    }
    let steps = p.times_s.len() - 1;
    let dt = p.times_s.get(1).copied().unwrap_or(0.0) - p.times_s[0];
    if (p.times_s[steps] - steps as f64 * dt).abs() > 1e-6 * dt {
        return Err(unsupported("the ensemble needs duration_s to be a multiple of dt_s"));
    }
    let params = EnsembleParams {
        goal: [p.controller.goal_m.x, p.controller.goal_m.y],
        speed_m_s: p.controller.speed_m_s,
        max_cross_fraction: p.controller.max_cross_fraction,
        arrival_radius_m: p.arrival_radius_m,
        mean,
        gradient_per_m,
        dt_s: dt,
        steps,
    };
    let table = ensemble::stage_table(&series, dt, steps);
    Ok((params, table))
}

/// Runs `members` real vehicles, each with a constant bias drawn from
/// `N(mean, cov)` (seeded), under the scenario's flow and control (continuous
/// or sampled, without GPS noise), and returns the statistics of `x_i − z` at
/// the sample indices `snapshots` (sorted). `virtual_run` supplies `z`.
/// Member `i`'s bias depends only on `seed` and `i` ([`member_bias`]): this is
/// [`monte_carlo_members`] of members `0..members`.
///
/// Every flow kind and control runs on the vectorised kernel ([`crate::fleet::plan`]),
/// transects included; its members equal [`crate::simulation::simulate::simulate_real_positions`]'s
/// to 1e-6 m (tests/fleet.rs), land included: members that meet the coastline
/// or a gridded flow's land mask strand there.
pub fn monte_carlo(
    p: &Prepared,
    virtual_run: &Run,
    members: usize,
    mean: Vec2,
    cov: &Mat2,
    seed: u64,
    snapshots: &[usize],
) -> Result<MonteCarlo, EngineError> {
    monte_carlo_members(p, virtual_run, 0..members, mean, cov, seed, snapshots)
}

/// The bias of Monte Carlo member `index` for `seed`: `mean + L ξ` with
/// `L Lᵀ = cov` and `ξ` two standard normal draws from the member's own
/// generator, so a member is the same whichever batch computes it.
pub fn member_bias(seed: u64, index: usize, mean: Vec2, cov: &Mat2) -> Vec2 {
    member_bias_with(seed, index, mean, &sqrt_cov(cov))
}

fn member_bias_with(seed: u64, index: usize, mean: Vec2, l: &Mat2) -> Vec2 {
    // The generator's seeding expands the u64 through its own mixing, so
    // neighbouring members' draws are unrelated.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(splitmix64(seed).wrapping_add(index as u64));
    let xi = Vec2::new(StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
    mean + l * xi
}

/// SplitMix64's finaliser: distinct seeds far apart before the member index is added.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// [`monte_carlo`] of the members `range` only (their biases [`member_bias`]):
/// the members of `0..n` computed in batches are those of one call, bit for
/// bit; the statistics are of the members in `range`.
pub fn monte_carlo_members(
    p: &Prepared,
    virtual_run: &Run,
    range: std::ops::Range<usize>,
    mean: Vec2,
    cov: &Mat2,
    seed: u64,
    snapshots: &[usize],
) -> Result<MonteCarlo, EngineError> {
    let l = sqrt_cov(cov);
    let members = range.len();
    let mut st = EnsembleState::default();
    for i in range {
        let b = member_bias_with(seed, i, mean, &l);
        st.x.push(p.start_m.x);
        st.y.push(p.start_m.y);
        st.bias_x.push(b.x);
        st.bias_y.push(b.y);
    }
    let mut out = MonteCarlo {
        members,
        indices: Vec::new(),
        mean_error_m: Vec::new(),
        cov_error_m2: Vec::new(),
        snapshot_positions_m: Vec::new(),
        last_positions_m: EnsembleState::default(),
    };
    let record = |out: &mut MonteCarlo, at: usize, xs: Vec<f64>, ys: Vec<f64>| {
        let z = virtual_run.virtual_m[at];
        let n = members as f64;
        let mean_e = (0..members).fold(Vec2::zeros(), |a, i| a + Vec2::new(xs[i] - z.x, ys[i] - z.y)) / n;
        let cov_e = (0..members).fold(Mat2::zeros(), |a, i| {
            let d = Vec2::new(xs[i] - z.x, ys[i] - z.y) - mean_e;
            a + d * d.transpose()
        }) / (n - 1.0).max(1.0);
        out.indices.push(at);
        out.mean_error_m.push(mean_e);
        out.cov_error_m2.push(cov_e);
        out.snapshot_positions_m.push((xs, ys));
    };
    let last = p.times_s.len() - 1;
    let mut at: Vec<usize> = snapshots.iter().copied().filter(|&i| i <= last).collect();
    at.sort_unstable();
    at.dedup();
    let plan = FleetPlan::new(p)?;
    let starts = vec![p.start_m; members];
    let biases: Vec<Vec2> = (0..members).map(|i| Vec2::new(st.bias_x[i], st.bias_y[i])).collect();
    let mut fleet = Fleet::new(&starts, &biases);
    plan.run(&mut fleet, &at, |j, f| record(&mut out, j, f.x.clone(), f.y.clone()))?;
    st.x = fleet.x;
    st.y = fleet.y;
    out.last_positions_m = st;
    Ok(out)
}

/// Mean error and covariance for a Gauss–Markov bias (`ḟ = −(f − μ)/τ + w`,
/// stationary std `σ` per component, started stationary): the augmented state
/// `s = [e; f − μ]` obeys `ṡ = A s + [μ; 0]` with `A = [[DV, I], [0, −I/τ]]`,
/// its covariance `Ṗ = A P + P Aᵀ + Q`, `Q = diag(0, 0, 2σ²/τ, 2σ²/τ)`.
/// Integrated by RK4 along the run's virtual path (continuous control; DV at
/// stage times from the flow and the virtual position, linear between samples).
/// Returns `(E[e], Cov[e])` at every sample until the virtual vehicle arrives
/// (on a transect: until its first goal switch).
pub fn gauss_markov_covariance(p: &Prepared, run: &Run, mean: Vec2, std_m_s: f64, tau_s: f64) -> Vec<(Vec2, Mat2)> {
    let q = 2.0 * std_m_s * std_m_s / tau_s;
    let a_of = |t: f64, z: Vec2| -> Matrix4<f64> {
        let s = p.flow.sample(z, t);
        let dv = p.controller.net_velocity_jacobian(z, s.velocity, &s.jacobian);
        let mut a = Matrix4::zeros();
        a.fixed_view_mut::<2, 2>(0, 0).copy_from(&dv);
        a.fixed_view_mut::<2, 2>(0, 2).copy_from(&Mat2::identity());
        a.fixed_view_mut::<2, 2>(2, 2).copy_from(&(-Mat2::identity() / tau_s));
        a
    };
    let qm = Matrix4::from_diagonal(&Vector4::new(0.0, 0.0, q, q));
    let forcing = Vector4::new(mean.x, mean.y, 0.0, 0.0);
    let mut s = Vector4::zeros();
    let mut pm = Matrix4::from_diagonal(&Vector4::new(0.0, 0.0, std_m_s * std_m_s, std_m_s * std_m_s));
    let mut out = Vec::with_capacity(run.len());
    let to2 = |s: &Vector4<f64>, pm: &Matrix4<f64>| (Vec2::new(s[0], s[1]), pm.fixed_view::<2, 2>(0, 0).into_owned());
    let first_switch_s = run.switches_virtual_s.first().copied().unwrap_or(f64::INFINITY);
    for k in 0..run.len() {
        if run.err_lin_m[k].is_none() {
            break;
        }
        out.push(to2(&s, &pm));
        let Some(&t1) = run.times_s.get(k + 1) else { break };
        if run.err_lin_m[k + 1].is_none() || t1 > first_switch_s {
            break;
        }
        let (t0, z0, z1) = (run.times_s[k], run.virtual_m[k], run.virtual_m[k + 1]);
        let h = t1 - t0;
        let (a0, am, a1) = (a_of(t0, z0), a_of(t0 + 0.5 * h, (z0 + z1) * 0.5), a_of(t1, z1));
        let fs = |a: &Matrix4<f64>, s: &Vector4<f64>| a * s + forcing;
        let fp = |a: &Matrix4<f64>, m: &Matrix4<f64>| a * m + m * a.transpose() + qm;
        let (k1, l1) = (fs(&a0, &s), fp(&a0, &pm));
        let (k2, l2) = (fs(&am, &(s + k1 * (0.5 * h))), fp(&am, &(pm + l1 * (0.5 * h))));
        let (k3, l3) = (fs(&am, &(s + k2 * (0.5 * h))), fp(&am, &(pm + l2 * (0.5 * h))));
        let (k4, l4) = (fs(&a1, &(s + k3 * h)), fp(&a1, &(pm + l3 * h)));
        s += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        pm += (l1 + l2 * 2.0 + l3 * 2.0 + l4) * (h / 6.0);
    }
    out
}
