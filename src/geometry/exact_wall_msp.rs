//! MS-P of throats with one or two wall vertices, the walls as planes (exact profile).
//!
//! Yade gives these throats the inscribed circle computed with the walls' huge spheres
//! (spec §4.3). Here the wall is a plane and the throat gets the same Mayer–Stowe–Princen force
//! balance as a three-sphere throat, on its own cross-section.
//!
//! **Cross-sections.** The facet plane of a throat with a wall contains the wall normal n (the
//! far wall centre lies along −n). Sphere centres lie in it, so the spheres are discs of their
//! own radius there, and a wall is the line where its plane cuts the facet plane.
//! * One wall, spheres A, B: coordinates x along the wall, y = height above it. A = (0, h_A),
//!   B = (d, h_B), d = |(B − A) − ((B − A)·n) n|. The void region is the quadrilateral
//!   A, B, B′, A′ (A′, B′ the projections on the wall; Yade's facet polygon, spec §6.1): two
//!   right angles at A′ and B′, angles θ_A = atan2(d, h_A − h_B) and θ_B = π − θ_A at the
//!   centres.
//! * Two walls P, Q (perpendicular), sphere A at distances a from P and b from Q: the rectangle
//!   A, A_P, O, A_Q between the centre and the corner O (spec §6.1), with a right angle at A.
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
//! wall replaced by a sphere of radius R in [`super::exact::msp_exact`] converges to this
//! result as 1/R (tested).
//!
//! **Bracket and decision tree** as for three spheres ([`super::exact_msp::decide`]): r_min the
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

use super::exact::{facet_inscribed_radius, ExactMsp};
use super::exact_msp::{decide, half_gap, msp_three_spheres, residual, stable_angle, NO_GAP_FLOOR};
use super::inscribed_circle::inscribed_radius_yade;
use super::msp::MspBranch;
use super::vec3::{dot, norm, scale, sub};
use super::CellVertex;
use crate::walls::Wall;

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
fn height(w: &Wall, p: &[f64; 3]) -> f64 {
    w.inward * (p[w.axis] - w.plane)
}

/// Decision tree and residual on a section.
fn solve(
    delta_force: impl Fn(f64) -> f64,
    perimeter_and_area: impl Fn(f64) -> (f64, f64),
    gap: f64,
    r_max: f64,
) -> ExactMsp {
    let (r_min, has_gap) = if gap > 0.0 {
        (gap, true)
    } else {
        (NO_GAP_FLOOR * r_max, false)
    };
    let (radius, branch) = decide(&delta_force, r_min, has_gap, r_max);
    ExactMsp {
        radius,
        branch,
        residual: residual(delta_force(radius), perimeter_and_area(radius).0, radius),
    }
}

/// MS-P of a facet with wall vertices, the walls as planes (see the module documentation).
pub(crate) fn msp_with_walls(v: &[CellVertex; 3]) -> ExactMsp {
    let mut spheres = Vec::with_capacity(3);
    let mut walls = Vec::with_capacity(3);
    for x in v {
        match x {
            CellVertex::Sphere { center, radius } => spheres.push((*center, *radius)),
            CellVertex::Wall(w) => walls.push(*w),
        }
    }
    match (spheres.as_slice(), walls.as_slice()) {
        ([(pa, ra), (pb, rb), (pc, rc)], []) => msp_three_spheres(pa, *ra, pb, *rb, pc, *rc),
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
            )
        }
        _ => CLOSED,
    }
}
