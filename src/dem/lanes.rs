//! `f64` lanes for the DEM's inner loops: four contacts (or four bodies) go through the same
//! arithmetic side by side.
//!
//! [`F2`] is two lanes: on x86-64 an SSE2 register (`__m128d`; SSE2 is part of the x86-64
//! baseline, so no `target-cpu` flag is needed); elsewhere a plain `[f64; 2]`. Four lanes come in
//! two kinds: [`F4Avx`], one AVX register, for code compiled with AVX where the CPU has it
//! ([`has_avx`], checked at run time), and [`F4`], two `F2` side by side, everywhere else. Every
//! operation is the IEEE operation of each lane (no fused multiply–add, no approximate
//! reciprocal), so a lane's result has the same bits as the scalar expression it replaces,
//! whichever lane type computes it. [`Lanes`] is what the contact law needs of a lane type;
//! [`Vl`] is a 3-vector of lanes.
//!
//! This module owns the lane types only; it knows nothing of contacts or bodies.

use std::ops::{Add, Div, Mul, Neg, Sub};

#[cfg(target_arch = "x86_64")]
mod imp {
    use std::arch::x86_64::*;

    /// Two `f64` lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F2(pub(super) __m128d);

    // SAFETY (every `unsafe` block in this module): the intrinsics are SSE2, which every x86-64
    // CPU has and the x86-64 target enables by default; the pointer loads and stores read or
    // write one `f64` each through a valid reference.
    impl F2 {
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> F2 {
            F2(unsafe { _mm_set_pd(b, a) })
        }
        #[inline(always)]
        pub fn splat(a: f64) -> F2 {
            F2(unsafe { _mm_set1_pd(a) })
        }
        #[inline(always)]
        pub fn lane0(self) -> f64 {
            unsafe { _mm_cvtsd_f64(self.0) }
        }
        #[inline(always)]
        pub fn lane1(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
        }
        #[inline(always)]
        pub fn sqrt(self) -> F2 {
            F2(unsafe { _mm_sqrt_pd(self.0) })
        }
        /// Lane mask of `self > other`.
        #[inline(always)]
        pub fn gt(self, other: F2) -> Mask2 {
            Mask2(unsafe { _mm_cmpgt_pd(self.0, other.0) })
        }
        /// Lane mask of `self < other`.
        #[inline(always)]
        pub fn lt(self, other: F2) -> Mask2 {
            Mask2(unsafe { _mm_cmplt_pd(self.0, other.0) })
        }
        /// Lane mask of `self == other`.
        #[inline(always)]
        pub fn eq(self, other: F2) -> Mask2 {
            Mask2(unsafe { _mm_cmpeq_pd(self.0, other.0) })
        }
    }

    /// A per-lane condition.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask2(__m128d);

