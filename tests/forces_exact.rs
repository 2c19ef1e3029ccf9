//! The exact profile's interfacial term against the `yade` profile's pressure-only forces, on
//! the n1000 reference case along Yade's drainage schedule. Run with `--nocapture` for the
//! table (max and median of |F_exact − F_yade| per sphere, relative to the largest sphere force
//! of the step, for the three contact-line variants).

use std::path::Path;
use twophase::drainage::{drain_stepped, Normalisation, Rules, Schedule};
use twophase::forces::*;
use twophase::geometry::vec3::{norm, sub};
use twophase::network::build_network;
use twophase::packing::read_packing;
use twophase::profile::{ContactLines, NetworkOptions, Profile};

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

#[test]
fn interfacial_term_against_pressure_only_on_n1000() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data/n1000/packing.txt");
    let (packing, _) = read_packing(&path).unwrap();
    let net = build_network(
        &packing,
        None,
        &NetworkOptions::for_profile(Profile::Yade),
        Default::default(),
        true,
    )
    .unwrap();
    let gamma = 10.0;
    let (lo, hi) = packing.radius_range();
    let schedule = Schedule::arange(
        1e-5,
        0.1,
        15.0,
        Normalisation {
            surface_tension: gamma,
            length: (hi + lo) / 2.0,
        },
    )
    .unwrap();
    let input = net.drainage_input(gamma, true);
    let result = drain_stepped(&input, Rules::YADE, &schedule).unwrap();
    let yade = YadeForces::new(&net, &packing).unwrap();
    let exact = ExactForces::new(&net, &packing).unwrap();
    let n = net.n_spheres;
    println!("| step | pc | interfaces | MS-P | fallback | over-pressured | signed arcs | max cos β | variant | max ΔF/max F | median ΔF/max F | median ΔF/|F| | walls max ΔF/max F |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for step in [10, 40, 50, 60, 149] {
        let state = phase_state(&input, &result, step, Gauge::WettingZero);
        let fy = yade.forces(&state.pressure).unwrap();
        let scale = fy.max_sphere_norm();
        let wall_scale = fy.max_norm();
        for variant in [
            ContactLines::SolidLines,
            ContactLines::MspNormalOnly,
            ContactLines::Msp,
        ] {
            let out = exact
                .forces(
                    &state,
                    &ExactOptions {
                        surface_tension: gamma,
                        contact_lines: variant,
                    },
                )
                .unwrap();
            let fe = &out.forces;
            let d: Vec<f64> = (0..n)
                .map(|i| norm(&sub(&fe.sphere(i), &fy.sphere(i))))
                .collect();
            let rel_own: Vec<f64> = (0..n)
                .filter(|&i| norm(&fy.sphere(i)) > 1e-3 * scale)
                .map(|i| d[i] / norm(&fy.sphere(i)))
                .collect();
            let dmax = d.iter().cloned().fold(0.0, f64::max);
            let dw = (0..6)
                .map(|k| norm(&sub(&fe.wall(k), &fy.wall(k))))
                .fold(0.0, f64::max);
            let s = out.stats;
            println!(
                "| {step} | {:.4} | {} | {} | {} | {} | {} | {:.3} | {variant:?} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
                state.pc,
                s.interfaces,
                s.msp,
                s.solid_line_fallback,
                s.over_pressured,
                s.clamped_arcs,
                s.max_cos_beta,
                dmax / scale,
                median(d.clone()) / scale,
                median(rel_own),
                dw / wall_scale
            );
            if variant == ContactLines::Msp && step == 50 {
                // The pipeline entry point gives the same forces.
                let run = forces_at_steps(
                    &Profile::Exact.options().forces,
                    &net,
                    &packing,
                    &input,
                    &result,
                    &[50],
                    Gauge::WettingZero,
                    gamma,
                )
                .unwrap();
                assert_eq!(&run.frames[0].1, fe);
                assert_eq!(run.interface_stats[0], out.stats);
                assert!(forces_at_steps(
                    &Profile::Exact.options().forces,
                    &net,
                    &packing,
                    &input,
                    &result,
                    &[150],
                    Gauge::WettingZero,
                    gamma
                )
                .is_err());
            }
            // Newton's third law holds in every variant.
            let total = norm(&fe.total());
            assert!(
                total <= 1e-12 * fe.max_norm(),
                "{variant:?} step {step}: {total:e}"
            );
            assert_eq!(s.interfaces, s.msp + s.solid_line_fallback);
            if variant == ContactLines::SolidLines {
                // Only the exact wall angles and the segments (all three vertices, taken off the
                // grain sections; Yade adds its first S0 to the fluid area only) differ from
                // Yade: measured ≤ 1.01e-3 of the largest sphere force.
                assert!(
                    dmax <= 5e-3 * scale,
                    "SolidLines vs yade at step {step}: {dmax:e}"
                );
            }
        }
    }
}
