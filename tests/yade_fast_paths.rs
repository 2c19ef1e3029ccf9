//! The fast paths of the yade-profile kernels take Yade's decisions: on every cell and throat of
//! every reference packing, the body-radius scan that skips the LU away from the tangent radii
//! equals the full scan, and the replayed MS-P bisection equals the plain bisection, to the bit.

use std::path::{Path, PathBuf};
use twophase::geometry::body_radius::{body_radius_yade, body_radius_yade_full_scan};
use twophase::geometry::msp::{msp_yade, msp_yade_plain};
use twophase::geometry::CellVertex;
use twophase::network::{build_network, FACET_VERTICES};
use twophase::packing::read_packing;
use twophase::profile::{NetworkOptions, Profile};

fn reference_packings() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path().join("packing.txt");
            p.exists().then_some(p)
        })
        .filter(|p| !p.to_string_lossy().contains("bench40k")) // covered by the others, and slow
        .collect();
    v.sort();
    assert!(v.len() >= 3, "reference packings: {v:?}");
    v
}

#[test]
fn fast_paths_equal_the_plain_algorithms_on_reference_packings() {
    for path in reference_packings() {
        let (p, _) = read_packing(&path).unwrap();
        let options = NetworkOptions::for_profile(Profile::Yade);
        let net = build_network(&p, None, &options, Default::default(), true).unwrap();
        let walls = net.walls.unwrap();
        let vertex = |id: u32| CellVertex::of(id, &p, &walls);
        for (c, cell) in net.pore_vertices.iter().enumerate() {
            let v = cell.map(vertex);
            let fast = body_radius_yade(&v, false);
            let full = body_radius_yade_full_scan(&v, false);
            assert_eq!(
                (fast.radius.to_bits(), fast.end),
                (full.radius.to_bits(), full.end),
                "{}: cell {c}",
                path.display()
            );
            assert_eq!(net.pore_body_radius[c].to_bits(), fast.radius.to_bits());
        }
        let mut bisections = 0;
        for t in 0..net.n_throats() {
            let cell = net.pore_vertices[net.throat_pores[t][1] as usize];
            let f = FACET_VERTICES[net.throat_facet[t] as usize].map(|i| vertex(cell[i]));
            if f.iter().any(|v| v.is_wall()) {
                continue;
            }
            let args = |k: usize| (f[k].point(), f[k].radius());
            let ((a, ra), (b, rb), (c, rc)) = (args(0), args(1), args(2));
            let fast = msp_yade(&a, ra, &b, rb, &c, rc);
            let plain = msp_yade_plain(&a, ra, &b, rb, &c, rc);
            assert_eq!(
                fast.radius.to_bits(),
                plain.radius.to_bits(),
                "{}: throat {t}",
                path.display()
            );
            assert_eq!(fast.branch, plain.branch);
            bisections += usize::from(fast.branch == twophase::geometry::msp::MspBranch::Bisect);
        }
        assert!(
            bisections > 0,
            "{}: the replay was exercised",
            path.display()
        );
    }
}
