//! The parallel path of the sphere–sphere step: which task runs which runs of the pair list,
//! which bodies each task owns, and how the forces of the other ("shared") bodies are summed,
//! so that every body gets the serial path's sums, in the serial path's order.
//!
//! The runs are grouped in a few tasks of consecutive runs ([`Schedule::new`], at each rebuild
//! of the list). A body all of whose pairs lie in one task is that task's: the task adds the
//! forces to it directly, in pair order. The forces of a contact with a shared body go to the
//! contact's slot instead, and once every task is done, each shared body's slots are summed in
//! pair order. Both paths thus add the same numbers in the same order to each body, so they give
//! the same bits, on any number of threads and whatever the split into tasks.
//!
//! This module owns the split and the sums; it knows nothing of the contact law or of which
//! pairs are in contact (a task only runs, per run, what [`Schedule::step`] is given). The
//! unsafe part is [`Disjoint`]: the force and torque arrays written by several tasks at once,
//! each at indices no other task touches meanwhile.

use super::contact_lanes::{Contact, PairForce, Sink};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::marker::PhantomData;

type V3 = Vector3<f64>;

/// Pairs per task, at least (the result does not depend on it).
const PAIRS_PER_TASK: usize = 4096;
/// Tasks, at most: a few per core balances the load, and each task boundary makes the bodies
/// across it shared.
const MAX_TASKS: usize = 8;
/// Shared bodies per task of the sums of the shared bodies.
const BODIES_PER_TASK: usize = 256;

/// The slot of a contact none of whose bodies is shared.
pub(super) const NO_SLOT: u32 = u32::MAX;

/// A task: consecutive runs, the bodies it owns, and the slots of its pairs.
#[derive(Clone, Debug, Default)]
struct Task {
    runs: std::ops::Range<usize>,
    /// Bodies all of whose pairs are in this task's runs (their sums are the task's).
    owned: Vec<u32>,
    /// The slots of the task's pairs with a shared body: consecutive, since slots are numbered
    /// in pair order and a task's pairs are consecutive.
    slots: std::ops::Range<usize>,
}

/// The split of the pair list into tasks, fixed at each rebuild of the list.
#[derive(Clone, Debug, Default)]
pub(super) struct Schedule {
    tasks: Vec<Task>,
    /// Per pair: its slot if one of its spheres is shared, else [`NO_SLOT`].
    slot_of: Vec<u32>,
    /// Shared bodies, and per shared body its pairs' slots in pair order, each `slot << 1`
    /// plus 1 when the body is the pair's i: `entries[start[k]..start[k + 1]]`.
    shared: Vec<u32>,
    shared_start: Vec<u32>,
    shared_entries: Vec<u32>,
    /// Per body: shared.
    shared_flag: Vec<bool>,
    /// Bodies in no pair (their contact force is zero).
    lonely: Vec<u32>,
}

/// The forces of this step of the contacts with a slot: what the tasks leave for the sums of
/// the shared bodies.
#[derive(Clone, Debug, Default)]
pub(super) struct SlotForces {
    forces: Vec<PairForce>,
    /// `forces` is zero for every pair not in contact (false after a serial step, which does
    /// not write them, or a rebuild).
    zero_off_contact: bool,
}

impl SlotForces {
    /// The slots of `schedule`, zero.
    pub fn new(schedule: &Schedule) -> SlotForces {
        let slots = schedule.tasks.last().map_or(0, |t| t.slots.end);
        SlotForces {
            forces: vec![PairForce::default(); slots],
            zero_off_contact: false,
        }
    }

    /// A step went by without the parallel path (its forces are not in the slots).
    pub fn mark_stale(&mut self) {
        self.zero_off_contact = false;
    }
}

