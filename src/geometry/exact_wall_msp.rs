//! MS-P of throats with one or two wall vertices, the walls as planes (exact profile).
//!
//! Yade gives these throats the inscribed circle computed with the walls' huge spheres
//! (docs/yade-2pfv.md §4.3). Here the wall is a plane and the throat gets the same
//! Mayer–Stowe–Princen force balance as a three-sphere throat, on its own cross-section.
//!
//! **Cross-sections.** The facet plane of a throat with a wall contains the wall normal n (the
//! far wall centre lies along −n). Sphere centres lie in it, so the spheres are discs of their
//! own radius there, and a wall is the line where its plane cuts the facet plane.
//! * One wall, spheres A, B: coordinates x along the wall, y = height above it. A = (0, h_A),
//!   B = (d, h_B), d = |(B − A) − ((B − A)·n) n|. The void region is the quadrilateral
//!   A, B, B′, A′ (A′, B′ the projections on the wall; Yade's facet polygon,
//!   docs/yade-2pfv.md §6.1): two right angles at A′ and B′, angles θ_A = atan2(d, h_A − h_B)
//!   and θ_B = π − θ_A at the centres.
//! * Two walls P, Q (perpendicular), sphere A at distances a from P and b from Q: the rectangle
//!   A, A_P, O, A_Q between the centre and the corner O (docs/yade-2pfv.md §6.1), with a right
//!   angle at A.
//!
//! **Menisci** (radius r, the W phase in the corners of the section, the NW in the middle):
//! * sphere–sphere, exactly Yade's: the circle at distances ρ_A = r_A + r, ρ_B = r_B + r from
//!   the centres; φ = ang(e; ρ_A, ρ_B) at its centre, α, β at the grains;
//!   S_W = ½ρ_Aρ_B sin φ − ½φr² − ½α r_A² − ½β r_B².
//! * sphere–wall, for a disc of radius r_s at height h: the circle of radius r centred at
//!   height r, at distance r_s + r from the disc's centre, on the region's side of the
//!   perpendicular from the centre to the wall. Its horizontal offset from the foot A′ is
//!   w = √((r_s + r)² − (h − r)²) = √((r_s + h)(r_s + 2r − h)) (no cancellation; 0 below the
//!   half-gap ½(h − r_s), as Yade's clamped angles). The angle at the grain between the
//!   perpendicular and the meniscus centre is α = atan2(w, h − r), at the meniscus centre
//!   ψ = π − α. The W region is the right trapezoid (centre, foot, wall contact, meniscus
//!   centre) minus the two sectors: S_W = ½(h + r)w − ½ψr² − ½α r_s². Only the half of the
//!   wedge inside this facet's region is counted, as for sphere pairs.
//! * wall–wall (corner): the circle tangent to both walls, S_W = (1 − π/4)r², arc ½πr, each
//!   wall dry (NW-wetted) up to distance r from the corner.
//!
//! **Force balance**, ΔF(r) = L − S_NW/r with S_NW = S_void − ΣS_W, and L = fluid arcs + solid
//! arcs + wall segments wetted by NW:
//! * one wall: L = r(φ + ψ_A + ψ_B) + r_A(θ_A − α_AB − α_A) + r_B(θ_B − β_AB − α_B)
//!   + (d − w_A − w_B); S_void = ½(h_A + h_B)d − ½θ_A r_A² − ½θ_B r_B²;
//! * two walls: L = r(ψ_P + ψ_Q + π/2) + r_A(π/2 − α_P − α_Q) + (b − r − w_P) + (a − r − w_Q);
//!   S_void = ab − ¼π r_A².
//!
//! Each term is the three-sphere term with the third sphere's radius taken to ∞ (the arc of a
//! huge circle becomes the wall segment, its sector minus the triangle the trapezoid), so a
//! wall replaced by a sphere of radius R in [`super::exact_msp::msp_exact`] converges to this
//! result as 1/R (tested: the difference is 1.44e-3/R for the reference facet).
//!
//! A flaw shared with Yade's sphere-pair term, kept for consistency: just above a pair's
//! half-gap the meniscus circle reaches across the line of centres (across the perpendicular
//! to the wall, w < r) and its whole sector is subtracted, including the circular segment
//! beyond that line, so S_W is too small by r²·acos(w/r) − w·√(r² − w²) there (checked against
//! a grid count of the true region in the tests).
//!
//! **Bracket and decision tree** as for three spheres (`exact_msp::decide`): r_min the
//! largest half-gap (sphere pairs ½(e − r_A − r_B), sphere–wall ½(h − r_s), a corner has none),
//! r_max the exact inscribed circle of the section (the smallest positive circle tangent to the
//! discs and wall lines; without one, the largest clearance in the region), the root by
//! Brent's method.
//!
//! **Documented answers:** a facet whose two sphere centres lie on one wall normal (d = 0,
//! zero cross-section), or whose solids cover the section (r_max ≤ 0), is closed: radius 0,
//! branch `Rmax`, residual ∞. A facet with two *opposite* walls (same axis; never seen) has no
//! bounded section: it gets Yade's |inscribed radius| with the huge spheres, branch `Rmax`,
//! residual ∞ (0 if that is NaN). Three wall vertices: closed.

