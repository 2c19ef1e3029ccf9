//! Hand-solved toy networks, in both profiles and both conventions.

use twophase::drainage::*;

const N: i32 = NEVER;

/// Builds a network: `kinds` per pore ('n' NW reservoir, 'w' W reservoir, 'b' both, '.'
/// interior, counted in sw), throats `(a, b, entry)`; unit volumes, no body criterion.
fn net(kinds: &str, throats: &[(u32, u32, f64)]) -> DrainageNetwork {
    let k: Vec<char> = kinds.chars().collect();
    let n = k.len();
    DrainageNetwork {
        pore_volume: vec![1.0; n],
        pore_entry_pressure: vec![f64::NEG_INFINITY; n],
        touches_w: k.iter().map(|&c| c == 'w' || c == 'b').collect(),
        touches_nw: k.iter().map(|&c| c == 'n' || c == 'b').collect(),
        in_saturation: k.iter().map(|&c| c == '.').collect(),
        in_saturation_with_walls: k.iter().map(|&c| c == '.').collect(),
        throat_pores: throats.iter().map(|&(a, b, _)| [a, b]).collect(),
        throat_entry_pressure: throats.iter().map(|&(_, _, e)| e).collect(),
    }
}

fn sched(pcs: &[f64]) -> Schedule {
    Schedule::from_pressures(pcs.to_vec(), Normalisation::default()).unwrap()
}

fn sw(r: &DrainageResult) -> Vec<f64> {
    r.wrc.iter().map(|w| w.sw).collect()
}

/// NW(0) – 1 – 2 – 3 – W(4), keys 1, 3, 2, 9.
fn chain() -> DrainageNetwork {
    net(
        "n...w",
        &[(0, 1, 1.0), (1, 2, 3.0), (2, 3, 2.0), (3, 4, 9.0)],
    )
}

#[test]
fn chain_strict_and_nonstrict_in_both_profiles() {
    let net = chain();
    let s = sched(&[0.5, 1.0, 2.0, 3.0, 4.0]);
    let stepped = drain_stepped(&net, Rules::YADE, &s).unwrap();
    assert_eq!(stepped.drained_step, vec![0, 2, 4, 4, N]);
    assert_eq!(stepped.trapped_step, vec![N; 5]);
    assert_eq!(sw(&stepped), vec![1.0, 1.0, 2.0 / 3.0, 2.0 / 3.0, 0.0]);

    let ev = invade_events(&net, Rules::YADE).unwrap();
    let got: Vec<(u32, f64, f64)> = ev
        .events
        .iter()
        .map(|e| (e.pore, e.entry_pressure, e.pc))
        .collect();
    // pore 3 is a jump at 2 within the burst started at 3
    assert_eq!(got, vec![(1, 1.0, 1.0), (2, 3.0, 3.0), (3, 2.0, 3.0)]);
    assert_eq!(ev.at_schedule(&net, &s).unwrap(), stepped);

    // ≥ (OpenPNM): each pc opens throats equal to it; the front passes the outlet 4 at 9
    let ge = drain_stepped(&net, Rules::OPENPNM, &s).unwrap();
    assert_eq!(ge.drained_step, vec![0, 1, 3, 3, N]);
    let ev = invade_events(&net, Rules::OPENPNM).unwrap();
    assert_eq!(ev.events.len(), 4);
    assert_eq!(ev.events[3].pore, 4);
    assert_eq!(ev.invasion_pc(4), Some(9.0));
    let per = ev.per_level(&net, Normalisation::default()).unwrap();
    assert_eq!(per.drained_step[4], N, "an outlet stays wetting");
    assert_eq!(sw(&per), vec![2.0 / 3.0, 1.0 / 3.0, 0.0, 0.0]);
}

/// NW(0) – 1 – W(2), and a dead end 3 off 1.
fn pocket(dead_end_key: f64) -> DrainageNetwork {
    net("n.w.", &[(0, 1, 2.0), (1, 2, 9.0), (1, 3, dead_end_key)])
}

#[test]
fn dead_end_pocket_traps() {
    // exact: the jump into 1 cuts 3 off, whatever its key
    for key in [0.5, 5.0] {
        let net = pocket(key);
        let ev = invade_events(&net, Rules::YADE).unwrap();
        assert_eq!(ev.events.len(), 1);
        assert_eq!(ev.trapped[3], Some(Trapping::AtEvent(0)));
        assert_eq!(ev.trapping_pc(3), Some(2.0));
    }
    // stepped: a cheap pocket drains within the step that drains 1 (trapping is only decided
    // at the end of the step) ...
    let net = pocket(0.5);
    let r = drain_stepped(&net, Rules::YADE, &sched(&[3.0])).unwrap();
    assert_eq!(r.drained_step, vec![0, 0, N, 0]);
    assert_eq!(r.trapped_step, vec![N; 4]);
    // ... an expensive one is trapped at the end of that step and keeps trapCapP = 3 < 5, so
    // it never drains, even at pc = 6 > 5.
    let net = pocket(5.0);
    let r = drain_stepped(&net, Rules::YADE, &sched(&[3.0, 6.0])).unwrap();
    assert_eq!(r.drained_step, vec![0, 0, N, N]);
    assert_eq!(r.trapped_step, vec![N, N, N, 0]);
    assert_eq!(r.wrc[1].n_trapped, 1);
    assert_eq!(sw(&r), vec![0.5, 0.5]);
}

