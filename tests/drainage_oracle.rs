//! The fast drainage algorithms against direct, slow re-implementations of their definitions:
//!
//! * `yade_literal`: Yade 2023.02a's `invasion1` step by step, cell flags and pressures included
//!   (`updatePressure`, recursive `invasionSingleCell`, `updateReservoirs1` with its two
//!   floods, `checkTrap`), with Yade's example gauge P_n = 0, P_w = −pc; and its quasi-static
//!   protocol through a literal `getMinDrainagePc`;
//! * `direct_stepped`: the stepped definition for any [`Rules`] (closure, then a W flood);
//! * `direct_events`: invasion percolation one jump at a time with a full W flood after each.
//!
//! Random networks: small multigraphs with tied, infinite and NaN entry pressures, reservoir
//! pores touching one or both faces.

// The oracles index cells the way Yade's loops do, on purpose.
#![allow(clippy::needless_range_loop)]

#[path = "common/proptest_seed.rs"]
mod proptest_seed;

use proptest::prelude::*;
use std::cmp::Ordering;
use twophase::drainage::*;

// ---------------------------------------------------------------- random networks

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        // splitmix64
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// An entry pressure: often tied (small integers), sometimes continuous, infinite or NaN.
fn throat_key(r: &mut Rng) -> f64 {
    match r.below(20) {
        0 => f64::INFINITY,
        1 => f64::NAN,
        2..=9 => (1 + r.below(8)) as f64,
        _ => 1.0 + 8.0 * r.unit(),
    }
}

fn body_key(r: &mut Rng) -> f64 {
    match r.below(10) {
        0..=5 => f64::NEG_INFINITY,
        6 => f64::INFINITY,
        7 => (1 + r.below(8)) as f64,
        _ => 1.0 + 8.0 * r.unit(),
    }
}

fn random_network(seed: u64, n: usize) -> DrainageNetwork {
    let mut r = Rng(seed);
    let mut net = DrainageNetwork::default();
    for _ in 0..n {
        let w = r.chance(0.15);
        let nw = r.chance(0.12);
        net.pore_volume.push(0.1 + r.unit());
        net.pore_entry_pressure.push(body_key(&mut r));
        net.touches_w.push(w);
        net.touches_nw.push(nw);
        let res = w || nw;
        let walls = r.chance(0.2);
        net.in_saturation.push(!res && !walls);
        net.in_saturation_with_walls.push(!res);
    }
    // a random spanning path (so most pores are reachable) plus random extra throats
    let mut perm: Vec<u32> = (0..n as u32).collect();
    for i in (1..n).rev() {
        perm.swap(i, r.below(i as u64 + 1) as usize);
    }
    for i in 1..n {
        if r.chance(0.9) {
            let j = r.below(i as u64) as usize;
            net.throat_pores.push([perm[i], perm[j]]);
        }
    }
    let extra = r.below(2 * n as u64 + 1);
    for _ in 0..extra {
        let a = r.below(n as u64) as u32;
        let b = r.below(n as u64) as u32;
        if a != b {
            net.throat_pores.push([a, b]);
        }
    }
    for _ in 0..net.throat_pores.len() {
        net.throat_entry_pressure.push(throat_key(&mut r));
    }
    net
}

