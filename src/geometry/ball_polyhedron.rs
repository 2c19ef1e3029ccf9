//! The volume of a ball inside a convex polyhedron, in closed form: the pieces `union_volume`
//! needs when a sphere reaches through a face of its cell or an overlapping pair's lens is cut
//! by one.
//!
//! Seen from the ball's centre c, a convex polyhedron Q is the signed sum of the pyramids from c
//! over its faces (+ for a face whose plane has c on its inner side, − otherwise), so
//! vol(B ∩ Q) = Σ_f ±vol(B ∩ pyramid(c, F)). In each direction u of a pyramid the ball fills
//! the segment from c to min(r, t(u)), t(u) the distance to the face's plane, so
//!
//! vol(B ∩ pyramid(c, F)) = r³·Ω(F)/3 − cut(F),
//!
//! Ω(F) the solid angle of the face polygon seen from c and cut(F) the volume of the points of
//! the ball beyond the plane (at distance h < r) whose ray from c crosses the plane inside F:
//!
//! cut(F) = ∫_{F ∩ D} (h/3)·(r³/ρ³ − 1) dA,
//!
//! D the disc of radius a = √(r² − h²) about the foot q of c on the plane, ρ = √(h² + s²) the
//! distance from c of the plane's point at distance s from q (the cone of dA seen from c has
//! solid angle h·dA/ρ³, and the ball's part beyond the plane in it is (r³ − ρ³)/3 of it). When
//! c is a vertex of Q the faces through c have no pyramid, and the others' solid angles add up
//! to Q's at c: r³Ω/3 − Σ cut, the sector minus what the faces cut off.
//!
//! The integrand depends only on s, so the integral over the polygon is a sum over its edges of
//! the integral over the triangle (q, A, B) ∩ D, in polar angle φ about q: ∫ G(s_max(φ)) dφ with
//! G(S) = ∫₀^S f(s)·s ds = (h/3)·(r³/h − r³/√(h² + S²) − S²/2). Where the edge is inside D,
//! s_max = p/cos ψ (p the edge line's distance from q, ψ the angle from its foot), and
//!
//! ∫ G(p/cos ψ) dψ = (1/3)·[r³·(ψ − asin(h·sin ψ/√(h² + p²))) − (h·p²/2)·tan ψ];
//!
//! where it is outside, s_max = a and G(a) = (r − h)²(2r + h)/6 (over the whole circle:
//! 2π·G(a), the cap's volume).

use super::solid_angle::solid_angle;
use super::vec3::{add, cross, dot, norm, scale, sub, Vec3};

type P2 = [f64; 2];

