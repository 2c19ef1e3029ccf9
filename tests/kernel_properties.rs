//! Property tests of the yade-profile kernels on random triangles and tetrahedra: the fast paths
//! equal the plain algorithms, vertex permutations change only the last digits, and scaling all
//! lengths by s scales radii by s and volumes by s³.

#[path = "common/proptest_seed.rs"]
mod proptest_seed;

use proptest::prelude::*;
use twophase::geometry::body_radius::{body_radius_yade, body_radius_yade_full_scan};
use twophase::geometry::cell_volume::{cell_volume, solid_volume_exact, solid_volume_yade};
use twophase::geometry::inscribed_circle::inscribed_radius_yade;
use twophase::geometry::msp::{msp_yade, msp_yade_plain, Msp, MspBranch};
use twophase::geometry::solid_angle::solid_angle;
use twophase::geometry::{CellVertex, Vec3};
use twophase::profile::WallVolumeConstants;

fn point() -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-1.0f64..1.0)
}

/// A triangle of three spheres whose radii are a fraction of the shortest edge (0.2 to 0.6 of
/// it, so pairs may overlap or leave gaps).
fn throat() -> impl Strategy<Value = ([Vec3; 3], [f64; 3])> {
    throat_with(0.6)
}

/// Like [`throat`] with radii at most `f_max` of the shortest edge.
fn throat_with(f_max: f64) -> impl Strategy<Value = ([Vec3; 3], [f64; 3])> {
    (
        prop::array::uniform3(point()),
        prop::array::uniform3(0.2f64..f_max),
    )
        .prop_filter_map("well-shaped triangle", |(p, f)| {
            let e = |a: &Vec3, b: &Vec3| {
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            };
            let edges = [e(&p[1], &p[2]), e(&p[2], &p[0]), e(&p[0], &p[1])];
            let min = edges.iter().cloned().fold(f64::INFINITY, f64::min);
            let max = edges.iter().cloned().fold(0.0, f64::max);
            // Reject slivers: area at least 5% of the equilateral triangle on the longest edge.
            let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
            let v = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
            let c = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let area = 0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            (min > 0.05 && area > 0.05 * 0.433 * max * max).then(|| (p, f.map(|x| x * min)))
        })
}

/// How closely two yade-profile MS-P answers for the same throat (permuted or rescaled) must
/// agree, relative. On the gap branch (a half-gap, well conditioned with the radii of
/// [`throat`]): 1e-12. On the inscribed-radius branch: 1e-10 — Yade's formula eliminates the
/// tangency point and takes the quadratic root `(−b + √(b² − 4ac)) / 2a`, whose cancellations
/// amplify the half-ulp changes of a permutation or a decimal rescaling (seen: 1.6e-12, ~7000 ε,
/// for a factor 0.1 on a random triangle). Yade's bisection defines its answer only to its
/// tolerance 1e-6·r_max (a midpoint within rounding of the root can go either way), and a
/// decision at a near-tie (ΔF(r_min) within rounding of 0 or of ΔF(r_max)) can move the throat
/// to another branch, whose answer is then the same to within that tolerance too (seen: gap vs
/// inscribed radius 2.2e-9 apart): 1e-6.
fn msp_bound(a: &Msp, b: &Msp) -> f64 {
    match (a.branch, b.branch) {
        (MspBranch::Gap, MspBranch::Gap) => 1e-12,
        (MspBranch::Rmax, MspBranch::Rmax) => 1e-10,
        _ => 1e-6,
    }
}

fn msp(p: &[Vec3; 3], r: &[f64; 3]) -> Msp {
    msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2])
}

