//! Fluid forces on grains and walls from a phase state (the pressure of every pore).
//!
//! Owns: the per-network force precomputation, the per-state evaluation ([`ForceModel`], the
//! one evaluator of rigid and coupled runs), the pore pressures of a drainage state in a chosen
//! gauge. Must not: change the network or the drainage, move grains (that is the DEM's job), or
//! know about scenes and files.
//!
//! Bodies: spheres 0..N−1 (packing order), walls N..N+5 (xmin, xmax, ymin, ymax, zmin, zmax).
//! A sphere that is not a vertex of the triangulation (hidden) gets a zero force.
//!
//! # `yade` profile ([`YadeForces`]) — docs/yade-2pfv.md §6, Yade 2023.02a to the bit
//!
//! Pressure only. For each cell c at pressure p and each facet j with a finite neighbour,
//! n̂ = S_j/|S_j| (S_j pointing into c):
//! 1. vertex j a wall (axis a, inward normal n_w): F_wall −= |S_j,a|·p·n_w;
//! 2. every facet vertex y: F_y −= p·ratio_j·S_j·ℓ_y/Σℓ (the pressure on the facet's fluid
//!    area, shared by the solid lines ℓ);
//! 3. every real facet vertex y: F_y −= p·cs_y·n̂ (the pressure on the grain's patch inside c).
//!
//! Precomputed once as per-cell unit force vectors; a state costs one pass over the cells.
//!
//! # `exact` profile ([`ExactForces`]) — the seed's Eq. 3
//!
//! F_k = ∫_{∂Φ_k} p_n n ds + ∫_{∂Θ_k} p_w n ds + ∫_{∂Γ_k} γ t̂ dl, in the binary pore-phase model
//! of the paper (every pore entirely W or NW; pendular W in NW pores neglected):
//!
//! * **Wetted surfaces.** The part of grain k inside pore c is wetted by c's phase at c's
//!   pressure. Its force is exactly −p_c·Σ_f cs_k,f·n̂_f over the facets f of c through k (a
//!   closed-surface identity), with cs the grain's section inside the facet: ½r²θ with the
//!   angle θ taken towards the wall *planes* (not Yade's far wall centres), minus the circular
//!   segment beyond the facet's far edge (all three vertices, not only Yade's first). The walls
//!   carry p_c on their footprint in c (term 1 above, which is exact).
//! * **Where the interfaces are.** One W–NW interface per throat whose two pores hold
//!   different phases (an NW pore against a W pore of the W reservoir or of a trapped cluster).
//!   Its pressure jump is Δp = p_NW − p_W (pc_k, or trapCapP for a trapped cluster). In the
//!   binary model the interface spans the throat's fluid section A_f = |S| − Σcs, so the
//!   contact line must hold Δp·A_f towards the W pore (m̂): this is the interface's force
//!   balance, and what makes the forces on all bodies sum to zero.
//! * **The contact line, throats of three spheres** ([`ContactLines::Msp`]): the MS-P picture
//!   at the throat's entry radius r_t (docs/yade-2pfv.md §4.2): three pendular W corner menisci, arcs of
//!   radius r_t in the throat plane tangent to two grains each, and the NW section S_NW(r_t)
//!   between them ([`msp_contact_loop`]). The meniscus meets grain k along its NW–solid arc
//!   (r_k·ψ_k, ψ_k = θ_k minus the two corner-meniscus angles at k) and meets the corner
//!   menisci along their arcs (r_t·φ); a corner meniscus passes its pull on to its two grains,
//!   half each. Along the whole loop (length L_eff = L_ns + L_nw, MS-P's L) the tension is
//!   γ·t̂ with t̂ = cos β·m̂ + sin β·ν̂ — ν̂ in the throat plane, normal to the contact line,
//!   into the NW section (zero contact angle: the meniscus leaves the solid tangentially and
//!   pulls the grain towards the throat centre) — and cos β = Δp·S_NW/(γ·L_eff), the slope that
//!   balances the jump on S_NW. At entry (Δp = γ/r_t at an MS-P root) cos β = 1: the pull is
//!   normal to the throat. The jump on the rest of the section, Δp·(A_f − S_NW), is held by the
//!   corner menisci (each its MS-P corner area sw plus an equal part of the remainder, half to
//!   each grain). When Δp·S_NW > γ·L_eff (the meniscus is pushed past its entry pressure but
//!   held, e.g. by the body criterion or against a reservoir cell that never drains) the
//!   normal part is kept and the in-plane part is 0 ([`InterfaceStats::over_pressured`]).
//!   Where a grain's two corner menisci overlap (ψ_k < 0, about 12 % of n1000's throats at
//!   r_t, mostly gap-branch throats) its arc is signed, exactly as in MS-P's L_ns, so L_eff and
//!   S_NW are MS-P's and the loop stays closed ([`InterfaceStats::clamped_arcs`]).
//!   Approximations: the contact line is placed on the grains' equators in the throat plane;
//!   its shift by β towards the NW side, which would shorten the grain arcs by about cos β, is
//!   not modelled, so the in-plane pull at small Δp/pc_entry is an upper bound.
//! * **Fallback** (throats with a wall vertex — MS-P with wall planes is not available —,
//!   r_t ≤ 0, or A_f ≤ 0): Δp·A_f·m̂ shared by the solid lines ℓ_y/Σℓ (Yade's term 2 at that
//!   throat), normal only; counted in [`InterfaceStats::solid_line_fallback`].
//!
//! [`ContactLines::MspNormalOnly`] drops the in-plane pull and [`ContactLines::SolidLines`]
//! uses the fallback everywhere (it then differs from the `yade` profile only by the exact
//! wall angles and segments: ≤ 1e-3 of the largest sphere force on n1000), so a comparison
//! can tell the parts apart (`tests/forces_exact.rs`).
//!
//! Both profiles: a uniform pressure p gives zero force on every sphere and −p·A_k·n_k on wall
//! k; a gauge shift changes only the walls. The sum over all bodies is zero for every state in
//! the `exact` profile; in the `yade` profile only where no interface lies on a facet with
//! Yade's overlap term S0 (S0 enters the fluid area but not the cross-sections, so a cell's
//! unit vectors no longer sum to zero): on loose30 at step 0, Σ F = 7e-5 of the largest force.

