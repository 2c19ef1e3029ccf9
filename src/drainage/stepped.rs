//! The `yade` profile: quasi-static drainage stepped over a pc schedule, trapping decided only at
//! the end of each step — Yade 2023.02a `TwoPhaseFlowEngine::invasion1` with
//! `isPhaseTrapped = True`, `recursiveInvasion = True` (docs/yade-2pfv.md §5.2–5.4) — computed without
//! sweeping every cell on every step.
//!
//! # Algorithm
//! Yade, per step: drain the closure of the NW reservoir under "pc > γ/r_t and pc > γ/R_body"
//! (strict), then flood the W phase from the ymin cells and mark every unreached wetting cell
//! trapped (keeping that step's pc as `trapCapP`). Here instead:
//!
//! 1. **One forward front over the whole schedule** (`front`): for step k, pop frontier
//!    crossings while `pc_k` crosses their key max(γ/r_t, γ/R_body(target)); each popped target
//!    drains at step k and pushes its own crossings. This is the trap-free closure, step by step.
//! 2. **Trapping in reverse time at step granularity** (`trapping`): a pore is trapped at the
//!    first step end at which it is still wetting but has no wetting path to the W reservoir.
//!    Trapped pores never drain; their forward drain step (if any) is discarded.
//!
//! O((N + T) log T + K) for N pores, T throats, K steps (Yade: O(N) per step).
//!
//! # Why this equals Yade's per-step algorithm
//! * *Trapped pores never drain in Yade.* A W cluster trapped at the end of step k is surrounded
//!   by NW pores and non-W-source reservoir pores only (any other wetting neighbour would be in
//!   the cluster; a W-source neighbour would connect it; Yade's W flood ignores throat radii,
//!   `WResRecursion`, TwoPhaseFlowEngine.cpp:3691–3710). Step k's closure stopped, so
//!   `trapCapP = pc_k` crosses no throat from those NW neighbours into the cluster; Yade's test
//!   for a trapped pore uses `trapCapP`, not the current pc, so it fails again at every later
//!   step, and no new NW neighbour can appear except by one of the cluster's own pores draining
//!   first. (Source: `invasionSingleCell`, :3546, compares `p(cell) − p(nb)`; `updatePressure`
//!   sets `p = Pn − trapCapP` on trapped W cells; with the example's gauge `Pn = 0` the
//!   difference is `trapCapP` exactly. With the gauge `Pw = 0, Pn = pc` it is
//!   `pc − (pc − trapCapP)`, which can exceed `trapCapP` by one rounding: a trapped pore whose
//!   key lies within that rounding of its `trapCapP` would then drain in Yade. Not reproduced.)
//! * *Trap-free invasion into a trapped cluster changes nothing else*: pores drained there only
//!   push crossings into the same cluster, so the drain steps of all untrapped pores are those
//!   of Yade, and the W set used for trapping differs only inside already-trapped clusters.
//! * The tests (`tests/drainage_oracle.rs`) check this against a direct re-implementation of
//!   Yade's per-step algorithm on random networks.

use super::front::Front;
use super::network::{from_ordered_bits, prefetch, Class, DrainageNetwork, Graph, Rules, INF_BITS};
use super::result::{DrainageResult, NEVER};
use super::schedule::{Normalisation, Schedule};
use super::trapping::{self, trapped_levels};
use super::DrainageError;

/// Yade's factor in the quasi-static protocol: `Pn = 1.000000001 · getMinDrainagePc()`.
pub const YADE_PROTOCOL_FACTOR: f64 = 1.000000001;

/// Yade's "no entry" sentinel in `getMinDrainagePc` (`nextEntry = 1e50`).
const YADE_NO_ENTRY: f64 = 1e50;

/// Stepped drainage over `schedule` (non-decreasing, finite).
pub fn drain_stepped(
    net: &DrainageNetwork,
    rules: Rules,
    schedule: &Schedule,
) -> Result<DrainageResult, DrainageError> {
    schedule.validate()?;
    let g = Graph::new(net, rules)?;
    let forward = forward_steps(&g, &schedule.pc);
    Ok(finish(net, &g, schedule.clone(), &forward))
}

