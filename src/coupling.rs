//! Drainage of a deformable skeleton under oedometer conditions (seed §2.2.3, §3; Fig. 6): after
//! each pc step the fluid forces of the current phase state are applied to every grain and wall
//! as permanent forces, and the DEM brings the skeleton to equilibrium; the vertical strain and
//! the top stress are recorded.
//!
//! The procedure is `docs/coupled-protocol.md`, shared with `yade-scripts/drainage_dem.py`:
//! walls at the spheres' extents, isotropic stabilisation at the confining stress, the
//! oedometer set-up of Yade's example (lateral walls strain-rate controlled at zero, bottom
//! fixed, top servo-controlled at its current stress), `settle_iterations` more, then the
//! network from the positions at that moment and the drainage loop.
//!
//! One-way coupling by default, as the seed assumes: the network is built once and the phase
//! distribution of every step comes from one drainage of it. With `rebuild_every = k > 0` the
//! triangulation is rebuilt from the current positions every k steps, and the new network is
//! drained over the same schedule from the start (the phase distribution the current geometry
//! has after the same pc history — there is no phase transfer between meshes to get wrong);
//! its states are used until the next rebuild.
//!
//! This module owns the loop and its knobs ([`CouplingParams`]); each mesh comes from
//! [`Method`] (network → drainage → force model), the skeleton's response from the DEM, and
//! neither knows of the other.

use crate::dem::{
    Dem, DemError, DemParams, Equilibrium, EquilibriumMode, EquilibriumReport, FrictMat,
    StrainHint, WallMode,
};
use crate::forces::BodyForces;
use crate::method::{DrainedNetwork, Method, MethodError};
use crate::packing::Packing;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every knob of the coupled run, with the protocol's values as defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingParams {
    /// Confining stress of the isotropic stabilisation, Pa, compression positive.
    pub confining_stress: f64,
    /// Sphere material (Yade's example: E 1.5e8, ks/kn 0.4, 30°, 2600 kg/m³).
    pub sphere: FrictMat,
    /// Wall material (the example's frictionless walls).
    pub wall: FrictMat,
    /// Integrator and time-step knobs (damping 0.4, safety 0.8, update interval 100).
    pub dem: DemParams,
    /// Wall speed cap of the stress controller (the example: 10).
    pub max_vel: f64,
    /// `stressDamping` of the stress controller, in [0, 1): the servoed wall moves by (1 − d)
    /// of its stiffness-estimated correction each iteration (Yade's 0.25, both profiles). With
    /// 0.25 a pc step's response overshoots and rings (period ~200 iterations on n1000); 0.9
    /// is about critical there but overdamped on n5000 (docs/quasi-static.md), so it is a
    /// knob, not a profile switch.
    pub stress_damping: f64,
    /// Isotropic stabilisation: unbalanced force and stress tolerance, checks every 200.
    pub stabilisation: Equilibrium,
    /// Iterations run after the oedometer set-up, before the strain reference is taken.
    pub settle_iterations: u64,
    /// Equilibrium after each pc step: the example runs 1000 iterations at a time until the
    /// unbalanced force is below 0.01 (in practice every step stops at the first check); its
    /// `mode` defaults to the profile's (`src/profile.rs`: `fixed-checks` for `yade`,
    /// `converged` for `exact`). Under `converged` a step's strain tolerance is relative to the
    /// larger of its own strain increment and the largest increment of the earlier steps, and
    /// a step whose predicted increment (the fluid forces' change times the skeleton's
    /// compliance measured on the earlier steps) is below the tolerance stops at its first
    /// check (`first_check_stop`).
    pub step_equilibrium: Equilibrium,
    /// The first this many pc steps run to `start_equilibrium` instead of
    /// `step_equilibrium` (0: none). The start of the drainage leaves a slow transient in the
    /// skeleton that a pc step's criterion, judged over its response time, lets through and
    /// the later steps carry as an offset of the strain curve (docs/quasi-static.md).
    pub start_steps: usize,
    /// The criterion of the first `start_steps` pc steps: by default the tight reference's,
    /// 4000 iterations at a time until the unbalanced force is below 1e-5.
    pub start_equilibrium: Equilibrium,
    /// Rebuild the triangulation every this many steps (0: never, one-way coupling).
    pub rebuild_every: usize,
}

