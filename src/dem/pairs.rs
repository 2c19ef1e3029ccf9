//! The sphere–sphere pairs of the Verlet list, the state of their contacts, and one step of
//! `Ig2_Sphere_Sphere_ScGeom` + `Law2_ScGeom_FrictPhys_CundallStrack` over all of them, four
//! contacts at a time.
//!
//! Storage: the pairs sorted by `(i, j)`, `i < j` (internal sphere indices), cut in runs of
//! about [`PAIRS_PER_RUN`] pairs (ending where `i` changes); per run the contacts, in pair
//! order, each a record with its two spheres and its state (read and written in sequence by
//! the contact law), and the other pairs ("idle"), in pair order, each with the motion at which
//! it is due for a test. No hashing anywhere; a contact is created or erased by a merge into
//! its run's lists.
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
//! 2. the contact law runs on the listed pairs four at a time: in one AVX register where the CPU
//!    has AVX (checked at run time; the code is compiled for it in a `target_feature` function),
//!    else in two SSE2 registers side by side ([`F4Avx`], [`F4`]), with exactly the arithmetic of
//!    [`sphere_sphere_step`](super::contact::sphere_sphere_step), which a test holds both to bit
//!    for bit;
//! 3. the forces reach the bodies. Serial path: each contact's force is added to its two
//!    bodies, in pair order. Parallel path: the runs are grouped in a few tasks of consecutive
//!    runs; a body all of whose pairs lie in one task is that task's, which adds the forces to
//!    it directly, in pair order; the forces on the other ("shared") bodies are stored per
//!    contact side and summed per body afterwards, in pair order. Both paths add the same
//!    numbers in the same order to each body, so they give the same bits, on any number of
//!    threads and whatever the split into tasks.
//!
//! This module knows nothing of walls, permanent forces, the integrator or the time step.

use super::contact::ContactState;
#[cfg(target_arch = "x86_64")]
use super::lanes::F4Avx;
use super::lanes::{has_avx, prefetch, Lanes, Vl, F4};
use super::material::{contact_physics, ContactPhysics, FrictMat};
use nalgebra::Vector3;
use rayon::prelude::*;

type V3 = Vector3<f64>;

/// Pairs per run of the list, about (a run ends where `i` changes). Creating or erasing a
/// contact costs a merge of its run's lists.
const PAIRS_PER_RUN: usize = 1024;
/// Pairs per task of the parallel path, at least (the result does not depend on it).
const PAIRS_PER_TASK: usize = 4096;
/// Tasks of the parallel path, at most: a few per core balances the load, and each task
/// boundary makes the bodies across it shared.
const MAX_TASKS: usize = 8;
/// From this many spheres up the sphere data no longer fits the caches near the core, and the
/// contact law prefetches the data of the spheres `j` a few contacts ahead (the spheres `i`
/// come in order, which the hardware prefetcher follows).
const PREFETCH_MIN_BODIES: usize = 8192;
/// How many contacts ahead the contact law prefetches sphere data (see [`PREFETCH_MIN_BODIES`]).
const PREFETCH_AHEAD: usize = 7;
/// Shared bodies per task of the parallel gather.
const BODIES_PER_TASK: usize = 256;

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
    fn to_contact(self) -> ContactState {
        ContactState {
            active: true,
            phys: self.phys,
            normal: V3::from(self.normal),
            penetration: self.penetration,
            shear_force: V3::from(self.shear),
        }
    }
}

/// One contact: its pair, its spheres, where its forces go on the parallel path, its state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Contact {
    pair: u32,
    i: u32,
    j: u32,
    /// Slot in `SpherePairs::out` when i or j is a shared body, else `NO_SLOT`.
    slot: u32,
    state: PairState,
}

const NO_SLOT: u32 = u32::MAX;

/// Force of one contact at this step, stored per contact with a shared body (parallel path).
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

/// Forces of `N` contacts, one per lane.
struct LaneForces<L> {
    /// Force on sphere i.
    force: Vl<L>,
    torque_i: Vl<L>,
    torque_j: Vl<L>,
    /// Bit k set: the contact of lane k has opened (`un < 0`) and is erased.
    erased: u32,
}

/// Per lane, the 3-vector of `v`.
#[inline(always)]
fn unpack<L: Lanes<N>, const N: usize>(v: &Vl<L>) -> [[f64; 3]; N] {
    let (x, y, z) = (v.x.to_array(), v.y.to_array(), v.z.to_array());
    std::array::from_fn(|k| [x[k], y[k], z[k]])
}

impl<L> LaneForces<L> {
    #[inline(always)]
    fn lanes<const N: usize>(&self) -> [PairForce; N]
    where
        L: Lanes<N>,
    {
        let (f, ti, tj) = (
            unpack(&self.force),
            unpack(&self.torque_i),
            unpack(&self.torque_j),
        );
        std::array::from_fn(|k| PairForce {
            force: f[k],
            torque_i: ti[k],
            torque_j: tj[k],
        })
    }
}

