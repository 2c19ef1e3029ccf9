//! Radius of the circle, in the plane of three sphere centres, externally tangent to the three
//! great circles (docs/yade-2pfv.md §4.1).

use super::vec3::{cross, div, dot, norm2, sub, Vec3};

/// Yade's `computeEffectiveRadiusByPosRadius`, to the bit: the frame x̂ = (B−A)/|B−A|,
/// ŷ = x̂×(x̂×(C−A)) normalised, elimination of the tangency point, and the root
/// `(−b + sqrt(b² − 4ac)) / 2a` of the resulting quadratic. A negative discriminant gives NaN
/// (Yade prints "NEGATIVE DETERMINANT"). With a wall's huge sphere among the three, this
/// suffers cancellation of order (R/L)²·ε; the operation order here is Yade's (CGAL's
/// left-to-right dot products, component-wise division), so the result is still bitwise
/// Yade's.
pub fn inscribed_radius_yade(pa: &Vec3, ra: f64, pb: &Vec3, rb: f64, pc: &Vec3, rc: f64) -> f64 {
    let bv = sub(pb, pa);
    let x = div(&bv, norm2(&bv).sqrt());
    let cv = sub(pc, pa);
    let z = cross(&x, &cv);
    let y = cross(&x, &z);
    let y = div(&y, norm2(&y).sqrt());
    let b0 = dot(&bv, &x);
    let b1 = dot(&bv, &y);
    let c0 = dot(&cv, &x);
    let c1 = dot(&cv, &y);
    let a_ = ((ra * ra) * (1.0 - c0 / b0) + ((rb * rb * c0) / b0) - rc * rc + c0 * c0 + c1 * c1
        - ((b0 * b0 + b1 * b1) * c0 / b0))
        / (2.0 * c1 - 2.0 * b1 * c0 / b0);
    let bb = (ra - rc - ((ra - rb) * c0 / b0)) / (c1 - b1 * c0 / b0);
    let cc = (ra * ra - rb * rb + b0 * b0 + b1 * b1) / (2.0 * b0);
    let d = (ra - rb) / b0;
    let e = b1 / b0;
    let f = cc * cc + (e * e) * (a_ * a_) - 2.0 * cc * e * a_;
    let c = -f - a_ * a_ + ra * ra;
    let b = 2.0 * ra - 2.0 * (d - bb * e) * (cc - e * a_) - 2.0 * a_ * bb;
    let dbe = d - bb * e;
    let a = 1.0 - dbe * dbe - bb * bb;
    (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
}

/// `computeEffRcByPosRadius` of TwoPhaseFlowEngine: the inscribed radius with negative values
/// mapped to the absolute constant 1e-10 (NaN passes through).
pub fn inscribed_radius_for_msp(pa: &Vec3, ra: f64, pb: &Vec3, rb: f64, pc: &Vec3, rc: f64) -> f64 {
    let r = inscribed_radius_yade(pa, ra, pb, rb, pc, rc);
    if r < 0.0 {
        1.0e-10
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Three equal spheres of radius 1 at the corners of an equilateral triangle of side s.
    fn equilateral(s: f64) -> [Vec3; 3] {
        [
            [0.0, 0.0, 0.0],
            [s, 0.0, 0.0],
            [s / 2.0, s * 3f64.sqrt() / 2.0, 0.0],
        ]
    }

    #[test]
    fn reference_values_of_yade() {
        // The table of docs/yade-2pfv.md §4.2, inscribed column (Yade 2023.02a
        // getEffRcByPosRadius).
        let cases = [
            (2.0, 0.154700538379251),
            (2.1, 0.212435565298214),
            (1.95, 0.125833024919770),
        ];
        for (s, expected) in cases {
            let [a, b, c] = equilateral(s);
            let r = inscribed_radius_yade(&a, 1.0, &b, 1.0, &c, 1.0);
            assert_relative_eq!(r, expected, max_relative = 1e-14);
            // Circumradius of the centres minus the sphere radius.
            assert_relative_eq!(r, s / 3f64.sqrt() - 1.0, max_relative = 1e-12);
        }
    }

    #[test]
    fn permutation_changes_only_last_digits() {
        let a = [0.1, 0.2, 0.3];
        let b = [1.3, 0.1, 0.2];
        let c = [0.5, 1.2, -0.1];
        let r = inscribed_radius_yade(&a, 0.4, &b, 0.55, &c, 0.3);
        for (p, q, s, rp, rq, rs) in [
            (b, c, a, 0.55, 0.3, 0.4),
            (c, a, b, 0.3, 0.4, 0.55),
            (b, a, c, 0.55, 0.4, 0.3),
        ] {
            assert_relative_eq!(
                inscribed_radius_yade(&p, rp, &q, rq, &s, rs),
                r,
                max_relative = 1e-13
            );
        }
    }
}
