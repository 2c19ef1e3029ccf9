//! MS-P between three spheres, converged (exact profile), and what the wall cross-sections
//! (`exact_wall_msp`, which builds on this file) share with it: the result type [`ExactMsp`],
//! the facet's inscribed circle (the top of the bracket), the decision tree and the bracketed
//! root solver.
//!
//! The force balance ΔF(r) = L(r) − S_NW(r)/r is Yade's (docs/yade-2pfv.md §4.2): the same terms as
//! [`MspTriangle::delta_force`], on the same [`MspTriangle`] geometry. What changes is how it is
//! evaluated (triangle angles by atan2, meniscus angles by Kahan's formula instead of acos of
//! the law of cosines: no NaN for flat triangles, full accuracy for needle-like ones; the two
//! agree to 1e-13 on ordinary throats, tested), the top of the bracket (an accurate inscribed
//! circle), the bottom when no pair has a gap (relative, not Yade's absolute 1e-11), and the root
//! (Brent's method to a bracket of 4ε·r instead of bisection to 1e-6·r_max).

// `!(x > t)` is used on purpose: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::f64::consts::PI;

use super::exact_clearance::{max_clearance, tangent_balls, LocalCoordinates, Solid};
use super::exact_solids::{region_of, solid_of};
use super::msp::{MspBranch, MspTriangle};
use super::vec3::{cross, dot, norm, sub, Vec3};
use super::CellVertex;

/// An exact MS-P result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactMsp {
    pub radius: f64,
    pub branch: MspBranch,
    /// |ΔF(r)| / L(r) at the returned radius (∞ for a closed throat, radius 0).
    pub residual: f64,
}

/// The inscribed circle of a facet for the top of the MS-P bracket: the smallest positive
/// circle in the facet plane tangent to its solids (discs of the spheres, lines of the walls),
/// wherever its centre lies (on real facets there is exactly one positive root, Yade's
/// inscribed circle; its centre is outside the triangle on ~12 % of the facets of a dense
/// packing). Without a positive root, the largest circle centred in the facet region that
/// overlaps none of the solids; 0 when the solids cover the region.
pub(crate) fn facet_inscribed_radius(vertices: &[CellVertex]) -> f64 {
    let raw: Vec<Solid> = vertices.iter().map(solid_of).collect();
    let coords = LocalCoordinates::of(&raw);
    let solids: Vec<Solid> = raw.iter().map(|s| coords.solid(s)).collect();
    let region = region_of(vertices, &coords);
    let tangent = tangent_balls(&solids, &region)
        .into_iter()
        .flatten()
        .map(|(b, _)| b.radius)
        .find(|&r| r > 0.0);
    let r = match tangent {
        Some(r) => r,
        None => max_clearance(&solids, &region).map_or(0.0, |b| b.radius.max(0.0)),
    };
    r * coords.scale
}

/// Bottom of the bracket, relative to its top, when no pair of solids has a gap.
pub(crate) const NO_GAP_FLOOR: f64 = 1.0 / (1u64 << 40) as f64;

/// Angle between two vectors, atan2(|u × v|, u·v): accurate near 0 and π, never NaN for
/// non-zero vectors (0 if one is zero).
pub(crate) fn angle_between(u: &Vec3, v: &Vec3) -> f64 {
    norm(&cross(u, v)).atan2(dot(u, v))
}

/// The fixed geometry of a three-sphere throat for [`MspTriangle::delta_force`], computed
/// accurately: edge lengths, angles by [`angle_between`], and the area from the vertex
/// opposite the longest edge.
pub(crate) fn accurate_triangle(
    pa: &Vec3,
    ra: f64,
    pb: &Vec3,
    rb: f64,
    pc: &Vec3,
    rc: f64,
) -> MspTriangle {
    let (ab, ac, bc) = (sub(pb, pa), sub(pc, pa), sub(pc, pb));
    let e = [norm(&bc), norm(&ac), norm(&ab)];
    let ba = sub(pa, pb);
    let (ca, cb) = (sub(pa, pc), sub(pb, pc));
    let theta = [
        angle_between(&ab, &ac),
        angle_between(&bc, &ba),
        angle_between(&ca, &cb),
    ];
    let longest = (0..3).max_by(|&i, &j| e[i].total_cmp(&e[j])).unwrap_or(0);
    let twice_area = match longest {
        0 => norm(&cross(&ab, &ac)),
        1 => norm(&cross(&bc, &ba)),
        _ => norm(&cross(&ca, &cb)),
    };
    MspTriangle {
        r: [ra, rb, rc],
        e,
        theta,
        area: 0.5 * twice_area,
    }
}