fn random_schedule(seed: u64) -> Vec<f64> {
    let mut r = Rng(seed ^ 0x5555);
    let k = 1 + r.below(12) as usize;
    let mut v: Vec<f64> = (0..k)
        .map(|_| {
            if r.chance(0.5) {
                (1 + r.below(9)) as f64
            } else {
                0.5 + 9.0 * r.unit()
            }
        })
        .collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

fn adjacency(net: &DrainageNetwork) -> Vec<Vec<(usize, usize)>> {
    let mut adj = vec![Vec::new(); net.n_pores()];
    for (t, &[a, b]) in net.throat_pores.iter().enumerate() {
        adj[a as usize].push((t, b as usize));
        adj[b as usize].push((t, a as usize));
    }
    adj
}

fn saturation(net: &DrainageNetwork, wet: &[bool], walls: bool) -> f64 {
    let (mut w, mut t) = (0.0, 0.0);
    for p in 0..net.n_pores() {
        let counted = if walls {
            net.in_saturation_with_walls[p]
        } else {
            net.in_saturation[p]
        };
        if counted {
            t += net.pore_volume[p];
            if wet[p] {
                w += net.pore_volume[p];
            }
        }
    }
    w / t
}

/// Per-pore steps and per-step saturations of an oracle run.
#[derive(Debug, Default)]
struct Outcome {
    pc: Vec<f64>,
    drained: Vec<i32>,
    trapped: Vec<i32>,
    sw: Vec<f64>,
    sw_walls: Vec<f64>,
}

// ---------------------------------------------------------------- Yade, literally

#[derive(Clone, Copy, Debug)]
struct Cell {
    p: f64,
    sat: f64,
    is_wres: bool,
    is_nwres: bool,
    trap_w: bool,
    trap_nw: bool,
    trap_cap_p: f64,
    pcondition: bool,
}

struct Yade<'a> {
    net: &'a DrainageNetwork,
    adj: Vec<Vec<(usize, usize)>>,
    cells: Vec<Cell>,
    strict: bool,
    pw: f64,
    pn: f64,
}

impl<'a> Yade<'a> {
    fn new(net: &'a DrainageNetwork, strict: bool) -> Self {
        let n = net.n_pores();
        let mut y = Yade {
            net,
            adj: adjacency(net),
            cells: vec![
                Cell {
                    p: 0.0,
                    sat: 1.0,
                    is_wres: false,
                    is_nwres: false,
                    trap_w: false,
                    trap_nw: false,
                    trap_cap_p: 0.0,
                    pcondition: false,
                };
                n
            ],
            strict,
            pw: -1e8,
            pn: 0.0,
        };
        // initializePressure: Pcondition on cells of boundingCells[2] and [3]
        for c in 0..n {
            y.cells[c].pcondition = net.touches_w[c] || net.touches_nw[c];
        }
        // initializeReservoirs
        y.reapply_boundary();
        for c in 0..n {
            if net.touches_w[c] {
                y.cells[c].is_wres = true;
                y.cells[c].is_nwres = false;
                y.cells[c].sat = 1.0;
            }
        }
        for c in 0..n {
            if net.touches_nw[c] {
                y.cells[c].is_nwres = true;
                y.cells[c].is_wres = false;
                y.cells[c].sat = 0.0;
            }
        }
        for c in 0..n {
            if !y.cells[c].pcondition {
                y.cells[c].p = y.pw;
                y.cells[c].is_wres = true;
                y.cells[c].is_nwres = false;
                y.cells[c].sat = 1.0;
            }
        }
        y
    }

    fn reapply_boundary(&mut self) {
        for c in 0..self.cells.len() {
            if self.net.touches_w[c] {
                self.cells[c].p = self.pw;
            }
        }
        for c in 0..self.cells.len() {
            if self.net.touches_nw[c] {
                self.cells[c].p = self.pn;
            }
        }
    }

    fn update_pressure(&mut self) {
        self.reapply_boundary();
        let (pw, pn) = (self.pw, self.pn);
        for c in self.cells.iter_mut() {
            if c.is_wres {
                c.p = pw;
            }
            if c.is_nwres {
                c.p = pn;
            }
            if c.trap_w {
                c.p = pn - c.trap_cap_p;
            }
            if c.trap_nw {
                c.p = pw + c.trap_cap_p;
            }
        }
    }

    fn exceeds(&self, dp: f64, entry: f64) -> bool {
        if self.strict {
            dp > entry
        } else {
            dp >= entry
        }
    }

    /// `invasionSingleCell`, its recursion unrolled onto an explicit stack (same order).
    fn invasion_single_cell(&mut self, start: usize) {
        // frame: (cell, next neighbour index, localPressure, localSaturation)
        let mut stack = vec![(start, 0usize, self.cells[start].p, self.cells[start].sat)];
        while let Some(frame) = stack.last_mut() {
            let (cell, i, lp, ls) = *frame;
            if i == self.adj[cell].len() {
                stack.pop();
                continue;
            }
            frame.1 += 1;
            let (t, nb) = self.adj[cell][i];
            if self.cells[nb].pcondition {
                continue;
            }
            let ncell = self.cells[nb];
            if ncell.sat == ls && ncell.p != lp && (ncell.trap_nw || ncell.trap_w) {
                self.cells[nb].p = lp;
                stack.push((nb, 0, self.cells[nb].p, self.cells[nb].sat));
            } else if ncell.sat > ls {
                let thr = self.net.throat_entry_pressure[t];
                let body = self.net.pore_entry_pressure[nb];
                let dp = lp - ncell.p;
                if self.exceeds(dp, thr) && self.exceeds(dp, body) {
                    self.cells[nb].p = lp;
                    self.cells[nb].sat = ls;
                    stack.push((nb, 0, self.cells[nb].p, self.cells[nb].sat));
                }
            }
        }
    }