    impl Mask2 {
        /// Bit k set when lane k is true.
        #[inline(always)]
        pub fn bits(self) -> u32 {
            unsafe { _mm_movemask_pd(self.0) as u32 }
        }
        /// `if self { a } else { b }` per lane.
        #[inline(always)]
        pub fn select(self, a: F2, b: F2) -> F2 {
            unsafe {
                F2(_mm_or_pd(
                    _mm_and_pd(self.0, a.0),
                    _mm_andnot_pd(self.0, b.0),
                ))
            }
        }
        /// `if self { +0.0 } else { a }` per lane.
        #[inline(always)]
        pub fn zero_or(self, a: F2) -> F2 {
            F2(unsafe { _mm_andnot_pd(self.0, a.0) })
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl std::ops::$tr for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    binop!(Add, add, _mm_add_pd);
    binop!(Sub, sub, _mm_sub_pd);
    binop!(Mul, mul, _mm_mul_pd);
    binop!(Div, div, _mm_div_pd);

    impl std::ops::Neg for F2 {
        type Output = F2;
        #[inline(always)]
        fn neg(self) -> F2 {
            F2(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    /// Two `f64` lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F2(pub(super) [f64; 2]);

    impl F2 {
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> F2 {
            F2([a, b])
        }
        #[inline(always)]
        pub fn splat(a: f64) -> F2 {
            F2([a, a])
        }
        #[inline(always)]
        pub fn lane0(self) -> f64 {
            self.0[0]
        }
        #[inline(always)]
        pub fn lane1(self) -> f64 {
            self.0[1]
        }
        #[inline(always)]
        pub fn sqrt(self) -> F2 {
            F2([self.0[0].sqrt(), self.0[1].sqrt()])
        }
        #[inline(always)]
        pub fn gt(self, other: F2) -> Mask2 {
            Mask2([self.0[0] > other.0[0], self.0[1] > other.0[1]])
        }
        #[inline(always)]
        pub fn lt(self, other: F2) -> Mask2 {
            Mask2([self.0[0] < other.0[0], self.0[1] < other.0[1]])
        }
        #[inline(always)]
        pub fn eq(self, other: F2) -> Mask2 {
            Mask2([self.0[0] == other.0[0], self.0[1] == other.0[1]])
        }
    }

    /// A per-lane condition.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask2([bool; 2]);

    impl Mask2 {
        #[inline(always)]
        pub fn bits(self) -> u32 {
            self.0[0] as u32 | (self.0[1] as u32) << 1
        }
        #[inline(always)]
        pub fn select(self, a: F2, b: F2) -> F2 {
            F2([
                if self.0[0] { a.0[0] } else { b.0[0] },
                if self.0[1] { a.0[1] } else { b.0[1] },
            ])
        }
        #[inline(always)]
        pub fn zero_or(self, a: F2) -> F2 {
            self.select(F2::splat(0.0), a)
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $op:tt) => {
            impl std::ops::$tr for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2([self.0[0] $op o.0[0], self.0[1] $op o.0[1]])
                }
            }
        };
    }
    binop!(Add, add, +);
    binop!(Sub, sub, -);
    binop!(Mul, mul, *);
    binop!(Div, div, /);

    impl std::ops::Neg for F2 {
        type Output = F2;
        #[inline(always)]
        fn neg(self) -> F2 {
            F2([-self.0[0], -self.0[1]])
        }
    }
}

pub(crate) use imp::{Mask2, F2};

pub(crate) use crate::prefetch::prefetch;

/// `N` `f64` lanes and a per-lane condition: what the contact law needs of a lane type.
pub(crate) trait Lanes<const N: usize>:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Copy;
    /// Lane k is `f(k)` (no array in between: each value goes into its lane).
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    #[cfg(test)]
    fn from_array(a: [f64; N]) -> Self {
        Self::from_fn(|k| a[k])
    }
    fn to_array(self) -> [f64; N];
    fn splat(a: f64) -> Self;
    fn sqrt(self) -> Self;
    fn gt(self, other: Self) -> Self::Mask;
    fn lt(self, other: Self) -> Self::Mask;
    fn eq(self, other: Self) -> Self::Mask;
    /// Bit k set when lane k of `m` is true.
    fn bits(m: Self::Mask) -> u32;
    /// `if m { a } else { b }` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `if m { +0.0 } else { a }` per lane.
    fn zero_or(m: Self::Mask, a: Self) -> Self;
}

/// Four `f64` lanes in one AVX register (`__m256d`), for code compiled with AVX enabled (a
/// `#[target_feature(enable = "avx")]` function, called only where the CPU has AVX; the
/// operations here are inlined into it).
#[cfg(target_arch = "x86_64")]
mod avx4 {
    use super::*;
    use std::arch::x86_64::*;

