//! `run.json`, the provenance record of every job, built in one place: what ran (program,
//! versions, command, date), with which settings, what it counted, how long each stage took.
//! Keys are written in sorted order.

use super::{Plan, ProfileRun};
use crate::drainage::{Drainage, Rules};
use crate::network::{NetworkChecks, NetworkTimings, PoreNetwork};
use crate::output::{command_line, utc_now};
use crate::packing::PackingWarning;
use crate::walls::WALL_NAMES;
use serde::Serialize;
use serde_json::{json, Map, Value};

/// A `run.json` being built.
pub(crate) struct Record(Map<String, Value>);

impl Record {
    /// The fields every record has: program, version, command line, date.
    pub fn new() -> Record {
        Record(Map::new())
            .set("program", "twophase")
            .set("version", env!("CARGO_PKG_VERSION"))
            .set("command", command_line())
            .set("date", utc_now())
    }

    /// Sets `key` (replacing it).
    pub fn set(mut self, key: &str, value: impl Serialize) -> Record {
        let v = serde_json::to_value(value).expect("run.json values serialise");
        self.0.insert(key.to_string(), v);
        self
    }

    /// The CGAL version the triangulation was built with.
    pub fn cgal(self) -> Record {
        self.set("cgal_version", crate::triangulation::cgal_version())
    }

    /// The network's reservoir faces and counts.
    pub fn network(self, net: &PoreNetwork) -> Record {
        self.set(
            "reservoirs",
            json!({
                "W": WALL_NAMES[net.reservoir_faces.wetting],
                "NW": WALL_NAMES[net.reservoir_faces.non_wetting],
            }),
        )
        .set(
            "counts",
            json!({
                "spheres": net.n_spheres,
                "pores": net.n_pores(),
                "throats": net.n_throats(),
                "pores_by_walls": &net.pores_by_walls()[..4],
                "hidden": net.hidden.len(),
                "hidden_ids": net.hidden,
            }),
        )
    }

    /// Adds `key` to the `counts` object.
    pub fn count(mut self, key: &str, value: impl Serialize) -> Record {
        let v = serde_json::to_value(value).expect("counts serialise");
        if let Some(Value::Object(m)) = self.0.get_mut("counts") {
            m.insert(key.to_string(), v);
        } else {
            let mut m = Map::new();
            m.insert(key.to_string(), v);
            self.0.insert("counts".into(), Value::Object(m));
        }
        self
    }

    pub fn rules(self, rules: &Rules) -> Record {
        self.set(
            "rules",
            json!({"criterion": format!("{:?}", rules.criterion), "trapping": rules.trapping,
                   "w_reservoir_passable": rules.w_reservoir_passable}),
        )
    }

    /// The packing's warnings and the network's checks (counts in `checks`, one line per kind
    /// found in `warnings`).
    pub fn warnings(self, warnings: &[PackingWarning], checks: Option<&NetworkChecks>) -> Record {
        let mut lines: Vec<String> = warnings.iter().map(|w| w.to_string()).collect();
        if let Some(c) = checks {
            lines.extend(c.warnings());
        }
        let record = self.set("warnings", lines);
        match checks {
            Some(c) => record.set("checks", c),
            None => record,
        }
    }

    /// The last step of the drainage (`null` without steps).
    pub fn final_state(self, d: &Drainage) -> Record {
        let last = d.result.wrc.last();
        self.set(
            "final",
            last.map(|r| {
                json!({"pc": r.pc, "pc_norm": r.pc_norm, "sw": r.sw,
                "sw_with_walls": r.sw_with_walls, "n_drained": r.n_drained,
                "n_trapped": r.n_trapped})
            }),
        )
        .count("steps", d.result.wrc.len())
        .count("events", d.events.as_ref().map(|e| e.events.len()))
        .count("levels", d.events.as_ref().map(|e| e.n_levels))
        .count(
            "multi_event_levels",
            d.events.as_ref().map(|e| e.n_multi_event_levels),
        )
    }

    pub fn timings(self, t: Timings) -> Record {
        self.set("timings", Value::Object(t.0))
    }

    /// The pretty-printed JSON.
    pub fn text(&self) -> String {
        serde_json::to_string_pretty(&self.0).expect("run.json serialises")
    }
}

/// The `timings` object: wall-clock seconds by stage.
#[derive(Default)]
pub(crate) struct Timings(Map<String, Value>);

impl Timings {
    pub fn with(mut self, key: &str, seconds: impl Into<Option<f64>>) -> Timings {
        self.0.insert(key.to_string(), json!(seconds.into()));
        self
    }
}

/// The network stages' timings.
pub(crate) fn network_timings(t: &NetworkTimings) -> Timings {
    Timings::default()
        .with("triangulation_s", t.triangulation_s)
        .with("triangulation_cgal_s", t.triangulation_cgal_s)
        .with("triangulation_copy_s", t.triangulation_copy_s)
        .with("volumes_s", t.volumes_s)
        .with("body_radius_s", t.body_radius_s)
        .with("throats_s", t.throats_s)
}

