//! Pore-body (inscribed sphere) radius: Yade's Cayley–Menger grid scan (spec §3).
//!
//! The exact tangent sphere lives in `body_radius_exact` (a separate kernel).

use super::vec3::dist2;
use super::CellVertex;

/// How Yade's scan ended, for diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScanEnd {
    /// Stopped at the last grid point before the determinant first changed sign.
    SignChange,
    /// No sign change: ran until the step fell below 0.001 of R (≈ 1000 grid steps).
    Runaway,
    /// |det| < 1e-100 (only at tiny length scales).
    TinyDeterminant,
    /// More than 4000 evaluations.
    TooLong,
}

/// The outcome of Yade's scan: the radius and how it ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YadeBodyRadius {
    pub radius: f64,
    pub end: ScanEnd,
    pub evaluations: u32,
    /// The sign recorded at the first evaluation (true = positive); Yade carries it to the
    /// next cell.
    pub sign: bool,
    /// The first determinant was exactly 0, so the sign carried from the previous cell was
    /// used (`inherited_sign`).
    pub inherited: bool,
}

/// Yade 2023.02a's `computePoreBodyRadius` for one cell, to the bit.
///
/// δ = min(r)/50 (wall radii are the huge sphere radii); R starts at δ; each evaluation adds δ
/// and computes det M(R) of the 6×6 Cayley–Menger-type matrix with Eigen's unblocked
/// partial-pivoting LU. The sign of the first evaluation is remembered; Yade keeps that
/// variable across cells, so when the first determinant is exactly 0 the previous cell's sign
/// (`inherited_sign`; Yade's initial value is `false`) is used and the result says so.
/// The loop stops at the first sign change (after undoing the step, the relative-change test
/// fires), when |det| < 1e-100, after 4000 evaluations, or when δ/R < 0.001.
pub fn body_radius_yade(v: &[CellVertex; 4], inherited_sign: bool) -> YadeBodyRadius {
    let p: [[f64; 3]; 4] = std::array::from_fn(|i| v[i].point());
    let r: [f64; 4] = std::array::from_fn(|i| v[i].radius());
    let d = |i: usize, j: usize| dist2(&p[i], &p[j]);
    let (d01, d02, d03, d12, d13, d23) = (d(0, 1), d(0, 2), d(0, 3), d(1, 2), d(1, 3), d(2, 3));
    let base = [
        [0.0, d01, d02, d03, 0.0, 1.0],
        [d01, 0.0, d12, d13, 0.0, 1.0],
        [d02, d12, 0.0, d23, 0.0, 1.0],
        [d03, d13, d23, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
    ];
    let det_at = |rin: f64| -> f64 {
        let mut m = base;
        for i in 0..4 {
            let t = (r[i] + rin) * (r[i] + rin);
            m[4][i] = t;
            m[i][4] = t;
        }
        eigen_partial_piv_det6(m)
    };
    let dr = r[0].min(r[1].min(r[2].min(r[3]))) / 50.0;
    let mut rin = dr;
    let mut initial_positive = inherited_sign;
    let mut inherited = false;
    let mut first = true;
    let mut evaluations = 0u32;
    let done = |radius, end, evaluations, sign, inherited| YadeBodyRadius {
        radius,
        end,
        evaluations,
        sign,
        inherited,
    };
    loop {
        evaluations += 1;
        let old = rin;
        rin += dr;
        let det = det_at(rin);
        if first {
            first = false;
            if det < 0.0 {
                initial_positive = false;
            }
            if det > 0.0 {
                initial_positive = true;
            }
            inherited = det == 0.0;
        }
        if det.abs() < 1e-100 {
            let end = ScanEnd::TinyDeterminant;
            return done(rin, end, evaluations, initial_positive, inherited);
        }
        let changed = if initial_positive {
            det < 0.0
        } else {
            det > 0.0
        };
        if changed {
            // Yade undoes the step and halves δ; with R back at its old value the relative
            // change test below fires, so the halving never takes effect.
            rin -= dr;
        }
        if evaluations > 4000 {
            let end = ScanEnd::TooLong;
            return done(rin, end, evaluations, initial_positive, inherited);
        }
        if (old - rin).abs() / rin < 0.001 {
            let end = if changed {
                ScanEnd::SignChange
            } else {
                ScanEnd::Runaway
            };
            return done(rin, end, evaluations, initial_positive, inherited);
        }
    }
}

/// Determinant of a 6×6 matrix (`m[row][col]`) exactly as Eigen 3's `PartialPivLU` computes it
/// for a dynamic-size matrix below the blocking threshold: unblocked LU with partial pivoting
/// (the first row of largest |value| in the column), division of the column below the pivot,
/// rank-1 update, then the product of the diagonal left to right times the permutation sign.
pub fn eigen_partial_piv_det6(mut m: [[f64; 6]; 6]) -> f64 {
    let mut transpositions = 0u32;
    for k in 0..6 {
        let mut piv = k;
        let mut best = m[k][k].abs();
        for (i, row) in m.iter().enumerate().skip(k + 1) {
            let s = row[k].abs();
            if s > best {
                best = s;
                piv = i;
            }
        }
        if best != 0.0 {
            if piv != k {
                m.swap(k, piv);
                transpositions += 1;
            }
            let pivot = m[k][k];
            for row in m.iter_mut().skip(k + 1) {
                row[k] /= pivot;
            }
        }
        if k < 5 {
            let urow = m[k];
            for row in m.iter_mut().skip(k + 1) {
                let l = row[k];
                for j in k + 1..6 {
                    row[j] -= l * urow[j];
                }
            }
        }
    }
    let mut det = m[0][0];
    for (k, row) in m.iter().enumerate().skip(1) {
        det *= row[k];
    }
    if transpositions % 2 == 1 {
        -det
    } else {
        det
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sphere(c: [f64; 3], r: f64) -> CellVertex {
        CellVertex::Sphere {
            center: c,
            radius: r,
        }
    }

    #[test]
    fn lu_determinant_matches_cofactor_expansion() {
        let m = [
            [2.0, -1.0, 0.5, 3.0, 1.0, 1.0],
            [0.3, 4.0, -2.0, 1.0, 0.0, 1.0],
            [1.0, 1.5, 3.0, -1.0, 2.0, 1.0],
            [0.0, 2.0, 1.0, 5.0, -3.0, 1.0],
            [4.0, 0.1, 0.2, 0.3, 1.0, 1.0],
            [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
        ];
        fn cofactor(m: &[Vec<f64>]) -> f64 {
            let n = m.len();
            if n == 1 {
                return m[0][0];
            }
            (0..n)
                .map(|j| {
                    let minor: Vec<Vec<f64>> = m[1..]
                        .iter()
                        .map(|row| {
                            row.iter()
                                .enumerate()
                                .filter(|&(c, _)| c != j)
                                .map(|(_, &x)| x)
                                .collect()
                        })
                        .collect();
                    let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                    sign * m[0][j] * cofactor(&minor)
                })
                .sum()
        }
        let v: Vec<Vec<f64>> = m.iter().map(|r| r.to_vec()).collect();
        assert_relative_eq!(
            eigen_partial_piv_det6(m),
            cofactor(&v),
            max_relative = 1e-12
        );
    }

    #[test]
    fn equal_touching_spheres_regular_tetrahedron() {
        // Four unit spheres touching pairwise (edge 2): the exact inscribed sphere radius is
        // sqrt(3/2) − 1 ≈ 0.2247. Yade returns the last grid point k·δ (δ = 1/50) below it.
        let a = 2.0;
        let h = (2.0f64 / 3.0).sqrt() * a;
        let v = [
            sphere([0.0, 0.0, 0.0], 1.0),
            sphere([a, 0.0, 0.0], 1.0),
            sphere([a / 2.0, a * 3f64.sqrt() / 2.0, 0.0], 1.0),
            sphere([a / 2.0, a * 3f64.sqrt() / 6.0, h], 1.0),
        ];
        let exact = 1.5f64.sqrt() - 1.0;
        let got = body_radius_yade(&v, false);
        assert!(!got.inherited);
        assert_eq!(got.end, ScanEnd::SignChange);
        assert!(got.radius < exact && got.radius > exact - 0.02, "{got:?}");
        // Evaluation k is at (k+1)·δ accumulated by repeated addition; the last one changed
        // sign and was undone.
        let delta = 1.0 / 50.0;
        let mut expected = delta;
        for _ in 0..got.evaluations {
            expected += delta;
        }
        assert_eq!(got.radius, expected - delta);
    }
}
