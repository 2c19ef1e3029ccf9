//! Fidelity profiles: `yade` reproduces Yade 2023.02a pore by pore, quirks included; `exact`
//! does the method right. Every difference between them is one named switch here, grouped by
//! the stage that reads it ([`NetworkOptions`], [`DrainageOptions`], [`ForceOptions`]).
//!
//! This is the only module that turns a [`Profile`] into behaviour: stages read their switches,
//! never the profile's name. A scene may override single switches (`[network]`, `[drainage]`,
//! `[forces]`, and the equilibrium modes of `[deformation]`).

use crate::dem::EquilibriumMode;
use serde::{Deserialize, Serialize};

/// The named profile a run starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    Yade,
    Exact,
}

impl Profile {
    pub fn name(self) -> &'static str {
        match self {
            Profile::Yade => "yade",
            Profile::Exact => "exact",
        }
    }

    /// Every switch of the profile.
    pub fn options(self) -> ProfileOptions {
        ProfileOptions {
            network: NetworkOptions::for_profile(self),
            drainage: DrainageOptions::for_profile(self),
            forces: ForceOptions::for_profile(self),
            deformation: DeformationOptions::for_profile(self),
        }
    }
}

/// The switches of one run, by stage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfileOptions {
    pub network: NetworkOptions,
    pub drainage: DrainageOptions,
    pub forces: ForceOptions,
    /// Not in `run.json`'s `options` (a rigid run has no DEM): a coupled run records the
    /// criteria as run under `deformation.equilibrium`.
    #[serde(skip_serializing, default = "DeformationOptions::exact")]
    pub deformation: DeformationOptions,
}

/// How the pore-body (inscribed sphere) radius is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyRadiusMethod {
    /// Yade's Cayley–Menger grid scan: the last grid point k·min(r)/50 before the first sign
    /// change of the determinant, or ~1000 grid steps when there is none (docs/yade-2pfv.md §3).
    YadeScan,
    /// The exact sphere tangent to the four solids (walls as planes), solved directly: the
    /// smallest positive tangent radius, wherever its centre lies — the root Yade's scan
    /// approaches from below. Without a positive root (strongly overlapping spheres), the
    /// largest sphere centred in the cell that overlaps none of the four. Its sphere can lie
    /// far outside the cell (flat cells: up to 99·r_max on the extremes suite's packings).
    Exact,
    /// The exact profile's (issue 13): the pore body inside the pore, the largest sphere
    /// centred in the cell that overlaps none of its four solids. Computed as the tangent
    /// sphere when its centre lies inside the cell, else that largest sphere
    /// (`body_radius_exact(..).radius`); never beyond the cell. The tangent centre lies
    /// outside about a third of the cells of a dense packing, where this radius is ~20 %
    /// smaller in the median than `exact` (docs/exact-geometry.md, `scripts/body_radius.py`).
    InCell,
    /// The largest sphere centred in the cell that overlaps none of its four solids, searched
    /// on every cell (`body_radius_inscribed`): the definition `in-cell` computes faster. They
    /// agree on every cell of n1000 and bench40k; about twice the body radius stage's time
    /// (`scripts/body_radius.py`).
    Inscribed,
}

/// How MS-P roots are solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MspSolver {
    /// Yade's bracket, decision tree and bisection to 1e-6·r_max (docs/yade-2pfv.md §4.2).
    YadeBisection,
    /// The same decision tree, the root converged by Brent's method to a bracket of 4ε·r
    /// (≤ 1e-14 relative).
    Converged,
}

/// Entry radius of throats that have a wall vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallThroatMethod {
    /// |inscribed circle| computed with the huge wall spheres, as Yade (docs/yade-2pfv.md §4.1, §4.3).
    InscribedHugeSpheres,
    /// MS-P with the wall as a plane.
    MspPlanes,
}

/// Constants in the volumes of cells with wall vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallVolumeConstants {
    /// Yade's literal 0.33333333333 (1 wall) and 0.333333333 (2 walls).
    YadeLiteral,
    /// 1/3.
    Exact,
}