/// Angle opposite side `s` in the triangle with sides (s, u, w), by Kahan's formula
/// ("Miscalculating area and angles of a needle-like triangle"): accurate to a few ulps for
/// every shape, where the law of cosines with acos loses up to half the digits near 0 and π.
/// Clamped like Yade's `computeTriRadian`: 0 if s ≤ |u − w|, π if s ≥ u + w.
pub(crate) fn stable_angle(s: f64, u: f64, w: f64) -> f64 {
    let (a, b) = if u >= w { (u, w) } else { (w, u) };
    let c = s;
    if c >= a + b {
        return PI;
    }
    if c <= a - b {
        return 0.0;
    }
    let mu = if b >= c { c - (a - b) } else { b - (a - c) };
    let num = ((a - b) + c) * mu;
    let den = (a + (b + c)) * ((a - c) + b);
    2.0 * (num / den).max(0.0).sqrt().atan()
}

/// (L, S_NW) of Yade's three-sphere force balance at meniscus radius r (docs/yade-2pfv.md §4.2),
/// the same terms as [`MspTriangle::delta_force`] with the angles by [`stable_angle`].
pub(crate) fn triangle_perimeter_and_area(t: &MspTriangle, r: f64) -> (f64, f64) {
    let [ra, rb, rc] = t.r;
    let [e0, e1, e2] = t.e;
    let rr = [ra + r, rb + r, rc + r];
    // Meniscus a (B–C): at its centre, at B, at C; b (C–A); c (A–B).
    let (phi_a, beta_a, gamma_a) = (
        stable_angle(e0, rr[1], rr[2]),
        stable_angle(rr[2], e0, rr[1]),
        stable_angle(rr[1], rr[2], e0),
    );
    let (phi_b, alpha_b, gamma_b) = (
        stable_angle(e1, rr[0], rr[2]),
        stable_angle(rr[2], e1, rr[0]),
        stable_angle(rr[0], rr[2], e1),
    );
    let (phi_c, alpha_c, beta_c) = (
        stable_angle(e2, rr[0], rr[1]),
        stable_angle(rr[1], e2, rr[0]),
        stable_angle(rr[0], rr[1], e2),
    );
    let [t0, t1, t2] = t.theta;
    let l = (phi_a + phi_b + phi_c) * r
        + (t0 - alpha_b - alpha_c) * ra
        + (t1 - beta_c - beta_a) * rb
        + (t2 - gamma_b - gamma_a) * rc;
    let r2 = r * r;
    let sw = |rho1: f64, rho2: f64, phi: f64, x1: f64, ang1: f64, x2: f64, ang2: f64| {
        0.5 * rho1 * rho2 * phi.sin() - 0.5 * phi * r2 - 0.5 * ang1 * x1 * x1 - 0.5 * ang2 * x2 * x2
    };
    let s_w = sw(rr[1], rr[2], phi_a, rb, beta_a, rc, gamma_a)
        + sw(rr[2], rr[0], phi_b, rc, gamma_b, ra, alpha_b)
        + sw(rr[0], rr[1], phi_c, ra, alpha_c, rb, beta_c);
    let s_void = t.area - 0.5 * (t0 * ra * ra + t1 * rb * rb + t2 * rc * rc);
    (l, s_void - s_w)
}

/// ΔF(r) = L − S_NW/r of [`triangle_perimeter_and_area`].
pub(crate) fn triangle_delta_force(t: &MspTriangle, r: f64) -> f64 {
    let (l, s) = triangle_perimeter_and_area(t, r);
    l - s / r
}