#[test]
fn ties_are_broken_by_throat_id() {
    // a(1) and b(2) both open at 2 from NW(0); a touches W(3); b is wet only through a.
    // Throat ids decide: a first traps b; b first lets a follow.
    let a_first = net(
        "n..w",
        &[(0, 1, 2.0), (0, 2, 2.0), (1, 2, f64::INFINITY), (1, 3, 9.0)],
    );
    let ev = invade_events(&a_first, Rules::YADE).unwrap();
    assert_eq!(
        ev.events.iter().map(|e| e.pore).collect::<Vec<_>>(),
        vec![1]
    );
    assert_eq!(ev.trapped[2], Some(Trapping::AtEvent(0)));

    let b_first = net(
        "n..w",
        &[(0, 2, 2.0), (0, 1, 2.0), (1, 2, f64::INFINITY), (1, 3, 9.0)],
    );
    let ev = invade_events(&b_first, Rules::YADE).unwrap();
    assert_eq!(
        ev.events.iter().map(|e| e.pore).collect::<Vec<_>>(),
        vec![2, 1]
    );
    assert_eq!(ev.trapped[2], None);
    assert_eq!(ev.events[1].pc, 2.0);

    // the stepped profile drains both at any pc > 2, in either numbering
    for n in [&a_first, &b_first] {
        let r = drain_stepped(n, Rules::YADE, &sched(&[2.0, 2.5])).unwrap();
        assert_eq!(r.drained_step, vec![0, 1, 1, N]);
    }
}

#[test]
fn a_pore_reachable_only_through_a_trapped_cluster_never_drains() {
    // NW(0) – x(1) – W(2); x – a(3) – b(4) – c(5): {a, b, c} are wet only through x.
    let mut n = net(
        "n.w...",
        &[
            (0, 1, 1.0),
            (1, 2, 9.0),
            (1, 3, 5.0),
            (3, 4, 0.1),
            (4, 5, 0.1),
        ],
    );
    n.pore_entry_pressure[5] = 0.2;
    let ev = invade_events(&n, Rules::YADE).unwrap();
    assert_eq!(ev.events.len(), 1);
    for p in [3, 4, 5] {
        assert_eq!(ev.trapped[p], Some(Trapping::AtEvent(0)));
        assert_eq!(ev.invasion_event[p], -1);
    }
    assert_eq!(ev.events[0].n_trapped, 3);
    let r = drain_stepped(&n, Rules::YADE, &sched(&[2.0, 10.0, 100.0])).unwrap();
    assert_eq!(r.drained_step, vec![0, 0, N, N, N, N]);
    assert_eq!(r.trapped_step, vec![N, N, N, 0, 0, 0]);
    assert_eq!(r.wrc[2].sw, 0.75);
}

#[test]
fn body_criterion_is_strict_too() {
    // NW(0) – 1 – W(2); throat 1, body of 1: 4. pc must exceed both.
    let mut n = net("n.w", &[(0, 1, 1.0), (1, 2, 9.0)]);
    n.pore_entry_pressure[1] = 4.0;
    let r = drain_stepped(&n, Rules::YADE, &sched(&[3.0, 4.0, 4.5])).unwrap();
    assert_eq!(r.drained_step[1], 2);
    let ev = invade_events(&n, Rules::YADE).unwrap();
    assert_eq!(ev.events[0].entry_pressure, 4.0);
}

#[test]
fn reservoir_pores_touching_both_faces() {
    // b(0) touches both faces: it is NW (invasion starts there) and a W-flood source (so its
    // wetting neighbour 1 is never trapped); it is never drained nor counted.
    let n = net("b..", &[(0, 1, 5.0), (1, 2, 1.0), (0, 2, 2.0)]);
    let r = drain_stepped(&n, Rules::YADE, &sched(&[3.0, 6.0])).unwrap();
    // step 0: 2 (key 2), then 1 through 2 (key 1): both drain within the step
    assert_eq!(r.drained_step, vec![0, 0, 0]);
    let r = drain_stepped(&n, Rules::YADE, &sched(&[1.5, 3.0])).unwrap();
    assert_eq!(r.drained_step, vec![0, 1, 1]);
    let n = net("b..", &[(0, 1, 5.0), (1, 2, 8.0), (0, 2, 2.0)]);
    let r = drain_stepped(&n, Rules::YADE, &sched(&[3.0, 6.0])).unwrap();
    assert_eq!(r.drained_step, vec![0, 1, 0]);
    assert_eq!(r.trapped_step, vec![N, N, N]);
}

