//! Small dense linear algebra for the exact kernels: a quadratic without cancellation and
//! Gaussian elimination on 3 × 4 and 4 × 4 systems, on fixed-size arrays.
//!
//! Nothing here knows about solids, regions or cells; the caller (the clearance engine,
//! `exact_clearance`) builds the rows. Each solver rejects a (numerically) singular system
//! instead of returning garbage: a pivot below 1e-13 of the largest entry.

// `!(x > t)` is used on purpose: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// Real roots of A t² + 2B t + C = 0 by the cancellation-free formula; a discriminant
/// negative by less than 1e-14 of its terms is taken as a double root. Non-finite roots are
/// dropped.
pub(crate) fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    let mut disc = b * b - a * c;
    let size = b * b + (a * c).abs();
    if disc < 0.0 {
        if disc > -1e-14 * size {
            disc = 0.0;
        } else {
            return [None, None];
        }
    }
    let q = -(b + disc.sqrt().copysign(b));
    let finite = |t: f64| if t.is_finite() { Some(t) } else { None };
    if q == 0.0 {
        // b = 0 and a·c = 0.
        return if a != 0.0 {
            [Some(0.0), None]
        } else {
            [None, None]
        };
    }
    [finite(q / a), finite(c / q)]
}

/// The largest |entry| of a few rows (0 for none; NaN entries are skipped, as `f64::max` does):
/// the scale the solvers' singularity threshold is relative to.
fn largest_entry(rows: &[[f64; 4]]) -> f64 {
    rows.iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |s, x| s.max(x.abs()))
}

/// Solves three rows in four unknowns by Gaussian elimination with complete pivoting:
/// every solution is z₀ + t z₁ (z₁ has a 1 in the free column). `None` if the rank is below 3
/// (a pivot below 1e-13 of the largest entry).
pub(crate) fn solve3x4(mut a: [[f64; 4]; 3], mut b: [f64; 3]) -> Option<([f64; 4], [f64; 4])> {
    let scale_ = largest_entry(&a);
    if !(scale_ > 0.0) {
        return None;
    }
    let mut col = [0usize, 1, 2, 3];
    for k in 0..3 {
        let (mut pi, mut pj, mut best) = (k, k, -1.0);
        for (i, row) in a.iter().enumerate().skip(k) {
            for j in k..4 {
                let v = row[col[j]].abs();
                if v > best {
                    best = v;
                    pi = i;
                    pj = j;
                }
            }
        }
        if !(best > 1e-13 * scale_) {
            return None;
        }
        a.swap(k, pi);
        b.swap(k, pi);
        col.swap(k, pj);
        let p = a[k][col[k]];
        for i in k + 1..3 {
            let f = a[i][col[k]] / p;
            if f != 0.0 {
                for j in k..4 {
                    a[i][col[j]] -= f * a[k][col[j]];
                }
                b[i] -= f * b[k];
            }
        }
    }
    // Back substitution for the pivot columns with the free column at 0 (z0) and 1 (z1).
    let free = col[3];
    let mut z0 = [0.0; 4];
    let mut z1 = [0.0; 4];
    z1[free] = 1.0;
    for k in (0..3).rev() {
        let mut s0 = b[k];
        let mut s1 = -a[k][free];
        for j in k + 1..3 {
            s0 -= a[k][col[j]] * z0[col[j]];
            s1 -= a[k][col[j]] * z1[col[j]];
        }
        z0[col[k]] = s0 / a[k][col[k]];
        z1[col[k]] = s1 / a[k][col[k]];
    }
    Some((z0, z1))
}

/// Solves a 4 × 4 system by Gaussian elimination with partial pivoting; `None` if singular
/// (a pivot below 1e-13 of the largest entry) or if the solution is not finite.
pub(crate) fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    let scale_ = largest_entry(&a);
    if !(scale_ > 0.0) {
        return None;
    }
    for k in 0..4 {
        let pi = (k..4)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap_or(k);
        if !(a[pi][k].abs() > 1e-13 * scale_) {
            return None;
        }
        a.swap(k, pi);
        b.swap(k, pi);
        let (top, rest) = a.split_at_mut(k + 1);
        let pivot_row = &top[k];
        for (i, row) in rest.iter_mut().enumerate() {
            let f = row[k] / pivot_row[k];
            if f != 0.0 {
                for (x, p) in row.iter_mut().zip(pivot_row).skip(k) {
                    *x -= f * p;
                }
                b[k + 1 + i] -= f * b[k];
            }
        }
    }
    let mut z = [0.0; 4];
    for k in (0..4).rev() {
        let mut s = b[k];
        for j in k + 1..4 {
            s -= a[k][j] * z[j];
        }
        z[k] = s / a[k][k];
    }
    if z.iter().all(|v| v.is_finite()) {
        Some(z)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn quadratic_roots_are_cancellation_free() {
        // t² − 2·1e8 t + 1 = 0: roots 1e8 ± sqrt(1e16 − 1).
        let [a, b] = quadratic_roots(1.0, -1e8, 1.0);
        let (a, b) = (a.unwrap(), b.unwrap());
        assert_relative_eq!(a.max(b), 2e8, max_relative = 1e-15);
        assert_relative_eq!(a.min(b), 5e-9, max_relative = 1e-15);
        assert_eq!(quadratic_roots(1.0, 0.0, 1.0), [None, None]);
        // Linear: 2·1·t + 4 = 0.
        let [a, b] = quadratic_roots(0.0, 1.0, 4.0);
        assert_eq!(a, None);
        assert_eq!(b, Some(-2.0));
    }

    #[test]
    fn complete_pivoting_handles_a_zero_leading_column() {
        // x2 = 1, x1 + x3 = 2, x0 + x3 = 0 (x3 free).
        let rows = [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 1.0],
            [1.0, 0.0, 0.0, 1.0],
        ];
        let (z0, z1) = solve3x4(rows, [1.0, 2.0, 0.0]).unwrap();
        for t in [-1.0, 0.0, 2.5] {
            let z: Vec<f64> = (0..4).map(|i| z0[i] + t * z1[i]).collect();
            assert_relative_eq!(z[2], 1.0, epsilon = 1e-15);
            assert_relative_eq!(z[1] + z[3], 2.0, epsilon = 1e-15);
            assert_relative_eq!(z[0] + z[3], 0.0, epsilon = 1e-15);
        }
        assert!(solve3x4([[1.0, 0.0, 0.0, 0.0]; 3], [1.0; 3]).is_none());
    }
}
