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
//! # Ties (equal keys)
//! Crossings with equal keys are taken in increasing throat id, then increasing target pore id
//! (the heap orders `(key, throat, target)` lexicographically). With ties the physical order is
//! undefined (both menisci become unstable at the same pc), and so can be the trapped set: if
//! two pores of equal key each are the other's last wetting path, the one with the lower
//! throat id is invaded and the other is trapped. The stepped profile has no such ambiguity
//! (all crossings below pc are taken before trapping is looked at).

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
    /// The quasi-static capillary pressure: the running maximum of `entry_pressure`.
    pub pc: f64,
    /// Interior pores this event cut from the W reservoir.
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
}

/// Event-resolved drainage of `net` (trapping at event granularity when `rules.trapping`).
pub fn invade_events(net: &DrainageNetwork, rules: Rules) -> Result<EventResult, DrainageError> {
    let g = Graph::new(net, rules)?;
    let n = g.n_pores();
    let mut front = Front::new(&g);
    let mut forward: Vec<(u32, u32, f64)> = Vec::with_capacity(n);
    while let Some(c) = front.pop_next_event() {
        forward.push((c.target, c.throat, c.key));
        front.enter(c.target as usize);
    }
    let trapped_level = if rules.trapping {
        let mut removal = vec![trapping::NEVER; n];
        for (i, &(p, _, _)) in forward.iter().enumerate() {
            removal[p as usize] = i as u32 + 1;
        }
        trapped_levels(&g, &removal, forward.len() as u32 + 1)
    } else {
        vec![NEVER; n]
    };

    let mut events = Vec::with_capacity(forward.len());
    let mut actual_index = vec![u32::MAX; forward.len()];
    let mut invasion_event = vec![NEVER; n];
    let mut running = f64::NEG_INFINITY;
    for (i, &(p, t, key)) in forward.iter().enumerate() {
        if trapped_level[p as usize] >= 0 {
            continue;
        }
        running = running.max(key);
        actual_index[i] = events.len() as u32;
        invasion_event[p as usize] = events.len() as i32;
        events.push(InvasionEvent {
            pore: p,
            throat: t,
            entry_pressure: key,
            pc: running,
            n_trapped: 0,
        });
    }
    let trapped: Vec<Option<Trapping>> = (0..n)
        .map(|p| match trapped_level[p] {
            l if l < 0 => None,
            0 => Some(Trapping::Initially),
            l => {
                let e = actual_index[l as usize - 1];
                debug_assert!(e != u32::MAX, "a trapping event is a real event");
                Some(Trapping::AtEvent(e))
            }
        })
        .collect();
    for t in trapped.iter().flatten() {
        if let Trapping::AtEvent(e) = t {
            events[*e as usize].n_trapped += 1;
        }
    }
    Ok(EventResult {
        rules,
        events,
        invasion_event,
        trapped,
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

    /// One step per event: row k is the state right after event k, at its quasi-static pc.
    pub fn per_event(
        &self,
        net: &DrainageNetwork,
        norm: Normalisation,
    ) -> Result<DrainageResult, DrainageError> {
        self.check_network(net)?;
        let pc: Vec<f64> = self.events.iter().map(|e| e.pc).collect();
        let schedule = Schedule {
            pc_norm: pc.iter().map(|&p| norm.normalised(p)).collect(),
            pc,
        };
        let k = self.events.len();
        let drained = self.per_pore(net, |e| e as i32);
        let trapped = self
            .trapped
            .iter()
            .map(|t| match t {
                None => NEVER,
                Some(Trapping::Initially) if k > 0 => 0,
                Some(Trapping::Initially) => NEVER,
                Some(Trapping::AtEvent(e)) => *e as i32,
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
        let per = r.per_event(&net, Normalisation::default()).unwrap();
        assert_eq!(per.drained_step, vec![0, 0, NEVER, 1, 2]);
        assert_eq!(per.wrc[1].sw, 1.0 / 3.0);
    }
}