    fn flood(&mut self, from: usize, w: bool) {
        let mut stack = vec![from];
        while let Some(c) = stack.pop() {
            for k in 0..self.adj[c].len() {
                let nb = self.adj[c][k].1;
                let n = &mut self.cells[nb];
                if n.pcondition {
                    continue;
                }
                if w {
                    if n.sat != 1.0 || n.is_wres {
                        continue;
                    }
                    n.is_wres = true;
                    n.is_nwres = false;
                    n.trap_w = false;
                } else {
                    if n.sat != 0.0 || n.is_nwres {
                        continue;
                    }
                    n.is_nwres = true;
                    n.is_wres = false;
                    n.trap_nw = false;
                }
                n.trap_cap_p = 0.0;
                stack.push(nb);
            }
        }
    }

    fn update_reservoirs1(&mut self) {
        for c in self.cells.iter_mut() {
            if !c.pcondition {
                c.is_wres = false;
                c.is_nwres = false;
            }
        }
        for c in 0..self.cells.len() {
            if self.net.touches_w[c] {
                self.flood(c, true);
            }
        }
        for c in 0..self.cells.len() {
            if self.net.touches_nw[c] {
                self.flood(c, false);
            }
        }
    }

    fn check_trap(&mut self, pressure: f64) {
        for c in self.cells.iter_mut() {
            if c.is_wres || c.is_nwres || c.trap_w || c.trap_nw {
                continue;
            }
            c.trap_cap_p = pressure;
            if c.sat == 1.0 {
                c.trap_w = true;
            }
            if c.sat == 0.0 {
                c.trap_nw = true;
            }
        }
    }

    /// `invasion()` = `invasion1()` at capillary pressure `pc`.
    fn invasion(&mut self, pc: f64) {
        self.pw = -pc;
        self.pn = 0.0;
        self.update_pressure();
        for c in 0..self.cells.len() {
            if self.cells[c].is_nwres {
                self.invasion_single_cell(c);
            }
        }
        self.update_reservoirs1();
        self.check_trap(self.pn - self.pw);
        let (pw, pn) = (self.pw, self.pn);
        for c in self.cells.iter_mut() {
            if c.trap_w {
                c.p = pn - c.trap_cap_p;
            }
            if c.trap_nw {
                c.p = pw + c.trap_cap_p;
            }
        }
    }

    /// `getMinDrainagePc()`.
    fn min_drainage_pc(&self) -> f64 {
        let mut next = 1e50f64;
        for c in 0..self.cells.len() {
            if !self.cells[c].is_nwres {
                continue;
            }
            for &(t, nb) in &self.adj[c] {
                let n = &self.cells[nb];
                let thr = self.net.throat_entry_pressure[t];
                // r_t > 0 ⟺ γ/r_t is a finite number (the network maps r_t ≤ 0 and NaN to +inf)
                if n.pcondition || !n.is_wres || !thr.is_finite() {
                    continue;
                }
                let body = self.net.pore_entry_pressure[nb];
                let p = if thr < body { body } else { thr }; // std::max
                next = if p < next { p } else { next }; // std::min
            }
        }
        if next == 1e50 {
            0.0
        } else {
            next
        }
    }

