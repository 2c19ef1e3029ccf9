//! The sphere–sphere pairs of the Verlet list, the state of their contacts, and one step of
//! `Ig2_Sphere_Sphere_ScGeom` + `Law2_ScGeom_FrictPhys_CundallStrack` over all of them, two
//! contacts at a time.
//!
//! Storage: the pairs sorted by `(i, j)`, `i < j` (internal sphere indices); per pair an
//! `active` flag and the contact state, found by the pair's index — no hashing anywhere. The
//! list is cut in fixed runs of pairs, each with its contact list and its idle list (both in
//! pair order), the tasks of the parallel path.
//!
//! One step:
//! 1. the pairs that are not in contact ("idle") are tested for touching (`(r1 + r2)² ≥ d²`)
//!    only when they can touch: a pair whose gap was `g` when last tested cannot touch before
//!    some sphere has moved (or grown) by `g/2` since, which a motion accumulator bounds (see
//!    [`SpherePairs::step_serial`]), so a step reads one number for most idle pairs. The pairs
//!    that start touching become contacts with the physics of
//!    `Ip2_FrictMat_FrictMat_FrictPhys`, a zero shear force and a zero stored normal (which
//!    makes the shear rotation of their first step vanish, as Yade skips it), and join the
//!    contact list, kept in pair order;
//! 2. the contact law runs on the listed pairs two at a time ([`F2`] lanes), with exactly the
//!    arithmetic of [`sphere_sphere_step`](super::contact::sphere_sphere_step), which a test
//!    holds it to bit for bit;
//! 3. the forces reach the bodies either by adding each contact's force to its two bodies in
//!    pair order (serial path), or by storing them per pair and then, per body, summing the
//!    pairs that touch it in pair order (parallel path). Both paths add the same numbers in the
//!    same order to each body, so they give the same bits, on any number of threads.
//!
//! This module knows nothing of walls, permanent forces, the integrator or the time step.

use super::contact::ContactState;
use super::lanes::{F2, V2};
use super::material::{contact_physics, ContactPhysics, FrictMat};
use nalgebra::Vector3;
use rayon::prelude::*;

type V3 = Vector3<f64>;

/// Pairs per run of the list, the task of the parallel path (any split gives the same result).
const PAIRS_PER_RUN: usize = 2048;
/// Bodies per task of the parallel force gather.
const BODIES_PER_TASK: usize = 512;

/// The state of one sphere–sphere contact (the fields of Yade's `ScGeom` and `FrictPhys` that
/// persist from step to step).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PairState {
    /// Unit normal from sphere i to sphere j at the last step (zero on a new contact).
    pub normal: [f64; 3],
    /// Shear force (Yade's `shearForce`, the force on j's side), in the tangent plane.
    pub shear: [f64; 3],
    pub penetration: f64,
    pub phys: ContactPhysics,
}

impl PairState {
    fn to_contact(self, active: bool) -> ContactState {
        ContactState {
            active,
            phys: self.phys,
            normal: V3::from(self.normal),
            penetration: self.penetration,
            shear_force: V3::from(self.shear),
        }
    }
}

/// Force of one contact at this step, stored per pair on the parallel path.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct PairForce {
    /// On sphere i (sphere j receives the opposite).
    force: [f64; 3],
    torque_i: [f64; 3],
    torque_j: [f64; 3],
}

/// Read-only views of the sphere arrays a step needs, all of one length.
#[derive(Clone, Copy)]
pub(crate) struct Bodies<'a> {
    pos: &'a [V3],
    radius: &'a [f64],
    vel: &'a [V3],
    ang_vel: &'a [V3],
}

impl<'a> Bodies<'a> {
    pub fn new(pos: &'a [V3], radius: &'a [f64], vel: &'a [V3], ang_vel: &'a [V3]) -> Self {
        let n = pos.len();
        assert!(radius.len() == n && vel.len() == n && ang_vel.len() == n);
        Bodies {
            pos,
            radius,
            vel,
            ang_vel,
        }
    }
    fn len(&self) -> usize {
        self.pos.len()
    }
}

/// Lane 0 from `a[i0]`, lane 1 from `a[i1]`.
///
/// # Safety
/// `i0` and `i1` must be in bounds.
#[inline(always)]
unsafe fn gather(a: &[V3], i0: usize, i1: usize) -> V2 {
    let (p, q) = (a.get_unchecked(i0), a.get_unchecked(i1));
    V2 {
        x: F2::new(p.x, q.x),
        y: F2::new(p.y, q.y),
        z: F2::new(p.z, q.z),
    }
}

