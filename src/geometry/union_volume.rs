//! The exact volume of the spheres inside a cell: the union of the vertex spheres' pieces
//! inside the cell's polyhedron (walls as planes), each lens of an overlapping pair counted
//! once (the exact profile's `network.void_volume = "exact-union"`).
//!
//! The cell is the convex polyhedron P of the exact profile: the tetrahedron of four sphere
//! centres; with walls, conv(sphere centres) + cone(outward wall normals) cut by the wall planes
//! (1 wall: the prism from the sphere triangle to the wall; 2 walls: the wedge from the sphere
//! pair to the corner line; 3 walls: the box from the centre to the corner), the region whose
//! volume `cell_volume` gives.
//!
//! **Two ways, one answer.** By inclusion–exclusion, vol(∪Bᵢ ∩ P) = Σ vol(Bᵢ ∩ P) −
//! Σ vol(Bᵢ ∩ Bⱼ ∩ P) + (triple terms). Bᵢ ∩ P is the sector r³Ω/3 (Ω the solid angle of P at
//! the centre) minus, for each face not through the centre that the sphere reaches through,
//! the part of the ball beyond it seen through the face polygon (closed form:
//! `ball_polyhedron`). Where an overlapping pair's lens is clear of every face not through the
//! edge cᵢcⱼ, Bᵢ ∩ Bⱼ ∩ P is the lens cut by the dihedral wedge of that edge, and since the lens
//! is a solid of revolution about the edge, its volume is vol(lens)·θ/2π (θ the dihedral angle);
//! where a face cuts the lens, it is (Bᵢ ∩ P ∩ Πⱼ) + (Bⱼ ∩ P ∩ Πᵢ), Πⱼ the side of the pair's
//! radical plane towards cⱼ (there Bᵢ lies in Bⱼ), each a ball in a convex polyhedron
//! (`ball_polyhedron`). When no three spheres have a common point, this closed form is the
//! exact answer ([`UnionPath::Closed`]; three pairwise overlapping spheres have no common point
//! when one pair's lens misses the third). Otherwise (three spheres with a common point, a
//! sphere inside another) the volume is integrated over slices ([`UnionPath::Slices`]): the
//! area of the union of discs inside the convex polygon P ∩ {z} is exact (Green's theorem over
//! its boundary, circular arcs and polygon segments), and the slice areas are integrated in z
//! between the heights where the slices change (poles; the polyhedron's vertices; the
//! z-extremes of the sphere–face and sphere–sphere circles; the crossings of edges and spheres;
//! three spheres' common points and a pair's circle crossing a face — each only where it lies
//! on the union's boundary in P). Between two of them the slice area is smooth, up to a
//! (z − z₀)^{3/2} at its ends, which the substitution z = a + (b − a)(3s² − 2s³) flattens; each
//! piece gets 8- and 16-point Gauss–Legendre, and the piece of largest difference is bisected
//! until the differences sum to 1e-13 of the cell's bounding box (a global criterion: a
//! per-piece one, halved at each bisection, never ends where rounding makes the area jump, and
//! the old integration ran for minutes there), or after [`MAX_SLICE_AREAS`] slice areas (the
//! work per cell is bounded).
//!
//! Nothing here knows about networks or Yade; the input is centred on the spheres' mean.

// `!(x > t)` is used on purpose: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::ball_polyhedron::{ball_in_polyhedron, clip, PlanePolygon};
use super::cell_volume::sector_exact;
use super::vec3::{add, cross, dot, norm, scale, sub, Vec3};
use super::CellVertex;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Which way the volume was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnionPath {
    /// Sectors minus wedge-cut lenses (closed form).
    Closed,
    /// Slices integrated in z.
    Slices,
    /// The cell has no volume (flat) or no sphere: 0.
    Empty,
}

/// The volume of the spheres inside a cell and how it was computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnionVolume {
    pub volume: f64,
    pub path: UnionPath,
    /// Overlapping vertex pairs whose lens was subtracted once.
    pub lenses: u8,
    /// In the closed form: the spheres' crossings of faces not through their centres and the
    /// lenses a face cuts (the pieces `ball_polyhedron` computes); 0 on the other paths.
    pub cuts: u8,
}

/// A face of the polyhedron: the half-space n·x ≤ d (n the unit outward normal) and the
/// sphere vertices lying on it (bit i: sphere i of the cell's sphere list).
#[derive(Clone, Copy, Debug)]
struct Face {
    n: Vec3,
    d: f64,
    on: u8,
}

/// The cell polyhedron in local coordinates.
#[derive(Clone, Debug)]
struct Polyhedron {
    faces: Vec<Face>,
    vertices: Vec<Vec3>,
    /// Each face's polygon: indices into `vertices`, in order around it (by construction, so
    /// that a flat cell's faces keep their own corners).
    corners: Vec<Corners>,
}

/// A face's corners: up to four indices into the polyhedron's vertices, and how many.
#[derive(Clone, Copy, Debug)]
struct Corners([usize; 4], usize);

impl Corners {
    fn tri(a: usize, b: usize, c: usize) -> Self {
        Corners([a, b, c, 0], 3)
    }
    fn quad(q: [usize; 4]) -> Self {
        Corners(q, 4)
    }
}

#[derive(Clone, Copy, Debug)]
struct Ball {
    c: Vec3,
    r: f64,
}

fn unit(v: Vec3) -> Option<Vec3> {
    let l = norm(&v);
    (l > 0.0 && l.is_finite()).then(|| scale(&v, 1.0 / l))
}

