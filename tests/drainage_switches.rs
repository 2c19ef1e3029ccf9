//! `drainage.invasion` and `drainage.trapping_at` are independent of the profile, with the
//! equivalences documented in `src/profile.rs` (`Invasion`).

use std::path::Path;
use twophase::drainage::*;
use twophase::network::{build_network, ReservoirFaces};
use twophase::packing::read_packing;
use twophase::profile::{DrainageOptions, Invasion, Profile, TrappingAt};

fn input(profile: Profile) -> DrainageNetwork {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (p, _) = read_packing(&root.join("reference-data/n1000/packing.txt")).unwrap();
    let net = build_network(
        &p,
        None,
        &profile.options().network,
        ReservoirFaces::default(),
        true,
    )
    .unwrap();
    net.drainage_input(10.0, true)
}

fn run(
    net: &DrainageNetwork,
    invasion: Invasion,
    trapping_at: TrappingAt,
    s: &Schedule,
) -> DrainageResult {
    let opts = DrainageOptions {
        invasion,
        trapping_at,
        ..Profile::Yade.options().drainage
    };
    drain(net, &opts, Rules::YADE, Some(s), Normalisation::default())
        .unwrap()
        .result
}

#[test]
fn invasion_and_trapping_are_independent_switches() {
    let net = input(Profile::Yade);
    // 60 steps across the throats' entry pressures
    let finite = || {
        net.throat_entry_pressure
            .iter()
            .copied()
            .filter(|p| p.is_finite())
    };
    let lo = finite().fold(f64::INFINITY, f64::min);
    let hi = finite().fold(0.0, f64::max);
    let pcs: Vec<f64> = (1..=60).map(|k| lo + (hi - lo) * k as f64 / 60.0).collect();
    let s = Schedule::from_pressures(pcs, Normalisation::default()).unwrap();
    let stepped = run(&net, Invasion::Stepped, TrappingAt::StepEnd, &s);
    let events_step_end = run(&net, Invasion::EventResolved, TrappingAt::StepEnd, &s);
    let events_level = run(&net, Invasion::EventResolved, TrappingAt::Level, &s);
    let stepped_level = run(&net, Invasion::Stepped, TrappingAt::Level, &s);
    // every level its own step: trapped at the step's end is trapped after the level
    assert_eq!(events_step_end, events_level);
    // level trapping is decided on the event order: the schedule only samples it
    assert_eq!(stepped_level, events_level);
    // and the switch matters with step-end trapping (Yade's stepped closure traps less)
    let last = |r: &DrainageResult| r.wrc.last().unwrap().sw;
    assert!(
        stepped.trapped_step != events_level.trapped_step,
        "the trapped sets differ"
    );
    assert!(
        last(&stepped) < last(&events_level),
        "{} {}",
        last(&stepped),
        last(&events_level)
    );
    // the yade profile's default is Yade's stepped drainage
    assert_eq!(Profile::Yade.options().drainage.invasion, Invasion::Stepped);
    assert_eq!(
        Profile::Exact.options().drainage.invasion,
        Invasion::EventResolved
    );
}