    fn record(&self, k: usize, out: &mut Outcome) {
        let n = self.cells.len();
        if out.drained.is_empty() {
            out.drained = vec![-1; n];
            out.trapped = vec![-1; n];
        }
        for c in 0..n {
            let cell = &self.cells[c];
            if self.net.touches_nw[c] {
                out.drained[c] = 0;
                continue;
            }
            if cell.pcondition {
                continue;
            }
            if cell.sat == 0.0 && out.drained[c] < 0 {
                out.drained[c] = k as i32;
            }
            if cell.trap_w && out.trapped[c] < 0 {
                out.trapped[c] = k as i32;
            }
        }
        let wet: Vec<bool> = self.cells.iter().map(|c| c.sat > 0.0).collect();
        out.sw.push(saturation(self.net, &wet, false));
        out.sw_walls.push(saturation(self.net, &wet, true));
    }
}

fn yade_literal(net: &DrainageNetwork, strict: bool, pcs: &[f64]) -> Outcome {
    let mut y = Yade::new(net, strict);
    let mut out = Outcome {
        drained: initial_drained(net),
        trapped: vec![-1; net.n_pores()],
        ..Default::default()
    };
    for (k, &pc) in pcs.iter().enumerate() {
        y.invasion(pc);
        y.record(k, &mut out);
        out.pc.push(pc);
    }
    out
}

fn yade_literal_protocol(net: &DrainageNetwork) -> Outcome {
    let mut y = Yade::new(net, true);
    let mut out = Outcome {
        drained: initial_drained(net),
        trapped: vec![-1; net.n_pores()],
        ..Default::default()
    };
    for k in 0.. {
        let m = y.min_drainage_pc();
        if m == 0.0 {
            break;
        }
        let pc = 1.000000001 * m;
        y.invasion(pc);
        y.record(k, &mut out);
        out.pc.push(pc);
        assert!(k < 10 * net.n_pores() + 10, "protocol runs away");
    }
    out
}

fn initial_drained(net: &DrainageNetwork) -> Vec<i32> {
    (0..net.n_pores())
        .map(|p| if net.touches_nw[p] { 0 } else { -1 })
        .collect()
}

// ---------------------------------------------------------------- direct definitions, any rules

struct Direct<'a> {
    net: &'a DrainageNetwork,
    rules: Rules,
    adj: Vec<Vec<(usize, usize)>>,
    entered: Vec<bool>,
    trapped: Vec<bool>,
}

fn clean(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x + 0.0
    }
}

impl<'a> Direct<'a> {
    fn new(net: &'a DrainageNetwork, rules: Rules) -> Self {
        Direct {
            net,
            rules,
            adj: adjacency(net),
            entered: net.touches_nw.clone(),
            trapped: vec![false; net.n_pores()],
        }
    }

    fn interior(&self, p: usize) -> bool {
        !self.net.touches_w[p] && !self.net.touches_nw[p]
    }

    fn enterable(&self, p: usize) -> bool {
        if self.net.touches_nw[p] {
            false
        } else if self.net.touches_w[p] {
            self.rules.w_reservoir_passable
        } else {
            !self.trapped[p]
        }
    }

    fn key(&self, t: usize, q: usize) -> f64 {
        clean(self.net.throat_entry_pressure[t]).max(clean(self.net.pore_entry_pressure[q]))
    }

    /// The cheapest crossing (key, throat, target) from the entered set, ties by throat then
    /// target; None if there is none below +inf.
    fn cheapest(&self) -> Option<(f64, usize, usize)> {
        let mut best: Option<(f64, usize, usize)> = None;
        for p in 0..self.net.n_pores() {
            if !self.entered[p] {
                continue;
            }
            for &(t, q) in &self.adj[p] {
                if self.entered[q] || !self.enterable(q) {
                    continue;
                }
                let k = self.key(t, q);
                if k == f64::INFINITY {
                    continue;
                }
                let cand = (k, t, q);
                let better = match best {
                    None => true,
                    Some(b) => (cand.0, cand.1, cand.2) < (b.0, b.1, b.2),
                };
                if better {
                    best = Some(cand);
                }
            }
        }
        best
    }

