//! Every numeric knob of the DEM, in documented structs with Yade's defaults.

use serde::{Deserialize, Serialize};

/// Integration and contact-detection knobs (Yade's `NewtonIntegrator`,
/// `GlobalStiffnessTimeStepper`, collider).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemParams {
    /// Cundall's non-viscous damping coefficient (`NewtonIntegrator.damping`; Yade's drainage
    /// example uses 0.4).
    pub damping: f64,
    /// Gravity acceleration (off by default).
    pub gravity: [f64; 3],
    /// Safety factor on the critical time step (`timestepSafetyCoefficient`, 0.8).
    pub timestep_safety: f64,
    /// Iterations between time-step updates (`timeStepUpdateInterval`; the example uses 100).
    pub timestep_interval: u64,
    /// Upper bound of the time step (`maxDt`).
    pub max_dt: f64,
    /// A fixed time step instead of the global-stiffness estimate (tests; `None` in production).
    pub fixed_dt: Option<f64>,
    /// Verlet skin as a fraction of the smallest radius (Yade's `verletDist = −0.5` is the same
    /// default). Only speed depends on it, never the result.
    pub skin_factor: f64,
    /// Use rayon for forces and integration from this many spheres up. The parallel path
    /// adds every body's contact forces in the same order as the serial path, so both give
    /// the same bits on any number of threads and the threshold only changes the speed: below
    /// a few thousand spheres the threads' wake-ups cost what they save (`make bench` times
    /// both paths).
    pub parallel_min_spheres: usize,
    /// Density scaling for quasi-static runs: at every time-step update each sphere's inertia
    /// (mass and moment) is set so that its own critical step is the scene's time step, the
    /// one of its lightest, stiffest sphere — every sphere then moves at the rate the time
    /// step allows. Static equilibria do not depend on inertia; the dynamics to them do.
    #[serde(default)]
    pub density_scaling: bool,
}

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            damping: 0.4,
            gravity: [0.0; 3],
            timestep_safety: 0.8,
            timestep_interval: 100,
            max_dt: f64::INFINITY,
            fixed_dt: None,
            skin_factor: 0.5,
            parallel_min_spheres: 3_000,
            density_scaling: false,
        }
    }
}

/// Wall servo-control knobs (Yade's `TriaxialStressController`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallControlParams {
    /// `stressDamping`: the wall moves by (1 − d) of the stiffness-estimated correction.
    pub stress_damping: f64,
    /// `strainDamping`: smoothing of strain-rate-controlled wall velocities.
    pub strain_damping: f64,
    /// `max_vel`: wall speed cap, distributed over the axes in proportion to the box sides
    /// (Yade's default 1; the drainage example uses 10).
    pub max_vel: f64,
    /// `stiffnessUpdateInterval`: iterations between updates of the wall stiffness (sum of `kn`).
    pub stiffness_interval: u64,
}

impl Default for WallControlParams {
    fn default() -> Self {
        WallControlParams {
            stress_damping: 0.25,
            strain_damping: 0.99,
            max_vel: 1.0,
            stiffness_interval: 10,
        }
    }
}

/// Internal compaction: radius growth toward a target mean stress
/// (`TriaxialStressController.internalCompaction`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompactionParams {
    /// Target mean stress, Yade's sign (negative = compression).
    pub goal: f64,
    /// `maxMultiplier`: largest radius factor per control step in the first stage.
    pub max_multiplier: f64,
    /// `finalMaxMultiplier`: the same once the mean stress has reached the goal once.
    pub final_max_multiplier: f64,
    /// `radiusControlInterval`: iterations between radius updates.
    pub interval: u64,
}

impl Default for CompactionParams {
    fn default() -> Self {
        CompactionParams {
            goal: -1e5,
            max_multiplier: 1.001,
            final_max_multiplier: 1.00001,
            interval: 10,
        }
    }
}

/// How [`Dem::run_until_equilibrium`](super::Dem::run_until_equilibrium) decides that the
/// scene is at rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EquilibriumMode {
    /// Yade's scripts (`O.run(check_interval, True)` until `unbalancedForce() < tol`): run
    /// `check_interval` iterations at a time, stop at the first check where the unbalanced
    /// force (and, with `stress_tolerance`, every stress target) is within tolerance.
    FixedChecks,
    /// Sample the box strain every `sample_interval` iterations and stop at the first sample
    /// where, over the window (`window_response_times` × the response time the caller
    /// measured, else the last half of the run), every axis strain has moved by at most
    /// `strain_tolerance` × the run's strain increment (the largest axis increment since the
    /// start, or the caller's reference increment when that is larger), and the unbalanced
    /// force (and, with `stress_tolerance`, every stress target) is within tolerance.
    Converged,
}