impl Default for CouplingParams {
    fn default() -> Self {
        CouplingParams {
            confining_stress: 1e5,
            sphere: FrictMat::default(),
            wall: FrictMat::frictionless_wall(),
            dem: DemParams::default(),
            max_vel: 10.0,
            stress_damping: 0.25,
            stabilisation: Equilibrium::fixed_checks(0.001, Some(0.001), 200, 5_000_000),
            settle_iterations: 1000,
            step_equilibrium: Equilibrium::fixed_checks(0.01, None, 1000, 5_000_000),
            start_steps: 0,
            start_equilibrium: Equilibrium {
                mode: Some(EquilibriumMode::FixedChecks),
                ..Equilibrium::fixed_checks(1e-5, None, 4000, 5_000_000)
            },
            rebuild_every: 0,
        }
    }
}

/// Why a coupled run failed.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    #[error("DEM: {0}")]
    Dem(#[from] DemError),
    #[error("the isotropic stabilisation: {source}; raise `deformation.stabilisation.max_iterations` (now {max_iterations}) or loosen its tolerances")]
    Stabilisation {
        max_iterations: u64,
        #[source]
        source: DemError,
    },
    #[error("pc step {step} (pc = {pc:.6e}, pc_norm = {pc_norm:.4}): {source}; raise `deformation.{}.max_iterations` (now {max_iterations}) or loosen its tolerances", criterion_key(.start))]
    Step {
        step: usize,
        /// The step is one of the first `start_steps` (its criterion `start_equilibrium`, else
        /// `step_equilibrium`).
        start: bool,
        pc: f64,
        pc_norm: f64,
        max_iterations: u64,
        #[source]
        source: DemError,
    },
    #[error(transparent)]
    Method(#[from] MethodError),
}

/// The scene key of a pc step's criterion.
fn criterion_key(start: &bool) -> &'static str {
    if *start {
        "start_equilibrium"
    } else {
        "step_equilibrium"
    }
}

/// One pc step of the coupled run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CoupledStep {
    /// strain[1] − ε0 (Yade's `triax.strain` definition, extension positive).
    pub strain_yy: f64,
    /// Normal stress on the top (ymax) wall, Pa, negative = compression.
    pub stress_yy: f64,
    /// DEM iterations of the step.
    pub iterations: u64,
    /// Unbalanced force at the end of the step.
    pub unbalanced: f64,
    /// The network in use was rebuilt at this step.
    pub rebuilt: bool,
    /// Σ over bodies of |F_k − F_{k−1}|, the change of the fluid forces this step applied.
    pub force_change: f64,
    /// The strain change predicted from the force change and the compliance of the earlier
    /// steps (`converged` only; `None` before a compliance was measured).
    pub predicted_increment: Option<f64>,
    /// How the step's equilibrium run ended (criterion's figures).
    pub equilibrium: EquilibriumReport,
}

/// What the skeleton did in a coupled run.
pub struct CoupledOutcome {
    /// The positions the (first) network was built from.
    pub start: Packing,
    pub steps: Vec<CoupledStep>,
    /// strain[1] and top stress when drainage starts.
    pub strain_reference: f64,
    pub stress_reference: f64,
    pub stabilisation_iterations: u64,
    /// The stabilisation's equilibrium run.
    pub stabilisation: EquilibriumReport,
    /// Iterations after the oedometer set-up, before the strain reference.
    pub settle_iterations: u64,
    /// The criteria the run used (modes resolved).
    pub stabilisation_criterion: Equilibrium,
    pub step_criterion: Equilibrium,
    pub timings: CouplingTimings,
}

