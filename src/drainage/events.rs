//! The `exact` profile: event-resolved invasion percolation with trapping.
//!
//! Every Haines jump is an event: the front crosses the throat with the smallest key
//! max(throat, body) entry pressure among all throats from the non-wetting (NW) phase into
//! untrapped wetting pores. The quasi-static capillary pressure at an event is the running
//! maximum of the keys so far (a key below it is a jump within a burst at that pc). A wetting
//! cluster is trapped at the event after which it has no wetting path to the W reservoir, and
//! never drains afterwards.
//!
//! # Algorithm (Masson & Pride 2014; Masson 2016)
//! 1. Forward, trap-free invasion percolation with the binary heap of `front`: O(T log T).
//! 2. Reverse-time union-find over the event levels (`trapping`): a pore is trapped iff it is
//!    already disconnected just before the front would enter it. Its forward event is dropped;
//!    the order of the remaining events is the order of invasion with trapping, because invading
//!    a trapped cluster only ever exposes throats into that same cluster. Near-linear.
//!
//! # Pressure levels and ties
//! Crossings with equal keys are popped in increasing throat id, then increasing target pore id
//! (the heap orders `(key, throat, target)` lexicographically). With ties the physical order is
//! undefined (both menisci become unstable at the same pc), so trapping decided between them
//! depends on the numbering: if two pores of equal key each are the other's last wetting path,
//! the one with the lower throat id is invaded and the other is trapped.
//!
//! [`invade_levels`] decides trapping per *pressure level* instead: the events of one
//! quasi-static pc (the running maximum), and of running maxima within a relative tolerance of
//! the level's first one, form a level — the whole burst the front makes at that pressure,
//! cascade included — and trapping is decided at the end of the level, not between its
//! members. A level's pores are then those the front reaches at its pressure whatever order it
//! takes them in, so the drained and trapped sets do not depend on sphere or throat numbering.
//! Levels are those of the trap-free invasion: a level whose events all enter pores that turn
//! out trapped changes nothing (nothing drains in it). [`invade_events`] keeps one level per
//! event (trapping between the members of a burst).

use super::front::Front;
use super::network::{Criterion, DrainageNetwork, Graph, Rules};
use super::result::{DrainageResult, NEVER};
use super::schedule::{Normalisation, Schedule};
use super::trapping::{self, trapped_levels};
use super::DrainageError;

/// One Haines jump.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvasionEvent {
    /// The pore entered.
    pub pore: u32,
    /// The throat crossed.
    pub throat: u32,
    /// The key of the jump: max(throat entry pressure, body entry pressure of `pore`).
    pub entry_pressure: f64,
    /// The quasi-static capillary pressure: the running maximum of `entry_pressure` (with
    /// pressure levels, the largest running maximum of the event's level).
    pub pc: f64,
    /// The pressure level of the event (0, 1, …; with [`invade_events`], its own index).
    pub level: u32,
    /// Interior pores this event cut from the W reservoir (counted at the last event of a
    /// level: trapping is decided when the level is complete).
    pub n_trapped: u32,
}

/// When a pore was trapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trapping {
    /// Never connected to the W reservoir (trapped before the first event).
    Initially,
    /// Right after the event with this index.
    AtEvent(u32),
}

/// The full event-resolved drainage.
#[derive(Clone, Debug, PartialEq)]
pub struct EventResult {
    pub rules: Rules,
    /// The Haines jumps, in order.
    pub events: Vec<InvasionEvent>,
    /// Per pore: index into `events` of the jump that entered it, −1 if none. W-reservoir pores
    /// that the front passes through (OpenPNM outlets) have an event but stay wetting.
    pub invasion_event: Vec<i32>,
    /// Per pore: when it was trapped (interior pores only).
    pub trapped: Vec<Option<Trapping>>,
    /// Number of pressure levels (= events with [`invade_events`]).
    pub n_levels: u32,
    /// Levels with more than one event.
    pub n_multi_event_levels: u32,
}

