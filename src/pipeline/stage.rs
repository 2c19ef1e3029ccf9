//! Staging a profile's contract files (the tables and the ParaView file) as its scene asks.
//! Above [`LARGE_NETWORK_PORES`] pores the ParaView file is written only when the scene asks
//! (`[output] large_outputs`), as the binary `pores.vtu`.

use super::{JobError, Plan, ProfileRun};
use crate::drainage::NEVER;
use crate::output::contract;
use crate::output::tables::{self, PoreKeys};
use crate::output::vtk::{pores_vtk, pores_vtu, PoreFrames, SavedStep, LARGE_NETWORK_PORES};
use crate::output::Staged;
use rayon::prelude::*;

/// Stages every output of `run` the scene asks for under `prefix`.
pub(super) fn profile_outputs(
    staged: &mut Staged,
    prefix: &str,
    plan: &Plan,
    run: &ProfileRun,
) -> Result<(), JobError> {
    let output = &plan.scene.output;
    let net = &run.network;
    let result = &run.drainage.result;
    let name = |file: &str| format!("{prefix}{file}");
    let keys: Vec<[u32; 4]> = (0..net.n_pores())
        .into_par_iter()
        .map(|p| net.pore_key(p))
        .collect();
    let keys = PoreKeys::Vertices(&keys);
    if output.network {
        tables::stage_network(staged, prefix, net);
    }
    if output.wrc {
        let coupled = run.coupled.as_ref().map(|c| &c.steps[..]);
        staged.add(&name(contract::WRC), tables::wrc_csv(result, coupled));
    }
    if let Some(frames) = &run.forces {
        staged.add(&name(contract::FORCES), tables::forces_csv(frames));
    }
    if output.pore_states {
        // The contract (and Yade's export) gives reservoir pores −1: they are boundary
        // conditions, not drained by the invasion (internally the NW reservoir is NW from
        // step 0).
        let mut states = result.clone();
        for p in (0..run.input.n_pores()).filter(|&p| run.input.is_reservoir(p)) {
            states.drained_step[p] = NEVER;
        }
        staged.add(
            &name(contract::PORE_STATES),
            tables::pore_states_csv(keys, &states)?,
        );
    }
    if let (true, Some(ev)) = (output.events, &run.drainage.events) {
        staged.add(&name(contract::EVENTS), tables::events_csv(keys, ev)?);
        staged.add(
            &name(contract::PORE_EVENTS),
            tables::pore_events_csv(keys, ev)?,
        );
    }
    let large = net.n_pores() > LARGE_NETWORK_PORES;
    if output.vtk && (!large || output.large_outputs) {
        let n_steps = result.wrc.len();
        let steps: Vec<usize> = match &output.saved_steps {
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
            plan.packing.len(),
            run.profile.name()
        );
        let frames = PoreFrames {
            net,
            packing: run.positions(&plan.packing),
            drained_step: &result.drained_step,
            trapped_step: &result.trapped_step,
            saved: &saved,
            title: &title,
        };
        let (file, bytes) = if large {
            ("pores.vtu", pores_vtu(&frames))
        } else {
            ("pores.vtk", pores_vtk(&frames).into_bytes())
        };
        staged.add(&name(file), bytes);
    }
    Ok(())
}

/// The outputs the scene asks for that are skipped because the network is large (above
/// [`LARGE_NETWORK_PORES`] pores without `[output] large_outputs`), for run.json.
pub(super) fn skipped_large_outputs(plan: &Plan, runs: &[&ProfileRun]) -> Vec<&'static str> {
    let output = &plan.scene.output;
    let large = runs
        .iter()
        .any(|r| r.network.n_pores() > LARGE_NETWORK_PORES);
    if !large || output.large_outputs {
        return Vec::new();
    }
    let mut skipped = Vec::new();
    if output.vtk {
        skipped.push("pores.vtk");
    }
    if output.plots {
        skipped.push("figures");
    }
    skipped
}
