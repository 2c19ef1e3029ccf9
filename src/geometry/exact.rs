//! Exact-profile kernels: the exact inscribed pore-body sphere and converged MS-P roots,
//! including throats with wall vertices (walls as planes).
//!
//! What the yade profile approximates, these solve directly: the body sphere tangent to the
//! four solids (Yade: a grid scan of a 6×6 determinant), the MS-P root to ≤ 1e-14 relative
//! (Yade: bisection to 1e-6·r_max) with a well-conditioned inscribed circle as the bracket's top,
//! and MS-P on throats with a wall vertex, the wall taken as a plane (Yade: the inscribed circle
//! with the wall's huge sphere). Walls are always planes here, never Yade's far spheres.
//!
//! The geometric engine (tangent balls, largest clearance in a region) is
//! [`super::exact_clearance`]; the MS-P root solver and the three-sphere MS-P are in
//! [`super::exact_msp`]; the cross-sections with walls in [`super::exact_wall_msp`]. Every
//! function is pure; none panics or returns NaN on finite input (non-finite input propagates).

// `!(x > t)` is used on purpose: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::exact_clearance::{inscribed_tangent, max_clearance, Normalization, Region, Solid};
use super::msp::MspBranch;
use super::{CellVertex, Vec3};

/// The exact pore-body sphere of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactBody {
    pub radius: f64,
    /// True when a sphere tangent to all four vertices (walls as planes) exists and was
    /// returned; false when the documented fallback was used.
    pub tangent: bool,
    /// Centre of the returned sphere (the cell's first sphere centre for a zero radius with
    /// no candidate, i.e. never in practice).
    pub center: Vec3,
}

/// An exact MS-P result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactMsp {
    pub radius: f64,
    pub branch: MspBranch,
    /// |ΔF(r)| / L(r) at the returned radius (∞ for a closed throat, radius 0).
    pub residual: f64,
}

/// The solid of a cell vertex: a sphere, or the half-space behind a wall plane.
pub(crate) fn solid_of(v: &CellVertex) -> Solid {
    match v {
        CellVertex::Sphere { center, radius } => Solid::Sphere {
            center: *center,
            radius: *radius,
        },
        CellVertex::Wall(w) => Solid::Plane {
            normal: w.normal(),
            offset: w.inward * w.plane,
        },
    }
}

/// The region spanned by vertices: sphere centres as points, outward wall normals as
/// directions (the limit of Yade's far wall centres).
pub(crate) fn region_of(vertices: &[CellVertex], norm: &Normalization) -> Region {
    let mut points = Vec::with_capacity(4);
    let mut dirs = Vec::with_capacity(3);
    for v in vertices {
        match v {
            CellVertex::Sphere { center, .. } => points.push(norm.point(center)),
            CellVertex::Wall(w) => {
                let n = w.normal();
                dirs.push([-n[0], -n[1], -n[2]]);
            }
        }
    }
    Region::new(&points, &dirs)
}

