//! Collecting a study: for every finished run and profile, its cost (from its run.json) and
//! its error against the reference run — the metrics of `twophase compare` (with
//! `--resample`, so runs of different schedules are compared at the run's own pressures) —
//! then `study.csv`, `study.md` and the Pareto figure.

use super::execute::{finished, log_path, RunLog};
use super::plan::{RunSpec, StudyPlan};
use super::StudyError;
use crate::compare::{compare_dirs_with, Agreement, Options};
use crate::output::plot::{draw_scatter, Scatter, Series};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How a metric is read from a comparison.
#[derive(Clone, Copy)]
enum Read {
    /// The row's max.
    Max,
    /// The share of matched entries that differ.
    ShareDiffering,
}

/// A metric: its column name, the compare section and row it comes from, and what it means.
pub(crate) struct Metric {
    pub name: &'static str,
    section: &'static str,
    row: &'static str,
    read: Read,
    pub what: &'static str,
}

/// Every metric of a study, in column order.
pub(crate) const METRICS: [Metric; 11] = [
    Metric {
        name: "wrc_sw_abs",
        section: "wrc.csv",
        row: "sw",
        read: Read::Max,
        what: "max |Δsw| over the run's steps (the reference interpolated at the run's pc)",
    },
    Metric {
        name: "final_sw_abs",
        section: "wrc.csv",
        row: "final sw",
        read: Read::Max,
        what: "|Δsw| at the last step (the residual saturation)",
    },
    Metric {
        name: "drained_step_differ",
        section: "pore_states.csv",
        row: "drained_step",
        read: Read::ShareDiffering,
        what: "share of pores drained at another step than in the reference",
    },
    Metric {
        name: "entry_radius_rel",
        section: "throats.csv",
        row: "entry_radius",
        read: Read::Max,
        what: "max relative change of a throat's entry radius",
    },
    Metric {
        name: "body_radius_rel",
        section: "pores.csv",
        row: "body_radius",
        read: Read::Max,
        what: "max relative change of a pore's body radius",
    },
    Metric {
        name: "void_volume_rel",
        section: "pores.csv",
        row: "void_volume",
        read: Read::Max,
        what: "max relative change of a pore's void volume",
    },
    Metric {
        name: "peak_strain_rel",
        section: "wrc.csv: strain_yy",
        row: "peak strain",
        read: Read::Max,
        what: "relative change of the peak ε_yy",
    },
    Metric {
        name: "peak_pc_norm_abs",
        section: "wrc.csv: strain_yy",
        row: "pc_norm at peak",
        read: Read::Max,
        what: "|Δpc̄| at the peak of ε_yy",
    },
    Metric {
        name: "final_strain_rel",
        section: "wrc.csv: strain_yy",
        row: "final strain",
        read: Read::Max,
        what: "relative change of the final ε_yy",
    },
    Metric {
        name: "strain_l2",
        section: "wrc.csv: strain_yy",
        row: "L2 distance",
        read: Read::Max,
        what: "L2 distance of the strain curves (the reference interpolated at the run's pc)",
    },
    Metric {
        name: "forces_rel",
        section: "forces.csv",
        row: "|ΔF| / max |F| of step",
        read: Read::Max,
        what: "max |ΔF| / max |F| of the step (same schedules only)",
    },
];

/// One row of `study.csv`: a run, for one profile.
#[derive(Clone, Debug)]
pub struct StudyRow {
    pub run: RunSpec,
    /// The profile (the scene's subdirectory), when the scene runs several.
    pub profile: Option<String>,
    /// `ok`, `failed: …`, `not run`.
    pub status: String,
    /// Wall-clock seconds of this profile's run (read + profile), from its run.json.
    pub wall_s: Option<f64>,
    pub final_sw: Option<f64>,
    pub dem_iterations: Option<u64>,
    pub metrics: BTreeMap<&'static str, f64>,
}