/// Event-resolved drainage of `net`, trapping decided after every event when `rules.trapping`.
pub fn invade_events(net: &DrainageNetwork, rules: Rules) -> Result<EventResult, DrainageError> {
    invade(net, rules, None)
}

/// Event-resolved drainage of `net`, trapping decided after every pressure level: running
/// maxima within `tie_tolerance` (relative) of a level's first one belong to it (0: bitwise
/// ties only). See the module doc.
pub fn invade_levels(
    net: &DrainageNetwork,
    rules: Rules,
    tie_tolerance: f64,
) -> Result<EventResult, DrainageError> {
    if !(tie_tolerance >= 0.0 && tie_tolerance.is_finite()) {
        return Err(DrainageError::BadTieTolerance(tie_tolerance));
    }
    invade(net, rules, Some(tie_tolerance))
}

/// The level of each forward (trap-free) event, and the number of levels: every event its own
/// level (`tie = None`), or a new level when the running maximum leaves the current level's
/// first value by more than `tie` relative.
fn forward_levels(keys: impl Iterator<Item = f64>, tie: Option<f64>) -> (Vec<u32>, u32) {
    let mut levels = Vec::new();
    let mut running = f64::NEG_INFINITY;
    let mut base = f64::NEG_INFINITY;
    let mut n = 0u32;
    for (i, key) in keys.enumerate() {
        running = running.max(key);
        let new_level = match tie {
            None => true,
            Some(_) if i == 0 => true,
            Some(tol) => running > base && running - base > tol * running.abs(),
        };
        if new_level {
            base = running;
            n += 1;
        }
        levels.push(n - 1);
    }
    (levels, n)
}

fn invade(
    net: &DrainageNetwork,
    rules: Rules,
    tie: Option<f64>,
) -> Result<EventResult, DrainageError> {
    let g = Graph::new(net, rules)?;
    let n = g.n_pores();
    let mut front = Front::new(&g);
    let mut forward: Vec<(u32, u32, f64)> = Vec::with_capacity(n);
    while let Some(c) = front.pop_next_event() {
        forward.push((c.target, c.throat, c.key));
        front.enter(c.target as usize);
    }
    let (forward_level, n_forward_levels) = forward_levels(forward.iter().map(|f| f.2), tie);
    let trapped_level = if rules.trapping {
        let mut removal = vec![trapping::NEVER; n];
        for (&(p, _, _), &l) in forward.iter().zip(&forward_level) {
            removal[p as usize] = l + 1;
        }
        trapped_levels(&g, &removal, n_forward_levels + 1)
    } else {
        vec![NEVER; n]
    };

    // The events that happen (into pores not trapped before the front reaches them), their
    // running maximum, and their levels renumbered over the levels where something happens.
    let mut events = Vec::with_capacity(forward.len());
    let mut invasion_event = vec![NEVER; n];
    let mut level_number = vec![u32::MAX; n_forward_levels as usize];
    let mut running = f64::NEG_INFINITY;
    for (&(p, t, key), &fl) in forward.iter().zip(&forward_level) {
        if trapped_level[p as usize] >= 0 {
            continue;
        }
        running = running.max(key);
        if level_number[fl as usize] == u32::MAX {
            level_number[fl as usize] = events.last().map_or(0, |e: &InvasionEvent| e.level + 1);
        }
        invasion_event[p as usize] = events.len() as i32;
        events.push(InvasionEvent {
            pore: p,
            throat: t,
            entry_pressure: key,
            pc: running,
            level: level_number[fl as usize],
            n_trapped: 0,
        });
    }
    // A level's pc is its largest running maximum; its last event closes it.
    let n_levels = events.last().map_or(0, |e| e.level + 1);
    let mut level_end = vec![0u32; n_levels as usize];
    let mut level_pc = vec![f64::NEG_INFINITY; n_levels as usize];
    for (i, e) in events.iter().enumerate() {
        level_end[e.level as usize] = i as u32;
        level_pc[e.level as usize] = e.pc;
    }
    for e in &mut events {
        e.pc = level_pc[e.level as usize];
    }
    // Trapped after forward level l (≥ 1): after the last real level at or before it.
    let mut last_real = vec![u32::MAX; n_forward_levels as usize];
    let mut current = u32::MAX;
    for (fl, &number) in level_number.iter().enumerate() {
        if number != u32::MAX {
            current = number;
        }
        last_real[fl] = current;
    }
    let trapped: Vec<Option<Trapping>> = (0..n)
        .map(|p| match trapped_level[p] {
            l if l < 0 => None,
            0 => Some(Trapping::Initially),
            l => match last_real[l as usize - 1] {
                u32::MAX => Some(Trapping::Initially),
                level => Some(Trapping::AtEvent(level_end[level as usize])),
            },
        })
        .collect();
    for t in trapped.iter().flatten() {
        if let Trapping::AtEvent(e) = t {
            events[*e as usize].n_trapped += 1;
        }
    }
    let mut per_level = vec![0u32; n_levels as usize];
    for e in &events {
        per_level[e.level as usize] += 1;
    }
    Ok(EventResult {
        rules,
        events,
        invasion_event,
        trapped,
        n_levels,
        n_multi_event_levels: per_level.iter().filter(|&&c| c > 1).count() as u32,
    })
}

