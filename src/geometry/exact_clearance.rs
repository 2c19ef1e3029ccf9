//! The largest ball (disc) of a polytope that overlaps none of a few solids, and the balls
//! tangent to all of them: the common engine of the exact pore-body sphere and of the exact
//! inscribed circle of a throat.
//!
//! **Solids** are spheres (clearance |P − c| − r) and half-spaces bounded by a wall plane
//! (clearance n·P − w, the signed distance to the plane, positive on the inner side). The
//! clearance F(P) of a point is the smallest clearance over the solids: the radius of the
//! largest ball centred at P that overlaps none of them (negative inside a solid).
//!
//! **Regions** are K = conv(points) + cone(directions), with points the sphere centres and
//! directions the outward wall normals. This is the limit of a cell of the regular
//! triangulation whose wall vertices are Yade's far wall spheres: 4 sphere centres give the
//! tetrahedron, 3 centres and a wall the prism from the sphere triangle down to the wall, 2
//! centres and 2 walls the wedge down to the corner line, 1 centre and 3 walls the box down to
//! the corner. A facet is the same with one generator fewer (triangle, the quadrilateral
//! between two sphere centres and their projections on a wall, the rectangle between a sphere
//! centre and two walls). With g = dim + 1 generators in general position, K is a (projective)
//! simplex: every subset of its generators that contains a point spans a face.
//!
//! **Equal-clearance points.** On the affine span of a face of dimension k, the points where
//! k + 1 solids have the same clearance ρ solve k + 1 equations in k + 1 unknowns. With a
//! sphere s₀ among them, subtracting its squared equation |x|² = (r₀ + ρ)² (x = P − c₀) from
//! the others makes them linear in (x, ρ): 2 dⱼ·x + 2(rⱼ − r₀)ρ = |dⱼ|² − rⱼ² + r₀² for a
//! sphere, n·x − ρ = w − n·c₀ for a plane, and m·x = m·(p₀ − c₀) for each normal m of the
//! face. These three rows in four unknowns are solved by Gaussian elimination with complete
//! pivoting, (x, ρ) = z₀ + t z₁, and the squared equation becomes a quadratic in t, solved
//! with the cancellation-free formula. Without a sphere all rows are linear (4 × 4). Each
//! root is then polished by a Newton step on the unsquared equations. The solvers and the
//! quadratic are in [`super::linalg`].
//!
//! **Maximum.** Every clearance function is convex (spheres) or affine (planes), so a local
//! maximum of F over K lies at a point where the number of equal smallest clearances exceeds
//! the dimension of the face it lies on: a tangent ball in the interior, an equal-clearance
//! point of k + 1 solids on a k-face, a generator point. `max_clearance` enumerates them
//! all (every face × every active set; 57 small solves for a cell), keeps the candidates that
//! lie in their face (coefficients ≥ −1e-12) and returns the largest true clearance F.
//!
//! Inputs are centred on the mean of the sphere centres and scaled by a power of two near
//! the region's size, so results are translation invariant and exactly scale covariant under
//! powers of two. The engine must not know about cells, throats or Yade.

// `!(x > t)` is used on purpose: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::linalg::{quadratic_roots, solve3x4, solve4};
use super::vec3::{add, cross, dot, norm, norm2, scale, sub, Vec3};

/// A solid bounding the pore space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Solid {
    Sphere {
        center: Vec3,
        radius: f64,
    },
    /// The half-space behind a wall: clearance n·P − offset, n the inward unit normal.
    Plane {
        normal: Vec3,
        offset: f64,
    },
}

impl Solid {
    /// Signed distance from `p` to the solid's surface (negative inside).
    #[inline]
    pub(crate) fn clearance(&self, p: &Vec3) -> f64 {
        match self {
            Solid::Sphere { center, radius } => norm(&sub(p, center)) - radius,
            Solid::Plane { normal, offset } => dot(normal, p) - offset,
        }
    }
}

/// K = conv(points) + cone(dirs).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Region {
    pub(crate) points: [Vec3; 4],
    pub(crate) n_points: usize,
    pub(crate) dirs: [Vec3; 4],
    pub(crate) n_dirs: usize,
}

