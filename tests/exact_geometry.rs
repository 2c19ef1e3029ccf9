//! The exact profile's geometry where the sectors stencil breaks (issue 13): the void volume as
//! the cell minus the exact union of its spheres' pieces, verified against an independent
//! Monte-Carlo estimate; translation invariance; the yade profile's precision warning; no
//! negative void volume on wide radius ratios, overlaps and lattices, numbering-independent.

#![allow(clippy::needless_range_loop)]

#[path = "common/pore_sets.rs"]
mod pore_sets;
use std::time::Instant;
use twophase::geometry::cell_volume::{cell_volume, solid_volume_exact};
use twophase::geometry::union_volume::{
    union_volume, union_volume_by_slices, union_volume_by_slices_to, UnionPath,
};
use twophase::geometry::CellVertex;
use twophase::packing::Aabb;
use twophase::profile::WallVolumeConstants;
use twophase::walls::WallSpheres;

/// A small deterministic generator (splitmix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn sphere(c: [f64; 3], r: f64) -> CellVertex {
    CellVertex::Sphere {
        center: c,
        radius: r,
    }
}

fn unit_walls() -> WallSpheres {
    WallSpheres::yade(&Aabb {
        min: [0.0; 3],
        max: [4.0; 3],
    })
}

/// Is `p` in the cell polyhedron (tetrahedron, or the wall cell's region down to its walls)?
fn in_cell(v: &[CellVertex; 4], p: &[f64; 3]) -> bool {
    let pts: Vec<[f64; 3]> = v
        .iter()
        .filter(|x| !x.is_wall())
        .map(|x| x.point())
        .collect();
    let walls: Vec<_> = v
        .iter()
        .filter_map(|x| match x {
            CellVertex::Wall(w) => Some(*w),
            _ => None,
        })
        .collect();
    // inside the box side of every wall
    if walls.iter().any(|w| w.inward * (p[w.axis] - w.plane) < 0.0) {
        return false;
    }
    // project p along the wall axes onto the span of the sphere centres: p = Σλ c + Σ t·(toward wall)
    // solve for barycentric λ with the wall axes' coordinates dropped
    let free: Vec<usize> = (0..3)
        .filter(|a| walls.iter().all(|w| w.axis != *a))
        .collect();
    let k = pts.len();
    // λ over k points with Σλ = 1 and the free coordinates matching: (free.len() + 1) × k system
    let mut m = vec![vec![0.0; k + 1]; free.len() + 1];
    for (row, &a) in free.iter().enumerate() {
        for j in 0..k {
            m[row][j] = pts[j][a];
        }
        m[row][k] = p[a];
    }
    for j in 0..k {
        m[free.len()][j] = 1.0;
    }
    m[free.len()][k] = 1.0;
    let lambda = solve(m, k);
    let Some(lambda) = lambda else { return false };
    if lambda.iter().any(|&l| l < 0.0) {
        return false;
    }
    // the wall axes: p must lie between the combined point and the wall
    for w in &walls {
        let q: f64 = (0..k).map(|j| lambda[j] * pts[j][w.axis]).sum();
        // toward the wall means −inward
        if w.inward * (q - p[w.axis]) < 0.0 {
            return false;
        }
    }
    true
}

fn solve(mut m: Vec<Vec<f64>>, k: usize) -> Option<Vec<f64>> {
    let n = m.len();
    if n != k {
        return None;
    }
    for c in 0..n {
        let piv = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[piv][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, piv);
        for r in 0..n {
            if r != c {
                let f = m[r][c] / m[c][c];
                for j in c..=n {
                    m[r][j] -= f * m[c][j];
                }
            }
        }
    }
    Some((0..n).map(|i| m[i][n] / m[i][i]).collect())
}