proptest! {
    #![proptest_config(proptest_seed::fixed_seed(2000))]

    #[test]
    fn msp_replay_equals_plain_bisection((p, r) in throat()) {
        let fast = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
        let plain = msp_yade_plain(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
        prop_assert_eq!(fast.radius.to_bits(), plain.radius.to_bits());
        prop_assert!(fast.radius.is_finite() && fast.radius > 0.0);
    }

    #[test]
    fn msp_permutation_changes_only_the_last_digits((p, r) in throat()) {
        let base = msp(&p, &r);
        for perm in [[1, 2, 0], [2, 0, 1], [1, 0, 2], [0, 2, 1], [2, 1, 0]] {
            let q = perm.map(|i| p[i]);
            let s = perm.map(|i| r[i]);
            let got = msp(&q, &s);
            let bound = msp_bound(&got, &base);
            prop_assert!(
                (got.radius - base.radius).abs() <= bound * base.radius,
                "perm {:?}: {:?} vs {:?}", perm, got, base
            );
        }
    }

    #[test]
    fn msp_scales_with_the_lengths((p, r) in throat_with(0.45), k in -20i32..10, d in -6i32..4) {
        // With every pair apart (radii below half the shortest edge) and Yade's inscribed
        // radius positive, Yade's absolute floors (r_min = 1e-11 when no pair has a gap, 1e-10
        // for a negative inscribed radius: its quadratic's root can be negative for small
        // spheres far apart) do not enter, and powers of two scale every floating-point
        // operation exactly: bitwise.
        let inscribed = inscribed_radius_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
        prop_assume!(inscribed > 0.0);
        let s = 2f64.powi(k);
        let m = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
        let sc = |x: f64| x * s;
        let q = p.map(|c| c.map(sc));
        let got = msp_yade(&q[0], r[0] * s, &q[1], r[1] * s, &q[2], r[2] * s);
        prop_assert_eq!(got.radius, m.radius * s);
        // Decimal factors round: within `msp_bound`, where Yade's quadratic is well conditioned.
        // An inscribed radius beyond the longest edge comes from its leading coefficient near 0
        // (seen: 2.7e6 for a unit triangle), where rounding moves the root by ~ε/|a| (3e-10
        // seen for a factor 10): no closeness to claim there.
        let longest = (0..3)
            .map(|i| {
                let (a, b) = (&p[i], &p[(i + 1) % 3]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        if m.branch == MspBranch::Rmax && inscribed > longest {
            return Ok(());
        }
        let s = 10f64.powi(d);
        let q = p.map(|c| c.map(|x| x * s));
        let got = msp_yade(&q[0], r[0] * s, &q[1], r[1] * s, &q[2], r[2] * s);
        let rel = (got.radius / (m.radius * s) - 1.0).abs();
        prop_assert!(rel < msp_bound(&got, &m), "{:?} vs {:?} (scaled by {})", got, m, s);
    }

    #[test]
    fn body_scan_fast_equals_full(c in prop::array::uniform4(point()), f in prop::array::uniform4(0.1f64..0.45)) {
        let v: [CellVertex; 4] = std::array::from_fn(|i| CellVertex::Sphere { center: c[i], radius: f[i] });
        let fast = body_radius_yade(&v, false);
        let full = body_radius_yade_full_scan(&v, false);
        prop_assert_eq!(fast.radius.to_bits(), full.radius.to_bits());
        prop_assert_eq!(fast.end, full.end);
    }

    #[test]
    fn volumes_scale_as_the_cube(c in prop::array::uniform4(point()), f in prop::array::uniform4(0.1f64..0.45), k in -6i32..4) {
        let s = 10f64.powi(k);
        let v: [CellVertex; 4] = std::array::from_fn(|i| CellVertex::Sphere { center: c[i], radius: f[i] });
        let w: [CellVertex; 4] = std::array::from_fn(|i| CellVertex::Sphere { center: c[i].map(|x| x * s), radius: f[i] * s });
        let vol = cell_volume(&v, WallVolumeConstants::YadeLiteral);
        // Not a sliver: the volume is at least 1e-3 of the cube of the longest edge, so its
        // cancellation error is far below 1e-12.
        let edge = (0..4).flat_map(|i| (0..4).map(move |j| (i, j))).map(|(i, j)| {
            ((c[i][0] - c[j][0]).powi(2) + (c[i][1] - c[j][1]).powi(2) + (c[i][2] - c[j][2]).powi(2)).sqrt()
        }).fold(0.0, f64::max);
        prop_assume!(vol.abs() > 1e-3 * edge.powi(3));
        let s3 = s * s * s;
        prop_assert!((cell_volume(&w, WallVolumeConstants::YadeLiteral) / (vol * s3) - 1.0).abs() < 1e-12);
        let solid = solid_volume_exact(&v);
        prop_assert!((solid_volume_exact(&w) / (solid * s3) - 1.0).abs() < 1e-12);
        // Yade's plain-atan solid angle folds Ω > π to 2π − Ω, and near Ω = π rounding decides
        // which side it falls; elsewhere it is the exact value and scales the same way.
        let omegas: Vec<f64> = (0..4).map(|i| {
            let d = |k: usize| { let q = c[(i + k) % 4]; [q[0] - c[i][0], q[1] - c[i][1], q[2] - c[i][2]] };
            solid_angle(&d(1), &d(2), &d(3))
        }).collect();
        if omegas.iter().all(|&o| o < std::f64::consts::PI * (1.0 - 1e-9)) {
            prop_assert!((solid_volume_yade(&v) / solid - 1.0).abs() < 1e-12);
            prop_assert!((solid_volume_yade(&w) / (solid * s3) - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn symmetric_configuration_gives_symmetric_results() {
    // A regular tetrahedron of equal spheres: every facet has the same MS-P radius and the
    // four solid angles are equal, whatever the vertex order.
    let a = 2.2;
    let h = (2.0f64 / 3.0).sqrt() * a;
    let c = [
        [0.0, 0.0, 0.0],
        [a, 0.0, 0.0],
        [a / 2.0, a * 3f64.sqrt() / 2.0, 0.0],
        [a / 2.0, a * 3f64.sqrt() / 6.0, h],
    ];
    let facets = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    let radii: Vec<f64> = facets
        .iter()
        .map(|f| msp(&f.map(|i| c[i]), &[1.0; 3]).radius)
        .collect();
    for r in &radii {
        assert!((r / radii[0] - 1.0).abs() < 1e-12, "{radii:?}");
    }
    let v: [CellVertex; 4] = std::array::from_fn(|i| CellVertex::Sphere {
        center: c[i],
        radius: 1.0,
    });
    let mut w = v;
    w.swap(0, 3);
    w.swap(1, 2);
    let (s1, s2) = (solid_volume_yade(&v), solid_volume_yade(&w));
    assert!((s1 / s2 - 1.0).abs() < 1e-14);
    assert_eq!(
        body_radius_yade(&v, false).radius,
        body_radius_yade(&w, false).radius
    );
}