fn cross2(a: &P2, b: &P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dot2(a: &P2, b: &P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// An edge's distance from the foot over its length below which it passes through the foot.
const THROUGH_FOOT: f64 = 1e-12;

/// The volume of the ball of radius `r` beyond a plane at distance `h` (0 < h < r) from its
/// centre, restricted to the rays from the centre that cross the plane inside `polygon`
/// (convex, counter-clockwise, in plane coordinates whose origin is the centre's foot).
pub fn cut_over_polygon(r: f64, h: f64, polygon: &[P2]) -> f64 {
    let a2 = (r * r - h * h).max(0.0);
    let g_arc = (r - h) * (r - h) * (2.0 * r + h) / 6.0;
    let r3 = r * r * r;
    let mut total = 0.0;
    for k in 0..polygon.len() {
        let (pa, pb) = (polygon[k], polygon[(k + 1) % polygon.len()]);
        let cr = cross2(&pa, &pb);
        let d = [pb[0] - pa[0], pb[1] - pa[1]];
        let len2 = dot2(&d, &d);
        if len2 == 0.0 {
            continue;
        }
        let len = len2.sqrt();
        let p = cr.abs() / len;
        if p <= THROUGH_FOOT * len.max(a2.sqrt()) {
            // an edge through the foot (a clipped cell's vertex on the axis of a lens is the
            // foot itself): its triangle has no area, and the angles of its ends are noise
            continue;
        }
        let tau = [d[0] / len, d[1] / len];
        let sign = cr.signum();
        let big_a = (h * h + p * p).sqrt();
        // The edge as u ∈ [u_a, u_b], u the signed distance along it from the foot of the
        // perpendicular from q; it is inside the disc where |u| < w = √(a² − p²) (a line at
        // p ≥ a never enters the open disc: the whole edge takes the arc, even where it
        // touches the circle).
        let (ua, ub) = (dot2(&pa, &tau), dot2(&pb, &tau));
        let w = if p * p < a2 { (a2 - p * p).sqrt() } else { 0.0 };
        let mut us = vec![ua];
        for x in [-w, w] {
            if w > 0.0 && x > ua && x < ub {
                us.push(x);
            }
        }
        us.push(ub);
        for k in us.windows(2) {
            let (u0, u1) = (k[0], k[1]);
            if (0.5 * (u0 + u1)).abs() < w {
                let psi = u1.atan2(p) - u0.atan2(p);
                let sin = |u: f64| (h * u / ((p * p + u * u).sqrt() * big_a)).clamp(-1.0, 1.0);
                let asin = sin(u1).asin() - sin(u0).asin();
                total += sign * (r3 * (psi - asin) - 0.5 * h * p * (u1 - u0)) / 3.0;
            } else {
                // the angle at q from the point at u0 to the one at u1
                total += g_arc * (sign * p * (u1 - u0)).atan2(p * p + u0 * u1);
            }
        }
    }
    total
}

/// A face of a convex polyhedron: the half-space n·x ≤ d (n the unit outward normal) and its
/// polygon (convex, its vertices in order around it, either way round).
#[derive(Clone, Debug)]
pub struct PlanePolygon {
    pub n: Vec3,
    pub d: f64,
    pub vertices: Vec<Vec3>,
}

/// A frame (u, w) of the plane with normal `n`: u ⟂ n along the axis n is least aligned
/// with, w = n × u.
fn plane_frame(n: &Vec3) -> (Vec3, Vec3) {
    let a = (0..3)
        .min_by(|&x, &y| n[x].abs().total_cmp(&n[y].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[a] = 1.0;
    let u = cross(n, &e);
    let u = scale(&u, 1.0 / norm(&u));
    (u, cross(n, &u))
}

/// The points of a convex polygon on a plane of normal `n`, in order around their centroid,
/// points within `tol` of each other merged; empty when fewer than three remain.
fn order_around(n: &Vec3, mut pts: Vec<Vec3>, tol: f64) -> Vec<Vec3> {
    if pts.len() < 3 {
        return Vec::new();
    }
    let (u, w) = plane_frame(n);
    let m = pts.len() as f64;
    let c = pts
        .iter()
        .fold([0.0; 3], |s, p| add(&s, &scale(p, 1.0 / m)));
    let angle = |p: &Vec3| {
        let y = sub(p, &c);
        dot(&y, &w).atan2(dot(&y, &u))
    };
    pts.sort_by(|p, q| angle(p).total_cmp(&angle(q)));
    pts.dedup_by(|p, q| norm(&sub(p, q)) <= tol);
    if pts.len() > 2 && norm(&sub(&pts[0], &pts[pts.len() - 1])) <= tol {
        pts.pop();
    }
    if pts.len() < 3 {
        Vec::new()
    } else {
        pts
    }
}

/// The polyhedron `faces` cut by the half-space m·x ≤ e (m a unit normal): each polygon
/// clipped, the cut's own face added; `tol` merges the new vertices.
pub fn clip(faces: &[PlanePolygon], m: &Vec3, e: f64, tol: f64) -> Vec<PlanePolygon> {
    let mut out = Vec::new();
    let mut cut_points = Vec::new();
    for f in faces {
        let k = f.vertices.len();
        let mut kept = Vec::new();
        for i in 0..k {
            let (p, q) = (f.vertices[i], f.vertices[(i + 1) % k]);
            let (sp, sq) = (dot(m, &p) - e, dot(m, &q) - e);
            if sp <= 0.0 {
                kept.push(p);
            }
            if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
                let x = add(&p, &scale(&sub(&q, &p), sp / (sp - sq)));
                kept.push(x);
                cut_points.push(x);
            } else if sp == 0.0 {
                cut_points.push(p);
            }
        }
        let kept = order_around(&f.n, kept, tol);
        if !kept.is_empty() {
            out.push(PlanePolygon {
                n: f.n,
                d: f.d,
                vertices: kept,
            });
        }
    }
    let cap = order_around(m, cut_points, tol);
    if !cap.is_empty() {
        out.push(PlanePolygon {
            n: *m,
            d: e,
            vertices: cap,
        });
    }
    out
}

/// |h|/r below which a face's plane counts as through the ball's centre: its pyramid's volume
/// is below |h|·area/3, 1e-12·r·area.
const PLANE_THROUGH_CENTRE: f64 = 1e-12;

/// vol(B(c, r) ∩ Q) for the convex polyhedron Q given by its faces (module docs).
pub fn ball_in_polyhedron(c: &Vec3, r: f64, faces: &[PlanePolygon]) -> f64 {
    let mut total = 0.0;
    for f in faces {
        let h = f.d - dot(&f.n, c);
        // a face whose plane passes through c (a face of the cell through its sphere's
        // centre, to rounding) has no pyramid; its solid angle from c would be 0 or 2π by the
        // sign of a rounding error
        if h.abs() <= PLANE_THROUGH_CENTRE * r {
            continue;
        }
        let v = &f.vertices;
        let rel: Vec<Vec3> = v.iter().map(|x| sub(x, c)).collect();
        let omega: f64 = (1..rel.len() - 1)
            .map(|k| solid_angle(&rel[0], &rel[k], &rel[k + 1]))
            .sum();
        let mut piece = r * r * r * omega / 3.0;
        if h.abs() < r {
            piece -= cut_by_face(c, r, f);
        }
        total += h.signum() * piece;
    }
    total
}

/// cut(F) of the module docs: the part of B(c, r) beyond the face's plane (|h| < r) whose rays
/// from c cross the face polygon.
pub fn cut_by_face(c: &Vec3, r: f64, f: &PlanePolygon) -> f64 {
    let h = f.d - dot(&f.n, c);
    let q = add(c, &scale(&f.n, h));
    let (u, w) = plane_frame(&f.n);
    let mut pts: Vec<P2> = f
        .vertices
        .iter()
        .map(|x| {
            let y = sub(x, &q);
            [dot(&y, &u), dot(&y, &w)]
        })
        .collect();
    if signed_area(&pts) < 0.0 {
        pts.reverse();
    }
    cut_over_polygon(r, h.abs(), &pts)
}

fn signed_area(p: &[P2]) -> f64 {
    (0..p.len())
        .map(|k| cross2(&p[k], &p[(k + 1) % p.len()]))
        .sum::<f64>()
        * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn square(half: f64, c: P2) -> Vec<P2> {
        vec![
            [c[0] - half, c[1] - half],
            [c[0] + half, c[1] - half],
            [c[0] + half, c[1] + half],
            [c[0] - half, c[1] + half],
        ]
    }

    #[test]
    fn a_polygon_around_the_disc_cuts_the_whole_cap() {
        let (r, h): (f64, f64) = (1.3, 0.4);
        let cap = PI * (r - h) * (r - h) * (2.0 * r + h) / 3.0;
        for c in [[0.0, 0.0], [0.3, -0.2], [-0.1, 0.05]] {
            let v = cut_over_polygon(r, h, &square(5.0, c));
            approx::assert_relative_eq!(v, cap, max_relative = 1e-14);
        }
    }

    #[test]
    fn a_polygon_inside_the_disc_cuts_its_pyramid_minus_its_cone() {
        // the whole polygon in the disc: ∫ (h/3)(r³/ρ³ − 1) dA = r³Ω/3 − h·area/3, Ω the solid
        // angle of the polygon seen from the centre (a square about the foot: 4·atan(b²/(h·√(2b² + h²)))
        let (r, h, b): (f64, f64, f64) = (2.0, 0.5, 0.6);
        let omega = 4.0 * (b * b / (h * (2.0 * b * b + h * h).sqrt())).atan();
        let want = r * r * r * omega / 3.0 - h * 4.0 * b * b / 3.0;
        let v = cut_over_polygon(r, h, &square(b, [0.0, 0.0]));
        approx::assert_relative_eq!(v, want, max_relative = 1e-13);
    }

    #[test]
    fn halves_of_the_disc_add_up_to_the_cap() {
        let (r, h): (f64, f64) = (1.0, 0.25);
        let cap = PI * (r - h) * (r - h) * (2.0 * r + h) / 3.0;
        // two polygons sharing an edge through and off the foot
        for x in [0.0, 0.3, -0.5] {
            let left = vec![[-3.0, -3.0], [x, -3.0], [x, 3.0], [-3.0, 3.0]];
            let right = vec![[x, -3.0], [3.0, -3.0], [3.0, 3.0], [x, 3.0]];
            let sum = cut_over_polygon(r, h, &left) + cut_over_polygon(r, h, &right);
            approx::assert_relative_eq!(sum, cap, max_relative = 1e-14);
        }
    }

    /// cut(F) by the midpoint rule on a square grid over the disc (convex counter-clockwise
    /// `poly`).
    fn numeric(r: f64, h: f64, poly: &[P2]) -> f64 {
        let a = (r * r - h * h).sqrt();
        let n = poly.len();
        let inside = |x: &P2| {
            (0..n).all(|k| {
                let (p, q) = (poly[k], poly[(k + 1) % n]);
                cross2(&[q[0] - p[0], q[1] - p[1]], &[x[0] - p[0], x[1] - p[1]]) >= 0.0
            })
        };
        let k = 2000;
        let dx = 2.0 * a / k as f64;
        let mut sum = 0.0;
        for i in 0..k {
            for j in 0..k {
                let x = [-a + (i as f64 + 0.5) * dx, -a + (j as f64 + 0.5) * dx];
                let s2 = dot2(&x, &x);
                if s2 <= a * a && inside(&x) {
                    sum += (h / 3.0) * (r * r * r / (h * h + s2).powf(1.5) - 1.0);
                }
            }
        }
        sum * dx * dx
    }

    #[test]
    fn an_edge_tangent_to_the_disc_takes_the_arc() {
        // an HCP cell's face: the foot is the triangle's circumcentre outside it, one edge
        // tangent to the disc (its midpoint on the circle) and another touching it at a point
        let a = 0.5222329678670935;
        let tri = vec![
            [1.3926212476455828, 1.1547005383792515],
            [-a, 1.7320508075688772],
            [-a, -1.732050807568877],
        ];
        let h = 0.8528028654224417;
        let v = cut_over_polygon(1.0, h, &tri);
        approx::assert_relative_eq!(v, numeric(1.0, h, &tri), max_relative = 2e-3);
    }

    #[test]
    fn agrees_with_a_numerical_integral() {
        // a triangle partly in the disc, the foot inside it
        let tri = vec![[-0.2, -0.5], [0.9, 0.1], [-0.4, 0.8]];
        let v = cut_over_polygon(1.0, 0.3, &tri);
        approx::assert_relative_eq!(v, numeric(1.0, 0.3, &tri), max_relative = 2e-3);
    }

    #[test]
    fn a_vertex_at_the_foot_to_rounding_counts_as_at_the_foot() {
        // A lens's half-cell has a vertex on the pair's axis, the foot of both centres on the
        // radical plane; rounding puts it ~1e-17 off, where its edges' angles are noise.
        let (r, h) = (0.58, 0.5);
        let at = vec![[0.0, 0.0], [0.55, 0.015], [1.17, 0.074], [0.38, 0.043]];
        let mut off = at.clone();
        off[0] = [1e-17, -2.7e-17];
        let exact = cut_over_polygon(r, h, &at);
        approx::assert_relative_eq!(cut_over_polygon(r, h, &off), exact, max_relative = 1e-12);
        approx::assert_relative_eq!(exact, numeric(r, h, &at), max_relative = 5e-3);
        assert!(exact > 0.0);
    }

    /// The faces of the box [lo, hi].
    fn cube(lo: Vec3, hi: Vec3) -> Vec<PlanePolygon> {
        let mut faces = Vec::new();
        for a in 0..3 {
            for (sign, w) in [(-1.0, lo[a]), (1.0, hi[a])] {
                let mut n = [0.0; 3];
                n[a] = sign;
                let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                let corner = |x: f64, y: f64| {
                    let mut p = [0.0; 3];
                    p[a] = w;
                    p[b] = x;
                    p[c] = y;
                    p
                };
                faces.push(PlanePolygon {
                    n,
                    d: sign * w,
                    vertices: vec![
                        corner(lo[b], lo[c]),
                        corner(hi[b], lo[c]),
                        corner(hi[b], hi[c]),
                        corner(lo[b], hi[c]),
                    ],
                });
            }
        }
        faces
    }

    /// vol(B ∩ Q) by a midpoint grid (Q given by half-spaces).
    fn grid(c: &Vec3, r: f64, faces: &[PlanePolygon], lo: Vec3, hi: Vec3, k: usize) -> f64 {
        let h: Vec<f64> = (0..3).map(|a| (hi[a] - lo[a]) / k as f64).collect();
        let mut n = 0usize;
        for i in 0..k {
            for j in 0..k {
                for l in 0..k {
                    let x = [
                        lo[0] + (i as f64 + 0.5) * h[0],
                        lo[1] + (j as f64 + 0.5) * h[1],
                        lo[2] + (l as f64 + 0.5) * h[2],
                    ];
                    let d = sub(&x, c);
                    if dot(&d, &d) <= r * r && faces.iter().all(|f| dot(&f.n, &x) <= f.d) {
                        n += 1;
                    }
                }
            }
        }
        n as f64 * h[0] * h[1] * h[2]
    }

    #[test]
    fn ball_in_a_box_inside_and_outside() {
        let (lo, hi) = ([0.0, 0.0, 0.0], [1.0, 0.8, 0.6]);
        let q = cube(lo, hi);
        for (c, r) in [
            ([0.5, 0.4, 0.3], 0.2),
            ([0.5, 0.4, 0.3], 0.45),
            ([1.2, 0.4, 0.3], 0.5),
            ([1.1, 0.9, 0.3], 0.4),
            ([-0.2, -0.1, 0.7], 0.6),
            ([0.0, 0.4, 0.3], 0.3),
        ] {
            let v = ball_in_polyhedron(&c, r, &q);
            let g = grid(&c, r, &q, lo, hi, 200);
            assert!(
                (v - g).abs() <= 2e-3 * g.max(1e-3),
                "{c:?} {r}: {v} vs grid {g}"
            );
        }
    }

    #[test]
    fn clipping_a_box_keeps_the_ball_volume_additive() {
        let (lo, hi) = ([0.0, 0.0, 0.0], [1.0, 0.8, 0.6]);
        let q = cube(lo, hi);
        let m = [0.6f64, 0.3, -0.2];
        let l = norm(&m);
        let m = scale(&m, 1.0 / l);
        for (c, r) in [
            ([0.5, 0.4, 0.3], 0.45),
            ([0.9, 0.1, 0.5], 0.35),
            ([1.3, 0.4, 0.3], 0.6),
        ] {
            let e = dot(&m, &[0.5, 0.4, 0.3]) + 0.05;
            let below = clip(&q, &m, e, 1e-12);
            let above = clip(&q, &scale(&m, -1.0), -e, 1e-12);
            let whole = ball_in_polyhedron(&c, r, &q);
            let parts = ball_in_polyhedron(&c, r, &below) + ball_in_polyhedron(&c, r, &above);
            approx::assert_relative_eq!(parts, whole, max_relative = 1e-12);
        }
    }

    /// The faces of the tetrahedron `p`.
    fn tet(p: [Vec3; 4]) -> Vec<PlanePolygon> {
        (0..4)
            .map(|i| {
                let [a, b, c] = [(i + 1) % 4, (i + 2) % 4, (i + 3) % 4];
                let mut n = cross(&sub(&p[b], &p[a]), &sub(&p[c], &p[a]));
                if dot(&n, &sub(&p[i], &p[a])) > 0.0 {
                    n = scale(&n, -1.0);
                }
                let n = scale(&n, 1.0 / norm(&n));
                PlanePolygon {
                    n,
                    d: dot(&n, &p[a]),
                    vertices: vec![p[a], p[b], p[c]],
                }
            })
            .collect()
    }

    #[test]
    fn ball_at_a_vertex_of_a_tetrahedron_reaching_through_the_opposite_face() {
        // an HCP cell: the sphere at the first vertex reaches through the opposite face, whose
        // triangle holds only part of the cut disc
        let p = [
            [0.5, 0.28867513459481287, 0.40824829046386313],
            [0.5, -0.8660254037844386, -1.224744871391589],
            [-0.5, -1.4433756729740643, 0.40824829046386313],
            [-0.5, 2.02072594216369, 0.40824829046386313],
        ];
        let q = tet(p);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for x in &p {
            for a in 0..3 {
                lo[a] = lo[a].min(x[a]);
                hi[a] = hi[a].max(x[a]);
            }
        }
        let v = ball_in_polyhedron(&p[0], 1.0, &q);
        let g = grid(&p[0], 1.0, &q, lo, hi, 300);
        assert!((v - g).abs() <= 2e-3 * g, "{v} vs grid {g}");
    }
}