impl Region {
    /// At most four generators in all (a cell); extra ones are ignored.
    pub(crate) fn new(points: &[Vec3], dirs: &[Vec3]) -> Self {
        let points = &points[..points.len().min(4)];
        let dirs = &dirs[..dirs.len().min(4 - points.len())];
        let mut r = Region {
            points: [[0.0; 3]; 4],
            n_points: points.len(),
            dirs: [[0.0; 3]; 4],
            n_dirs: dirs.len(),
        };
        r.points[..points.len()].copy_from_slice(points);
        r.dirs[..dirs.len()].copy_from_slice(dirs);
        r
    }

    fn n_generators(&self) -> usize {
        self.n_points + self.n_dirs
    }
}

/// A ball centred at `center` with radius `radius` (= its clearance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ball {
    pub(crate) center: Vec3,
    pub(crate) radius: f64,
}

/// The smallest clearance over `solids`.
pub(crate) fn min_clearance(solids: &[Solid], p: &Vec3) -> f64 {
    solids
        .iter()
        .map(|s| s.clearance(p))
        .fold(f64::INFINITY, f64::min)
}

/// Tolerance on the coefficients of a candidate in its face.
const INSIDE_TOL: f64 = 1e-12;

/// The affine span of a face: a base point, its spanning vectors (and which are point
/// differences), and orthonormal normals of the span (3 − dim of them).
#[derive(Clone, Copy, Debug)]
struct Frame {
    base: Vec3,
    span: [Vec3; 3],
    span_is_point: [bool; 3],
    dim: usize,
    normals: [Vec3; 3],
}

impl Frame {
    /// The face spanned by the generators in `mask` (bit g: generator g, points first).
    /// `None` if the mask holds no point or the generators are (numerically) dependent.
    fn new(region: &Region, mask: u32) -> Option<Frame> {
        let n_gen = region.n_generators();
        let point_bits = (1u32 << region.n_points) - 1;
        if mask & point_bits == 0 || mask.count_ones() > 4 {
            return None;
        }
        let mut base = None;
        let mut span = [[0.0; 3]; 3];
        let mut span_is_point = [false; 3];
        let mut dim = 0;
        for g in 0..n_gen {
            if mask & (1 << g) == 0 {
                continue;
            }
            if g < region.n_points {
                match base {
                    None => base = Some(region.points[g]),
                    Some(b) => {
                        span[dim] = sub(&region.points[g], &b);
                        span_is_point[dim] = true;
                        dim += 1;
                    }
                }
            } else {
                span[dim] = region.dirs[g - region.n_points];
                dim += 1;
            }
        }
        let base = base?;
        let mut normals = [[0.0; 3]; 3];
        match dim {
            0 => normals = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            1 => {
                let l = norm(&span[0]);
                if !(l > 1e-14) {
                    return None;
                }
                let u = scale(&span[0], 1.0 / l);
                // The axis least aligned with u, orthogonalised.
                let k = (0..3)
                    .min_by(|&a, &b| u[a].abs().total_cmp(&u[b].abs()))
                    .unwrap_or(0);
                let mut e = [0.0; 3];
                e[k] = 1.0;
                let n1 = cross(&u, &e);
                let n1 = scale(&n1, 1.0 / norm(&n1));
                normals[0] = n1;
                normals[1] = cross(&u, &n1);
            }
            2 => {
                let m = cross(&span[0], &span[1]);
                let l = norm(&m);
                if !(l > 1e-14 * norm(&span[0]) * norm(&span[1])) || !(l > 0.0) {
                    return None;
                }
                normals[0] = scale(&m, 1.0 / l);
            }
            _ => {
                let det = dot(&span[0], &cross(&span[1], &span[2]));
                let vol = norm(&span[0]) * norm(&span[1]) * norm(&span[2]);
                if !(det.abs() > 1e-14 * vol) {
                    return None;
                }
            }
        }
        Some(Frame {
            base,
            span,
            span_is_point,
            dim,
            normals,
        })
    }

