//! The geometry kernels at the extremes: touching, overlapping and near-touching spheres, a
//! radius ratio of 1:50, all lengths at 1e-6 and at 1e3, and a near-flat tetrahedron. Every
//! result is finite (no NaN, no panic), in both profiles, and the documented value where there
//! is one; the exact kernels agree with the yade ones within Yade's own tolerances.

use twophase::geometry::body_radius::{body_radius_yade, body_radius_yade_full_scan, ScanEnd};
use twophase::geometry::cell_volume::{cell_volume, solid_volume_exact, solid_volume_yade};
use twophase::geometry::exact::{body_radius_exact, msp_exact};
use twophase::geometry::inscribed_circle::inscribed_radius_yade;
use twophase::geometry::msp::{msp_yade, msp_yade_plain, MspBranch};
use twophase::geometry::{CellVertex, Vec3};
use twophase::profile::WallVolumeConstants;

fn sphere(c: Vec3, r: f64) -> CellVertex {
    CellVertex::Sphere {
        center: c,
        radius: r,
    }
}

fn scaled(c: Vec3, s: f64) -> Vec3 {
    [c[0] * s, c[1] * s, c[2] * s]
}

/// Three spheres of radius r (the third r3) at the corners of an equilateral triangle of
/// side `side`.
fn triple(side: f64, r: f64, r3: f64) -> ([Vec3; 3], [f64; 3]) {
    let h = side * 3f64.sqrt() / 2.0;
    (
        [[0.0, 0.0, 0.0], [side, 0.0, 0.0], [side / 2.0, h, 0.0]],
        [r, r, r3],
    )
}