/// The face through `p` with normal direction `n`, oriented so that `inside` (a direction
/// from `p` into the polyhedron) points inwards.
fn face(p: &Vec3, n: Vec3, inside: &Vec3, on: u8) -> Option<Face> {
    let mut n = unit(n)?;
    if dot(&n, inside) > 0.0 {
        n = scale(&n, -1.0);
    }
    Some(Face {
        n,
        d: dot(&n, p),
        on,
    })
}

fn axis(a: usize) -> Vec3 {
    let mut e = [0.0; 3];
    e[a] = 1.0;
    e
}

/// The polyhedron of a cell (sphere centres already local) and its balls; `None` when it is
/// flat (a zero normal).
fn polyhedron(balls: &[Ball], walls: &[(usize, f64, f64)]) -> Option<Polyhedron> {
    let p: Vec<Vec3> = balls.iter().map(|b| b.c).collect();
    let mut faces = Vec::new();
    let mut corners: Vec<Corners> = Vec::new();
    let mut vertices = p.clone();
    // outward direction towards wall (axis, inward sign, plane): −inward·e
    let towards = |&(a, s, _): &(usize, f64, f64)| scale(&axis(a), -s);
    let wall_face = |&(a, s, w): &(usize, f64, f64)| Face {
        n: scale(&axis(a), -s),
        d: -s * w,
        on: 0,
    };
    let onto = |x: &Vec3, &(a, _, w): &(usize, f64, f64)| {
        let mut y = *x;
        y[a] = w;
        y
    };
    match (p.len(), walls.len()) {
        (4, 0) => {
            for i in 0..4 {
                let [a, b, c] = [(i + 1) % 4, (i + 2) % 4, (i + 3) % 4];
                let n = cross(&sub(&p[b], &p[a]), &sub(&p[c], &p[a]));
                let on = (1 << a) | (1 << b) | (1 << c);
                faces.push(face(&p[a], n, &sub(&p[i], &p[a]), on)?);
                corners.push(Corners::tri(a, b, c));
            }
        }
        (3, 1) => {
            let w = walls[0];
            let e = towards(&w);
            faces.push(wall_face(&w));
            let n = cross(&sub(&p[1], &p[0]), &sub(&p[2], &p[0]));
            if dot(&n, &e).abs() <= 1e-14 * norm(&n) {
                return None;
            }
            faces.push(face(&p[0], n, &e, 0b111)?);
            // vertices: the centres 0, 1, 2, their feet on the wall 3, 4, 5
            corners.push(Corners::tri(3, 4, 5));
            corners.push(Corners::tri(0, 1, 2));
            for i in 0..3 {
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                let n = cross(&sub(&p[j], &p[i]), &e);
                faces.push(face(&p[i], n, &sub(&p[k], &p[i]), (1 << i) | (1 << j))?);
                corners.push(Corners::quad([i, j, j + 3, i + 3]));
            }
            vertices.extend(p.iter().map(|x| onto(x, &w)));
        }
        (2, 2) => {
            let (wa, wb) = (walls[0], walls[1]);
            let (da, db) = (towards(&wa), towards(&wb));
            faces.push(wall_face(&wa));
            faces.push(wall_face(&wb));
            let e = sub(&p[1], &p[0]);
            faces.push(face(&p[0], cross(&e, &da), &db, 0b11)?);
            faces.push(face(&p[0], cross(&e, &db), &da, 0b11)?);
            let end = cross(&da, &db);
            faces.push(face(&p[0], end, &e, 0b01)?);
            faces.push(face(&p[1], end, &scale(&e, -1.0), 0b10)?);
            // vertices: the centres 0, 1; per centre s its feet on wall a (2 + 3s), on wall b
            // (3 + 3s) and on the corner line (4 + 3s)
            let (a, b, ab) = (
                |s: usize| 2 + 3 * s,
                |s: usize| 3 + 3 * s,
                |s: usize| 4 + 3 * s,
            );
            corners.push(Corners::quad([a(0), a(1), ab(1), ab(0)]));
            corners.push(Corners::quad([b(0), b(1), ab(1), ab(0)]));
            corners.push(Corners::quad([0, 1, a(1), a(0)]));
            corners.push(Corners::quad([0, 1, b(1), b(0)]));
            corners.push(Corners::quad([0, a(0), ab(0), b(0)]));
            corners.push(Corners::quad([1, a(1), ab(1), b(1)]));
            for x in &p {
                let (a, b) = (onto(x, &wa), onto(x, &wb));
                vertices.extend([a, b, onto(&a, &wb)]);
            }
        }
        (1, 3) => {
            // vertices: the box's corners, bit k of the index set where the corner is on wall k
            for (k, w) in walls.iter().enumerate() {
                let (u, v) = (1 << ((k + 1) % 3), 1 << ((k + 2) % 3));
                for base in [1 << k, 0] {
                    corners.push(Corners::quad([base, base | u, base | u | v, base | v]));
                }
                faces.push(wall_face(w));
                let n = scale(&towards(w), -1.0);
                faces.push(Face {
                    n,
                    d: dot(&n, &p[0]),
                    on: 0b1,
                });
            }
            let mut box_corners = vec![p[0]];
            for w in walls {
                let next: Vec<Vec3> = box_corners.iter().map(|x| onto(x, w)).collect();
                box_corners.extend(next);
            }
            vertices = box_corners;
        }
        _ => return None,
    }
    Some(Polyhedron {
        faces,
        vertices,
        corners,
    })
}