impl EventResult {
    /// The entry pressure of the jump that entered pore `p` (OpenPNM `pore.invasion_pressure`).
    pub fn invasion_pressure(&self, p: usize) -> Option<f64> {
        self.event_of(p).map(|e| e.entry_pressure)
    }

    /// The quasi-static pc at which pore `p` was entered.
    pub fn invasion_pc(&self, p: usize) -> Option<f64> {
        self.event_of(p).map(|e| e.pc)
    }

    /// The quasi-static pc at which pore `p` was trapped (−inf if trapped initially).
    pub fn trapping_pc(&self, p: usize) -> Option<f64> {
        self.trapped[p].map(|t| match t {
            Trapping::Initially => f64::NEG_INFINITY,
            Trapping::AtEvent(e) => self.events[e as usize].pc,
        })
    }

    fn event_of(&self, p: usize) -> Option<&InvasionEvent> {
        let e = self.invasion_event[p];
        (e >= 0).then(|| &self.events[e as usize])
    }

    /// The state at each pc of `schedule` (non-decreasing): everything that happens at events
    /// whose quasi-static pc is crossed by `pc_k` (`>` or `≥` as the rules say) has happened by
    /// step k. O(N log K).
    pub fn at_schedule(
        &self,
        net: &DrainageNetwork,
        schedule: &Schedule,
    ) -> Result<DrainageResult, DrainageError> {
        schedule.validate()?;
        self.check_network(net)?;
        let criterion = self.rules.criterion;
        let k = schedule.len();
        let first_step = |pc: f64| -> i32 {
            let s = schedule.pc.partition_point(|&x| !criterion.crosses(x, pc));
            if s < k {
                s as i32
            } else {
                NEVER
            }
        };
        let drained = self.per_pore(net, |e| first_step(self.events[e].pc));
        let trapped = self
            .trapped
            .iter()
            .map(|t| match t {
                None => NEVER,
                Some(Trapping::Initially) if k > 0 => 0,
                Some(Trapping::Initially) => NEVER,
                Some(Trapping::AtEvent(e)) => first_step(self.events[*e as usize].pc),
            })
            .collect();
        Ok(DrainageResult::from_steps(
            net,
            schedule.clone(),
            drained,
            trapped,
        ))
    }

