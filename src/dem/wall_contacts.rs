//! The sphere–wall pairs of the Verlet list and their contacts: the pairs of a sphere and a
//! wall within the skin, sorted by (sphere, wall), each with its [`ContactState`], and one step
//! of `Ig2_Box_Sphere_ScGeom` + `Law2_ScGeom_FrictPhys_CundallStrack` over all of them (or
//! Yade's frictionless-wall shortcut), whose forces go on the spheres and are summed per wall.
//!
//! This module owns the sphere–wall contacts only: it reads the walls' planes and moves no
//! wall, and the contact arithmetic is [`contact`](super::contact)'s.

use super::contact::{
    cundall_strack, wall_sphere_frictionless_step, wall_sphere_geometry, ContactState, Kinematics,
    WallPlane,
};
use super::material::{contact_physics, ContactPhysics, FrictMat};
use super::neighbors::carry_over;
use nalgebra::Vector3;
use rayon::prelude::*;

type V3 = Vector3<f64>;

/// Chunks of the sphere–wall contacts on the parallel path (a few per core).
const WALL_CHUNKS: usize = 4;

/// The sphere–wall pairs, sorted by (sphere, wall), and their contacts.
#[derive(Clone, Debug, Default)]
pub(super) struct WallContacts {
    keys: Vec<(u32, u8)>,
    state: Vec<ContactState>,
    /// Scratch: what each contact puts on its wall at this step.
    push: Vec<OnWall>,
}

/// What one sphere–wall contact puts on its wall at a step.
#[derive(Clone, Copy, Debug)]
enum OnWall {
    None,
    /// A frictionless wall: `f` along `axis` only.
    Axis(usize, f64),
    Full(V3),
}

/// What the sphere–wall contacts read.
pub(super) struct WallScene<'a> {
    pub pos: &'a [V3],
    pub vel: &'a [V3],
    pub ang_vel: &'a [V3],
    pub radius: &'a [f64],
    pub planes: [WallPlane; 6],
    pub sphere_material: FrictMat,
    pub wall_material: FrictMat,
    pub dt: f64,
}

impl WallContacts {
    /// Replace the pairs by the sphere–wall pairs whose gap is below `skin`, keeping the
    /// contacts of the pairs in both lists.
    pub fn rebuild(&mut self, pos: &[V3], radius: &[f64], planes: &[WallPlane; 6], skin: f64) {
        let mut keys = Vec::new();
        for i in 0..pos.len() {
            for (k, plane) in planes.iter().enumerate() {
                let gap = plane.inward * (pos[i][plane.axis] - plane.position) - radius[i];
                if gap < skin {
                    keys.push((i as u32, k as u8));
                }
            }
        }
        let state = carry_over(&self.keys, &self.state, &keys);
        self.push = vec![OnWall::None; keys.len()];
        self.keys = keys;
        self.state = state;
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Number of contacts.
    pub fn active_count(&self) -> usize {
        self.state.iter().filter(|c| c.active).count()
    }

    /// The contacts, in pair order: (sphere, wall k) and state (the wall is body 1).
    pub fn contacts(&self) -> impl Iterator<Item = ((u32, u8), &ContactState)> + '_ {
        self.keys
            .iter()
            .zip(&self.state)
            .filter(|(_, c)| c.active)
            .map(|(&key, c)| (key, c))
    }

