//! Resolving a scene before anything runs: the packing read, the normalisation length, the
//! schedule made concrete, and for each profile the [`Method`] it runs.

use super::{simulate, JobError, ProfileRun};
use crate::coupling::DEFAULT_FORCE_STEPS;
use crate::drainage::{Normalisation, Rules, Schedule, ScheduleSpec};
use crate::method::Method;
use crate::packing::{read_packing, Packing, PackingWarning};
use crate::profile::Profile;
use crate::scene::Scene;
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

/// A scene resolved against its packing.
pub struct Plan<'a> {
    pub scene: &'a Scene,
    pub scene_file: Option<&'a Path>,
    pub packing: Packing,
    pub warnings: Vec<PackingWarning>,
    /// Reading the packing, seconds.
    pub read_s: f64,
    /// The units of `pc_norm` (γ and the normalisation length D̄).
    pub norm: Normalisation,
    /// What D̄ is, for run.json.
    pub length_is: String,
    /// The pc steps (`None`: one per event).
    pub schedule: Option<Schedule>,
    /// What the schedule was asked as, for run.json.
    pub schedule_json: Value,
}

impl<'a> Plan<'a> {
    /// Reads the packing and makes the schedule concrete.
    pub fn resolve(scene: &'a Scene, scene_file: Option<&'a Path>) -> Result<Plan<'a>, JobError> {
        let start = Instant::now();
        let (packing, warnings) = read_packing(&scene.packing)?;
        let read_s = start.elapsed().as_secs_f64();
        let gamma = scene.surface_tension;
        let (length, length_is) = scene.normalisation.length.resolve(&packing);
        let norm = Normalisation {
            surface_tension: gamma,
            length,
        };
        let (values_length, values_length_is) = scene.schedule_length().resolve(&packing);
        let values = Normalisation {
            surface_tension: gamma,
            length: values_length,
        };
        let schedule = scene.schedule.spec.resolve(values, norm)?;
        let schedule_json = match &scene.schedule.spec {
            ScheduleSpec::Pressures(p) => json!({"kind": "list", "steps": p.len()}),
            ScheduleSpec::Events => json!({"kind": "events"}),
            ScheduleSpec::Arange { start, step, end } => json!({
                "kind": "arange", "start": start, "step": step, "end": end,
                "steps": schedule.as_ref().map_or(0, |s| s.len()),
                "length": values_length, "length_is": values_length_is,
                "pc": "(pg·γ)/length for pg in numpy.arange(start, end, step)"}),
        };
        Ok(Plan {
            scene,
            scene_file,
            packing,
            warnings,
            read_s,
            norm,
            length_is,
            schedule,
            schedule_json,
        })
    }

    /// The profiles the scene runs.
    pub fn profiles(&self) -> Vec<Profile> {
        self.scene.profile.profiles()
    }

    /// The prefix of a profile's files in the results directory (`yade/` when the scene runs
    /// two profiles, else nothing).
    pub fn prefix(&self, profile: Profile) -> String {
        if self.profiles().len() > 1 {
            format!("{}/", profile.name())
        } else {
            String::new()
        }
    }

    /// Every setting `profile` runs with.
    pub fn method(&self, profile: Profile) -> Method<'_> {
        let scene = self.scene;
        Method {
            profile,
            options: scene.options(profile),
            rules: Rules {
                trapping: scene.trapping,
                ..Rules::YADE
            },
            body_criterion: scene.body_criterion,
            faces: scene.reservoir_faces(),
            surface_tension: scene.surface_tension,
            schedule: self.schedule.as_ref(),
            norm: self.norm,
            gauge: scene.forces.gauge,
        }
    }

    /// The steps whose forces are recorded: the scene's, else none (rigid) or the protocol's
    /// (deformable).
    pub fn force_steps(&self) -> Option<Vec<usize>> {
        let scene = self.scene;
        match (&scene.output.force_steps, &scene.deformation) {
            (Some(s), _) => Some(s.clone()),
            (None, Some(_)) => Some(DEFAULT_FORCE_STEPS.to_vec()),
            (None, None) => None,
        }
    }

    /// Runs `profile` (its results go to `out/<prefix>`).
    pub fn run_profile(&self, profile: Profile, out: &Path) -> Result<ProfileRun, JobError> {
        let start = Instant::now();
        let method = self.method(profile);
        let force_steps = self.force_steps();
        let sim = match &self.scene.deformation {
            None => simulate(
                &self.packing,
                &method,
                None,
                force_steps.as_deref(),
                &mut |_, _| {},
            ),
            Some(params) => {
                let bar = progress_bar(&format!(
                    "{} profile: stabilising the skeleton, then drainage + DEM",
                    profile.name()
                ));
                bar.enable_steady_tick(std::time::Duration::from_millis(200));
                let sim = simulate(
                    &self.packing,
                    &method,
                    Some(params),
                    force_steps.as_deref(),
                    &mut |k, n| {
                        if k == 1 {
                            bar.set_message(format!("{} profile: drainage + DEM", profile.name()));
                        }
                        bar.set_length(n as u64);
                        bar.set_position(k as u64);
                    },
                );
                bar.finish_and_clear();
                sim
            }
        }
        .map_err(|source| JobError::Simulation {
            file: self.scene.packing.clone(),
            source,
        })?;
        let checks = sim
            .drained
            .network
            .checks(sim.coupled.as_ref().map_or(&self.packing, |c| &c.start));
        Ok(ProfileRun {
            checks,
            profile,
            options: method.options,
            dir: out.join(self.prefix(profile)),
            network: sim.drained.network,
            input: sim.drained.input,
            drainage: sim.drained.drainage,
            drainage_s: sim.drainage_s,
            forces: sim.forces,
            forces_s: sim.forces_s,
            coupled: sim.coupled,
            profile_s: start.elapsed().as_secs_f64(),
        })
    }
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