/// Monte-Carlo estimate of the spheres' union inside the cell, with its standard error.
fn monte_carlo(v: &[CellVertex; 4], samples: usize, rng: &mut Rng) -> (f64, f64) {
    let spheres: Vec<([f64; 3], f64)> = v
        .iter()
        .filter_map(|x| match x {
            CellVertex::Sphere { center, radius } => Some((*center, *radius)),
            _ => None,
        })
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (c, r) in &spheres {
        for a in 0..3 {
            lo[a] = lo[a].min(c[a] - r);
            hi[a] = hi[a].max(c[a] + r);
        }
    }
    let boxv = (0..3).map(|a| hi[a] - lo[a]).product::<f64>();
    let mut hits = 0usize;
    for _ in 0..samples {
        let p = [
            rng.range(lo[0], hi[0]),
            rng.range(lo[1], hi[1]),
            rng.range(lo[2], hi[2]),
        ];
        let in_ball = spheres
            .iter()
            .any(|(c, r)| (0..3).map(|a| (p[a] - c[a]).powi(2)).sum::<f64>() < r * r);
        if in_ball && in_cell(v, &p) {
            hits += 1;
        }
    }
    let f = hits as f64 / samples as f64;
    (f * boxv, (f * (1.0 - f) / samples as f64).sqrt() * boxv)
}

/// Random cells of every kind: tetrahedra with big and small spheres (reaching through the
/// opposite face), overlapping pairs and triples, and wall cells.
fn random_cells(rng: &mut Rng, n: usize) -> Vec<[CellVertex; 4]> {
    let w = unit_walls();
    let mut out = Vec::new();
    while out.len() < n {
        let kind = out.len() % 4;
        let p = |rng: &mut Rng| {
            [
                rng.range(0.5, 3.5),
                rng.range(0.5, 3.5),
                rng.range(0.5, 3.5),
            ]
        };
        let r = |rng: &mut Rng| {
            if rng.next() < 0.3 {
                rng.range(0.9, 2.0)
            } else {
                rng.range(0.1, 0.9)
            }
        };
        let cell = match kind {
            0 | 1 => {
                let mut c = [sphere([0.0; 3], 0.0); 4];
                for x in c.iter_mut() {
                    *x = sphere(p(rng), r(rng));
                }
                c
            }
            2 => [
                sphere(p(rng), r(rng)),
                sphere(p(rng), r(rng)),
                sphere(p(rng), r(rng)),
                CellVertex::Wall(w.0[2 + (rng.next() < 0.5) as usize]),
            ],
            _ => {
                if rng.next() < 0.5 {
                    [
                        sphere(p(rng), r(rng)),
                        CellVertex::Wall(w.0[0]),
                        sphere(p(rng), r(rng)),
                        CellVertex::Wall(w.0[4]),
                    ]
                } else {
                    [
                        CellVertex::Wall(w.0[1]),
                        sphere(p(rng), r(rng)),
                        CellVertex::Wall(w.0[2]),
                        CellVertex::Wall(w.0[5]),
                    ]
                }
            }
        };
        let vol = cell_volume(&cell, WallVolumeConstants::Exact).abs();
        // keep the spheres inside the box (as a packing's extents make them)
        let inside = cell.iter().all(|x| match x {
            CellVertex::Sphere { center, radius } => center
                .iter()
                .all(|&c| c - radius >= 0.0 && c + radius <= 4.0),
            _ => true,
        });
        if vol > 0.05 && inside {
            out.push(cell);
        }
    }
    out
}

#[test]
fn union_volume_agrees_with_monte_carlo_and_never_exceeds_the_cell() {
    let mut rng = Rng(2026);
    let cells = random_cells(&mut rng, 48);
    let mut paths = [0usize; 3];
    let mut cut = 0;
    let mut worst = 0.0f64;
    let t = Instant::now();
    for (k, cell) in cells.iter().enumerate() {
        let u = union_volume(cell);
        cut += usize::from(u.path == UnionPath::Closed && u.cuts > 0);
        paths[match u.path {
            UnionPath::Closed => 0,
            UnionPath::Slices => 1,
            UnionPath::Empty => 2,
        }] += 1;
        let vol = cell_volume(cell, WallVolumeConstants::Exact).abs();
        assert!(
            u.volume >= 0.0 && u.volume <= vol * (1.0 + 1e-12),
            "cell {k}: {u:?} > {vol}"
        );
        let (mc, se) = monte_carlo(cell, 400_000, &mut rng);
        // both ways: the default path (here mostly the closed form) and the slices
        let s = union_volume_by_slices(cell);
        for (way, x) in [("default", u.volume), ("slices", s)] {
            let dev = (x - mc).abs();
            assert!(
                dev <= 5.0 * se + 1e-9,
                "cell {k} {cell:?}: {way} {x} ({u:?}) vs MC {mc} ± {se}"
            );
            worst = worst.max(dev / se.max(1e-300));
        }
        // the sectors formula is exact only when nothing is cut and nothing overlaps
        if u.path == UnionPath::Closed && u.lenses == 0 && u.cuts == 0 {
            let sectors = solid_volume_exact(cell);
            assert!(
                (u.volume - sectors).abs() <= 1e-14 * sectors,
                "cell {k}: {u:?} {sectors}"
            );
        }
    }
    eprintln!(
        "union volume, {} cells (closed {} ({cut} with cuts), slices {}, empty {}): worst |exact − MC| = {worst:.2} σ; {:.2} s",
        cells.len(),
        paths[0],
        paths[1],
        paths[2],
        t.elapsed().as_secs_f64()
    );
    assert!(
        cut >= 10,
        "the closed form's cuts are exercised: {paths:?}, {cut} with cuts"
    );
}

