//! Properties of the fluid forces (docs/yade-2pfv.md §6), on random loose packings and the
//! reference networks, in both profiles:
//!
//! * a uniform pressure p gives zero force on every sphere, and −p·A_k·n_k on wall k (A_k the
//!   area of its face, n_k its inward normal);
//! * a gauge shift of every pressure by c leaves the sphere forces unchanged and moves wall k
//!   by −c·A_k·n_k;
//! * the forces on all bodies sum to zero: for any pressure field in the `yade` profile when
//!   no facet has Yade's overlap term S0 (a cell's unit vectors then sum to zero), for every
//!   drainage state in the `exact` profile (the contact lines hold each interface's jump).

#[path = "common/proptest_seed.rs"]
mod proptest_seed;

use nalgebra::Vector3;
use proptest::prelude::*;
use std::path::Path;
use twophase::forces::*;
use twophase::geometry::vec3::{norm, sub};
use twophase::network::{build_network, PoreNetwork};
use twophase::packing::{read_packing, Packing};
use twophase::profile::{ContactLines, NetworkOptions, Profile};

fn network(packing: &Packing) -> PoreNetwork {
    build_network(
        packing,
        None,
        &NetworkOptions::for_profile(Profile::Yade),
        Default::default(),
        true,
    )
    .unwrap()
}

/// Face areas of the box of the walls (the spheres' extents), by wall.
fn face_areas(packing: &Packing) -> [f64; 6] {
    let e = packing.extents().extent();
    std::array::from_fn(|k| {
        let a = k / 2;
        e[(a + 1) % 3] * e[(a + 2) % 3]
    })
}

fn inward(k: usize) -> [f64; 3] {
    let mut n = [0.0; 3];
    n[k / 2] = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    n
}

/// Random non-overlapping spheres in the unit box (rejection sampling), radii in [0.04, 0.1].
fn loose_packing(seed: u64, n: usize) -> Packing {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rnd = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let mut centers: Vec<Vector3<f64>> = Vec::new();
    let mut radii: Vec<f64> = Vec::new();
    while radii.len() < n {
        let r = 0.04 + 0.06 * rnd();
        let c = Vector3::new(rnd(), rnd(), rnd());
        if centers
            .iter()
            .zip(&radii)
            .all(|(d, &rd)| (c - d).norm() > r + rd)
        {
            centers.push(c);
            radii.push(r);
        }
    }
    Packing::new(centers, radii)
}

fn check_uniform(f: &BodyForces, packing: &Packing, p: f64, what: &str) {
    let areas = face_areas(packing);
    for (i, &r) in packing.radii.iter().enumerate() {
        let fi = norm(&f.sphere(i));
        assert!(
            fi <= 1e-12 * p.abs() * r * r,
            "{what}: sphere {i} under uniform p = {p}: |F| = {fi:e}"
        );
    }
    for (k, &area) in areas.iter().enumerate() {
        let expected = inward(k).map(|x| -p * area * x);
        let d = norm(&sub(&f.wall(k), &expected));
        assert!(
            d <= 1e-12 * p.abs() * area,
            "{what}: wall {k}: {:?} vs {expected:?}",
            f.wall(k)
        );
    }
}

/// A made-up two-phase state: about 2 pores in 5 NW at 3 + shift, the others W at shift.
fn two_phase_state(net: &PoreNetwork, shift: f64) -> PhaseState {
    let n = net.n_pores();
    let non_wetting: Vec<bool> = (0..n).map(|c| (c * 7919) % 5 < 2).collect();
    PhaseState {
        step: 0,
        pc: 3.0,
        gauge: Gauge::WettingZero,
        pressure: non_wetting
            .iter()
            .map(|&nw| if nw { 3.0 + shift } else { shift })
            .collect(),
        non_wetting,
        trapped: vec![false; n],
    }
}

proptest! {
    #![proptest_config(proptest_seed::fixed_seed(12))]

    #[test]
    fn uniform_pressure_gauge_shift_and_balance_on_loose_packings(seed in 0u64..1_000_000, n in 20usize..70) {
        let packing = loose_packing(seed, n);
        let net = network(&packing);
        let yade = YadeForces::new(&net, &packing).unwrap();
        let exact = ExactForces::new(&net, &packing).unwrap();
        let opts = ExactOptions { surface_tension: 1.0, contact_lines: ContactLines::Msp };
        for p in [1.0, -2.5] {
            let uniform = vec![p; net.n_pores()];
            check_uniform(&yade.forces(&uniform).unwrap(), &packing, p, "yade");
            let mut st = two_phase_state(&net, 0.0);
            st.pressure = uniform.clone();
            st.non_wetting = vec![false; net.n_pores()];
            check_uniform(&exact.forces(&st, &opts).unwrap().forces, &packing, p, "exact");
        }
        // Gauge shift of a two-phase state.
        let areas = face_areas(&packing);
        let c = -1.75;
        let (s0, s1) = (two_phase_state(&net, 0.0), two_phase_state(&net, c));
        let pairs = [
            (yade.forces(&s0.pressure).unwrap(), yade.forces(&s1.pressure).unwrap()),
            (exact.forces(&s0, &opts).unwrap().forces, exact.forces(&s1, &opts).unwrap().forces),
        ];
        for (f0, f1) in &pairs {
            let scale = f0.max_sphere_norm().max(1e-300);
            for i in 0..packing.len() {
                let d = norm(&sub(&f1.sphere(i), &f0.sphere(i)));
                prop_assert!(d <= 1e-12 * scale, "sphere {}: {:e} of {:e}", i, d, scale);
            }
            for (k, &area) in areas.iter().enumerate() {
                let expected = inward(k).map(|x| -c * area * x);
                let d = norm(&sub(&sub(&f1.wall(k), &f0.wall(k)), &expected));
                prop_assert!(d <= 1e-12 * (c.abs() * area + f0.max_norm()), "wall {}: {:e}", k, d);
            }
        }
        // Σ over bodies = 0: exact profile for any two-phase state; yade profile when no facet
        // has an overlap term.
        let fe = &pairs[1].0;
        let t = norm(&fe.total());
        prop_assert!(t <= 1e-12 * fe.max_norm(), "exact total {:e} of {:e}", t, fe.max_norm());
        if yade.n_overlap_facets == 0 {
            let fy = &pairs[0].0;
            let t = norm(&fy.total());
            prop_assert!(t <= 1e-12 * fy.max_norm(), "yade total {:e} of {:e}", t, fy.max_norm());
        }
    }
}

