//! Geometry kernels: pure functions on a few points and radii.
//!
//! Each kernel lives in its own file with its reference values and extreme-case tests. The
//! `yade` variants reproduce Yade 2023.02a's floating-point operation order where the result
//! is sensitive to it (wall throats with huge spheres, the body-radius determinant signs); the
//! exact variants solve the same geometric problems directly. Nothing here knows about cells,
//! throats or reservoirs.

pub mod ball_polyhedron;
pub mod body_radius;
pub mod cell_volume;
pub mod exact;
pub mod exact_body;
pub mod exact_clearance;
pub mod exact_msp;
pub mod exact_solids;
pub mod exact_wall_msp;
pub mod inscribed_circle;
pub mod linalg;
pub mod msp;
#[cfg(test)]
#[path = "../../tests/common/proptest_seed.rs"]
pub(crate) mod proptest_seed;
pub mod solid_angle;
#[cfg(test)]
pub(crate) mod test_support;
pub mod union_volume;
pub mod vec3;

pub use vec3::Vec3;

use crate::walls::WallSphere;

/// A vertex of a cell: a real sphere or one of the six walls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellVertex {
    Sphere { center: Vec3, radius: f64 },
    Wall(WallSphere),
}

impl CellVertex {
    /// Vertex `id` of a network of `packing` in the box of `walls`: sphere `id` for
    /// `id < N`, wall `id − N` otherwise.
    pub fn of(
        id: u32,
        packing: &crate::packing::Packing,
        walls: &crate::walls::WallSpheres,
    ) -> Self {
        let id = id as usize;
        let n = packing.len();
        if id >= n {
            CellVertex::Wall(walls.0[id - n])
        } else {
            let c = packing.centers[id];
            CellVertex::Sphere {
                center: [c.x, c.y, c.z],
                radius: packing.radii[id],
            }
        }
    }

    /// The point the triangulation uses: the sphere centre, or the far centre of a wall.
    pub fn point(&self) -> Vec3 {
        match self {
            CellVertex::Sphere { center, .. } => *center,
            CellVertex::Wall(w) => w.center,
        }
    }

    /// The radius the triangulation uses (the huge radius for a wall).
    pub fn radius(&self) -> f64 {
        match self {
            CellVertex::Sphere { radius, .. } => *radius,
            CellVertex::Wall(w) => w.radius,
        }
    }

    pub fn is_wall(&self) -> bool {
        matches!(self, CellVertex::Wall(_))
    }
}