mod exact;
mod facet;
mod pressures;
mod yade;

pub use exact::{
    exact_facet, msp_contact_loop, ContactLoop, ExactFacet, ExactForces, ExactOptions,
    ExactOutcome, InterfaceStats, ThroatTension,
};
pub use facet::{
    area_vector, cross_sections_yade, facet_geometry_yade, overlap_yade, solid_lines_yade,
    sphere_edge_overlap, weighted_circumcenter, FacetGeometry,
};
pub use pressures::{phase_state, Gauge, PhaseState};
pub use yade::YadeForces;

use crate::drainage::{DrainageNetwork, DrainageResult};
use crate::geometry::vec3::{add, norm, Vec3};
use crate::network::PoreNetwork;
use crate::packing::Packing;
use crate::profile::{ForceMethod, ForceOptions};

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum ForcesError {
    #[error("the network has no walls (it was not built by build_network)")]
    NoWalls,
    #[error("the packing has {packing} spheres, the network {network}")]
    PackingMismatch { packing: usize, network: usize },
    #[error("`{what}` has length {len}, expected {expected}")]
    Length {
        what: &'static str,
        len: usize,
        expected: usize,
    },
    #[error("force step {step} is outside the schedule's 0..{steps}")]
    Step { step: usize, steps: usize },
}

/// The fluid-force evaluator of one network under [`ForceOptions`]: the per-network
/// precomputation, then one evaluation per phase state. Rigid and coupled runs use it alike.
pub enum ForceModel {
    YadePressure(YadeForces),
    Exact(Box<ExactForces>, ExactOptions),
}

/// The forces of one state, with the exact method's interface counts.
#[derive(Clone, Debug)]
pub struct ForceFrame {
    pub forces: BodyForces,
    pub interface_stats: Option<InterfaceStats>,
}

impl ForceModel {
    /// Precomputes the forces of `net` (built from `packing`); `surface_tension` is γ (the
    /// exact method's contact lines).
    pub fn new(
        options: &ForceOptions,
        net: &PoreNetwork,
        packing: &Packing,
        surface_tension: f64,
    ) -> Result<ForceModel, ForcesError> {
        Ok(match options.method {
            ForceMethod::YadePressure => ForceModel::YadePressure(YadeForces::new(net, packing)?),
            ForceMethod::Exact => ForceModel::Exact(
                Box::new(ExactForces::new(net, packing)?),
                ExactOptions {
                    surface_tension,
                    contact_lines: options.contact_lines,
                },
            ),
        })
    }