    /// Whether `p` (assumed on the span) lies in the face: its coefficients on the spanning
    /// vectors are ≥ −tol, and the point coefficients sum to ≤ 1 + tol.
    fn contains(&self, p: &Vec3) -> bool {
        let v = sub(p, &self.base);
        let mut coef = [0.0; 3];
        match self.dim {
            0 => return true,
            1 => coef[0] = dot(&v, &self.span[0]) / norm2(&self.span[0]),
            2 => {
                let m = &self.normals[0];
                let det = dot(&cross(&self.span[0], &self.span[1]), m);
                coef[0] = dot(&cross(&v, &self.span[1]), m) / det;
                coef[1] = dot(&cross(&self.span[0], &v), m) / det;
            }
            _ => {
                let [a, b, c] = self.span;
                let det = dot(&a, &cross(&b, &c));
                coef[0] = dot(&v, &cross(&b, &c)) / det;
                coef[1] = dot(&a, &cross(&v, &c)) / det;
                coef[2] = dot(&a, &cross(&b, &v)) / det;
            }
        }
        let mut point_sum = 0.0;
        for (c, &is_point) in coef.iter().zip(&self.span_is_point).take(self.dim) {
            // `!(x >= −tol)` rejects NaN too.
            if !(*c >= -INSIDE_TOL) {
                return false;
            }
            if is_point {
                point_sum += c;
            }
        }
        point_sum <= 1.0 + INSIDE_TOL
    }
}

/// The points of the span of `frame` where the solids `active` (dim + 1 of them) have equal
/// clearance ρ, as (P, ρ); at most two, each polished by a Newton step.
fn equal_clearance(
    solids: &[Solid],
    active: &[usize],
    frame: &Frame,
    polished: bool,
) -> [Option<Ball>; 2] {
    debug_assert_eq!(active.len(), frame.dim + 1);
    let sphere0 = active
        .iter()
        .copied()
        .find(|&i| matches!(solids[i], Solid::Sphere { .. }));
    let n_normals = 3 - frame.dim;
    let mut none = [None, None];
    match sphere0 {
        None => {
            // All active solids are planes: 4 linear rows in (P, ρ).
            let mut rows = [[0.0; 4]; 4];
            let mut rhs = [0.0; 4];
            let mut k = 0;
            for &i in active {
                if let Solid::Plane { normal, offset } = solids[i] {
                    rows[k] = [normal[0], normal[1], normal[2], -1.0];
                    rhs[k] = offset;
                    k += 1;
                }
            }
            for m in &frame.normals[..n_normals] {
                rows[k] = [m[0], m[1], m[2], 0.0];
                rhs[k] = dot(m, &frame.base);
                k += 1;
            }
            if let Some(z) = solve4(rows, rhs) {
                none[0] = Some(Ball {
                    center: [z[0], z[1], z[2]],
                    radius: z[3],
                });
            }
            none
        }
        Some(s0) => {
            let Solid::Sphere {
                center: c0,
                radius: r0,
            } = solids[s0]
            else {
                return none;
            };
            let mut rows = [[0.0; 4]; 3];
            let mut rhs = [0.0; 3];
            let mut k = 0;
            for &i in active {
                if i == s0 {
                    continue;
                }
                match solids[i] {
                    Solid::Sphere { center, radius } => {
                        let d = sub(&center, &c0);
                        let l = norm(&d);
                        if !(l > 0.0) {
                            return none;
                        }
                        // Row divided by 2|d|: unit normal part.
                        rows[k] = [d[0] / l, d[1] / l, d[2] / l, (radius - r0) / l];
                        rhs[k] = 0.5 * (l - (radius - r0) * (radius + r0) / l);
                    }
                    Solid::Plane { normal, offset } => {
                        rows[k] = [normal[0], normal[1], normal[2], -1.0];
                        rhs[k] = offset - dot(&normal, &c0);
                    }
                }
                k += 1;
            }
            for m in &frame.normals[..n_normals] {
                rows[k] = [m[0], m[1], m[2], 0.0];
                rhs[k] = dot(m, &sub(&frame.base, &c0));
                k += 1;
            }
            let Some((z0, z1)) = solve3x4(rows, rhs) else {
                return none;
            };
            // |x0 + t x1|² − (r0 + ρ0 + t ρ1)² = A t² + 2B t + C.
            let x0 = [z0[0], z0[1], z0[2]];
            let x1 = [z1[0], z1[1], z1[2]];
            let s0r = r0 + z0[3];
            let a = norm2(&x1) - z1[3] * z1[3];
            let b = dot(&x0, &x1) - s0r * z1[3];
            let c = (norm(&x0) - s0r) * (norm(&x0) + s0r);
            let mut out = [None, None];
            for (slot, t) in out.iter_mut().zip(quadratic_roots(a, b, c)) {
                if let Some(t) = t {
                    let x = add(&x0, &scale(&x1, t));
                    let ball = Ball {
                        center: add(&c0, &x),
                        radius: z0[3] + t * z1[3],
                    };
                    // The squared equations also hold for |P − cᵢ| = −(rᵢ + ρ): such a root
                    // is no equal-clearance point unless every rᵢ + ρ ≥ 0.
                    let genuine = active.iter().all(|&i| match solids[i] {
                        Solid::Sphere { radius, .. } => radius + ball.radius >= 0.0,
                        Solid::Plane { .. } => true,
                    });
                    if genuine {
                        *slot = Some(if polished {
                            polish(solids, active, frame, ball)
                        } else {
                            ball
                        });
                    }
                }
            }
            out
        }
    }
}