// `!(x > t)` is used on purpose: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use super::exact_msp::{
    decide, facet_inscribed_radius, half_gap, msp_three_spheres, residual, stable_angle, ExactMsp,
    CONVERGED_ROOT_TOLERANCE, NO_GAP_FLOOR,
};
use super::inscribed_circle::inscribed_radius_yade;
use super::msp::MspBranch;
use super::vec3::{dot, norm, scale, sub};
use super::CellVertex;
use crate::walls::WallSphere;

/// A closed throat: radius 0, never invaded.
const CLOSED: ExactMsp = ExactMsp {
    radius: 0.0,
    branch: MspBranch::Rmax,
    residual: f64::INFINITY,
};

/// The meniscus of radius `r` between a disc of radius `rs` at height `h` and a wall line:
/// (w, α, ψ, S_W) as in the module documentation.
#[inline]
fn sphere_wall_meniscus(h: f64, rs: f64, r: f64) -> (f64, f64, f64, f64) {
    let w = ((rs + h) * (rs + 2.0 * r - h)).max(0.0).sqrt();
    let alpha = w.atan2(h - r);
    let psi = PI - alpha;
    let s_w = 0.5 * (h + r) * w - 0.5 * psi * r * r - 0.5 * alpha * rs * rs;
    (w, alpha, psi, s_w)
}

/// Cross-section of a throat with one wall: two discs above a wall line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct OneWallSection {
    pub(crate) ra: f64,
    pub(crate) rb: f64,
    /// Heights of the centres above the wall.
    pub(crate) ha: f64,
    pub(crate) hb: f64,
    /// Distance between the centres' feet on the wall.
    pub(crate) d: f64,
    /// Distance between the centres.
    pub(crate) e: f64,
    pub(crate) theta_a: f64,
    pub(crate) theta_b: f64,
}

impl OneWallSection {
    pub(crate) fn new(ra: f64, ha: f64, rb: f64, hb: f64, d: f64) -> Self {
        let dh = hb - ha;
        let theta_a = d.atan2(-dh);
        OneWallSection {
            ra,
            rb,
            ha,
            hb,
            d,
            e: d.hypot(dh),
            theta_a,
            theta_b: d.atan2(dh),
        }
    }

    /// (L, S_NW) at meniscus radius r.
    pub(crate) fn perimeter_and_area(&self, r: f64) -> (f64, f64) {
        let OneWallSection {
            ra,
            rb,
            ha,
            hb,
            d,
            e,
            theta_a,
            theta_b,
        } = *self;
        let (rra, rrb) = (ra + r, rb + r);
        let phi = stable_angle(e, rra, rrb);
        let alpha = stable_angle(rrb, e, rra);
        let beta = stable_angle(rra, e, rrb);
        let s_ab = 0.5 * rra * rrb * phi.sin()
            - 0.5 * phi * r * r
            - 0.5 * alpha * ra * ra
            - 0.5 * beta * rb * rb;
        let (wa, aa, pa, s_a) = sphere_wall_meniscus(ha, ra, r);
        let (wb, ab, pb, s_b) = sphere_wall_meniscus(hb, rb, r);
        let l = r * (phi + pa + pb)
            + ra * (theta_a - alpha - aa)
            + rb * (theta_b - beta - ab)
            + (d - wa - wb);
        let s_void = 0.5 * (ha + hb) * d - 0.5 * theta_a * ra * ra - 0.5 * theta_b * rb * rb;
        (l, s_void - (s_ab + s_a + s_b))
    }

