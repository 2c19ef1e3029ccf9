//! Cell (tetrahedron or wall prism) volumes and the solid volume of the spheres inside a cell
//! (docs/yade-2pfv.md §2).

use super::solid_angle::{solid_angle, solid_angle_yade};
use super::vec3::{cross, dot_eigen, sub, Vec3};
use super::CellVertex;
use crate::profile::WallVolumeConstants;
use crate::walls::WallSphere;

/// Yade's `Network::ONE_THIRD`.
const ONE_THIRD: f64 = 1.0 / 3.0;

/// Volume of a cell, by number of wall vertices (docs/yade-2pfv.md §2.1).
///
/// * 0 walls: the signed tetrahedron volume `−(1/6)·[(p0−p1)×(p0−p2)]·(p0−p3)` (positive for
///   CGAL's positively oriented cells).
/// * 1 wall: the right prism from the sphere triangle to the wall plane.
/// * 2 walls: Yade's two-pyramid decomposition towards the edge of the two planes.
/// * 3 walls: the box between the sphere centre and the three planes.
///
/// `constants` selects Yade's literal 0.33333333333 / 0.333333333 or an exact 1/3 in the
/// 1- and 2-wall formulas. Cells with 4 wall vertices do not occur (the wall spheres are far
/// apart); they get volume 0.
pub fn cell_volume(v: &[CellVertex; 4], constants: WallVolumeConstants) -> f64 {
    let (third1, third2) = match constants {
        WallVolumeConstants::YadeLiteral => (0.33333333333, 0.333333333),
        WallVolumeConstants::Exact => (1.0 / 3.0, 1.0 / 3.0),
    };
    let mut spheres: [Vec3; 4] = [[0.0; 3]; 4];
    let mut walls: [Option<WallSphere>; 4] = [None; 4];
    let (mut ns, mut nw) = (0, 0);
    for x in v {
        match x {
            CellVertex::Sphere { center, .. } => {
                spheres[ns] = *center;
                ns += 1;
            }
            CellVertex::Wall(w) => {
                walls[nw] = Some(*w);
                nw += 1;
            }
        }
    }
    match nw {
        0 => {
            let [p0, p1, p2, p3] = spheres;
            -(1.0 / 6.0) * dot_eigen(&cross(&sub(&p0, &p1), &sub(&p0, &p2)), &sub(&p0, &p3))
        }
        1 => {
            let w = walls[0].unwrap();
            let a = w.axis;
            let [v0, v1, v2, _] = spheres;
            let area2 = cross(&sub(&v0, &v1), &sub(&v0, &v2))[a];
            (0.5 * area2 * (third1 * (v0[a] + v1[a] + v2[a]) - w.plane)).abs()
        }
        2 => {
            let (w0, w1) = (walls[0].unwrap(), walls[1].unwrap());
            let (c0, c1) = (w0.axis, w1.axis);
            let (a, b) = (spheres[0], spheres[1]);
            let (mut a_s, mut b_s) = (a, b);
            a_s[c0] = w0.plane;
            b_s[c0] = w0.plane;
            let vol1 = 0.5
                * cross(&sub(&a, &b_s), &sub(&b, &b_s))[c1]
                * (third2 * (2.0 * b[c1] + a[c1]) - w1.plane);
            let vol2 = 0.5
                * cross(&sub(&a_s, &b_s), &sub(&a, &b_s))[c1]
                * (third2 * (b[c1] + 2.0 * a[c1]) - w1.plane);
            (vol1 + vol2).abs()
        }
        3 => {
            let a = spheres[0];
            let [w0, w1, w2] = [walls[0].unwrap(), walls[1].unwrap(), walls[2].unwrap()];
            ((a[w0.axis] - w0.plane) * (a[w1.axis] - w1.plane) * (a[w2.axis] - w2.plane)).abs()
        }
        _ => 0.0,
    }
}

/// Solid volume of the spheres inside a cell as Yade's `Network::volumeSolidPore`:
/// `Σ_real (r/3)·r²·Ω_i`, Ω_i the solid angle at sphere i towards the other three vertex
/// points `(i+1, i+2, i+3) mod 4`, with the far wall centres standing for walls and plain
/// `atan` (docs/yade-2pfv.md §2.2).
pub fn solid_volume_yade(v: &[CellVertex; 4]) -> f64 {
    let mut total = 0.0;
    for i in 0..4 {
        if let CellVertex::Sphere { center, radius } = v[i] {
            let omega = solid_angle_yade(
                &center,
                &v[(i + 1) % 4].point(),
                &v[(i + 2) % 4].point(),
                &v[(i + 3) % 4].point(),
            );
            total += (ONE_THIRD * radius) * (radius * radius * omega);
        }
    }
    total
}