impl EquilibriumMode {
    pub fn name(self) -> &'static str {
        match self {
            EquilibriumMode::FixedChecks => "fixed-checks",
            EquilibriumMode::Converged => "converged",
        }
    }
}

/// When a run counts as at equilibrium (Yade's scripts: `O.run(1000); unbalancedForce() < tol`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Equilibrium {
    /// The criterion; `None`: the owner's default (the coupled drainage: the profile's,
    /// `src/profile.rs`; everywhere else `fixed-checks`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<EquilibriumMode>,
    /// Unbalanced-force ratio below which the packing is at rest.
    pub unbalanced_tolerance: f64,
    /// Relative tolerance on every stress target (stress-controlled walls, compaction goal);
    /// `None` checks the unbalanced force only.
    pub stress_tolerance: Option<f64>,
    /// `fixed-checks`: iterations between checks (Yade's scripts run 1000 at a time).
    pub check_interval: u64,
    /// Give up after this many iterations.
    pub max_iterations: u64,
    /// `converged`: the strain may still move by this fraction of the run's strain increment
    /// over the window.
    #[serde(default = "default_strain_tolerance")]
    pub strain_tolerance: f64,
    /// `converged`: iterations between samples of the strain (a sample costs a few
    /// arithmetic operations; the unbalanced force is computed only once the strain and the
    /// stresses pass).
    #[serde(default = "default_sample_interval")]
    pub sample_interval: u64,
    /// `converged`, for a caller that predicts the strain change of a run (the coupled
    /// drainage's pc steps, from the change of the fluid forces): stop at the first check
    /// when the predicted change is below the strain tolerance.
    #[serde(default = "default_first_check_stop")]
    pub first_check_stop: bool,
    /// `converged`, for a caller that measures the skeleton's response time on earlier runs
    /// (the coupled drainage's pc steps: the median iterations a step took to cover half of
    /// its strain change): the strain's motion is judged over this many response times instead
    /// of over the last half of the run (0: always the last half).
    #[serde(default = "default_window_response_times")]
    pub window_response_times: f64,
    /// `converged`: also require the strain's remaining motion, extrapolated as a geometric
    /// (exponential) tail from the window's two halves, within the tolerance: a strain still
    /// creeping slowly toward its rest value moves little over one window but far in all
    /// (`tail_motion` in `src/dem/equilibrium.rs`; measured in `docs/quasi-static.md`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub extrapolate: bool,
}

/// The default `strain_tolerance` (see `docs/quasi-static.md` for the measurement).
pub const DEFAULT_STRAIN_TOLERANCE: f64 = 0.2;
/// The default `sample_interval`.
pub const DEFAULT_SAMPLE_INTERVAL: u64 = 10;

fn default_strain_tolerance() -> f64 {
    DEFAULT_STRAIN_TOLERANCE
}
fn default_sample_interval() -> u64 {
    DEFAULT_SAMPLE_INTERVAL
}
fn default_first_check_stop() -> bool {
    true
}
/// The default `window_response_times`.
pub const DEFAULT_WINDOW_RESPONSE_TIMES: f64 = 1.0;
fn default_window_response_times() -> f64 {
    DEFAULT_WINDOW_RESPONSE_TIMES
}

impl Default for Equilibrium {
    fn default() -> Self {
        Equilibrium {
            mode: None,
            unbalanced_tolerance: 0.001,
            stress_tolerance: Some(0.001),
            check_interval: 1000,
            max_iterations: 10_000_000,
            strain_tolerance: DEFAULT_STRAIN_TOLERANCE,
            sample_interval: DEFAULT_SAMPLE_INTERVAL,
            first_check_stop: true,
            window_response_times: DEFAULT_WINDOW_RESPONSE_TIMES,
            extrapolate: false,
        }
    }
}

impl Equilibrium {
    /// Yade's scripts' criterion: unbalanced force below `unbalanced_tolerance` (and stresses
    /// within `stress_tolerance`) at a check every `check_interval` iterations.
    pub fn fixed_checks(
        unbalanced_tolerance: f64,
        stress_tolerance: Option<f64>,
        check_interval: u64,
        max_iterations: u64,
    ) -> Equilibrium {
        Equilibrium {
            mode: None,
            unbalanced_tolerance,
            stress_tolerance,
            check_interval,
            max_iterations,
            ..Equilibrium::default()
        }
    }

    /// The criterion with its mode set (`mode` when none is given).
    pub fn with_default_mode(&self, mode: EquilibriumMode) -> Equilibrium {
        Equilibrium {
            mode: Some(self.mode.unwrap_or(mode)),
            ..self.clone()
        }
    }
}