    /// The contacts in compression (`un > 0`), in pair order, as (sphere, wall k, state).
    pub fn loaded(&self) -> impl Iterator<Item = (usize, usize, &ContactState)> + '_ {
        self.contacts()
            .filter(|(_, c)| c.penetration > 0.0)
            .map(|((i, k), c)| (i as usize, k as usize, c))
    }

    /// Per wall, the sum of `kn` of its loaded contacts (in pair order).
    pub fn stiffness(&self) -> [f64; 6] {
        let mut k = [0.0; 6];
        for (_, wall, c) in self.loaded() {
            k[wall] += c.phys.kn;
        }
        k
    }

    /// `|Fn + Fs|` of every contact, in pair order.
    pub fn force_norms(&self) -> impl Iterator<Item = f64> + '_ {
        self.contacts()
            .map(|(_, c)| (c.normal_force() + c.shear_force).norm())
    }

    fn phys_mut(&mut self) -> impl Iterator<Item = &mut ContactPhysics> + '_ {
        self.state
            .iter_mut()
            .filter(|c| c.active)
            .map(|c| &mut c.phys)
    }

    /// Set `tan φ` of every contact.
    pub fn set_tan_phi(&mut self, tan_phi: f64) {
        for p in self.phys_mut() {
            p.tan_phi = tan_phi;
        }
    }

    /// Scale `kn` and `ks` of every contact by `m`.
    pub fn scale_stiffness(&mut self, m: f64) {
        for p in self.phys_mut() {
            p.kn *= m;
            p.ks *= m;
        }
    }

    /// One step of every sphere–wall contact in (sphere, wall) order: their forces and torques
    /// are added to the spheres' `force` and `torque`; returns the force on each wall, summed
    /// in that order. On the parallel path in [`WALL_CHUNKS`] chunks of whole spheres at once.
    pub fn step(
        &mut self,
        scene: &WallScene,
        parallel: bool,
        force: &mut [V3],
        torque: &mut [V3],
    ) -> [V3; 6] {
        let (keys, states, pushes) = (&self.keys, &mut self.state, &mut self.push);
        let chunks = if parallel { WALL_CHUNKS } else { 1 };
        // chunks of about equal size, each ending where the sphere changes, so that they touch
        // disjoint runs of spheres
        let mut cut = vec![0];
        for c in 1..chunks {
            let mut b = (keys.len() * c / chunks).max(*cut.last().unwrap());
            while b > 0 && b < keys.len() && keys[b].0 == keys[b - 1].0 {
                b += 1;
            }
            cut.push(b);
        }
        cut.push(keys.len());
        let mut work = Vec::with_capacity(chunks);
        let (mut states, mut pushes) = (&mut states[..], &mut pushes[..]);
        let (mut force, mut torque, mut first) = (&mut force[..], &mut torque[..], 0);
        for w in cut.windows(2) {
            let len = w[1] - w[0];
            let (st, st_rest) = states.split_at_mut(len);
            let (pu, pu_rest) = pushes.split_at_mut(len);
            // the chunk's spheres: up to the next chunk's first
            let end = keys.get(w[1]).map_or(force.len() + first, |k| k.0 as usize);
            let (f, f_rest) = force.split_at_mut(end - first);
            let (t, t_rest) = torque.split_at_mut(end - first);
            work.push((&keys[w[0]..w[1]], st, pu, first, f, t));
            (states, pushes, force, torque, first) = (st_rest, pu_rest, f_rest, t_rest, end);
        }
        let step = |(keys, st, pu, first, f, t): (_, _, _, usize, _, _)| {
            scene.step(keys, st, pu, first, f, t)
        };
        if chunks > 1 {
            work.into_par_iter().for_each(step);
        } else {
            work.into_iter().for_each(step);
        }
        let mut wall_force = [V3::zeros(); 6];
        for (key, push) in self.keys.iter().zip(&self.push) {
            let w = &mut wall_force[key.1 as usize];
            match *push {
                OnWall::None => {}
                OnWall::Axis(axis, f) => w[axis] += f,
                OnWall::Full(f) => *w += f,
            }
        }
        wall_force
    }
}

impl WallScene<'_> {
    /// One step of the sphere–wall contacts `keys` (sorted by sphere; `states`, `pushes`
    /// alongside): each one's force and torque go on its sphere i (`force[i − first]`,
    /// `torque[i − first]`), and its force on its wall into its push.
    fn step(
        &self,
        keys: &[(u32, u8)],
        states: &mut [ContactState],
        pushes: &mut [OnWall],
        first: usize,
        force: &mut [V3],
        torque: &mut [V3],
    ) {
        let (ms, mw) = (self.sphere_material, self.wall_material);
        let (pos, radius) = (self.pos, self.radius);
        let new_wall_frictionless = ms.friction_angle.min(mw.friction_angle) == 0.0;
        for ((key, state), push) in keys.iter().zip(states).zip(pushes) {
            *push = OnWall::None;
            let i = key.0 as usize;
            let plane = &self.planes[key.1 as usize];
            let new_phys = || contact_physics(&mw, radius[i], &ms, radius[i]);
            let frictionless = if state.active {
                state.phys.tan_phi == 0.0
            } else {
                new_wall_frictionless
            };
            if frictionless {
                // Yade's frictionless walls: force along the wall's axis only, no torque
                if let Some(f) =
                    wall_sphere_frictionless_step(state, plane, &pos[i], radius[i], new_phys)
                {
                    force[i - first][plane.axis] -= f;
                    *push = OnWall::Axis(plane.axis, f);
                }
                continue;
            }
            let k = Kinematics {
                vel: self.vel[i],
                ang_vel: self.ang_vel[i],
            };
            let g = wall_sphere_geometry(state, plane, &pos[i], radius[i], &k, self.dt, true);
            let Some(g) = g else {
                continue;
            };
            if let Some(c) = cundall_strack(state, &g, new_phys) {
                force[i - first] -= c.force;
                torque[i - first] += c.torque2;
                *push = OnWall::Full(c.force);
            }
        }
    }
}