    pub(crate) fn delta_force(&self, r: f64) -> f64 {
        let (l, s) = self.perimeter_and_area(r);
        l - s / r
    }

    /// The largest half-gap (0 if every pair touches or overlaps).
    pub(crate) fn largest_half_gap(&self) -> f64 {
        half_gap(self.e, self.ra, self.rb)
            .max(half_gap(self.ha, self.ra, 0.0))
            .max(half_gap(self.hb, self.rb, 0.0))
    }
}

/// Cross-section of a throat with two walls: a disc in a right-angled corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TwoWallSection {
    pub(crate) rs: f64,
    /// Distances of the centre to the first and the second wall.
    pub(crate) a: f64,
    pub(crate) b: f64,
}

impl TwoWallSection {
    /// (L, S_NW) at meniscus radius r.
    pub(crate) fn perimeter_and_area(&self, r: f64) -> (f64, f64) {
        let TwoWallSection { rs, a, b } = *self;
        let (wp, ap, pp, s_p) = sphere_wall_meniscus(a, rs, r);
        let (wq, aq, pq, s_q) = sphere_wall_meniscus(b, rs, r);
        let l =
            r * (pp + pq + FRAC_PI_2) + rs * (FRAC_PI_2 - ap - aq) + (b - r - wp) + (a - r - wq);
        let s_void = a * b - FRAC_PI_4 * rs * rs;
        let s_w = s_p + s_q + (1.0 - FRAC_PI_4) * r * r;
        (l, s_void - s_w)
    }

    pub(crate) fn delta_force(&self, r: f64) -> f64 {
        let (l, s) = self.perimeter_and_area(r);
        l - s / r
    }

    pub(crate) fn largest_half_gap(&self) -> f64 {
        half_gap(self.a, self.rs, 0.0).max(half_gap(self.b, self.rs, 0.0))
    }
}

/// Height of a point above a wall plane (positive inside the box).
fn height(w: &WallSphere, p: &[f64; 3]) -> f64 {
    w.inward * (p[w.axis] - w.plane)
}

/// Decision tree and residual on a section.
fn solve(
    delta_force: impl Fn(f64) -> f64,
    perimeter_and_area: impl Fn(f64) -> (f64, f64),
    gap: f64,
    r_max: f64,
    root_tolerance: f64,
) -> ExactMsp {
    let (r_min, has_gap) = if gap > 0.0 {
        (gap, true)
    } else {
        (NO_GAP_FLOOR * r_max, false)
    };
    let (radius, branch) = decide(&delta_force, r_min, has_gap, r_max, root_tolerance);
    ExactMsp {
        radius,
        branch,
        residual: residual(delta_force(radius), perimeter_and_area(radius).0, radius),
    }
}

/// MS-P of a throat with one or two wall vertices, the walls as planes.
///
/// See the module documentation for the cross-sections and their force balance. A facet
/// without a wall is passed to [`super::exact_msp::msp_exact`]; a facet with three wall
/// vertices (only ever towards an infinite cell, never a throat) gives radius 0 ("never
/// invaded", as Yade's hull facets), branch `Rmax`, residual ∞.
pub fn msp_wall_facet(v: &[CellVertex; 3]) -> ExactMsp {
    msp_with_walls(v, CONVERGED_ROOT_TOLERANCE)
}

/// [`msp_wall_facet`] with the root bracketed to `root_tolerance` relative.
pub fn msp_wall_facet_to(v: &[CellVertex; 3], root_tolerance: f64) -> ExactMsp {
    msp_with_walls(v, root_tolerance)
}

