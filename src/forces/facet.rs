//! Per-facet geometry of the force computation (docs/yade-2pfv.md §6.1): the weighted circumcentre of a
//! cell, the facet area vector S_j, the sphere cross-sections, the overlap term S0, the fluid
//! ratio and the solid lines ℓ_y — in Yade 2023.02a's floating-point operation order (CGAL
//! `Vector_3` arithmetic: component-wise, dot products and squared lengths summed left to
//! right).
//!
//! Every function here is a pure function of the four vertices of one cell.

use crate::geometry::vec3::{cross, dot, norm2, scale, sub, Vec3};
use crate::geometry::CellVertex;
use crate::network::FACET_VERTICES;
use crate::walls::WallSphere;

/// Weight of a weighted point (radius squared, as the triangulation was given it).
#[inline]
pub(crate) fn weight(v: &CellVertex) -> f64 {
    let r = v.radius();
    r * r
}

/// The weighted circumcentre (power centre) of four weighted points, as CGAL's
/// `weighted_circumcenterC3` computes it with the vertices in cell storage order (Yade's
/// `Tesselation::circumCenter`, which sets every cell's `info()` point). docs/yade-2pfv.md §1.5.
pub fn weighted_circumcenter(v: &[CellVertex; 4]) -> Vec3 {
    let p = v[0].point();
    let pw = weight(&v[0]);
    let rel = |k: usize| -> [f64; 4] {
        let q = v[k].point();
        let (x, y, z) = (q[0] - p[0], q[1] - p[1], q[2] - p[2]);
        [x, y, z, x * x + y * y + z * z - weight(&v[k]) + pw]
    };
    let (q, r, s) = (rel(1), rel(2), rel(3));
    let num_x = det3(q[1], q[2], q[3], r[1], r[2], r[3], s[1], s[2], s[3]);
    let num_y = det3(q[0], q[2], q[3], r[0], r[2], r[3], s[0], s[2], s[3]);
    let num_z = det3(q[0], q[1], q[3], r[0], r[1], r[3], s[0], s[1], s[3]);
    let den = det3(q[0], q[1], q[2], r[0], r[1], r[2], s[0], s[1], s[2]);
    let inv = 1.0 / (2.0 * den);
    [p[0] + num_x * inv, p[1] - num_y * inv, p[2] + num_z * inv]
}

/// CGAL's 3×3 `determinant` (minors of the first two columns, then the third column).
#[allow(clippy::too_many_arguments)]
#[inline]
fn det3(
    a00: f64,
    a01: f64,
    a02: f64,
    a10: f64,
    a11: f64,
    a12: f64,
    a20: f64,
    a21: f64,
    a22: f64,
) -> f64 {
    let m01 = a00 * a11 - a10 * a01;
    let m02 = a00 * a21 - a20 * a01;
    let m12 = a10 * a21 - a20 * a11;
    m01 * a22 - m02 * a12 + m12 * a02
}

/// Roles of the three vertices of a facet (Yade's `detectFacetFictiousVertices`): positions
/// 0..3 in facet order of the first and second wall, and of the real vertices in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FacetRoles {
    pub n_walls: usize,
    pub walls: [usize; 2],
    pub reals: [usize; 3],
}

pub(crate) fn facet_roles(f: &[CellVertex; 3]) -> FacetRoles {
    let mut r = FacetRoles {
        n_walls: 0,
        walls: [0; 2],
        reals: [0; 3],
    };
    let mut n_real = 0;
    for (kk, v) in f.iter().enumerate() {
        if v.is_wall() {
            if r.n_walls == 0 {
                r.walls[0] = kk;
            } else {
                r.walls[1] = kk;
            }
            r.n_walls += 1;
        } else {
            r.reals[n_real] = kk;
            n_real += 1;
        }
    }
    r
}

pub(crate) fn wall_of(v: &CellVertex) -> WallSphere {
    match v {
        CellVertex::Wall(w) => *w,
        CellVertex::Sphere { .. } => unreachable!("facet role says wall"),
    }
}