fn check_throat(label: &str, p: [Vec3; 3], r: [f64; 3]) -> f64 {
    let m = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
    let plain = msp_yade_plain(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
    assert!(m.radius.is_finite() && m.radius > 0.0, "{label}: {m:?}");
    assert_eq!(m.radius.to_bits(), plain.radius.to_bits(), "{label}");
    let ins = inscribed_radius_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
    assert!(ins.is_finite(), "{label}: inscribed {ins}");
    // The exact profile: finite, a root to 1e-14 where it bisects, within Yade's 1e-6
    // tolerance of Yade's value on the bisection branch and equal on the others.
    let e = msp_exact(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
    assert!(
        e.radius.is_finite() && e.radius > 0.0 && e.residual.is_finite(),
        "{label}: {e:?}"
    );
    assert_eq!(e.branch, m.branch, "{label}");
    if e.branch == MspBranch::Bisect {
        assert!(e.residual < 1e-12, "{label}: {e:?}");
        assert!(
            (e.radius / m.radius - 1.0).abs() < 2e-6,
            "{label}: {e:?} vs {m:?}"
        );
    }
    m.radius
}

#[test]
fn throats_touching_overlapping_near_touching() {
    // Touching: all half-gaps 0, r_min = 1e-11 (Yade's absolute floor), bisection.
    let (p, r) = triple(2.0, 1.0, 1.0);
    assert!((check_throat("touching", p, r) - 0.0883407355561944).abs() < 1e-13);
    // Overlapping by 0.05.
    let (p, r) = triple(1.95, 1.0, 1.0);
    assert!((check_throat("overlap", p, r) - 0.0716532035860042).abs() < 1e-13);
    // Near-touching: gaps of 1e-12·r; the result tends to the touching one.
    let (p, r) = triple(2.0 + 1e-12, 1.0, 1.0);
    let near = check_throat("near-touching", p, r);
    assert!((near - 0.0883407355561944).abs() < 1e-6, "{near}");
}

#[test]
fn throats_radius_ratio_1_to_50() {
    // A small sphere (r = 0.02) in the middle of the gap between two big touching ones, and
    // one far-side big sphere: the constriction is the gap between the small sphere and its
    // neighbours.
    let (p, r) = triple(2.0, 1.0, 0.02);
    let got = check_throat("1:50 small third", p, r);
    assert!(got > 0.0 && got < 1.0);
    let (p, r) = triple(2.1, 0.02, 1.0);
    check_throat("1:50 two small", p, r);
}

#[test]
fn throats_tiny_and_huge_lengths() {
    for s in [1e-6, 1e3] {
        let (p, r) = triple(2.1, 1.0, 0.9);
        let unit = check_throat("unit", p, r);
        let p = p.map(|c| scaled(c, s));
        let got = check_throat("scaled", p, r.map(|x| x * s));
        // Yade's bisection is relative (1e-6·r_max) and the bracket ends scale with s, so the
        // result scales too, up to the rounding of the bisection midpoints.
        assert!(
            (got / (unit * s) - 1.0).abs() < 1e-12,
            "s = {s}: {got} vs {}",
            unit * s
        );
    }
    // Touching at 1e-6: r_min = 1e-11 is now 1e-5 of the radius, and the bisection path
    // differs from the unit one; the result still agrees to Yade's 1e-6 tolerance.
    let (p, r) = triple(2.0, 1.0, 1.0);
    let got = check_throat(
        "touching 1e-6",
        p.map(|c| scaled(c, 1e-6)),
        r.map(|x| x * 1e-6),
    );
    assert!((got / 0.0883407355561944e-6 - 1.0).abs() < 2e-5, "{got}");
}

#[test]
fn throats_nearly_collinear_centres() {
    // Centres on a line but for 1e-9 of the size: Yade's frame is still defined; the
    // results must be finite.
    let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [4.0, 1e-9, 0.0]];
    let r = [0.9, 0.9, 0.9];
    let m = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
    assert!(m.radius.is_finite(), "{m:?}");
}

fn tetra(s: f64, r: [f64; 4], flat: f64) -> [CellVertex; 4] {
    let a = 2.0;
    let h = (2.0f64 / 3.0).sqrt() * a * flat;
    let c = [
        [0.0, 0.0, 0.0],
        [a, 0.0, 0.0],
        [a / 2.0, a * 3f64.sqrt() / 2.0, 0.0],
        [a / 2.0, a * 3f64.sqrt() / 6.0, h],
    ];
    std::array::from_fn(|i| sphere(scaled(c[i], s), r[i] * s))
}

fn check_cell(label: &str, v: &[CellVertex; 4]) {
    let vol = cell_volume(v, WallVolumeConstants::YadeLiteral);
    let sy = solid_volume_yade(v);
    let se = solid_volume_exact(v);
    assert!(
        vol.is_finite() && sy.is_finite() && se.is_finite(),
        "{label}"
    );
    let b = body_radius_yade(v, false);
    let full = body_radius_yade_full_scan(v, false);
    assert!(b.radius.is_finite() && b.radius > 0.0, "{label}: {b:?}");
    assert_eq!(b.radius.to_bits(), full.radius.to_bits(), "{label}");
    // The exact body sphere: finite and non-negative; where Yade's scan found a sign change,
    // the exact tangent radius lies within one grid step above Yade's grid point.
    let e = body_radius_exact(v);
    assert!(
        e.radius_any_centre.is_finite() && e.radius_any_centre >= 0.0,
        "{label}: {e:?}"
    );
    if b.end == ScanEnd::SignChange {
        let delta = v.iter().map(|x| x.radius()).fold(f64::INFINITY, f64::min) / 50.0;
        let gap = e.radius_any_centre - b.radius;
        assert!(
            gap >= -1e-12 && gap <= delta * (1.0 + 1e-9),
            "{label}: exact {e:?}, yade {b:?}"
        );
    }
}

#[test]
fn cells_at_the_extremes() {
    check_cell("touching", &tetra(1.0, [1.0; 4], 1.0));
    check_cell("overlapping", &tetra(1.0, [1.05; 4], 1.0));
    check_cell("near-touching", &tetra(1.0, [1.0 - 1e-12; 4], 1.0));
    check_cell("ratio 1:50", &tetra(1.0, [1.0, 1.0, 1.0, 0.02], 1.0));
    check_cell("tiny", &tetra(1e-6, [0.9; 4], 1.0));
    check_cell("huge", &tetra(1e3, [0.9; 4], 1.0));
    check_cell("near-flat", &tetra(1.0, [0.9; 4], 1e-6));
}

#[test]
fn body_radius_scales_with_the_lengths() {
    let unit = body_radius_yade(&tetra(1.0, [0.9; 4], 1.0), false);
    assert_eq!(unit.end, ScanEnd::SignChange);
    for s in [1e-6, 1e-3, 7.0, 1e3] {
        let got = body_radius_yade(&tetra(s, [0.9; 4], 1.0), false);
        assert_eq!(
            got.evaluations, unit.evaluations,
            "same grid point at s = {s}"
        );
        assert!(
            (got.radius / (unit.radius * s) - 1.0).abs() < 1e-12,
            "s = {s}"
        );
    }
}

#[test]
fn body_radius_without_a_tangent_sphere_runs_away_to_about_20_r_min() {
    // Strongly overlapping spheres leave no sphere tangent to all four: Yade's scan never
    // sees a sign change and stops after ~1000 steps of r_min/50.
    let v = tetra(1.0, [1.6; 4], 1.0);
    let b = body_radius_yade(&v, false);
    assert_eq!(b.end, ScanEnd::Runaway, "{b:?}");
    assert!((b.radius / (20.0 * 1.6) - 1.0).abs() < 0.01, "{b:?}");
}
