//! Yade's `NewtonIntegrator` for spheres: leapfrog with Cundall's non-viscous damping, four
//! spheres at a time with the arithmetic of the one-sphere reference ([`sphere_scalar`]), so
//! every path gives the same bits: AVX registers over the arrays as they lie in memory
//! ([`integrate_flat`]) where the CPU has AVX, else [`F4`] lanes ([`integrate_lanes`]).
//!
//! It owns the update of positions and velocities of one run of spheres, and the maxima the
//! neighbour lists need (displacement since the last rebuild, speed); the walls, the time step
//! and the neighbour lists are the engine's.

#[cfg(target_arch = "x86_64")]
use super::lanes::has_avx;
use super::lanes::{Lanes, Vl, F4};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The arrays of all spheres, as raw pointers, so that tasks can integrate disjoint runs of
/// them (see [`integrate_range`]).
#[derive(Clone, Copy)]
pub(crate) struct Spheres {
    pub pos: *mut V3,
    pub vel: *mut V3,
    pub ang_vel: *mut V3,
    /// The contact force and torque sums; with `perm`, the permanent ones are added to them
    /// here (the integrator reads them anyway), so they hold the totals after the step.
    pub force: *mut V3,
    pub torque: *mut V3,
    pub perm: bool,
    pub perm_force: *const V3,
    pub perm_torque: *const V3,
    pub mass: *const f64,
    pub inertia: *const f64,
    pub ref_pos: *const V3,
    /// Kinematic spheres: they move with their velocity only.
    pub fixed: *const bool,
}

// SAFETY: `integrate_range` touches only the spheres it is given, and its callers give
// different threads different spheres
unsafe impl Send for Spheres {}
unsafe impl Sync for Spheres {}

/// Step constants.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Leapfrog {
    pub dt: f64,
    pub damping: f64,
    pub gravity: [f64; 3],
}

/// Cundall's damping of one component: `a (1 − d·sign(a (v + ½ dt a)))`.
#[inline(always)]
fn damp(a: f64, v: f64, half_dt: f64, damping: f64) -> f64 {
    let s = a * (v + half_dt * a);
    a * (1.0 - damping * sign(s))
}

/// Yade's `Mathr::Sign`: −1, 0 or 1.
#[inline(always)]
fn sign(x: f64) -> f64 {
    ((x > 0.0) as i64 - (x < 0.0) as i64) as f64
}

/// What one sphere's step reads besides its state.
#[derive(Clone, Copy)]
struct Load {
    force: V3,
    torque: V3,
    mass: f64,
    inertia: f64,
    ref_pos: V3,
    fixed: bool,
}

impl Load {
    /// Sphere b's, its permanent force and torque added to its sums first with `PERM`.
    ///
    /// # Safety
    /// `b` must be a sphere of `s`.
    #[inline(always)]
    unsafe fn of<const PERM: bool>(s: &Spheres, b: usize) -> Load {
        let (f, t) = (&mut *s.force.add(b), &mut *s.torque.add(b));
        if PERM {
            *f += *s.perm_force.add(b);
            *t += *s.perm_torque.add(b);
        }
        Load {
            force: *f,
            torque: *t,
            mass: *s.mass.add(b),
            inertia: *s.inertia.add(b),
            ref_pos: *s.ref_pos.add(b),
            fixed: *s.fixed.add(b),
        }
    }
}

/// One sphere (the reference): `a = F/m + g`, damped per component, `v += dt a`; the same for
/// rotations with `T/I`; `x += dt v`. A kinematic sphere only moves. Returns `|x − x_ref|²`.
#[inline(always)]
fn sphere_scalar(c: &Leapfrog, l: &Load, x: &mut V3, v: &mut V3, w: &mut V3) -> f64 {
    let dt = c.dt;
    let half_dt = 0.5 * dt;
    if !l.fixed {
        for k in 0..3 {
            let a = damp(l.force[k] / l.mass + c.gravity[k], v[k], half_dt, c.damping);
            v[k] += a * dt;
            let alpha = damp(l.torque[k] / l.inertia, w[k], half_dt, c.damping);
            w[k] += alpha * dt;
        }
    }
    *x += *v * dt;
    (*x - l.ref_pos).norm_squared()
}