/// The exact volume of the union of the vertex spheres' pieces inside the cell `v` (walls as
/// planes), and how it was computed. The cell's own volume (`cell_volume`) bounds it.
pub fn union_volume(v: &[CellVertex; 4]) -> UnionVolume {
    let (balls, walls, origin) = local(v);
    let empty = UnionVolume {
        volume: 0.0,
        path: UnionPath::Empty,
        lenses: 0,
        cuts: 0,
    };
    if balls.is_empty() {
        return empty;
    }
    let Some(poly) = polyhedron(&balls, &walls) else {
        return empty;
    };
    if let Some(closed) = closed_form(&balls, &poly) {
        // Each sphere's piece: the sector exactly as the sectors formula computes it, or the
        // ball in the polyhedron where a face cuts it; minus the lenses.
        let local_cell = v.map(|x| match x {
            CellVertex::Sphere { center, radius } => CellVertex::Sphere {
                center: sub(&center, &origin),
                radius,
            },
            w => w,
        });
        let mut spheres = 0.0;
        let mut k = 0;
        for (i, x) in local_cell.iter().enumerate() {
            if x.is_wall() {
                continue;
            }
            spheres += closed.pieces[k].unwrap_or_else(|| sector_exact(&local_cell, i));
            k += 1;
        }
        return UnionVolume {
            volume: spheres - closed.lenses_volume,
            path: UnionPath::Closed,
            lenses: closed.lenses,
            cuts: closed.cuts,
        };
    }
    let lenses = overlapping_pairs(&balls);
    UnionVolume {
        volume: slice_volume(&balls, &poly),
        path: UnionPath::Slices,
        lenses,
        cuts: 0,
    }
}

/// The same volume always by slices (tests compare the two ways).
pub fn union_volume_by_slices(v: &[CellVertex; 4]) -> f64 {
    let (balls, walls, _) = local(v);
    match polyhedron(&balls, &walls) {
        Some(poly) if !balls.is_empty() => slice_volume(&balls, &poly),
        _ => 0.0,
    }
}

/// The same volume by slices to `rel_tol` of the cell's bounding box in at most `budget` slice
/// areas (tests compare the default against a tighter integration).
pub fn union_volume_by_slices_to(v: &[CellVertex; 4], rel_tol: f64, budget: usize) -> f64 {
    let (balls, walls, _) = local(v);
    match polyhedron(&balls, &walls) {
        Some(poly) if !balls.is_empty() => slice_volume_to(&balls, &poly, rel_tol, budget),
        _ => 0.0,
    }
}

/// Balls centred on their mean, walls (axis, inward sign, plane) in the same frame, the origin.
fn local(v: &[CellVertex; 4]) -> (Vec<Ball>, Vec<(usize, f64, f64)>, Vec3) {
    let mut balls = Vec::new();
    let mut walls = Vec::new();
    let mut origin = [0.0; 3];
    let mut k = 0.0;
    for x in v {
        if let CellVertex::Sphere { center, .. } = x {
            origin = add(&origin, center);
            k += 1.0;
        }
    }
    if k > 0.0 {
        origin = scale(&origin, 1.0 / k);
    }
    for x in v {
        match x {
            CellVertex::Sphere { center, radius } => balls.push(Ball {
                c: sub(center, &origin),
                r: *radius,
            }),
            CellVertex::Wall(w) => walls.push((w.axis, w.inward, w.plane - origin[w.axis])),
        }
    }
    (balls, walls, origin)
}

fn overlapping_pairs(balls: &[Ball]) -> u8 {
    let mut n = 0;
    for i in 0..balls.len() {
        for j in i + 1..balls.len() {
            if norm(&sub(&balls[i].c, &balls[j].c)) < balls[i].r + balls[j].r {
                n += 1;
            }
        }
    }
    n
}

/// Relative slack on "a sphere is clear of a face": a sphere tangent to a wall (the box is the
/// spheres' extents) must not leave the closed form for a crossing of a few ulps.
const CLEAR: f64 = 1e-9;

/// The closed form's terms.
struct Closed {
    /// The piece in the cell of each sphere a face not through its centre cuts (`None`: the
    /// sphere is clear of them, its piece is its sector).
    pieces: [Option<f64>; 4],
    /// Σ over the overlapping pairs of their lens's volume in the cell.
    lenses_volume: f64,
    lenses: u8,
    /// Cut spheres and cut lenses.
    cuts: u8,
}