#[test]
fn closed_form_and_slices_agree_to_1e_12() {
    // Cells where the closed form applies (lenses clear of the other faces, no sphere through a
    // face): the two independent ways agree.
    let mut rng = Rng(99);
    let mut checked = 0;
    let mut with_lens = 0;
    let mut worst = 0.0f64;
    let t = Instant::now();
    for _ in 0..400 {
        // a perturbed regular tetrahedron of edge 2 with radii around 1: small lenses
        let s3 = 3f64.sqrt();
        let base = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, s3, 0.0],
            [1.0, s3 / 3.0, 2.0 * (2.0f64 / 3.0).sqrt()],
        ];
        let mut cells = random_cells(&mut rng, 2);
        cells.push(base.map(|p| {
            sphere(
                [
                    p[0] + rng.range(-0.1, 0.1),
                    p[1] + rng.range(-0.1, 0.1),
                    p[2] + rng.range(-0.1, 0.1),
                ],
                rng.range(0.9, 1.08),
            )
        }));
        for cell in &cells {
            let u = union_volume(cell);
            if u.path != UnionPath::Closed {
                continue;
            }
            let s = union_volume_by_slices(cell);
            let vol = cell_volume(cell, WallVolumeConstants::Exact).abs();
            let dev = (u.volume - s).abs() / vol;
            assert!(
                dev <= 1e-12,
                "{cell:?}: closed {u:?} slices {s} (cell {vol})"
            );
            worst = worst.max(dev);
            checked += 1;
            with_lens += usize::from(u.lenses > 0);
        }
        if checked >= 200 && with_lens >= 40 {
            break;
        }
    }
    eprintln!(
        "closed form vs slices: {checked} cells ({with_lens} with lenses), worst {worst:.2e} of the cell; {:.2} s",
        t.elapsed().as_secs_f64()
    );
    assert!(checked >= 200 && with_lens >= 40, "{checked} {with_lens}");
}

/// n1000 and its exact-profile network with the sectors' void volumes (the cells to check).
fn n1000_exact_sectors() -> (twophase::packing::Packing, twophase::network::PoreNetwork) {
    use twophase::network::{build_network, ReservoirFaces};
    use twophase::profile::{Profile, VoidVolumeMethod};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (p, _) =
        twophase::packing::read_packing(&root.join("reference-data/n1000/packing.txt")).unwrap();
    let mut o = Profile::Exact.options().network;
    o.void_volume = VoidVolumeMethod::Sectors;
    let net = build_network(&p, None, &o, ReservoirFaces::default(), false).unwrap();
    (p, net)
}

