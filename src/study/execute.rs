//! Running a study's settings: each one an ordinary `twophase` process, `--jobs` at a time,
//! with a progress bar; a finished run (its directory has `run.json`) is not run again, a
//! failed one is recorded and the others go on.

use super::plan::{shell_line, RunSpec, StudyPlan};
use super::StudyError;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::Instant;

/// How one run went (`logs/NAME.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunLog {
    pub ok: bool,
    /// Wall-clock time of the run's processes (pack and run), seconds.
    pub wall_s: f64,
    /// The last line the failing process printed.
    pub error: Option<String>,
    /// Not run this time: finished before.
    pub resumed: bool,
}

pub(crate) fn log_path(dir: &Path, run: &RunSpec) -> PathBuf {
    dir.join("logs").join(format!("{}.json", run.name))
}

/// A run is finished when its results directory holds `run.json` (written last).
pub(crate) fn finished(dir: &Path, run: &RunSpec) -> bool {
    StudyPlan::run_dir(dir, run).join("run.json").is_file()
}

fn run_one(plan: &StudyPlan, dir: &Path, run: &RunSpec, exe: &str) -> RunLog {
    let start = Instant::now();
    let log_file = dir.join("logs").join(format!("{}.log", run.name));
    let mut text = String::new();
    for cmd in plan.commands(dir, run, exe) {
        // a packing already made (its run.json is a pack's) is not made again
        if cmd[1] == "pack" {
            if let Some(file) = StudyPlan::pack_file(dir, run) {
                if file.is_file() && file.with_file_name("run.json").is_file() {
                    continue;
                }
            }
        }
        text.push_str(&format!("$ {}\n", shell_line(&cmd)));
        let out = Command::new(&cmd[0])
            .args(&cmd[1..])
            .stdin(Stdio::null())
            .output();
        match out {
            Ok(o) => {
                text.push_str(&String::from_utf8_lossy(&o.stdout));
                text.push_str(&String::from_utf8_lossy(&o.stderr));
                if !o.status.success() {
                    let _ = std::fs::write(&log_file, &text);
                    let err = String::from_utf8_lossy(&o.stderr);
                    let last = err
                        .lines()
                        .rev()
                        .find(|l| !l.trim().is_empty())
                        .unwrap_or("no message")
                        .to_string();
                    return RunLog {
                        ok: false,
                        wall_s: start.elapsed().as_secs_f64(),
                        error: Some(format!("{} ({}): {last}", cmd[1], o.status)),
                        resumed: false,
                    };
                }
            }
            Err(e) => {
                return RunLog {
                    ok: false,
                    wall_s: start.elapsed().as_secs_f64(),
                    error: Some(format!("cannot start {}: {e}", cmd[0])),
                    resumed: false,
                }
            }
        }
    }
    let _ = std::fs::write(&log_file, &text);
    RunLog {
        ok: true,
        wall_s: start.elapsed().as_secs_f64(),
        error: None,
        resumed: false,
    }
}

/// Runs every unfinished run of `plan` into `dir`, `jobs` at a time, with `exe` as the
/// twophase binary. Returns each run's log, in plan order.
pub fn execute(
    plan: &StudyPlan,
    dir: &Path,
    jobs: usize,
    exe: &str,
) -> Result<Vec<RunLog>, StudyError> {
    let logs_dir = dir.join("logs");
    std::fs::create_dir_all(&logs_dir).map_err(|source| StudyError::Io {
        path: logs_dir.clone(),
        source,
    })?;
    let bar = indicatif::ProgressBar::new(plan.runs.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "study [{bar:30}] {pos}/{len} runs, {elapsed} (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let queue: Mutex<VecDeque<usize>> = Mutex::new((0..plan.runs.len()).collect());
    let results: Mutex<Vec<Option<RunLog>>> = Mutex::new(vec![None; plan.runs.len()]);
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| loop {
                let Some(i) = queue.lock().unwrap_or_else(|e| e.into_inner()).pop_front() else {
                    break;
                };
                let run = &plan.runs[i];
                let log = if run.same_as.is_some() {
                    // shares another run's directory: nothing of its own to run
                    RunLog {
                        ok: true,
                        wall_s: 0.0,
                        error: None,
                        resumed: true,
                    }
                } else if finished(dir, run) {
                    let mut old: RunLog = std::fs::read_to_string(log_path(dir, run))
                        .ok()
                        .and_then(|t| serde_json::from_str(&t).ok())
                        .unwrap_or(RunLog {
                            ok: true,
                            wall_s: f64::NAN,
                            error: None,
                            resumed: true,
                        });
                    old.resumed = true;
                    old
                } else {
                    bar.set_message(run.name.clone());
                    let log = run_one(plan, dir, run, exe);
                    let _ = std::fs::write(
                        log_path(dir, run),
                        serde_json::to_string_pretty(&log).expect("logs serialise"),
                    );
                    log
                };
                if let Some(e) = &log.error {
                    bar.println(format!("{}: failed: {e}", run.name));
                }
                results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(log);
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    Ok(results
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|l| l.expect("every run was taken"))
        .collect())
}

/// The plan as shell commands, one run per line (a pack run's two commands joined by `&&`),
/// for GNU parallel or a job array.
pub fn plan_lines(plan: &StudyPlan, dir: &Path, exe: &str) -> String {
    let mut out = String::new();
    for run in plan.runs.iter().filter(|r| r.same_as.is_none()) {
        let cmds: Vec<String> = plan
            .commands(dir, run, exe)
            .iter()
            .map(|c| shell_line(c))
            .collect();
        out.push_str(&cmds.join(" && "));
        out.push('\n');
    }
    out
}