/// One or two Newton steps on the unsquared equations clearance_i(P) − ρ = 0 (active solids)
/// and m·(P − base) = 0 (face normals); a step is kept only if it lowers the largest
/// residual.
fn polish(solids: &[Solid], active: &[usize], frame: &Frame, ball: Ball) -> Ball {
    let residual = |b: &Ball| -> ([f64; 4], f64) {
        let mut r = [0.0; 4];
        let mut k = 0;
        for &i in active {
            r[k] = solids[i].clearance(&b.center) - b.radius;
            k += 1;
        }
        for m in &frame.normals[..3 - frame.dim] {
            r[k] = dot(m, &sub(&b.center, &frame.base));
            k += 1;
        }
        let size = r.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        (r, size)
    };
    let mut best = ball;
    let (mut res, mut size) = residual(&best);
    for _ in 0..2 {
        if size == 0.0 {
            break;
        }
        let mut rows = [[0.0; 4]; 4];
        let mut k = 0;
        for &i in active {
            let g = match solids[i] {
                Solid::Sphere { center, .. } => {
                    let d = sub(&best.center, &center);
                    let l = norm(&d);
                    if !(l > 0.0) {
                        return best;
                    }
                    scale(&d, 1.0 / l)
                }
                Solid::Plane { normal, .. } => normal,
            };
            rows[k] = [g[0], g[1], g[2], -1.0];
            k += 1;
        }
        for m in &frame.normals[..3 - frame.dim] {
            rows[k] = [m[0], m[1], m[2], 0.0];
            k += 1;
        }
        let Some(dz) = solve4(rows, res) else {
            return best;
        };
        let next = Ball {
            center: [
                best.center[0] - dz[0],
                best.center[1] - dz[1],
                best.center[2] - dz[2],
            ],
            radius: best.radius - dz[3],
        };
        let (r2, s2) = residual(&next);
        if s2 < size {
            best = next;
            res = r2;
            size = s2;
        } else {
            break;
        }
    }
    best
}

/// Every subset of `n` items of size `k`, as bit masks (n ≤ 7).
fn subsets(n: usize, k: usize) -> impl Iterator<Item = u32> {
    (0u32..(1 << n)).filter(move |m| m.count_ones() as usize == k)
}

/// Indices of the set bits of `mask`.
fn members(mask: u32) -> ([usize; 4], usize) {
    let mut out = [0; 4];
    let mut n = 0;
    for i in 0..32 {
        if mask & (1 << i) != 0 && n < 4 {
            out[n] = i;
            n += 1;
        }
    }
    (out, n)
}

/// The balls tangent to all `solids` (as many as the region's dimension + 1) centred in the
/// region's span, sorted by radius, with a flag telling whether the centre lies in the region.
pub(crate) fn tangent_balls(solids: &[Solid], region: &Region) -> [Option<(Ball, bool)>; 2] {
    let full = (1u32 << region.n_generators()) - 1;
    let Some(frame) = Frame::new(region, full) else {
        return [None, None];
    };
    if solids.len() != frame.dim + 1 {
        return [None, None];
    }
    let active: Vec<usize> = (0..solids.len()).collect();
    let [a, b] = equal_clearance(solids, &active, &frame, true);
    let mut out = [
        a.map(|x| (x, frame.contains(&x.center))),
        b.map(|x| (x, frame.contains(&x.center))),
    ];
    if let [Some(p), Some(q)] = out {
        if q.0.radius < p.0.radius {
            out = [Some(q), Some(p)];
        }
    } else if out[0].is_none() {
        out = [out[1], None];
    }
    out
}