/// What a coupled run produced: the mesh in use at the end (the first one without rebuilds)
/// and the skeleton's response.
pub struct CoupledRun {
    pub drained: DrainedNetwork,
    /// Forces at the requested steps, as (step, forces).
    pub forces: Vec<(usize, BodyForces)>,
    pub outcome: CoupledOutcome,
}

/// Wall-clock time of each stage, seconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CouplingTimings {
    pub stabilisation_s: f64,
    /// Network and drainage of every mesh.
    pub mesh_s: f64,
    pub forces_precompute_s: f64,
    pub forces_s: f64,
    pub dem_s: f64,
    /// Of the DEM's time over the whole run (stabilisation included): contact forces,
    /// integration, neighbour lists; and its iterations.
    pub dem_contacts_s: f64,
    pub dem_integration_s: f64,
    pub dem_neighbors_s: f64,
    pub dem_iterations: u64,
}

/// The steps whose forces the protocol records by default.
pub const DEFAULT_FORCE_STEPS: [usize; 9] = [0, 40, 45, 50, 55, 60, 80, 100, 149];

/// Runs the coupled drainage of `packing` (see the module doc), keeping the forces of
/// `force_steps`. `progress` is called after every pc step with (steps done, number of steps).
pub fn coupled_drainage(
    packing: &Packing,
    method: &Method,
    params: &CouplingParams,
    force_steps: &[usize],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<CoupledRun, CouplingError> {
    let mut timings = CouplingTimings::default();
    let t = Instant::now();
    let mut dem = Dem::new(
        packing,
        &packing.extents(),
        params.sphere,
        params.wall,
        params.dem.clone(),
    )?;
    dem.control.max_vel = params.max_vel;
    dem.control.stress_damping = params.stress_damping;
    let modes = method.options.deformation;
    let stabilisation = params.stabilisation.with_default_mode(modes.stabilisation);
    let step_eq = params
        .step_equilibrium
        .with_default_mode(modes.step_equilibrium);
    let start_eq = params
        .start_equilibrium
        .with_default_mode(EquilibriumMode::FixedChecks);
    // Isotropic stabilisation at the confining stress.
    dem.set_isotropic_stress(-params.confining_stress);
    let iso = dem
        .run_until_equilibrium(&stabilisation)
        .map_err(|source| CouplingError::Stabilisation {
            max_iterations: stabilisation.max_iterations,
            source,
        })?;
    // The oedometer of Yade's example: x and z walls strain-rate controlled at 0, bottom fixed,
    // top servo-controlled at its current stress.
    // The loading axis is the reservoirs' axis (y in the example): its max wall is the
    // stress-controlled top, its min wall the fixed bottom.
    dem.reset_strain_reference();
    let axis = method.faces.wetting / 2;
    for k in 0..6 {
        let mode = if k / 2 != axis {
            WallMode::StrainRate(0.0)
        } else if k % 2 == 0 {
            WallMode::Fixed
        } else {
            WallMode::Stress(dem.wall_stress(k))
        };
        dem.set_wall_mode(k, mode);
    }
    dem.run(params.settle_iterations);
    let mut settle_iterations = params.settle_iterations;
    // The strain scale the set-up was judged on, which the first pc step (pc ≈ 0, no earlier
    // step to measure an increment on) is judged on too: judged on its own increment, which
    // is ~0 after a set-up at rest, it would chase the skeleton's noise floor.
    let mut set_up_scale = dem.strain()[axis].abs();
    if stabilisation.mode == Some(EquilibriumMode::Converged) {
        // The set-up's own transient, run until the strain has stayed put over a whole
        // settle length: the set-up rings and creeps for a few thousand iterations, and the
        // criterion's window when no time scale is known (the last half of the run, from 10
        // samples) can fall on a turning point and stop with most of it still to come, which
        // the pc steps then record as strain (docs/quasi-static.md).
        let settle = Equilibrium {
            stress_tolerance: None,
            ..stabilisation.clone()
        };
        let hint = StrainHint {
            reference_increment: dem.strain()[axis].abs(),
            window: Some(params.settle_iterations.max(settle.sample_interval)),
            ..StrainHint::default()
        };
        let eq = dem
            .run_until_equilibrium_with(&settle, &hint)
            .map_err(|source| CouplingError::Stabilisation {
                max_iterations: settle.max_iterations,
                source,
            })?;
        settle_iterations += eq.iterations;
        set_up_scale = set_up_scale.max(eq.strain_increment);
    }
    let mut response = StepResponse::default();
    let strain_reference = dem.strain()[axis];
    let top_wall = 2 * axis + 1;
    let stress_reference = dem.wall_stress(top_wall);
    timings.stabilisation_s = t.elapsed().as_secs_f64();

    // One mesh of the run from the current positions: network and drainage over the whole
    // schedule, then the force evaluator.
    let mesh = |positions: &Packing, timings: &mut CouplingTimings| {
        let t = Instant::now();
        let drained = method.drained_network(positions)?;
        timings.mesh_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let model = method.force_model(&drained, positions)?;
        timings.forces_precompute_s += t.elapsed().as_secs_f64();
        Ok::<_, MethodError>((drained, model))
    };
    let start = dem.to_packing();
    let (mut drained, mut model) = mesh(&start, &mut timings)?;

    let n_steps = drained.drainage.result.wrc.len();
    let mut steps = Vec::with_capacity(n_steps);
    let mut forces = Vec::new();
    let mut previous: Option<Vec<[f64; 3]>> = None;
    for k in 0..n_steps {
        let rebuilt = params.rebuild_every > 0 && k > 0 && k % params.rebuild_every == 0;
        if rebuilt {
            (drained, model) = mesh(&dem.to_packing(), &mut timings)?;
        }
        let t = Instant::now();
        let f = model
            .forces(&drained.input, &drained.drainage.result, k, method.gauge)
            .map_err(MethodError::from)?
            .forces;
        timings.forces_s += t.elapsed().as_secs_f64();
        for (id, v) in f.force.iter().enumerate() {
            dem.set_permanent_force(id, Vector3::new(v[0], v[1], v[2]));
        }
        let force_change = force_change(previous.as_deref(), &f.force);
        previous = Some(f.force.clone());
        if force_steps.contains(&k) {
            forces.push((k, f));
        }
        let at_start = k < params.start_steps;
        let criterion = if at_start { &start_eq } else { &step_eq };
        let converged = criterion.mode == Some(EquilibriumMode::Converged);
        let hint = StrainHint {
            reference_increment: if k == 0 {
                set_up_scale
            } else {
                response.typical_increment()
            },
            predicted_increment: if converged && k > 0 {
                response.predict(force_change)
            } else {
                None
            },
            window: response.window(criterion.window_response_times),
        };
        let before = dem.strain()[axis];
        let t = Instant::now();
        let eq = dem
            .run_until_equilibrium_with(criterion, &hint)
            .map_err(|source| {
                let w = &drained.drainage.result.wrc[k];
                CouplingError::Step {
                    step: k,
                    start: at_start,
                    pc: w.pc,
                    pc_norm: w.pc_norm,
                    max_iterations: criterion.max_iterations,
                    source,
                }
            })?;
        timings.dem_s += t.elapsed().as_secs_f64();
        let strain = dem.strain()[axis];
        if k > 0 {
            // a step under `fixed-checks` measures no response time
            response.record(strain - before, force_change, &eq, converged);
        }
        steps.push(CoupledStep {
            strain_yy: strain - strain_reference,
            stress_yy: dem.wall_stress(top_wall),
            iterations: eq.iterations,
            unbalanced: eq.unbalanced,
            rebuilt,
            force_change,
            predicted_increment: hint.predicted_increment,
            equilibrium: eq,
        });
        progress(k + 1, n_steps);
    }
    let z = dem.times;
    timings.dem_contacts_s = z.forces.as_secs_f64();
    timings.dem_integration_s = z.integration.as_secs_f64();
    timings.dem_neighbors_s = z.neighbors.as_secs_f64();
    timings.dem_iterations = dem.iteration();
    Ok(CoupledRun {
        drained,
        forces,
        outcome: CoupledOutcome {
            start,
            steps,
            strain_reference,
            stress_reference,
            stabilisation_iterations: iso.iterations,
            stabilisation: iso,
            settle_iterations,
            stabilisation_criterion: stabilisation,
            step_criterion: step_eq,
            timings,
        },
    })
}

/// Σ over bodies of |f_b − p_b| (`p` = 0 before the first step).
fn force_change(previous: Option<&[[f64; 3]]>, f: &[[f64; 3]]) -> f64 {
    f.iter()
        .enumerate()
        .map(|(b, v)| {
            let p = previous.map_or([0.0; 3], |p| p[b]);
            ((v[0] - p[0]).powi(2) + (v[1] - p[1]).powi(2) + (v[2] - p[2]).powi(2)).sqrt()
        })
        .sum()
}

/// What the earlier pc steps taught about the skeleton's response, from the steps that ran to
/// convergence (not stopped at their first check; the first step excluded: its pc ≈ 0 moves
/// only what is left of the set-up): the typical strain increment (the median |Δε|, the run's
/// strain scale), the compliance |Δε|/ΔF of the last few, and the response time (median
/// iterations to cover half the increment, of the last few that moved by at least half the
/// typical increment).
#[derive(Clone, Debug, Default)]
struct StepResponse {
    /// |Δε| of every converged step.
    increments: Vec<f64>,
    /// Compliances of the last converged steps, newest last.
    compliance: Vec<f64>,
    /// Half-response times (iterations) of the last converged steps that moved.
    response: Vec<u64>,
}

/// Converged steps the compliance (largest) and the response time (median) are taken over.
const RESPONSE_MEMORY: usize = 5;

fn median<T: Copy + PartialOrd>(v: &[T]) -> Option<T> {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    s.get(s.len() / 2).copied()
}

fn push_recent<T>(v: &mut Vec<T>, x: T) {
    v.push(x);
    if v.len() > RESPONSE_MEMORY {
        v.remove(0);
    }
}

impl StepResponse {
    fn record(&mut self, increment: f64, force_change: f64, eq: &EquilibriumReport, timed: bool) {
        if eq.first_check || force_change <= 0.0 {
            return;
        }
        let increment = increment.abs();
        self.increments.push(increment);
        push_recent(&mut self.compliance, increment / force_change);
        if timed && increment >= 0.5 * self.typical_increment() {
            push_recent(&mut self.response, eq.half_response_iterations);
        }
    }

    /// The median |Δε| of the converged steps (0 before one).
    fn typical_increment(&self) -> f64 {
        median(&self.increments).unwrap_or(0.0)
    }

    /// The strain change `force_change` is expected to cause: the force change times the
    /// largest compliance of the last converged steps (`None` before one was measured).
    fn predict(&self, force_change: f64) -> Option<f64> {
        self.compliance
            .iter()
            .cloned()
            .reduce(f64::max)
            .map(|c| c * force_change)
    }

    /// The window a step's strain motion is judged over: `times` × the median half-response
    /// time of the last converged steps (`None` before one was measured, or `times` = 0).
    fn window(&self, times: f64) -> Option<u64> {
        if times <= 0.0 {
            return None;
        }
        median(&self.response).map(|t| (times * t.max(1) as f64).ceil() as u64)
    }
}
