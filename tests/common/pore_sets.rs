//! The drained and trapped sets of an event-resolved drainage keyed by each pore's sorted
//! vertex ids, so that two numberings of one packing compare (tests/extremes.rs,
//! tests/exact_geometry.rs).

use twophase::drainage::{drain, EventResult, Normalisation, Rules};
use twophase::network::PoreNetwork;
use twophase::profile::ProfileOptions;

/// The event-resolved drainage of `net` (γ = 10, body criterion on) under `opts`, keyed as
/// [`keyed_pore_sets`].
pub fn drained_pore_sets(
    net: &PoreNetwork,
    opts: &ProfileOptions,
    n_spheres: usize,
    perm: Option<&[usize]>,
) -> Vec<([u32; 4], bool, bool)> {
    let input = net.drainage_input(10.0, true);
    let d = drain(
        &input,
        &opts.drainage,
        Rules::YADE,
        None,
        Normalisation::default(),
    )
    .unwrap();
    keyed_pore_sets(net, &d.events.unwrap(), n_spheres, perm)
}

/// `(sorted vertex ids, drained, trapped)` per pore, sorted; `perm[new] = old` maps a permuted
/// packing's sphere ids back (wall vertices, ids ≥ `n_spheres`, stay).
pub fn keyed_pore_sets(
    net: &PoreNetwork,
    ev: &EventResult,
    n_spheres: usize,
    perm: Option<&[usize]>,
) -> Vec<([u32; 4], bool, bool)> {
    let n = n_spheres as u32;
    let mut v: Vec<([u32; 4], bool, bool)> = (0..net.n_pores())
        .map(|c| {
            let mut k = net.pore_vertices[c];
            if let Some(perm) = perm {
                for x in &mut k {
                    if *x < n {
                        *x = perm[*x as usize] as u32;
                    }
                }
            }
            k.sort_unstable();
            (k, ev.invasion_event[c] >= 0, ev.trapped[c].is_some())
        })
        .collect();
    v.sort();
    v
}
