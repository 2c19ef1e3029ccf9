//! One profile's run, rigid or deformable: the one function that runs network → drainage →
//! forces (→ DEM) for both.

use crate::coupling::{coupled_drainage, CoupledOutcome, CouplingError, CouplingParams};
use crate::forces::BodyForces;
use crate::method::{DrainedNetwork, Method, MethodError};
use crate::packing::Packing;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Method(#[from] MethodError),
    #[error("coupled drainage: {0}")]
    Coupling(#[from] CouplingError),
}

/// What one profile's run produced.
pub struct Simulation {
    /// The network in use at the end, with its drainage.
    pub drained: DrainedNetwork,
    /// Drainage time (rigid); network + drainage of every mesh (coupled).
    pub drainage_s: f64,
    /// (step, forces) at the recorded steps.
    pub forces: Option<Vec<(usize, BodyForces)>>,
    /// A rigid run's force precomputation and evaluation times (a coupled run's are in its
    /// outcome's timings).
    pub forces_s: Option<(f64, f64)>,
    /// The skeleton's response, when it deforms.
    pub coupled: Option<CoupledOutcome>,
}

/// Runs `method` on `packing`: a rigid skeleton when `deformation` is `None`, else the
/// coupled drainage of `coupling`. `force_steps`: the steps whose forces are kept (a coupled
/// run needs a list; `None` there is an empty one). `progress` sees (steps done, steps) of a
/// coupled run.
pub fn simulate(
    packing: &Packing,
    method: &Method,
    deformation: Option<&CouplingParams>,
    force_steps: Option<&[usize]>,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Simulation, SimulationError> {
    match deformation {
        None => {
            let run = method.rigid(packing, force_steps)?;
            Ok(Simulation {
                drainage_s: run.drained.drainage_s,
                drained: run.drained,
                forces_s: run.forces.as_ref().map(|f| (f.precompute_s, f.evaluate_s)),
                forces: run.forces.map(|f| f.frames),
                coupled: None,
            })
        }
        Some(params) => {
            let run = coupled_drainage(
                packing,
                method,
                params,
                force_steps.unwrap_or_default(),
                progress,
            )?;
            Ok(Simulation {
                drained: run.drained,
                drainage_s: run.outcome.timings.mesh_s,
                forces: Some(run.forces),
                forces_s: None,
                coupled: Some(run.outcome),
            })
        }
    }
}