/// The contact law on contacts `ks` of `contacts` (a contact may come more than once: the
/// lanes past the end of a run repeat its last contact). Updates their states (an opened
/// contact's is left for the caller) and returns their forces.
///
/// Per lane this is [`sphere_sphere_step`](super::contact::sphere_sphere_step) operation for
/// operation (so the same bits): the ratcheting-free relative velocity, the shear force rotated with the contact
/// (orthonormal axis `n_old × n`, twist `½ dt n_old·(ω_i + ω_j)`), `Fs −= ks Δus`, the Coulomb
/// cap `|Fs| ≤ |Fn| tan φ`, and the torques `(r − un/2) n × F`.
///
/// # Safety
/// Every index of `ks` must be below `contacts.len()`, and every sphere index of the contacts
/// below `b.len()`.
#[inline(always)]
unsafe fn contact_lanes<L: Lanes<N>, const N: usize>(
    contacts: &mut [Contact],
    b: &Bodies,
    ks: [usize; N],
    dt: f64,
) -> LaneForces<L> {
    let (ii, jj) = (
        ks.map(|k| contacts.get_unchecked(k).i as usize),
        ks.map(|k| contacts.get_unchecked(k).j as usize),
    );
    let s = |l: usize| &contacts.get_unchecked(ks[l]).state;
    let kn = L::from_fn(|l| s(l).phys.kn);
    let ks_ = L::from_fn(|l| s(l).phys.ks);
    let tan_phi = L::from_fn(|l| s(l).phys.tan_phi);
    let o = Vl {
        x: L::from_fn(|l| s(l).normal[0]),
        y: L::from_fn(|l| s(l).normal[1]),
        z: L::from_fn(|l| s(l).normal[2]),
    };
    let mut shear = Vl {
        x: L::from_fn(|l| s(l).shear[0]),
        y: L::from_fn(|l| s(l).shear[1]),
        z: L::from_fn(|l| s(l).shear[2]),
    };
    let x1: Vl<L> = Vl::gather(b.pos.as_ptr(), ii);
    let x2: Vl<L> = Vl::gather(b.pos.as_ptr(), jj);
    let r1 = L::from_fn(|l| *b.radius.get_unchecked(ii[l]));
    let r2 = L::from_fn(|l| *b.radius.get_unchecked(jj[l]));
    let branch = x2 - x1;
    let dist = branch.dot(&branch).sqrt();
    let inv = L::splat(1.0) / dist;
    let n = branch.scale(inv);
    let pen = r1 + r2 - dist;
    let fn_mag = kn * pen;
    let normal_force = n.scale(fn_mag);
    // the stored shear force, rotated with the contact plane: Fs −= Fs × (o × n), then
    // Fs −= Fs × (½ dt (o·(ω1 + ω2)) o), o the normal of the last step
    let w1: Vl<L> = Vl::gather(b.ang_vel.as_ptr(), ii);
    let w2: Vl<L> = Vl::gather(b.ang_vel.as_ptr(), jj);
    let orthonormal = o.cross(&n);
    let angle = L::splat(dt * 0.5) * o.dot(&(w1 + w2));
    let twist = o.scale(angle);
    shear = shear - shear.cross(&orthonormal);
    shear = shear - shear.cross(&twist);
    // ratcheting-free relative velocity: α (v2 − v1) + ω2 × (−r2 n) − ω1 × (r1 n), written
    // α (v2 − v1) + n × (r1 ω1 + r2 ω2), tangential
    let alpha = (r1 + r2) * inv;
    let v1: Vl<L> = Vl::gather(b.vel.as_ptr(), ii);
    let v2: Vl<L> = Vl::gather(b.vel.as_ptr(), jj);
    let mut rel = (v2 - v1).scale(alpha) + n.cross(&(w1.scale(r1) + w2.scale(r2)));
    rel = rel - n.scale(n.dot(&rel));
    shear = shear - rel.scale(L::splat(dt) * ks_);
    // Coulomb: |Fs| ≤ |Fn| tan φ, |Fn| = kn un (a zero friction angle zeroes the shear force
    // outright)
    let max_fs = (fn_mag * fn_mag) * (tan_phi * tan_phi);
    let fs2 = shear.dot(&shear);
    let slip = fs2.gt(max_fs);
    // every lane scaled, by exactly 1 where it does not slip: no branch to mispredict
    let k = L::select(slip, (max_fs / fs2).sqrt(), L::splat(1.0));
    shear = shear.scale(k);
    let frictionless = tan_phi.eq(L::splat(0.0));
    if L::bits(frictionless) != 0 {
        shear = Vl {
            x: L::zero_or(frictionless, shear.x),
            y: L::zero_or(frictionless, shear.y),
            z: L::zero_or(frictionless, shear.z),
        };
    }
    let (nl, sl, pl) = (unpack(&n), unpack(&shear), pen.to_array());
    for lane in 0..N {
        let st = &mut contacts.get_unchecked_mut(ks[lane]).state;
        st.normal = nl[lane];
        st.penetration = pl[lane];
        st.shear = sl[lane];
    }
    let force = -normal_force - shear;
    let nxf = n.cross(&force);
    let half = L::splat(0.5);
    LaneForces {
        force,
        torque_i: nxf.scale(r1 - half * pen),
        torque_j: nxf.scale(r2 - half * pen),
        erased: L::bits(pen.lt(L::splat(0.0))),
    }
}