/// Yade's event-resolving protocol: `pc_{k} = 1.000000001 · m_k`, with `m_k` the smallest
/// max(γ/r_t, γ/R_body) over throats from NW pores into untrapped wetting interior pores
/// (`getMinDrainagePc`), repeated until there is none (or none below 1e50, or m = 0, as Yade).
///
/// `getMinDrainagePc` needs the trapped set after every step, which the reverse-time pass only
/// knows once the schedule is known. So the schedule is found as a fixed point: pass i chooses
/// each m_k skipping pores that pass i−1 found trapped at a pc ≤ pc_{k−1}; the first step at
/// which pass i can differ from Yade's protocol is strictly later than in pass i−1, and a pass
/// that reproduces the previous schedule is exactly Yade's. In practice 3 passes (measured on
/// 27k–238k-pore networks).
///
/// One deviation, on input that does not occur: a NaN body entry pressure counts as `+inf`
/// here, while Yade's `std::max(γ/r_t, NaN)` in `getMinDrainagePc` would return γ/r_t.
pub fn drain_yade_protocol(
    net: &DrainageNetwork,
    rules: Rules,
    norm: Normalisation,
) -> Result<DrainageResult, DrainageError> {
    let g = Graph::new(net, rules)?;
    let n = g.n_pores();
    let mut trap_pc = vec![f64::INFINITY; n];
    // the previous pass: its schedule and its forward pass
    let mut previous: Option<(Vec<f64>, Vec<u32>)> = None;
    for _pass in 0..n + 3 {
        let pcs = protocol_pass(&g, &trap_pc)?;
        if let Some((prev, forward)) = &previous {
            if *prev == pcs {
                let schedule = Schedule::from_pressures(pcs, norm)?;
                return Ok(finish(net, &g, schedule, forward));
            }
        }
        let forward = forward_steps(&g, &pcs);
        let trapped = if rules.trapping {
            trapped_levels(&g, &forward, pcs.len() as u32)
        } else {
            vec![NEVER; n]
        };
        for p in 0..n {
            trap_pc[p] = if trapped[p] >= 0 {
                pcs[trapped[p] as usize]
            } else {
                f64::INFINITY
            };
        }
        previous = Some((pcs, forward));
    }
    Err(DrainageError::ProtocolDidNotConverge)
}

/// One pass of the protocol with a guess of the trapped set (`trap_pc[p]`: pc of the step at
/// whose end `p` is trapped, +inf if never).
fn protocol_pass(g: &Graph, trap_pc: &[f64]) -> Result<Vec<f64>, DrainageError> {
    let criterion = g.rules.criterion;
    let mut front = Front::new(g);
    let mut pcs: Vec<f64> = Vec::new();
    loop {
        let last = pcs.last().copied().unwrap_or(f64::NEG_INFINITY);
        // m = the cheapest crossing into a pore not (yet) trapped at the end of the last step.
        let m = loop {
            let Some(c) = front.peek() else { break None };
            if c.key >= YADE_NO_ENTRY {
                break None;
            }
            let q = c.target as usize;
            if g.class[q] == Class::Interior && trap_pc[q] <= last {
                // Trapped: Yade skips it. The trap-free front drains it in the coming step
                // anyway (its key is below that step's pc), so do it now.
                front.pop();
                front.enter(q);
                continue;
            }
            break Some(c.key);
        };
        let Some(m) = m else { break };
        if m == 0.0 {
            break; // getMinDrainagePc() returned 0: Yade's scripts stop
        }
        let pc = YADE_PROTOCOL_FACTOR * m;
        if !criterion.crosses(pc, m) {
            return Err(DrainageError::ProtocolStalled { pc: m });
        }
        while let Some(c) = front.pop_crossed(pc, criterion) {
            front.enter(c.target as usize);
        }
        pcs.push(pc);
    }
    Ok(pcs)
}

/// The trap-free forward pass: for each pore, the step at which the front enters it
/// ([`trapping::NEVER`] if it does not within the schedule).
///
/// Within a step only the closure matters (which pores the step's pc reaches), not the order in
/// which they are reached, so no heap is needed: each frontier crossing goes into the bucket of
/// the first step whose pc crosses its key (a binary search in the schedule), and step k takes
/// its bucket and everything reachable from it by crossings pc_k crosses, with a queue. A pore
/// is entered at the first step at which a crossing into it from an entered pore is crossed,
/// as with the heap of [`Front`]. O(N + T log K) for T throats and K steps; a step touches only
/// the pores it enters and their crossings.
pub(crate) fn forward_steps(g: &Graph, pcs: &[f64]) -> Vec<u32> {
    let criterion = g.rules.criterion;
    let n = g.n_pores();
    let n_steps = pcs.len();
    let mut step = vec![trapping::NEVER; n];
    let mut entered = vec![false; n];
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); n_steps];
    // the first step whose pc crosses `key` (n_steps: none); pcs is non-decreasing
    let first_step = |key: u64| {
        let key = from_ordered_bits(key);
        pcs.partition_point(|&pc| !criterion.crosses(pc, key))
    };
    // Pushes p's crossings into not-yet-entered pores: onto `queue` when step `now` crosses
    // them, else into the bucket of the first step that does.
    let push_from = |p: usize,
                     now: Option<usize>,
                     entered: &[bool],
                     queue: &mut Vec<u32>,
                     buckets: &mut [Vec<u32>]| {
        for a in g.neighbours(p) {
            if a.key == INF_BITS || entered[a.pore as usize] {
                continue; // never crossed, or already entered
            }
            let s = first_step(a.key);
            if now.is_some_and(|k| s <= k) {
                queue.push(a.pore);
            } else if s < n_steps {
                buckets[s].push(a.pore);
            }
        }
    };
    let mut queue: Vec<u32> = Vec::new();
    for (e, &class) in entered.iter_mut().zip(&g.class) {
        *e = class == Class::NwReservoir;
    }
    for p in 0..n {
        if g.class[p] == Class::NwReservoir {
            push_from(p, None, &entered, &mut queue, &mut buckets);
        }
    }
    // Each step's pores are taken first in, first out, so the ones to come are known and their
    // offsets and throat ends are prefetched (a step's pores lie anywhere in memory).
    const AHEAD: usize = 8;
    for k in 0..n_steps {
        queue.clear();
        queue.append(&mut buckets[k]);
        buckets[k] = Vec::new();
        let mut i = 0;
        while i < queue.len() {
            if let Some(&f) = queue.get(i + 2 * AHEAD) {
                g.prefetch_offset(f as usize);
            }
            if let Some(&f) = queue.get(i + AHEAD) {
                g.prefetch_ends(f as usize);
                prefetch(&step[f as usize]);
            }
            let q = queue[i] as usize;
            i += 1;
            if entered[q] {
                continue;
            }
            entered[q] = true;
            step[q] = k as u32;
            push_from(q, Some(k), &entered, &mut queue, &mut buckets);
        }
    }
    step
}

