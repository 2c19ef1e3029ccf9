//! Cell vertices as the solids and regions of the clearance engine, walls as planes: a sphere
//! vertex is a sphere solid and a point of the region, a wall vertex the half-space behind its
//! plane and a direction of the region (its outward normal, the limit of Yade's far wall
//! centre). The bridge between [`super::CellVertex`] and [`super::exact_clearance`], which
//! knows nothing about cells.

use super::exact_clearance::{LocalCoordinates, Region, Solid};
use super::CellVertex;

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
pub(crate) fn region_of(vertices: &[CellVertex], coords: &LocalCoordinates) -> Region {
    let mut points = Vec::with_capacity(4);
    let mut dirs = Vec::with_capacity(3);
    for v in vertices {
        match v {
            CellVertex::Sphere { center, .. } => points.push(coords.point(center)),
            CellVertex::Wall(w) => {
                let n = w.normal();
                dirs.push([-n[0], -n[1], -n[2]]);
            }
        }
    }
    Region::new(&points, &dirs)
}