/// Relative round-off margin on a gap (of the radii sum): far above the rounding of the gap
/// and of the contact test, far below any motion that matters.
const GAP_MARGIN: f64 = 1e-9;

/// When an idle pair is due again: it cannot touch before the motion accumulator (see
/// [`SpherePairs::step_serial`]) has grown by half its gap, less a round-off margin.
#[inline(always)]
fn due_after(motion: f64, gap: f64, reach: f64) -> f64 {
    motion + 0.5 * (gap - GAP_MARGIN * reach)
}

/// A run of consecutive pairs: its contacts and its idle pairs, both in pair order.
#[derive(Clone, Debug, Default)]
struct PairRun {
    contacts: Vec<Contact>,
    /// Idle pairs (global indices), each with the motion at which it must be tested again.
    idle: Vec<u32>,
    due: Vec<f64>,
    /// Scratch: contacts created at this step with their places in `idle`, and the places in
    /// `contacts` of the contacts erased.
    born: Vec<Contact>,
    born_at: Vec<u32>,
    /// Scratch: the places in `idle` of the pairs due at this step.
    due_now: Vec<u32>,
    died: Vec<u32>,
    merged: Vec<Contact>,
}

/// Up to this many contacts created or erased in a run at one step are moved in place (a
/// memmove each); more are merged.
const FEW_CHANGES: usize = 4;

impl PairRun {
    /// Test the idle pairs that are due (Ig2_Sphere_Sphere_ScGeom's `(r1 + r2)² ≥ d²`, as
    /// sphere_sphere_step writes it); those that touch become contacts (physics of
    /// `Ip2_FrictMat_FrictMat_FrictPhys`, zero shear force, zero stored normal) and join the
    /// contact list in pair order; the others are due again after half their gap.
    ///
    /// # Safety
    /// Every sphere index in `keys` must be below `b.len()` and the idle pairs below
    /// `keys.len()`.
    #[inline(always)]
    unsafe fn wake(
        &mut self,
        keys: &[(u32, u32)],
        slot_of: &[u32],
        b: &Bodies,
        material: &FrictMat,
        motion: f64,
    ) {
        self.born.clear();
        self.born_at.clear();
        // the pairs due, listed without a branch per idle pair (which pairs are due follows
        // no pattern a branch predictor could learn)
        self.due_now.resize(self.idle.len(), 0);
        let mut count = 0;
        for (q, due) in self.due.iter().enumerate() {
            *self.due_now.get_unchecked_mut(count) = q as u32;
            count += 1 - (*due > motion) as usize;
        }
        for &q in self.due_now.get_unchecked(..count) {
            let (p, due) = (
                self.idle.get_unchecked(q as usize),
                self.due.get_unchecked_mut(q as usize),
            );
            let (i, j) = *keys.get_unchecked(*p as usize);
            let (iu, ju) = (i as usize, j as usize);
            let (xi, xj) = (b.pos.get_unchecked(iu), b.pos.get_unchecked(ju));
            let (ri, rj) = (*b.radius.get_unchecked(iu), *b.radius.get_unchecked(ju));
            let (dx, dy, dz) = (xj.x - xi.x, xj.y - xi.y, xj.z - xi.z);
            let reach = ri + rj;
            let dist2 = dx * dx + dy * dy + dz * dz;
            if reach * reach - dist2 < 0.0 {
                *due = due_after(motion, dist2.sqrt() - reach, reach);
                continue;
            }
            self.born_at.push(q);
            self.born.push(Contact {
                pair: *p,
                i,
                j,
                slot: *slot_of.get_unchecked(*p as usize),
                state: PairState {
                    phys: contact_physics(material, ri, material, rj),
                    ..PairState::default()
                },
            });
        }
        if self.born.is_empty() {
            return;
        }
        if self.born.len() <= FEW_CHANGES {
            for &q in self.born_at.iter().rev() {
                self.idle.remove(q as usize);
                self.due.remove(q as usize);
            }
            for c in &self.born {
                let at = self.contacts.partition_point(|x| x.pair < c.pair);
                self.contacts.insert(at, *c);
            }
            return;
        }
        let mut k = 0;
        let mut gone = self.born_at.iter().peekable();
        for q in 0..self.idle.len() {
            if gone.peek() == Some(&&(q as u32)) {
                gone.next();
            } else {
                self.idle[k] = self.idle[q];
                self.due[k] = self.due[q];
                k += 1;
            }
        }
        self.idle.truncate(k);
        self.due.truncate(k);
        self.merged.clear();
        merge_by(&self.contacts, &self.born, |c| c.pair, &mut self.merged);
        std::mem::swap(&mut self.contacts, &mut self.merged);
    }