/// Forces of two contacts, one per lane.
struct LaneForces {
    /// Force on sphere i.
    force: V2,
    torque_i: V2,
    torque_j: V2,
    /// Bit k set: the contact of lane k has opened (`un < 0`) and is erased.
    erased: u32,
}

impl LaneForces {
    #[inline(always)]
    fn lane(&self, k: usize) -> PairForce {
        if k == 0 {
            PairForce {
                force: self.force.lane0(),
                torque_i: self.torque_i.lane0(),
                torque_j: self.torque_j.lane0(),
            }
        } else {
            PairForce {
                force: self.force.lane1(),
                torque_i: self.torque_i.lane1(),
                torque_j: self.torque_j.lane1(),
            }
        }
    }
}

/// The contact law on pairs `pa` and `pb` (local indices of `keys` and `state`; equal for a
/// lone last pair), both in contact at the start of the step. Updates their states (an erased
/// contact's state is left for the caller to reset) and returns their forces.
///
/// Per lane this is [`sphere_sphere_step`](super::contact::sphere_sphere_step) operation for
/// operation (so the same bits): the ratcheting-free relative velocity, the shear force rotated with the contact
/// (orthonormal axis `n_old × n`, twist `½ dt n_old·(ω_i + ω_j)`), `Fs −= ks Δus`, the Coulomb
/// cap `|Fs| ≤ |Fn| tan φ`, and the torques `(r − un/2) n × F`.
///
/// # Safety
/// `pa` and `pb` must be below `keys.len() = state.len()`, and every sphere index in `keys`
/// below `b.len()`.
#[inline(always)]
unsafe fn contact_lanes(
    keys: &[(u32, u32)],
    state: &mut [PairState],
    b: &Bodies,
    pa: usize,
    pb: usize,
    dt: f64,
) -> LaneForces {
    let ((i0, j0), (i1, j1)) = (*keys.get_unchecked(pa), *keys.get_unchecked(pb));
    let (i0, j0, i1, j1) = (i0 as usize, j0 as usize, i1 as usize, j1 as usize);
    let (kn, ks, tan_phi, o, mut shear) = {
        let (sa, sb) = (state.get_unchecked(pa), state.get_unchecked(pb));
        (
            F2::new(sa.phys.kn, sb.phys.kn),
            F2::new(sa.phys.ks, sb.phys.ks),
            F2::new(sa.phys.tan_phi, sb.phys.tan_phi),
            V2::new(&sa.normal, &sb.normal),
            V2::new(&sa.shear, &sb.shear),
        )
    };
    let x1 = gather(b.pos, i0, i1);
    let x2 = gather(b.pos, j0, j1);
    let r1 = F2::new(*b.radius.get_unchecked(i0), *b.radius.get_unchecked(i1));
    let r2 = F2::new(*b.radius.get_unchecked(j0), *b.radius.get_unchecked(j1));
    let branch = x2 - x1;
    let dist = branch.dot(&branch).sqrt();
    let inv = F2::splat(1.0) / dist;
    let n = branch.scale(inv);
    let pen = r1 + r2 - dist;
    let fn_mag = kn * pen;
    let normal_force = n.scale(fn_mag);
    // the stored shear force, rotated with the contact plane: Fs −= Fs × (o × n), then
    // Fs −= Fs × (½ dt (o·(ω1 + ω2)) o), o the normal of the last step
    let w1 = gather(b.ang_vel, i0, i1);
    let w2 = gather(b.ang_vel, j0, j1);
    let orthonormal = o.cross(&n);
    let angle = F2::splat(dt * 0.5) * o.dot(&(w1 + w2));
    let twist = o.scale(angle);
    shear = shear - shear.cross(&orthonormal);
    shear = shear - shear.cross(&twist);
    // ratcheting-free relative velocity: α (v2 − v1) + ω2 × (−r2 n) − ω1 × (r1 n), written
    // α (v2 − v1) + n × (r1 ω1 + r2 ω2), tangential
    let alpha = (r1 + r2) * inv;
    let v1 = gather(b.vel, i0, i1);
    let v2 = gather(b.vel, j0, j1);
    let mut rel = (v2 - v1).scale(alpha) + n.cross(&(w1.scale(r1) + w2.scale(r2)));
    rel = rel - n.scale(n.dot(&rel));
    shear = shear - rel.scale(F2::splat(dt) * ks);
    // Coulomb: |Fs| ≤ |Fn| tan φ, |Fn| = kn un (a zero friction angle zeroes the shear force
    // outright)
    let max_fs = (fn_mag * fn_mag) * (tan_phi * tan_phi);
    let fs2 = shear.dot(&shear);
    let slip = fs2.gt(max_fs);
    if slip.bits() != 0 {
        let k = slip.select((max_fs / fs2).sqrt(), F2::splat(1.0));
        shear = shear.scale(k);
    }
    let frictionless = tan_phi.eq(F2::splat(0.0));
    if frictionless.bits() != 0 {
        shear = V2 {
            x: frictionless.zero_or(shear.x),
            y: frictionless.zero_or(shear.y),
            z: frictionless.zero_or(shear.z),
        };
    }
    let (n0, n1) = (n.lane0(), n.lane1());
    let (s0, s1) = (shear.lane0(), shear.lane1());
    let sa = state.get_unchecked_mut(pa);
    sa.normal = n0;
    sa.penetration = pen.lane0();
    sa.shear = s0;
    let sb = state.get_unchecked_mut(pb);
    sb.normal = n1;
    sb.penetration = pen.lane1();
    sb.shear = s1;
    let force = -normal_force - shear;
    let nxf = n.cross(&force);
    let half = F2::splat(0.5);
    LaneForces {
        force,
        torque_i: nxf.scale(r1 - half * pen),
        torque_j: nxf.scale(r2 - half * pen),
        erased: pen.lt(F2::splat(0.0)).bits(),
    }
}

