//! `report.md`: what a scene run did, how long each stage took, the key results and where the
//! files are.

use super::record::strain_summary;
use super::SceneRun;
use crate::scene::Scene;
use std::path::Path;

/// The short Markdown report of a scene run: what ran, how long each stage took, the key
/// results and where the files are.
pub(super) fn scene_report(scene: &Scene, scene_file: Option<&Path>, run: &SceneRun) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "# twophase run\n");
    let _ = writeln!(
        s,
        "Scene `{}`, packing `{}` ({} spheres), profile{} {}, γ = {}, {}.\n",
        scene_file.map_or("<command line>".into(), |p| p.display().to_string()),
        scene.packing.display(),
        run.packing.len(),
        if run.runs.len() > 1 { "s" } else { "" },
        run.runs
            .iter()
            .map(|r| format!("`{}`", r.profile.name()))
            .collect::<Vec<_>>()
            .join(" and "),
        scene.surface_tension,
        if scene.deformation.is_some() {
            "deformable skeleton under oedometer conditions (docs/coupled-protocol.md)"
        } else {
            "rigid skeleton"
        }
    );
    let _ = writeln!(s, "## Results\n");
    let _ = writeln!(
        s,
        "| profile | pores | throats | steps | final sw | drained | trapped | peak ε_yy | pc̄ at peak | final ε_yy | directory |"
    );
    let _ = writeln!(s, "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|");
    for r in &run.runs {
        let wrc = &r.drainage.result.wrc;
        let last = wrc.last();
        let (peak, peak_pc, fin) = match &r.coupled {
            Some(c) => {
                let v = strain_summary(c, &r.drainage);
                let f = |k: &str| v[k].as_f64().map_or("—".into(), |x| format!("{x:.3e}"));
                (
                    f("peak_strain_yy"),
                    v["peak_pc_norm"]
                        .as_f64()
                        .map_or("—".into(), |x| format!("{x:.2}")),
                    f("final_strain_yy"),
                )
            }
            None => ("—".into(), "—".into(), "—".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | `{}` |",
            r.profile.name(),
            r.network.n_pores(),
            r.network.n_throats(),
            wrc.len(),
            last.map_or(1.0, |w| w.sw),
            last.map_or(0, |w| w.n_drained),
            last.map_or(0, |w| w.n_trapped),
            peak,
            peak_pc,
            fin,
            r.dir.display()
        );
    }
    let _ = writeln!(s, "\n## Stage timings (seconds)\n");
    let _ = writeln!(
        s,
        "| profile | triangulation | volumes | body radii | throats | drainage | stabilisation | DEM | forces |"
    );
    let _ = writeln!(s, "|---|--:|--:|--:|--:|--:|--:|--:|--:|");
    for r in &run.runs {
        let t = &r.network.timings;
        let (stab, dem, forces) = match &r.coupled {
            Some(c) => (
                format!("{:.3}", c.timings.stabilisation_s),
                format!("{:.3}", c.timings.dem_s),
                format!("{:.3}", c.timings.forces_precompute_s + c.timings.forces_s),
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} | {} |",
            r.profile.name(),
            t.triangulation_s,
            t.volumes_s,
            t.body_radius_s,
            t.throats_s,
            r.drainage_s,
            stab,
            dem,
            forces
        );
    }
    if run.runs.iter().any(|r| r.coupled.is_some()) {
        let _ = writeln!(s, "\n## DEM equilibria (docs/quasi-static.md)\n");
        let _ = writeln!(
            s,
            "| profile | pc-step criterion | step iterations | first-check steps | largest strain motion / peak | stabilisation criterion | stabilisation iterations | settle iterations |"
        );
        let _ = writeln!(s, "|---|---|--:|--:|--:|---|--:|--:|");
        for r in &run.runs {
            let Some(c) = &r.coupled else { continue };
            let v = super::record::equilibrium_summary(c);
            let mode = |e: &crate::dem::Equilibrium| e.mode.map_or("fixed-checks", |m| m.name());
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.2e} | {} | {} | {} |",
                r.profile.name(),
                mode(&c.step_criterion),
                v["steps"]["iterations"],
                v["steps"]["first_check_steps"],
                v["steps"]["largest_strain_motion_of_peak"]
                    .as_f64()
                    .unwrap_or(0.0),
                mode(&c.stabilisation_criterion),
                c.stabilisation.iterations,
                c.settle_iterations,
            );
        }
    }
    let _ = writeln!(s, "\nTotal {:.2} s.\n", run.total_s);
    let _ = writeln!(s, "## Figures and files\n");
    for f in &run.figures {
        let _ = writeln!(s, "- `{}`", f.display());
    }
    for r in &run.runs {
        let _ = writeln!(
            s,
            "- `{}`: wrc.csv, pore_states.csv, run.json{}{}",
            r.dir.display(),
            if scene.output.vtk {
                ", pores.vtk (ParaView: colour by `phase_stepNNNN`)"
            } else {
                ""
            },
            if r.coupled.is_some() || scene.output.force_steps.is_some() {
                ", forces.csv"
            } else {
                ""
            }
        );
    }
    s
}
