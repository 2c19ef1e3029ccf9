//! `twophase pack`: parameters checked, the packing generated, then the packing file and its
//! `run.json` written — only after the work, each whole, `run.json` last.

use super::record::Record;
use super::JobError;
use crate::check::ParamError;
use crate::output::contract::RUN_JSON;
use crate::output::write_atomic;
use crate::pack::{generate_packing_with, GenerateError, GenerateParams, GenerationReport};
use crate::packing::{write_packing, Packing};
use std::path::{Path, PathBuf};

/// What a pack job produced.
pub struct PackRun {
    pub packing: Packing,
    pub report: GenerationReport,
    /// The porosity target and what was reached, when it was missed (the packing is written
    /// anyway).
    pub missed: Option<(f64, f64)>,
    /// Where the run.json went.
    pub report_path: PathBuf,
}

/// The run.json beside `out` unless `report` names one.
pub fn report_path(out: &Path, report: Option<&Path>) -> PathBuf {
    report.map(Path::to_path_buf).unwrap_or_else(|| {
        out.parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from(RUN_JSON), |d| d.join(RUN_JSON))
    })
}

/// Refuses, before any work, an output that would overwrite what another run wrote: `out` a
/// directory, or a `run.json` there that is not a pack's.
fn check_outputs(out: &Path, report: &Path) -> Result<(), JobError> {
    if out.is_dir() {
        return Err(JobError::Input {
            what: out.display().to_string(),
            why: "is a directory; --out names the packing file to write".into(),
        });
    }
    // a path under a file can never be written: say so before the compaction, not after
    let blocked = out
        .ancestors()
        .skip(1)
        .find(|a| a.exists())
        .is_some_and(|a| !a.is_dir());
    if blocked {
        return Err(JobError::Write(crate::output::WriteError::Io {
            path: out.to_path_buf(),
            source: std::io::Error::from_raw_os_error(20), // ENOTDIR
        }));
    }
    if report.exists() {
        let stage = std::fs::read_to_string(report)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v.get("stage").and_then(|s| s.as_str()).map(str::to_owned));
        if stage.as_deref() != Some("pack") {
            return Err(JobError::Input {
                what: report.display().to_string(),
                why: "belongs to another run (it is not a pack's run.json): not overwritten; \
                      write the packing elsewhere or name the report with --report"
                    .into(),
            });
        }
    }
    Ok(())
}

/// Generates the packing of `params` into `out` (Yade text format) with its run.json, telling
/// `progress` a line per stage. A packing that misses its porosity target is an error and
/// nothing is written, unless `partial`: then the packing and its run.json
/// (`target_reached: false`) are written and [`PackRun::missed`] says by how much.
pub fn pack_job(
    params: &GenerateParams,
    out: &Path,
    report: Option<&Path>,
    partial: bool,
    progress: &mut dyn FnMut(&str),
) -> Result<PackRun, JobError> {
    params.check("").map_err(JobError::Param)?;
    params.psd.validate().map_err(|e| JobError::Input {
        what: "--psd".into(),
        why: e.to_string(),
    })?;
    let report_path = report_path(out, report);
    check_outputs(out, &report_path)?;
    let (packing, report, missed) = match generate_packing_with(params, progress) {
        Ok((packing, report)) => (packing, report, None),
        Err(GenerateError::PorosityUnreachable {
            target,
            achieved,
            result,
            ..
        }) if partial => {
            let (packing, report) = *result;
            (packing, report, Some((target, achieved)))
        }
        Err(e) => return Err(JobError::Pack(e)),
    };
    let header = format!(
        "twophase {} pack: n={} seed={} porosity={:.6} mean_stress={:.6e}",
        env!("CARGO_PKG_VERSION"),
        report.n,
        report.seed,
        report.porosity,
        report.mean_stress
    );
    write_packing(out, &packing, &header).map_err(|source| {
        JobError::Write(crate::output::WriteError::Io {
            path: out.to_path_buf(),
            source,
        })
    })?;
    let record = Record::new()
        .set("stage", "pack")
        .set("packing", out.display().to_string())
        .set("porosity", report.porosity)
        .set("target_reached", missed.is_none())
        .set("mean_stress", report.mean_stress)
        .set("unbalanced_force", report.unbalanced_force)
        .set("iterations", report.iterations)
        .set("seconds", report.seconds)
        .set("psd", &report.psd)
        .set("report", &report)
        .set("params", params);
    write_atomic(&report_path, record.text().as_bytes()).map_err(|source| {
        JobError::Write(crate::output::WriteError::Io {
            path: report_path.clone(),
            source,
        })
    })?;
    Ok(PackRun {
        packing,
        report,
        missed,
        report_path,
    })
}

impl From<ParamError> for JobError {
    fn from(e: ParamError) -> JobError {
        JobError::Param(e)
    }
}
