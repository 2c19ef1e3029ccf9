//! Packing generation: a random loose cloud with a particle-size distribution (PSD) by mass,
//! compacted in a box by radius growth to a confining stress with the contact friction lowered
//! until a target porosity is reached (Chareyre's REFD procedure, as Yade's triaxial scripts),
//! then stabilised under stress-controlled walls to a small unbalanced force.
//!
//! The radii are makeCloud's deterministic quantiles of the number distribution implied by the
//! PSD, and the box is sized for N and the PSD, so the PSD holds at any N (Yade's makeCloud in a
//! fixed box shrinks it for large N). Growth scales all radii by one factor; the finished
//! packing is rescaled back to the nominal radii, which leaves the stress unchanged (contact
//! stiffness ∝ radius, so forces scale with length² like the wall areas).
//!
//! Same parameters and seed → bit-identical packing, on any number of threads.
//!
//! This module sits above both [`crate::packing`] (the packing as plain data, its porosity)
//! and [`crate::dem`] (the mechanics it compacts with), and neither of them imports it. It
//! owns the procedure and its parameters and reports; it must not reach into the DEM beyond
//! its public API.
//!
//! Here: the parameters, the reports and the error; `psd.rs`: the PSD and the radii it gives;
//! `cloud.rs`: the random generator and the initial cloud; `procedure.rs`:
//! [`generate_packing`] and its stages.

mod cloud;
mod procedure;
mod psd;

pub use cloud::{random_cloud, Rng};
pub use procedure::{friction_guess, generate_packing, generate_packing_with, PROGRESS_SECONDS};
pub use psd::{psd_fractions, Psd, PsdClass};

use crate::dem::{CompactionParams, DemError, DemParams, Equilibrium, FrictMat, WallControlParams};
use crate::packing::{Aabb, Packing, PorosityMeasure};
use serde::{Deserialize, Serialize};

/// Why a packing could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error("invalid PSD: {0}")]
    InvalidPsd(String),
    #[error("invalid parameters: {0}")]
    InvalidParams(String),
    #[error(
        "could not place {n} spheres in the cloud box even at solid fraction {solid_fraction:.3}"
    )]
    Cloud { n: usize, solid_fraction: f64 },
    /// The procedure ran to the end (a stable packing at the confining stress) but its porosity
    /// is outside the tolerance; the packing and its report are in `result`.
    #[error("stage stabilisation: porosity {achieved:.4} reached, target {target} ± {tolerance} missed (compaction friction {friction_deg:.3}°, best of {attempts} clouds; at N = {n} the porosity of the measured region fluctuates from cloud to cloud)")]
    PorosityUnreachable {
        target: f64,
        achieved: f64,
        tolerance: f64,
        friction_deg: f64,
        n: usize,
        attempts: usize,
        result: Box<(Packing, GenerationReport)>,
    },
    #[error("stage {stage}: porosity {achieved:.4} reached, target {target} is looser: the packing is too dense already at the initial friction {friction_deg:.3}° (the frictions tried were raised up to there); ask for a denser target, or a higher initial friction")]
    PorosityTooLoose {
        stage: String,
        target: f64,
        achieved: f64,
        friction_deg: f64,
    },
    /// The DEM failed in a stage (no equilibrium within the iteration limit, a non-finite
    /// state).
    #[error("stage {stage}: {source}")]
    Stage {
        stage: String,
        #[source]
        source: DemError,
    },
    #[error(transparent)]
    Dem(#[from] DemError),
}

/// What the compaction aims at.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum PackingTarget {
    /// Lower the friction from `initial_friction_deg` until the box porosity reaches this value.
    Porosity(f64),
    /// Compact at a fixed friction (`initial_friction_deg`), whatever porosity results
    /// (Yade's example procedure: 15°).
    FixedFriction,
}

