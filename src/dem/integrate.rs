//! Yade's `NewtonIntegrator` for spheres: leapfrog with Cundall's non-viscous damping, two
//! spheres at a time ([`F2`] lanes) with the arithmetic of the one-sphere reference
//! ([`sphere_scalar`]), so both give the same bits.
//!
//! It owns the update of positions and velocities of one run of spheres, and the maxima the
//! neighbour lists need (displacement since the last rebuild, speed); the walls, the time step
//! and the neighbour lists are the engine's.

use super::lanes::{F2, V2};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// What the integrator reads, for a run of spheres (all slices of one length).
#[derive(Clone, Copy)]
pub(crate) struct Loads<'a> {
    pub force: &'a [V3],
    pub torque: &'a [V3],
    pub mass: &'a [f64],
    pub inertia: &'a [f64],
    pub ref_pos: &'a [V3],
    /// Kinematic spheres: they move with their velocity only.
    pub fixed: &'a [bool],
}

impl Loads<'_> {
    /// The same for spheres `r`.
    pub fn slice(&self, r: std::ops::Range<usize>) -> Self {
        Loads {
            force: &self.force[r.clone()],
            torque: &self.torque[r.clone()],
            mass: &self.mass[r.clone()],
            inertia: &self.inertia[r.clone()],
            ref_pos: &self.ref_pos[r.clone()],
            fixed: &self.fixed[r],
        }
    }
}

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

/// One sphere (the reference): `a = F/m + g`, damped per component, `v += dt a`; the same for
/// rotations with `T/I`; `x += dt v`. A kinematic sphere only moves. Returns `|x − x_ref|²`.
#[inline(always)]
fn sphere_scalar(c: &Leapfrog, l: &Loads, b: usize, x: &mut V3, v: &mut V3, w: &mut V3) -> f64 {
    let dt = c.dt;
    let half_dt = 0.5 * dt;
    if !l.fixed[b] {
        for k in 0..3 {
            let a = damp(
                l.force[b][k] / l.mass[b] + c.gravity[k],
                v[k],
                half_dt,
                c.damping,
            );
            v[k] += a * dt;
            let alpha = damp(l.torque[b][k] / l.inertia[b], w[k], half_dt, c.damping);
            w[k] += alpha * dt;
        }
    }
    *x += *v * dt;
    (*x - l.ref_pos[b]).norm_squared()
}

/// Cundall's damping on two lanes: the factor `1 − d·sign(s)` is `1 + (−d)`, `1 + d` or
/// `1 + 0`, the same roundings as the scalar expression's.
#[inline(always)]
fn damp_lanes(a: F2, v: F2, half_dt: F2, damping: F2) -> F2 {
    let s = a * (v + half_dt * a);
    let zero = F2::splat(0.0);
    let term = s.gt(zero).and(-damping) | s.lt(zero).and(damping);
    a * (F2::splat(1.0) + term)
}

#[inline(always)]
fn gather(a: &[V3], b: usize) -> V2 {
    V2::new(&a[b].into(), &a[b + 1].into())
}