    /// Marks every interior wetting pore without a wetting path to the W reservoir; returns
    /// the newly trapped ones.
    fn flood_and_trap(&mut self) -> Vec<usize> {
        let n = self.net.n_pores();
        let wet = |d: &Self, p: usize| d.interior(p) && !d.entered[p];
        let mut reached = vec![false; n];
        let mut stack = Vec::new();
        for s in 0..n {
            if self.net.touches_w[s] {
                for &(_, q) in &self.adj[s] {
                    if wet(self, q) && !reached[q] {
                        reached[q] = true;
                        stack.push(q);
                    }
                }
            }
        }
        while let Some(p) = stack.pop() {
            for &(_, q) in &self.adj[p] {
                if wet(self, q) && !reached[q] {
                    reached[q] = true;
                    stack.push(q);
                }
            }
        }
        let mut newly = Vec::new();
        for p in 0..n {
            if wet(self, p) && !reached[p] && !self.trapped[p] {
                self.trapped[p] = true;
                newly.push(p);
            }
        }
        newly
    }
}

fn direct_stepped(net: &DrainageNetwork, rules: Rules, pcs: &[f64]) -> Outcome {
    let mut d = Direct::new(net, rules);
    let n = net.n_pores();
    let mut out = Outcome {
        drained: initial_drained(net),
        trapped: vec![-1; n],
        ..Default::default()
    };
    for (k, &pc) in pcs.iter().enumerate() {
        while let Some((key, _, q)) = d.cheapest() {
            if !rules.criterion.crosses(pc, key) {
                break;
            }
            d.entered[q] = true;
            if d.interior(q) {
                out.drained[q] = k as i32;
            }
        }
        if rules.trapping {
            for p in d.flood_and_trap() {
                out.trapped[p] = k as i32;
            }
        }
        let wet: Vec<bool> = (0..n).map(|p| !d.entered[p] || net.touches_w[p]).collect();
        out.sw.push(saturation(net, &wet, false));
        out.sw_walls.push(saturation(net, &wet, true));
        out.pc.push(pc);
    }
    out
}

/// (pore, throat, key, pc) of one jump.
type Jump = (u32, u32, f64, f64);

/// (the jumps, per-pore trapping: -2 none, -1 initially, e at event e)
fn direct_events(net: &DrainageNetwork, rules: Rules) -> (Vec<Jump>, Vec<i64>) {
    let mut d = Direct::new(net, rules);
    let mut trap = vec![-2i64; net.n_pores()];
    if rules.trapping {
        for p in d.flood_and_trap() {
            trap[p] = -1;
        }
    }
    let mut events = Vec::new();
    let mut running = f64::NEG_INFINITY;
    while let Some((key, t, q)) = d.cheapest() {
        d.entered[q] = true;
        running = running.max(key);
        events.push((q as u32, t as u32, key, running));
        if rules.trapping {
            for p in d.flood_and_trap() {
                trap[p] = events.len() as i64 - 1;
            }
        }
    }
    (events, trap)
}

// ---------------------------------------------------------------- comparisons