fn reference_case(case: &str) -> (Packing, PoreNetwork) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference-data")
        .join(case)
        .join("packing.txt");
    let (packing, _) = read_packing(&p).unwrap();
    let net = network(&packing);
    (packing, net)
}

#[test]
fn uniform_pressure_on_the_reference_networks() {
    for case in ["loose30", "n1000"] {
        let (packing, net) = reference_case(case);
        let yade = YadeForces::new(&net, &packing).unwrap();
        let exact = ExactForces::new(&net, &packing).unwrap();
        let p = 12.5;
        check_uniform(
            &yade.forces(&vec![p; net.n_pores()]).unwrap(),
            &packing,
            p,
            case,
        );
        let mut st = two_phase_state(&net, 0.0);
        st.pressure = vec![p; net.n_pores()];
        st.non_wetting = vec![false; net.n_pores()];
        let opts = ExactOptions {
            surface_tension: 10.0,
            contact_lines: ContactLines::Msp,
        };
        check_uniform(&exact.forces(&st, &opts).unwrap().forces, &packing, p, case);
        // Every cell whose facets have no overlap term closes: Σ_k u_c,k = 0.
        for (c, u) in yade.unit.iter().enumerate() {
            let sum = [0, 1, 2].map(|a| u.iter().map(|v| v[a]).sum::<f64>());
            let scale = u.iter().map(norm).fold(0.0, f64::max);
            let walls = net.walls.unwrap();
            let cell = net.pore_vertices[c].map(|id| {
                let id = id as usize;
                if id >= net.n_spheres {
                    twophase::geometry::CellVertex::Wall(walls.0[id - net.n_spheres])
                } else {
                    let x = packing.centers[id];
                    twophase::geometry::CellVertex::Sphere {
                        center: [x.x, x.y, x.z],
                        radius: packing.radii[id],
                    }
                }
            });
            let any_overlap = (0..4).any(|j| {
                let f = twophase::network::FACET_VERTICES[j].map(|i| cell[i]);
                net.pore_neighbors[c][j] != twophase::triangulation::INFINITE
                    && overlap_yade(&f) != 0.0
            });
            if !any_overlap {
                assert!(
                    norm(&sum) <= 1e-13 * scale,
                    "{case} cell {c}: Σu = {sum:?} of {scale:e}"
                );
            }
        }
    }
}

#[test]
fn drainage_states_balance_in_the_exact_profile_and_shift_only_walls() {
    let (packing, net) = reference_case("n1000");
    let gamma = 10.0;
    let input = net.drainage_input(gamma, true);
    let (lo, hi) = packing.radius_range();
    let schedule = twophase::drainage::Schedule::arange(
        1e-5,
        0.1,
        15.0,
        twophase::drainage::Normalisation {
            surface_tension: gamma,
            length: (hi + lo) / 2.0,
        },
    )
    .unwrap();
    let result =
        twophase::drainage::drain_stepped(&input, twophase::drainage::Rules::YADE, &schedule)
            .unwrap();
    let yade = YadeForces::new(&net, &packing).unwrap();
    let exact = ExactForces::new(&net, &packing).unwrap();
    let areas = face_areas(&packing);
    for contact_lines in [
        ContactLines::Msp,
        ContactLines::MspNormalOnly,
        ContactLines::SolidLines,
    ] {
        let opts = ExactOptions {
            surface_tension: gamma,
            contact_lines,
        };
        for step in [0, 40, 50, 60, 149] {
            let a = phase_state(&input, &result, step, Gauge::YadeExample);
            let b = phase_state(&input, &result, step, Gauge::WettingZero);
            let fa = exact.forces(&a, &opts).unwrap();
            let fb = exact.forces(&b, &opts).unwrap();
            for f in [&fa.forces, &fb.forces] {
                let t = norm(&f.total());
                assert!(
                    t <= 1e-12 * f.max_norm(),
                    "{contact_lines:?} step {step}: total {t:e} of {:e}",
                    f.max_norm()
                );
            }
            assert_eq!(fa.stats, fb.stats);
            let ya = yade.forces(&a.pressure).unwrap();
            let yb = yade.forces(&b.pressure).unwrap();
            for (x, y) in [(&fa.forces, &fb.forces), (&ya, &yb)] {
                let scale = x.max_sphere_norm();
                for i in 0..net.n_spheres {
                    let d = norm(&sub(&x.sphere(i), &y.sphere(i)));
                    assert!(d <= 1e-12 * scale, "step {step} sphere {i}: {d:e}");
                }
                // P_w = −pc → 0: every pressure shifts by +pc.
                for (k, &area) in areas.iter().enumerate() {
                    let expected = inward(k).map(|n| -a.pc * area * n);
                    let d = norm(&sub(&sub(&y.wall(k), &x.wall(k)), &expected));
                    assert!(
                        d <= 1e-12 * x.max_norm().max(a.pc * area),
                        "wall {k}: {d:e}"
                    );
                }
            }
        }
    }
}
