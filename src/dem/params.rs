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

/// When a run counts as at equilibrium (Yade's scripts: `O.run(1000); unbalancedForce() < tol`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Equilibrium {
    /// Unbalanced-force ratio below which the packing is at rest.
    pub unbalanced_tolerance: f64,
    /// Relative tolerance on every stress target (stress-controlled walls, compaction goal);
    /// `None` checks the unbalanced force only.
    pub stress_tolerance: Option<f64>,
    /// Iterations between checks (Yade's scripts run 1000 at a time).
    pub check_interval: u64,
    /// Give up after this many iterations.
    pub max_iterations: u64,
}

impl Default for Equilibrium {
    fn default() -> Self {
        Equilibrium {
            unbalanced_tolerance: 0.001,
            stress_tolerance: Some(0.001),
            check_interval: 1000,
            max_iterations: 10_000_000,
        }
    }
}
