//! The jobs a user runs, each a straight sequence of stages with per-stage timings:
//! read the packing → triangulate and build the network → write the results directory.
//!
//! Nothing here computes geometry or physics; it calls the stage modules in order and records
//! what they did in `run.json`.

use crate::network::{build_network, stage_network, NetworkError, PoreNetwork, ReservoirFaces};
use crate::output::{command_line, utc_now, Staged};
use crate::packing::{read_packing, Packing, PackingError, PackingWarning};
use crate::profile::{NetworkOptions, Profile};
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