/// The closed form's terms when it holds; `None` when it does not (the volume must be
/// integrated).
fn closed_form(balls: &[Ball], poly: &Polyhedron) -> Option<Closed> {
    let n = balls.len();
    let mut pieces = [None; 4];
    let mut total = 0.0;
    let mut cuts = 0;
    let mut polygons = None;
    for (i, b) in balls.iter().enumerate() {
        let reaches = poly
            .faces
            .iter()
            .any(|f| f.on & (1 << i) == 0 && f.d - dot(&f.n, &b.c) < b.r * (1.0 - CLEAR));
        if reaches {
            // the sphere reaches through a face: its piece is the ball in the polyhedron
            // (`ball_polyhedron`; the faces through its centre have no pyramid)
            let faces: &Vec<PlanePolygon> = polygons.get_or_insert_with(|| face_polygons(poly));
            pieces[i] = Some(ball_in_polyhedron(&b.c, b.r, faces));
            cuts += 1;
        }
    }
    // the lens of each overlapping pair lies in the ball (m, reach)
    let mut lens_ball = [[None::<(Vec3, f64)>; 4]; 4];
    let mut overlap = [[false; 4]; 4];
    let mut lenses = 0;
    for i in 0..n {
        for j in i + 1..n {
            let (bi, bj) = (balls[i], balls[j]);
            let axis = sub(&bj.c, &bi.c);
            let d = norm(&axis);
            if !(d < bi.r + bj.r) {
                continue;
            }
            if d <= (bi.r - bj.r).abs() {
                return None;
            }
            overlap[i][j] = true;
            overlap[j][i] = true;
            let both = (1u8 << i) | (1 << j);
            let mut through = poly.faces.iter().filter(|f| f.on & both == both);
            let (Some(n1), Some(n2), None) = (through.next(), through.next(), through.next())
            else {
                return None;
            };
            let edge = [n1, n2];
            // the lens: its circle at x1 from cᵢ along the axis, radius a; cap heights
            let x1 = (d * d + bi.r * bi.r - bj.r * bj.r) / (2.0 * d);
            let a = (bi.r * bi.r - x1 * x1).max(0.0).sqrt();
            let reach = a.max(bi.r - x1).max(bj.r - (d - x1));
            let m = add(&bi.c, &scale(&axis, x1 / d));
            // the lens's support along a face normal: a ball's pole when the other ball holds
            // it, else the edge of the circle
            let support = |n: &Vec3| {
                let pole_i = add(&bi.c, &scale(n, bi.r));
                let pole_j = add(&bj.c, &scale(n, bj.r));
                if norm(&sub(&pole_i, &bj.c)) <= bj.r {
                    dot(n, &pole_i)
                } else if norm(&sub(&pole_j, &bi.c)) <= bi.r {
                    dot(n, &pole_j)
                } else {
                    let c = dot(n, &axis) / d;
                    dot(n, &m) + a * (1.0 - c * c).max(0.0).sqrt()
                }
            };
            lens_ball[i][j] = Some((m, reach));
            lenses += 1;
            let cut = poly
                .faces
                .iter()
                .any(|f| f.on & both != both && !(support(&f.n) <= f.d));
            if !cut {
                let (n1, n2) = (edge[0].n, edge[1].n);
                let theta = PI - norm(&cross(&n1, &n2)).atan2(dot(&n1, &n2));
                total += lens_volume(bi.r, bj.r, d) * theta / (2.0 * PI);
                continue;
            }
            // a face cuts the lens: its two halves on either side of the radical plane, each
            // a ball inside the cell clipped by that plane
            let faces: &Vec<PlanePolygon> = polygons.get_or_insert_with(|| face_polygons(poly));
            let e = scale(&axis, 1.0 / d);
            let at = dot(&e, &m);
            let tol = 1e-10 * poly.vertices.iter().map(norm).fold(0.0, f64::max);
            let towards_j = clip(faces, &scale(&e, -1.0), -at, tol);
            let towards_i = clip(faces, &e, at, tol);
            total += ball_in_polyhedron(&bi.c, bi.r, &towards_j)
                + ball_in_polyhedron(&bj.c, bj.r, &towards_i);
            cuts += 1;
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                if overlap[i][j] && overlap[j][k] && overlap[i][k] {
                    // the three balls meet only if each lens meets the third ball
                    let misses = |(a, b, c): (usize, usize, usize)| {
                        lens_ball[a][b].is_some_and(|(m, reach)| {
                            norm(&sub(&m, &balls[c].c)) >= reach + balls[c].r
                        })
                    };
                    if !(misses((i, j, k)) || misses((i, k, j)) || misses((j, k, i))) {
                        return None;
                    }
                }
            }
        }
    }
    Some(Closed {
        pieces,
        lenses_volume: total,
        lenses,
        cuts,
    })
}

/// The faces of `poly` as polygons (for the closed form's cut pieces).
fn face_polygons(poly: &Polyhedron) -> Vec<PlanePolygon> {
    poly.faces
        .iter()
        .zip(&poly.corners)
        .map(|(f, c)| PlanePolygon {
            n: f.n,
            d: f.d,
            vertices: c.0[..c.1].iter().map(|&k| poly.vertices[k]).collect(),
        })
        .collect()
}

/// Volume of the intersection of two balls at distance `d` (|r1 − r2| < d < r1 + r2).
pub fn lens_volume(r1: f64, r2: f64, d: f64) -> f64 {
    let h = r1 + r2 - d;
    PI * h * h * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) * (r1 - r2)) / (12.0 * d)
}

// ---------------------------------------------------------------------------------------
// Slices

/// ∫ area((∪ discs) ∩ (P ∩ {z})) dz, to 1e-13 of the bounding box in at most
/// [`MAX_SLICE_AREAS`] slice areas.
fn slice_volume(balls: &[Ball], poly: &Polyhedron) -> f64 {
    slice_volume_to(balls, poly, 1e-13, MAX_SLICE_AREAS)
}