/// The `run.json` of one profile of a scene.
/// `render_s`: the time its tables and VTK file took to render (before they are written).
pub(crate) fn profile_run(plan: &Plan, run: &ProfileRun, render_s: f64) -> Record {
    let scene = plan.scene;
    let method = plan.method(run.profile);
    let mut record = Record::new()
        .cgal()
        .set("profile", run.profile.name())
        .set("options", run.options)
        .rules(&method.rules)
        .set("body_criterion", scene.body_criterion)
        .set(
            "scene_file",
            plan.scene_file.map(|p| p.display().to_string()),
        )
        .set("scene", scene)
        .set("overrides", &scene.overrides)
        .set("packing", scene.packing.display().to_string())
        .set("surface_tension", scene.surface_tension)
        .set(
            "normalisation",
            json!({"length": plan.norm.length, "length_is": plan.length_is,
                   "pc_norm": "pc·length/γ"}),
        )
        .set("schedule", &plan.schedule_json)
        .network(&run.network)
        .final_state(&run.drainage)
        .warnings(&plan.warnings, Some(&run.checks))
        .timings(
            network_timings(&run.network.timings)
                .with("read_s", plan.read_s)
                .with("drainage_s", run.drainage_s)
                .with("render_s", render_s)
                .with("forces_precompute_s", run.forces_s.map(|t| t.0))
                .with("forces_evaluate_s", run.forces_s.map(|t| t.1))
                .with("profile_s", run.profile_s),
        )
        .set(
            "forces",
            run.forces.as_ref().map(|frames| {
                json!({
                    "steps": frames.iter().map(|(k, _)| *k).collect::<Vec<_>>(),
                    "gauge": scene.forces.gauge.name(),
                })
            }),
        );
    let skipped = super::stage::skipped_large_outputs(plan, &[run]);
    if !skipped.is_empty() {
        record = record.set(
            "skipped_outputs",
            json!({"files": skipped, "why": format!(
                "more than {} pores; [output] large_outputs = true writes them (pores.vtu)",
                crate::output::vtk::LARGE_NETWORK_PORES)}),
        );
    }
    if let Some(c) = &run.coupled {
        record = record.set(
            "deformation",
            json!({
                "protocol": "docs/coupled-protocol.md",
                "params": scene.deformation,
                "strain_reference": c.strain_reference,
                "stress_reference": c.stress_reference,
                "stabilisation_iterations": c.stabilisation_iterations,
                "timings": c.timings,
                "summary": strain_summary(c, &run.drainage),
                "equilibrium": equilibrium_summary(c),
            }),
        );
    } else {
        record = record.set("deformation", Value::Null);
    }
    record
}

/// The top-level `run.json` of a scene run with several profiles: what ran where (each
/// profile's own record is in its directory).
pub(crate) fn scene_index(plan: &Plan, runs: &[ProfileRun]) -> Record {
    Record::new()
        .set(
            "scene_file",
            plan.scene_file.map(|p| p.display().to_string()),
        )
        .set("packing", plan.scene.packing.display().to_string())
        .set("overrides", &plan.scene.overrides)
        .set(
            "profiles",
            runs.iter()
                .map(|r| json!({"profile": r.profile.name(), "dir": plan.prefix(r.profile)}))
                .collect::<Vec<_>>(),
        )
}

/// The strain curve's key figures: the peak (largest |ε|) and where, the final strain, the DEM
/// iterations and the rebuilds.
pub(crate) fn strain_summary(c: &crate::coupling::CoupledOutcome, d: &Drainage) -> Value {
    let steps = &c.steps;
    let peak = steps
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.strain_yy.abs().total_cmp(&b.1.strain_yy.abs()));
    json!({
        "peak_strain_yy": peak.map(|(_, c)| c.strain_yy),
        "peak_step": peak.map(|(k, _)| k),
        "peak_pc_norm": peak.and_then(|(k, _)| d.result.wrc.get(k)).map(|w| w.pc_norm),
        "final_strain_yy": steps.last().map(|c| c.strain_yy),
        "iterations": steps.iter().map(|c| c.iterations).sum::<u64>(),
        "rebuilds": steps.iter().filter(|c| c.rebuilt).count(),
    })
}

/// How the coupled run's equilibria were judged and what they cost: the criteria (modes
/// resolved), the iterations of each stage, the steps that stopped at their first check, and
/// how far from rest the steps stopped (the strain's motion over the last half of each step,
/// absolute and relative to the peak |ε|), with the per-step figures.
pub(crate) fn equilibrium_summary(c: &crate::coupling::CoupledOutcome) -> Value {
    let steps = &c.steps;
    let peak = steps.iter().map(|s| s.strain_yy.abs()).fold(0.0, f64::max);
    let motion = steps
        .iter()
        .map(|s| s.equilibrium.strain_motion)
        .fold(0.0, f64::max);
    let per_step = |f: &dyn Fn(&crate::coupling::CoupledStep) -> Value| -> Vec<Value> {
        steps.iter().map(f).collect()
    };
    json!({
        "stabilisation": {
            "criterion": c.stabilisation_criterion,
            "iterations": c.stabilisation.iterations,
            "unbalanced": c.stabilisation.unbalanced,
            "stress_error": c.stabilisation.stress_error,
        },
        "settle_iterations": c.settle_iterations,
        "steps": {
            "criterion": c.step_criterion,
            "iterations": steps.iter().map(|s| s.iterations).sum::<u64>(),
            "first_check_steps": steps.iter().filter(|s| s.equilibrium.first_check).count(),
            "largest_strain_motion": motion,
            "largest_strain_motion_of_peak": if peak > 0.0 { motion / peak } else { 0.0 },
            "largest_stress_error": steps.iter().map(|s| s.equilibrium.stress_error).fold(0.0, f64::max),
        },
        "per_step": {
            "iterations": per_step(&|s| json!(s.iterations)),
            "first_check": per_step(&|s| json!(s.equilibrium.first_check)),
            "settle_iterations": per_step(&|s| json!(s.equilibrium.settle_iterations)),
            "half_response_iterations": per_step(&|s| json!(s.equilibrium.half_response_iterations)),
            "strain_motion": per_step(&|s| json!(s.equilibrium.strain_motion)),
            "strain_tolerance": per_step(&|s| json!(s.equilibrium.strain_tolerance)),
            "force_change": per_step(&|s| json!(s.force_change)),
            "predicted_increment": per_step(&|s| json!(s.predicted_increment)),
        },
    })
}