/// MS-P of a facet with wall vertices, the walls as planes (see the module documentation).
pub(crate) fn msp_with_walls(v: &[CellVertex; 3], root_tolerance: f64) -> ExactMsp {
    let mut spheres = Vec::with_capacity(3);
    let mut walls = Vec::with_capacity(3);
    for x in v {
        match x {
            CellVertex::Sphere { center, radius } => spheres.push((*center, *radius)),
            CellVertex::Wall(w) => walls.push(*w),
        }
    }
    match (spheres.as_slice(), walls.as_slice()) {
        ([(pa, ra), (pb, rb), (pc, rc)], []) => {
            msp_three_spheres(pa, *ra, pb, *rb, pc, *rc, root_tolerance)
        }
        ([(pa, ra), (pb, rb)], [w]) => {
            let n = w.normal();
            let ab = sub(pb, pa);
            let along = sub(&ab, &scale(&n, dot(&ab, &n)));
            let d = norm(&along);
            if !(d > 1e-12 * norm(&ab)) {
                return CLOSED;
            }
            let r_max = facet_inscribed_radius(v);
            if !(r_max > 0.0) {
                return CLOSED;
            }
            let s = OneWallSection::new(*ra, height(w, pa), *rb, height(w, pb), d);
            solve(
                |r| s.delta_force(r),
                |r| s.perimeter_and_area(r),
                s.largest_half_gap(),
                r_max,
                root_tolerance,
            )
        }
        ([(pa, ra)], [wp, wq]) => {
            if wp.axis == wq.axis {
                let r =
                    inscribed_radius_yade(pa, *ra, &wp.center, wp.radius, &wq.center, wq.radius)
                        .abs();
                return ExactMsp {
                    radius: if r.is_finite() { r } else { 0.0 },
                    branch: MspBranch::Rmax,
                    residual: f64::INFINITY,
                };
            }
            let r_max = facet_inscribed_radius(v);
            if !(r_max > 0.0) {
                return CLOSED;
            }
            let s = TwoWallSection {
                rs: *ra,
                a: height(wp, pa),
                b: height(wq, pa),
            };
            solve(
                |r| s.delta_force(r),
                |r| s.perimeter_and_area(r),
                s.largest_half_gap(),
                r_max,
                root_tolerance,
            )
        }
        _ => CLOSED,
    }
}

#[cfg(test)]
mod tests {
    // Reference values are quoted with the 20 digits the 40-digit script printed.
    #![allow(clippy::excessive_precision)]
    use super::*;
    use crate::geometry::exact_msp::{accurate_triangle, msp_exact, triangle_perimeter_and_area};
    use crate::geometry::test_support::{scaled, sphere, wall, wall_far, Rng};
    use crate::geometry::Vec3;
    use approx::assert_relative_eq;

    /// (name, facet, converged root to 20 digits by tests/data/exact_kernels_reference.py).
    fn reference_facets() -> Vec<(&'static str, [CellVertex; 3], f64)> {
        vec![
            (
                "one wall, one sphere touching it",
                [
                    sphere([0.5, 0.6, 0.5], 0.5),
                    wall(2, 1.0, 0.0),
                    sphere([1.55, 0.62, 0.65], 0.55),
                ],
                0.088666143078635579997,
            ),
            (
                "one wall, two touching spheres touching it",
                [
                    sphere([0.5, 0.5, 0.5], 0.5),
                    sphere([1.5, 0.5, 0.5], 0.5),
                    wall(2, 1.0, 0.0),
                ],
                0.071737533457702174717,
            ),
            (
                "two walls, sphere in the corner",
                [
                    wall(0, 1.0, 0.0),
                    sphere([0.5, 0.5, 0.7], 0.5),
                    wall(1, 1.0, 0.0),
                ],
                0.050075677834468089167,
            ),
            (
                "two walls, gaps 0.1 and 0.05",
                [
                    wall(0, 1.0, 0.0),
                    sphere([0.6, 0.55, 0.7], 0.5),
                    wall(1, 1.0, 0.0),
                ],
                0.076578209579924100121,
            ),
        ]
    }

    #[test]
    fn reference_facets_to_the_last_digits() {
        for (name, f, expected) in reference_facets() {
            let m = msp_wall_facet(&f);
            assert_eq!(m.branch, MspBranch::Bisect, "{name}");
            assert_relative_eq!(m.radius, expected, max_relative = 4e-15);
            assert!(m.residual < 1e-15, "{name}: {m:?}");
        }
    }