/// Cundall's damping on lanes: the factor `1 − d·sign(s)` is `1 + (−d)`, `1 + d` or `1 + 0`,
/// the same roundings as the scalar expression's.
#[inline(always)]
fn damp_lanes<L: Lanes<N>, const N: usize>(a: L, v: L, half_dt: L, damping: L) -> L {
    let s = a * (v + half_dt * a);
    let zero = L::splat(0.0);
    let term = L::select(s.gt(zero), -damping, L::select(s.lt(zero), damping, zero));
    a * (L::splat(1.0) + term)
}

/// `a[b[k]]` from lane k.
///
/// # Safety
/// `a` must be valid for the elements `b`.
#[inline(always)]
unsafe fn scatter<L: Lanes<N>, const N: usize>(v: &Vl<L>, a: *mut V3, b: [usize; N]) {
    let (x, y, z) = (v.x.to_array(), v.y.to_array(), v.z.to_array());
    for l in 0..N {
        *a.add(b[l]) = V3::new(x[l], y[l], z[l]);
    }
}

/// A running maximum on lanes: `x` where `x > m`, else `m` (a NaN `x` is passed over, as
/// `f64::max` does).
#[inline(always)]
fn lane_max<L: Lanes<N>, const N: usize>(x: L, m: L) -> L {
    L::select(x.gt(m), x, m)
}

/// Maxima over a run of spheres after a step, each at least 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct RunMaxima {
    /// `|x − x_ref|²`.
    pub dx2: f64,
    /// `|v|²` (the velocity the spheres have just moved with).
    pub v2: f64,
}

impl RunMaxima {
    pub fn max(self, o: RunMaxima) -> RunMaxima {
        RunMaxima {
            dx2: self.dx2.max(o.dx2),
            v2: self.v2.max(o.v2),
        }
    }
}

/// Integrate spheres `lo..hi` of `s`, four at a time; returns their maxima. Each sphere gets
/// the bits of [`sphere_scalar`], whatever the path: where the CPU has AVX, [`integrate_flat`]
/// (the arrays as they lie in memory); elsewhere [`integrate_lanes`] on [`F4`] lanes.
///
/// # Safety
/// `lo..hi` must be spheres of `s`, and nothing else may read or write their entries
/// meanwhile.
#[inline(always)]
pub(crate) unsafe fn integrate_range(c: &Leapfrog, s: &Spheres, lo: usize, hi: usize) -> RunMaxima {
    #[cfg(target_arch = "x86_64")]
    if has_avx() {
        return if s.perm {
            integrate_flat::<true>(c, s, lo, hi)
        } else {
            integrate_flat::<false>(c, s, lo, hi)
        };
    }
    if s.perm {
        integrate_lanes::<F4, true>(c, s, lo, hi)
    } else {
        integrate_lanes::<F4, false>(c, s, lo, hi)
    }
}