fn assert_same(fast: &DrainageResult, slow: &Outcome, what: &str) {
    assert_eq!(fast.schedule.pc, slow.pc, "{what}: schedule");
    assert_eq!(fast.drained_step, slow.drained, "{what}: drained_step");
    assert_eq!(fast.trapped_step, slow.trapped, "{what}: trapped_step");
    for (k, row) in fast.wrc.iter().enumerate() {
        for (a, b, name) in [
            (row.sw, slow.sw[k], "sw"),
            (row.sw_with_walls, slow.sw_walls[k], "sw_with_walls"),
        ] {
            let ok = (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12;
            assert!(ok, "{what}: step {k}: {name} {a} vs {b}");
        }
    }
}

const YADE_NONSTRICT: Rules = Rules {
    criterion: Criterion::NonStrict,
    ..Rules::YADE
};

proptest! {
    #![proptest_config(proptest_seed::fixed_seed(600))]

    /// The fast stepped profile is Yade's per-step algorithm.
    #[test]
    fn stepped_equals_yade_literal(seed in any::<u64>(), n in 2usize..40) {
        let net = random_network(seed, n);
        let pcs = random_schedule(seed);
        let s = Schedule::from_pressures(pcs.clone(), Normalisation::default()).unwrap();
        let fast = drain_stepped(&net, Rules::YADE, &s).unwrap();
        assert_same(&fast, &yade_literal(&net, true, &pcs), "strict");
        let fast = drain_stepped(&net, YADE_NONSTRICT, &s).unwrap();
        assert_same(&fast, &yade_literal(&net, false, &pcs), "non-strict");
    }

    /// Yade's quasi-static protocol (pc = 1.000000001·getMinDrainagePc()) is reproduced.
    #[test]
    fn protocol_equals_yade_literal(seed in any::<u64>(), n in 2usize..40) {
        let net = random_network(seed, n);
        let fast = drain_yade_protocol(&net, Rules::YADE, Normalisation::default()).unwrap();
        assert_same(&fast, &yade_literal_protocol(&net), "protocol");
    }

    /// The stepped profile under any rules equals the direct stepped definition.
    #[test]
    fn stepped_equals_direct_definition(seed in any::<u64>(), n in 2usize..40) {
        let net = random_network(seed, n);
        let pcs = random_schedule(seed);
        let s = Schedule::from_pressures(pcs.clone(), Normalisation::default()).unwrap();
        for rules in [Rules::YADE, Rules::OPENPNM, YADE_NONSTRICT,
                      Rules { trapping: false, ..Rules::YADE }] {
            let fast = drain_stepped(&net, rules, &s).unwrap();
            assert_same(&fast, &direct_stepped(&net, rules, &pcs), &format!("{rules:?}"));
        }
    }

    /// Event-resolved invasion equals invasion percolation with a full flood after each jump.
    #[test]
    fn events_equal_direct_definition(seed in any::<u64>(), n in 2usize..40) {
        let net = random_network(seed, n);
        for rules in [Rules::YADE, Rules::OPENPNM, Rules { trapping: false, ..Rules::YADE }] {
            let fast = invade_events(&net, rules).unwrap();
            let (events, trap) = direct_events(&net, rules);
            let got: Vec<Jump> = fast
                .events
                .iter()
                .map(|e| (e.pore, e.throat, e.entry_pressure, e.pc))
                .collect();
            prop_assert_eq!(&got, &events);
            let got_trap: Vec<i64> = fast
                .trapped
                .iter()
                .map(|t| match t {
                    None => -2,
                    Some(Trapping::Initially) => -1,
                    Some(Trapping::AtEvent(e)) => *e as i64,
                })
                .collect();
            prop_assert_eq!(got_trap, trap);
            let total: u32 = fast.events.iter().map(|e| e.n_trapped).sum();
            let counted = fast.trapped.iter().filter(|t| matches!(t, Some(Trapping::AtEvent(_)))).count();
            prop_assert_eq!(total as usize, counted);
        }
    }

    /// sw never increases, in either profile; a trapped pore never drains in exact mode.
    #[test]
    fn monotone_and_trapped_stay_wet(seed in any::<u64>(), n in 2usize..60) {
        let net = random_network(seed, n);
        let s = Schedule::from_pressures(random_schedule(seed), Normalisation::default()).unwrap();
        let ev = invade_events(&net, Rules::YADE).unwrap();
        let results = [
            drain_stepped(&net, Rules::YADE, &s).unwrap(),
            ev.at_schedule(&net, &s).unwrap(),
            ev.per_level(&net, Normalisation::default()).unwrap(),
            drain_yade_protocol(&net, Rules::YADE, Normalisation::default()).unwrap(),
        ];
        for r in &results {
            for w in r.wrc.windows(2) {
                let rose = |a: f64, b: f64| b.partial_cmp(&a) == Some(Ordering::Greater);
                prop_assert!(!rose(w[0].sw, w[1].sw), "sw rose: {:?}", w);
                prop_assert!(!rose(w[0].sw_with_walls, w[1].sw_with_walls), "sw_with_walls rose: {:?}", w);
                prop_assert!(w[1].n_drained >= w[0].n_drained && w[1].n_trapped >= w[0].n_trapped);
            }
            for p in 0..net.n_pores() {
                prop_assert!(!(r.trapped_step[p] >= 0 && r.drained_step[p] >= 0));
            }
        }
        for e in &ev.events {
            prop_assert!(ev.trapped[e.pore as usize].is_none());
        }
        for p in 0..net.n_pores() {
            if let Some(Trapping::AtEvent(t)) = ev.trapped[p] {
                // trapped by an event of pc ≤ any later event's pc, and never entered
                prop_assert!(ev.invasion_event[p] < 0);
                prop_assert!(ev.events[t as usize].n_trapped > 0);
            }
        }
    }

    /// The events result read at a schedule equals the stepped result whenever no step holds
    /// more than one drainage event (then step-end trapping is event trapping).
    #[test]
    fn events_at_schedule_equal_stepped_without_bursts(seed in any::<u64>(), n in 2usize..40) {
        let net = layered_network(seed, n);
        // one step just above each distinct key: at most one key per step
        let mut keys: Vec<f64> = net.pore_entry_pressure.iter().copied().filter(|k| k.is_finite()).collect();
        keys.sort_by(|a, b| a.partial_cmp(b).unwrap());
        keys.dedup();
        let pcs: Vec<f64> = keys.iter().map(|k| k + 1e-9).collect();
        let s = Schedule::from_pressures(pcs, Normalisation::default()).unwrap();
        let stepped = drain_stepped(&net, Rules::YADE, &s).unwrap();
        let mut per_step = vec![0; s.len()];
        for p in 0..net.n_pores() {
            if !net.touches_nw[p] && stepped.drained_step[p] >= 0 {
                per_step[stepped.drained_step[p] as usize] += 1;
            }
        }
        prop_assume!(per_step.iter().all(|&c| c <= 1));
        let exact = invade_events(&net, Rules::YADE).unwrap().at_schedule(&net, &s).unwrap();
        prop_assert_eq!(&exact.drained_step, &stepped.drained_step);
        prop_assert_eq!(&exact.trapped_step, &stepped.trapped_step);
        prop_assert_eq!(exact.wrc.len(), stepped.wrc.len());
        for (a, b) in exact.wrc.iter().zip(&stepped.wrc) {
            // NaN (no counted pore) compares unequal to itself: compare the bits
            prop_assert_eq!((a.sw.to_bits(), a.sw_with_walls.to_bits()), (b.sw.to_bits(), b.sw_with_walls.to_bits()));
            prop_assert_eq!((a.n_drained, a.n_trapped, a.step), (b.n_drained, b.n_trapped, b.step));
        }
    }

    /// Deciding trapping at every event traps at least as much as deciding it at step ends:
    /// the exact drained set is within the stepped one at every step.
    #[test]
    fn exact_drains_no_more_than_stepped(seed in any::<u64>(), n in 2usize..60) {
        let net = random_network(seed, n);
        let s = Schedule::from_pressures(random_schedule(seed), Normalisation::default()).unwrap();
        let stepped = drain_stepped(&net, Rules::YADE, &s).unwrap();
        let exact = invade_events(&net, Rules::YADE).unwrap().at_schedule(&net, &s).unwrap();
        for k in 0..s.len() {
            for p in 0..net.n_pores() {
                if exact.is_drained_at(p, k) {
                    prop_assert!(stepped.is_drained_at(p, k), "pore {} step {}", p, k);
                }
            }
        }
    }
}

/// A network in which invasion never bursts: body entry pressures grow with the graph distance
/// from the NW reservoir, distinct, and throats never limit.
fn layered_network(seed: u64, n: usize) -> DrainageNetwork {
    let mut net = random_network(seed, n);
    let mut r = Rng(seed ^ 0xabcdef);
    for t in net.throat_entry_pressure.iter_mut() {
        *t = if r.chance(0.1) {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        };
    }
    let adj = adjacency(&net);
    let mut depth = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for p in 0..n {
        if net.touches_nw[p] {
            depth[p] = 0;
            queue.push_back(p);
        }
    }
    while let Some(p) = queue.pop_front() {
        for &(_, q) in &adj[p] {
            if depth[q] == usize::MAX {
                depth[q] = depth[p] + 1;
                queue.push_back(q);
            }
        }
    }
    for p in 0..n {
        let d = if depth[p] == usize::MAX {
            n + 1
        } else {
            depth[p]
        };
        net.pore_entry_pressure[p] = d as f64 * 10.0 + 9.0 * r.unit();
    }
    net
}

#[test]
fn the_no_burst_property_is_not_vacuous() {
    // At least a third of the layered networks have at most one drain per step.
    let mut checked = 0;
    for seed in 0..300u64 {
        let net = layered_network(seed, 2 + (seed as usize % 38));
        let mut keys: Vec<f64> = net.pore_entry_pressure.clone();
        keys.sort_by(|a, b| a.partial_cmp(b).unwrap());
        keys.dedup();
        let pcs: Vec<f64> = keys.iter().map(|k| k + 1e-9).collect();
        let s = Schedule::from_pressures(pcs, Normalisation::default()).unwrap();
        let stepped = drain_stepped(&net, Rules::YADE, &s).unwrap();
        let mut per_step = vec![0; s.len()];
        for p in 0..net.n_pores() {
            if !net.touches_nw[p] && stepped.drained_step[p] >= 0 {
                per_step[stepped.drained_step[p] as usize] += 1;
            }
        }
        if per_step.iter().all(|&c| c <= 1)
            && stepped.wrc.last().map(|w| w.n_drained).unwrap_or(0) > 1
        {
            checked += 1;
        }
    }
    assert!(
        checked >= 100,
        "only {checked} of 300 layered networks exercise the property"
    );
}

/// A 3-D brick-wall lattice (4 throats per pore, as a tetrahedral mesh), W face y = 0, NW face
/// y = max, random entry pressures; side pores excluded from `sw` as Yade's wall cells.
fn brick(n: usize, seed: u64) -> DrainageNetwork {
    let mut r = Rng(seed);
    let id = |i: usize, j: usize, k: usize| (i + n * (j + n * k)) as u32;
    let mut net = DrainageNetwork::default();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                net.pore_volume.push(0.5 + r.unit());
                net.pore_entry_pressure.push(2.0 + 6.0 * r.unit());
                net.touches_w.push(j == 0);
                net.touches_nw.push(j == n - 1);
                let side = i == 0 || i == n - 1 || k == 0 || k == n - 1;
                let res = j == 0 || j == n - 1;
                net.in_saturation.push(!res && !side);
                net.in_saturation_with_walls.push(!res);
                if i + 1 < n {
                    net.throat_pores.push([id(i, j, k), id(i + 1, j, k)]);
                }
                if (i + j + k) % 2 == 0 {
                    if j + 1 < n {
                        net.throat_pores.push([id(i, j, k), id(i, j + 1, k)]);
                    }
                    if k + 1 < n {
                        net.throat_pores.push([id(i, j, k), id(i, j, k + 1)]);
                    }
                }
            }
        }
    }
    for _ in 0..net.throat_pores.len() {
        net.throat_entry_pressure.push(1.0 + 9.0 * r.unit());
    }
    net
}