impl Schedule {
    /// The split of `keys` (sorted pairs of spheres below `n_bodies`), cut in runs at
    /// `run_start` (the first pair of each run, then the number of pairs), into tasks of
    /// `task_size` pairs at least (0: [`PAIRS_PER_TASK`]).
    pub fn new(
        keys: &[(u32, u32)],
        run_start: &[u32],
        n_bodies: usize,
        task_size: usize,
    ) -> Schedule {
        let task_size = if task_size > 0 {
            task_size
        } else {
            PAIRS_PER_TASK
        };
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
                ..Task::default()
            });
        }
        let pairs_of =
            |task: &Task| run_start[task.runs.start] as usize..run_start[task.runs.end] as usize;
        const NONE: u32 = u32::MAX;
        const SHARED: u32 = u32::MAX - 1;
        let mut owner = vec![NONE; n_bodies];
        for (t, task) in tasks.iter().enumerate() {
            for &(i, j) in &keys[pairs_of(task)] {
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
        // slots in pair order, task after task
        let mut slot_of = vec![NO_SLOT; keys.len()];
        let mut slots = 0u32;
        for task in &mut tasks {
            let first = slots as usize;
            for p in pairs_of(task) {
                let (i, j) = keys[p];
                if owner[i as usize] == SHARED || owner[j as usize] == SHARED {
                    slot_of[p] = slots;
                    slots += 1;
                }
            }
            task.slots = first..slots as usize;
        }
        // per shared body its pairs in pair order: pairs (·, b) come before pairs (b, ·)
        let mut index_of = vec![u32::MAX; n_bodies];
        for (k, &b) in shared.iter().enumerate() {
            index_of[b as usize] = k as u32;
        }
        let mut count = vec![0u32; shared.len() + 1];
        for &(i, j) in keys {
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
        Schedule {
            tasks,
            slot_of,
            shared_flag: owner.iter().map(|&o| o == SHARED).collect(),
            shared,
            shared_start,
            shared_entries,
            lonely,
        }
    }

    /// Per pair: its slot if one of its spheres is shared, else [`NO_SLOT`].
    pub fn slot_of(&self) -> &[u32] {
        &self.slot_of
    }

    #[cfg(test)]
    pub fn task_count(&self) -> usize {
        self.tasks.len()
    }

    #[cfg(test)]
    pub fn shared_count(&self) -> usize {
        self.shared.len()
    }

    /// One step on every task at once: `per_run(run, sink)` on each of a task's `runs` in
    /// order (every contact's force into `sink`, in pair order), then the sums of the shared
    /// bodies. `force` and `torque` (one per body) are overwritten with every body's sums;
    /// `slots` holds the forces of the contacts with a slot after it.
    pub fn step<R: Send>(
        &self,
        slots: &mut SlotForces,
        runs: &mut [R],
        force: &mut [V3],
        torque: &mut [V3],
        per_run: impl Fn(&mut R, &mut TaskSink) + Sync,
    ) {
        let n_bodies = self.shared_flag.len();
        assert!(force.len() == n_bodies && torque.len() == n_bodies);
        assert_eq!(runs.len(), self.tasks.last().map_or(0, |t| t.runs.end));
        if !slots.zero_off_contact {
            slots
                .forces
                .iter_mut()
                .for_each(|f| *f = PairForce::default());
            slots.zero_off_contact = true;
        }
        let (fp, tp) = (Disjoint::new(force), Disjoint::new(torque));
        // each task's runs and slots, as disjoint mutable slices
        let mut work = Vec::with_capacity(self.tasks.len());
        let (mut runs, mut out) = (runs, &mut slots.forces[..]);
        for task in &self.tasks {
            let (mine, others) = runs.split_at_mut(task.runs.len());
            let (my_out, other_out) = out.split_at_mut(task.slots.len());
            work.push((task, mine, my_out));
            (runs, out) = (others, other_out);
        }
        let shared_flag = &self.shared_flag;
        work.into_par_iter().for_each(|(task, runs, out)| {
            for &body in &task.owned {
                // SAFETY: the task's own bodies are written by this task alone; every body is
                // below n_bodies = force.len() (Schedule::new)
                unsafe {
                    *fp.at(body as usize) = V3::zeros();
                    *tp.at(body as usize) = V3::zeros();
                }
            }
            let mut sink = TaskSink {
                force: fp,
                torque: tp,
                out,
                first_slot: task.slots.start,
                shared_flag,
            };
            for run in runs {
                per_run(run, &mut sink);
            }
        });
        // the shared bodies: their pairs' forces in pair order
        let (out, entries, start) = (&slots.forces, &self.shared_entries, &self.shared_start);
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
                    // SAFETY: a shared body is written here only, once (it is listed once in
                    // `shared`), after every task is done; body < n_bodies = force.len()
                    unsafe {
                        *fp.at(body as usize) = fs;
                        *tp.at(body as usize) = ts;
                    }
                }
            });
        for &body in &self.lonely {
            force[body as usize] = V3::zeros();
            torque[body as usize] = V3::zeros();
        }
    }
}

/// One task's sink: the forces on the bodies the task owns are added to them, those of the
/// contacts with a shared body stored in their slot.
pub(super) struct TaskSink<'a> {
    force: Disjoint<'a, V3>,
    torque: Disjoint<'a, V3>,
    /// The task's slots, from `first_slot` on.
    out: &'a mut [PairForce],
    first_slot: usize,
    shared_flag: &'a [bool],
}

impl Sink for TaskSink<'_> {
    #[inline(always)]
    fn put(&mut self, c: &Contact, f: Option<PairForce>) {
        let f = f.unwrap_or_default();
        let (i, j) = (c.i as usize, c.j as usize);
        // SAFETY: a contact with a slot is one of the task's, whose slots `out` holds; i, j <
        // n_bodies = shared_flag.len() = force.len() (the contacts are pairs of the list); a
        // body that is not shared belongs to the task of its contacts, which alone writes it
        unsafe {
            let (own_i, own_j) = if c.slot == NO_SLOT {
                (true, true)
            } else {
                *self
                    .out
                    .get_unchecked_mut(c.slot as usize - self.first_slot) = f;
                (
                    !*self.shared_flag.get_unchecked(i),
                    !*self.shared_flag.get_unchecked(j),
                )
            };
            if own_i {
                *self.force.at(i) += V3::from(f.force);
                *self.torque.at(i) += V3::from(f.torque_i);
            }
            if own_j {
                *self.force.at(j) -= V3::from(f.force);
                *self.torque.at(j) += V3::from(f.torque_j);
            }
        }
    }
}

/// A slice that tasks write at once, each at indices no other task reads or writes meanwhile.
#[derive(Clone, Copy)]
struct Disjoint<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: PhantomData<&'a mut [T]>,
}

// SAFETY: a `Disjoint` is the exclusive borrow of its slice, handed to several threads that
// write different elements (the contract of `at`); `T: Send` since elements are written from
// other threads.
unsafe impl<T: Send> Send for Disjoint<'_, T> {}
unsafe impl<T: Send> Sync for Disjoint<'_, T> {}

impl<'a, T> Disjoint<'a, T> {
    fn new(slice: &'a mut [T]) -> Self {
        Disjoint {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            _slice: PhantomData,
        }
    }

    /// Element `k`.
    ///
    /// # Safety
    /// `k < len`, and no other thread may read or write element `k` while the reference lives.
    #[inline(always)]
    unsafe fn at(self, k: usize) -> &'a mut T {
        debug_assert!(k < self.len);
        &mut *self.ptr.add(k)
    }
}