/// Spheres `lo..hi`, four at a time with the arrays read as they lie in memory: the three
/// components of four spheres are twelve consecutive numbers, three AVX registers, and every
/// operation of a step is per component, so no lane needs moving but the masses, the moments
/// of inertia and gravity (spread to the components' pattern) and the squares summed per
/// sphere for the maxima. Four spheres at a time also share the six divisions per sphere
/// between four lanes (an AVX division takes the time of a two-lane one).
///
/// # Safety
/// As [`integrate_range`]; the CPU must have AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn integrate_flat<const PERM: bool>(
    c: &Leapfrog,
    s: &Spheres,
    lo: usize,
    hi: usize,
) -> RunMaxima {
    use std::arch::x86_64::*;
    // a 4-lane vector from its lanes in order
    let v4 = |a: f64, b: f64, c: f64, d: f64| _mm256_set_pd(d, c, b, a);
    // per sphere k of four, its value on its three components: (p0 p0 p0 p1), (p1 p1 p2 p2),
    // (p2 p3 p3 p3)
    let spread = |p: *const f64| -> [__m256d; 3] {
        let (a, b) = (_mm_loadu_pd(p), _mm_loadu_pd(p.add(2)));
        let pair = |l: __m128d, h: __m128d| _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(l), h);
        [
            pair(_mm_unpacklo_pd(a, a), a),
            pair(_mm_unpackhi_pd(a, a), _mm_unpacklo_pd(b, b)),
            pair(b, _mm_unpackhi_pd(b, b)),
        ]
    };
    let load = |p: *const V3, b: usize| -> [__m256d; 3] {
        let f = (p as *const f64).add(3 * b);
        [
            _mm256_loadu_pd(f),
            _mm256_loadu_pd(f.add(4)),
            _mm256_loadu_pd(f.add(8)),
        ]
    };
    let store = |p: *mut V3, b: usize, v: &[__m256d; 3]| {
        let f = (p as *mut f64).add(3 * b);
        for (q, v) in v.iter().enumerate() {
            _mm256_storeu_pd(f.add(4 * q), *v);
        }
    };
    // per sphere of four, (x² + y²) + z² of the components `d`
    let norms = |d: &[__m256d; 3]| -> __m256d {
        let sq = [
            _mm256_mul_pd(d[0], d[0]),
            _mm256_mul_pd(d[1], d[1]),
            _mm256_mul_pd(d[2], d[2]),
        ];
        // sq: (x0 y0 z0 x1) (y1 z1 x2 y2) (z2 x3 y3 z3)
        let t0 = _mm256_blend_pd::<0b1100>(sq[0], sq[1]); // x0 y0 x2 y2
        let t1 = _mm256_permute2f128_pd::<0x21>(sq[0], sq[2]); // z0 x1 z2 x3
        let t2 = _mm256_blend_pd::<0b1100>(sq[1], sq[2]); // y1 z1 y3 z3
        let x = _mm256_blend_pd::<0b1010>(t0, t1);
        let y = _mm256_shuffle_pd::<0b0101>(t0, t2);
        let z = _mm256_blend_pd::<0b1010>(t1, t2);
        _mm256_add_pd(_mm256_add_pd(x, y), z)
    };
    let dt = _mm256_set1_pd(c.dt);
    let half_dt = _mm256_set1_pd(0.5 * c.dt);
    let (damping, minus_damping) = (_mm256_set1_pd(c.damping), _mm256_set1_pd(-c.damping));
    let (zero, one) = (_mm256_setzero_pd(), _mm256_set1_pd(1.0));
    let [gx, gy, gz] = c.gravity;
    let gravity = [v4(gx, gy, gz, gx), v4(gy, gz, gx, gy), v4(gz, gx, gy, gz)];
    // Cundall's damping, as `damp_lanes`
    let damp = |a: __m256d, v: __m256d| {
        let s = _mm256_mul_pd(a, _mm256_add_pd(v, _mm256_mul_pd(half_dt, a)));
        let neg = _mm256_cmp_pd::<_CMP_LT_OQ>(s, zero);
        let term = _mm256_blendv_pd(zero, damping, neg);
        let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(s, zero);
        let term = _mm256_blendv_pd(term, minus_damping, pos);
        _mm256_mul_pd(a, _mm256_add_pd(one, term))
    };
    let (mut max_dx2, mut max_v2) = (zero, zero);
    let mut single = RunMaxima::default();
    let mut b = lo;
    while b < hi {
        if b + 4 > hi || (s.fixed.add(b) as *const u32).read_unaligned() != 0 {
            // the last few, and four with a kinematic sphere, one at a time
            let end = hi.min(b + 4);
            for k in b..end {
                let (x, v, w) = (
                    &mut *s.pos.add(k),
                    &mut *s.vel.add(k),
                    &mut *s.ang_vel.add(k),
                );
                let dx2 = sphere_scalar(c, &Load::of::<PERM>(s, k), x, v, w);
                single = single.max(RunMaxima {
                    dx2,
                    v2: v.norm_squared(),
                });
            }
            b = end;
            continue;
        }
        let (mut f, mut t) = (load(s.force, b), load(s.torque, b));
        if PERM {
            let (pf, pt) = (load(s.perm_force, b), load(s.perm_torque, b));
            for q in 0..3 {
                f[q] = _mm256_add_pd(f[q], pf[q]);
                t[q] = _mm256_add_pd(t[q], pt[q]);
            }
            store(s.force, b, &f);
            store(s.torque, b, &t);
        }
        let (mut v, mut w) = (load(s.vel, b), load(s.ang_vel, b));
        let (m, inertia) = (spread(s.mass.add(b)), spread(s.inertia.add(b)));
        let mut x = load(s.pos, b);
        let r = load(s.ref_pos, b);
        let mut d = [zero; 3];
        for q in 0..3 {
            let a = damp(_mm256_add_pd(_mm256_div_pd(f[q], m[q]), gravity[q]), v[q]);
            v[q] = _mm256_add_pd(v[q], _mm256_mul_pd(a, dt));
            let alpha = damp(_mm256_div_pd(t[q], inertia[q]), w[q]);
            w[q] = _mm256_add_pd(w[q], _mm256_mul_pd(alpha, dt));
            x[q] = _mm256_add_pd(x[q], _mm256_mul_pd(v[q], dt));
            d[q] = _mm256_sub_pd(x[q], r[q]);
        }
        store(s.vel, b, &v);
        store(s.ang_vel, b, &w);
        store(s.pos, b, &x);
        // maxpd keeps its second operand when the first is NaN (as `lane_max`)
        max_v2 = _mm256_max_pd(norms(&v), max_v2);
        max_dx2 = _mm256_max_pd(norms(&d), max_dx2);
        b += 4;
    }
    let lanes = |m: __m256d| {
        let mut a = [0.0; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), m);
        a.into_iter().fold(0.0, f64::max)
    };
    single.max(RunMaxima {
        dx2: lanes(max_dx2),
        v2: lanes(max_v2),
    })
}