/// The solid angles of the sphere sectors inside a cell with wall vertices (its solid volume).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolidVolumeMethod {
    /// Yade's `volumeSolidPore`: the sector towards the far fictitious wall centres, solid
    /// angle with `atan` (docs/yade-2pfv.md §2.2).
    YadeFarCentres,
    /// The sector bounded by the wall planes (their normals), solid angle with `atan2`.
    WallPlanes,
}

/// The frame the network's geometry is computed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coordinates {
    /// The packing's coordinates as given, as Yade: every difference of two centres carries a
    /// rounding error of ε·|x| (and Yade's literal thirds one of ~1e-9·|x| in the volumes of
    /// cells with two walls), so the numbers depend on where the origin is. A run warns when
    /// |x|/r_min exceeds 1e3 (`network::checks`).
    Input,
    /// Coordinates centred on the box (the box centre subtracted before the triangulation):
    /// the geometry does not depend on a translation of the packing beyond the rounding of
    /// the input itself. The network's walls stay in the input's coordinates.
    BoxCentred,
}

/// How the void volume of a cell is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VoidVolumeMethod {
    /// Yade's: cell volume minus the spheres' sectors r³Ω/3 (`network.solid_volume`): wrong
    /// (even negative) when a sphere reaches through the face opposite its centre, and the
    /// lens of an overlapping pair is counted twice.
    Sectors,
    /// Cell volume minus the exact volume of the union of the vertex spheres' pieces inside
    /// the cell (walls as planes; `geometry::union_volume`): never negative, lenses counted
    /// once, a sphere reaching through a face cut by it. Reads neither `solid_volume` nor (for
    /// the cell volume) anything but 1/3. The exact profile's default: in closed form on every
    /// cell but those where three spheres share a point (integrated over slices: none of
    /// n1000's 5,600 cells; docs/exact-geometry.md).
    ExactUnion,
}

/// Every network switch; a profile is a set of defaults for these.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkOptions {
    pub body_radius: BodyRadiusMethod,
    pub msp_solver: MspSolver,
    /// The MS-P root's relative tolerance: `yade-bisection` stops at a bracket of this·r_max,
    /// `converged` at this·r (never below 4ε); `None`: the solver's own (1e-6 and 4ε).
    pub msp_tolerance: Option<f64>,
    pub wall_throats: WallThroatMethod,
    pub wall_volume_constants: WallVolumeConstants,
    pub solid_volume: SolidVolumeMethod,
    pub coordinates: Coordinates,
    pub void_volume: VoidVolumeMethod,
}

impl NetworkOptions {
    pub fn for_profile(profile: Profile) -> Self {
        match profile {
            Profile::Yade => NetworkOptions {
                body_radius: BodyRadiusMethod::YadeScan,
                msp_solver: MspSolver::YadeBisection,
                msp_tolerance: None,
                wall_throats: WallThroatMethod::InscribedHugeSpheres,
                wall_volume_constants: WallVolumeConstants::YadeLiteral,
                solid_volume: SolidVolumeMethod::YadeFarCentres,
                coordinates: Coordinates::Input,
                void_volume: VoidVolumeMethod::Sectors,
            },
            Profile::Exact => NetworkOptions {
                body_radius: BodyRadiusMethod::InCell,
                msp_solver: MspSolver::Converged,
                msp_tolerance: None,
                wall_throats: WallThroatMethod::MspPlanes,
                wall_volume_constants: WallVolumeConstants::Exact,
                solid_volume: SolidVolumeMethod::WallPlanes,
                coordinates: Coordinates::BoxCentred,
                void_volume: VoidVolumeMethod::ExactUnion,
            },
        }
    }
}

/// When the wetting phase's trapping is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrappingAt {
    /// Yade's stepped `invasion()`: every pore reachable at a step's pc drains within the step
    /// (closure), and trapping is decided once, at the end of the step.
    StepEnd,
    /// Event-resolved invasion percolation, trapping decided after each pressure level: the
    /// whole burst of the front at one quasi-static pc (entry pressures equal within
    /// `tie_tolerance`), cascade included. Independent of sphere and throat numbering.
    Level,
    /// Event-resolved, trapping decided after every single Haines jump, also between the
    /// members of a burst at one pc — whose order (and so the trapped set) then follows the
    /// throat numbering where entry pressures tie.
    Event,
}

