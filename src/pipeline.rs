//! The jobs a user runs, each a straight sequence of stages with per-stage timings:
//! scene → packing → triangulation and network → drainage → results directory → figures.
//!
//! Nothing here computes geometry or physics; it calls the stage modules in order and records
//! what they did in `run.json`.

use crate::coupling::CouplingError;
use crate::coupling::{
    coupled_drainage, CoupledOutcome, CoupledRun, CoupledStep, DrainageSetup, DEFAULT_FORCE_STEPS,
};
use crate::drainage::{
    drain, events_csv, numpy_arange, pore_events_csv, pore_states_csv, wrc_csv, Drainage,
    DrainageError, DrainageNetwork, DrainageResult, Normalisation, PoreKeys, Rules, ScheduleSpec,
    NEVER,
};
use crate::forces::{forces_at_steps, forces_csv, BodyForces, ForcesError};
use crate::network::{build_network, stage_network, NetworkError, PoreNetwork, ReservoirFaces};
use crate::output::{command_line, utc_now, write_atomic, Staged};
use crate::packing::{read_packing, Packing, PackingError, PackingWarning};
use crate::plot::{draw, draw_panels, draw_slices, Curve, Figure, PlotError, SlicePanel};
use crate::profile::{NetworkOptions, Profile};
use crate::scene::{Scene, SceneError, ScheduleKind};
use crate::vtk::{phase_code, pores_vtk, SavedStep};
use crate::walls::WALL_NAMES;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why a job failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Packing(#[from] PackingError),
    #[error("{file}: {source}")]
    Network {
        file: PathBuf,
        #[source]
        source: NetworkError,
    },
    #[error(transparent)]
    Scene(SceneError),
    #[error("drainage: {0}")]
    Drainage(DrainageError),
    #[error("figures: {0}")]
    Plot(PlotError),
    #[error("forces: {0}")]
    Forces(ForcesError),
    #[error("coupled drainage: {0}")]
    Coupling(CouplingError),
    #[error("{dir}: cannot write results: {source}")]
    Write {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// What a network job did.
pub struct NetworkJob {
    pub packing: Packing,
    pub network: PoreNetwork,
    pub warnings: Vec<PackingWarning>,
    pub read_s: f64,
    pub write_s: f64,
    pub total_s: f64,
}

/// `twophase network`: packing file → network → `pores.csv`, `throats.csv`, `run.json` in
/// `out`. Nothing is written unless every stage succeeded.
pub fn network_job(
    packing_path: &Path,
    out: &Path,
    profile: Profile,
    options: &NetworkOptions,
    faces: ReservoirFaces,
) -> Result<NetworkJob, JobError> {
    let start = Instant::now();
    let (packing, warnings) = read_packing(packing_path)?;
    let read_s = start.elapsed().as_secs_f64();
    let network = build_network(&packing, None, options, faces, true).map_err(|source| {
        JobError::Network {
            file: packing_path.to_path_buf(),
            source,
        }
    })?;
    let t_write = Instant::now();
    let mut staged = Staged::new();
    stage_network(&mut staged, &network);
    let mut job = NetworkJob {
        packing,
        network,
        warnings,
        read_s,
        write_s: 0.0,
        total_s: 0.0,
    };
    job.write_s = t_write.elapsed().as_secs_f64();
    job.total_s = start.elapsed().as_secs_f64();
    staged.add(
        "run.json",
        serde_json::to_string_pretty(&network_run_json(&job, packing_path, profile)).unwrap(),
    );
    staged.commit(out).map_err(|source| JobError::Write {
        dir: out.to_path_buf(),
        source,
    })?;
    Ok(job)
}

fn network_run_json(job: &NetworkJob, packing_path: &Path, profile: Profile) -> serde_json::Value {
    let net = &job.network;
    let t = &net.timings;
    json!({
        "program": "twophase",
        "version": env!("CARGO_PKG_VERSION"),
        "cgal_version": crate::triangulation::cgal_version(),
        "profile": profile.name(),
        "options": net.options,
        "packing": packing_path.display().to_string(),
        "command": command_line(),
        "date": utc_now(),
        "reservoirs": {
            "W": WALL_NAMES[net.reservoir_faces.wetting],
            "NW": WALL_NAMES[net.reservoir_faces.non_wetting],
        },
        "counts": {
            "spheres": net.n_spheres,
            "pores": net.n_pores(),
            "throats": net.n_throats(),
            "pores_by_walls": &net.pores_by_walls()[..4],
            "hidden": net.hidden.len(),
            "hidden_ids": net.hidden,
        },
        "warnings": job.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "timings": {
            "read_s": job.read_s,
            "triangulation_s": t.triangulation_s,
            "volumes_s": t.volumes_s,
            "body_radius_s": t.body_radius_s,
            "throats_s": t.throats_s,
            "write_s": job.write_s,
            "total_s": job.total_s,
        },
    })
}

/// The drainage input of a pore network: void volumes, the body criterion γ/R_body (0 when the
/// criterion is off), reservoir faces, the saturation sets (Yade's `getSaturation(False)`:
/// no reservoir, no wall vertex; `getSaturation(True)`: no reservoir) and the throat criterion
/// γ/r_t (+∞ for r_t ≤ 0, which Yade never invades).
pub fn drainage_input(
    net: &PoreNetwork,
    surface_tension: f64,
    body_criterion: bool,
) -> DrainageNetwork {
    let n = net.n_spheres as u32;
    let (w, nw) = (
        n + net.reservoir_faces.wetting as u32,
        n + net.reservoir_faces.non_wetting as u32,
    );
    let touches_w: Vec<bool> = net.pore_vertices.iter().map(|v| v.contains(&w)).collect();
    let touches_nw: Vec<bool> = net.pore_vertices.iter().map(|v| v.contains(&nw)).collect();
    let reservoir = |p: usize| touches_w[p] || touches_nw[p];
    DrainageNetwork {
        pore_volume: net.pore_void_volume.clone(),
        pore_entry_pressure: if body_criterion {
            net.pore_body_radius
                .iter()
                .map(|&r| surface_tension / r)
                .collect()
        } else {
            vec![0.0; net.n_pores()]
        },
        in_saturation: (0..net.n_pores())
            .map(|p| !reservoir(p) && net.pore_n_walls[p] == 0)
            .collect(),
        in_saturation_with_walls: (0..net.n_pores()).map(|p| !reservoir(p)).collect(),
        touches_w,
        touches_nw,
        throat_pores: net.throat_pores.clone(),
        throat_entry_pressure: net
            .throat_entry_radius
            .iter()
            .map(|&r| {
                if r > 0.0 {
                    surface_tension / r
                } else if r.is_nan() {
                    r
                } else {
                    f64::INFINITY
                }
            })
            .collect(),
    }
}

/// What one profile of a scene produced.
pub struct ProfileRun {
    pub profile: Profile,
    pub dir: PathBuf,
    pub network: PoreNetwork,
    pub drainage: Drainage,
    /// Drainage time (rigid); network + drainage of every mesh (coupled).
    pub drainage_s: f64,
    /// The skeleton's response, when the scene has a deformation.
    pub coupled: Option<CoupledOutcome>,
}

/// What [`run_scene`] did.
pub struct SceneRun {
    pub packing: Packing,
    pub warnings: Vec<PackingWarning>,
    pub runs: Vec<ProfileRun>,
    pub figures: Vec<PathBuf>,
    pub out: PathBuf,
    pub total_s: f64,
}

/// `twophase run SCENE` (and `twophase drain --packing`): packing → network → drainage →
/// results directory, for each profile of the scene (into `out/<profile>/` when there are
/// two), then the figures. Nothing is written unless every stage of every profile succeeded.
pub fn run_scene(
    scene: &Scene,
    scene_file: Option<&Path>,
    out: &Path,
) -> Result<SceneRun, JobError> {
    let start = Instant::now();
    let scene_name = scene_file.unwrap_or(Path::new("<command line>"));
    let (packing, warnings) = read_packing(&scene.packing)?;
    let read_s = start.elapsed().as_secs_f64();
    let gamma = scene.surface_tension;
    let (d_norm, d_norm_what) = scene.normalisation.length.resolve(&packing);
    let norm = Normalisation {
        surface_tension: gamma,
        length: d_norm,
    };
    let kind = scene.schedule_kind(scene_name).map_err(JobError::Scene)?;
    let (spec, schedule_json) = match &kind {
        ScheduleKind::Pressures(p) => (
            ScheduleSpec::Pressures(p.clone()),
            json!({"kind": "list", "steps": p.len()}),
        ),
        ScheduleKind::Events => (ScheduleSpec::Events, json!({"kind": "events"})),
        ScheduleKind::Arange {
            start,
            step,
            end,
            length,
        } => {
            let (l, what) = length.resolve(&packing);
            let units = Normalisation {
                surface_tension: gamma,
                length: l,
            };
            let pg = numpy_arange(*start, *step, *end).map_err(JobError::Drainage)?;
            let pc: Vec<f64> = pg.iter().map(|&g| units.pressure(g)).collect();
            (
                ScheduleSpec::Pressures(pc),
                json!({"kind": "arange", "start": start, "step": step, "end": end,
                       "steps": pg.len(), "length": l, "length_is": what,
                       "pc": "(pg·γ)/length for pg in numpy.arange(start, end, step)"}),
            )
        }
    };
    let rules = Rules {
        trapping: scene.trapping,
        ..Rules::YADE
    };
    let profiles = scene.profile.profiles();
    let mut staged = Staged::new();
    let mut runs = Vec::new();
    for &profile in &profiles {
        let dir_name = if profiles.len() > 1 {
            format!("{}/", profile.name())
        } else {
            String::new()
        };
        let options = scene.network.options(profile);
        let (network, input, drainage, drainage_s, coupled) = match &scene.deformation {
            None => {
                let network = build_network(
                    &packing,
                    None,
                    &options,
                    scene.reservoir_faces(),
                    scene.body_criterion,
                )
                .map_err(|source| JobError::Network {
                    file: scene.packing.clone(),
                    source,
                })?;
                let t = Instant::now();
                let input = drainage_input(&network, gamma, scene.body_criterion);
                let drainage =
                    drain(&input, profile, rules, &spec, norm).map_err(JobError::Drainage)?;
                (network, input, drainage, t.elapsed().as_secs_f64(), None)
            }
            Some(params) => {
                let to_input = |net: &PoreNetwork| drainage_input(net, gamma, scene.body_criterion);
                let setup = DrainageSetup {
                    profile,
                    options,
                    faces: scene.reservoir_faces(),
                    body_criterion: scene.body_criterion,
                    rules,
                    spec: &spec,
                    norm,
                    surface_tension: gamma,
                    to_input: &to_input,
                };
                let force_steps = scene
                    .output
                    .force_steps
                    .clone()
                    .unwrap_or_else(|| DEFAULT_FORCE_STEPS.to_vec());
                let bar = progress_bar(&format!(
                    "{} profile: stabilising the skeleton, then drainage + DEM",
                    profile.name()
                ));
                bar.enable_steady_tick(std::time::Duration::from_millis(200));
                let run = coupled_drainage(&packing, &setup, params, &force_steps, &mut |k, n| {
                    if k == 1 {
                        bar.set_message(format!("{} profile: drainage + DEM", profile.name()));
                    }
                    bar.set_length(n as u64);
                    bar.set_position(k as u64);
                })
                .map_err(JobError::Coupling)?;
                bar.finish_and_clear();
                let CoupledRun { mesh, outcome } = run;
                let drainage_s = outcome.timings.mesh_s;
                (
                    mesh.network,
                    mesh.input,
                    mesh.drainage,
                    drainage_s,
                    Some(outcome),
                )
            }
        };
        let keys: Vec<[u32; 4]> = (0..network.n_pores())
            .map(|p| network.pore_key(p))
            .collect();
        let pk = PoreKeys::Vertices(&keys);
        if scene.output.network {
            let mut s = Staged::new();
            stage_network(&mut s, &network);
            staged.absorb(s, &dir_name);
        }
        // The positions the network was built from (the re-equilibrated ones with deformation).
        let shape = coupled.as_ref().map_or(&packing, |c| &c.start);
        if scene.output.wrc {
            let text = match &coupled {
                None => wrc_csv(&drainage.result),
                Some(c) => coupled_wrc_csv(&drainage.result, &c.steps),
            };
            staged.add(&format!("{dir_name}wrc.csv"), text);
        }
        let forces_frames = match (&coupled, &scene.output.force_steps) {
            (Some(c), _) => Some((c.forces.clone(), None)),
            (None, Some(steps)) => {
                let run = forces_at_steps(
                    profile,
                    &network,
                    &packing,
                    &input,
                    &drainage.result,
                    steps,
                    scene.output.force_gauge,
                    gamma,
                )
                .map_err(JobError::Forces)?;
                let t = (run.precompute_s, run.evaluate_s);
                Some((run.frames, Some(t)))
            }
            (None, None) => None,
        };
        if let Some((frames, _)) = &forces_frames {
            let refs: Vec<(usize, &BodyForces)> = frames.iter().map(|(k, f)| (*k, f)).collect();
            staged.add(&format!("{dir_name}forces.csv"), forces_csv(&refs));
        }
        if scene.output.pore_states {
            // The contract (and Yade's export) gives reservoir pores −1: they are boundary
            // conditions, not drained by the invasion (internally the NW reservoir is NW from
            // step 0).
            let mut contract = drainage.result.clone();
            for p in (0..input.n_pores()).filter(|&p| input.is_reservoir(p)) {
                contract.drained_step[p] = NEVER;
            }
            staged.add(
                &format!("{dir_name}pore_states.csv"),
                pore_states_csv(pk, &contract).map_err(JobError::Drainage)?,
            );
        }
        if let (true, Some(ev)) = (scene.output.events, &drainage.events) {
            staged.add(
                &format!("{dir_name}events.csv"),
                events_csv(pk, ev).map_err(JobError::Drainage)?,
            );
            staged.add(
                &format!("{dir_name}pore_events.csv"),
                pore_events_csv(pk, ev).map_err(JobError::Drainage)?,
            );
        }
        if scene.output.vtk {
            let n_steps = drainage.result.wrc.len();
            let steps: Vec<usize> = match &scene.output.saved_steps {
                Some(v) => v.iter().copied().filter(|&k| k < n_steps).collect(),
                None => (0..n_steps)
                    .filter(|k| k % 10 == 0 || k + 1 == n_steps)
                    .collect(),
            };
            let saved: Vec<SavedStep> = steps
                .iter()
                .map(|&k| SavedStep {
                    step: k as i32,
                    label: format!("step{k:04}"),
                })
                .collect();
            let title = format!(
                "twophase {} pores, {} profile",
                packing.len(),
                profile.name()
            );
            staged.add(
                &format!("{dir_name}pores.vtk"),
                pores_vtk(
                    &network,
                    shape,
                    &drainage.result.drained_step,
                    &drainage.result.trapped_step,
                    &saved,
                    &title,
                ),
            );
        }
        let t = &network.timings;
        let last = drainage.result.wrc.last();
        let run_json = json!({
            "program": "twophase",
            "version": env!("CARGO_PKG_VERSION"),
            "cgal_version": crate::triangulation::cgal_version(),
            "profile": profile.name(),
            "options": options,
            "rules": {"criterion": format!("{:?}", rules.criterion), "trapping": rules.trapping},
            "body_criterion": scene.body_criterion,
            "scene_file": scene_file.map(|p| p.display().to_string()),
            "scene": scene,
            "packing": scene.packing.display().to_string(),
            "command": command_line(),
            "date": utc_now(),
            "surface_tension": gamma,
            "normalisation": {"length": d_norm, "length_is": d_norm_what, "pc_norm": "pc·length/γ"},
            "schedule": schedule_json,
            "reservoirs": {
                "W": WALL_NAMES[network.reservoir_faces.wetting],
                "NW": WALL_NAMES[network.reservoir_faces.non_wetting],
            },
            "counts": {
                "spheres": network.n_spheres,
                "pores": network.n_pores(),
                "throats": network.n_throats(),
                "pores_by_walls": &network.pores_by_walls()[..4],
                "hidden": network.hidden.len(),
                "hidden_ids": network.hidden,
                "steps": drainage.result.wrc.len(),
                "events": drainage.events.as_ref().map(|e| e.events.len()),
            },
            "final": last.map(|r| json!({"pc": r.pc, "pc_norm": r.pc_norm, "sw": r.sw, "sw_with_walls": r.sw_with_walls, "n_drained": r.n_drained, "n_trapped": r.n_trapped})),
            "warnings": warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            "timings": {
                "read_s": read_s,
                "triangulation_s": t.triangulation_s,
                "volumes_s": t.volumes_s,
                "body_radius_s": t.body_radius_s,
                "throats_s": t.throats_s,
                "drainage_s": drainage_s,
                "forces_precompute_s": forces_frames.as_ref().and_then(|f| f.1).map(|t| t.0),
                "forces_evaluate_s": forces_frames.as_ref().and_then(|f| f.1).map(|t| t.1),
            },
            "forces": forces_frames.as_ref().map(|(frames, _)| json!({
                "steps": frames.iter().map(|(k, _)| *k).collect::<Vec<_>>(),
                "gauge": match &scene.deformation {
                    Some(d) => d.gauge.name(),
                    None => scene.output.force_gauge.name(),
                },
            })),
            "deformation": coupled.as_ref().map(|c| coupled_json(scene, c)),
        });
        staged.add(
            &format!("{dir_name}run.json"),
            serde_json::to_string_pretty(&run_json).unwrap(),
        );
        runs.push(ProfileRun {
            profile,
            dir: out.join(&dir_name),
            network,
            drainage,
            drainage_s,
            coupled,
        });
    }
    staged.commit(out).map_err(|source| JobError::Write {
        dir: out.to_path_buf(),
        source,
    })?;
    let mut figures = Vec::new();
    if scene.output.plots {
        let curves: Vec<Curve> = runs
            .iter()
            .map(|r| Curve {
                label: format!("{} profile", r.profile.name()),
                points: r
                    .drainage
                    .result
                    .wrc
                    .iter()
                    .map(|w| (w.sw, w.pc_norm))
                    .collect(),
            })
            .collect();
        let title = format!("Water retention, {} spheres", packing.len());
        let y_label = "normalised capillary pressure pc·D/γ (D: normalisation length)";
        figures.extend(
            draw(
                &out.join("wrc"),
                &Figure {
                    title: &title,
                    x_label: "wetting saturation sw",
                    y_label,
                    curves: &curves,
                },
            )
            .map_err(JobError::Plot)?,
        );
        if runs.iter().any(|r| r.coupled.is_some()) {
            let strain: Vec<Curve> = runs
                .iter()
                .filter_map(|r| {
                    let c = r.coupled.as_ref()?;
                    Some(Curve {
                        label: format!("{} profile", r.profile.name()),
                        points: c
                            .steps
                            .iter()
                            .zip(&r.drainage.result.wrc)
                            .map(|(s, w)| (s.strain_yy, w.pc_norm))
                            .collect(),
                    })
                })
                .collect();
            let left_title = format!("Water retention, {} spheres", packing.len());
            figures.extend(
                draw_panels(
                    &out.join("pc-sw-strain"),
                    &[
                        Figure {
                            title: &left_title,
                            x_label: "wetting saturation sw",
                            y_label,
                            curves: &curves,
                        },
                        Figure {
                            title: "Vertical strain under oedometer conditions",
                            x_label: "strain ε_yy since the start of drainage",
                            y_label,
                            curves: &strain,
                        },
                    ],
                )
                .map_err(JobError::Plot)?,
            );
        }
        for r in &runs {
            let stem = if runs.len() > 1 {
                format!("slice-{}", r.profile.name())
            } else {
                "slice".to_string()
            };
            figures.push(
                draw_slices(
                    &out.join(stem),
                    &r.network,
                    r.coupled.as_ref().map_or(&packing, |c| &c.start),
                    &slice_panels(r),
                )
                .map_err(JobError::Plot)?,
            );
        }
    }
    let mut run = SceneRun {
        packing,
        warnings,
        runs,
        figures,
        out: out.to_path_buf(),
        total_s: start.elapsed().as_secs_f64(),
    };
    let report = out.join("report.md");
    write_atomic(&report, report_md(scene, scene_file, &run).as_bytes()).map_err(|source| {
        JobError::Write {
            dir: out.to_path_buf(),
            source,
        }
    })?;
    run.figures.push(report);
    Ok(run)
}

/// The short Markdown report of a scene run: what ran, how long each stage took, the key
/// results and where the files are.
fn report_md(scene: &Scene, scene_file: Option<&Path>, run: &SceneRun) -> String {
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
                let v = strain_summary(&c.steps, wrc);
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

/// Four moments of a drainage for the slice figure: the first steps with sw below 0.9, 0.6 and
/// 0.3 (the invasion front, the Haines jumps, the end of the connected W phase) and the last.
fn slice_panels(run: &ProfileRun) -> Vec<SlicePanel> {
    let wrc = &run.drainage.result.wrc;
    let Some(last) = wrc.len().checked_sub(1) else {
        return Vec::new();
    };
    let mut steps: Vec<usize> = [0.9, 0.6, 0.3]
        .iter()
        .filter_map(|&s| wrc.iter().position(|w| w.sw < s))
        .collect();
    steps.push(last);
    steps.dedup();
    let net = &run.network;
    let n = net.n_spheres as u32;
    let (w, nw) = (
        n + net.reservoir_faces.wetting as u32,
        n + net.reservoir_faces.non_wetting as u32,
    );
    let d = &run.drainage.result;
    steps
        .into_iter()
        .map(|k| SlicePanel {
            title: format!("pc̄ {:.2}, sw {:.2}", wrc[k].pc_norm, wrc[k].sw),
            phase: (0..net.n_pores())
                .map(|c| {
                    let v = &net.pore_vertices[c];
                    phase_code(
                        d.drained_step[c],
                        d.trapped_step[c],
                        v.contains(&w),
                        v.contains(&nw),
                        k as i32,
                    )
                })
                .collect(),
        })
        .collect()
}

/// `wrc.csv` of a coupled run: the contract's columns with `strain_yy` in 7th place, then
/// `stress_yy,sw_with_walls,iterations,unbalanced` (the columns of Yade's `drainage_dem.py`).
fn coupled_wrc_csv(result: &DrainageResult, steps: &[CoupledStep]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from(
        "step,pc,pc_norm,sw,n_drained,n_trapped,strain_yy,stress_yy,sw_with_walls,iterations,unbalanced\n",
    );
    for (r, c) in result.wrc.iter().zip(steps) {
        let _ = writeln!(
            s,
            "{},{:?},{:?},{:?},{},{},{:?},{:?},{:?},{},{:?}",
            r.step,
            r.pc,
            r.pc_norm,
            r.sw,
            r.n_drained,
            r.n_trapped,
            c.strain_yy,
            c.stress_yy,
            r.sw_with_walls,
            c.iterations,
            c.unbalanced
        );
    }
    s
}

/// The strain curve's key figures: the peak (largest |ε|) and where, the final strain.
pub fn strain_summary(steps: &[CoupledStep], wrc: &[crate::drainage::WrcRow]) -> serde_json::Value {
    let peak = steps
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.strain_yy.abs().total_cmp(&b.1.strain_yy.abs()));
    json!({
        "peak_strain_yy": peak.map(|(_, c)| c.strain_yy),
        "peak_step": peak.map(|(k, _)| k),
        "peak_pc_norm": peak.and_then(|(k, _)| wrc.get(k)).map(|w| w.pc_norm),
        "final_strain_yy": steps.last().map(|c| c.strain_yy),
        "iterations": steps.iter().map(|c| c.iterations).sum::<u64>(),
        "rebuilds": steps.iter().filter(|c| c.rebuilt).count(),
    })
}

fn coupled_json(scene: &Scene, c: &CoupledOutcome) -> serde_json::Value {
    json!({
        "protocol": "docs/coupled-protocol.md",
        "params": scene.deformation,
        "strain_reference": c.strain_reference,
        "stress_reference": c.stress_reference,
        "stabilisation_iterations": c.stabilisation_iterations,
        "timings": c.timings,
    })
}

/// A progress bar on stderr for a long stage (hidden when stderr is not a terminal).
fn progress_bar(what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} steps, {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(what.to_string());
    bar
}