/// Spheres `lo..hi` on four lanes `L`, a sphere per lane (the portable path: moving the
/// components into lanes and back costs more than the arithmetic).
///
/// # Safety
/// As [`integrate_range`].
#[inline(always)]
unsafe fn integrate_lanes<L: Lanes<4>, const PERM: bool>(
    c: &Leapfrog,
    s: &Spheres,
    lo: usize,
    hi: usize,
) -> RunMaxima {
    const N: usize = 4;
    let dt = L::splat(c.dt);
    let half_dt = L::splat(0.5 * c.dt);
    let damping = L::splat(c.damping);
    let g = c.gravity.map(L::splat);
    let (mut max_dx2, mut max_v2) = (L::splat(0.0), L::splat(0.0));
    // spheres integrated one at a time (kinematic ones, and the last few)
    let mut single = RunMaxima::default();
    let one = |b: usize, m: &mut RunMaxima| {
        let (x, v, w) = (
            &mut *s.pos.add(b),
            &mut *s.vel.add(b),
            &mut *s.ang_vel.add(b),
        );
        let dx2 = sphere_scalar(c, &Load::of::<PERM>(s, b), x, v, w);
        *m = m.max(RunMaxima {
            dx2,
            v2: v.norm_squared(),
        });
    };
    let mut k = lo;
    while k + N <= hi {
        let b: [usize; N] = std::array::from_fn(|l| k + l);
        k += N;
        if b.iter().any(|&b| *s.fixed.add(b)) {
            b.iter().for_each(|&b| one(b, &mut single));
            continue;
        }
        // one of the two motions: the sums at `sum` (plus the permanent ones at `perm`) over
        // `inertia` (plus gravity), damped; the velocities at `vel` advanced, stored, returned
        let advance = |sum: *mut V3, perm: *const V3, inertia: L, gravity: bool, vel: *mut V3| {
            let mut f: Vl<L> = Vl::gather(sum, b);
            if PERM {
                f = f + Vl::gather(perm, b);
                scatter(&f, sum, b);
            }
            let mut v: Vl<L> = Vl::gather(vel, b);
            let acc = |f: L, k: usize| {
                if gravity {
                    f / inertia + g[k]
                } else {
                    f / inertia
                }
            };
            let a = Vl {
                x: damp_lanes(acc(f.x, 0), v.x, half_dt, damping),
                y: damp_lanes(acc(f.y, 1), v.y, half_dt, damping),
                z: damp_lanes(acc(f.z, 2), v.z, half_dt, damping),
            };
            v = v + a.scale(dt);
            scatter(&v, vel, b);
            v
        };
        let m = L::from_fn(|l| *s.mass.add(b[l]));
        let v = advance(s.force, s.perm_force, m, true, s.vel);
        max_v2 = lane_max(v.dot(&v), max_v2);
        let inertia = L::from_fn(|l| *s.inertia.add(b[l]));
        advance(s.torque, s.perm_torque, inertia, false, s.ang_vel);
        let x = Vl::gather(s.pos, b) + v.scale(dt);
        scatter(&x, s.pos, b);
        let d = x - Vl::gather(s.ref_pos, b);
        max_dx2 = lane_max(d.dot(&d), max_dx2);
    }
    while k < hi {
        one(k, &mut single);
        k += 1;
    }
    let lanes = RunMaxima {
        dx2: max_dx2.to_array().into_iter().fold(0.0, f64::max),
        v2: max_v2.to_array().into_iter().fold(0.0, f64::max),
    };
    lanes.max(single)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_the_one_sphere_reference_bit_for_bit() {
        let mut s = 5u64;
        let mut u = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let n = 101;
        let mut v3 = |k: f64| -> Vec<V3> { (0..n).map(|_| V3::new(u(), u(), u()) * k).collect() };
        let mut force = v3(10.0);
        let torque = v3(1.0);
        let ref_pos = v3(1.0);
        let pos0 = v3(1.0);
        let mut vel0 = v3(0.1);
        let ang0 = v3(0.1);
        // exact zeros and a sign tie in the damping term
        vel0[3] = V3::zeros();
        force[3] = V3::new(0.0, -0.0, 1.0);
        let mass: Vec<f64> = (0..n).map(|k| 1.0 + k as f64 * 0.01).collect();
        let inertia: Vec<f64> = mass.iter().map(|m| 0.3 * m).collect();
        let fixed: Vec<bool> = (0..n).map(|k| k % 17 == 5).collect();
        let c = Leapfrog {
            dt: 1e-3,
            damping: 0.4,
            gravity: [0.0, 0.0, -9.81],
        };
        let bits = |v: &[V3]| -> Vec<[u64; 3]> {
            v.iter()
                .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
                .collect()
        };
        // permanent forces, some of them zeros of either sign
        let mut perm_force = v3(3.0);
        let perm_torque = v3(0.5);
        perm_force[3] = V3::new(-0.0, -0.0, 0.0);
        // in one piece and in three (a remainder of one, then of two), on every path, without
        // and with permanent forces
        let pieces: [&[(usize, usize)]; 2] = [&[(0, n)], &[(0, 29), (29, 30), (30, n)]];
        type Path = unsafe fn(&Leapfrog, &Spheres, usize, usize) -> RunMaxima;
        let mut paths: Vec<(&str, bool, Path)> = vec![
            ("F4 lanes", false, integrate_lanes::<F4, false>),
            ("F4 lanes", true, integrate_lanes::<F4, true>),
        ];
        #[cfg(target_arch = "x86_64")]
        if has_avx() {
            paths.push(("AVX flat", false, integrate_flat::<false>));
            paths.push(("AVX flat", true, integrate_flat::<true>));
        }
        for ((name, perm, path), pieces) in paths
            .iter()
            .flat_map(|p| pieces.iter().map(move |q| (p, q)))
        {
            // reference: one sphere at a time, in order
            let (mut rp, mut rv, mut rw) = (pos0.clone(), vel0.clone(), ang0.clone());
            let (mut rf, mut rt) = (force.clone(), torque.clone());
            let (mut rdx2, mut rv2): (f64, f64) = (0.0, 0.0);
            for b in 0..n {
                if *perm {
                    rf[b] += perm_force[b];
                    rt[b] += perm_torque[b];
                }
                let l = Load {
                    force: rf[b],
                    torque: rt[b],
                    mass: mass[b],
                    inertia: inertia[b],
                    ref_pos: ref_pos[b],
                    fixed: fixed[b],
                };
                rdx2 = rdx2.max(sphere_scalar(&c, &l, &mut rp[b], &mut rv[b], &mut rw[b]));
                rv2 = rv2.max(rv[b].norm_squared());
            }
            let (mut pos, mut vel, mut ang) = (pos0.clone(), vel0.clone(), ang0.clone());
            let (mut f, mut t) = (force.clone(), torque.clone());
            let s = Spheres {
                pos: pos.as_mut_ptr(),
                vel: vel.as_mut_ptr(),
                ang_vel: ang.as_mut_ptr(),
                force: f.as_mut_ptr(),
                torque: t.as_mut_ptr(),
                perm: *perm,
                perm_force: perm_force.as_ptr(),
                perm_torque: perm_torque.as_ptr(),
                mass: mass.as_ptr(),
                inertia: inertia.as_ptr(),
                ref_pos: ref_pos.as_ptr(),
                fixed: fixed.as_ptr(),
            };
            let mut m = RunMaxima::default();
            for &(lo, hi) in pieces.iter() {
                // SAFETY: spheres of the arrays above, nothing else touches them; the AVX path
                // only where the CPU has AVX
                m = m.max(unsafe { path(&c, &s, lo, hi) });
            }
            let what = format!("{name}, permanent forces {perm}, pieces {pieces:?}");
            assert_eq!(bits(&pos), bits(&rp), "{what}");
            assert_eq!(bits(&vel), bits(&rv), "{what}");
            assert_eq!(bits(&ang), bits(&rw), "{what}");
            assert_eq!(bits(&f), bits(&rf), "{what}");
            assert_eq!(bits(&t), bits(&rt), "{what}");
            assert_eq!(m.dx2, rdx2, "{what}");
            assert_eq!(m.v2, rv2, "{what}");
        }
    }
}