/// Relative round-off margin on a gap (of the radii sum): far above the rounding of the gap
/// and of the contact test, far below any motion that matters.
const GAP_MARGIN: f64 = 1e-9;

/// When idle pair `(i, j)` is due again: the pair cannot touch before the motion accumulator
/// (see [`SpherePairs::step_serial`]) has grown by half its gap, less a round-off margin.
#[inline(always)]
fn due_after(motion: f64, gap: f64, reach: f64) -> f64 {
    motion + 0.5 * (gap - GAP_MARGIN * reach)
}

/// The pairs of one run of the list (`keys` etc. are the run's slices; indices are local).
#[derive(Clone, Debug, Default)]
struct PairRun {
    /// The contacts, in pair order.
    contacts: Vec<u32>,
    /// The other pairs, in pair order, each with the motion at which it must be tested again.
    idle: Vec<u32>,
    due: Vec<f64>,
    /// Scratch: pairs that start or stop touching at this step.
    changed: Vec<u32>,
    merged: Vec<u32>,
}

impl PairRun {
    /// Sort the pairs of a run into contacts and idle pairs (due at once).
    fn new(active: &[bool], motion: f64) -> PairRun {
        let mut run = PairRun::default();
        for (p, &a) in active.iter().enumerate() {
            if a {
                run.contacts.push(p as u32);
            } else {
                run.idle.push(p as u32);
                run.due.push(motion);
            }
        }
        run
    }

    /// Test the idle pairs that are due (Ig2_Sphere_Sphere_ScGeom's `(r1 + r2)² ≥ d²`, as
    /// sphere_sphere_step writes it); those that touch become contacts (physics of
    /// `Ip2_FrictMat_FrictMat_FrictPhys`, zero shear force, zero stored normal) and join the
    /// contact list in pair order; the others are due again after half their gap.
    ///
    /// # Safety
    /// Every sphere index in `keys` must be below `b.len()`; `active` and `state` have
    /// `keys.len()` entries, and the lists hold indices below it.
    #[inline(always)]
    unsafe fn wake(
        &mut self,
        keys: &[(u32, u32)],
        active: &mut [bool],
        state: &mut [PairState],
        b: &Bodies,
        material: &FrictMat,
        motion: f64,
    ) {
        self.changed.clear();
        for (p, due) in self.idle.iter().zip(self.due.iter_mut()) {
            if *due > motion {
                continue;
            }
            let p = *p as usize;
            let (i, j) = *keys.get_unchecked(p);
            let (i, j) = (i as usize, j as usize);
            let (xi, xj) = (b.pos.get_unchecked(i), b.pos.get_unchecked(j));
            let (ri, rj) = (*b.radius.get_unchecked(i), *b.radius.get_unchecked(j));
            let (dx, dy, dz) = (xj.x - xi.x, xj.y - xi.y, xj.z - xi.z);
            let reach = ri + rj;
            let dist2 = dx * dx + dy * dy + dz * dz;
            if reach * reach - dist2 < 0.0 {
                *due = due_after(motion, dist2.sqrt() - reach, reach);
                continue;
            }
            *active.get_unchecked_mut(p) = true;
            *state.get_unchecked_mut(p) = PairState {
                phys: contact_physics(material, ri, material, rj),
                ..PairState::default()
            };
            self.changed.push(p as u32);
        }
        if self.changed.is_empty() {
            return;
        }
        let mut k = 0;
        for q in 0..self.idle.len() {
            if !*active.get_unchecked(self.idle[q] as usize) {
                self.idle[k] = self.idle[q];
                self.due[k] = self.due[q];
                k += 1;
            }
        }
        self.idle.truncate(k);
        self.due.truncate(k);
        merge(&mut self.contacts, &self.changed, &mut self.merged);
    }