#[test]
fn openpnm_outlets_are_passable_wetting_and_never_trapped() {
    // NW(0) – o(1, outlet) – p(2): p is reached only through the outlet; it stays connected to
    // the wetting phase through it, so it is never trapped.
    let n = net("nw.", &[(0, 1, 1.0), (1, 2, 2.0)]);
    let ev = invade_events(&n, Rules::OPENPNM).unwrap();
    assert_eq!(
        ev.events.iter().map(|e| e.pore).collect::<Vec<_>>(),
        vec![1, 2]
    );
    assert_eq!(ev.trapped, vec![None, None, None]);
    let r = ev.per_level(&n, Normalisation::default()).unwrap();
    assert_eq!(r.drained_step, vec![0, N, 1]);
    // Yade's convention: the W reservoir is a wall the front cannot cross
    let ev = invade_events(&n, Rules::YADE).unwrap();
    assert!(ev.events.is_empty());
}

#[test]
fn disconnected_wetting_clusters_are_trapped_from_the_start() {
    // 3 has no path to W(1). Exact: trapped before the first event. Stepped (Yade): trapped by
    // the first checkTrap, i.e. at the end of step 0 — so it still drains in step 0 if it can.
    let n = net("nw..", &[(0, 2, 1.0), (2, 1, 9.0), (0, 3, 5.0)]);
    let ev = invade_events(&n, Rules::YADE).unwrap();
    assert_eq!(ev.trapped[3], Some(Trapping::Initially));
    assert_eq!(ev.trapping_pc(3), Some(f64::NEG_INFINITY));
    assert_eq!(
        ev.at_schedule(&n, &sched(&[2.0])).unwrap().trapped_step[3],
        0
    );
    let r = drain_stepped(&n, Rules::YADE, &sched(&[2.0, 6.0])).unwrap();
    assert_eq!(r.trapped_step, vec![N, N, N, 0]);
    assert_eq!(r.drained_step, vec![0, N, 0, N]);
    let r = drain_stepped(&n, Rules::YADE, &sched(&[6.0])).unwrap();
    assert_eq!(r.trapped_step, vec![N; 4]);
    assert_eq!(r.drained_step, vec![0, N, 0, 0]);
    // without trapping (Yade isPhaseTrapped = False) it drains whenever pc allows
    let free = Rules {
        trapping: false,
        ..Rules::YADE
    };
    let r = drain_stepped(&n, free, &sched(&[2.0, 6.0])).unwrap();
    assert_eq!(r.drained_step, vec![0, N, 0, 1]);
}

#[test]
fn drain_dispatches_profiles_and_schedules() {
    let n = chain();
    let norm = Normalisation {
        surface_tension: 2.0,
        length: 0.5,
    };
    // arange in normalised units: pc = pg·2/0.5 = 4·pg → 0.4, 1.6, 2.8, 4.0
    let spec: ScheduleSpec = "arange:0.1,0.3,1.1".parse().unwrap();
    let schedule = spec.resolve(norm, norm).unwrap();
    let options = |p: twophase::profile::Profile| p.options().drainage;
    let d = drain(
        &n,
        &options(twophase::profile::Profile::Yade),
        Rules::YADE,
        schedule.as_ref(),
        norm,
    )
    .unwrap();
    assert!(d.events.is_none());
    assert_eq!(
        d.result.schedule.pc_norm,
        numpy_arange(0.1, 0.3, 1.1).unwrap()
    );
    assert_eq!(d.result.schedule.pc[1], (0.4f64 * 2.0) / 0.5);
    assert_eq!(d.result.drained_step, vec![0, 1, 3, 3, N]);
    let d = drain(
        &n,
        &options(twophase::profile::Profile::Exact),
        Rules::YADE,
        None,
        norm,
    )
    .unwrap();
    // one row per pressure level: pores 2 and 3 drain in the burst at 3 (3 is entered at 2
    // < 3 within it)
    assert_eq!(d.result.wrc.len(), 2);
    assert_eq!(d.result.wrc[1].pc_norm, 3.0 * 0.5 / 2.0);
    assert!(d.events.is_some());
    let d = drain(
        &n,
        &options(twophase::profile::Profile::Yade),
        Rules::YADE,
        ScheduleSpec::Events.resolve(norm, norm).unwrap().as_ref(),
        norm,
    )
    .unwrap();
    assert_eq!(
        d.result.schedule.pc,
        vec![YADE_PROTOCOL_FACTOR * 1.0, YADE_PROTOCOL_FACTOR * 3.0]
    );
    // the second step (just above pore 2's 3) also drains pore 3 (2 < 3.000000003)
    assert_eq!(d.result.drained_step, vec![0, 0, 1, 1, N]);
}