    /// After the contact law: the contacts that opened (their places listed in `died`) leave
    /// the contact list and become idle pairs, due at once.
    fn retire(&mut self, motion: f64) {
        if self.died.is_empty() {
            return;
        }
        if self.died.len() <= FEW_CHANGES {
            for &k in self.died.iter().rev() {
                let pair = self.contacts.remove(k as usize).pair;
                let at = self.idle.partition_point(|&p| p < pair);
                self.idle.insert(at, pair);
                self.due.insert(at, motion);
            }
            self.died.clear();
            return;
        }
        let died: Vec<u32> = self
            .died
            .iter()
            .map(|&k| self.contacts[k as usize].pair)
            .collect();
        let mut d = 0;
        self.contacts.retain(|c| {
            let gone = d < died.len() && died[d] == c.pair;
            d += gone as usize;
            !gone
        });
        let mut idle = Vec::with_capacity(self.idle.len() + died.len());
        let mut due = Vec::with_capacity(idle.capacity());
        let (mut a, mut o) = (0, 0);
        while a < self.idle.len() || o < died.len() {
            if o == died.len() || (a < self.idle.len() && self.idle[a] < died[o]) {
                idle.push(self.idle[a]);
                due.push(self.due[a]);
                a += 1;
            } else {
                idle.push(died[o]);
                due.push(motion);
                o += 1;
            }
        }
        self.idle = idle;
        self.due = due;
        self.died.clear();
    }

    /// The contact law on the run's contacts, four at a time (AVX lanes where `avx`);
    /// `sink.put(contact, force)` receives each force in pair order, or `None` for a contact
    /// that opened (then listed for [`PairRun::retire`]). `prefetch`: see
    /// [`PREFETCH_MIN_BODIES`]. The lane type changes the speed only, never the bits.
    ///
    /// # Safety
    /// Every sphere index of the contacts must be below `b.len()`; `avx` only where the CPU
    /// has AVX.
    #[inline(always)]
    unsafe fn law(&mut self, avx: bool, prefetch: bool, b: &Bodies, dt: f64, sink: &mut impl Sink) {
        #[cfg(target_arch = "x86_64")]
        if avx {
            return if prefetch {
                self.law_avx::<true>(b, dt, sink)
            } else {
                self.law_avx::<false>(b, dt, sink)
            };
        }
        let _ = avx;
        if prefetch {
            self.law_lanes::<F4, true>(b, dt, sink)
        } else {
            self.law_lanes::<F4, false>(b, dt, sink)
        }
    }

    /// [`PairRun::law_lanes`] compiled with AVX, on AVX lanes.
    ///
    /// # Safety
    /// As [`PairRun::law`]; the CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn law_avx<const PREFETCH: bool>(&mut self, b: &Bodies, dt: f64, sink: &mut impl Sink) {
        self.law_lanes::<F4Avx, PREFETCH>(b, dt, sink)
    }

    /// The contact law on lanes `L`, four contacts at a time.
    ///
    /// # Safety
    /// As [`PairRun::law`].
    #[inline(always)]
    unsafe fn law_lanes<L: Lanes<4>, const PREFETCH: bool>(
        &mut self,
        b: &Bodies,
        dt: f64,
        sink: &mut impl Sink,
    ) {
        const N: usize = 4;
        let count = self.contacts.len();
        let mut k = 0;
        while k < count {
            let ks: [usize; N] = std::array::from_fn(|l| (k + l).min(count - 1));
            if PREFETCH {
                for l in 0..N {
                    let q = k + PREFETCH_AHEAD + l;
                    if q < count {
                        let j = self.contacts.get_unchecked(q).j as usize;
                        prefetch(b.pos.as_ptr().add(j));
                        prefetch(b.vel.as_ptr().add(j));
                        prefetch(b.ang_vel.as_ptr().add(j));
                        prefetch(b.radius.as_ptr().add(j));
                    }
                }
            }
            let lanes = contact_lanes::<L, N>(&mut self.contacts, b, ks, dt);
            let forces: [PairForce; N] = lanes.lanes();
            for (lane, f) in forces.iter().enumerate().take((count - k).min(N)) {
                let c = self.contacts.get_unchecked(k + lane);
                if lanes.erased & (1 << lane) != 0 {
                    self.died.push((k + lane) as u32);
                    sink.put(c, None);
                } else {
                    sink.put(c, Some(*f));
                }
            }
            k += N;
        }
    }
}

/// Where the contact law's forces go: `put(contact, force)` for each contact in pair order,
/// `None` for a contact that opened.
trait Sink {
    fn put(&mut self, c: &Contact, f: Option<PairForce>);
}

/// Serial path: each force added to its two bodies.
struct SerialSink<'a> {
    force: &'a mut [V3],
    torque: &'a mut [V3],
}