    /// After the contact law: the contacts that opened leave the contact list and become idle
    /// pairs, due at once.
    fn retire(&mut self, active: &[bool], motion: f64) {
        self.changed.clear();
        self.changed
            .extend(self.contacts.iter().filter(|&&p| !active[p as usize]));
        if self.changed.is_empty() {
            return;
        }
        self.contacts.retain(|&p| active[p as usize]);
        // merge the opened contacts into the idle list, keeping the pair order
        let (mut idle, mut due) = (
            Vec::with_capacity(self.idle.len() + self.changed.len()),
            Vec::new(),
        );
        due.reserve(idle.capacity());
        let (mut a, mut o) = (0, 0);
        while a < self.idle.len() || o < self.changed.len() {
            if o == self.changed.len() || (a < self.idle.len() && self.idle[a] < self.changed[o]) {
                idle.push(self.idle[a]);
                due.push(self.due[a]);
                a += 1;
            } else {
                idle.push(self.changed[o]);
                due.push(motion);
                o += 1;
            }
        }
        self.idle = idle;
        self.due = due;
    }
}

/// `list ← list ∪ add`, both sorted; `scratch` is reused.
fn merge(list: &mut Vec<u32>, add: &[u32], scratch: &mut Vec<u32>) {
    scratch.clear();
    scratch.reserve(list.len() + add.len());
    let (mut a, mut o) = (0, 0);
    while a < list.len() || o < add.len() {
        if o == add.len() || (a < list.len() && list[a] < add[o]) {
            scratch.push(list[a]);
            a += 1;
        } else {
            scratch.push(add[o]);
            o += 1;
        }
    }
    std::mem::swap(list, scratch);
}

/// The contact law on the pairs of `work`, two at a time; `sink(p, force)` receives each
/// pair's force in `work` order, or `None` for a contact that opened (and is erased here).
///
/// # Safety
/// As [`PairRun::wake`]; `work` holds contacts.
#[inline(always)]
unsafe fn run_contacts(
    keys: &[(u32, u32)],
    active: &mut [bool],
    state: &mut [PairState],
    work: &[u32],
    b: &Bodies,
    dt: f64,
    mut sink: impl FnMut(usize, Option<PairForce>),
) {
    let count = work.len();
    let mut k = 0;
    while k < count {
        let pa = *work.get_unchecked(k) as usize;
        let last = k + 1 == count;
        let pb = if last {
            pa
        } else {
            *work.get_unchecked(k + 1) as usize
        };
        let lanes = contact_lanes(keys, state, b, pa, pb, dt);
        for (lane, p) in [(0, pa), (1, pb)] {
            if lane == 1 && last {
                break;
            }
            if lanes.erased & (1 << lane) != 0 {
                *state.get_unchecked_mut(p) = PairState::default();
                *active.get_unchecked_mut(p) = false;
                sink(p, None);
            } else {
                sink(p, Some(lanes.lane(lane)));
            }
        }
        k += 2;
    }
}