/// `p` with its coordinate along the wall's axis replaced by the wall plane (the projection
/// of a sphere centre on the wall).
#[inline]
pub(crate) fn project(p: &Vec3, w: &WallSphere) -> Vec3 {
    let mut q = *p;
    q[w.axis] = w.plane;
    q
}

/// The facet's vertices in facet order.
pub(crate) fn facet_of(cell: &[CellVertex; 4], j: usize) -> [CellVertex; 3] {
    FACET_VERTICES[j].map(|i| cell[i])
}

/// The facet area vector S_j of facet `j`, oriented into the cell by Yade's rule
/// `S·(c_nb − c_cell) ≤ 0` (docs/yade-2pfv.md §6.1; Yade's `volumePoreVoronoiFraction`):
///
/// * 0 walls: `½ (v0 − v2) × (v1 − v2)`;
/// * 1 wall: `(h·n) × (v_Re2 − v_Re1)`, `h = plane − ½(v_Re2,a + v_Re1,a)` (the quadrilateral
///   between the two sphere centres and their projections on the wall);
/// * 2 walls: `(X − X′) × (X − X″)` with X′, X″ the sphere centre projected on wall 1, wall 2;
/// * 3 walls: 0 (Yade never sets it).
pub fn area_vector(f: &[CellVertex; 3], c_cell: &Vec3, c_nb: &Vec3) -> Vec3 {
    let roles = facet_roles(f);
    let s = match roles.n_walls {
        0 => {
            let (p0, p1, p2) = (f[0].point(), f[1].point(), f[2].point());
            scale(&cross(&sub(&p0, &p2), &sub(&p1, &p2)), 0.5)
        }
        1 => {
            let w = wall_of(&f[roles.walls[0]]);
            let a = f[roles.reals[0]].point();
            let b = f[roles.reals[1]].point();
            let h = w.plane - 0.5 * (b[w.axis] + a[w.axis]);
            let n = w.normal();
            let mean_height = [h * n[0], h * n[1], h * n[2]];
            cross(&mean_height, &sub(&b, &a))
        }
        2 => {
            let w1 = wall_of(&f[roles.walls[0]]);
            let w2 = wall_of(&f[roles.walls[1]]);
            let x = f[roles.reals[0]].point();
            let (aa, bb) = (project(&x, &w1), project(&x, &w2));
            cross(&sub(&x, &aa), &sub(&x, &bb))
        }
        _ => return [0.0; 3],
    };
    if dot(&s, &sub(c_nb, c_cell)) > 0.0 {
        scale(&s, -1.0)
    } else {
        s
    }
}

/// Sphere cross-sections `cs_y = ½ r_y² · (angle of the facet triangle at y)`, 0 for a wall
/// vertex; the angles use the vertex points, far wall centres included (Yade's
/// `computePermeability`).
pub fn cross_sections_yade(f: &[CellVertex; 3]) -> [f64; 3] {
    let (v0, v1, v2) = (f[0].point(), f[1].point(), f[2].point());
    let section = |k: usize, cos: f64| -> f64 {
        if f[k].is_wall() {
            0.0
        } else {
            0.5 * weight(&f[k]) * cos.acos()
        }
    };
    [
        section(
            0,
            dot(&sub(&v1, &v0), &sub(&v2, &v0))
                / (norm2(&sub(&v1, &v0)) * norm2(&sub(&v2, &v0))).sqrt(),
        ),
        section(
            1,
            dot(&sub(&v0, &v1), &sub(&v2, &v1))
                / (norm2(&sub(&v1, &v0)) * norm2(&sub(&v2, &v1))).sqrt(),
        ),
        section(
            2,
            dot(&sub(&v0, &v2), &sub(&v1, &v2))
                / (norm2(&sub(&v1, &v2)) * norm2(&sub(&v2, &v0))).sqrt(),
        ),
    ]
}

