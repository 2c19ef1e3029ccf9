//! The exact-profile kernels on every cell and throat of the reference packings, against the
//! yade kernels on the same vertices (which reproduce Yade 2023.02a to the bit).
//!
//! * Body radius: where a positive tangent root exists and Yade's scan stopped at a sign
//!   change, Yade is below the smallest root by 0..1 grid step δ = min r/50 (docs/yade-2pfv.md §3),
//!   walls as planes or as Yade's huge spheres alike (they differ by ~1e-5 relative).
//! * Three-sphere throats: Yade's branch of the decision tree is kept; on the Bisect branch
//!   Yade's bisection is within its tolerance 1e-6·r_max of the converged root.
//! * Wall throats: MS-P with the walls as planes is positive, finite and never above Yade's
//!   inscribed circle with the huge spheres (the bracket's top).

use std::path::Path;

use twophase::geometry::body_radius::{body_radius_yade, grid_step, ScanEnd};
use twophase::geometry::exact::{body_radius_exact, msp_exact, msp_wall_facet, tangent_balls_of};
use twophase::geometry::inscribed_circle::{inscribed_radius_for_msp, inscribed_radius_yade};
use twophase::geometry::msp::{msp_yade, MspBranch};
use twophase::geometry::CellVertex;
use twophase::network::{build_network, ReservoirFaces, FACET_VERTICES};
use twophase::packing::{read_packing, Packing};
use twophase::profile::{NetworkOptions, Profile};
use twophase::walls::WallSpheres;

/// The cells (vertices in CGAL order) and throat facets (vertices in Yade's facet order, from
/// the larger-id pore) of a reference packing.
fn cells_and_facets(case: &str) -> (Vec<[CellVertex; 4]>, Vec<[CellVertex; 3]>) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("reference-data/{case}/packing.txt"));
    let (packing, _): (Packing, _) = read_packing(&path).expect("reference packing");
    let options = NetworkOptions::for_profile(Profile::Yade);
    let net =
        build_network(&packing, None, &options, ReservoirFaces::default(), false).expect("network");
    let walls: WallSpheres = net.walls.expect("walls");
    let vertex = |id: u32| CellVertex::of(id, &packing, &walls);
    let cells: Vec<[CellVertex; 4]> = net.pore_vertices.iter().map(|v| v.map(vertex)).collect();
    let facets = net
        .throat_pores
        .iter()
        .zip(&net.throat_facet)
        .map(|(pores, &j)| FACET_VERTICES[j as usize].map(|k| cells[pores[1] as usize][k]))
        .collect();
    (cells, facets)
}

fn median(x: &mut [f64]) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

#[test]
fn body_radii_of_the_reference_packings() {
    for case in ["loose30", "n1000"] {
        let (cells, _) = cells_and_facets(case);
        let (mut fallback, mut runaway) = (0, 0);
        let mut steps = Vec::new();
        for cell in &cells {
            let exact = body_radius_exact(cell);
            assert!(
                exact.radius.is_finite() && exact.radius >= 0.0,
                "{cell:?}: {exact:?}"
            );
            assert!(exact.radius_any_centre >= exact.radius * (1.0 - 1e-12) || !exact.tangent);
            fallback += usize::from(!exact.tangent);
            let yade = body_radius_yade(cell, false);
            if yade.end != ScanEnd::SignChange || tangent_balls_of(cell).is_empty() {
                runaway += 1;
                continue;
            }
            let delta = grid_step(cell);
            let k = (exact.radius_any_centre - yade.radius) / delta;
            let slack = if cell.iter().any(|v| v.is_wall()) {
                2e-3
            } else {
                1e-9
            };
            assert!(
                (-slack..1.0 + slack).contains(&k),
                "{case} {cell:?}: {exact:?} vs {yade:?}"
            );
            steps.push(k);
        }
        eprintln!(
            "{case}: {} cells, (exact − yade)/δ median {:.3}; fallback (tangent centre outside \
             the cell) {fallback}; no sign change or no root {runaway}",
            cells.len(),
            median(&mut steps)
        );
        assert!(steps.len() * 10 > cells.len() * 9);
    }
}

#[test]
fn throat_radii_of_the_reference_packings() {
    for case in ["loose30", "n1000"] {
        let (_, facets) = cells_and_facets(case);
        let (mut bisect, mut walls) = (Vec::new(), Vec::new());
        for f in &facets {
            let (p, r): (Vec<[f64; 3]>, Vec<f64>) =
                f.iter().map(|v| (v.point(), v.radius())).unzip();
            if f.iter().any(|v| v.is_wall()) {
                let m = msp_wall_facet(f);
                if f.iter().all(|v| v.is_wall()) {
                    assert_eq!(m.radius, 0.0);
                    continue;
                }
                let inscribed = inscribed_radius_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]).abs();
                assert!(
                    m.radius > 0.0 && m.radius <= inscribed * (1.0 + 1e-3),
                    "{f:?}: {m:?} vs {inscribed}"
                );
                walls.push(m.radius / inscribed);
                continue;
            }
            let m = msp_exact(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            let y = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
            assert_eq!(m.branch, y.branch, "{f:?}");
            if m.branch == MspBranch::Bisect {
                let r_max = inscribed_radius_for_msp(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
                assert!(
                    (m.radius - y.radius).abs() <= 1.01e-6 * r_max,
                    "{f:?}: {m:?} vs {y:?}"
                );
                assert!(m.residual < 1e-13, "{m:?}");
                bisect.push((m.radius - y.radius).abs() / m.radius);
            } else {
                assert!(
                    (m.radius - y.radius).abs() <= 1e-12 * y.radius,
                    "{f:?}: {m:?} vs {y:?}"
                );
            }
        }
        eprintln!(
            "{case}: {} throats; Bisect |exact − yade|/r median {:.2e} (n = {}); wall throats \
             MS-P(planes)/inscribed(huge spheres) median {:.3} (n = {})",
            facets.len(),
            median(&mut bisect),
            bisect.len(),
            median(&mut walls),
            walls.len()
        );
    }
}