/// Half-gap ½(e − r₁ − r₂) of a pair, 0 if they touch or overlap.
#[inline]
pub(crate) fn half_gap(e: f64, r1: f64, r2: f64) -> f64 {
    let g = e - r1 - r2;
    if g > 0.0 {
        0.5 * g
    } else {
        0.0
    }
}

/// Yade's decision tree on the bracket [r_min, r_max] (docs/yade-2pfv.md §4.2), with the root
/// converged:
///
/// 1. ΔF(r_min) > ΔF(r_max) → r_max (`Rmax`);
/// 2. ΔF(r_max) < 0 → r_max (`Rmax`);
/// 3. ΔF(r_min) > 0 → r_min, the largest half-gap (`Gap`): the NW phase passes through the
///    widest gap between two solids before any meniscus could close the throat, which is the
///    physically sensible answer and is kept. When no pair has a gap (`gap = false`, r_min is
///    then the floor [`NO_GAP_FLOOR`]·r_max), this says the model's NW area is not positive at
///    any admissible radius: the throat is closed, radius 0;
/// 4. otherwise ΔF changes sign on the bracket: its root by [`brent`] (`Bisect`).
///
/// Returns (radius, branch).
pub(crate) fn decide(
    delta_force: impl Fn(f64) -> f64,
    r_min: f64,
    gap: bool,
    r_max: f64,
    root_tolerance: f64,
) -> (f64, MspBranch) {
    let f_min = delta_force(r_min);
    let f_max = delta_force(r_max);
    if f_min > f_max || f_max < 0.0 {
        (r_max, MspBranch::Rmax)
    } else if f_min > 0.0 {
        (if gap { r_min } else { 0.0 }, MspBranch::Gap)
    } else {
        (
            brent(&delta_force, r_min, f_min, r_max, f_max, root_tolerance),
            MspBranch::Bisect,
        )
    }
}