/// ∫ area((∪ discs) ∩ (P ∩ {z})) dz to `rel_tol` of the cell's bounding box, in at most
/// `budget` slice areas.
fn slice_volume_to(balls: &[Ball], poly: &Polyhedron, rel_tol: f64, budget: usize) -> f64 {
    // drop exact duplicates (their boundaries would coincide)
    let mut uniq: Vec<Ball> = Vec::new();
    for b in balls {
        if !uniq.iter().any(|u| u.c == b.c && u.r == b.r) && b.r > 0.0 {
            uniq.push(*b);
        }
    }
    let balls = &uniq;
    if balls.is_empty() {
        return 0.0;
    }
    let zmin = poly
        .vertices
        .iter()
        .map(|v| v[2])
        .fold(f64::INFINITY, f64::min)
        .max(
            balls
                .iter()
                .map(|b| b.c[2] - b.r)
                .fold(f64::INFINITY, f64::min),
        );
    let zmax = poly
        .vertices
        .iter()
        .map(|v| v[2])
        .fold(f64::NEG_INFINITY, f64::max)
        .min(
            balls
                .iter()
                .map(|b| b.c[2] + b.r)
                .fold(f64::NEG_INFINITY, f64::max),
        );
    if !(zmax > zmin) {
        return 0.0;
    }
    let mut cuts = breakpoints(balls, poly);
    cuts.push(zmin);
    cuts.push(zmax);
    cuts.retain(|z| z.is_finite() && *z >= zmin && *z <= zmax);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let (mut xlo, mut xhi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in &poly.vertices {
        xlo = f64::min(xlo, v[0]);
        xhi = f64::max(xhi, v[0]);
        ylo = f64::min(ylo, v[1]);
        yhi = f64::max(yhi, v[1]);
    }
    let pad = 0.01 * (xhi - xlo + yhi - ylo) + f64::MIN_POSITIVE;
    let square = [
        [xlo - pad, ylo - pad],
        [xhi + pad, ylo - pad],
        [xhi + pad, yhi + pad],
        [xlo - pad, yhi + pad],
    ];
    let area = |z: f64| slice_area(balls, poly, &square, z);
    let scale3 = (xhi - xlo) * (yhi - ylo) * (zmax - zmin);
    integrate_pieces(&area, &cuts, rel_tol * scale3, zmax - zmin, budget)
}

/// At most this many slice areas per cell: the integration always ends (a safety bound; the
/// n1000 cells that need slices take ~2000 on average).
pub const MAX_SLICE_AREAS: usize = 20_000;

/// One piece [a, b] of the z range: its integral by 16-point Gauss–Legendre and the difference
/// from 8 points (the error estimate; 0 below the rounding of the slice areas).
#[derive(Clone, Copy, Debug)]
struct Piece {
    a: f64,
    b: f64,
    value: f64,
    err: f64,
}

/// ∫ f over [a, b] with z = a + (b − a)·(3s² − 2s³): the substitution flattens the
/// square-root behaviour of the slice area at a breakpoint (a circle tangent to an edge or to
/// another circle, where the area goes as (z − z₀)^{3/2}) into a smooth integrand, so the
/// Gauss rules converge fast on every piece between breakpoints.
fn piece(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> Piece {
    let (g8, g16) = rules();
    let l = b - a;
    let mut peak = 0.0f64;
    let mut q = |rule: &[(f64, f64)]| {
        rule.iter()
            .map(|(x, w)| {
                let s = 0.5 * (1.0 + x);
                let z = a + l * s * s * (3.0 - 2.0 * s);
                let y = f(z);
                peak = peak.max(y.abs());
                0.5 * w * y * 6.0 * s * (1.0 - s)
            })
            .sum::<f64>()
            * l
    };
    let (lo, hi) = (q(g8), q(g16));
    // down to the rounding of the slice areas (their terms are ~L², summed)
    let noise = 1e-13 * peak * l;
    // the 8-point rule's error, a bound on the 16-point one's (a sharper guess, as the 3/2
    // power of adaptive quadrature, missed by 1e-10 of the cell on n1000)
    let e8 = (hi - lo).abs();
    let err = e8;
    Piece {
        a,
        b,
        value: hi,
        err: if err <= noise { 0.0 } else { err },
    }
}

/// ∫ f over the pieces between consecutive `cuts`, bisecting the piece of largest error
/// estimate until the estimates sum to `tol` (a global criterion: a jump of the slice area at a
/// point costs a few bisections, not a number that doubles at each level) or the budget of
/// [`MAX_SLICE_AREAS`] evaluations is spent.
fn integrate_pieces(
    f: &dyn Fn(f64) -> f64,
    cuts: &[f64],
    tol: f64,
    height: f64,
    budget: usize,
) -> f64 {
    let per_piece = 24;
    let mut pieces: Vec<Piece> = cuts
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| piece(f, w[0], w[1]))
        .collect();
    let mut evals = per_piece * pieces.len();
    let min_width = 1e-15 * height;
    while evals + 2 * per_piece <= budget.max(per_piece * pieces.len()) {
        let total: f64 = pieces.iter().map(|p| p.err).sum();
        if !(total > tol) {
            break;
        }
        let (k, _) =
            pieces.iter().enumerate().fold(
                (0, -1.0),
                |(k, e), (i, p)| if p.err > e { (i, p.err) } else { (k, e) },
            );
        let p = pieces[k];
        let mid = 0.5 * (p.a + p.b);
        if !(p.b - p.a > min_width && mid > p.a && mid < p.b) {
            pieces[k].err = 0.0;
            continue;
        }
        pieces[k] = piece(f, p.a, mid);
        pieces.push(piece(f, mid, p.b));
        evals += 2 * per_piece;
    }
    pieces.iter().map(|p| p.value).sum()
}

/// Heights where the slices change topology: the z of every event point that lies in P (with
/// a slack) and on the union's boundary (in no other ball, with a slack): poles; vertices of P
/// inside a ball; the z-extremes of the sphere–face circles (a slice circle tangent to an edge of
/// the slice polygon) and of the sphere–sphere circles (two slice circles tangent); a sphere
/// crossing an edge of P (a slice circle through a polygon vertex); three spheres' common points
/// and two spheres' circle crossing a face (three slice curves through one point). Between two
/// consecutive heights the slice area is smooth.
fn breakpoints(balls: &[Ball], poly: &Polyhedron) -> Vec<f64> {
    let mut size = 0.0f64;
    for v in &poly.vertices {
        size = size.max(norm(v));
    }
    for b in balls {
        size = size.max(norm(&b.c) + b.r);
    }
    let slack = 1e-7 * size;
    let in_poly = |x: &Vec3| poly.faces.iter().all(|f| dot(&f.n, x) - f.d <= slack);
    // in none of the balls but `skip` (a bit mask), by more than the slack
    let free = |x: &Vec3, skip: u32| {
        balls
            .iter()
            .enumerate()
            .all(|(k, b)| skip & (1 << k) != 0 || norm(&sub(x, &b.c)) >= b.r - slack)
    };
    let mut z: Vec<f64> = Vec::new();
    let event = |x: Vec3, skip: u32, z: &mut Vec<f64>| {
        if x.iter().all(|c| c.is_finite()) && in_poly(&x) && free(&x, skip) {
            z.push(x[2]);
        }
    };
    for v in &poly.vertices {
        if balls.iter().any(|b| norm(&sub(v, &b.c)) <= b.r + slack) {
            z.push(v[2]);
        }
    }
    // the z-extremes of the circle (centre m, radius a, axis n)
    let extremes = |m: &Vec3, a: f64, n: &Vec3| {
        let t = sub(&[0.0, 0.0, 1.0], &scale(n, n[2]));
        let l = norm(&t);
        if l > 1e-12 {
            let t = scale(&t, a / l);
            vec![add(m, &t), sub(m, &t)]
        } else {
            // a horizontal circle: its whole rim is at one height
            vec![add(m, &[a, 0.0, 0.0])]
        }
    };
    for (i, b) in balls.iter().enumerate() {
        let me = 1u32 << i;
        event(add(&b.c, &[0.0, 0.0, b.r]), me, &mut z);
        event(sub(&b.c, &[0.0, 0.0, b.r]), me, &mut z);
        for f in &poly.faces {
            let h = dot(&f.n, &b.c) - f.d;
            if h.abs() < b.r {
                let m = sub(&b.c, &scale(&f.n, h));
                for x in extremes(&m, (b.r * b.r - h * h).sqrt(), &f.n) {
                    event(x, me, &mut z);
                }
            }
        }
        for (j, bj) in balls.iter().enumerate().skip(i + 1) {
            let ax = sub(&bj.c, &b.c);
            let d = norm(&ax);
            if d < b.r + bj.r && d > (b.r - bj.r).abs() {
                let x1 = (d * d + b.r * b.r - bj.r * bj.r) / (2.0 * d);
                let u = scale(&ax, 1.0 / d);
                let m = add(&b.c, &scale(&u, x1));
                let a = (b.r * b.r - x1 * x1).max(0.0).sqrt();
                let both = me | (1 << j);
                for x in extremes(&m, a, &u) {
                    event(x, both, &mut z);
                }
                // the circle through a face: sphere i, and the planes 2(cj − ci)·y = …, n·y = …
                let bi = 0.5 * (d * d - bj.r * bj.r + b.r * b.r);
                for f in &poly.faces {
                    for x in sphere_two_planes(b, &ax, bi, &f.n, f.d - dot(&f.n, &b.c)) {
                        event(x, both, &mut z);
                    }
                }
                for (k, bk) in balls.iter().enumerate().skip(j + 1) {
                    let v = sub(&bk.c, &b.c);
                    let bk_rhs = 0.5 * (dot(&v, &v) - bk.r * bk.r + b.r * b.r);
                    for x in sphere_two_planes(b, &ax, bi, &v, bk_rhs) {
                        event(x, both | (1 << k), &mut z);
                    }
                }
            }
        }
    }
    // edges: vertex pairs sharing two faces
    let on_face =
        |v: &Vec3, f: &Face| (dot(&f.n, v) - f.d).abs() <= 1e-12 * (1.0 + f.d.abs() + norm(v));
    for (i, p) in poly.vertices.iter().enumerate() {
        for q in &poly.vertices[i + 1..] {
            let shared = poly
                .faces
                .iter()
                .filter(|f| on_face(p, f) && on_face(q, f))
                .count();
            if shared < 2 {
                continue;
            }
            let e = sub(q, p);
            let aa = dot(&e, &e);
            if aa == 0.0 {
                continue;
            }
            for (k, b) in balls.iter().enumerate() {
                let w = sub(p, &b.c);
                let bb = dot(&w, &e);
                let cc = dot(&w, &w) - b.r * b.r;
                let disc = bb * bb - aa * cc;
                if disc > 0.0 {
                    let s = disc.sqrt();
                    for t in [(-bb - s) / aa, (-bb + s) / aa] {
                        if (0.0..=1.0).contains(&t) {
                            event(add(p, &scale(&e, t)), 1 << k, &mut z);
                        }
                    }
                }
            }
        }
    }
    z
}

/// The points y of sphere `b` with u·(y − c) = bu and v·(y − c) = bv (two planes), c its centre.
fn sphere_two_planes(b: &Ball, u: &Vec3, bu: f64, v: &Vec3, bv: f64) -> Vec<Vec3> {
    let (uu, uv, vv) = (dot(u, u), dot(u, v), dot(v, v));
    let det = uu * vv - uv * uv;
    let w = cross(u, v);
    let ww = dot(&w, &w);
    if !(det > 1e-12 * uu * vv) || !(ww > 0.0) {
        return Vec::new();
    }
    let alpha = (bu * vv - bv * uv) / det;
    let beta = (bv * uu - bu * uv) / det;
    let y0 = add(&scale(u, alpha), &scale(v, beta));
    let g2 = (b.r * b.r - dot(&y0, &y0)) / ww;
    if !(g2 >= 0.0) {
        return Vec::new();
    }
    let g = g2.sqrt();
    vec![
        add(&b.c, &add(&y0, &scale(&w, g))),
        add(&b.c, &sub(&y0, &scale(&w, g))),
    ]
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n, to machine precision).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// Nodes and weights of a quadrature rule.
type Rule = Vec<(f64, f64)>;

fn rules() -> &'static (Rule, Rule) {
    static RULES: OnceLock<(Rule, Rule)> = OnceLock::new();
    RULES.get_or_init(|| (gauss_legendre(8), gauss_legendre(16)))
}

