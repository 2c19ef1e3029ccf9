//! The sphere–sphere pairs of the Verlet list and the state of their contacts, and one step
//! over all of them: the pairs that start touching become contacts, the contact law runs on
//! the contacts ([`contact_lanes`](super::contact_lanes)), the contacts that opened leave, and
//! the forces reach the bodies (on the parallel path through [`parallel`](super::parallel)).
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
//! 2. the contact law runs on the listed pairs four at a time, with exactly the arithmetic of
//!    [`sphere_sphere_step`](super::contact::sphere_sphere_step), which a test here holds it to
//!    bit for bit, on both lane types and both paths;
//! 3. the forces reach the bodies. Serial path: each contact's force is added to its two
//!    bodies, in pair order. Parallel path: the runs are split in tasks, and each body gets the
//!    same sums in the same order (see [`parallel`](super::parallel)), so both paths give the
//!    same bits, on any number of threads.
//!
//! This module owns the list and the contacts' lifetimes; it knows nothing of walls, permanent
//! forces, the integrator or the time step, and leaves the arithmetic of a contact to
//! `contact_lanes` and the split into tasks to `parallel`.

use super::contact::ContactState;
use super::contact_lanes::{law, Bodies, Contact, PairForce, PairState, Sink};
use super::lanes::has_avx;
use super::material::{contact_physics, FrictMat};
use super::parallel::{Schedule, SlotForces, TaskSink};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Pairs per run of the list, about (a run ends where `i` changes). Creating or erasing a
/// contact costs a merge of its run's lists.
const PAIRS_PER_RUN: usize = 1024;
/// From this many spheres up the sphere data no longer fits the caches near the core, and the
/// serial path's contact law prefetches the data of the spheres a few contacts ahead (the
/// parallel path always does).
const PREFETCH_MIN_BODIES: usize = 8192;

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
            let (xi, xj) = (b.pos().get_unchecked(iu), b.pos().get_unchecked(ju));
            let (ri, rj) = (*b.radius().get_unchecked(iu), *b.radius().get_unchecked(ju));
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

    /// One step of the run: [`PairRun::wake`], the contact law on its contacts (their forces
    /// into `sink`, in pair order), [`PairRun::retire`].
    ///
    /// # Safety
    /// As [`PairRun::wake`]; `avx` only where the CPU has AVX.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    unsafe fn step(
        &mut self,
        keys: &[(u32, u32)],
        slot_of: &[u32],
        avx: bool,
        prefetch: bool,
        b: &Bodies,
        dt: f64,
        material: &FrictMat,
        motion: f64,
        sink: &mut impl Sink,
    ) {
        self.wake(keys, slot_of, b, material, motion);
        law(
            &mut self.contacts,
            &mut self.died,
            avx,
            prefetch,
            b,
            dt,
            sink,
        );
        self.retire(motion);
    }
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
    /// The parallel path's split of the runs into tasks, fixed at the rebuild.
    schedule: Schedule,
    /// The parallel path's forces of the contacts with a shared body.
    slot_forces: SlotForces,
    /// Pairs per run and per task (0: [`PAIRS_PER_RUN`] and the parallel path's default);
    /// tests make them small.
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
        // runs of about run_size pairs, ending where i changes
        let mut run_start = vec![0u32];
        for p in 1..keys.len() {
            if p - *run_start.last().unwrap() as usize >= run_size && keys[p].0 != keys[p - 1].0 {
                run_start.push(p as u32);
            }
        }
        run_start.push(keys.len() as u32);
        let n_runs = run_start.len() - 1;
        let schedule = Schedule::new(&keys, &run_start, n_bodies, self.sizes.1);
        let slot_of = schedule.slot_of();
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
        self.slot_forces = SlotForces::new(&schedule);
        self.keys = keys;
        self.runs = runs;
        self.run_start = run_start;
        self.n_bodies = n_bodies;
        self.schedule = schedule;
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

    /// `|Fn + Fs|` of every contact, in pair order.
    pub fn force_norms(&self) -> impl Iterator<Item = f64> + '_ {
        self.all()
            .map(|c| (c.state.to_contact().normal_force() + V3::from(c.state.shear)).norm())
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
        self.slot_forces.mark_stale();
        let (keys, slot_of) = (&self.keys, self.schedule.slot_of());
        let prefetch = b.len() >= PREFETCH_MIN_BODIES;
        let avx = self.avx();
        let mut sink = SerialSink { force, torque };
        for run in &mut self.runs {
            // SAFETY: every key is below n_bodies (checked in rebuild) = b.len(), and the runs
            // hold pairs of the list
            unsafe {
                run.step(
                    keys, slot_of, avx, prefetch, b, dt, material, motion, &mut sink,
                )
            };
        }
    }

    /// The same step in parallel (see [`parallel`](super::parallel)). `force` and `torque` are
    /// overwritten with the sums; the result is the bits [`SpherePairs::step_serial`] adds to
    /// zeroed arrays.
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
        let avx = self.avx();
        let (keys, slot_of) = (&self.keys, self.schedule.slot_of());
        let per_run = |run: &mut PairRun, sink: &mut TaskSink| {
            // SAFETY: every key is below n_bodies (checked in rebuild) = b.len(), and the runs
            // hold pairs of the list
            unsafe { run.step(keys, slot_of, avx, true, b, dt, material, motion, sink) };
        };
        self.schedule.step(
            &mut self.slot_forces,
            &mut self.runs,
            force,
            torque,
            per_run,
        );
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
        assert!(pairs.schedule.task_count() > 1 && pairs.runs.len() > pairs.schedule.task_count());
        assert!(pairs.schedule.shared_count() > 0);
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
        assert!(pairs.schedule.task_count() > 1);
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