#[test]
fn slices_and_closed_cuts_agree_with_a_tighter_integration() {
    // The slice integration (1e-13 of the bounding box, at most MAX_SLICE_AREAS areas) against
    // the same slices integrated to 1e-16 with a budget 50 times larger, on random cells and on
    // every sixth n1000 cell where a sphere reaches through a face or a face cuts a lens (the
    // cells that needed slices before the closed form cut them): both the default slices and
    // the closed form to 1e-12 of the cell.
    use twophase::geometry::union_volume::MAX_SLICE_AREAS;
    let (p, net) = n1000_exact_sectors();
    let mut cells: Vec<[CellVertex; 4]> = (0..net.n_pores())
        .map(|c| net.cell_vertices(&p, c))
        .filter(|v| union_volume(v).cuts > 0)
        .step_by(6)
        .collect();
    let from_n1000 = cells.len();
    cells.extend(random_cells(&mut Rng(7), 40));
    let (mut worst, mut worst_closed, mut closed) = (0.0f64, 0.0f64, 0);
    let t = Instant::now();
    for cell in &cells {
        let vol = cell_volume(cell, WallVolumeConstants::Exact).abs();
        let s = union_volume_by_slices(cell);
        let tight = union_volume_by_slices_to(cell, 1e-16, 50 * MAX_SLICE_AREAS);
        let dev = (s - tight).abs() / vol;
        assert!(dev <= 1e-12, "{cell:?}: {s} vs {tight} (cell {vol})");
        worst = worst.max(dev);
        let u = union_volume(cell);
        if u.path == UnionPath::Closed && u.cuts > 0 {
            let dev = (u.volume - tight).abs() / vol;
            assert!(
                dev <= 1e-12,
                "{cell:?}: closed {u:?} vs {tight} (cell {vol})"
            );
            worst_closed = worst_closed.max(dev);
            closed += 1;
        }
    }
    eprintln!(
        "vs tighter slices: {} cells ({from_n1000} of n1000): slices worst {worst:.2e} of the cell, \
         the closed form with cuts ({closed} cells) {worst_closed:.2e}; {:.2} s",
        cells.len(),
        t.elapsed().as_secs_f64()
    );
    assert!(
        from_n1000 > 50 && closed > from_n1000,
        "{from_n1000} {closed}"
    );
}

#[test]
fn union_volume_of_known_cells() {
    // A big sphere centred at a vertex of a small tetrahedron covers it: union = cell.
    let cell = [
        sphere([0.0, 0.0, 0.0], 10.0),
        sphere([1.0, 0.0, 0.0], 0.1),
        sphere([0.0, 1.0, 0.0], 0.1),
        sphere([0.0, 0.0, 1.0], 0.1),
    ];
    let u = union_volume(&cell);
    assert_eq!(u.path, UnionPath::Slices);
    approx::assert_relative_eq!(u.volume, 1.0 / 6.0, max_relative = 1e-12);
    // The sectors formula counts 10³/3·π/2 + …: far more than the cell.
    assert!(solid_volume_exact(&cell) > 500.0);
    // The three-wall corner: a sphere of radius 1 at (1, 1, 1) from the corner, box 2×2×2 to
    // the sphere centre… its piece in the box between the centre and the corner is an octant.
    let w = WallSpheres::yade(&Aabb {
        min: [0.0; 3],
        max: [3.0; 3],
    });
    let corner = [
        CellVertex::Wall(w.0[0]),
        CellVertex::Wall(w.0[2]),
        sphere([1.0, 1.0, 1.0], 1.0),
        CellVertex::Wall(w.0[4]),
    ];
    approx::assert_relative_eq!(
        union_volume(&corner).volume,
        std::f64::consts::PI / 6.0,
        max_relative = 1e-14
    );
    approx::assert_relative_eq!(
        union_volume_by_slices(&corner),
        std::f64::consts::PI / 6.0,
        max_relative = 1e-12
    );
    // Sphere crossing the corner's walls: radius 1.5 at (1, 1, 1): octant of the cube [0,1]³ ∩ ball
    let big = [
        CellVertex::Wall(w.0[0]),
        CellVertex::Wall(w.0[2]),
        sphere([1.0, 1.0, 1.0], 2.0),
        CellVertex::Wall(w.0[4]),
    ];
    // the ball of radius 2 covers the unit cube [0,1]³ (farthest corner at √3 < 2)
    approx::assert_relative_eq!(union_volume(&big).volume, 1.0, max_relative = 1e-12);
}

#[test]
fn cell_polyhedron_matches_the_cell_volume() {
    // A sphere covering the whole cell: the union is the polyhedron, whose volume must be the
    // cell volume the network writes (walls too).
    let mut rng = Rng(5);
    for cell in random_cells(&mut rng, 40) {
        let big = cell.map(|x| match x {
            CellVertex::Sphere { center, .. } => sphere(center, 40.0),
            w => w,
        });
        let vol = cell_volume(&big, WallVolumeConstants::Exact).abs();
        let s = union_volume_by_slices(&big);
        assert!((s - vol).abs() <= 1e-11 * vol, "{cell:?}: {s} vs {vol}");
    }
}