#[inline(always)]
fn scatter(v: &V2, a: &mut [V3], b: usize) {
    a[b] = V3::from(v.lane0());
    a[b + 1] = V3::from(v.lane1());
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

/// Integrate spheres `0..pos.len()` of a run (`l` indexed the same way).
pub(crate) fn integrate_run(
    c: &Leapfrog,
    l: &Loads,
    pos: &mut [V3],
    vel: &mut [V3],
    ang_vel: &mut [V3],
) -> RunMaxima {
    let n = pos.len();
    assert!(vel.len() == n && ang_vel.len() == n);
    assert!(l.force.len() == n && l.torque.len() == n && l.mass.len() == n);
    assert!(l.inertia.len() == n && l.ref_pos.len() == n && l.fixed.len() == n);
    let dt = F2::splat(c.dt);
    let half_dt = F2::splat(0.5 * c.dt);
    let damping = F2::splat(c.damping);
    let g = V2::new(&c.gravity, &c.gravity);
    let mut max_dx2 = F2::splat(0.0);
    let mut max_v2 = F2::splat(0.0);
    let mut b = 0;
    while b + 1 < n {
        if l.fixed[b] | l.fixed[b + 1] {
            for k in b..b + 2 {
                let dx2 = sphere_scalar(c, l, k, &mut pos[k], &mut vel[k], &mut ang_vel[k]);
                max_dx2 = F2::splat(dx2).max_of_non_nan(max_dx2);
                max_v2 = F2::splat(vel[k].norm_squared()).max_of_non_nan(max_v2);
            }
        } else {
            let m = F2::new(l.mass[b], l.mass[b + 1]);
            let f = gather(l.force, b);
            let mut v = gather(vel, b);
            let a = V2 {
                x: damp_lanes(f.x / m + g.x, v.x, half_dt, damping),
                y: damp_lanes(f.y / m + g.y, v.y, half_dt, damping),
                z: damp_lanes(f.z / m + g.z, v.z, half_dt, damping),
            };
            v = v + a.scale(dt);
            scatter(&v, vel, b);
            max_v2 = v.dot(&v).max_of_non_nan(max_v2);
            let inertia = F2::new(l.inertia[b], l.inertia[b + 1]);
            let t = gather(l.torque, b);
            let mut w = gather(ang_vel, b);
            let alpha = V2 {
                x: damp_lanes(t.x / inertia, w.x, half_dt, damping),
                y: damp_lanes(t.y / inertia, w.y, half_dt, damping),
                z: damp_lanes(t.z / inertia, w.z, half_dt, damping),
            };
            w = w + alpha.scale(dt);
            scatter(&w, ang_vel, b);
            let x = gather(pos, b) + v.scale(dt);
            scatter(&x, pos, b);
            let d = x - gather(l.ref_pos, b);
            max_dx2 = d.dot(&d).max_of_non_nan(max_dx2);
        }
        b += 2;
    }
    if b < n {
        let dx2 = sphere_scalar(c, l, b, &mut pos[b], &mut vel[b], &mut ang_vel[b]);
        max_dx2 = F2::splat(dx2).max_of_non_nan(max_dx2);
        max_v2 = F2::splat(vel[b].norm_squared()).max_of_non_nan(max_v2);
    }
    RunMaxima {
        dx2: max_dx2.lane0().max(max_dx2.lane1()),
        v2: max_v2.lane0().max(max_v2.lane1()),
    }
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
        let force = v3(10.0);
        let torque = v3(1.0);
        let ref_pos = v3(1.0);
        let pos0 = v3(1.0);
        let mut vel0 = v3(0.1);
        let ang0 = v3(0.1);
        // exact zeros and a sign tie in the damping term
        vel0[3] = V3::zeros();
        let mut force = force;
        force[3] = V3::new(0.0, -0.0, 1.0);
        let mass: Vec<f64> = (0..n).map(|k| 1.0 + k as f64 * 0.01).collect();
        let inertia: Vec<f64> = mass.iter().map(|m| 0.3 * m).collect();
        let fixed: Vec<bool> = (0..n).map(|k| k % 17 == 5).collect();
        let l = Loads {
            force: &force,
            torque: &torque,
            mass: &mass,
            inertia: &inertia,
            ref_pos: &ref_pos,
            fixed: &fixed,
        };
        let c = Leapfrog {
            dt: 1e-3,
            damping: 0.4,
            gravity: [0.0, 0.0, -9.81],
        };
        let (mut pos, mut vel, mut ang) = (pos0.clone(), vel0.clone(), ang0.clone());
        let m = integrate_run(&c, &l, &mut pos, &mut vel, &mut ang);
        let (mut rp, mut rv, mut rw) = (pos0, vel0, ang0);
        let (mut rdx2, mut rv2): (f64, f64) = (0.0, 0.0);
        for b in 0..n {
            rdx2 = rdx2.max(sphere_scalar(&c, &l, b, &mut rp[b], &mut rv[b], &mut rw[b]));
            rv2 = rv2.max(rv[b].norm_squared());
        }
        let bits = |v: &[V3]| -> Vec<[u64; 3]> {
            v.iter()
                .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
                .collect()
        };
        assert_eq!(bits(&pos), bits(&rp));
        assert_eq!(bits(&vel), bits(&rv));
        assert_eq!(bits(&ang), bits(&rw));
        assert_eq!(m.dx2, rdx2);
        assert_eq!(m.v2, rv2);
    }
}
