//! Minimal 3-vector arithmetic with a fixed evaluation order.
//!
//! Yade's geometry goes through CGAL's `Simple_cartesian<double>` (dot products and squared
//! lengths summed left to right, cross products in the textbook component order). The kernels
//! that must agree with Yade to the last bits use these functions, never a library whose
//! summation order could change.

/// A point or vector.
pub type Vec3 = [f64; 3];

#[inline]
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn scale(a: &Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Component-wise division, as CGAL's `Vector_3 / FT`.
#[inline]
pub fn div(a: &Vec3, s: f64) -> Vec3 {
    [a[0] / s, a[1] / s, a[2] / s]
}

/// `a·b`, summed left to right.
#[inline]
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `|a|²`, summed left to right.
#[inline]
pub fn norm2(a: &Vec3) -> f64 {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

#[inline]
pub fn norm(a: &Vec3) -> f64 {
    norm2(a).sqrt()
}

/// `a × b` in CGAL's component order.
#[inline]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `|a − b|²`.
#[inline]
pub fn dist2(a: &Vec3, b: &Vec3) -> f64 {
    norm2(&sub(a, b))
}

/// `a·b` as Eigen 3 sums a fixed-size 3-vector: `a0·b0 + (a1·b1 + a2·b2)` (its unrolled
/// reduction splits the range in halves). Yade's `Vector3r` arithmetic goes through this.
#[inline]
pub fn dot_eigen(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + (a[1] * b[1] + a[2] * b[2])
}

/// `|a|²` in Eigen's summation order (see [`dot_eigen`]).
#[inline]
pub fn norm2_eigen(a: &Vec3) -> f64 {
    a[0] * a[0] + (a[1] * a[1] + a[2] * a[2])
}