/// The pairs of the Verlet list and their contacts.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpherePairs {
    /// `(i, j)`, `i < j`, sorted.
    keys: Vec<(u32, u32)>,
    active: Vec<bool>,
    state: Vec<PairState>,
    /// The list in runs of [`PAIRS_PER_RUN`] pairs (the tasks of the parallel path).
    runs: Vec<PairRun>,
    /// Number of spheres the keys refer to (every key is below it).
    n_bodies: usize,
    /// Parallel path: the pairs' forces of this step (zero for pairs not in contact).
    out: Vec<PairForce>,
    /// `out` holds zeros for every pair not in contact (false after a serial step).
    out_valid: bool,
    /// Pairs `(b, ·)` are `first_i[b]..first_i[b + 1]`.
    first_i: Vec<u32>,
    /// Pairs `(·, b)` are `by_j[j_start[b]..j_start[b + 1]]`, in pair order.
    j_start: Vec<u32>,
    by_j: Vec<u32>,
}

impl SpherePairs {
    /// Replace the pair list by `keys` (sorted, `i < j < pos.len()`), keeping the contacts of
    /// the pairs in both lists; `pos` and `radius` are the spheres now, `motion` the motion
    /// accumulator now.
    pub fn rebuild(&mut self, keys: Vec<(u32, u32)>, pos: &[V3], radius: &[f64], motion: f64) {
        let n_bodies = pos.len();
        assert!(radius.len() == n_bodies);
        assert!(keys.iter().all(|&(i, j)| i < j && (j as usize) < n_bodies));
        assert!(keys.windows(2).all(|w| w[0] < w[1]));
        let mut active = vec![false; keys.len()];
        let mut state = vec![PairState::default(); keys.len()];
        let mut o = 0;
        for (p, k) in keys.iter().enumerate() {
            while o < self.keys.len() && self.keys[o] < *k {
                o += 1;
            }
            if o < self.keys.len() && self.keys[o] == *k && self.active[o] {
                active[p] = true;
                state[p] = self.state[o];
            }
        }
        self.runs = active
            .chunks(PAIRS_PER_RUN)
            .map(|a| PairRun::new(a, motion))
            .collect();
        let mut first_i = vec![0u32; n_bodies + 1];
        let mut j_start = vec![0u32; n_bodies + 1];
        for &(i, j) in &keys {
            first_i[i as usize + 1] += 1;
            j_start[j as usize + 1] += 1;
        }
        for b in 0..n_bodies {
            first_i[b + 1] += first_i[b];
            j_start[b + 1] += j_start[b];
        }
        let mut fill = j_start.clone();
        let mut by_j = vec![0u32; keys.len()];
        for (p, &(_, j)) in keys.iter().enumerate() {
            by_j[fill[j as usize] as usize] = p as u32;
            fill[j as usize] += 1;
        }
        self.out.clear();
        self.out_valid = false;
        self.keys = keys;
        self.active = active;
        self.state = state;
        self.n_bodies = n_bodies;
        self.first_i = first_i;
        self.j_start = j_start;
        self.by_j = by_j;
    }

    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Number of contacts.
    pub fn active_count(&self) -> usize {
        self.active.iter().filter(|&&a| a).count()
    }