/// How the front advances (`drainage.invasion`).
///
/// With `step-end` trapping the two differ: `stepped` is Yade's `invasion()` at each pc of the
/// schedule (closure within the step, trapping at its end), and the step size matters.
/// `event-resolved` advances one pressure level at a time, so every level is its own step:
/// `event-resolved` with `step-end` trapping is the same drainage as with `level` trapping.
/// With `level` or `event` trapping the invasion is always event-resolved (the order of the
/// Haines jumps is what trapping is decided on): `stepped` then only means the rows are read
/// at the schedule's pc, as `event-resolved` does whenever a schedule is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Invasion {
    /// Over the pc schedule (Yade's; without a schedule Yade's own protocol schedule).
    Stepped,
    /// Invasion percolation, one pressure level (or Haines jump) after another; a schedule
    /// only chooses the pc at which the rows are read.
    EventResolved,
}

/// Every drainage switch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrainageOptions {
    pub invasion: Invasion,
    pub trapping_at: TrappingAt,
    /// `level` trapping: running maxima within this relative distance of a level's first one
    /// belong to the level (0: bitwise ties only).
    pub tie_tolerance: f64,
}

/// The default `drainage.tie_tolerance` (see `docs/extremes.md` for the measurement).
pub const DEFAULT_TIE_TOLERANCE: f64 = 1e-12;

impl DrainageOptions {
    pub fn for_profile(profile: Profile) -> Self {
        DrainageOptions {
            invasion: match profile {
                Profile::Yade => Invasion::Stepped,
                Profile::Exact => Invasion::EventResolved,
            },
            trapping_at: match profile {
                Profile::Yade => TrappingAt::StepEnd,
                Profile::Exact => TrappingAt::Level,
            },
            tie_tolerance: DEFAULT_TIE_TOLERANCE,
        }
    }
}

/// Which fluid forces act on the grains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceMethod {
    /// Yade's `computeCapillaryForce`: pressure only, Yade's cross-sections and wall angles
    /// (docs/yade-2pfv.md §6).
    YadePressure,
    /// The seed's Eq. 3: pressure on the exact wetted surfaces plus the interfacial tension
    /// along the contact lines.
    Exact,
}

/// How the interfacial tension acts in the exact forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactLines {
    /// The MS-P contact loop at r_t with the meniscus slope β (normal and in-plane parts).
    Msp,
    /// The MS-P contact loop, normal part only.
    MspNormalOnly,
    /// Δp·A_f shared by Yade's solid lines (the `yade` profile's term 2 at interfaces only).
    SolidLines,
}

/// Every force switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceOptions {
    pub method: ForceMethod,
    /// Read by the exact method only.
    pub contact_lines: ContactLines,
}

impl ForceOptions {
    pub fn for_profile(profile: Profile) -> Self {
        ForceOptions {
            method: match profile {
                Profile::Yade => ForceMethod::YadePressure,
                Profile::Exact => ForceMethod::Exact,
            },
            contact_lines: ContactLines::Msp,
        }
    }
}

/// Every switch of the deformable skeleton's run (the coupled drainage's DEM).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeformationOptions {
    /// When a pc step's DEM run is at equilibrium (`deformation.step_equilibrium.mode`):
    /// `fixed-checks` is Yade's protocol (1000 iterations at a time until the unbalanced force
    /// is below 0.01, which it always is at the first check); `converged` stops when the strain
    /// has stopped moving (`docs/quasi-static.md`).
    pub step_equilibrium: EquilibriumMode,
    /// The same for the isotropic stabilisation before the drainage
    /// (`deformation.stabilisation.mode`); under `converged` the oedometer set-up after it is
    /// also run until its strain has stayed put over a whole `settle_iterations` window, so
    /// that its transient is not recorded as the drainage's strain.
    pub stabilisation: EquilibriumMode,
}

impl DeformationOptions {
    fn exact() -> Self {
        Self::for_profile(Profile::Exact)
    }

    pub fn for_profile(profile: Profile) -> Self {
        match profile {
            Profile::Yade => DeformationOptions {
                step_equilibrium: EquilibriumMode::FixedChecks,
                stabilisation: EquilibriumMode::FixedChecks,
            },
            Profile::Exact => DeformationOptions {
                step_equilibrium: EquilibriumMode::Converged,
                stabilisation: EquilibriumMode::Converged,
            },
        }
    }
}