/// Solid volume of the spheres inside a cell with walls as planes: the direction towards a
/// wall is its outward normal (the limit of Yade's far centre as FAR → ∞), and the solid
/// angle uses `atan2`.
pub fn solid_volume_exact(v: &[CellVertex; 4]) -> f64 {
    let mut total = 0.0;
    for i in 0..4 {
        total += sector_exact(v, i);
    }
    total
}

/// The sector r³Ω/3 of vertex `i` of [`solid_volume_exact`] (0 for a wall).
pub fn sector_exact(v: &[CellVertex; 4], i: usize) -> f64 {
    let CellVertex::Sphere { center, radius } = v[i] else {
        return 0.0;
    };
    let dir = |k: usize| -> Vec3 {
        match &v[(i + k) % 4] {
            CellVertex::Sphere { center: c, .. } => sub(c, &center),
            CellVertex::Wall(w) => {
                let n = w.normal();
                [-n[0], -n[1], -n[2]]
            }
        }
    };
    let omega = solid_angle(&dir(1), &dir(2), &dir(3));
    radius * radius * radius / 3.0 * omega
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::Aabb;
    use crate::walls::WallSpheres;
    use approx::assert_relative_eq;

    fn sphere(c: Vec3, r: f64) -> CellVertex {
        CellVertex::Sphere {
            center: c,
            radius: r,
        }
    }

    #[test]
    fn regular_tetrahedron() {
        // Positively oriented unit right tetrahedron, volume 1/6.
        let v = [
            sphere([0.0, 0.0, 0.0], 0.1),
            sphere([1.0, 0.0, 0.0], 0.1),
            sphere([0.0, 1.0, 0.0], 0.1),
            sphere([0.0, 0.0, 1.0], 0.1),
        ];
        let vol = cell_volume(&v, WallVolumeConstants::Exact);
        assert_relative_eq!(vol.abs(), 1.0 / 6.0, max_relative = 1e-15);
        // Solid angles sum: one octant corner (π/2) + three corners of the tetrahedron.
        let s = solid_volume_exact(&v);
        let y = solid_volume_yade(&v);
        assert_relative_eq!(s, y, max_relative = 1e-14);
        // The corner at the origin alone is an octant (π/2).
        let octant = 0.1f64.powi(3) / 3.0 * std::f64::consts::FRAC_PI_2;
        assert!(s > octant && s < 4.0 * octant, "{s}");
    }

    #[test]
    fn one_wall_prism_is_area_times_mean_height() {
        let b = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        let w = WallSpheres::yade(&b);
        // Triangle in a plane y = const above the ymin wall (y = 0): heights 0.2, 0.4, 0.6.
        let v = [
            sphere([0.1, 0.2, 0.1], 0.05),
            sphere([0.9, 0.4, 0.1], 0.05),
            CellVertex::Wall(w.0[2]),
            sphere([0.1, 0.6, 0.9], 0.05),
        ];
        // Projected area on the xz plane: right triangle with legs 0.8 and 0.8.
        let expected = 0.5 * 0.8 * 0.8 * 0.4;
        assert_relative_eq!(
            cell_volume(&v, WallVolumeConstants::Exact),
            expected,
            max_relative = 1e-14
        );
        let yade = cell_volume(&v, WallVolumeConstants::YadeLiteral);
        assert_relative_eq!(
            yade,
            0.5 * 0.8 * 0.8 * (0.33333333333 * 1.2),
            max_relative = 1e-14
        );
    }

    #[test]
    fn three_wall_corner_box() {
        let b = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        let w = WallSpheres::yade(&b);
        let v = [
            CellVertex::Wall(w.0[0]),
            CellVertex::Wall(w.0[2]),
            sphere([0.2, 0.3, 0.4], 0.1),
            CellVertex::Wall(w.0[4]),
        ];
        assert_relative_eq!(
            cell_volume(&v, WallVolumeConstants::YadeLiteral),
            0.2 * 0.3 * 0.4,
            max_relative = 1e-15
        );
        // The sphere sees the three walls as an octant: solid volume r³/3 · π/2.
        assert_relative_eq!(
            solid_volume_exact(&v),
            0.001 / 3.0 * std::f64::consts::FRAC_PI_2,
            max_relative = 1e-14
        );
        // With the far centres, Yade's value is the same to ~1e-5.
        assert_relative_eq!(
            solid_volume_yade(&v),
            solid_volume_exact(&v),
            max_relative = 1e-4
        );
    }
}
