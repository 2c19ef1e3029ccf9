//! The parallel paths (network kernels, throat numbering, table rendering, the packing reader)
//! give the serial path's bytes: every table of a run on one thread equals the run on the
//! default pool, on n5000 (both profiles) and on a 200k-sphere tiling of the 40k bench packing
//! (yade profile).

use std::path::Path;
use twophase::drainage::{drain_stepped, invade_events, Normalisation, Rules, Schedule};
use twophase::network::build_network;
use twophase::output::tables::{self, PoreKeys};
use twophase::packing::{parse_packing, read_packing, Packing};
use twophase::profile::{NetworkOptions, Profile};

/// Every table of the network and of its drainage (stepped; events too when `events`).
fn tables_of(packing: &Packing, profile: Profile, events: bool) -> Vec<String> {
    let options = NetworkOptions::for_profile(profile);
    let net = build_network(packing, None, &options, Default::default(), true).unwrap();
    let input = net.drainage_input(10.0, true);
    let (lo, hi) = packing.radius_range();
    let units = Normalisation {
        surface_tension: 10.0,
        length: (hi + lo) / 2.0,
    };
    let schedule = Schedule::arange(1e-5, 0.1, 15.0, units).unwrap();
    let r = drain_stepped(&input, Rules::YADE, &schedule).unwrap();
    let keys: Vec<[u32; 4]> = (0..net.n_pores()).map(|p| net.pore_key(p)).collect();
    let keys = PoreKeys::Vertices(&keys);
    let mut out = vec![
        tables::pores_csv(&net),
        tables::throats_csv(&net),
        tables::wrc_csv(&r, None),
        tables::pore_states_csv(keys, &r).unwrap(),
    ];
    if events {
        let ev = invade_events(&input, Rules::YADE).unwrap();
        out.push(tables::events_csv(keys, &ev).unwrap());
        out.push(tables::pore_events_csv(keys, &ev).unwrap());
    }
    out
}

/// Runs `f` on a pool of `threads` threads.
fn on<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn serial<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    on(1, f)
}

fn parallel<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    on(4, f)
}

fn assert_same(a: &[String], b: &[String], what: &str) {
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(x == y, "{what}: table {k} differs between 1 and 4 threads");
    }
}

#[test]
fn n5000_serial_equals_parallel() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (packing, _) = read_packing(&root.join("reference-data/n5000/packing.txt")).unwrap();
    for profile in [Profile::Yade, Profile::Exact] {
        let one = serial(|| tables_of(&packing, profile, true));
        let many = parallel(|| tables_of(&packing, profile, true));
        assert_same(&one, &many, profile.name());
    }
}

#[test]
fn tiling_200k_serial_equals_parallel() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (base, _) = read_packing(&root.join("reference-data/bench40k/packing.txt")).unwrap();
    // 5 x 1 x 1 copies shifted by the extents (as scripts/tile_packing.py does), as text, so
    // the parallel reader is checked on a multi-chunk file too
    let ext = base.extents();
    let shift = ext.max[0] - ext.min[0];
    let mut text = String::new();
    for i in 0..5 {
        for (c, r) in base.centers.iter().zip(&base.radii) {
            text.push_str(&format!(
                "{:?} {:?} {:?} {:?}\n",
                c.x + i as f64 * shift,
                c.y,
                c.z,
                r
            ));
        }
    }
    let name = Path::new("tiled200k.txt");
    let one_packing = serial(|| parse_packing(&text, name).unwrap());
    let packing = parallel(|| parse_packing(&text, name).unwrap());
    assert_eq!(one_packing, packing);
    assert_eq!(packing.0.len(), 200_000);
    let one = serial(|| tables_of(&packing.0, Profile::Yade, false));
    let many = parallel(|| tables_of(&packing.0, Profile::Yade, false));
    assert_same(&one, &many, "200k yade");
}