/// The smallest positive tangent ball whose centre lies in the region, if any.
#[cfg(test)]
pub(crate) fn inscribed_tangent(solids: &[Solid], region: &Region) -> Option<Ball> {
    tangent_balls(solids, region)
        .into_iter()
        .flatten()
        .find(|(b, inside)| *inside && b.radius > 0.0)
        .map(|(b, _)| b)
}

/// The point of the region with the largest clearance, and that clearance (which may be
/// negative when the solids cover the region). `None` only for a region without a point.
///
/// Candidates are enumerated face by face, highest dimension first, without the Newton
/// polish; the best one is polished at the end. An edge is skipped when the largest clearance
/// its two generators' solids allow on it (their half-gap: ½(e − r₁ − r₂) between two centres,
/// ½(h − r) along a wall normal) does not beat the best candidate so far. The generators map to
/// the solids in order: the k-th point is the k-th sphere, the j-th direction the j-th plane.
pub(crate) fn max_clearance(solids: &[Solid], region: &Region) -> Option<Ball> {
    let n_gen = region.n_generators();
    let point_bits = (1u32 << region.n_points) - 1;
    let spheres: Vec<usize> = (0..solids.len())
        .filter(|&i| matches!(solids[i], Solid::Sphere { .. }))
        .collect();
    let planes: Vec<usize> = (0..solids.len())
        .filter(|&i| matches!(solids[i], Solid::Plane { .. }))
        .collect();
    let solid_of_generator = |g: usize| -> Option<usize> {
        if g < region.n_points {
            spheres.get(g).copied()
        } else {
            planes.get(g - region.n_points).copied()
        }
    };
    // (clearance, centre, mask, active set) of the best candidate.
    let mut best: Option<(f64, Vec3, u32, u32)> = None;
    let mut masks: Vec<u32> = (1u32..(1 << n_gen))
        .filter(|m| m & point_bits != 0)
        .collect();
    masks.sort_by_key(|m| std::cmp::Reverse(m.count_ones()));
    for mask in masks {
        let Some(frame) = Frame::new(region, mask) else {
            continue;
        };
        let consider = |p: Vec3, act: u32, best: &mut Option<(f64, Vec3, u32, u32)>| {
            let f = min_clearance(solids, &p);
            if f.is_finite() && best.is_none_or(|b| f > b.0) {
                *best = Some((f, p, mask, act));
            }
        };
        if frame.dim == 0 {
            consider(frame.base, 0, &mut best);
            continue;
        }
        if solids.len() < frame.dim + 1 {
            continue;
        }
        if frame.dim == 1 {
            let (g, _) = members(mask);
            if let (Some(s1), Some(s2), Some(b)) =
                (solid_of_generator(g[0]), solid_of_generator(g[1]), best)
            {
                let bound = match (solids[s1], solids[s2]) {
                    (
                        Solid::Sphere {
                            center: c1,
                            radius: r1,
                        },
                        Solid::Sphere {
                            center: c2,
                            radius: r2,
                        },
                    ) => 0.5 * (norm(&sub(&c1, &c2)) - r1 - r2),
                    (Solid::Sphere { center, radius }, plane @ Solid::Plane { .. })
                    | (plane @ Solid::Plane { .. }, Solid::Sphere { center, radius }) => {
                        0.5 * (plane.clearance(&center) - radius)
                    }
                    _ => f64::INFINITY,
                };
                if bound <= b.0 {
                    continue;
                }
            }
        }
        for act in subsets(solids.len(), frame.dim + 1) {
            let (idx, n) = members(act);
            for ball in equal_clearance(solids, &idx[..n], &frame, false)
                .into_iter()
                .flatten()
            {
                if frame.contains(&ball.center) {
                    consider(ball.center, act, &mut best);
                }
            }
        }
    }
    let (f, p, mask, act) = best?;
    // Polish the winner: the same equal-clearance point with the Newton step.
    if act != 0 {
        if let Some(frame) = Frame::new(region, mask) {
            let (idx, n) = members(act);
            for ball in equal_clearance(solids, &idx[..n], &frame, true)
                .into_iter()
                .flatten()
            {
                let g = min_clearance(solids, &ball.center);
                if norm(&sub(&ball.center, &p)) < 1e-6 && g >= f && frame.contains(&ball.center) {
                    return Some(Ball {
                        center: ball.center,
                        radius: g,
                    });
                }
            }
        }
    }
    Some(Ball {
        center: p,
        radius: f,
    })
}