    /// One step per pressure level: row k is the state right after level k, at its pc (with
    /// [`invade_events`], one row per event).
    pub fn per_level(
        &self,
        net: &DrainageNetwork,
        norm: Normalisation,
    ) -> Result<DrainageResult, DrainageError> {
        self.check_network(net)?;
        let mut pc: Vec<f64> = Vec::with_capacity(self.n_levels as usize);
        for e in &self.events {
            if e.level as usize == pc.len() {
                pc.push(e.pc);
            }
        }
        let schedule = Schedule {
            pc_norm: pc.iter().map(|&p| norm.normalised(p)).collect(),
            pc,
        };
        let k = self.events.len();
        let level = |e: usize| self.events[e].level as i32;
        let drained = self.per_pore(net, level);
        let trapped = self
            .trapped
            .iter()
            .map(|t| match t {
                None => NEVER,
                Some(Trapping::Initially) if k > 0 => 0,
                Some(Trapping::Initially) => NEVER,
                Some(Trapping::AtEvent(e)) => level(*e as usize),
            })
            .collect();
        Ok(DrainageResult::from_steps(net, schedule, drained, trapped))
    }

    /// Per-pore drained step: NW reservoir 0, W reservoir never, interior from its event.
    fn per_pore(&self, net: &DrainageNetwork, step_of_event: impl Fn(usize) -> i32) -> Vec<i32> {
        (0..net.n_pores())
            .map(|p| {
                if net.touches_nw[p] {
                    0
                } else if net.touches_w[p] || self.invasion_event[p] < 0 {
                    NEVER
                } else {
                    step_of_event(self.invasion_event[p] as usize)
                }
            })
            .collect()
    }

    fn check_network(&self, net: &DrainageNetwork) -> Result<(), DrainageError> {
        if net.n_pores() != self.invasion_event.len() {
            return Err(DrainageError::LengthMismatch {
                array: "pore_volume",
                len: net.n_pores(),
                expected: self.invasion_event.len(),
            });
        }
        Ok(())
    }

