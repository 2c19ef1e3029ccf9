//! Two `f64` lanes, for the DEM's inner loops: two contacts (or two bodies) go through the same
//! arithmetic side by side.
//!
//! On x86-64 a lane pair is an SSE2 register (`__m128d`; SSE2 is part of the x86-64 baseline, so
//! no `target-cpu` flag is needed); elsewhere it is a plain `[f64; 2]`. Every operation is the
//! IEEE operation of each lane (no fused multiply–add, no approximate reciprocal), so a lane's
//! result has the same bits as the scalar expression it replaces.
//!
//! This module owns the lane type only; it knows nothing of contacts or bodies.

use std::ops::{Add, Neg, Sub};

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
        /// Lane-wise `a.max(b)` with `f64::max`'s rule for a NaN in `self` (the other operand
        /// wins); `other` must not be NaN.
        #[inline(always)]
        pub fn max_of_non_nan(self, other: F2) -> F2 {
            // maxpd returns its second operand when either is NaN
            F2(unsafe { _mm_max_pd(self.0, other.0) })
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
        /// `if self { a } else { +0.0 }` per lane.
        #[inline(always)]
        pub fn and(self, a: F2) -> F2 {
            F2(unsafe { _mm_and_pd(self.0, a.0) })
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

    /// Bitwise or of the lanes (of values where at most one is not +0.0, their value).
    impl std::ops::BitOr for F2 {
        type Output = F2;
        #[inline(always)]
        fn bitor(self, o: F2) -> F2 {
            F2(unsafe { _mm_or_pd(self.0, o.0) })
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
        pub fn max_of_non_nan(self, other: F2) -> F2 {
            F2([self.0[0].max(other.0[0]), self.0[1].max(other.0[1])])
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
        #[inline(always)]
        pub fn and(self, a: F2) -> F2 {
            self.select(a, F2::splat(0.0))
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

    impl std::ops::BitOr for F2 {
        type Output = F2;
        #[inline(always)]
        fn bitor(self, o: F2) -> F2 {
            let or = |a: f64, b: f64| f64::from_bits(a.to_bits() | b.to_bits());
            F2([or(self.0[0], o.0[0]), or(self.0[1], o.0[1])])
        }
    }
}

pub(crate) use imp::F2;

/// Ask for the cache line holding `*p` ahead of its use (a hint; nothing on other targets).
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults, whatever the address; SSE is part of the x86-64 baseline
    unsafe {
        std::arch::x86_64::_mm_prefetch(p as *const i8, std::arch::x86_64::_MM_HINT_T0);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Three lanes pairs: one 3-vector per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V2 {
    pub x: F2,
    pub y: F2,
    pub z: F2,
}

impl V2 {
    /// Lane 0 from `a`, lane 1 from `b`.
    #[inline(always)]
    pub fn new(a: &[f64; 3], b: &[f64; 3]) -> V2 {
        V2 {
            x: F2::new(a[0], b[0]),
            y: F2::new(a[1], b[1]),
            z: F2::new(a[2], b[2]),
        }
    }
    #[inline(always)]
    pub fn lane0(&self) -> [f64; 3] {
        [self.x.lane0(), self.y.lane0(), self.z.lane0()]
    }
    #[inline(always)]
    pub fn lane1(&self) -> [f64; 3] {
        [self.x.lane1(), self.y.lane1(), self.z.lane1()]
    }
    /// `self × o`, each component `a·b − c·d` as the scalar code writes it.
    #[inline(always)]
    pub fn cross(&self, o: &V2) -> V2 {
        V2 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// `(x·x' + y·y') + z·z'`.
    #[inline(always)]
    pub fn dot(&self, o: &V2) -> F2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn scale(&self, s: F2) -> V2 {
        V2 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl Add for V2 {
    type Output = V2;
    #[inline(always)]
    fn add(self, o: V2) -> V2 {
        V2 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for V2 {
    type Output = V2;
    #[inline(always)]
    fn sub(self, o: V2) -> V2 {
        V2 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Neg for V2 {
    type Output = V2;
    #[inline(always)]
    fn neg(self) -> V2 {
        V2 {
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
        let o = a.gt(b).and(F2::splat(3.0)) | a.lt(b).and(F2::splat(4.0));
        assert_eq!((o.lane0(), o.lane1()), (3.0, 4.0));
        let z = a.gt(b).zero_or(F2::new(-1.0, -2.0));
        assert_eq!((z.lane0().to_bits(), z.lane1()), (0.0f64.to_bits(), -2.0));
        assert_eq!(a.eq(F2::new(1.5, 0.0)).bits(), 0b01);
        let m = F2::new(f64::NAN, 1.0).max_of_non_nan(F2::new(2.0, 0.5));
        assert_eq!((m.lane0(), m.lane1()), (2.0, 1.0));
    }
}