/// The local coordinates of a small problem, centred and scaled: points p ↦ (p − origin)/s,
/// lengths ↦ l/s, with s a power of two (so scaling is exact). Not to be confused with
/// drainage's `Normalisation` (γ and the length of the dimensionless pc).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalCoordinates {
    pub(crate) origin: Vec3,
    pub(crate) scale: f64,
}

impl LocalCoordinates {
    /// Origin at the mean of the sphere centres; scale the power of two nearest to the
    /// largest of |c − origin| + r and the planes' distances to the origin (1 if that is 0 or
    /// not finite).
    pub(crate) fn of(solids: &[Solid]) -> Self {
        let mut origin = [0.0; 3];
        let mut n = 0.0;
        for s in solids {
            if let Solid::Sphere { center, .. } = s {
                origin = add(&origin, center);
                n += 1.0;
            }
        }
        if n > 0.0 {
            origin = scale(&origin, 1.0 / n);
        }
        let mut size = 0.0f64;
        for s in solids {
            let l = match s {
                Solid::Sphere { center, radius } => norm(&sub(center, &origin)) + radius,
                Solid::Plane { .. } => s.clearance(&origin).abs(),
            };
            size = size.max(l);
        }
        let scale = if size > 0.0 && size.is_finite() {
            2f64.powi(size.log2().round() as i32)
        } else {
            1.0
        };
        LocalCoordinates { origin, scale }
    }

    pub(crate) fn point(&self, p: &Vec3) -> Vec3 {
        scale(&sub(p, &self.origin), 1.0 / self.scale)
    }

    pub(crate) fn solid(&self, s: &Solid) -> Solid {
        match *s {
            Solid::Sphere { center, radius } => Solid::Sphere {
                center: self.point(&center),
                radius: radius / self.scale,
            },
            Solid::Plane { normal, offset } => Solid::Plane {
                normal,
                offset: (offset - dot(&normal, &self.origin)) / self.scale,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sphere(c: Vec3, r: f64) -> Solid {
        Solid::Sphere {
            center: c,
            radius: r,
        }
    }

    #[test]
    fn equal_circles_in_a_triangle() {
        // Three unit circles at the corners of an equilateral triangle of side 2: the
        // tangent circle has radius 2/√3 − 1 and is the largest clearance.
        let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 3f64.sqrt(), 0.0]];
        let solids: Vec<Solid> = p.iter().map(|c| sphere(*c, 1.0)).collect();
        let region = Region::new(&p, &[]);
        let t = inscribed_tangent(&solids, &region).unwrap();
        assert_relative_eq!(t.radius, 2.0 / 3f64.sqrt() - 1.0, max_relative = 1e-15);
        let m = max_clearance(&solids, &region).unwrap();
        assert_relative_eq!(m.radius, t.radius, max_relative = 1e-14);
    }

    #[test]
    fn a_ball_between_a_sphere_and_three_planes() {
        // Unit sphere at (3,3,3) in the corner of the octant: the tangent ball touching the
        // three coordinate planes has its centre at (ρ,ρ,ρ) with √3(3 − ρ) = 1 + ρ.
        let solids = [
            sphere([3.0, 3.0, 3.0], 1.0),
            Solid::Plane {
                normal: [1.0, 0.0, 0.0],
                offset: 0.0,
            },
            Solid::Plane {
                normal: [0.0, 1.0, 0.0],
                offset: 0.0,
            },
            Solid::Plane {
                normal: [0.0, 0.0, 1.0],
                offset: 0.0,
            },
        ];
        let region = Region::new(
            &[[3.0, 3.0, 3.0]],
            &[[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        );
        let s3 = 3f64.sqrt();
        let expected = (3.0 * s3 - 1.0) / (1.0 + s3);
        let t = inscribed_tangent(&solids, &region).unwrap();
        assert_relative_eq!(t.radius, expected, max_relative = 1e-15);
        assert_relative_eq!(
            max_clearance(&solids, &region).unwrap().radius,
            expected,
            max_relative = 1e-14
        );
    }
}