/// Trapping and the per-pore outcome from the forward pass.
fn finish(net: &DrainageNetwork, g: &Graph, schedule: Schedule, forward: &[u32]) -> DrainageResult {
    let n = g.n_pores();
    let trapped = if g.rules.trapping {
        trapped_levels(g, forward, schedule.len() as u32)
    } else {
        vec![NEVER; n]
    };
    let drained: Vec<i32> = (0..n)
        .map(|p| match g.class[p] {
            Class::NwReservoir => 0,
            Class::WReservoir => NEVER,
            Class::Interior if trapped[p] >= 0 || forward[p] == trapping::NEVER => NEVER,
            Class::Interior => forward[p] as i32,
        })
        .collect();
    DrainageResult::from_steps(net, schedule, drained, trapped)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NW(0) – 1 – 2 – W(3); 4 hangs off 2 and reaches W(3) through a throat that never
    /// invades (but conducts the wetting phase); 5 is a dead end off 1.
    fn toy() -> DrainageNetwork {
        DrainageNetwork {
            pore_volume: vec![1.0; 6],
            pore_entry_pressure: vec![f64::NEG_INFINITY; 6],
            touches_w: vec![false, false, false, true, false, false],
            touches_nw: vec![true, false, false, false, false, false],
            in_saturation: vec![false, true, true, false, true, true],
            in_saturation_with_walls: vec![false, true, true, false, true, true],
            throat_pores: vec![[0, 1], [1, 2], [2, 3], [2, 4], [1, 5], [4, 3]],
            throat_entry_pressure: vec![1.0, 2.0, 9.0, 5.0, 4.0, f64::INFINITY],
        }
    }

    #[test]
    fn closure_within_a_step_then_trapping_at_its_end() {
        let net = toy();
        let s = Schedule::from_pressures(vec![1.5, 3.0, 6.0], Normalisation::default()).unwrap();
        let r = drain_stepped(&net, Rules::YADE, &s).unwrap();
        // step 0 drains 1, whose end leaves the dead end 5 without a wetting path: trapped at
        // step 0, so it never drains although 4.0 < 6.0. Step 1 drains 2, step 2 drains 4
        // (still wetting-connected through the never-invading throat 4–3).
        assert_eq!(r.drained_step, vec![0, 0, 1, NEVER, 2, NEVER]);
        assert_eq!(r.trapped_step, vec![NEVER, NEVER, NEVER, NEVER, NEVER, 0]);
        assert_eq!(r.wrc[2].n_drained, 3);
        assert_eq!(r.wrc[2].n_trapped, 1);
        assert_eq!(r.wrc[2].sw, 0.25);
    }

    #[test]
    fn strictness_at_equal_pressure() {
        let net = toy();
        let s = Schedule::from_pressures(vec![1.0, 2.0], Normalisation::default()).unwrap();
        let strict = drain_stepped(&net, Rules::YADE, &s).unwrap();
        assert_eq!(strict.drained_step[1], 1);
        assert_eq!(strict.drained_step[2], NEVER);
        let ge = Rules {
            criterion: super::super::Criterion::NonStrict,
            ..Rules::YADE
        };
        let nonstrict = drain_stepped(&net, ge, &s).unwrap();
        assert_eq!(nonstrict.drained_step[1], 0);
        assert_eq!(nonstrict.drained_step[2], 1);
    }

    #[test]
    fn protocol_steps_just_above_each_minimum() {
        let net = toy();
        let r = drain_yade_protocol(&net, Rules::YADE, Normalisation::default()).unwrap();
        // m = 1 (pore 1) → 1.000000001; then 2 (pore 2); then 5 (pore 4; 5 is trapped after
        // step 0 and skipped; 3 is the W reservoir).
        assert_eq!(
            r.schedule.pc,
            vec![
                YADE_PROTOCOL_FACTOR * 1.0,
                YADE_PROTOCOL_FACTOR * 2.0,
                YADE_PROTOCOL_FACTOR * 5.0
            ]
        );
        assert_eq!(r.drained_step, vec![0, 0, 1, NEVER, 2, NEVER]);
        assert_eq!(r.trapped_step[5], 0);
    }
}
