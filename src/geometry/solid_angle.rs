//! Solid angle of the trihedron at an apex spanned by three points (Van Oosterom–Strackee).

use super::vec3::{sub, Vec3};

/// Solid angle at `apex` of the trihedron towards `p1, p2, p3`, as Yade's
/// `Network::fastSolidAngle`: `|2·atan(det / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|))|`
/// with plain `atan`, so a trihedron wider than a hemisphere comes back as 2π − Ω
/// (docs/yade-2pfv.md §2.2).
pub fn solid_angle_yade(apex: &Vec3, p1: &Vec3, p2: &Vec3, p3: &Vec3) -> f64 {
    let (num, den) = terms(&sub(p1, apex), &sub(p2, apex), &sub(p3, apex));
    (2.0 * (num / den).atan()).abs()
}

/// Solid angle of the trihedron spanned by the directions `a, b, c` (any lengths), with
/// `atan2`, so it is right over the whole range [0, 2π) of a trihedral angle.
pub fn solid_angle(a: &Vec3, b: &Vec3, c: &Vec3) -> f64 {
    let (num, den) = terms(a, b, c);
    2.0 * num.abs().atan2(den)
}

/// Numerator (the determinant [a b c]) and denominator of the Van Oosterom–Strackee tangent,
/// in Yade's operation order (columns a, b, c of a 3×3 matrix).
fn terms(a: &Vec3, b: &Vec3, c: &Vec3) -> (f64, f64) {
    // m[row][col]: columns are a, b, c.
    let m = [[a[0], b[0], c[0]], [a[1], b[1], c[1]], [a[2], b[2], c[2]]];
    let det = m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        + m[1][0] * (m[2][1] * m[0][2] - m[0][1] * m[2][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2]);
    let na = (m[0][0] * m[0][0] + m[1][0] * m[1][0] + m[2][0] * m[2][0]).sqrt();
    let nb = (m[0][1] * m[0][1] + m[1][1] * m[1][1] + m[2][1] * m[2][1]).sqrt();
    let nc = (m[0][2] * m[0][2] + m[1][2] * m[1][2] + m[2][2] * m[2][2]).sqrt();
    let ab = m[0][0] * m[0][1] + m[1][0] * m[1][1] + m[2][0] * m[2][1];
    let ac = m[0][0] * m[0][2] + m[1][0] * m[1][2] + m[2][0] * m[2][2];
    let bc = m[0][1] * m[0][2] + m[1][1] * m[1][2] + m[2][1] * m[2][2];
    (det, na * nb * nc + ab * nc + ac * nb + bc * na)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn octant_is_an_eighth_of_the_sphere() {
        let o = [0.0; 3];
        let w = solid_angle_yade(&o, &[1.0, 0.0, 0.0], &[0.0, 2.0, 0.0], &[0.0, 0.0, 3.0]);
        assert_relative_eq!(w, PI / 2.0, max_relative = 1e-15);
        let e = solid_angle(&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]);
        assert_relative_eq!(e, PI / 2.0, max_relative = 1e-15);
    }

    #[test]
    fn wide_trihedron_differs_between_atan_and_atan2() {
        // Three directions slightly below the equator span a trihedron wider than π
        // steradians (a quarter of the sphere); plain atan folds it back to 2π − Ω.
        let z = -0.2f64;
        let d = |t: f64| [t.cos(), t.sin(), z];
        let (a, b, c) = (d(0.0), d(2.0 * PI / 3.0), d(4.0 * PI / 3.0));
        let exact = solid_angle(&a, &b, &c);
        assert!(exact > PI && exact < 2.0 * PI, "wider than π: {exact}");
        let yade = solid_angle_yade(&[0.0; 3], &a, &b, &c);
        assert_relative_eq!(yade, 2.0 * PI - exact, max_relative = 1e-12);
    }

    #[test]
    fn invariant_under_scaling_and_permutation() {
        let a = [0.3, -0.2, 0.9];
        let b = [0.1, 0.8, 0.2];
        let c = [-0.7, 0.1, 0.4];
        let w = solid_angle(&a, &b, &c);
        assert_relative_eq!(solid_angle(&b, &c, &a), w, max_relative = 1e-14);
        assert_relative_eq!(solid_angle(&c, &b, &a), w, max_relative = 1e-14);
        let s = |v: &Vec3, k: f64| [v[0] * k, v[1] * k, v[2] * k];
        assert_relative_eq!(
            solid_angle(&s(&a, 1e-6), &s(&b, 1e3), &s(&c, 7.0)),
            w,
            max_relative = 1e-14
        );
    }
}
