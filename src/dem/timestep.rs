//! The time step: Yade's `Shop::PWaveTimeStep` until the contacts give a stiffness, then
//! `GlobalStiffnessTimeStepper` every `timestep_interval` iterations (or a fixed step).
//!
//! This module owns the step, its history and the stiffness it is computed from; it reads the
//! spheres' masses and the stiffness of the loaded contacts it is given, and must not change
//! either.

use super::material::{ContactPhysics, FrictMat};
use super::params::DemParams;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Per sphere, the diagonal translational and rotational stiffness of its loaded contacts.
pub(super) struct Stiffness {
    translation: Vec<V3>,
    rotation: Vec<V3>,
}

impl Stiffness {
    /// No contact yet, for `n` spheres.
    pub fn new(n: usize) -> Stiffness {
        Stiffness {
            translation: vec![V3::zeros(); n],
            rotation: vec![V3::zeros(); n],
        }
    }

    /// A loaded contact of sphere `b` (radius `r`) with unit normal `normal`: adds
    /// `(kn − ks) n_a² + ks` to its translational and `ks (1 − n_a²) r²` to its rotational
    /// stiffness.
    #[inline]
    pub fn add(&mut self, b: usize, normal: &V3, phys: &ContactPhysics, r: f64) {
        let nn = normal.component_mul(normal);
        let diag = nn * (phys.kn - phys.ks) + V3::repeat(phys.ks);
        let rdiag = V3::new(nn.y + nn.z, nn.x + nn.z, nn.x + nn.y) * phys.ks;
        self.translation[b] += diag;
        self.rotation[b] += rdiag * (r * r);
    }
}

/// The time step and what its next update needs of the previous ones.
#[derive(Clone, Debug)]
pub(super) struct TimeStep {
    dt: f64,
    /// `Shop::PWaveTimeStep` times the safety factor: the step while no contact is loaded.
    default_dt: f64,
    previous_dt: f64,
    computed_once: bool,
}

impl TimeStep {
    /// `params.fixed_dt`, else Yade's P-wave step of spheres of `radius` and `material`:
    /// `min r / sqrt(E/ρ)`, times the safety factor.
    pub fn new(params: &DemParams, radius: &[f64], material: &FrictMat) -> TimeStep {
        let pwave = radius
            .iter()
            .map(|r| r / (material.young / material.density).sqrt())
            .fold(f64::INFINITY, f64::min);
        let default_dt = params.timestep_safety * pwave;
        TimeStep {
            dt: params.fixed_dt.unwrap_or(default_dt),
            default_dt,
            previous_dt: f64::MAX,
            computed_once: false,
        }
    }

    /// The current step.
    #[inline]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Whether iteration `iter` updates the step: never with a fixed step; else until a first
    /// stiffness was found, at the first two iterations and every `timestep_interval`.
    pub fn due(&self, params: &DemParams, iter: u64) -> bool {
        params.fixed_dt.is_none()
            && (!self.computed_once || iter.is_multiple_of(params.timestep_interval) || iter < 2)
    }

    /// Density scaling: the inertia each sphere needs for its own critical step to be the
    /// current step — `m' = max_a K_a · (dt / (1.41044 · safety))²`, `I' = max_a K_rot,a` · the
    /// same — written to `mass`/`inertia` (spheres without a loaded contact and kinematic ones
    /// keep `mass0`/`inertia0`).
    pub fn scaled_inertia(
        &self,
        params: &DemParams,
        k: &Stiffness,
        (mass0, inertia0): (&[f64], &[f64]),
        fixed: &[bool],
        (mass, inertia): (&mut [f64], &mut [f64]),
    ) {
        let c = self.dt / (1.41044 * params.timestep_safety);
        let c2 = c * c;
        for b in 0..mass.len() {
            let (kt, kr) = (k.translation[b].max(), k.rotation[b].max());
            let free = !fixed[b];
            mass[b] = if free && kt > 0.0 { kt * c2 } else { mass0[b] };
            inertia[b] = if free && kr > 0.0 {
                kr * c2
            } else {
                inertia0[b]
            };
        }
    }

    /// `GlobalStiffnessTimeStepper`: `dt = min_b 1.41044 · safety · sqrt(min(m / max_a K_a,
    /// min_a I / R_a))` over the free spheres with a stiffness `k`, and the step may grow by
    /// at most 5 % per update.
    #[inline(never)]
    pub fn update(
        &mut self,
        params: &DemParams,
        k: &Stiffness,
        mass: &[f64],
        inertia: &[f64],
        fixed: &[bool],
    ) {
        let (k_t, k_r) = (&k.translation, &k.rotation);
        let n = k_t.len();
        let mut new_dt = f64::MAX;
        let mut computed = false;
        for b in 0..n {
            if fixed[b] || k_t[b] == V3::zeros() {
                continue;
            }
            let kmax = k_t[b].max();
            let t2 = if kmax != 0.0 {
                computed = true;
                mass[b] / kmax
            } else {
                f64::MAX
            };
            let mut r2 = f64::MAX;
            for &kr in k_r[b].iter() {
                if kr != 0.0 {
                    computed = true;
                    r2 = r2.min(inertia[b] / kr);
                }
            }
            let dt = 1.41044 * params.timestep_safety * t2.min(r2).sqrt();
            new_dt = new_dt.min(dt);
        }
        if computed {
            self.previous_dt = new_dt.min(params.max_dt).min(1.05 * self.previous_dt);
            self.dt = self.previous_dt;
            self.computed_once = true;
        } else if !self.computed_once {
            self.dt = self.default_dt;
        }
    }
}
