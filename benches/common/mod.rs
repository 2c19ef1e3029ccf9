//! What the drainage and forces benches share: the bundled packings and Yade's example drainage
//! set-up on their yade-profile networks.

// Each bench crate includes this module and uses a part of it.
#![allow(dead_code)]

use std::path::Path;
use twophase::drainage::{DrainageNetwork, Normalisation, Schedule};
use twophase::network::{build_network, PoreNetwork};
use twophase::packing::{read_packing, Packing};
use twophase::profile::{NetworkOptions, Profile};

/// The bundled cases the network-level benches run on.
pub const CASES: [(&str, &str); 2] = [
    ("n5000", "reference-data/n5000/packing.txt"),
    ("bench40k", "reference-data/bench40k/packing.txt"),
];

/// Yade's example drainage on one packing: γ = 10, pc = pg·γ/L for pg in arange(1e-5, 15, 0.1),
/// L = (r_max + r_min)/2, with the body criterion.
pub struct ExampleDrainage {
    pub packing: Packing,
    pub net: PoreNetwork,
    pub gamma: f64,
    pub input: DrainageNetwork,
    pub schedule: Schedule,
}

/// The case `name` at `rel` (from the repository root), or `None` (said on stderr) when its
/// packing is not there.
pub fn example_drainage(name: &str, rel: &str) -> Option<ExampleDrainage> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    if !path.exists() {
        eprintln!("skipping {name}: {} not found", path.display());
        return None;
    }
    let (packing, _) = read_packing(&path).expect("bundled packing");
    let options = NetworkOptions::for_profile(Profile::Yade);
    let net = build_network(&packing, None, &options, Default::default(), true).unwrap();
    let gamma = 10.0;
    let (lo, hi) = packing.radius_range();
    let units = Normalisation {
        surface_tension: gamma,
        length: (hi + lo) / 2.0,
    };
    let schedule = Schedule::arange(1e-5, 0.1, 15.0, units).unwrap();
    let input = net.drainage_input(gamma, true);
    Some(ExampleDrainage {
        packing,
        net,
        gamma,
        input,
        schedule,
    })
}