    // SAFETY (every `unsafe` block in this module): the intrinsics are AVX, and an `F4Avx`
    // value exists only in code that runs on a CPU with AVX (see the module doc).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F4Avx(__m256d);
    macro_rules! b4 {
        ($tr:ident, $f:ident, $i:ident) => {
            impl $tr for F4Avx {
                type Output = F4Avx;
                #[inline(always)]
                fn $f(self, o: F4Avx) -> F4Avx {
                    F4Avx(unsafe { $i(self.0, o.0) })
                }
            }
        };
    }
    b4!(Add, add, _mm256_add_pd);
    b4!(Sub, sub, _mm256_sub_pd);
    b4!(Mul, mul, _mm256_mul_pd);
    b4!(Div, div, _mm256_div_pd);
    impl Neg for F4Avx {
        type Output = F4Avx;
        #[inline(always)]
        fn neg(self) -> F4Avx {
            F4Avx(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }
    impl Lanes<4> for F4Avx {
        type Mask = __m256d;
        #[inline(always)]
        fn from_fn(mut f: impl FnMut(usize) -> f64) -> F4Avx {
            let (a, b, c, d) = (f(0), f(1), f(2), f(3));
            F4Avx(unsafe { _mm256_set_pd(d, c, b, a) })
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn splat(a: f64) -> F4Avx {
            F4Avx(unsafe { _mm256_set1_pd(a) })
        }
        #[inline(always)]
        fn sqrt(self) -> F4Avx {
            F4Avx(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn gt(self, o: F4Avx) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn lt(self, o: F4Avx) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: F4Avx) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn bits(m: __m256d) -> u32 {
            unsafe { _mm256_movemask_pd(m) as u32 }
        }
        #[inline(always)]
        fn select(m: __m256d, a: F4Avx, b: F4Avx) -> F4Avx {
            F4Avx(unsafe { _mm256_blendv_pd(b.0, a.0, m) })
        }
        #[inline(always)]
        fn zero_or(m: __m256d, a: F4Avx) -> F4Avx {
            F4Avx(unsafe { _mm256_andnot_pd(m, a.0) })
        }
    }
}
#[cfg(target_arch = "x86_64")]
pub(crate) use avx4::F4Avx;

/// Whether this CPU runs [`F4Avx`] code.
pub(crate) fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx");
    #[cfg(not(target_arch = "x86_64"))]
    return false;
}

/// Four `f64` lanes: lanes 0–1 in the first [`F2`], 2–3 in the second.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F4(F2, F2);

macro_rules! f4_binop {
    ($tr:ident, $f:ident) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                F4($tr::$f(self.0, o.0), $tr::$f(self.1, o.1))
            }
        }
    };
}
f4_binop!(Add, add);
f4_binop!(Sub, sub);
f4_binop!(Mul, mul);
f4_binop!(Div, div);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4(-self.0, -self.1)
    }
}

