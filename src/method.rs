//! The method for one profile on one set of grain positions, as the seed's method section
//! runs it: network (triangulation, pores, throats) → drainage (invasion with trapping over the
//! schedule) → fluid forces. [`Method`] holds every resolved setting; rigid runs call
//! [`Method::rigid`], the coupled loop (`coupling`) calls [`Method::drained_network`] and
//! [`Method::force_model`] for each mesh it needs.
//!
//! Owns: the order of those stages and what flows between them (the drainage input comes from
//! `network`, the force model from `forces`). Must not: read scenes or files, or know about
//! the DEM.

use crate::drainage::{
    drain, Drainage, DrainageError, DrainageNetwork, Normalisation, Rules, Schedule,
};
use crate::forces::{forces_at_steps, ForceModel, ForcesError, ForcesRun, Gauge};
use crate::network::{build_network, NetworkError, PoreNetwork, ReservoirFaces};
use crate::packing::Packing;
use crate::profile::{Profile, ProfileOptions};
use std::time::Instant;

/// Why a stage of the method failed.
#[derive(Debug, thiserror::Error)]
pub enum MethodError {
    #[error("network: {0}")]
    Network(#[from] NetworkError),
    #[error("drainage: {0}")]
    Drainage(#[from] DrainageError),
    #[error("forces: {0}")]
    Forces(#[from] ForcesError),
}

/// Every setting of one profile's run, resolved from a scene (or the CLI).
#[derive(Clone, Debug)]
pub struct Method<'a> {
    /// The profile the switches started from (names the run).
    pub profile: Profile,
    /// Every switch, the scene's overrides applied.
    pub options: ProfileOptions,
    /// The invasion conventions (criterion, trapping on/off).
    pub rules: Rules,
    /// The body criterion γ/R_body in the invasion rule (and so the body radii).
    pub body_criterion: bool,
    pub faces: ReservoirFaces,
    /// γ.
    pub surface_tension: f64,
    /// The pc steps; `None`: one step per invasion event (rigid runs only).
    pub schedule: Option<&'a Schedule>,
    /// The units of the reported `pc_norm`.
    pub norm: Normalisation,
    /// The pressure gauge of the fluid forces.
    pub gauge: Gauge,
}

/// A network with its drainage: the phase state of every pore at every step.
pub struct DrainedNetwork {
    pub network: PoreNetwork,
    pub input: DrainageNetwork,
    pub drainage: Drainage,
    /// Wall-clock time of the drainage (input conversion included), seconds.
    pub drainage_s: f64,
}

/// What a rigid run produced.
pub struct RigidRun {
    pub drained: DrainedNetwork,
    /// The forces at the requested steps (`None` when none were asked for).
    pub forces: Option<ForcesRun>,
}

impl Method<'_> {
    /// Builds the network of `packing` and drains it over the schedule.
    pub fn drained_network(&self, packing: &Packing) -> Result<DrainedNetwork, MethodError> {
        let network = build_network(
            packing,
            None,
            &self.options.network,
            self.faces,
            self.body_criterion,
        )?;
        let t = Instant::now();
        let input = network.drainage_input(self.surface_tension, self.body_criterion);
        let drainage = drain(
            &input,
            &self.options.drainage,
            self.rules,
            self.schedule,
            self.norm,
        )?;
        Ok(DrainedNetwork {
            network,
            input,
            drainage,
            drainage_s: t.elapsed().as_secs_f64(),
        })
    }

    /// The force evaluator of `drained` (built from `packing`).
    pub fn force_model(
        &self,
        drained: &DrainedNetwork,
        packing: &Packing,
    ) -> Result<ForceModel, MethodError> {
        Ok(ForceModel::new(
            &self.options.forces,
            &drained.network,
            packing,
            self.surface_tension,
        )?)
    }

    /// A rigid skeleton: network, drainage, and the forces at `force_steps` (if any).
    pub fn rigid(
        &self,
        packing: &Packing,
        force_steps: Option<&[usize]>,
    ) -> Result<RigidRun, MethodError> {
        let drained = self.drained_network(packing)?;
        let forces = match force_steps {
            None => None,
            Some(steps) => Some(forces_at_steps(
                &self.options.forces,
                &drained.network,
                packing,
                &drained.input,
                &drained.drainage.result,
                steps,
                self.gauge,
                self.surface_tension,
            )?),
        };
        Ok(RigidRun { drained, forces })
    }
}