    /// The contacts: `(i, j)` and the state seen from i as body 1.
    pub fn contacts(&self) -> impl Iterator<Item = ((u32, u32), ContactState)> + '_ {
        self.keys
            .iter()
            .zip(&self.active)
            .zip(&self.state)
            .filter(|((_, &a), _)| a)
            .map(|((&k, _), s)| (k, s.to_contact(true)))
    }

    /// The contacts in compression (`un > 0`), as `(i, j, state)`.
    pub fn loaded(&self) -> impl Iterator<Item = (usize, usize, &PairState)> + '_ {
        self.keys
            .iter()
            .zip(&self.active)
            .zip(&self.state)
            .filter(|((_, &a), s)| a && s.penetration > 0.0)
            .map(|((&(i, j), _), s)| (i as usize, j as usize, s))
    }

    /// Set `tan φ` of every contact.
    pub fn set_tan_phi(&mut self, tan_phi: f64) {
        for (s, _) in self.state.iter_mut().zip(&self.active).filter(|(_, &a)| a) {
            s.phys.tan_phi = tan_phi;
        }
    }

    /// Scale `kn` and `ks` of every contact by `m`.
    pub fn scale_stiffness(&mut self, m: f64) {
        for (s, _) in self.state.iter_mut().zip(&self.active).filter(|(_, &a)| a) {
            s.phys.kn *= m;
            s.phys.ks *= m;
        }
    }

    /// Sum of `|Fn + Fs|` over the contacts (in pair order), with their number.
    pub fn force_magnitudes(&self) -> (f64, usize) {
        let mut sum = 0.0;
        let mut count = 0;
        for (s, _) in self.state.iter().zip(&self.active).filter(|(_, &a)| a) {
            sum += (s.to_contact(true).normal_force() + V3::from(s.shear)).norm();
            count += 1;
        }
        (sum, count)
    }

    /// One step of every contact; their forces and torques are added to `force` and `torque`
    /// in pair order.
    ///
    /// `motion` is the motion accumulator: its growth over any stretch of steps must bound the
    /// largest displacement plus radius growth of a sphere over those steps (the engine adds,
    /// per step, the largest `|v| dt` and round-off, and any radius growth); it only grows.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub fn step_serial(
        &mut self,
        b: &Bodies,
        dt: f64,
        material: &FrictMat,
        motion: f64,
        force: &mut [V3],
        torque: &mut [V3],
    ) {
        assert!(b.len() == self.n_bodies && force.len() == b.len() && torque.len() == b.len());
        self.out_valid = false;
        let t = PAIRS_PER_RUN;
        for (((run, keys), active), state) in self
            .runs
            .iter_mut()
            .zip(self.keys.chunks(t))
            .zip(self.active.chunks_mut(t))
            .zip(self.state.chunks_mut(t))
        {
            // SAFETY: every key is below n_bodies (checked in rebuild) = b.len() = force.len();
            // the run's lists hold local indices of its pairs
            unsafe {
                run.wake(keys, active, state, b, material, motion);
                let mut opened = false;
                run_contacts(keys, active, state, &run.contacts, b, dt, |p, c| {
                    if let Some(c) = c {
                        let (i, j) = *keys.get_unchecked(p);
                        let (i, j) = (i as usize, j as usize);
                        *force.get_unchecked_mut(i) += V3::from(c.force);
                        *torque.get_unchecked_mut(i) += V3::from(c.torque_i);
                        *force.get_unchecked_mut(j) -= V3::from(c.force);
                        *torque.get_unchecked_mut(j) += V3::from(c.torque_j);
                    } else {
                        opened = true;
                    }
                });
                if opened {
                    run.retire(active, motion);
                }
            }
        }
    }

    /// The same step in parallel: the runs of pairs as tasks, each force stored per pair, then
    /// per body the sum over its pairs in pair order. `force` and `torque` are overwritten
    /// with the sums; the result is the bits [`SpherePairs::step_serial`] adds to zeroed arrays.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub fn step_parallel(
        &mut self,
        b: &Bodies,
        dt: f64,
        material: &FrictMat,
        motion: f64,
        force: &mut [V3],
        torque: &mut [V3],
    ) {
        assert!(b.len() == self.n_bodies && force.len() == b.len() && torque.len() == b.len());
        if !self.out_valid {
            self.out.clear();
            self.out.resize(self.keys.len(), PairForce::default());
            self.out_valid = true;
        }
        let t = PAIRS_PER_RUN;
        self.runs
            .par_iter_mut()
            .zip(self.keys.par_chunks(t))
            .zip(self.active.par_chunks_mut(t))
            .zip(self.state.par_chunks_mut(t))
            .zip(self.out.par_chunks_mut(t))
            .for_each(|((((run, keys), active), state), out)| {
                // SAFETY: as in step_serial; out has one entry per pair of the run
                unsafe {
                    run.wake(keys, active, state, b, material, motion);
                    let mut opened = false;
                    run_contacts(keys, active, state, &run.contacts, b, dt, |p, c| {
                        opened |= c.is_none();
                        *out.get_unchecked_mut(p) = c.unwrap_or_default();
                    });
                    if opened {
                        run.retire(active, motion);
                    }
                }
            });
        let (out, first_i, j_start, by_j) = (&self.out, &self.first_i, &self.j_start, &self.by_j);
        force
            .par_chunks_mut(BODIES_PER_TASK)
            .zip(torque.par_chunks_mut(BODIES_PER_TASK))
            .enumerate()
            .for_each(|(task, (force, torque))| {
                let first = task * BODIES_PER_TASK;
                for (k, (f, t)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                    let body = first + k;
                    let mut fs = V3::zeros();
                    let mut ts = V3::zeros();
                    // pairs (·, body) come before pairs (body, ·) in pair order
                    for &p in &by_j[j_start[body] as usize..j_start[body + 1] as usize] {
                        let c = &out[p as usize];
                        fs -= V3::from(c.force);
                        ts += V3::from(c.torque_j);
                    }
                    for c in &out[first_i[body] as usize..first_i[body + 1] as usize] {
                        fs += V3::from(c.force);
                        ts += V3::from(c.torque_i);
                    }
                    *f = fs;
                    *t = ts;
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::super::contact::{sphere_sphere_step, Kinematics};
    use super::*;

    fn rng(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// Positions, radii, velocities, angular velocities, Verlet pairs.
    type Scene = (Vec<V3>, Vec<f64>, Vec<V3>, Vec<V3>, Vec<(u32, u32)>);

    /// Spheres on a jittered `side³` grid, some overlapping, with random velocities; the
    /// Verlet pairs with a skin of 0.1.
    fn scene(seed: u64, side: usize) -> Scene {
        let mut u = rng(seed);
        let mut pos = Vec::new();
        for x in 0..side {
            for y in 0..side {
                for z in 0..side {
                    let c = V3::new(x as f64, y as f64, z as f64) * 0.95;
                    pos.push(c + V3::new(u(), u(), u()) * 0.05);
                }
            }
        }
        let n = pos.len();
        let radius: Vec<f64> = (0..n).map(|_| 0.5 + 0.04 * u()).collect();
        let vel: Vec<V3> = (0..n).map(|_| V3::new(u(), u(), u()) * 0.1).collect();
        let ang_vel: Vec<V3> = (0..n).map(|_| V3::new(u(), u(), u()) * 0.2).collect();
        let keys = super::super::neighbors::sphere_pairs(&pos, &radius, 0.1, false);
        (pos, radius, vel, ang_vel, keys)
    }

    fn bits(v: &[V3]) -> Vec<[u64; 3]> {
        v.iter()
            .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
            .collect()
    }

    #[test]
    fn lanes_match_the_scalar_kernel_bit_for_bit_on_both_paths() {
        let (pos, radius, vel, ang_vel, keys) = scene(7, 12);
        assert!(keys.len() > 2 * PAIRS_PER_RUN, "several runs");
        let n = pos.len();
        let material = FrictMat::default();
        let dt = 1e-3;
        let b = Bodies::new(&pos, &radius, &vel, &ang_vel);
        let mut pairs = SpherePairs::default();
        pairs.rebuild(keys.clone(), &pos, &radius, 0.0);
        // give the contacts some history
        let (mut f, mut t) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
        pairs.step_serial(&b, dt, &material, 0.0, &mut f, &mut t);
        // reference: the scalar kernel on a copy of the states
        let mut reference: Vec<ContactState> = (0..keys.len())
            .map(|p| pairs.state[p].to_contact(pairs.active[p]))
            .collect();
        for (p, c) in reference.iter_mut().enumerate() {
            // perturb the stored shear so that the rotation terms matter; some slip
            if c.active {
                c.shear_force += V3::new(1.0, -2.0, 0.5) * (p as f64 % 7.0) * 20.0;
            }
        }
        for (p, c) in reference.iter().enumerate() {
            pairs.state[p].shear = [c.shear_force.x, c.shear_force.y, c.shear_force.z];
        }
        let mut ref_f = vec![V3::zeros(); n];
        let mut ref_t = vec![V3::zeros(); n];
        for (p, &(i, j)) in keys.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            let k = |b: usize| Kinematics {
                vel: vel[b],
                ang_vel: ang_vel[b],
            };
            let out = sphere_sphere_step(
                &mut reference[p],
                &pos[i],
                radius[i],
                &k(i),
                &pos[j],
                radius[j],
                &k(j),
                dt,
                || contact_physics(&material, radius[i], &material, radius[j]),
            );
            if let Some(c) = out {
                ref_f[i] += c.force;
                ref_t[i] += c.torque1;
                ref_f[j] -= c.force;
                ref_t[j] += c.torque2;
            }
        }
        let mut parallel = pairs.clone();
        let (mut f, mut t) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
        pairs.step_serial(&b, dt, &material, 0.0, &mut f, &mut t);
        let (mut pf, mut pt) = (vec![V3::repeat(9.0); n], vec![V3::repeat(9.0); n]);
        parallel.step_parallel(&b, dt, &material, 0.0, &mut pf, &mut pt);
        assert_eq!(bits(&f), bits(&ref_f));
        assert_eq!(bits(&t), bits(&ref_t));
        assert_eq!(bits(&pf), bits(&ref_f));
        assert_eq!(bits(&pt), bits(&ref_t));
        let contacts = reference.iter().filter(|c| c.active).count();
        assert!(contacts > 1000, "{contacts} contacts");
        assert_eq!(pairs.active_count(), contacts);
        for (p, c) in reference.iter().enumerate() {
            assert_eq!(pairs.active[p], c.active, "pair {p}");
            if c.active {
                assert_eq!(pairs.state[p].to_contact(true), *c, "pair {p}");
                assert_eq!(parallel.state[p], pairs.state[p], "pair {p}");
            }
        }
    }

    /// Spheres moving at random (and growing) for many steps: the contacts found with the
    /// idle-pair deadlines are those of testing every pair at every step.
    #[test]
    fn idle_pairs_are_tested_before_they_can_touch() {
        let (mut pos, mut radius, _, _, keys) = scene(11, 7);
        let n = pos.len();
        let mut u = rng(3);
        let material = FrictMat::default();
        let dt = 1e-3;
        let zero = vec![V3::zeros(); n];
        let mut pairs = SpherePairs::default();
        let mut parallel = SpherePairs::default();
        let mut motion = 0.0;
        pairs.rebuild(keys.clone(), &pos, &radius, motion);
        parallel.rebuild(keys.clone(), &pos, &radius, motion);
        let mut births = 0;
        let mut deaths = 0;
        for step in 0..400 {
            let b = Bodies::new(&pos, &radius, &zero, &zero);
            let before = pairs.active.clone();
            let (mut f, mut t) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
            pairs.step_serial(&b, dt, &material, motion, &mut f, &mut t);
            let (mut pf, mut pt) = (f.clone(), t.clone());
            parallel.step_parallel(&b, dt, &material, motion, &mut pf, &mut pt);
            assert_eq!(bits(&pf), bits(&f), "step {step}");
            assert_eq!(pairs.active, parallel.active, "step {step}");
            for (p, &(i, j)) in keys.iter().enumerate() {
                let (i, j) = (i as usize, j as usize);
                let d = (pos[j] - pos[i]).norm();
                let touching = d <= radius[i] + radius[j];
                assert_eq!(pairs.active[p], touching, "step {step} pair {p}");
                births += (!before[p] && touching) as usize;
                deaths += (before[p] && !touching) as usize;
            }
            // move: random velocities of a few 1e-3 per step, and some growth
            let mut vmax: f64 = 0.0;
            for x in pos.iter_mut() {
                let v = V3::new(u(), u(), u()) * 2.0;
                vmax = vmax.max(v.norm());
                *x += v * dt;
            }
            motion += vmax * dt * (1.0 + 1e-12) + 1e-15 * 10.0;
            if step % 50 == 49 {
                let mut growth: f64 = 0.0;
                for r in radius.iter_mut() {
                    let r0 = *r;
                    *r *= 1.002;
                    growth = growth.max(*r - r0);
                }
                motion += growth * (1.0 + 1e-12);
            }
        }
        assert!(
            births > 50 && deaths > 50,
            "births {births}, deaths {deaths}"
        );
        let runs: usize = pairs.runs.iter().map(|r| r.contacts.len()).sum();
        assert_eq!(runs, pairs.active_count());
    }

    #[test]
    fn rebuild_keeps_the_contacts_of_remaining_pairs() {
        let (pos, radius, vel, ang_vel, keys) = scene(3, 6);
        let n = pos.len();
        let b = Bodies::new(&pos, &radius, &vel, &ang_vel);
        let mut pairs = SpherePairs::default();
        pairs.rebuild(keys.clone(), &pos, &radius, 0.0);
        let (mut f, mut t) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
        pairs.step_serial(&b, 1e-3, &FrictMat::default(), 0.0, &mut f, &mut t);
        let before: Vec<_> = pairs.contacts().collect();
        // drop every third pair
        let kept: Vec<(u32, u32)> = keys.iter().copied().step_by(3).collect();
        pairs.rebuild(kept.clone(), &pos, &radius, 0.0);
        let after: Vec<_> = pairs.contacts().collect();
        let expected: Vec<_> = before
            .into_iter()
            .filter(|(k, _)| kept.binary_search(k).is_ok())
            .collect();
        assert!(!expected.is_empty());
        assert_eq!(after, expected);
    }
}