impl Sink for SerialSink<'_> {
    #[inline(always)]
    fn put(&mut self, c: &Contact, f: Option<PairForce>) {
        if let Some(f) = f {
            let (i, j) = (c.i as usize, c.j as usize);
            // SAFETY: every key is below n_bodies (checked in rebuild) = force.len()
            unsafe {
                *self.force.get_unchecked_mut(i) += V3::from(f.force);
                *self.torque.get_unchecked_mut(i) += V3::from(f.torque_i);
                *self.force.get_unchecked_mut(j) -= V3::from(f.force);
                *self.torque.get_unchecked_mut(j) += V3::from(f.torque_j);
            }
        }
    }
}

/// Parallel path, one task: the forces on the bodies the task owns are added to them, those
/// of the contacts with a shared body stored in their slot of `out`.
struct TaskSink<'a> {
    force: Shared<V3>,
    torque: Shared<V3>,
    out: Shared<PairForce>,
    shared_flag: &'a [bool],
}

impl Sink for TaskSink<'_> {
    #[inline(always)]
    fn put(&mut self, c: &Contact, f: Option<PairForce>) {
        let f = f.unwrap_or_default();
        let (i, j) = (c.i as usize, c.j as usize);
        // SAFETY: see step_parallel: the task alone writes the bodies it owns and the slots of
        // its contacts; every key is below force.len(), every slot below out.len()
        unsafe {
            let (own_i, own_j) = if c.slot == NO_SLOT {
                (true, true)
            } else {
                *self.out.0.add(c.slot as usize) = f;
                (
                    !*self.shared_flag.get_unchecked(i),
                    !*self.shared_flag.get_unchecked(j),
                )
            };
            if own_i {
                *self.force.0.add(i) += V3::from(f.force);
                *self.torque.0.add(i) += V3::from(f.torque_i);
            }
            if own_j {
                *self.force.0.add(j) -= V3::from(f.force);
                *self.torque.0.add(j) += V3::from(f.torque_j);
            }
        }
    }
}

/// `a ∪ b` into `out`, both sorted by `key` (disjoint).
fn merge_by<T: Copy>(a: &[T], b: &[T], key: impl Fn(&T) -> u32, out: &mut Vec<T>) {
    let (mut x, mut y) = (0, 0);
    while x < a.len() || y < b.len() {
        if y == b.len() || (x < a.len() && key(&a[x]) < key(&b[y])) {
            out.push(a[x]);
            x += 1;
        } else {
            out.push(b[y]);
            y += 1;
        }
    }
}

/// A pointer that tasks share to write disjoint elements of one slice.
#[derive(Clone, Copy)]
struct Shared<T>(*mut T);
// SAFETY: only used to write elements that one task alone writes (see the parallel step)
unsafe impl<T> Send for Shared<T> {}
unsafe impl<T> Sync for Shared<T> {}

/// A task of the parallel path: consecutive runs, and the bodies it owns.
#[derive(Clone, Debug, Default)]
struct Task {
    runs: std::ops::Range<usize>,
    /// Bodies all of whose pairs are in this task's runs (their sums are the task's).
    owned: Vec<u32>,
}

