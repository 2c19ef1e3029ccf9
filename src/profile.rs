//! Fidelity profiles: `yade` reproduces Yade 2023.02a pore by pore, quirks included; `exact`
//! does the method right. Every difference between them is one named switch here.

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
}

/// How the pore-body (inscribed sphere) radius is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyRadiusMethod {
    /// Yade's Cayley–Menger grid scan: the last grid point k·min(r)/50 before the first sign
    /// change of the determinant, or ~1000 grid steps when there is none (spec §3).
    YadeScan,
    /// The exact sphere tangent to the four solids (walls as planes), solved directly: the
    /// smallest positive tangent radius, wherever its centre lies — the root Yade's scan
    /// approaches from below. Without a positive root (strongly overlapping spheres), the
    /// largest sphere centred in the cell that overlaps none of the four.
    Exact,
    /// The tangent sphere only if its centre lies inside the cell, else the largest sphere
    /// centred in the cell that overlaps none of the four: a different pore-body model (the
    /// tangent centre lies outside about a third of the cells of a dense packing, where this
    /// radius is ~16 % smaller in the median).
    InCell,
}

/// How MS-P roots are solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MspSolver {
    /// Yade's bracket, decision tree and bisection to 1e-6·r_max (spec §4.2).
    YadeBisection,
    /// The root converged to ≤ 1e-14 relative (bracketed Newton/bisection hybrid).
    Converged,
}

/// Entry radius of throats that have a wall vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallThroatMethod {
    /// |inscribed circle| computed with the huge wall spheres, as Yade (spec §4.1, §4.3).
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

/// Every network switch; a profile is a set of defaults for these.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkOptions {
    pub body_radius: BodyRadiusMethod,
    pub msp_solver: MspSolver,
    pub wall_throats: WallThroatMethod,
    pub wall_volume_constants: WallVolumeConstants,
}

impl NetworkOptions {
    pub fn for_profile(profile: Profile) -> Self {
        match profile {
            Profile::Yade => NetworkOptions {
                body_radius: BodyRadiusMethod::YadeScan,
                msp_solver: MspSolver::YadeBisection,
                wall_throats: WallThroatMethod::InscribedHugeSpheres,
                wall_volume_constants: WallVolumeConstants::YadeLiteral,
            },
            Profile::Exact => NetworkOptions {
                body_radius: BodyRadiusMethod::Exact,
                msp_solver: MspSolver::Converged,
                wall_throats: WallThroatMethod::MspPlanes,
                wall_volume_constants: WallVolumeConstants::Exact,
            },
        }
    }
}