#[test]
fn n1000_union_volumes_time_and_paths() {
    let (p, net) = n1000_exact_sectors();
    let mut paths = [0usize; 3];
    let (mut slowest, mut at) = (0.0f64, 0);
    let t = Instant::now();
    for c in 0..net.n_pores() {
        let v = net.cell_vertices(&p, c);
        let t1 = Instant::now();
        let u = union_volume(&v);
        let dt = t1.elapsed().as_secs_f64();
        if dt > slowest {
            (slowest, at) = (dt, c);
        }
        paths[u.path as usize] += 1;
        let vol = cell_volume(&v, WallVolumeConstants::Exact).abs();
        assert!(u.volume <= vol * (1.0 + 1e-12), "pore {c}: {u:?} > {vol}");
    }
    eprintln!(
        "n1000: {} cells, closed {} slices {} empty {}; {:.2} s, slowest {:.3} s (pore {at}: {:?})",
        net.n_pores(),
        paths[0],
        paths[1],
        paths[2],
        t.elapsed().as_secs_f64(),
        slowest,
        net.cell_vertices(&p, at)
    );
}

mod networks {
    use super::Rng;
    use twophase::network::{build_network, ReservoirFaces};
    use twophase::packing::{read_packing, Packing};
    use twophase::profile::Profile;