    #[test]
    fn a_huge_sphere_tends_to_the_plane_as_one_over_r() {
        // Replace the wall by a sphere of radius R tangent to it below the middle of the two
        // feet: the three-sphere MS-P converges to the plane result, the difference ∝ 1/R
        // (×1.44e-3 here, measured from 1e2 to 1e5; above 1e6 the three-sphere evaluation
        // loses the digits to cancellation between R² sectors and the triangle).
        let (a, ra, b, rb) = ([0.5, 0.6, 0.5], 0.5, [1.55, 0.62, 0.65], 0.55);
        let plane = msp_wall_facet(&[sphere(a, ra), wall(2, 1.0, 0.0), sphere(b, rb)]).radius;
        let diff = |big: f64| {
            let c = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), -big];
            msp_exact(&a, ra, &b, rb, &c, big).radius - plane
        };
        let d: Vec<f64> = [1e2, 1e3, 1e4, 1e5].iter().map(|&r| diff(r)).collect();
        for k in 0..3 {
            assert_relative_eq!(d[k] / d[k + 1], 10.0, max_relative = 0.01);
        }
        assert!(d[3].abs() < 2e-7 * plane, "{d:?}");
        // L and S_NW themselves, at several meniscus radii.
        let c = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), -1e5];
        let t = accurate_triangle(&a, ra, &b, rb, &c, 1e5);
        let ab = sub(&b, &a);
        let s = OneWallSection::new(ra, a[2], rb, b[2], ab[0].hypot(ab[1]));
        for r in [0.03, 0.06, 0.0887, 0.12] {
            let (l3, s3) = triangle_perimeter_and_area(&t, r);
            let (l, sn) = s.perimeter_and_area(r);
            assert_relative_eq!(l, l3, max_relative = 1e-4);
            assert_relative_eq!(sn, s3, max_relative = 1e-4);
        }
    }

    /// The W area of a section by counting grid points: a point of the region is W when it is
    /// outside the solids and inside one of the menisci's W regions, each built from its
    /// definition (trapezoid or triangle minus discs, corner square minus the corner disc).
    fn counted_nw_area(s: &TwoWallSection, r: f64, n: usize) -> f64 {
        // Corner at the origin, wall P: y = 0, wall Q: x = 0; the centre at (b, a).
        let (cx, cy) = (s.b, s.a);
        let inside =
            |x: f64, y: f64, px: f64, py: f64, q: f64| (x - px).powi(2) + (y - py).powi(2) < q * q;
        let (wp, _, _, _) = sphere_wall_meniscus(s.a, s.rs, r);
        let (wq, _, _, _) = sphere_wall_meniscus(s.b, s.rs, r);
        // Meniscus with wall P: centre (cx − wp, r), trapezoid x ∈ [cx − wp, cx], y below the
        // segment from the meniscus centre to the sphere centre.
        let (mpx, mpy) = (cx - wp, r);
        let (mqx, mqy) = (r, cy - wq);
        let below = |x: f64, y: f64, x0: f64, y0: f64, x1: f64, y1: f64| {
            // (x, y) on the side of the line (x0,y0)→(x1,y1) that contains the wall side.
            (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)
        };
        let mut count = 0usize;
        let h = 1.0 / n as f64;
        for i in 0..n {
            for j in 0..n {
                let x = (i as f64 + 0.5) * h * cx;
                let y = (j as f64 + 0.5) * h * cy;
                if inside(x, y, cx, cy, s.rs) {
                    continue;
                }
                let w_p = x >= mpx
                    && y <= cy
                    && below(x, y, mpx, mpy, cx, cy) <= 0.0
                    && !inside(x, y, mpx, mpy, r);
                let w_q = y >= mqy
                    && x <= cx
                    && below(x, y, mqx, mqy, cx, cy) >= 0.0
                    && !inside(x, y, mqx, mqy, r);
                let w_c = x <= r && y <= r && !inside(x, y, r, r, r);
                if !(w_p || w_q || w_c) {
                    count += 1;
                }
            }
        }
        count as f64 * h * h * cx * cy
    }

    #[test]
    fn two_wall_area_matches_a_grid_count() {
        // At radii within the bracket (r ≥ every half-gap, so every meniscus exists).
        // When a meniscus circle reaches across the perpendicular from the sphere centre to
        // its wall (offset w < r, just above that pair's half-gap), the model subtracts its
        // whole sector, including the circular segment beyond the perpendicular: Yade's
        // sphere-pair term does the same across the line of centres, and the wall term is its
        // limit (previous test), so the model keeps it. The count sees the true region, so
        // the model’s NW area exceeds it by the segment r²·acos(w/r) − w·√(r² − w²).
        let segment = |h: f64, rs: f64, r: f64| {
            let (w, _, _, _) = sphere_wall_meniscus(h, rs, r);
            if w < r {
                r * r * (w / r).acos() - w * (r * r - w * w).sqrt()
            } else {
                0.0
            }
        };
        for (s, r, crosses) in [
            (
                TwoWallSection {
                    rs: 0.5,
                    a: 0.6,
                    b: 0.55,
                },
                0.0766,
                false,
            ),
            (
                TwoWallSection {
                    rs: 0.5,
                    a: 0.5,
                    b: 0.5,
                },
                0.05,
                false,
            ),
            (
                TwoWallSection {
                    rs: 0.4,
                    a: 0.7,
                    b: 0.5,
                },
                0.16,
                true,
            ),
        ] {
            let (_, s_nw) = s.perimeter_and_area(r);
            let counted = counted_nw_area(&s, r, 1500);
            let seg = segment(s.a, s.rs, r) + segment(s.b, s.rs, r);
            assert_eq!(seg > 0.0, crosses);
            assert_relative_eq!(s_nw, counted + seg, max_relative = 1e-3);
        }
    }

    #[test]
    fn invariant_under_vertex_order_mirror_and_scale() {
        for (name, f, _) in reference_facets() {
            let m0 = msp_wall_facet(&f);
            for q in [[0, 2, 1], [1, 0, 2], [2, 1, 0], [1, 2, 0]] {
                let m = msp_wall_facet(&[f[q[0]], f[q[1]], f[q[2]]]);
                assert_relative_eq!(m.radius, m0.radius, max_relative = 1e-14);
            }
            for s in [1e-6, 3e-2, 1e3] {
                let g = [scaled(&f[0], s), scaled(&f[1], s), scaled(&f[2], s)];
                assert_relative_eq!(
                    msp_wall_facet(&g).radius / s,
                    m0.radius,
                    max_relative = 1e-12
                );
            }
            // Mirror x → 2 − x: xmin at 0 becomes xmax at 2 (inward −1).
            let mirror = |v: &CellVertex| match *v {
                CellVertex::Sphere { center, radius } => {
                    sphere([2.0 - center[0], center[1], center[2]], radius)
                }
                CellVertex::Wall(w) if w.axis == 0 => wall(0, -w.inward, 2.0 - w.plane),
                w => w,
            };
            let g = [mirror(&f[0]), mirror(&f[1]), mirror(&f[2])];
            assert_relative_eq!(msp_wall_facet(&g).radius, m0.radius, max_relative = 1e-14);
            let _ = name;
        }
    }

    #[test]
    fn documented_answers() {
        // No wall: the three-sphere MS-P.
        let f = [
            sphere([0.0, 0.0, 0.0], 1.0),
            sphere([2.0, 0.0, 0.0], 1.0),
            sphere([1.0, 3f64.sqrt(), 0.0], 1.0),
        ];
        assert_eq!(
            msp_wall_facet(&f),
            msp_exact(&f[0].point(), 1.0, &f[1].point(), 1.0, &f[2].point(), 1.0)
        );
        // Three walls, and two spheres on one wall normal: closed.
        assert_eq!(
            msp_wall_facet(&[wall(0, 1.0, 0.0), wall(1, 1.0, 0.0), wall(2, 1.0, 0.0)]),
            CLOSED
        );
        let f = [
            sphere([0.5, 0.5, 0.5], 0.5),
            sphere([0.5, 0.5, 1.6], 0.5),
            wall(2, 1.0, 0.0),
        ];
        assert_eq!(msp_wall_facet(&f), CLOSED);
        // Opposite walls: Yade's |inscribed radius| with the huge spheres, finite.
        let f = [
            wall_far(0, 1.0, 0.0, [1.0; 3], 1e5),
            sphere([0.7, 1.0, 1.0], 0.5),
            wall_far(0, -1.0, 2.0, [1.0; 3], 1e5),
        ];
        let m = msp_wall_facet(&f);
        assert!(m.radius.is_finite() && m.branch == MspBranch::Rmax, "{m:?}");
        // A sphere far from the wall: the sphere–wall gap is the largest, NW passes it.
        let f = [
            sphere([0.5, 0.5, 3.0], 0.5),
            sphere([1.5, 0.5, 3.0], 0.5),
            wall(2, 1.0, 0.0),
        ];
        let m = msp_wall_facet(&f);
        assert_eq!(m.branch, MspBranch::Gap);
        assert_relative_eq!(m.radius, 1.25, max_relative = 1e-15);
    }

    #[test]
    fn random_wall_facets_are_finite_and_below_the_inscribed_circle() {
        // Spheres near a wall or in a corner, as in a packing: the MS-P radius is a Bisect
        // root or a gap, never above Yade's inscribed circle with the huge spheres (it is
        // the bracket top, up to the ~1e-5 difference between huge spheres and planes).
        let mut rng = Rng(5);
        let mut ratio = Vec::new();
        for k in 0..2000 {
            let far = 1e5;
            let mid = [1.0; 3];
            let (ra, rb) = (rng.range(0.3, 0.6), rng.range(0.3, 0.6));
            let facet = if k % 2 == 0 {
                let a = [
                    rng.range(0.0, 2.0),
                    rng.range(0.0, 2.0),
                    ra + rng.range(0.0, 0.1),
                ];
                let ang = rng.range(0.0, std::f64::consts::TAU);
                let d = (ra + rb) * (1.0 + rng.range(0.0, 0.2));
                let b = [
                    a[0] + d * ang.cos(),
                    a[1] + d * ang.sin(),
                    rb + rng.range(0.0, 0.3),
                ];
                [
                    sphere(a, ra),
                    sphere(b, rb),
                    wall_far(2, 1.0, 0.0, mid, far),
                ]
            } else {
                let a = [ra + rng.range(0.0, 0.1), ra + rng.range(0.0, 0.1), 1.0];
                [
                    wall_far(0, 1.0, 0.0, mid, far),
                    sphere(a, ra),
                    wall_far(1, 1.0, 0.0, mid, far),
                ]
            };
            let m = msp_wall_facet(&facet);
            assert!(m.radius.is_finite() && m.radius > 0.0, "{facet:?}: {m:?}");
            let p: Vec<Vec3> = facet.iter().map(|v| v.point()).collect();
            let q: Vec<f64> = facet.iter().map(|v| v.radius()).collect();
            let yade = inscribed_radius_yade(&p[0], q[0], &p[1], q[1], &p[2], q[2]).abs();
            assert!(
                m.radius <= yade * (1.0 + 1e-3),
                "{facet:?}: {m:?} vs {yade}"
            );
            if m.branch == MspBranch::Bisect {
                assert!(m.residual < 1e-13, "{m:?}");
            }
            ratio.push(m.radius / yade);
        }
        ratio.sort_by(f64::total_cmp);
        eprintln!(
            "wall facets: MS-P (planes) / Yade inscribed (huge spheres): min {:.3} median {:.3} max {:.3}",
            ratio[0],
            ratio[ratio.len() / 2],
            ratio[ratio.len() - 1]
        );
    }

    proptest::proptest! {
        #![proptest_config(crate::geometry::proptest_seed::fixed_seed(500))]
        #[test]
        fn never_nan(
            c in proptest::collection::vec(-1.0f64..3.0, 6),
            r in proptest::collection::vec(0.0f64..1.0, 2),
            axes in proptest::collection::vec(0usize..3, 2),
            two in proptest::bool::ANY,
        ) {
            let f = if two {
                [wall(axes[0], 1.0, 0.0), sphere([c[0], c[1], c[2]], r[0]), wall(axes[1], -1.0, 2.0)]
            } else {
                [sphere([c[0], c[1], c[2]], r[0]), wall(axes[0], 1.0, 0.0), sphere([c[3], c[4], c[5]], r[1])]
            };
            let m = msp_wall_facet(&f);
            proptest::prop_assert!(m.radius.is_finite() && m.radius >= 0.0, "{:?}", m);
            proptest::prop_assert!(m.residual >= 0.0);
        }
    }
}