/// The converged solver's bracket, relative: 4ε (≈ 9e-16).
pub const CONVERGED_ROOT_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// Brent's zero finder (Brent 1973, `zero`) on [a, b] with f(a)·f(b) ≤ 0: inverse quadratic
/// interpolation and secant steps, safeguarded by bisection. It stops when f is exactly 0 or
/// the bracket is below `root_tolerance`·|b| (at least [`CONVERGED_ROOT_TOLERANCE`]), and
/// returns the end with the smaller |f|. At most 200 evaluations (reached only if f is NaN
/// somewhere).
pub(crate) fn brent(
    f: &impl Fn(f64) -> f64,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    root_tolerance: f64,
) -> f64 {
    let half = 0.5 * root_tolerance.max(CONVERGED_ROOT_TOLERANCE);
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = half * b.abs();
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() < tol || fa.abs() <= fb.abs() {
            d = m;
            e = m;
        } else {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            let s_old = e;
            e = d;
            if 2.0 * p < 3.0 * m * q - (tol * q).abs() && p < (0.5 * s_old * q).abs() {
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol {
            d
        } else if m > 0.0 {
            tol
        } else {
            -tol
        };
        fb = f(b);
        if fb.is_nan() {
            return a;
        }
    }
    b
}

/// |ΔF(r)| / |L(r)|, ∞ for a closed throat (r = 0) or L = 0.
pub(crate) fn residual(delta_force: f64, perimeter: f64, r: f64) -> f64 {
    if r > 0.0 && perimeter != 0.0 && delta_force.is_finite() {
        (delta_force / perimeter).abs()
    } else {
        f64::INFINITY
    }
}

/// MS-P between three spheres with the root converged to ≤ 1e-14 relative.
///
/// See `msp_three_spheres` (below, in this file) for the formulation, bracket and extremes.
pub fn msp_exact(pa: &Vec3, ra: f64, pb: &Vec3, rb: f64, pc: &Vec3, rc: f64) -> ExactMsp {
    msp_three_spheres(pa, ra, pb, rb, pc, rc, CONVERGED_ROOT_TOLERANCE)
}

/// [`msp_exact`] with the root bracketed to `root_tolerance` relative instead (a looser root
/// for a measured trade of accuracy against time; never tighter than 4ε).
#[allow(clippy::too_many_arguments)]
pub fn msp_exact_to(
    pa: &Vec3,
    ra: f64,
    pb: &Vec3,
    rb: f64,
    pc: &Vec3,
    rc: f64,
    root_tolerance: f64,
) -> ExactMsp {
    msp_three_spheres(pa, ra, pb, rb, pc, rc, root_tolerance)
}

/// MS-P between three spheres, converged (the exact profile's `msp_exact`).
///
/// **Force balance** (Yade's, docs/yade-2pfv.md §4.2; seed paper §2.2.2 and Fig. 3): in the plane
/// of the centres, with pendular menisci of radius r between each pair, ΔF(r) = L − S_NW/r where
/// L = r(φ_a + φ_b + φ_c) + Σ r_X(θ_X − angles of the two menisci at X) is the NW perimeter and
/// S_NW = S_void − S_W the NW area; the entry radius solves ΔF = 0.
///
/// **Bracket.** r_min = the largest half-gap ½(e − r_Y − r_Z) (as Yade); if every pair touches
/// or overlaps, 2⁻⁴⁰·r_max instead of Yade's absolute 1e-11 (scale free). r_max = the exact
/// inscribed circle: the smallest positive circle in the facet plane externally tangent to the
/// three great circles, solved without cancellation (the root Yade's formula returns, wherever
/// its centre lies: outside the triangle on ~12 % of real facets); if there is none (e.g.
/// strongly overlapping spheres), the largest circle centred in the triangle overlapping none
/// of the three discs. If that is ≤ 0 (the discs cover the triangle) the throat is closed:
/// radius 0, branch `Rmax`, residual ∞.
///
/// **Decision tree** as Yade's ([`decide`]); the `Bisect` root is converged by Brent's method to
/// a bracket of 4ε·r. ΔF is Yade's force balance evaluated with Kahan's angle formula instead
/// of acos of the law of cosines (which limits Yade's own ΔF to ~2e-11 at a radius ratio of
/// 1:50): against 40-digit arithmetic the root is within 3e-15 relative on the table of
/// docs/yade-2pfv.md §4.2 and ordinary throats, 4e-14 at 1:50 (cancellation between the big grain's
/// r² sectors and the triangle areas), and |ΔF|/L ≤ 3e-15 on the n1000 throats.
///
/// **Differences from Yade**, besides the converged root: where Yade has no positive inscribed
/// circle (r_max = 1e-10 or NaN from a negative discriminant) the trees can differ; where the
/// three discs cover the whole triangle the throat is closed (radius 0) while Yade usually
/// returns a half-gap that the third sphere covers. Neither happens on the reference packings
/// (every n1000 throat keeps Yade's branch).
///
/// **Extremes** (tests): touching, overlapping (0.05) and near-touching (gap 1e-12·r) spheres,
/// radius ratio 1:50 and lengths at 1e-6 and 1e3 are ordinary `Bisect` roots (scale covariant
/// to 1e-12); a pair with a wide gap gives `Gap` (the half-gap); for collinear centres the
/// force balance means nothing and the answer is only finite (exactly collinear: `Gap`, the
/// largest half-gap, as Yade; 1e-9 off the line: `Rmax`, a far tangent circle); coincident
/// centres and zero radii give finite radii. No NaN and no panic for finite input.
#[allow(clippy::too_many_arguments)]
pub(crate) fn msp_three_spheres(
    pa: &Vec3,
    ra: f64,
    pb: &Vec3,
    rb: f64,
    pc: &Vec3,
    rc: f64,
    root_tolerance: f64,
) -> ExactMsp {
    let tri = accurate_triangle(pa, ra, pb, rb, pc, rc);
    let vertices = [
        CellVertex::Sphere {
            center: *pa,
            radius: ra,
        },
        CellVertex::Sphere {
            center: *pb,
            radius: rb,
        },
        CellVertex::Sphere {
            center: *pc,
            radius: rc,
        },
    ];
    let r_max = facet_inscribed_radius(&vertices);
    if !(r_max > 0.0) {
        return ExactMsp {
            radius: 0.0,
            branch: MspBranch::Rmax,
            residual: f64::INFINITY,
        };
    }
    let g = half_gap(tri.e[0], rb, rc)
        .max(half_gap(tri.e[1], rc, ra))
        .max(half_gap(tri.e[2], ra, rb));
    let (r_min, gap) = if g > 0.0 {
        (g, true)
    } else {
        (NO_GAP_FLOOR * r_max, false)
    };
    let f = |r: f64| triangle_delta_force(&tri, r);
    let (radius, branch) = decide(f, r_min, gap, r_max, root_tolerance);
    ExactMsp {
        radius,
        branch,
        residual: residual(
            f(radius),
            triangle_perimeter_and_area(&tri, radius).0,
            radius,
        ),
    }
}

#[cfg(test)]
mod tests {
    // Reference values are quoted with the 20 digits the 40-digit script printed.
    #![allow(clippy::excessive_precision)]
    use super::*;
    use crate::geometry::msp::msp_yade;
    use approx::assert_relative_eq;

    fn equilateral(s: f64) -> [Vec3; 3] {
        [
            [0.0, 0.0, 0.0],
            [s, 0.0, 0.0],
            [s / 2.0, s * 3f64.sqrt() / 2.0, 0.0],
        ]
    }

    #[test]
    fn brent_converges_on_a_polynomial() {
        let f = |x: f64| (x - 0.3) * (x * x + 1.0);
        let x = brent(&f, 0.0, f(0.0), 1.0, f(1.0), CONVERGED_ROOT_TOLERANCE);
        assert!((x - 0.3).abs() <= 2e-16, "{x}");
    }

    #[test]
    fn stable_angle_matches_the_law_of_cosines_and_keeps_small_angles() {
        for (s, u, w) in [
            (1.0, 1.0, 1.0),
            (2.0, 1.5, 1.2),
            (0.3, 2.0, 1.9),
            (3.0, 1.0, 2.0),
        ] {
            let c: f64 = (u * u + w * w - s * s) / (2.0 * u * w);
            assert_relative_eq!(
                stable_angle(s, u, w),
                c.clamp(-1.0, 1.0).acos(),
                epsilon = 1e-15
            );
        }
        // Isosceles needle: sides 1, 1 and 2·sin(θ/2) enclose θ exactly.
        let theta = 1e-9f64;
        let s = 2.0 * (0.5 * theta).sin();
        assert_relative_eq!(stable_angle(s, 1.0, 1.0), theta, max_relative = 1e-15);
        assert_eq!(stable_angle(2.5, 1.0, 1.0), PI);
        assert_eq!(stable_angle(0.1, 1.0, 2.0), 0.0);
    }

    #[test]
    fn delta_force_is_yades_with_better_angles() {
        // Same model as MspTriangle::delta_force: they agree to rounding on ordinary throats.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.85, 0.0, 0.0], [1.0, 1.6, 0.1]);
        let t = accurate_triangle(&a, 1.0, &b, 0.8, &c, 0.9);
        let yade = MspTriangle::new(&a, 1.0, &b, 0.8, &c, 0.9);
        for r in [0.03, 0.05, 0.0975, 0.12, 0.16] {
            let (l, s) = triangle_perimeter_and_area(&t, r);
            assert_relative_eq!(l - s / r, yade.delta_force(r), epsilon = 1e-13);
            assert!(l > 0.0 && s > 0.0);
        }
    }

    #[test]
    fn agrees_with_yade_bisection_on_the_spec_table() {
        // The table of docs/yade-2pfv.md §4.2 (Yade 2023.02a getMSPRcByPosRadius), and the
        // converged roots of the same force balance to 20 digits
        // (tests/data/exact_kernels_reference.py, 40-digit arithmetic). Yade's bisection stops at
        // 1e-6·r_max: 8e-7 relative away.
        for (s, yade, converged) in [
            (2.0, 0.0883407355561944, 0.088340807343996238475),
            (2.1, 0.12200997245362, 0.12200992647087083507),
            (1.95, 0.0716532035860042, 0.071653241492817222696),
        ] {
            let [a, b, c] = equilateral(s);
            let m = msp_exact(&a, 1.0, &b, 1.0, &c, 1.0);
            assert_eq!(m.branch, MspBranch::Bisect);
            assert_relative_eq!(m.radius, yade, max_relative = 1e-6);
            assert_relative_eq!(m.radius, converged, max_relative = 4e-15);
            assert!(m.residual < 4e-15, "{m:?}");
            let y = msp_yade(&a, 1.0, &b, 1.0, &c, 1.0).radius;
            assert_relative_eq!(y, yade, max_relative = 1e-14);
        }
    }

    /// (name, centres, radii, converged root, relative accuracy asserted).
    type ReferenceThroat = (&'static str, [Vec3; 3], [f64; 3], f64, f64);

    /// Three-sphere throats: (name, centres, radii, converged root to 20 digits, relative
    /// accuracy asserted). The 1:50 root is limited by cancellation between the big grain's
    /// sectors and the triangle areas (~50² r² terms for an area ~r²): 4e-14.
    fn reference_throats() -> Vec<ReferenceThroat> {
        let t = 1.0f64 / 51.0;
        let ct = (1.0 - t * t).sqrt();
        vec![
            (
                "scalene",
                [[0.0, 0.0, 0.0], [1.85, 0.0, 0.0], [1.0, 1.6, 0.1]],
                [1.0, 0.8, 0.9],
                0.097508656264191829487,
                4e-15,
            ),
            (
                "radius ratio 1:50, touching",
                [
                    [0.0, 0.0, 0.0],
                    [51.0 * ct, 1.0, 0.0],
                    [51.0 * ct, -1.0, 0.0],
                ],
                [50.0, 1.0, 1.0],
                0.14132624855142846685,
                1e-13,
            ),
            (
                "near-touching, gaps 2e-12",
                equilateral(2.0 + 2e-12),
                [1.0, 1.0, 1.0],
                0.088340807344665718679,
                4e-15,
            ),
        ]
    }

    #[test]
    fn reference_throats_to_the_last_digits() {
        for (name, p, r, expected, tol) in reference_throats() {
            let m = msp_exact(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            assert_eq!(m.branch, MspBranch::Bisect, "{name}");
            assert_relative_eq!(m.radius, expected, max_relative = tol);
            let y = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            assert_eq!(y.branch, MspBranch::Bisect, "{name}");
            assert_relative_eq!(m.radius, y.radius, max_relative = 2e-6);
        }
        // Near-touching tends to touching: the root moves by ~ the gap.
        let touching = msp_exact(
            &equilateral(2.0)[0],
            1.0,
            &equilateral(2.0)[1],
            1.0,
            &equilateral(2.0)[2],
            1.0,
        );
        assert_relative_eq!(
            touching.radius,
            0.088340807343996238475,
            max_relative = 4e-15
        );
    }

    #[test]
    fn exact_inscribed_circle() {
        let v = |p: Vec3, r: f64| CellVertex::Sphere {
            center: p,
            radius: r,
        };
        for (s, expected) in [
            (2.0, 2.0 / 3f64.sqrt() - 1.0),
            (1.95, 0.12583302491977019906),
        ] {
            let [a, b, c] = equilateral(s);
            let r = facet_inscribed_radius(&[v(a, 1.0), v(b, 1.0), v(c, 1.0)]);
            assert_relative_eq!(r, expected, max_relative = 2e-15);
        }
        let r = facet_inscribed_radius(&[
            v([0.0, 0.0, 0.0], 1.0),
            v([1.85, 0.0, 0.0], 0.8),
            v([1.0, 1.6, 0.1], 0.9),
        ]);
        assert_relative_eq!(r, 0.16973267411110814801, max_relative = 2e-15);
    }

    const PERMUTATIONS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];

    #[test]
    fn permutation_and_scale_invariant() {
        for (name, p, r, _, tol) in reference_throats() {
            let m0 = msp_exact(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            for q in PERMUTATIONS {
                let m = msp_exact(&p[q[0]], r[q[0]], &p[q[1]], r[q[1]], &p[q[2]], r[q[2]]);
                assert_eq!(m.branch, m0.branch, "{name}");
                assert_relative_eq!(m.radius, m0.radius, max_relative = tol.max(1e-14));
            }
            for s in [1e-6, 2.5e-3, 10.0, 1e3] {
                let ps: Vec<Vec3> = p.iter().map(|x| [x[0] * s, x[1] * s, x[2] * s]).collect();
                let m = msp_exact(&ps[0], r[0] * s, &ps[1], r[1] * s, &ps[2], r[2] * s);
                assert_eq!(m.branch, m0.branch, "{name} × {s}");
                assert_relative_eq!(m.radius / s, m0.radius, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn extremes_are_finite_and_documented() {
        // A pair with a wide gap: Yade's Gap branch, the half-gap (docs/yade-2pfv.md §4.2: 0.15).
        let [a, _, c] = equilateral(2.0);
        let m = msp_exact(&a, 1.0, &[2.3, 0.0, 0.0], 1.0, &c, 1.0);
        assert_eq!(m.branch, MspBranch::Gap);
        assert_relative_eq!(m.radius, 0.15, max_relative = 1e-14);
        // Collinear centres, a small sphere between two unit ones (gaps 0.2 to each): the
        // section degenerates and the force balance means nothing; the answer must only be
        // finite. Exactly collinear there is no circle in the plane: r_max = the largest
        // clearance on the segment (0.1), below Yade's r_min = 0.5 (the A–B half-gap, which
        // the small sphere covers), and the tree answers Gap, 0.5 (as Yade). At 1e-9 off the
        // line a far tangent circle exists and the tree answers Rmax with it.
        for (y, branch) in [(0.0, MspBranch::Gap), (1e-9, MspBranch::Rmax)] {
            let m = msp_exact(
                &[0.0, 0.0, 0.0],
                1.0,
                &[3.0, 0.0, 0.0],
                1.0,
                &[1.5, y, 0.0],
                0.3,
            );
            assert_eq!(m.branch, branch, "{y}");
            assert!(
                m.radius.is_finite() && m.radius > 0.0 && m.residual.is_finite(),
                "{m:?}"
            );
            let yade = msp_yade(
                &[0.0, 0.0, 0.0],
                1.0,
                &[3.0, 0.0, 0.0],
                1.0,
                &[1.5, y, 0.0],
                0.3,
            );
            assert!(yade.radius.is_finite());
        }
        // A nearly flat triangle of unit spheres with gaps: an ordinary root.
        let m = msp_exact(
            &[0.0, 0.0, 0.0],
            1.0,
            &[2.05, 0.0, 0.0],
            1.0,
            &[1.025, 0.3, 0.0],
            0.2,
        );
        assert!(m.radius.is_finite() && m.radius > 0.0, "{m:?}");
        // Spheres covering the whole triangle: closed throat.
        let [a, b, c] = equilateral(1.2);
        let m = msp_exact(&a, 1.0, &b, 1.0, &c, 1.0);
        assert_eq!((m.radius, m.branch), (0.0, MspBranch::Rmax));
        assert_eq!(m.residual, f64::INFINITY);
        // Coincident centres and zero radii: finite.
        for (p, r) in [
            ([[0.0; 3]; 3], [1.0, 1.0, 1.0]),
            (
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                [0.0; 3],
            ),
            (
                [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                [0.3, 0.2, 0.3],
            ),
        ] {
            let m = msp_exact(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            assert!(
                m.radius.is_finite() && m.radius >= 0.0,
                "{p:?} {r:?}: {m:?}"
            );
        }
    }

    #[test]
    fn random_throats_against_yade() {
        // Yade's branch is kept; on the Bisect branch Yade is within its tolerance
        // 1e-6·r_max of the converged root; on the others both return the same radius.
        let mut rng = crate::geometry::test_support::Rng(3);
        let (mut rel, mut branches, mut closed, mut no_circle) = (Vec::new(), [0usize; 3], 0, 0);
        for _ in 0..3000 {
            // Three spheres at distances (rᵢ + rⱼ)(1 + u), u ∈ [−0.03, 0.3]: touching,
            // slightly overlapping or apart, as in a packing.
            let r: Vec<f64> = (0..3).map(|_| rng.range(0.3, 1.0)).collect();
            let mut d = |i: usize, j: usize| (r[i] + r[j]) * (1.0 + rng.range(-0.03, 0.3));
            let (ab, ac, bc) = (d(0, 1), d(0, 2), d(1, 2));
            let cx = (ab * ab + ac * ac - bc * bc) / (2.0 * ab);
            if cx.abs() >= ac {
                continue;
            }
            let (y, z) = (rng.range(0.1, 1.0), rng.range(-1.0, 1.0));
            let w = (ac * ac - cx * cx).sqrt() / (y * y + z * z).sqrt();
            let p = [[0.0, 0.0, 0.0], [ab, 0.0, 0.0], [cx, y * w, z * w]];
            let m = msp_exact(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            let y = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            assert!(m.radius.is_finite() && m.radius >= 0.0);
            let r_max = crate::geometry::inscribed_circle::inscribed_radius_for_msp(
                &p[0], r[0], &p[1], r[1], &p[2], r[2],
            );
            if m.radius == 0.0 {
                // Closed: the three discs cover the triangle (no tangent circle, no point
                // outside them). Yade has no positive inscribed circle either (r_max = 1e-10)
                // and mostly answers with a half-gap that the third sphere covers.
                assert!(r_max == 1e-10 || r_max.is_nan(), "{p:?} {r:?}: {r_max}");
                closed += 1;
                continue;
            }
            if r_max == 1e-10 || r_max.is_nan() {
                // No positive tangent circle: Yade's r_max is 1e-10 or NaN (a negative
                // discriminant), ours the largest clearance in the triangle; the trees differ.
                no_circle += 1;
                continue;
            }
            assert_eq!(m.branch, y.branch, "{p:?} {r:?}");
            branches[m.branch as usize] += 1;
            if m.branch == MspBranch::Bisect {
                assert!(
                    (m.radius - y.radius).abs() <= 1.01e-6 * r_max,
                    "{m:?} {y:?}"
                );
                assert!(m.residual < 1e-11, "{m:?}");
                rel.push((m.radius - y.radius).abs() / m.radius);
            } else {
                assert_relative_eq!(m.radius, y.radius, max_relative = 1e-9);
            }
        }
        rel.sort_by(f64::total_cmp);
        eprintln!(
            "MS-P, random throats: branches (Rmax, Gap, Bisect) {branches:?}, closed {closed}, \
             no tangent circle {no_circle}; \
             bisect |exact − yade|/r median {:.2e} max {:.2e}",
            rel[rel.len() / 2],
            rel[rel.len() - 1]
        );
        assert!(branches[2] > 100, "{branches:?}");
    }

    proptest::proptest! {
        #![proptest_config(crate::geometry::proptest_seed::fixed_seed(500))]
        #[test]
        fn never_nan(
            c in proptest::collection::vec(-2.0f64..2.0, 9),
            r in proptest::collection::vec(0.0f64..1.5, 3),
        ) {
            let p = |i: usize| [c[3 * i], c[3 * i + 1], c[3 * i + 2]];
            let m = msp_exact(&p(0), r[0], &p(1), r[1], &p(2), r[2]);
            proptest::prop_assert!(m.radius.is_finite() && m.radius >= 0.0, "{:?}", m);
            proptest::prop_assert!(m.residual >= 0.0, "{:?}", m);
        }
    }
}
