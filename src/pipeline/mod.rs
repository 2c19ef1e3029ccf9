//! The jobs a user runs, each a short sequence of named stages with per-stage timings:
//!
//! * [`run_scene`] (`twophase run`, `twophase drain --packing`): resolve the scene → run each
//!   profile (network → drainage → forces → DEM, [`simulate`]) → stage the outputs → run.json →
//!   commit → figures → report;
//! * [`network_job`] (`twophase network`): packing → network → `pores.csv`, `throats.csv`;
//! * [`generic_drainage_job`] (`twophase drain --network`): an OpenPNM-style network →
//!   drainage.
//!
//! Nothing here computes geometry or physics; it calls the stage modules in order and records
//! what they did in `run.json` (one builder, [`record`]).

mod figures;
mod pack;
mod plan;
mod record;
mod report;
mod simulate;
mod stage;

pub use pack::{pack_job, report_path, PackRun};
pub use plan::Plan;
pub use simulate::{simulate, Simulation, SimulationError};

use crate::coupling::CoupledOutcome;
use crate::drainage::generic::{read_generic, GenericError};
use crate::drainage::{
    drain, Drainage, DrainageError, DrainageNetwork, Normalisation, Rules, ScheduleSpec,
};
use crate::forces::BodyForces;
use crate::network::{build_network, NetworkChecks, NetworkError, PoreNetwork, ReservoirFaces};
use crate::output::contract;
use crate::output::plot::PlotError;
use crate::output::tables::{self, PoreKeys, TableError};
use crate::output::{Staged, Transaction, WriteError};
use crate::packing::{read_packing, Packing, PackingError, PackingWarning};
use crate::profile::{Profile, ProfileOptions};
use crate::scene::{Scene, SceneError};
use record::Record;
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
    #[error("{file}: {source}")]
    Simulation {
        file: PathBuf,
        #[source]
        source: SimulationError,
    },
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Generic(#[from] GenericError),
    #[error("{what}: {why}")]
    Input { what: String, why: String },
    #[error("drainage: {0}")]
    Drainage(#[from] DrainageError),
    #[error("figures: {0}")]
    Plot(#[from] PlotError),
    #[error("tables: {0}")]
    Table(#[from] TableError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("{0}")]
    Param(crate::check::ParamError),
    #[error(transparent)]
    Pack(crate::pack::GenerateError),
}

/// What a network job did.
pub struct NetworkJob {
    pub packing: Packing,
    pub network: PoreNetwork,
    pub checks: NetworkChecks,
    pub warnings: Vec<PackingWarning>,
    pub read_s: f64,
    pub write_s: f64,
    pub total_s: f64,
}

/// `twophase network`: packing file → network → `pores.csv`, `throats.csv`, `run.json` in
/// `out`, under the network switches of `profile`. Nothing is written unless every stage
/// succeeded.
pub fn network_job(
    packing_path: &Path,
    out: &Path,
    profile: Profile,
    faces: ReservoirFaces,
) -> Result<NetworkJob, JobError> {
    let start = Instant::now();
    let tx = Transaction::begin(out)?;
    let (packing, warnings) = read_packing(packing_path)?;
    let read_s = start.elapsed().as_secs_f64();
    let options = profile.options().network;
    let network = build_network(&packing, None, &options, faces, true).map_err(|source| {
        JobError::Network {
            file: packing_path.to_path_buf(),
            source,
        }
    })?;
    let t_write = Instant::now();
    let mut staged = Staged::new();
    tables::stage_network(&mut staged, "", &network);
    let write_s = t_write.elapsed().as_secs_f64();
    let total_s = start.elapsed().as_secs_f64();
    let checks = network.checks(&packing);
    let record = Record::new()
        .cgal()
        .set("profile", profile.name())
        .set("options", serde_json::json!({ "network": options }))
        .set("packing", packing_path.display().to_string())
        .network(&network)
        .warnings(&warnings, Some(&checks))
        .timings(
            record::network_timings(&network.timings)
                .with("read_s", read_s)
                .with("write_s", write_s)
                .with("total_s", total_s),
        );
    staged.add(contract::RUN_JSON, record.text());
    tx.commit(staged)?;
    Ok(NetworkJob {
        packing,
        network,
        checks,
        warnings,
        read_s,
        write_s,
        total_s,
    })
}

/// What one profile of a scene produced.
pub struct ProfileRun {
    pub profile: Profile,
    pub options: ProfileOptions,
    /// Its results directory (`out/<profile>/` when the scene runs two profiles).
    pub dir: PathBuf,
    pub network: PoreNetwork,
    pub input: DrainageNetwork,
    pub drainage: Drainage,
    /// Drainage time (rigid); network + drainage of every mesh (coupled).
    pub drainage_s: f64,
    /// (step, forces) at the recorded steps.
    pub forces: Option<Vec<(usize, BodyForces)>>,
    /// A rigid run's force precomputation and evaluation times.
    pub forces_s: Option<(f64, f64)>,
    /// The skeleton's response, when the scene has a deformation.
    pub coupled: Option<CoupledOutcome>,
    /// Wall-clock time of the whole profile (network, drainage, forces, DEM), seconds.
    pub profile_s: f64,
    /// The network's validity report.
    pub checks: NetworkChecks,
}

impl ProfileRun {
    /// The grain positions the network was built from (the re-equilibrated ones with a
    /// deformation).
    pub fn positions<'a>(&'a self, packing: &'a Packing) -> &'a Packing {
        self.coupled.as_ref().map_or(packing, |c| &c.start)
    }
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

/// `twophase run SCENE` (and `twophase drain --packing`): for each profile of the scene,
/// packing → network → drainage → forces → DEM → results directory (into `out/<profile>/`
/// when there are two), then the figures and the report. Nothing is written unless every stage
/// of every profile succeeded.
pub fn run_scene(
    scene: &Scene,
    scene_file: Option<&Path>,
    out: &Path,
) -> Result<SceneRun, JobError> {
    let start = Instant::now();
    let tx = Transaction::begin(out)?;
    let plan = Plan::resolve(scene, scene_file)?;
    let runs = plan
        .profiles()
        .into_iter()
        .map(|profile| plan.run_profile(profile, out))
        .collect::<Result<Vec<_>, _>>()?;
    let mut staged = Staged::new();
    for run in &runs {
        let prefix = plan.prefix(run.profile);
        let t = Instant::now();
        stage::profile_outputs(&mut staged, &prefix, &plan, run)?;
        let render_s = t.elapsed().as_secs_f64();
        staged.add(
            &format!("{prefix}{}", contract::RUN_JSON),
            record::profile_run(&plan, run, render_s).text(),
        );
    }
    if runs.len() > 1 {
        staged.add(contract::RUN_JSON, record::scene_index(&plan, &runs).text());
    }
    let all: Vec<&ProfileRun> = runs.iter().collect();
    let mut figures = if scene.output.plots && stage::skipped_large_outputs(&plan, &all).is_empty()
    {
        tx.write_with(|dir| figures::scene_figures(dir, &plan.packing, &runs))?
    } else {
        Vec::new()
    };
    let Plan {
        packing, warnings, ..
    } = plan;
    let mut run = SceneRun {
        packing,
        warnings,
        runs,
        figures: Vec::new(),
        out: out.to_path_buf(),
        total_s: start.elapsed().as_secs_f64(),
    };
    figures.push(tx.staging().join("report.md"));
    run.figures = figures.iter().map(|f| tx.final_path(f)).collect();
    staged.add("report.md", report::scene_report(scene, scene_file, &run));
    tx.commit(staged)?;
    Ok(run)
}

/// How a generic network is drained (`twophase drain --network`).
pub struct GenericDrainage<'a> {
    /// The directory with `pores.csv` and `throats.csv`.
    pub network: &'a Path,
    pub profile: Profile,
    /// The convention's name for run.json (`twophase`, `openpnm`).
    pub convention: &'a str,
    pub rules: Rules,
    pub schedule: &'a ScheduleSpec,
    pub norm: Normalisation,
}

/// What a generic drainage did.
pub struct GenericRun {
    pub n_pores: usize,
    pub n_throats: usize,
    pub drainage: Drainage,
    pub read_s: f64,
    pub drainage_s: f64,
    /// Suspicious but usable input (also in run.json `warnings`).
    pub warnings: Vec<String>,
}

/// The warnings of a generic network: pores that are both inlet and outlet, pores without a
/// throat.
fn generic_warnings(net: &crate::drainage::DrainageNetwork) -> Vec<String> {
    let mut out = Vec::new();
    let both = (0..net.n_pores())
        .filter(|&p| net.touches_w[p] && net.touches_nw[p])
        .count();
    if both > 0 {
        out.push(crate::network::both_reservoirs_warning(both));
    }
    let mut has_throat = vec![false; net.n_pores()];
    for t in &net.throat_pores {
        has_throat[t[0] as usize] = true;
        has_throat[t[1] as usize] = true;
    }
    let isolated = has_throat.iter().filter(|&&h| !h).count();
    if isolated > 0 {
        out.push(format!(
            "network: {isolated} isolated pores (no throat: never invaded, counted trapped if interior)"
        ));
    }
    out
}

/// `twophase drain --network`: read, drain, then `wrc.csv`, `pore_states.csv` (+ the events
/// tables of event-resolved trapping) and `run.json` into `out`, and the WRC figure (a missing
/// font is only a warning there: the tables are the result).
pub fn generic_drainage_job(job: &GenericDrainage, out: &Path) -> Result<GenericRun, JobError> {
    let t0 = Instant::now();
    let tx = Transaction::begin(out)?;
    let g = read_generic(job.network)?;
    let net = &g.network;
    if job.rules.trapping && !net.touches_w.iter().any(|&o| o) {
        return Err(JobError::Input {
            what: if job.network.is_file() {
                job.network.display().to_string()
            } else {
                job.network.join(contract::PORES).display().to_string()
            },
            why: "no pore has is_outlet set: trapping needs an outlet (or pass --no-trapping)"
                .into(),
        });
    }
    let read_s = t0.elapsed().as_secs_f64();
    let warnings = generic_warnings(net);
    let t1 = Instant::now();
    let options = job.profile.options().drainage;
    let schedule = job.schedule.resolve(job.norm, job.norm)?;
    let d = drain(net, &options, job.rules, schedule.as_ref(), job.norm)?;
    let drainage_s = t1.elapsed().as_secs_f64();

    let keys = PoreKeys::Ids(&g.pore_ids);
    let mut staged = Staged::new();
    staged.add(contract::WRC, tables::wrc_csv(&d.result, None));
    staged.add(
        contract::PORE_STATES,
        tables::pore_states_csv(keys, &d.result)?,
    );
    if let Some(ev) = &d.events {
        staged.add(contract::EVENTS, tables::events_csv(keys, ev)?);
        staged.add(contract::PORE_EVENTS, tables::pore_events_csv(keys, ev)?);
    }
    let record = Record::new()
        .set("profile", job.profile.name())
        .set("options", serde_json::json!({ "drainage": options }))
        .set("network", job.network.display().to_string())
        .set("convention", job.convention)
        .rules(&job.rules)
        .set(
            "normalisation",
            serde_json::json!({"surface_tension": job.norm.surface_tension, "length": job.norm.length}),
        )
        .set("schedule", format!("{:?}", job.schedule))
        .set(
            "counts",
            serde_json::json!({"pores": net.n_pores(), "throats": net.n_throats(),
                "steps": d.result.wrc.len(), "events": d.events.as_ref().map(|e| e.events.len())}),
        )
        .final_state(&d)
        .set("warnings", &warnings)
        .timings(
            record::Timings::default()
                .with("read_s", read_s)
                .with("drainage_s", drainage_s),
        );
    staged.add(contract::RUN_JSON, record.text());
    if let Err(e) = tx.write_with(|dir| figures::generic_wrc(dir, job.profile, &d)) {
        eprintln!("warning: {e}");
    }
    tx.commit(staged)?;
    Ok(GenericRun {
        n_pores: net.n_pores(),
        n_throats: net.n_throats(),
        drainage: d,
        read_s,
        drainage_s,
        warnings,
    })
}