/// The exact inscribed sphere of a cell (walls as planes).
///
/// **Tangent sphere.** The pore body is the sphere (P, R) externally tangent to the four
/// solids: |P − cᵢ| = rᵢ + R for a sphere, nⱼ·P − wⱼ = R for a wall (distance R to the plane,
/// P on the inner side). With a sphere c₀ as origin, the other three conditions minus the
/// squared first are linear in (P, R); eliminating P leaves a quadratic in R (solved without
/// cancellation, then polished by a Newton step on the unsquared equations; see
/// [`super::exact_clearance`]). The inputs are centred and scaled by a power of two, so the
/// result is translation invariant and scale covariant.
///
/// **Which root.** The quadratic has up to two roots, both genuine external tangencies when
/// positive: typically the pore sphere and a larger sphere touching the four from outside the
/// cell (the other root is negative for a regular tetrahedron: the sphere enclosing the four).
/// The pore body is the **smallest positive root whose centre lies in the cell** K =
/// conv(sphere centres) + cone(outward wall normals), the limit of the tetrahedron with Yade's
/// far wall centres (for 1 wall: the prism from the sphere triangle down to the wall; 2 walls:
/// the wedge from the sphere pair down to the corner line; 3 walls: the box from the centre to
/// the corner). This is the root Yade's scan approaches from below (its first sign change of
/// det M(R)) whenever that root's centre is in the cell, and then `tangent = true`.
///
/// **Fallback** (`tangent = false`): when no positive root has its centre in the cell (no real
/// root: strongly overlapping spheres; or a flat cell whose tangent spheres lie on either side
/// of it), the radius is the **largest sphere centred in the cell that overlaps none of the four
/// solids**, max over P ∈ K of min clearance(P), or 0 if the solids cover the cell. It is
/// computed exactly by enumerating the points where k + 1 clearances are equal on each k-face
/// of K ([`max_clearance`]), and it equals the tangent radius when the tangent centre reaches
/// the boundary of the cell, so the body radius is continuous there. A cell without a sphere
/// (4 wall vertices, never seen) gives 0.
///
/// Accuracy: ~1e-15 relative on ordinary cells (checked against 40-digit arithmetic in the
/// tests); `tangent = true` results are always within 1 grid step δ = min r/50 above
/// [`super::body_radius::body_radius_yade`] for cells without walls (spec §3).
pub fn body_radius_exact(v: &[CellVertex; 4]) -> ExactBody {
    let raw: Vec<Solid> = v.iter().map(solid_of).collect();
    let norm = Normalization::of(&raw);
    let solids: Vec<Solid> = raw.iter().map(|s| norm.solid(s)).collect();
    let region = region_of(v, &norm);
    let unscale = |p: &Vec3| -> Vec3 {
        [
            p[0] * norm.scale + norm.origin[0],
            p[1] * norm.scale + norm.origin[1],
            p[2] * norm.scale + norm.origin[2],
        ]
    };
    if let Some(ball) = inscribed_tangent(&solids, &region) {
        return ExactBody {
            radius: ball.radius * norm.scale,
            tangent: true,
            center: unscale(&ball.center),
        };
    }
    match max_clearance(&solids, &region) {
        Some(ball) if ball.radius > 0.0 => ExactBody {
            radius: ball.radius * norm.scale,
            tangent: false,
            center: unscale(&ball.center),
        },
        Some(ball) => ExactBody {
            radius: 0.0,
            tangent: false,
            center: unscale(&ball.center),
        },
        None => ExactBody {
            radius: 0.0,
            tangent: false,
            center: v[0].point(),
        },
    }
}

/// MS-P between three spheres with the root converged to ≤ 1e-14 relative.
///
/// See [`super::exact_msp::msp_three_spheres`] for the formulation, bracket and extremes.
pub fn msp_exact(pa: &Vec3, ra: f64, pb: &Vec3, rb: f64, pc: &Vec3, rc: f64) -> ExactMsp {
    super::exact_msp::msp_three_spheres(pa, ra, pb, rb, pc, rc)
}

/// MS-P of a throat with one or two wall vertices, the walls as planes.
///
/// See [`super::exact_wall_msp::msp_with_walls`] for the cross-sections and their force
/// balance. A facet without a wall is passed to [`msp_exact`]; a facet with three wall
/// vertices (only ever towards an infinite cell, never a throat) gives radius 0 ("never
/// invaded", as Yade's hull facets), branch `Rmax`, residual ∞.
pub fn msp_wall_facet(v: &[CellVertex; 3]) -> ExactMsp {
    super::exact_wall_msp::msp_with_walls(v)
}

/// The largest clearance of a facet region (in its plane), used for the top of the MS-P
/// bracket when no tangent circle lies in the facet; 0 when the solids close the facet.
pub(crate) fn facet_inscribed_radius(vertices: &[CellVertex]) -> f64 {
    let raw: Vec<Solid> = vertices.iter().map(solid_of).collect();
    let norm = Normalization::of(&raw);
    let solids: Vec<Solid> = raw.iter().map(|s| norm.solid(s)).collect();
    let region = region_of(vertices, &norm);
    let r = match inscribed_tangent(&solids, &region) {
        Some(ball) => ball.radius,
        None => max_clearance(&solids, &region).map_or(0.0, |b| b.radius.max(0.0)),
    };
    r * norm.scale
}