impl Lanes<4> for F4 {
    type Mask = (Mask2, Mask2);
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> F4 {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        F4(F2::new(a, b), F2::new(c, d))
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [
            self.0.lane0(),
            self.0.lane1(),
            self.1.lane0(),
            self.1.lane1(),
        ]
    }
    #[inline(always)]
    fn splat(a: f64) -> F4 {
        F4(F2::splat(a), F2::splat(a))
    }
    #[inline(always)]
    fn sqrt(self) -> F4 {
        F4(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn gt(self, o: F4) -> Self::Mask {
        (self.0.gt(o.0), self.1.gt(o.1))
    }
    #[inline(always)]
    fn lt(self, o: F4) -> Self::Mask {
        (self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn eq(self, o: F4) -> Self::Mask {
        (self.0.eq(o.0), self.1.eq(o.1))
    }
    #[inline(always)]
    fn bits(m: Self::Mask) -> u32 {
        m.0.bits() | m.1.bits() << 2
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: F4, b: F4) -> F4 {
        F4(m.0.select(a.0, b.0), m.1.select(a.1, b.1))
    }
    #[inline(always)]
    fn zero_or(m: Self::Mask, a: F4) -> F4 {
        F4(m.0.zero_or(a.0), m.1.zero_or(a.1))
    }
}

/// One 3-vector per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vl<L> {
    pub x: L,
    pub y: L,
    pub z: L,
}

impl<L> Vl<L> {
    /// Lane k from the 3-vector `a[idx[k]]`.
    ///
    /// # Safety
    /// `a` must be valid for the elements `idx`.
    #[inline(always)]
    pub unsafe fn gather<const N: usize>(a: *const nalgebra::Vector3<f64>, idx: [usize; N]) -> Self
    where
        L: Lanes<N>,
    {
        let p = |k: usize| &*a.add(idx[k]);
        Vl {
            x: L::from_fn(|k| p(k).x),
            y: L::from_fn(|k| p(k).y),
            z: L::from_fn(|k| p(k).z),
        }
    }
}

impl<L: Copy + Add<Output = L> + Sub<Output = L> + Mul<Output = L>> Vl<L> {
    /// `self × o`, each component `a·b − c·d` as the scalar code writes it.
    #[inline(always)]
    pub fn cross(&self, o: &Vl<L>) -> Vl<L> {
        Vl {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// `(x·x' + y·y') + z·z'`.
    #[inline(always)]
    pub fn dot(&self, o: &Vl<L>) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn scale(&self, s: L) -> Vl<L> {
        Vl {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl<L: Add<Output = L>> Add for Vl<L> {
    type Output = Vl<L>;
    #[inline(always)]
    fn add(self, o: Vl<L>) -> Vl<L> {
        Vl {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<L: Sub<Output = L>> Sub for Vl<L> {
    type Output = Vl<L>;
    #[inline(always)]
    fn sub(self, o: Vl<L>) -> Vl<L> {
        Vl {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<L: Neg<Output = L>> Neg for Vl<L> {
    type Output = Vl<L>;
    #[inline(always)]
    fn neg(self) -> Vl<L> {
        Vl {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_the_scalar_operations() {
        let (a, b) = (F2::new(1.5, -2.25), F2::new(0.1, 3.0));
        let pairs = [
            ((a + b).lane0(), 1.5 + 0.1),
            ((a + b).lane1(), -2.25 + 3.0),
            ((a - b).lane1(), -2.25 - 3.0),
            ((a * b).lane0(), 1.5 * 0.1),
            ((a / b).lane0(), 1.5 / 0.1),
            ((a / b).lane1(), -2.25 / 3.0),
            ((-a).lane1(), 2.25),
            (b.sqrt().lane0(), 0.1f64.sqrt()),
        ];
        for (lane, scalar) in pairs {
            assert_eq!(lane.to_bits(), scalar.to_bits());
        }
        assert_eq!(a.gt(b).bits(), 0b01);
        assert_eq!(a.lt(b).bits(), 0b10);
        let s = a.gt(b).select(F2::splat(7.0), F2::splat(9.0));
        assert_eq!((s.lane0(), s.lane1()), (7.0, 9.0));
        let z = a.gt(b).zero_or(F2::new(-1.0, -2.0));
        assert_eq!((z.lane0().to_bits(), z.lane1()), (0.0f64.to_bits(), -2.0));
        assert_eq!(a.eq(F2::new(1.5, 0.0)).bits(), 0b01);
    }

    /// Every operation of a four-lane type against the scalar operation, lane by lane.
    #[inline(always)]
    fn four_lanes_are_the_scalar_operations<L: Lanes<4>>() {
        let a = [1.5, -2.25, 0.1, 7.0];
        let b = [0.1, 3.0, 0.1, -0.5];
        let (la, lb) = (L::from_array(a), L::from_array(b));
        type Scalar = fn(f64, f64) -> f64;
        let ops: [(L, Scalar); 5] = [
            (la + lb, |x, y| x + y),
            (la - lb, |x, y| x - y),
            (la * lb, |x, y| x * y),
            (la / lb, |x, y| x / y),
            (-la, |x, _| -x),
        ];
        for (lanes, scalar) in ops {
            for (k, v) in lanes.to_array().iter().enumerate() {
                assert_eq!(v.to_bits(), scalar(a[k], b[k]).to_bits());
            }
        }
        for (k, v) in lb.sqrt().to_array().iter().enumerate() {
            assert_eq!(v.to_bits(), b[k].sqrt().to_bits());
        }
        assert_eq!(L::bits(la.gt(lb)), 0b1001);
        assert_eq!(L::bits(la.lt(lb)), 0b0010);
        assert_eq!(L::bits(la.eq(lb)), 0b0100);
        let s = L::select(la.gt(lb), L::splat(7.0), L::splat(9.0)).to_array();
        assert_eq!(s, [7.0, 9.0, 9.0, 7.0]);
        let z = L::zero_or(la.gt(lb), la).to_array();
        assert_eq!(
            z.map(f64::to_bits),
            [0.0, -2.25, 0.1, 0.0].map(f64::to_bits)
        );
    }

    #[test]
    fn four_lanes_are_the_scalar_operations_on_both_types() {
        four_lanes_are_the_scalar_operations::<F4>();
        #[cfg(target_arch = "x86_64")]
        if has_avx() {
            #[target_feature(enable = "avx")]
            fn avx() {
                four_lanes_are_the_scalar_operations::<F4Avx>();
            }
            // SAFETY: the CPU has AVX
            unsafe { avx() };
        }
    }
}