#[test]
fn stepped_and_protocol_equal_yade_literal_on_a_lattice() {
    let net = brick(14, 3);
    let s = Schedule::arange(1e-5, 0.1, 15.0, Normalisation::default()).unwrap();
    let fast = drain_stepped(&net, Rules::YADE, &s).unwrap();
    let slow = yade_literal(&net, true, &s.pc);
    assert_same(&fast, &slow, "lattice, 150 steps");
    let last = fast.wrc.last().unwrap();
    assert!(last.n_trapped > 100 && last.n_drained > 500, "{last:?}");
    let fast = drain_yade_protocol(&net, Rules::YADE, Normalisation::default()).unwrap();
    let slow = yade_literal_protocol(&net);
    assert!(fast.schedule.len() > 300);
    assert_same(&fast, &slow, "lattice, protocol");
}

#[test]
fn events_equal_direct_definition_on_a_lattice() {
    let net = brick(9, 4);
    for rules in [Rules::YADE, Rules::OPENPNM] {
        let fast = invade_events(&net, rules).unwrap();
        let (events, trap) = direct_events(&net, rules);
        assert_eq!(fast.events.len(), events.len());
        for (a, b) in fast.events.iter().zip(&events) {
            assert_eq!((a.pore, a.throat, a.entry_pressure, a.pc), *b);
        }
        let n_trapped = trap.iter().filter(|&&t| t >= -1).count();
        assert!(n_trapped > 20, "{n_trapped}");
        for (p, t) in fast.trapped.iter().enumerate() {
            let t = match t {
                None => -2,
                Some(Trapping::Initially) => -1,
                Some(Trapping::AtEvent(e)) => *e as i64,
            };
            assert_eq!(t, trap[p], "pore {p}");
        }
    }
}
