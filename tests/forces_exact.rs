//! The exact profile's interfacial term against the `yade` profile's pressure-only forces, on
//! the n1000 reference case along Yade's drainage schedule: for the three contact-line variants,
//! how far the exact forces are from Yade's (largest and median |F_exact − F_yade| per sphere,
//! relative to the largest sphere force of the step or to the sphere's own force), asserted
//! within bounds around what it measured ([`BOUNDS`]). Run with `--nocapture` for the table.

use std::path::Path;
use twophase::drainage::{drain_stepped, Normalisation, Rules, Schedule};
use twophase::forces::*;
use twophase::geometry::vec3::{norm, sub};
use twophase::network::build_network;
use twophase::packing::read_packing;
use twophase::profile::{ContactLines, NetworkOptions, Profile};

/// Bounds on what the test measures, per contact-line variant: the largest sphere difference
/// relative to the step's largest sphere force (max ΔF/max F), and the median over the spheres
/// of the difference relative to the sphere's own force (median ΔF/‖F‖, spheres with
/// ‖F‖ > 1e-3 max F). The computation is deterministic; at steps 10, 40, 50, 60 and 149 it
/// measures
///
/// | variant | max ΔF/max F | median ΔF/‖F‖ |
/// |---|---|---|
/// | SolidLines | 8.5e-7 – 1.01e-3 | 2.0e-16 – 1.25e-15 |
/// | MspNormalOnly | 1.93e-2 – 6.60e-2 | 1.39e-2 – 2.62e-2 |
/// | Msp | 6.60e-2 – 0.198 | 0.118 – 0.284 |
///
/// and the bounds leave a factor of 2 to 3 on either side (for SolidLines, whose difference
/// is only the exact wall angles and segments, the upper bounds are the earlier 5e-3 and the
/// rounding level 1e-14). The lower bounds fail if the interfacial term vanishes, the upper
/// ones if it grows beyond what the model gave. The six wall forces differ by at most 1.72e-8
/// of the largest force in every variant (the interfacial term acts on spheres): bound
/// [`WALL_BOUND`].
const BOUNDS: [(ContactLines, [f64; 2], [f64; 2]); 3] = [
    (ContactLines::SolidLines, [0.0, 5e-3], [0.0, 1e-14]),
    (ContactLines::MspNormalOnly, [1e-2, 0.15], [5e-3, 0.06]),
    (ContactLines::Msp, [3e-2, 0.4], [0.05, 0.6]),
];

/// Largest wall-force difference relative to the largest force of the step (measured ≤ 1.72e-8).
const WALL_BOUND: f64 = 1e-7;

/// Share of the interfaces laid on the MS-P loop in the MS-P variants (measured 0.81 – 0.95).
const MSP_SHARE_MIN: f64 = 0.7;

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
                median(rel_own.clone()),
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
            // SolidLines: only the exact wall angles and the segments (all three vertices,
            // taken off the grain sections; Yade adds its first S0 to the fluid area only)
            // differ from Yade. The MS-P variants add the contact-line force.
            let (_, max_bound, median_bound) = BOUNDS
                .iter()
                .find(|b| b.0 == variant)
                .expect("every variant has bounds");
            let (max_rel, median_rel) = (dmax / scale, median(rel_own));
            assert!(
                (max_bound[0]..=max_bound[1]).contains(&max_rel),
                "{variant:?} vs yade at step {step}: max ΔF/max F = {max_rel:e} outside {max_bound:?}"
            );
            assert!(
                (median_bound[0]..=median_bound[1]).contains(&median_rel),
                "{variant:?} vs yade at step {step}: median ΔF/|F| = {median_rel:e} outside {median_bound:?}"
            );
            assert!(
                dw <= WALL_BOUND * wall_scale,
                "{variant:?} at step {step}: wall ΔF = {:e} of the largest force",
                dw / wall_scale
            );
            if variant == ContactLines::SolidLines {
                assert_eq!(s.msp, 0, "step {step}");
            } else {
                assert!(
                    s.msp as f64 >= MSP_SHARE_MIN * s.interfaces as f64,
                    "{variant:?} step {step}: {} of {} interfaces on the MS-P loop",
                    s.msp,
                    s.interfaces
                );
            }
        }
    }
}