    fn root() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
    }

    fn pack(spheres: &[([f64; 3], f64)]) -> Packing {
        Packing::new(
            spheres
                .iter()
                .map(|(c, _)| nalgebra::Vector3::from(*c))
                .collect(),
            spheres.iter().map(|(_, r)| *r).collect(),
        )
    }

    /// The exact profile's drained and trapped sets keyed by sorted vertex ids (`perm[new] =
    /// old`), after checking the network has no negative void volume, as tests/extremes.rs.
    fn exact_states(p: &Packing, perm: Option<&[usize]>) -> Vec<([u32; 4], bool, bool)> {
        exact_states_with(p, perm, Profile::Exact.options(), false)
    }

    /// [`exact_states`] under `opts`; `allow_negative`: negative void volumes of the sectors
    /// formula are not a failure (the drainage then sees them as they are).
    fn exact_states_with(
        p: &Packing,
        perm: Option<&[usize]>,
        opts: twophase::profile::ProfileOptions,
        allow_negative: bool,
    ) -> Vec<([u32; 4], bool, bool)> {
        let net = build_network(p, None, &opts.network, ReservoirFaces::default(), true).unwrap();
        let checks = net.checks(p);
        let sectors = opts.network.void_volume == twophase::profile::VoidVolumeMethod::Sectors;
        if !(sectors && allow_negative) {
            assert_eq!(checks.negative_void_volume, 0, "{checks:?}");
        }
        for c in 0..net.n_pores() {
            let (v, vol) = (net.pore_void_volume[c], net.pore_volume[c].abs());
            assert!(
                v.is_finite() && (v >= 0.0 || allow_negative) && v <= vol,
                "pore {c}: void {v}, cell {vol}"
            );
            assert!(net.pore_body_radius[c].is_finite(), "pore {c}");
        }
        crate::pore_sets::drained_pore_sets(&net, &opts, p.len(), perm)
    }

    fn permuted(p: &Packing, seed: u64) -> (Packing, Vec<usize>) {
        let n = p.len();
        let mut perm: Vec<usize> = (0..n).collect();
        let mut rng = Rng(seed);
        for i in (1..n).rev() {
            perm.swap(i, (rng.next() * (i + 1) as f64) as usize % (i + 1));
        }
        let q = Packing::new(
            perm.iter().map(|&o| p.centers[o]).collect(),
            perm.iter().map(|&o| p.radii[o]).collect(),
        );
        (q, perm)
    }

    #[test]
    fn translation_keeps_the_exact_sets_and_warns_the_yade_profile() {
        let (p0, _) = read_packing(&root().join("reference-data/n1000/packing.txt")).unwrap();
        // round to the grid of the largest shift, so every shifted copy is the same geometry
        let big = 1e9;
        let q = |p: &Packing, s: f64| {
            Packing::new(
                p.centers
                    .iter()
                    .map(|c| c.map(|x| ((x + big) - big) + s))
                    .collect(),
                p.radii.clone(),
            )
        };
        let base = exact_states(&q(&p0, 0.0), None);
        let yade = Profile::Yade.options().network;
        let net0 =
            build_network(&q(&p0, 0.0), None, &yade, ReservoirFaces::default(), false).unwrap();
        assert!(net0.checks(&q(&p0, 0.0)).coordinate_precision.is_none());
        for s in [1e3, 1e6, 1e9] {
            let p = q(&p0, s);
            assert_eq!(exact_states(&p, None), base, "shift {s}");
            let net = build_network(&p, None, &yade, ReservoirFaces::default(), false).unwrap();
            let c = net.checks(&p);
            let prec = c.coordinate_precision.expect("the yade profile warns");
            assert!(prec.magnitude_over_r_min > s / 1.0, "{prec:?}");
            let w = c.warnings();
            assert!(w.iter().any(|l| l.contains("coordinates reach")), "{w:?}");
            // the exact profile has nothing to warn about
            let exact = Profile::Exact.options().network;
            let net = build_network(&p, None, &exact, ReservoirFaces::default(), false).unwrap();
            assert!(net.checks(&p).coordinate_precision.is_none());
        }
    }

    /// Random sequential addition of `n_big` spheres of radius 1 and `n_small` of `r_small`
    /// in a box of side `side` (no overlaps).
    fn bidisperse(n_big: usize, n_small: usize, r_small: f64, side: f64, seed: u64) -> Packing {
        let mut rng = Rng(seed);
        let mut s: Vec<([f64; 3], f64)> = Vec::new();
        for (count, r) in [(n_big, 1.0), (n_small, r_small)] {
            let mut placed = 0;
            let mut tries = 0;
            while placed < count && tries < 200_000 {
                tries += 1;
                let c = [0, 1, 2].map(|_| rng.range(r, side - r));
                if s.iter().all(|(d, q)| {
                    (0..3).map(|a| (c[a] - d[a]).powi(2)).sum::<f64>() >= (r + q).powi(2)
                }) {
                    s.push((c, r));
                    placed += 1;
                }
            }
        }
        pack(&s)
    }

    #[test]
    fn wide_radius_ratios_and_overlaps_give_no_negative_void_volume() {
        use twophase::profile::VoidVolumeMethod;
        let exact = Profile::Exact.options();
        assert_eq!(exact.network.void_volume, VoidVolumeMethod::ExactUnion);
        let mut sectors = exact;
        sectors.network.void_volume = VoidVolumeMethod::Sectors;
        let mut sectors_negative = Vec::new();
        for (ratio, n_small) in [(5.0, 300), (50.0, 400)] {
            let p = bidisperse(20, n_small, 1.0 / ratio, 7.0, 3);
            // the exact profile (`exact-union`): no negative void volume (asserted by
            // exact_states_with), numbering-independent
            let t = std::time::Instant::now();
            let base = exact_states_with(&p, None, exact, false);
            eprintln!("exact, ratio {ratio}: {:.1} s", t.elapsed().as_secs_f64());
            let (q, perm) = permuted(&p, 11);
            assert_eq!(
                exact_states_with(&q, Some(&perm), exact, false),
                base,
                "ratio {ratio}: numbering"
            );
            // the sectors formula: numbering-independent too, but negative where a big sphere
            // reaches through the face of a small sphere's cell
            let base = exact_states_with(&p, None, sectors, true);
            assert_eq!(
                exact_states_with(&q, Some(&perm), sectors, true),
                base,
                "sectors, ratio {ratio}: numbering"
            );
            let net = build_network(&p, None, &sectors.network, ReservoirFaces::default(), false)
                .unwrap();
            sectors_negative.push(net.checks(&p).negative_void_volume);
        }
        // ratio 50: 7 pores, most negative -0.035
        eprintln!("sectors: negative void volumes at ratios 5, 50: {sectors_negative:?}");
        assert!(sectors_negative[1] > 0, "{sectors_negative:?}");
        // 10 % and 20 % overlaps: n1000 with radii × 1.05 (as tests/extremes.rs) and × 1.1
        // (touching pairs overlap by 0.2 r, triple overlaps; the sectors give 144 negative void
        // volumes at × 1.1)
        let (p0, _) = read_packing(&root().join("reference-data/n1000/packing.txt")).unwrap();
        for k in [1.05, 1.1] {
            let p = Packing::new(p0.centers.clone(), p0.radii.iter().map(|r| r * k).collect());
            let t = std::time::Instant::now();
            exact_states_with(&p, None, exact, false);
            eprintln!(
                "exact, n1000 radii x {k}: {:.1} s",
                t.elapsed().as_secs_f64()
            );
        }
    }

    #[test]
    fn the_exact_body_spheres_stay_inside_their_cells() {
        // n1000: the exact profile's body radius (`in-cell`) never exceeds its cell; the
        // previous default (`exact`, the smallest tangent root wherever its centre lies) did
        let (p, _) = read_packing(&root().join("reference-data/n1000/packing.txt")).unwrap();
        let opts = Profile::Exact.options().network;
        assert_eq!(
            opts.body_radius,
            twophase::profile::BodyRadiusMethod::InCell
        );
        let net = build_network(&p, None, &opts, ReservoirFaces::default(), true).unwrap();
        assert_eq!(net.checks(&p).body_radius_beyond_cell, 0);
        let mut old = opts;
        old.body_radius = twophase::profile::BodyRadiusMethod::Exact;
        let net_old = build_network(&p, None, &old, ReservoirFaces::default(), true).unwrap();
        assert!(net_old.checks(&p).body_radius_beyond_cell > 0);
        // never larger than the tangent root, and the search agrees on every cell
        let mut search = opts;
        search.body_radius = twophase::profile::BodyRadiusMethod::Inscribed;
        let net_search = build_network(&p, None, &search, ReservoirFaces::default(), true).unwrap();
        let mut smaller = 0;
        for c in 0..net.n_pores() {
            let (r, r_old) = (net.pore_body_radius[c], net_old.pore_body_radius[c]);
            assert!(
                r > 0.0 && r <= r_old * (1.0 + 1e-12),
                "pore {c}: {r} vs {r_old}"
            );
            let rs = net_search.pore_body_radius[c];
            assert!((r - rs).abs() <= 1e-12 * r, "pore {c}: {r} vs search {rs}");
            smaller += usize::from(r < r_old * (1.0 - 1e-12));
        }
        assert!(smaller > net.n_pores() / 5, "{smaller}");
    }

    fn lattice(kind: &str, n: usize, radius: f64, jitter: f64, seed: u64) -> Packing {
        let mut rng = Rng(seed);
        let mut s = Vec::new();
        let d = 2.0; // touching distance for radius 1
        let mut push = |c: [f64; 3], rng: &mut Rng| {
            let c = c.map(|x| x + jitter * rng.range(-1.0, 1.0));
            s.push((c, radius));
        };
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let (x, y, z) = (i as f64, j as f64, k as f64);
                    match kind {
                        "sc" => push([x * d, y * d, z * d], &mut rng),
                        "fcc" => {
                            let a = d * 2f64.sqrt();
                            for o in [
                                [0.0, 0.0, 0.0],
                                [0.5, 0.5, 0.0],
                                [0.5, 0.0, 0.5],
                                [0.0, 0.5, 0.5],
                            ] {
                                push([(x + o[0]) * a, (y + o[1]) * a, (z + o[2]) * a], &mut rng);
                            }
                        }
                        _ => {
                            // hcp: ABAB layers
                            let h = d * (2.0f64 / 3.0).sqrt();
                            let off = if k % 2 == 1 {
                                [d / 2.0, d * 3f64.sqrt() / 6.0]
                            } else {
                                [0.0, 0.0]
                            };
                            let xx = x * d + (j % 2) as f64 * d / 2.0 + off[0];
                            let yy = y * d * 3f64.sqrt() / 2.0 + off[1];
                            push([xx, yy, z * h], &mut rng);
                        }
                    }
                }
            }
        }
        pack(&s)
    }

    #[test]
    fn lattices_give_no_negative_void_volume_and_do_not_depend_on_numbering() {
        for kind in ["sc", "fcc", "hcp"] {
            let n = if kind == "fcc" { 4 } else { 6 };
            for (radius, jitter) in [(1.0, 0.0), (0.9, 0.0), (1.0, 1e-9)] {
                let p = lattice(kind, n, radius, jitter, 1);
                let base = exact_states(&p, None);
                let (q, perm) = permuted(&p, 5);
                assert_eq!(
                    exact_states(&q, Some(&perm)),
                    base,
                    "{kind} radius {radius} jitter {jitter}: numbering"
                );
            }
        }
    }
}
