//! The six box walls as Yade represents them in the triangulation: fictitious spheres of
//! radius R = FAR·(yMax − yMin), tangent to the box faces from outside (docs/yade-2pfv.md §1.2).
//!
//! Wall `k` (0..6) is xmin, xmax, ymin, ymax, zmin, zmax; its vertex id is `N + k`.

use crate::packing::Aabb;

/// Yade's hard-coded far factor of the wall spheres (`Network::FAR`).
pub const FAR: f64 = 50000.0;

/// Names of the walls in contract order.
pub const WALL_NAMES: [&str; 6] = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"];

/// One box face as Yade's triangulation sees it: its plane and the fictitious sphere that
/// stands for it (the DEM's wall bodies are `dem::Wall`, their planes `dem::WallPlane`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSphere {
    /// Axis of the normal: 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// Component of the inward unit normal along `axis`: +1 for a min wall, −1 for a max wall.
    pub inward: f64,
    /// Plane coordinate along `axis`.
    pub plane: f64,
    /// Centre of the fictitious sphere (outside the box, at distance `radius` from the plane).
    pub center: [f64; 3],
    /// Radius of the fictitious sphere.
    pub radius: f64,
}

impl WallSphere {
    /// Inward unit normal.
    pub fn normal(&self) -> [f64; 3] {
        let mut n = [0.0; 3];
        n[self.axis] = self.inward;
        n
    }
}

/// The six walls of a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSpheres(pub [WallSphere; 6]);

impl WallSpheres {
    /// The wall spheres exactly as Yade's `addBoundary` + `addBoundingPlane` place them for a box
    /// (the spheres' extents with `boundaryUseMaxMin`), to the bit: tangential centre
    /// coordinates `0.5·(min + max)`, normal coordinate `plane − (n·FAR)·Ly`.
    pub fn yade(bbox: &Aabb) -> WallSpheres {
        let ly = bbox.max[1] - bbox.min[1];
        let radius = FAR * ly;
        WallSpheres(std::array::from_fn(|k| {
            let axis = k / 2;
            let is_min = k % 2 == 0;
            let inward = if is_min { 1.0 } else { -1.0 };
            let plane = if is_min {
                bbox.min[axis]
            } else {
                bbox.max[axis]
            };
            let mut center = [0.0; 3];
            for (a, c) in center.iter_mut().enumerate() {
                *c = if a == axis {
                    plane - (inward * FAR) * ly
                } else {
                    0.5 * (bbox.min[a] + bbox.max[a])
                };
            }
            WallSphere {
                axis,
                inward,
                plane,
                center,
                radius,
            }
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_spheres_touch_the_faces_from_outside() {
        let b = Aabb {
            min: [0.0, -1.0, 2.0],
            max: [1.0, 3.0, 5.0],
        };
        let w = WallSpheres::yade(&b);
        assert_eq!(w.0[0].radius, 50000.0 * 4.0);
        for wall in &w.0 {
            let c = wall.center[wall.axis];
            assert_eq!((c - wall.plane).abs(), wall.radius);
            assert!(
                (c - wall.plane) * wall.inward < 0.0,
                "centre outside the box"
            );
        }
        assert_eq!(w.0[3].center, [0.5, 3.0 + 200000.0, 3.5]);
    }
}