/// Yade's `checkSphereFacetOverlap(v0, v1, v2)`: the circular segment of sphere v0 cut off by
/// the line v1v2 when the foot of the perpendicular lies inside the edge, else 0.
pub fn sphere_edge_overlap(v0: &CellVertex, v1: &CellVertex, v2: &CellVertex) -> f64 {
    let (p0, p1, p2) = (v0.point(), v1.point(), v2.point());
    let e = sub(&p2, &p1);
    let dist = dot(&sub(&p0, &p1), &e);
    if dist < 0.0 {
        return 0.0;
    }
    let v1v2 = norm2(&e);
    if dist > v1v2 {
        return 0.0;
    }
    let m = norm2(&cross(&sub(&p0, &p1), &e)) / v1v2;
    let w0 = weight(v0);
    if m < w0 {
        let d = 2.0 * (w0 - m).sqrt();
        let teta = 2.0 * (m / w0).sqrt().acos();
        0.5 * (teta * w0 - d * m.sqrt())
    } else {
        0.0
    }
}

/// The overlap term S0: the first non-zero of the segments (v0 | v1v2), (v1 | v2v0),
/// (v2 | v0v1), wall vertices tested too.
pub fn overlap_yade(f: &[CellVertex; 3]) -> f64 {
    let s = sphere_edge_overlap(&f[0], &f[1], &f[2]);
    if s != 0.0 {
        return s;
    }
    let s = sphere_edge_overlap(&f[1], &f[2], &f[0]);
    if s != 0.0 {
        return s;
    }
    sphere_edge_overlap(&f[2], &f[0], &f[1])
}

/// Yade's `lineSolidFacet`: `acos(cos angle at s1 between s2 and s3) · sqrt(w1)`.
fn line_solid_facet(s1: &CellVertex, s2: &CellVertex, s3: &CellVertex) -> f64 {
    let p1 = s1.point();
    let v12 = sub(&s2.point(), &p1);
    let v13 = sub(&s3.point(), &p1);
    let n12 = norm2(&v12);
    let n13 = norm2(&v13);
    let cos = dot(&v12, &v13) / (n13 * n12).sqrt();
    cos.acos() * weight(s1).sqrt()
}

/// Solid lines ℓ_y in facet order and `1/Σℓ` (0 when Σℓ = 0), Yade's `lineSolidPore`:
///
/// * 0 walls: r_y × (the angle at y);
/// * 1 wall: each sphere r × (the angle at it between the other sphere and the far wall
///   centre); the wall the distance between the two spheres' projections on its plane;
/// * 2 walls: the sphere (π/2)·r; wall 1 |plane₂ − x_{a₂}|, wall 2 |plane₁ − x_{a₁}| (crossed);
/// * 3 walls: 0.
pub fn solid_lines_yade(f: &[CellVertex; 3]) -> ([f64; 3], f64) {
    let roles = facet_roles(f);
    let mut sl = [0.0; 3];
    match roles.n_walls {
        0 => {
            sl[0] = line_solid_facet(&f[0], &f[1], &f[2]);
            sl[1] = line_solid_facet(&f[1], &f[2], &f[0]);
            sl[2] = line_solid_facet(&f[2], &f[0], &f[1]);
        }
        1 => {
            let [re1, re2, _] = roles.reals;
            let fw = roles.walls[0];
            sl[re1] = line_solid_facet(&f[re1], &f[re2], &f[fw]);
            sl[re2] = line_solid_facet(&f[re2], &f[re1], &f[fw]);
            let w = wall_of(&f[fw]);
            let aa = project(&f[re1].point(), &w);
            let bb = project(&f[re2].point(), &w);
            sl[fw] = norm2(&sub(&aa, &bb)).sqrt();
        }
        2 => {
            let re1 = roles.reals[0];
            let [f1, f2] = roles.walls;
            sl[re1] = 0.5 * std::f64::consts::PI * weight(&f[re1]).sqrt();
            let (w1, w2) = (wall_of(&f[f1]), wall_of(&f[f2]));
            let x = f[re1].point();
            let d13 = w1.plane - x[w1.axis];
            let d23 = w2.plane - x[w2.axis];
            sl[f1] = d23.abs();
            sl[f2] = d13.abs();
        }
        _ => {}
    }
    let total = sl[0] + sl[1] + sl[2];
    let inv = if total != 0.0 { 1.0 / total } else { 0.0 };
    (sl, inv)
}