type P2 = [f64; 2];

/// The convex polygon P ∩ {z}, counter-clockwise (empty when the slice misses P).
fn slice_polygon(poly: &Polyhedron, square: &[P2; 4], z: f64) -> Vec<P2> {
    let mut pts: Vec<P2> = square.to_vec();
    for f in &poly.faces {
        // n_x x + n_y y ≤ d − n_z z
        let (a, b, c) = (f.n[0], f.n[1], f.d - f.n[2] * z);
        if a == 0.0 && b == 0.0 {
            if c < 0.0 {
                return Vec::new();
            }
            continue;
        }
        let val = |p: &P2| c - (a * p[0] + b * p[1]);
        let mut next = Vec::with_capacity(pts.len() + 1);
        for k in 0..pts.len() {
            let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
            let (vp, vq) = (val(&p), val(&q));
            if vp >= 0.0 {
                next.push(p);
            }
            if (vp >= 0.0) != (vq >= 0.0) {
                let t = vp / (vp - vq);
                next.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        pts = next;
        if pts.len() < 3 {
            return Vec::new();
        }
    }
    pts
}

fn slice_area(balls: &[Ball], poly: &Polyhedron, square: &[P2; 4], z: f64) -> f64 {
    let q = slice_polygon(poly, square, z);
    if q.len() < 3 {
        return 0.0;
    }
    let discs: Vec<(P2, f64)> = balls
        .iter()
        .filter_map(|b| {
            let dz = z - b.c[2];
            let rho2 = (b.r - dz) * (b.r + dz);
            (rho2 > 0.0).then(|| ([b.c[0], b.c[1]], rho2.sqrt()))
        })
        .collect();
    if discs.is_empty() {
        return 0.0;
    }
    union_discs_in_polygon(&discs, &q)
}

/// Area of (∪ discs) ∩ Q, Q convex and counter-clockwise, by Green's theorem over the
/// boundary: arcs of each circle inside Q and outside the other discs, pieces of Q's edges
/// inside some disc, each contributing ½∮(x dy − y dx) (about Q's first vertex).
pub fn union_discs_in_polygon(discs: &[(P2, f64)], q: &[P2]) -> f64 {
    let o = q[0];
    let q: Vec<P2> = q.iter().map(|p| [p[0] - o[0], p[1] - o[1]]).collect();
    let discs: Vec<(P2, f64)> = discs
        .iter()
        .map(|(c, r)| ([c[0] - o[0], c[1] - o[1]], *r))
        .collect();
    let nq = q.len();
    let in_disc = |p: &P2, (c, r): &(P2, f64)| {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        dx * dx + dy * dy < r * r
    };
    // |a − b| as angles, in [0, π]
    let apart = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(2.0 * PI);
        d.min(2.0 * PI - d)
    };
    let mut total = 0.0;
    // arcs
    for (i, &(c, r)) in discs.iter().enumerate() {
        let mut angles: Vec<f64> = Vec::new();
        // The circle's parts outside Q or inside another disc, as angular intervals (centre,
        // half-width): an arc is dropped when its midpoint direction lies in one. Near a
        // tangency this is well conditioned where testing the midpoint point is not (it lies
        // within rounding of the line or circle, and its arc must be dropped exactly when the
        // edge chord or the other disc's arc closing the boundary is kept).
        let mut away: Vec<(f64, f64)> = Vec::new();
        let mut others: Vec<usize> = Vec::new();
        for (j, &(cj, rj)) in discs.iter().enumerate() {
            if j == i {
                continue;
            }
            let (dx, dy) = (cj[0] - c[0], cj[1] - c[1]);
            let d = dx.hypot(dy);
            if d < r + rj && d > (r - rj).abs() && d > 0.0 {
                let x = (d * d + r * r - rj * rj) / (2.0 * d);
                let h = (r * r - x * x).max(0.0).sqrt();
                let base = dy.atan2(dx);
                let t = h.atan2(x);
                angles.push(base - t);
                angles.push(base + t);
                away.push((base, t));
            } else {
                others.push(j);
            }
        }
        for k in 0..nq {
            let (a, b) = (q[k], q[(k + 1) % nq]);
            for s in segment_circle(&a, &b, &c, r) {
                let p = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
                angles.push((p[1] - c[1]).atan2(p[0] - c[0]));
            }
            // Q is on the left of a→b: the centre's distance inside that line
            let e = [b[0] - a[0], b[1] - a[1]];
            let l = e[0].hypot(e[1]);
            if l > 0.0 {
                let h = (e[0] * (c[1] - a[1]) - e[1] * (c[0] - a[0])) / l;
                if h < r {
                    let half = if h <= -r { PI + 1.0 } else { (h / r).acos() };
                    // the outward normal (e_y, −e_x)
                    away.push(((-e[0]).atan2(e[1]), half));
                }
            }
        }
        let tau = 2.0 * PI;
        let mut angles: Vec<f64> = angles.into_iter().map(|t| t.rem_euclid(tau)).collect();
        angles.sort_by(f64::total_cmp);
        if angles.is_empty() {
            angles.push(0.0);
        }
        for k in 0..angles.len() {
            let t1 = angles[k];
            let t2 = if k + 1 < angles.len() {
                angles[k + 1]
            } else {
                angles[0] + tau
            };
            if !(t2 > t1) {
                continue;
            }
            let tm = 0.5 * (t1 + t2);
            let pm = [c[0] + r * tm.cos(), c[1] + r * tm.sin()];
            if away.iter().any(|&(m, w)| apart(tm, m) < w)
                || others.iter().any(|&j| in_disc(&pm, &discs[j]))
            {
                continue;
            }
            total += 0.5
                * (r * r * (t2 - t1) + c[0] * r * (t2.sin() - t1.sin())
                    - c[1] * r * (t2.cos() - t1.cos()));
        }
    }
    // polygon edges: a piece is in the union when it lies between the two crossings of some
    // circle with the edge's line (the same roots that end the arcs above, so that a circle
    // nearly tangent to an edge closes its boundary the same way on the arc and on the edge)
    for k in 0..nq {
        let (a, b) = (q[k], q[(k + 1) % nq]);
        let mut s: Vec<f64> = vec![0.0, 1.0];
        let mut spans: Vec<(f64, f64)> = Vec::new();
        for &(c, r) in &discs {
            if let Some((t1, t2)) = line_circle(&a, &b, &c, r) {
                spans.push((t1, t2));
                s.extend([t1, t2].into_iter().filter(|t| *t > 0.0 && *t < 1.0));
            }
        }
        if spans.is_empty() {
            continue;
        }
        s.sort_by(f64::total_cmp);
        for w in s.windows(2) {
            if !(w[1] > w[0]) {
                continue;
            }
            let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let m = 0.5 * (w[0] + w[1]);
            if spans.iter().any(|&(t1, t2)| t1 <= m && m <= t2) {
                let (p1, p2) = (at(w[0]), at(w[1]));
                total += 0.5 * (p1[0] * p2[1] - p2[0] * p1[1]);
            }
        }
    }
    total
}

/// The parameters t1 ≤ t2 where the line a + t(b − a) crosses the circle (c, r), if it does.
fn line_circle(a: &P2, b: &P2, c: &P2, r: f64) -> Option<(f64, f64)> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let w = [a[0] - c[0], a[1] - c[1]];
    let aa = e[0] * e[0] + e[1] * e[1];
    if aa == 0.0 {
        return None;
    }
    let bb = w[0] * e[0] + w[1] * e[1];
    let cc = w[0] * w[0] + w[1] * w[1] - r * r;
    let disc = bb * bb - aa * cc;
    if !(disc > 0.0) {
        return None;
    }
    let sq = disc.sqrt();
    // cancellation-free roots
    let qq = -(bb + bb.signum() * sq);
    if qq == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t1, t2) = (qq / aa, cc / qq);
    Some((t1.min(t2), t1.max(t2)))
}