/// Every knob of the generator, with defaults that follow Yade's drainage example where it has
/// one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerateParams {
    pub n: usize,
    pub psd: Psd,
    pub seed: u64,
    pub target: PackingTarget,
    /// Allowed porosity error (the procedure aims at the target from above).
    pub porosity_tolerance: f64,
    /// Which porosity the target refers to.
    pub porosity_measure: PorosityMeasure,
    /// Confining stress (Pa, compressive positive); Yade's example: 1e5.
    pub confining_stress: f64,
    /// Sphere material; its friction angle is set by the procedure.
    pub material: FrictMat,
    /// Wall material (frictionless in Yade's example).
    pub wall_material: FrictMat,
    /// Friction during the first compaction (degrees); `None`: from [`friction_guess`] for a
    /// porosity target, 15° (Yade's example) otherwise.
    pub initial_friction_deg: Option<f64>,
    /// Friction during the final stabilisation (degrees; Yade's example: 30).
    pub final_friction_deg: f64,
    /// Solid fraction of the initial random cloud.
    pub cloud_solid_fraction: f64,
    /// Clouds tried at most when a porosity target is missed (see [`generate_packing`]).
    pub cloud_attempts: usize,
    /// Friction factor per REFD stage.
    pub friction_decay: f64,
    /// Smallest friction tried (degrees) before declaring the target unreachable.
    pub min_friction_deg: f64,
    /// Iterations at most per REFD stage (a stage also ends at coarse equilibrium).
    pub refd_iterations: u64,
    /// Iterations between porosity and equilibrium checks during compaction.
    pub check_interval: u64,
    /// From this radius ratio `r_max/r_min` up the PSD is wide: the DEM scales the spheres'
    /// densities by `(r_max/r)²` (every sphere then has the critical time step of the largest,
    /// see [`Dem::scale_density_to_largest`](crate::dem::Dem::scale_density_to_largest); the
    /// static packing does not depend on the masses) and widens the Verlet skin to
    /// `wide_skin · r_max` (the skin changes the speed only, never a bit of the result).
    /// Below it (the seed's PSD: 2.34) the DEM runs as Yade's, with the step of the smallest
    /// sphere.
    pub wide_psd_ratio: f64,
    /// The Verlet skin of a wide PSD, in largest radii.
    pub wide_skin: f64,
    pub dem: DemParams,
    pub control: WallControlParams,
    pub compaction: CompactionParams,
    /// Equilibrium after the first compaction (Yade's example: unbalanced < 0.01, stress 0.1 %).
    pub compaction_equilibrium: Equilibrium,
    /// Equilibrium of the finished packing (unbalanced < 0.001, stress 0.1 %).
    pub final_equilibrium: Equilibrium,
}

impl Default for GenerateParams {
    fn default() -> Self {
        GenerateParams {
            n: 1000,
            psd: Psd::default(),
            seed: 1,
            target: PackingTarget::Porosity(0.34),
            porosity_tolerance: 0.005,
            porosity_measure: PorosityMeasure::default(),
            confining_stress: 1e5,
            material: FrictMat::default(),
            wall_material: FrictMat::frictionless_wall(),
            initial_friction_deg: None,
            final_friction_deg: 30.0,
            cloud_solid_fraction: 0.25,
            cloud_attempts: 4,
            friction_decay: 0.8,
            min_friction_deg: 0.05,
            refd_iterations: 2000,
            check_interval: 200,
            wide_psd_ratio: 3.0,
            wide_skin: 0.25,
            dem: DemParams::default(),
            control: WallControlParams {
                max_vel: 10.0,
                ..WallControlParams::default()
            },
            // Yade's growth rates, but a 10× faster final adjustment (1e-4 per control step) so
            // the stress settles in a few hundred iterations rather than thousands
            compaction: CompactionParams {
                final_max_multiplier: 1.0001,
                ..CompactionParams::default()
            },
            compaction_equilibrium: Equilibrium::fixed_checks(0.01, Some(0.01), 200, 2_000_000),
            final_equilibrium: Equilibrium::fixed_checks(0.001, Some(0.001), 200, 2_000_000),
        }
    }
}

/// One stage of the procedure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    pub name: String,
    pub iterations: u64,
    pub seconds: f64,
    pub porosity: f64,
    pub friction_deg: f64,
}

/// What the generator did and reached.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationReport {
    pub n: usize,
    pub seed: u64,
    /// Porosity by the target's measure (interior by default).
    pub porosity: f64,
    /// Box porosity `(V_box − ΣV_i)/V_box` between the final walls (Yade's `triax.porosity`).
    pub box_porosity: f64,
    pub porosity_measure: PorosityMeasure,
    /// The region the porosity is measured in (the final box for the box measure).
    pub porosity_region: Aabb,
    /// True when the interior region's margin was capped (an axis narrower than 3
    /// margins: few spheres, or few large ones; see [`interior_region`](crate::packing::interior_region)), so the porosity includes part
    /// of the wall layers.
    pub porosity_region_capped: bool,
    /// Mean wall stress, Yade's sign (negative = compression).
    pub mean_stress: f64,
    pub unbalanced_force: f64,
    pub iterations: u64,
    /// Friction angle at the end of compaction (the one that reached the porosity).
    pub compaction_friction_deg: f64,
    pub psd: Vec<PsdClass>,
    /// The final walls (rescaled to the nominal radii).
    pub bbox: Aabb,
    pub cloud_side: f64,
    /// Clouds drawn (1 unless a porosity target was missed on the first).
    pub cloud_attempts: usize,
    /// Seed of the cloud that was kept (the seed itself on the first attempt).
    pub cloud_seed: u64,
    pub growth_factor: f64,
    pub contacts: usize,
    pub wall_contacts: usize,
    pub seconds: f64,
    pub stages: Vec<StageReport>,
}