/// Everything the force computation needs of one facet of one cell (Yade profile).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FacetGeometry {
    /// S_j, pointing into the cell.
    pub area_vector: Vec3,
    /// |S_j| (`sqrt` of the CGAL squared length).
    pub area: f64,
    /// cs_y in facet order (0 for walls).
    pub cross_sections: [f64; 3],
    /// S0.
    pub overlap: f64,
    /// |(|S| − Σcs + S0)| / |S|; 0 when the two circumcentres coincide (Yade leaves it unset).
    pub fluid_ratio: f64,
    /// ℓ_y in facet order.
    pub solid_lines: [f64; 3],
    /// 1/Σℓ, or 0.
    pub inv_solid_line: f64,
}

/// The Yade-profile geometry of facet `j` of a cell whose weighted circumcentre is `c_cell`,
/// with finite neighbour of circumcentre `c_nb`.
pub fn facet_geometry_yade(
    cell: &[CellVertex; 4],
    j: usize,
    c_cell: &Vec3,
    c_nb: &Vec3,
) -> FacetGeometry {
    let f = facet_of(cell, j);
    let area_vector = area_vector(&f, c_cell, c_nb);
    let area = norm2(&area_vector).sqrt();
    let cross_sections = cross_sections_yade(&f);
    let distance = norm2(&sub(c_cell, c_nb)).sqrt();
    let (overlap, fluid_ratio) = if distance != 0.0 {
        let s0 = overlap_yade(&f);
        let fluid = (area - cross_sections[0] - cross_sections[1] - cross_sections[2] + s0).abs();
        (s0, fluid / area)
    } else {
        (0.0, 0.0)
    };
    let (solid_lines, inv_solid_line) = solid_lines_yade(&f);
    FacetGeometry {
        area_vector,
        area,
        cross_sections,
        overlap,
        fluid_ratio,
        solid_lines,
        inv_solid_line,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::Aabb;
    use crate::walls::WallSpheres;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    fn sphere(c: Vec3, r: f64) -> CellVertex {
        CellVertex::Sphere {
            center: c,
            radius: r,
        }
    }

    #[test]
    fn circumcenter_is_equidistant_in_power() {
        let v = [
            sphere([0.1, 0.2, 0.0], 0.3),
            sphere([1.2, 0.1, 0.1], 0.2),
            sphere([0.3, 1.1, -0.1], 0.25),
            sphere([0.4, 0.3, 0.9], 0.35),
        ];
        let c = weighted_circumcenter(&v);
        let power = |x: &CellVertex| norm2(&sub(&c, &x.point())) - weight(x);
        let p0 = power(&v[0]);
        for x in &v[1..] {
            assert_relative_eq!(power(x), p0, max_relative = 1e-12);
        }
        // Equal weights: the plain circumcentre of the unit right tetrahedron.
        let u = [
            sphere([0.0; 3], 0.1),
            sphere([1.0, 0.0, 0.0], 0.1),
            sphere([0.0, 1.0, 0.0], 0.1),
            sphere([0.0, 0.0, 1.0], 0.1),
        ];
        for x in weighted_circumcenter(&u) {
            assert_relative_eq!(x, 0.5, max_relative = 1e-15);
        }
    }

    #[test]
    fn equilateral_facet_quantities() {
        // Equilateral triangle of side 1 in z = 0, spheres of radius 0.3: angles π/3.
        let h = 3f64.sqrt() / 2.0;
        let cell = [
            sphere([0.5, h / 3.0, 1.0], 0.1), // vertex 0, opposite facet 0
            sphere([0.0, 0.0, 0.0], 0.3),
            sphere([1.0, 0.0, 0.0], 0.3),
            sphere([0.5, h, 0.0], 0.3),
        ];
        let above = [0.5, h / 3.0, 0.5];
        let below = [0.5, h / 3.0, -0.5];
        let g = facet_geometry_yade(&cell, 0, &above, &below);
        // Points into the cell (towards +z).
        assert!(g.area_vector[2] > 0.0);
        assert_relative_eq!(g.area, h / 2.0, max_relative = 1e-15);
        for cs in g.cross_sections {
            assert_relative_eq!(cs, 0.5 * 0.09 * PI / 3.0, max_relative = 1e-14);
        }
        assert_eq!(g.overlap, 0.0);
        let fluid = h / 2.0 - 3.0 * 0.5 * 0.09 * PI / 3.0;
        assert_relative_eq!(g.fluid_ratio, fluid / (h / 2.0), max_relative = 1e-14);
        for l in g.solid_lines {
            assert_relative_eq!(l, 0.3 * PI / 3.0, max_relative = 1e-14);
        }
        assert_relative_eq!(g.inv_solid_line, 1.0 / (0.3 * PI), max_relative = 1e-14);
        // Seen from the other side the vector flips.
        let g2 = facet_geometry_yade(&cell, 0, &below, &above);
        assert_eq!(g2.area_vector, scale(&g.area_vector, -1.0));
    }

    #[test]
    fn overlap_is_the_segment_beyond_the_opposite_edge() {
        // A big sphere at the apex of a flat triangle reaches past the opposite edge.
        let a = sphere([0.0, 0.3, 0.0], 0.5);
        let b = sphere([-1.0, 0.0, 0.0], 0.1);
        let c = sphere([1.0, 0.0, 0.0], 0.1);
        let s = sphere_edge_overlap(&a, &b, &c);
        let (r, d) = (0.5f64, 0.3f64);
        let expected = r * r * (d / r).acos() - d * (r * r - d * d).sqrt();
        assert_relative_eq!(s, expected, max_relative = 1e-14);
        assert_eq!(overlap_yade(&[a, b, c]), s);
        // The foot outside the edge: no overlap.
        let far = sphere([3.0, 0.3, 0.0], 0.5);
        assert_eq!(sphere_edge_overlap(&far, &b, &c), 0.0);
    }

    #[test]
    fn wall_facets() {
        let b = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        let w = WallSpheres::yade(&b);
        let s1 = sphere([0.2, 0.3, 0.4], 0.1);
        let s2 = sphere([0.6, 0.5, 0.4], 0.1);
        let ymin = CellVertex::Wall(w.0[2]);
        // 1 wall: the quadrilateral between the spheres and their projections on y = 0:
        // |S| = mean height (0.4) × in-plane distance (0.4), normal along ±z.
        let f = [s1, ymin, s2];
        let s = area_vector(&f, &[0.4, 0.2, 0.0], &[0.4, 0.2, 1.0]);
        assert_relative_eq!(s[2], -0.16, max_relative = 1e-15);
        assert_eq!((s[0], s[1]), (0.0, 0.0));
        let (sl, inv) = solid_lines_yade(&f);
        assert_relative_eq!(sl[1], 0.4, max_relative = 1e-15);
        // Angle at s1 between s2 and the far wall centre → the angle to −y: 90° + atan(0.5).
        let ang = PI / 2.0 + 0.5f64.atan();
        assert_relative_eq!(sl[0], 0.1 * ang, max_relative = 1e-5);
        assert_relative_eq!(inv, 1.0 / (sl[0] + sl[1] + sl[2]), max_relative = 1e-15);
        let cs = cross_sections_yade(&f);
        assert_eq!(cs[1], 0.0);
        assert_relative_eq!(cs[0], 0.5 * 0.01 * ang, max_relative = 1e-5);
        // 2 walls (xmin, ymin): the rectangle 0.2 × 0.3 normal to z; lines crossed.
        let xmin = CellVertex::Wall(w.0[0]);
        let f2 = [xmin, ymin, s1];
        let s = area_vector(&f2, &[0.0, 0.0, 0.0], &[0.0, 0.0, 1.0]);
        assert_relative_eq!(s[2].abs(), 0.06, max_relative = 1e-15);
        let (sl, _) = solid_lines_yade(&f2);
        assert_relative_eq!(sl[2], 0.5 * PI * 0.1, max_relative = 1e-15);
        assert_relative_eq!(sl[0], 0.3, max_relative = 1e-15); // |y-plane − y|
        assert_relative_eq!(sl[1], 0.2, max_relative = 1e-15); // |x-plane − x|
    }
}