    /// The criterion the events were computed with.
    pub fn criterion(&self) -> Criterion {
        self.rules.criterion
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NW(0) – a(1) – W(2); a – b(3) – c(4): {b, c} wet only through a.
    fn pocket(keys: [f64; 4]) -> DrainageNetwork {
        DrainageNetwork {
            pore_volume: vec![1.0; 5],
            pore_entry_pressure: vec![f64::NEG_INFINITY; 5],
            touches_w: vec![false, false, true, false, false],
            touches_nw: vec![true, false, false, false, false],
            in_saturation: vec![false, true, false, true, true],
            in_saturation_with_walls: vec![false, true, false, true, true],
            throat_pores: vec![[0, 1], [1, 2], [1, 3], [3, 4]],
            throat_entry_pressure: keys.to_vec(),
        }
    }

    #[test]
    fn invading_the_last_path_traps_the_pocket() {
        let net = pocket([1.0, 9.0, 2.0, 0.5]);
        let r = invade_events(&net, Rules::YADE).unwrap();
        assert_eq!(r.events.len(), 1);
        assert_eq!(r.events[0].pore, 1);
        assert_eq!(r.events[0].n_trapped, 2);
        assert_eq!(r.trapped[3], Some(Trapping::AtEvent(0)));
        assert_eq!(r.trapped[4], Some(Trapping::AtEvent(0)));
        assert_eq!(r.trapping_pc(4), Some(1.0));
        assert_eq!(r.invasion_pc(3), None);
    }

    #[test]
    fn running_maximum_and_schedule_reading() {
        // The pocket keeps a wetting path through a never-invading throat c – W. a drains at
        // 3, then b at 2 within the same burst (pc stays 3), then c at 5.
        let mut net = pocket([3.0, 9.0, 2.0, 5.0]);
        net.throat_pores.push([4, 2]);
        net.throat_entry_pressure.push(f64::INFINITY);
        let r = invade_events(&net, Rules::YADE).unwrap();
        let pcs: Vec<f64> = r.events.iter().map(|e| e.pc).collect();
        assert_eq!(pcs, vec![3.0, 3.0, 5.0]);
        assert_eq!(r.invasion_pressure(3), Some(2.0));
        let s = Schedule::from_pressures(vec![3.0, 3.5, 6.0], Normalisation::default()).unwrap();
        let d = r.at_schedule(&net, &s).unwrap();
        assert_eq!(d.drained_step, vec![0, 1, NEVER, 1, 2]);
        let per = r.per_level(&net, Normalisation::default()).unwrap();
        assert_eq!(per.drained_step, vec![0, 0, NEVER, 1, 2]);
        assert_eq!(per.wrc[1].sw, 1.0 / 3.0);
    }

    /// NW(0) – a(1) and NW – b(2) at the same key 2; b's only wetting path to W(3) runs
    /// through a. Which throat is listed first decides the per-event result.
    fn tie(a_first: bool, b_key: f64) -> DrainageNetwork {
        let mut throats = [([0, 1], 2.0), ([0, 2], b_key), ([1, 2], 9.0), ([1, 3], 9.0)];
        if !a_first {
            throats.swap(0, 1);
        }
        DrainageNetwork {
            pore_volume: vec![1.0; 4],
            pore_entry_pressure: vec![f64::NEG_INFINITY; 4],
            touches_w: vec![false, false, false, true],
            touches_nw: vec![true, false, false, false],
            in_saturation: vec![false, true, true, false],
            in_saturation_with_walls: vec![false, true, true, false],
            throat_pores: throats.iter().map(|t| t.0).collect(),
            throat_entry_pressure: throats.iter().map(|t| t.1).collect(),
        }
    }

    #[test]
    fn per_event_trapping_follows_the_numbering_of_ties_and_levels_do_not() {
        // per event: a first cuts b off; b first drains both
        let r = invade_events(&tie(true, 2.0), Rules::YADE).unwrap();
        assert_eq!(r.trapped[2], Some(Trapping::AtEvent(0)));
        let r = invade_events(&tie(false, 2.0), Rules::YADE).unwrap();
        assert_eq!(r.trapped[2], None);
        assert_eq!(r.events.len(), 2);
        // per level: one burst at pc 2 drains both, in either numbering
        for a_first in [true, false] {
            let r = invade_levels(&tie(a_first, 2.0), Rules::YADE, 0.0).unwrap();
            assert_eq!(r.trapped, vec![None; 4], "a_first {a_first}");
            assert_eq!((r.n_levels, r.n_multi_event_levels), (1, 1));
            assert!(r.events.iter().all(|e| e.level == 0 && e.pc == 2.0));
        }
        // a near-tie joins the level within the tolerance, not without
        let near = 2.0 * (1.0 + 1e-13);
        let r = invade_levels(&tie(true, near), Rules::YADE, 1e-12).unwrap();
        assert_eq!(r.trapped[2], None);
        assert!(r.events.iter().all(|e| e.pc == near));
        let r = invade_levels(&tie(true, near), Rules::YADE, 0.0).unwrap();
        assert_eq!(r.trapped[2], Some(Trapping::AtEvent(0)));
        assert_eq!(r.n_levels, 1, "b never drains: one level happens");
        assert!(invade_levels(&tie(true, 2.0), Rules::YADE, -1.0).is_err());
    }

    #[test]
    fn levels_are_bursts_of_the_running_maximum() {
        // a drains at 3, b at 2 in the same burst, c at 5: levels {a, b}, {c}
        let mut net = pocket([3.0, 9.0, 2.0, 5.0]);
        net.throat_pores.push([4, 2]);
        net.throat_entry_pressure.push(f64::INFINITY);
        let r = invade_levels(&net, Rules::YADE, 0.0).unwrap();
        let levels: Vec<u32> = r.events.iter().map(|e| e.level).collect();
        assert_eq!(levels, vec![0, 0, 1]);
        let per = r.per_level(&net, Normalisation::default()).unwrap();
        assert_eq!(per.schedule.pc, vec![3.0, 5.0]);
        assert_eq!(per.drained_step, vec![0, 0, NEVER, 0, 1]);
        // with one level per event it is the per-event history
        let e = invade_events(&net, Rules::YADE).unwrap();
        assert_eq!(e.n_levels, 3);
        assert_eq!(e.n_multi_event_levels, 0);
    }
}