fn read_json(path: &Path) -> Option<Value> {
    // (a run that shares another's directory reads that one's run.json: `run_dir` says where)
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// The profile subdirectories of a finished run (`None`: the run directory itself).
fn profiles(run_dir: &Path) -> Vec<Option<String>> {
    match read_json(&run_dir.join("run.json"))
        .and_then(|v| v.get("profiles").and_then(|p| p.as_array()).cloned())
    {
        Some(list) => list
            .iter()
            .filter_map(|p| p.get("profile").and_then(|s| s.as_str()).map(str::to_owned))
            .map(Some)
            .collect(),
        None => vec![None],
    }
}

fn metric(agreement: &Agreement, m: &Metric) -> Option<f64> {
    let section = agreement.sections.iter().find(|s| s.title == m.section)?;
    let row = section.rows.iter().find(|r| r.quantity == m.row)?;
    match m.read {
        Read::Max => row.max,
        Read::ShareDiffering => {
            (row.matched > 0).then(|| row.differ.unwrap_or(0) as f64 / row.matched as f64)
        }
    }
}

/// Every run's rows, in plan order.
pub fn collect(plan: &StudyPlan, dir: &Path) -> Result<Vec<StudyRow>, StudyError> {
    let reference = plan
        .runs
        .iter()
        .find(|r| r.reference)
        .expect("a plan has a reference run");
    let ref_dir = StudyPlan::run_dir(dir, reference);
    let ref_ok = finished(dir, reference);
    let options = Options {
        resample: true,
        same_files: false,
    };
    let mut rows = Vec::new();
    for run in &plan.runs {
        let run_dir = StudyPlan::run_dir(dir, run);
        let owner = match &run.same_as {
            Some(name) => plan.runs.iter().find(|r| &r.name == name).unwrap_or(run),
            None => run,
        };
        let log: Option<RunLog> =
            read_json(&log_path(dir, owner)).and_then(|v| serde_json::from_value(v).ok());
        if !finished(dir, run) {
            let status = match log.and_then(|l| l.error) {
                Some(e) => format!("failed: {e}"),
                None => "not run".into(),
            };
            rows.push(StudyRow {
                run: run.clone(),
                profile: None,
                status,
                wall_s: None,
                final_sw: None,
                dem_iterations: None,
                metrics: BTreeMap::new(),
            });
            continue;
        }
        for profile in profiles(&run_dir) {
            let sub = |d: &Path| match &profile {
                Some(p) => d.join(p),
                None => d.to_path_buf(),
            };
            let record = read_json(&sub(&run_dir).join("run.json")).unwrap_or(Value::Null);
            let t = &record["timings"];
            let wall_s = t["profile_s"]
                .as_f64()
                .map(|p| p + t["read_s"].as_f64().unwrap_or(0.0));
            let mut metrics = BTreeMap::new();
            let mut status = "ok".to_string();
            if ref_ok && !run.reference {
                match compare_dirs_with(&sub(&run_dir), &sub(&ref_dir), None, &options) {
                    Ok(a) => {
                        for m in &METRICS {
                            if let Some(v) = metric(&a, m) {
                                metrics.insert(m.name, v);
                            }
                        }
                    }
                    Err(e) => status = format!("not compared: {e}"),
                }
            } else if run.reference {
                for m in &METRICS {
                    metrics.insert(m.name, 0.0);
                }
            } else {
                status = "ok (no reference to compare with)".into();
            }
            rows.push(StudyRow {
                run: run.clone(),
                profile: profile.clone(),
                status,
                wall_s,
                final_sw: record["final"]["sw"].as_f64(),
                dem_iterations: record["deformation"]["summary"]["iterations"].as_u64(),
                metrics,
            });
        }
    }
    Ok(rows)
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:?}"))
}

/// `study.csv`: one row per run and profile.
pub fn study_csv(rows: &[StudyRow]) -> String {
    let mut s = String::from("knob,value,profile,reference,status,wall_s,final_sw,dem_iterations");
    for m in &METRICS {
        s.push(',');
        s.push_str(m.name);
    }
    s.push('\n');
    let field = |t: &str| {
        if t.contains([',', '"', '\n']) {
            format!("\"{}\"", t.replace('"', "\"\""))
        } else {
            t.to_string()
        }
    };
    for r in rows {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{}",
            field(&r.run.knob),
            field(&r.run.value),
            r.profile.as_deref().unwrap_or(""),
            r.run.reference,
            field(&r.status),
            opt(r.wall_s),
            opt(r.final_sw),
            r.dem_iterations.map_or(String::new(), |i| i.to_string())
        );
        for m in &METRICS {
            s.push(',');
            s.push_str(&opt(r.metrics.get(m.name).copied()));
        }
        s.push('\n');
    }
    s
}

fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&v.abs()) {
        format!("{v:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// The metrics any row of `rows` has.
fn present(rows: &[&StudyRow]) -> Vec<&'static Metric> {
    METRICS
        .iter()
        .filter(|m| {
            rows.iter()
                .any(|r| r.metrics.get(m.name).is_some_and(|v| *v != 0.0))
        })
        .collect()
}

/// The thresholds of the "fastest within" table.
const WITHIN: [f64; 5] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

/// `study.md`: what ran, one table per knob and profile, and for each metric the fastest
/// setting within 1e-2 … 1e-6 of the reference.
pub fn study_md(plan: &StudyPlan, rows: &[StudyRow], about: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# twophase study\n");
    let _ = writeln!(s, "{about}\n");
    let _ = writeln!(
        s,
        "Scene `{}`; every run: `--set {}`.\n",
        plan.scene.display(),
        plan.common.join(" --set ")
    );
    let reference = if plan.reference.is_empty() {
        "the scene's own values".to_string()
    } else {
        plan.reference
            .iter()
            .map(|(k, v)| format!("`{k} = {v}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(s, "Reference: {reference}. Errors are `twophase compare --resample RUN REFERENCE`: the reference interpolated at the run's pressures.\n");
    let mut profiles: Vec<Option<String>> = Vec::new();
    for r in rows {
        if !profiles.contains(&r.profile) {
            profiles.push(r.profile.clone());
        }
    }
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows {
        if !knobs.contains(&r.run.knob.as_str()) {
            knobs.push(&r.run.knob);
        }
    }
    for profile in &profiles {
        let of_profile: Vec<&StudyRow> = rows.iter().filter(|r| &r.profile == profile).collect();
        let metrics = present(&of_profile);
        if let Some(p) = profile {
            let _ = writeln!(s, "## `{p}` profile\n");
        }
        for knob in &knobs {
            let kr: Vec<&&StudyRow> = of_profile.iter().filter(|r| r.run.knob == *knob).collect();
            if kr.is_empty() {
                continue;
            }
            let _ = writeln!(s, "### `{knob}`\n");
            let _ = write!(s, "| value | wall s | final sw | DEM iterations |");
            for m in &metrics {
                let _ = write!(s, " {} |", m.name);
            }
            let _ = write!(s, "\n|---|--:|--:|--:|");
            for _ in &metrics {
                s.push_str("--:|");
            }
            s.push('\n');
            for r in &kr {
                let mark = if r.run.reference { " (reference)" } else { "" };
                let _ = write!(
                    s,
                    "| `{}`{mark} | {} | {} | {} |",
                    r.run.value,
                    r.wall_s.map_or("—".into(), |w| format!("{w:.2}")),
                    r.final_sw.map_or("—".into(), |v| format!("{v:.4}")),
                    r.dem_iterations.map_or("—".into(), |i| i.to_string()),
                );
                for m in &metrics {
                    let _ = write!(
                        s,
                        " {} |",
                        r.metrics.get(m.name).map_or("—".into(), |v| short(*v))
                    );
                }
                if !r.status.starts_with("ok") {
                    let _ = write!(s, " {} |", r.status.replace('|', "/"));
                }
                s.push('\n');
            }
            s.push('\n');
        }
        if !metrics.is_empty() {
            let _ = writeln!(
                s,
                "### The fastest setting within a tolerance of the reference\n"
            );
            let _ = write!(s, "| metric |");
            for w in WITHIN {
                let _ = write!(s, " ≤ {w:e} |");
            }
            let _ = write!(s, "\n|---|");
            for _ in WITHIN {
                s.push_str("---|");
            }
            s.push('\n');
            for m in &metrics {
                let _ = write!(s, "| {} |", m.name);
                for w in WITHIN {
                    let best = of_profile
                        .iter()
                        .filter(|r| r.metrics.get(m.name).is_some_and(|v| *v <= w))
                        .filter_map(|r| r.wall_s.map(|t| (t, r)))
                        .min_by(|a, b| a.0.total_cmp(&b.0));
                    let _ = match best {
                        Some((t, r)) => write!(s, " `{}={}` {t:.2} s |", r.run.knob, r.run.value),
                        None => write!(s, " — |"),
                    };
                }
                s.push('\n');
            }
            s.push('\n');
            for m in &metrics {
                let _ = writeln!(s, "- `{}`: {}", m.name, m.what);
            }
            s.push('\n');
        }
    }
    s
}

/// `pareto.png`/`.svg`: error against wall time, log-log, one panel per metric, one series
/// per knob (and profile), each point labelled with its value.
pub fn pareto(dir: &Path, rows: &[StudyRow]) -> Result<Option<[PathBuf; 2]>, StudyError> {
    let all: Vec<&StudyRow> = rows.iter().collect();
    let metrics = present(&all);
    if metrics.is_empty() {
        return Ok(None);
    }
    let mut panels_series: Vec<Vec<Series>> = Vec::new();
    for m in &metrics {
        let mut by: BTreeMap<String, Vec<(f64, f64, String)>> = BTreeMap::new();
        for r in rows {
            let (Some(t), Some(e)) = (r.wall_s, r.metrics.get(m.name)) else {
                continue;
            };
            let label = match &r.profile {
                Some(p) => format!("{} ({p})", r.run.knob),
                None => r.run.knob.clone(),
            };
            by.entry(label)
                .or_default()
                .push((t, *e, r.run.value.clone()));
        }
        panels_series.push(
            by.into_iter()
                .map(|(label, points)| Series { label, points })
                .collect(),
        );
    }
    let panels: Vec<Scatter> = metrics
        .iter()
        .zip(&panels_series)
        .map(|(m, series)| Scatter {
            title: m.name,
            x_label: "wall time per run (s)",
            y_label: "error against the reference",
            series,
        })
        .collect();
    draw_scatter(&dir.join("pareto"), &panels)
        .map(Some)
        .map_err(|e| StudyError::Figure(e.to_string()))
}

/// The REV summary of `pack.n` × `pack.seed` studies: per N, the final sw's mean and spread
/// over the seeds, and the largest spread of sw over the WRC (each run read at the reference
/// run's pc̄, its last step at or below).
pub fn rev_md(plan: &StudyPlan, dir: &Path, rows: &[StudyRow]) -> Option<String> {
    if !plan.knobs.iter().any(|k| k.key == "pack.n") {
        return None;
    }
    let curve = |run: &RunSpec, profile: &Option<String>| -> Option<Vec<(f64, f64)>> {
        let mut d = StudyPlan::run_dir(dir, run);
        if let Some(p) = profile {
            d = d.join(p);
        }
        let mut r = csv::Reader::from_path(d.join("wrc.csv")).ok()?;
        let h = r.headers().ok()?.clone();
        let (i_pc, i_sw) = (
            h.iter().position(|c| c == "pc_norm")?,
            h.iter().position(|c| c == "sw")?,
        );
        let mut v = Vec::new();
        for rec in r.records() {
            let rec = rec.ok()?;
            v.push((rec[i_pc].parse().ok()?, rec[i_sw].parse().ok()?));
        }
        Some(v)
    };
    let at = |c: &[(f64, f64)], x: f64| -> f64 {
        let k = c.partition_point(|p| p.0 <= x * (1.0 + 1e-12));
        if k == 0 {
            1.0
        } else {
            c[k - 1].1
        }
    };
    let n_of = |r: &RunSpec| -> Option<u64> {
        let args = r.pack.as_ref()?;
        let i = args.iter().position(|a| a == "--n")?;
        args.get(i + 1)?.parse().ok()
    };
    let mut s = String::from("## Sample size (REV)\n\n");
    let mut profiles: Vec<Option<String>> = Vec::new();
    for r in rows {
        if !profiles.contains(&r.profile) {
            profiles.push(r.profile.clone());
        }
    }
    for profile in &profiles {
        let reference = plan.runs.iter().find(|r| r.reference)?;
        let grid: Vec<f64> = curve(reference, profile)?.iter().map(|p| p.0).collect();
        let mut by_n: BTreeMap<u64, Vec<Vec<f64>>> = BTreeMap::new();
        for r in rows
            .iter()
            .filter(|r| &r.profile == profile && r.status.starts_with("ok"))
        {
            let (Some(n), Some(c)) = (n_of(&r.run), curve(&r.run, profile)) else {
                continue;
            };
            by_n.entry(n)
                .or_default()
                .push(grid.iter().map(|&x| at(&c, x)).collect());
        }
        let mean = |v: &[Vec<f64>], k: usize| v.iter().map(|c| c[k]).sum::<f64>() / v.len() as f64;
        let std = |v: &[Vec<f64>], k: usize| {
            let m = mean(v, k);
            (v.iter().map(|c| (c[k] - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
        };
        let largest = by_n.keys().last().copied()?;
        if let Some(p) = profile {
            let _ = writeln!(s, "### `{p}` profile\n");
        }
        let _ = writeln!(s, "| N | seeds | final sw, mean | final sw, spread (σ) | largest σ of sw over the WRC | largest \\|mean sw − mean sw at N = {largest}\\| |\n|--:|--:|--:|--:|--:|--:|");
        let last = grid.len().checked_sub(1)?;
        for (n, curves) in &by_n {
            let worst_std = (0..grid.len()).map(|k| std(curves, k)).fold(0.0, f64::max);
            let worst_bias = (0..grid.len())
                .map(|k| (mean(curves, k) - mean(&by_n[&largest], k)).abs())
                .fold(0.0, f64::max);
            let _ = writeln!(
                s,
                "| {n} | {} | {:.4} | {:.4} | {:.4} | {:.4} |",
                curves.len(),
                mean(curves, last),
                std(curves, last),
                worst_std,
                worst_bias
            );
        }
        s.push('\n');
    }
    Some(s)
}