/// The pairs of the Verlet list and their contacts.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpherePairs {
    /// `(i, j)`, `i < j`, sorted.
    keys: Vec<(u32, u32)>,
    runs: Vec<PairRun>,
    /// First pair of each run, and the number of pairs at the end.
    run_start: Vec<u32>,
    /// Number of spheres the keys refer to (every key is below it).
    n_bodies: usize,
    // ---- parallel path, fixed at the rebuild
    tasks: Vec<Task>,
    /// Per pair: its slot in `out` if one of its spheres is shared, else `NO_SLOT`.
    slot_of: Vec<u32>,
    /// Forces of this step of the pairs with a slot (zero while not in contact).
    out: Vec<PairForce>,
    /// `out` is zero for every pair not in contact (false after a serial step).
    out_valid: bool,
    /// Shared bodies, and per shared body its pairs' slots in pair order, each `slot << 1`
    /// plus 1 when the body is the pair's i: `entries[start[k]..start[k + 1]]`.
    shared: Vec<u32>,
    shared_start: Vec<u32>,
    shared_entries: Vec<u32>,
    /// Per body: shared.
    shared_flag: Vec<bool>,
    /// Bodies in no pair (their contact force is zero).
    lonely: Vec<u32>,
    /// Pairs per run and per task (0: [`PAIRS_PER_RUN`], [`PAIRS_PER_TASK`]); tests make them
    /// small.
    sizes: (usize, usize),
    /// Never use AVX lanes (tests compare the two lane types).
    no_avx: bool,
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
        let run_size = if self.sizes.0 > 0 {
            self.sizes.0
        } else {
            PAIRS_PER_RUN
        };
        let task_size = if self.sizes.1 > 0 {
            self.sizes.1
        } else {
            PAIRS_PER_TASK
        };
        // runs of about run_size pairs, ending where i changes
        let mut run_start = vec![0u32];
        for p in 1..keys.len() {
            if p - *run_start.last().unwrap() as usize >= run_size && keys[p].0 != keys[p - 1].0 {
                run_start.push(p as u32);
            }
        }
        run_start.push(keys.len() as u32);
        // tasks of consecutive runs, and the bodies each owns
        let n_runs = run_start.len() - 1;
        let n_tasks = (keys.len() / task_size)
            .clamp(1, MAX_TASKS)
            .min(n_runs.max(1));
        let mut tasks: Vec<Task> = Vec::with_capacity(n_tasks);
        let mut r = 0;
        for t in 0..n_tasks {
            let end_pair = keys.len() * (t + 1) / n_tasks;
            let first = r;
            while r < n_runs && (run_start[r] as usize) < end_pair {
                r += 1;
            }
            if t + 1 == n_tasks {
                r = n_runs;
            }
            tasks.push(Task {
                runs: first..r,
                owned: Vec::new(),
            });
        }
        const NONE: u32 = u32::MAX;
        const SHARED: u32 = u32::MAX - 1;
        let mut owner = vec![NONE; n_bodies];
        for (t, task) in tasks.iter().enumerate() {
            let pairs = run_start[task.runs.start] as usize..run_start[task.runs.end] as usize;
            for &(i, j) in &keys[pairs] {
                for b in [i as usize, j as usize] {
                    owner[b] = match owner[b] {
                        NONE => t as u32,
                        o if o == t as u32 => o,
                        _ => SHARED,
                    };
                }
            }
        }
        let mut lonely = Vec::new();
        let mut shared = Vec::new();
        for (b, &o) in owner.iter().enumerate() {
            match o {
                NONE => lonely.push(b as u32),
                SHARED => shared.push(b as u32),
                t => tasks[t as usize].owned.push(b as u32),
            }
        }
        let mut slot_of = vec![NO_SLOT; keys.len()];
        let mut slots = 0u32;
        for (p, &(i, j)) in keys.iter().enumerate() {
            if owner[i as usize] == SHARED || owner[j as usize] == SHARED {
                slot_of[p] = slots;
                slots += 1;
            }
        }
        // per shared body its pairs in pair order: pairs (·, b) come before pairs (b, ·)
        let mut index_of = vec![u32::MAX; n_bodies];
        for (k, &b) in shared.iter().enumerate() {
            index_of[b as usize] = k as u32;
        }
        let mut count = vec![0u32; shared.len() + 1];
        for &(i, j) in &keys {
            for b in [i, j] {
                if index_of[b as usize] != u32::MAX {
                    count[index_of[b as usize] as usize + 1] += 1;
                }
            }
        }
        for k in 0..shared.len() {
            count[k + 1] += count[k];
        }
        let shared_start = count.clone();
        let mut fill = count;
        let mut shared_entries = vec![0u32; *shared_start.last().unwrap() as usize];
        for (p, &(i, j)) in keys.iter().enumerate() {
            for (b, side_i) in [(j, 0), (i, 1)] {
                let k = index_of[b as usize];
                if k != u32::MAX {
                    shared_entries[fill[k as usize] as usize] = slot_of[p] << 1 | side_i;
                    fill[k as usize] += 1;
                }
            }
        }
        // the contacts of the old list that remain, in the new runs
        let mut old = self
            .runs
            .iter()
            .flat_map(|r| r.contacts.iter())
            .map(|c| ((c.i, c.j), c.state))
            .peekable();
        let mut runs = Vec::with_capacity(n_runs);
        for w in run_start.windows(2) {
            let mut run = PairRun::default();
            for p in w[0]..w[1] {
                let k = keys[p as usize];
                while old.peek().is_some_and(|(ok, _)| *ok < k) {
                    old.next();
                }
                match old.peek() {
                    Some(&(ok, state)) if ok == k => {
                        run.contacts.push(Contact {
                            pair: p,
                            i: k.0,
                            j: k.1,
                            slot: slot_of[p as usize],
                            state,
                        });
                        old.next();
                    }
                    _ => {
                        run.idle.push(p);
                        run.due.push(motion);
                    }
                }
            }
            runs.push(run);
        }
        drop(old);
        self.out = vec![PairForce::default(); slots as usize];
        self.out_valid = false;
        self.keys = keys;
        self.runs = runs;
        self.run_start = run_start;
        self.n_bodies = n_bodies;
        self.tasks = tasks;
        self.slot_of = slot_of;
        self.shared_flag = owner.iter().map(|&o| o == SHARED).collect();
        self.shared = shared;
        self.shared_start = shared_start;
        self.shared_entries = shared_entries;
        self.lonely = lonely;
    }

    pub fn len(&self) -> usize {
        self.keys.len()
    }

    fn avx(&self) -> bool {
        !self.no_avx && has_avx()
    }

    fn all(&self) -> impl Iterator<Item = &Contact> + '_ {
        self.runs.iter().flat_map(|r| r.contacts.iter())
    }

    /// Number of contacts.
    pub fn active_count(&self) -> usize {
        self.runs.iter().map(|r| r.contacts.len()).sum()
    }

    /// The contacts in pair order: `(i, j)` and the state seen from i as body 1.
    pub fn contacts(&self) -> impl Iterator<Item = ((u32, u32), ContactState)> + '_ {
        self.all().map(|c| ((c.i, c.j), c.state.to_contact()))
    }

    /// The contacts in compression (`un > 0`), in pair order, as `(i, j, state)`.
    pub fn loaded(&self) -> impl Iterator<Item = (usize, usize, &PairState)> + '_ {
        self.all()
            .filter(|c| c.state.penetration > 0.0)
            .map(|c| (c.i as usize, c.j as usize, &c.state))
    }

    fn states_mut(&mut self) -> impl Iterator<Item = &mut PairState> + '_ {
        self.runs
            .iter_mut()
            .flat_map(|r| r.contacts.iter_mut())
            .map(|c| &mut c.state)
    }

    /// Set `tan φ` of every contact.
    pub fn set_tan_phi(&mut self, tan_phi: f64) {
        for s in self.states_mut() {
            s.phys.tan_phi = tan_phi;
        }
    }

    /// Scale `kn` and `ks` of every contact by `m`.
    pub fn scale_stiffness(&mut self, m: f64) {
        for s in self.states_mut() {
            s.phys.kn *= m;
            s.phys.ks *= m;
        }
    }

    /// Sum of `|Fn + Fs|` over the contacts (in pair order), with their number.
    pub fn force_magnitudes(&self) -> (f64, usize) {
        let mut sum = 0.0;
        let mut count = 0;
        for c in self.all() {
            sum += (c.state.to_contact().normal_force() + V3::from(c.state.shear)).norm();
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
        let (keys, slot_of) = (&self.keys, &self.slot_of);
        let prefetch = b.len() >= PREFETCH_MIN_BODIES;
        let avx = self.avx();
        let mut sink = SerialSink { force, torque };
        for run in &mut self.runs {
            // SAFETY: every key is below n_bodies (checked in rebuild) = b.len(), and the runs
            // hold pairs of the list
            unsafe {
                run.wake(keys, slot_of, b, material, motion);
                run.law(avx, prefetch, b, dt, &mut sink);
            }
            run.retire(motion);
        }
    }

    /// The same step in parallel (see the module doc). `force` and `torque` are overwritten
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
            self.out.iter_mut().for_each(|f| *f = PairForce::default());
            self.out_valid = true;
        }
        let avx = self.avx();
        let (keys, slot_of) = (&self.keys, &self.slot_of);
        let (fp, tp) = (Shared(force.as_mut_ptr()), Shared(torque.as_mut_ptr()));
        let out = Shared(self.out.as_mut_ptr());
        // the tasks' runs, as disjoint mutable slices
        let mut work: Vec<(&Task, &mut [PairRun])> = Vec::with_capacity(self.tasks.len());
        let mut rest = &mut self.runs[..];
        for task in &self.tasks {
            let (mine, others) = rest.split_at_mut(task.runs.len());
            work.push((task, mine));
            rest = others;
        }
        let shared_flag = &self.shared_flag;
        work.into_par_iter().for_each(|(task, runs)| {
            // SAFETY: the task alone writes the force and torque of the bodies it owns, and the
            // out slots of its contacts (a pair belongs to one run, a run to one task); every
            // key is below n_bodies = force.len() (checked in rebuild), every slot below
            // out.len()
            unsafe {
                let (fp, tp, out) = (fp, tp, out);
                for &body in &task.owned {
                    *fp.0.add(body as usize) = V3::zeros();
                    *tp.0.add(body as usize) = V3::zeros();
                }
                for run in runs {
                    run.wake(keys, slot_of, b, material, motion);
                    let mut sink = TaskSink {
                        force: fp,
                        torque: tp,
                        out,
                        shared_flag,
                    };
                    run.law(avx, true, b, dt, &mut sink);
                    run.retire(motion);
                }
            }
        });
        // the shared bodies: their pairs' forces in pair order
        let (out, entries, start) = (&self.out, &self.shared_entries, &self.shared_start);
        self.shared
            .par_chunks(BODIES_PER_TASK)
            .enumerate()
            .for_each(|(chunk, bodies)| {
                for (k, &body) in bodies.iter().enumerate() {
                    let k = chunk * BODIES_PER_TASK + k;
                    let mut fs = V3::zeros();
                    let mut ts = V3::zeros();
                    for &e in &entries[start[k] as usize..start[k + 1] as usize] {
                        let c = &out[(e >> 1) as usize];
                        if e & 1 == 1 {
                            fs += V3::from(c.force);
                            ts += V3::from(c.torque_i);
                        } else {
                            fs -= V3::from(c.force);
                            ts += V3::from(c.torque_j);
                        }
                    }
                    // SAFETY: a shared body is written here only, once; body < force.len()
                    unsafe {
                        let (fp, tp) = (fp, tp);
                        *fp.0.add(body as usize) = fs;
                        *tp.0.add(body as usize) = ts;
                    }
                }
            });
        for &body in &self.lonely {
            force[body as usize] = V3::zeros();
            torque[body as usize] = V3::zeros();
        }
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

    /// The state of every pair (inactive ones default).
    fn small_runs() -> SpherePairs {
        SpherePairs {
            sizes: (200, 700),
            ..SpherePairs::default()
        }
    }

    fn states(pairs: &SpherePairs) -> Vec<ContactState> {
        let mut out = vec![ContactState::default(); pairs.len()];
        for c in pairs.all() {
            out[c.pair as usize] = c.state.to_contact();
        }
        out
    }

    #[test]
    fn lanes_match_the_scalar_kernel_bit_for_bit_on_both_paths() {
        // the AVX lanes where the CPU has them, then the portable lanes
        for no_avx in [false, true] {
            lanes_match_the_scalar_kernel(no_avx);
        }
    }

    fn lanes_match_the_scalar_kernel(no_avx: bool) {
        let (pos, radius, vel, ang_vel, keys) = scene(7, 12);
        let n = pos.len();
        let material = FrictMat::default();
        let dt = 1e-3;
        let b = Bodies::new(&pos, &radius, &vel, &ang_vel);
        let mut pairs = SpherePairs {
            no_avx,
            ..small_runs()
        };
        pairs.rebuild(keys.clone(), &pos, &radius, 0.0);
        assert!(pairs.tasks.len() > 1 && pairs.runs.len() > pairs.tasks.len());
        assert!(!pairs.shared.is_empty());
        // give the contacts some history
        let (mut f, mut t) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
        pairs.step_serial(&b, dt, &material, 0.0, &mut f, &mut t);
        // perturb the stored shear so that the rotation terms matter; some slip
        for run in &mut pairs.runs {
            for c in &mut run.contacts {
                let s = V3::new(1.0, -2.0, 0.5) * (c.pair as f64 % 7.0) * 20.0;
                c.state.shear = [s.x, s.y, s.z];
                if c.pair % 11 == 0 {
                    c.state.phys.tan_phi = 0.0; // the frictionless lanes
                }
            }
        }
        // reference: the scalar kernel on a copy of the states
        let mut reference = states(&pairs);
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
        assert_eq!(states(&pairs), reference);
        assert_eq!(states(&parallel), reference);
    }

    /// Spheres moving at random (and growing) for many steps: the contacts found with the
    /// idle-pair deadlines are those of testing every pair at every step, and the parallel
    /// path gives the serial bits.
    #[test]
    fn idle_pairs_are_tested_before_they_can_touch() {
        let (mut pos, mut radius, _, _, keys) = scene(11, 9);
        let n = pos.len();
        let mut u = rng(3);
        let material = FrictMat::default();
        let dt = 1e-3;
        let zero = vec![V3::zeros(); n];
        let mut pairs = small_runs();
        let mut motion = 0.0;
        pairs.rebuild(keys.clone(), &pos, &radius, motion);
        assert!(pairs.tasks.len() > 1);
        let mut parallel = pairs.clone();
        let mut births = 0;
        let mut deaths = 0;
        let mut before = vec![false; keys.len()];
        for step in 0..300 {
            let b = Bodies::new(&pos, &radius, &zero, &zero);
            let (mut f, mut t) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
            pairs.step_serial(&b, dt, &material, motion, &mut f, &mut t);
            let (mut pf, mut pt) = (vec![V3::repeat(9.0); n], vec![V3::repeat(9.0); n]);
            parallel.step_parallel(&b, dt, &material, motion, &mut pf, &mut pt);
            assert_eq!(bits(&pf), bits(&f), "step {step}");
            assert_eq!(bits(&pt), bits(&t), "step {step}");
            let now: Vec<bool> = states(&pairs).iter().map(|c| c.active).collect();
            assert_eq!(states(&parallel), states(&pairs), "step {step}");
            for (p, &(i, j)) in keys.iter().enumerate() {
                let (i, j) = (i as usize, j as usize);
                let d = (pos[j] - pos[i]).norm();
                let touching = d <= radius[i] + radius[j];
                assert_eq!(now[p], touching, "step {step} pair {p}");
                births += (!before[p] && touching) as usize;
                deaths += (before[p] && !touching) as usize;
            }
            before = now;
            // move: random velocities of a few 1e-3 per step, and some growth
            let mut vmax: f64 = 0.0;
            for x in pos.iter_mut() {
                let v = V3::new(u(), u(), u()) * 2.0;
                vmax = vmax.max(v.norm());
                *x += v * dt;
            }
            motion += vmax * dt * (1.0 + 1e-12) + 1e-15 * 20.0;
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
        for run in &pairs.runs {
            assert_eq!(run.contacts.len() + run.idle.len(), {
                let k = pairs
                    .runs
                    .iter()
                    .position(|r| std::ptr::eq(r, run))
                    .unwrap();
                (pairs.run_start[k + 1] - pairs.run_start[k]) as usize
            });
        }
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