    /// The forces of the drainage `result` (of `input`) at the end of `step`, in `gauge`.
    pub fn forces(
        &self,
        input: &DrainageNetwork,
        result: &DrainageResult,
        step: usize,
        gauge: Gauge,
    ) -> Result<ForceFrame, ForcesError> {
        let state = phase_state(input, result, step, gauge);
        Ok(match self {
            ForceModel::YadePressure(m) => ForceFrame {
                forces: m.forces(&state.pressure)?,
                interface_stats: None,
            },
            ForceModel::Exact(m, o) => {
                let out = m.forces(&state, o)?;
                ForceFrame {
                    forces: out.forces,
                    interface_stats: Some(out.stats),
                }
            }
        })
    }
}

/// Forces of a drainage at chosen steps, with the time each part took.
#[derive(Clone, Debug)]
pub struct ForcesRun {
    /// (step, forces), in the order of the steps asked for.
    pub frames: Vec<(usize, BodyForces)>,
    /// The exact method's interface counts per frame (empty for `yade-pressure`).
    pub interface_stats: Vec<InterfaceStats>,
    /// The per-network precomputation.
    pub precompute_s: f64,
    /// Pressures of the states and their evaluation, all steps.
    pub evaluate_s: f64,
}

/// The forces of the drainage `result` (of `input`, the drainage input of `net`) at `steps`, in
/// `gauge`: precomputes once ([`ForceModel::new`]), then evaluates every step.
#[allow(clippy::too_many_arguments)]
pub fn forces_at_steps(
    options: &ForceOptions,
    net: &PoreNetwork,
    packing: &Packing,
    input: &DrainageNetwork,
    result: &DrainageResult,
    steps: &[usize],
    gauge: Gauge,
    surface_tension: f64,
) -> Result<ForcesRun, ForcesError> {
    use std::time::Instant;
    let n_steps = result.schedule.pc.len();
    if let Some(&step) = steps.iter().find(|&&k| k >= n_steps) {
        return Err(ForcesError::Step {
            step,
            steps: n_steps,
        });
    }
    let t0 = Instant::now();
    let model = ForceModel::new(options, net, packing, surface_tension)?;
    let precompute_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut frames = Vec::with_capacity(steps.len());
    let mut interface_stats = Vec::new();
    for &k in steps {
        let frame = model.forces(input, result, k, gauge)?;
        interface_stats.extend(frame.interface_stats);
        frames.push((k, frame.forces));
    }
    Ok(ForcesRun {
        frames,
        interface_stats,
        precompute_s,
        evaluate_s: t1.elapsed().as_secs_f64(),
    })
}

/// The fluid force on every body: spheres 0..N−1, then walls N..N+5.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyForces {
    pub n_spheres: usize,
    pub force: Vec<Vec3>,
}

impl BodyForces {
    /// All zero, N + 6 bodies.
    pub fn zero(n_spheres: usize) -> BodyForces {
        BodyForces {
            n_spheres,
            force: vec![[0.0; 3]; n_spheres + 6],
        }
    }

    /// The force on sphere `i`.
    pub fn sphere(&self, i: usize) -> Vec3 {
        assert!(i < self.n_spheres);
        self.force[i]
    }

    /// The force on wall `k` (0..6: xmin, xmax, ymin, ymax, zmin, zmax).
    pub fn wall(&self, k: usize) -> Vec3 {
        self.force[self.n_spheres + k]
    }

    /// Σ over all bodies (walls included), summed in body order.
    pub fn total(&self) -> Vec3 {
        self.force.iter().fold([0.0; 3], |s, f| add(&s, f))
    }

    /// The largest |F| over the bodies (spheres and walls).
    pub fn max_norm(&self) -> f64 {
        self.force.iter().map(norm).fold(0.0, f64::max)
    }

    /// The largest |F| over the spheres.
    pub fn max_sphere_norm(&self) -> f64 {
        self.force[..self.n_spheres]
            .iter()
            .map(norm)
            .fold(0.0, f64::max)
    }
}

pub(crate) fn check_network(net: &PoreNetwork, packing: &Packing) -> Result<(), ForcesError> {
    if net.walls.is_none() {
        return Err(ForcesError::NoWalls);
    }
    if packing.len() != net.n_spheres {
        return Err(ForcesError::PackingMismatch {
            packing: packing.len(),
            network: net.n_spheres,
        });
    }
    Ok(())
}