/// Parameters s where the segment a→b crosses the circle (c, r), with a slack of 1e-9 at the
/// ends: a circle through a vertex of the polygon (within rounding) must leave the polygon
/// there on one edge or the other, even both (the arc between two equal angles is empty).
fn segment_circle(a: &P2, b: &P2, c: &P2, r: f64) -> Vec<f64> {
    const END: f64 = 1e-9;
    match line_circle(a, b, c, r) {
        Some((t1, t2)) => [t1, t2]
            .into_iter()
            .filter(|t| *t > -END && *t < 1.0 + END)
            .collect(),
        None => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn disc_in_polygon_areas() {
        let sq = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]];
        // a disc inside
        assert_relative_eq!(
            union_discs_in_polygon(&[([0.0, 0.0], 1.0)], &sq),
            PI,
            max_relative = 1e-15
        );
        // half a disc: centre on an edge
        let half = [[0.0, -2.0], [2.0, -2.0], [2.0, 2.0], [0.0, 2.0]];
        assert_relative_eq!(
            union_discs_in_polygon(&[([0.0, 0.0], 1.0)], &half),
            PI / 2.0,
            max_relative = 1e-15
        );
        // a disc covering the polygon
        assert_relative_eq!(
            union_discs_in_polygon(&[([0.0, 0.0], 10.0)], &sq),
            16.0,
            max_relative = 1e-15
        );
        // two overlapping unit discs at distance 1: 2π − lens, lens = 2π/3 − √3/2
        let lens = 2.0 * PI / 3.0 - 3f64.sqrt() / 2.0;
        assert_relative_eq!(
            union_discs_in_polygon(&[([-0.5, 0.0], 1.0), ([0.5, 0.0], 1.0)], &sq),
            2.0 * PI - lens,
            max_relative = 1e-14
        );
    }

    #[test]
    fn disc_through_a_polygon_vertex_closes_its_boundary() {
        // a quarter disc: centred at a corner of the unit square, tangent to the far edges at
        // the opposite corners, within rounding either way (the n1000 × 1.1 wall cell whose
        // slice area jumped by 0.3 between neighbouring z, so the integration never ended)
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        for dx in [-1e-9, -1e-16, 0.0, 1e-16, 1e-9] {
            for dr in [-2e-16, 0.0, 2e-16] {
                let c = [dx, 0.5 * dx];
                let a = union_discs_in_polygon(&[(c, 1.0 + dr)], &sq);
                assert!((a - PI / 4.0).abs() < 1e-8, "dx {dx} dr {dr}: {a}");
            }
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        for n in [8, 16] {
            let r = gauss_legendre(n);
            let s: f64 = r.iter().map(|(x, w)| w * x.powi(2 * n as i32 - 2)).sum();
            assert_relative_eq!(s, 2.0 / (2 * n - 1) as f64, max_relative = 1e-14);
        }
    }

    #[test]
    fn lens_of_equal_spheres() {
        // two unit spheres at distance 1: 5π/12
        assert_relative_eq!(
            lens_volume(1.0, 1.0, 1.0),
            5.0 * PI / 12.0,
            max_relative = 1e-15
        );
    }
}
