//! Exact-profile kernels: the exact inscribed pore-body sphere and converged MS-P roots,
//! including throats with wall vertices (walls as planes).
//!
//! PLACEHOLDER: being written (exact-kernels work); the signatures are fixed.

use super::msp::MspBranch;
use super::{CellVertex, Vec3};

/// The exact pore-body sphere of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactBody {
    pub radius: f64,
    /// True when a sphere tangent to all four vertices (walls as planes) exists and was
    /// returned; false when the documented fallback was used.
    pub tangent: bool,
}

/// An exact MS-P result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactMsp {
    pub radius: f64,
    pub branch: MspBranch,
    /// |ΔF(r)| / L(r) at the returned radius.
    pub residual: f64,
}

/// The exact inscribed sphere of a cell (walls as planes).
pub fn body_radius_exact(_v: &[CellVertex; 4]) -> ExactBody {
    unimplemented!("exact body radius")
}

/// MS-P between three spheres with the root converged to ≤ 1e-14 relative.
pub fn msp_exact(_pa: &Vec3, _ra: f64, _pb: &Vec3, _rb: f64, _pc: &Vec3, _rc: f64) -> ExactMsp {
    unimplemented!("exact MS-P")
}

/// MS-P of a throat with one or two wall vertices, the walls as planes.
pub fn msp_wall_facet(_v: &[CellVertex; 3]) -> ExactMsp {
    unimplemented!("MS-P with walls as planes")
}
