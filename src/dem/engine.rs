//! The DEM scene and its iterations: spheres, six walls, contacts, and the order of work in one
//! iteration, which is Yade's engine order:
//!
//! 1. contact detection (rebuild the Verlet list when the skin may have closed),
//! 2. contact geometry and law, forces and torques gathered per body and wall (+ the walls'
//!    permanent forces),
//! 3. time step from the global stiffness (`GlobalStiffnessTimeStepper`, every
//!    `timestep_interval` iterations),
//! 4. wall control or internal compaction (`TriaxialStressController`),
//! 5. leapfrog integration with Cundall damping (`NewtonIntegrator`), which first adds the
//!    spheres' permanent forces to their sums (Yade adds them in step 2; nothing between reads
//!    the spheres' forces, and the sums are the same).
//!
//! This module owns the scene's data (the spheres' arrays, in the internal order of
//! [`ordering`](super::ordering)) and that order of work, and the Verlet bookkeeping that says
//! when to rebuild the lists; each stage's logic is its own module's: the pairs and their
//! contacts ([`pairs`](super::pairs), [`wall_contacts`](super::wall_contacts)), the time step
//! ([`timestep`](super::timestep)), the walls and their control ([`walls`](super::walls)), the
//! integrator ([`integrate`](super::integrate)).

use super::contact::ContactState;
use super::contact_lanes::Bodies;
use super::integrate::{integrate_range, Leapfrog, RunMaxima, Spheres};
use super::material::FrictMat;
use super::neighbors::sphere_pairs;
use super::ordering::SphereOrder;
use super::pairs::SpherePairs;
use super::params::{CompactionParams, DemParams, WallControlParams};
use super::timestep::{Stiffness, TimeStep};
use super::wall_contacts::{WallContacts, WallScene};
use super::walls::{Wall, WallMode, Walls};
use crate::packing::{Aabb, Packing};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;
use std::time::{Duration, Instant};

type V3 = Vector3<f64>;

/// Why the DEM stopped.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    #[error("iteration {iteration}: sphere {sphere} has a non-finite position or velocity")]
    NonFinite { iteration: u64, sphere: usize },
    #[error("no equilibrium after {iterations} iterations: unbalanced force {unbalanced:.3e} (tolerance {tolerance:.1e}), worst stress error {stress_error:.3e}")]
    NotConverged {
        iterations: u64,
        unbalanced: f64,
        tolerance: f64,
        stress_error: f64,
    },
    #[error("no converged equilibrium after {iterations} iterations: the strain still moved by {strain_motion:.3e} over the last half of the run (tolerance {strain_tolerance:.3e} = strain_tolerance × increment {increment:.3e}); unbalanced force {unbalanced:.3e}, worst stress error {stress_error:.3e}")]
    StrainNotConverged {
        iterations: u64,
        strain_motion: f64,
        strain_tolerance: f64,
        increment: f64,
        unbalanced: f64,
        stress_error: f64,
    },
}

/// Wall-clock time spent in each stage (rapier-style counters).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StageTimes {
    pub neighbors: Duration,
    pub forces: Duration,
    pub timestep: Duration,
    pub control: Duration,
    pub integration: Duration,
}

/// The DEM scene.
///
/// Sphere ids are `0..N` in packing order; the walls are `N..N+6` (xmin, xmax, ymin, ymax,
/// zmin, zmax), as everywhere in the project.
#[derive(Clone, Debug)]
pub struct Dem {
    pub params: DemParams,
    pub control: WallControlParams,
    sphere_material: FrictMat,
    wall_material: FrictMat,
    // spheres, struct of arrays
    pos: Vec<V3>,
    vel: Vec<V3>,
    ang_vel: Vec<V3>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    /// The integrator's mass and moment of inertia under density scaling (empty without).
    scaled_mass: Vec<f64>,
    scaled_inertia: Vec<f64>,
    force: Vec<V3>,
    torque: Vec<V3>,
    perm_force: Vec<V3>,
    perm_torque: Vec<V3>,
    /// False while no permanent force or torque was ever set on a sphere (then adding them,
    /// all +0.0, would change nothing and is skipped).
    perm_any: bool,
    /// Kinematic spheres (Yade's `blockedDOFs = 'xyzXYZ'`): they move with their velocity only.
    fixed: Vec<bool>,
    /// The internal sphere order (spatially coherent, for the caches) and the sphere ids.
    order: SphereOrder,
    /// The six walls, their control and the compaction.
    walls: Walls,
    /// Sphere–sphere pairs in the Verlet list, with their contacts.
    pairs: SpherePairs,
    /// Sphere–wall pairs in the Verlet list, with their contacts.
    wall_contacts: WallContacts,
    verlet: Verlet,
    timestep: TimeStep,
    iter: u64,
    time: f64,
    pub times: StageTimes,
}

/// When the Verlet lists are rebuilt: the skin, the spheres and walls at the last rebuild,
/// and bounds of how far they have moved (or grown) since.
#[derive(Clone, Debug, Default)]
struct Verlet {
    skin: f64,
    ref_pos: Vec<V3>,
    ref_radius: Vec<f64>,
    /// max_b (r_b − r_ref_b), at least 0 (radii change only in `grow_particles`).
    growth_since_rebuild: f64,
    ref_wall: [f64; 6],
    /// Upper bound of max_b (|x_b − x_ref| + r_b − r_ref).
    max_move: f64,
    /// Motion accumulator of the sphere pairs (see `SpherePairs::step_serial`): per step the
    /// largest |v| dt with round-off, plus any radius growth.
    motion: f64,
    /// Largest coordinate magnitude a sphere can have before the next rebuild (for the
    /// round-off of a position update).
    coord_scale: f64,
    needs_rebuild: bool,
    rebuilds: u64,
}

impl Dem {
    /// A scene with the packing's spheres at rest inside the walls of `bbox`.
    pub fn new(
        packing: &Packing,
        bbox: &Aabb,
        sphere_material: FrictMat,
        wall_material: FrictMat,
        params: DemParams,
    ) -> Result<Dem, DemError> {
        let n = packing.len();
        if n == 0 {
            return Err(DemError::InvalidScene("no sphere".into()));
        }
        for a in 0..3 {
            if !is_positive(bbox.max[a] - bbox.min[a]) {
                return Err(DemError::InvalidScene(format!(
                    "box axis {a}: max {} must exceed min {}",
                    bbox.max[a], bbox.min[a]
                )));
            }
        }
        if !is_positive(sphere_material.density) || !is_positive(sphere_material.young) {
            return Err(DemError::InvalidScene(
                "sphere material needs density > 0 and young > 0".into(),
            ));
        }
        if !is_positive(wall_material.young) {
            return Err(DemError::InvalidScene(
                "wall material needs young > 0".into(),
            ));
        }
        // the spheres in their internal (Morton) order
        let order = SphereOrder::morton(&packing.centers);
        let radius = order.to_internal(&packing.radii);
        let centers = order.to_internal(&packing.centers);
        // utils.sphere: V = 4/3 π r³, m = ρ V, I = 2/5 m r²
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * sphere_material.density)
            .collect();
        let inertia: Vec<f64> = radius
            .iter()
            .zip(&mass)
            .map(|(r, m)| 2.0 / 5.0 * m * r * r)
            .collect();
        let timestep = TimeStep::new(&params, &radius, &sphere_material);
        let scaled = |v: &Vec<f64>| {
            if params.density_scaling {
                v.clone()
            } else {
                Vec::new()
            }
        };
        let (scaled_mass, scaled_inertia) = (scaled(&mass), scaled(&inertia));
        Ok(Dem {
            params,
            control: WallControlParams::default(),
            sphere_material,
            wall_material,
            pos: centers,
            vel: vec![V3::zeros(); n],
            ang_vel: vec![V3::zeros(); n],
            radius,
            scaled_mass,
            scaled_inertia,
            mass,
            inertia,
            force: vec![V3::zeros(); n],
            torque: vec![V3::zeros(); n],
            perm_force: vec![V3::zeros(); n],
            perm_torque: vec![V3::zeros(); n],
            perm_any: false,
            fixed: vec![false; n],
            order,
            walls: Walls::new(bbox),
            pairs: SpherePairs::default(),
            wall_contacts: WallContacts::default(),
            verlet: Verlet {
                needs_rebuild: true,
                ..Verlet::default()
            },
            timestep,
            iter: 0,
            time: 0.0,
            times: StageTimes::default(),
        })
    }

    // ---------------------------------------------------------------- accessors

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when the scene has no sphere (never, by construction).
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Sphere centres, by id.
    pub fn positions(&self) -> Vec<V3> {
        self.order.to_ids(&self.pos)
    }
    /// Centre of sphere `id`.
    pub fn position(&self, id: usize) -> V3 {
        self.pos[self.order.internal(id)]
    }
    /// Sphere velocities, by id.
    pub fn velocities(&self) -> Vec<V3> {
        self.order.to_ids(&self.vel)
    }
    pub fn angular_velocities(&self) -> Vec<V3> {
        self.order.to_ids(&self.ang_vel)
    }
    pub fn radii(&self) -> Vec<f64> {
        self.order.to_ids(&self.radius)
    }
    pub fn masses(&self) -> Vec<f64> {
        self.order.to_ids(&self.mass)
    }
    /// Total force on each sphere at the last step (contacts + permanent force), by id.
    pub fn forces(&self) -> Vec<V3> {
        self.order.to_ids(&self.force)
    }
    pub fn torques(&self) -> Vec<V3> {
        self.order.to_ids(&self.torque)
    }
    pub fn walls(&self) -> &[Wall; 6] {
        self.walls.walls()
    }
    pub fn iteration(&self) -> u64 {
        self.iter
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn dt(&self) -> f64 {
        self.timestep.dt()
    }
    pub fn sphere_material(&self) -> &FrictMat {
        &self.sphere_material
    }
    /// Times the Verlet list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.verlet.rebuilds
    }
    /// Number of sphere–sphere and sphere–wall pairs in the Verlet list.
    pub fn pair_counts(&self) -> (usize, usize) {
        (self.pairs.len(), self.wall_contacts.len())
    }
    /// The current packing (centres and radii).
    pub fn to_packing(&self) -> Packing {
        Packing::new(self.positions(), self.radii())
    }
    /// The box between the walls.
    pub fn bbox(&self) -> Aabb {
        self.walls.bbox()
    }
    /// Wall plane coordinates in id order.
    pub fn wall_positions(&self) -> [f64; 6] {
        self.walls.positions()
    }
    /// Box sides (width, height, depth) between the walls.
    pub fn box_size(&self) -> [f64; 3] {
        self.walls.size()
    }
    /// Logarithmic strain per axis `ln(L/L0)` (Yade's `triax.strain`, extension positive).
    pub fn strain(&self) -> [f64; 3] {
        self.walls.strain()
    }
    /// Take the current box as the strain reference.
    pub fn reset_strain_reference(&mut self) {
        self.walls.reset_strain_reference();
    }
    /// Normal stress on wall `k` (Yade's `triax.stress(k)` component along the wall's axis;
    /// negative = compression), from the wall force including its permanent force.
    pub fn wall_stress(&self, k: usize) -> f64 {
        self.walls.stress(k)
    }
    /// Mean of the six wall stresses (Yade's `triax.meanStress`).
    pub fn mean_stress(&self) -> f64 {
        self.walls.mean_stress()
    }
    /// Largest relative error of the stress targets: every stress-controlled wall, and the
    /// compaction goal on the mean stress. 0 when there is none.
    pub fn stress_error(&self) -> f64 {
        self.walls.stress_error()
    }
    /// Total sphere volume (overlaps not corrected).
    pub fn solid_volume(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }
    /// `(V_box − V_spheres)/V_box`, Yade's `triax.porosity`.
    pub fn porosity(&self) -> f64 {
        let s = self.box_size();
        let v = s[0] * s[1] * s[2];
        (v - self.solid_volume()) / v
    }
    /// Number of active contacts (sphere–sphere, sphere–wall).
    pub fn contact_counts(&self) -> (usize, usize) {
        (self.pairs.active_count(), self.wall_contacts.active_count())
    }
    /// Active sphere–sphere contacts: ids `(a, b)`, `a < b`, and the state seen from `a` as
    /// body 1 (normal from `a` to `b`; shear force the one acting on `b`'s side as Yade's).
    pub fn sphere_contacts(&self) -> impl Iterator<Item = ((u32, u32), ContactState)> + '_ {
        self.pairs.contacts().map(|((i, j), c)| {
            let (a, b) = (self.order.id(i as usize), self.order.id(j as usize));
            if a < b {
                ((a, b), c)
            } else {
                let mut f = c;
                f.normal = -f.normal;
                f.shear_force = -f.shear_force;
                ((b, a), f)
            }
        })
    }
    /// Active sphere–wall contacts: (sphere id, wall k) and state (the wall is body 1).
    pub fn wall_contacts(&self) -> impl Iterator<Item = ((u32, u8), ContactState)> + '_ {
        self.wall_contacts
            .contacts()
            .map(|((i, k), c)| ((self.order.id(i as usize), k), *c))
    }

    /// Yade's `unbalancedForce()`: mean over spheres of |F + m g| divided by the mean over
    /// contacts of |Fn + Fs|, at the last computed step. Infinite without contacts.
    pub fn unbalanced_force(&self) -> f64 {
        let g = V3::from(self.params.gravity);
        let mut n = 0usize;
        let mut sum_body = 0.0;
        for ((f, m), fixed) in self.force.iter().zip(&self.mass).zip(&self.fixed) {
            if !fixed {
                sum_body += (f + g * *m).norm();
                n += 1;
            }
        }
        // one running sum over the sphere contacts (in pair order), then the wall contacts
        let mut sum_contact = 0.0;
        let mut count = 0usize;
        let norms = self.pairs.force_norms();
        for f in norms.chain(self.wall_contacts.force_norms()) {
            sum_contact += f;
            count += 1;
        }
        if count == 0 || sum_contact == 0.0 {
            return f64::INFINITY;
        }
        (sum_body / n as f64) / (sum_contact / count as f64)
    }

    // ---------------------------------------------------------------- set-up

    /// Density scaling for quasi-static runs (Yade's `densityScaling` idea, with a fixed
    /// factor): every sphere's density is multiplied by `(r_max/r)²`, so its mass (and
    /// inertia) goes from ∝ r³ to ∝ r·r_max², and every sphere, whatever its size, has the
    /// critical time step of the largest one (`√(m/k)` with `k ∝ r`). A static equilibrium does
    /// not depend on the masses; only the path to it does. Without it the time step of a wide
    /// PSD is set by the smallest spheres (∝ r_min) and a small sphere that starts touching
    /// between two time-step updates can make the step unstable. Call before the first step.
    pub fn scale_density_to_largest(&mut self) {
        let r_max = self.radius.iter().cloned().fold(0.0, f64::max);
        for i in 0..self.len() {
            let f = (r_max / self.radius[i]).powi(2);
            self.mass[i] *= f;
            self.inertia[i] *= f;
        }
        self.timestep = TimeStep::new(&self.params, &[r_max], &self.sphere_material);
    }

    /// Permanent force on body `id` (sphere `0..N` or wall `N..N+6`), added at every step until
    /// changed (Yade's `O.forces.setPermF`).
    pub fn set_permanent_force(&mut self, id: usize, f: V3) {
        let n = self.len();
        if id < n {
            let k = self.order.internal(id);
            self.perm_force[k] = f;
            self.perm_any = true;
        } else {
            self.walls.set_permanent_force(id - n, f);
        }
    }
    /// Permanent torque on sphere `id` (walls do not rotate).
    pub fn set_permanent_torque(&mut self, id: usize, t: V3) {
        let k = self.order.internal(id);
        self.perm_torque[k] = t;
        self.perm_any = true;
    }
    /// Remove every permanent force and torque.
    pub fn clear_permanent_forces(&mut self) {
        self.perm_force.iter_mut().for_each(|f| *f = V3::zeros());
        self.perm_torque.iter_mut().for_each(|f| *f = V3::zeros());
        self.perm_any = false;
        self.walls.clear_permanent_forces();
    }
    /// Set how wall `k` (0..6) moves.
    pub fn set_wall_mode(&mut self, k: usize, mode: WallMode) {
        self.walls.set_mode(k, mode);
    }
    /// Oedometer conditions along `axis`: lateral walls and the min wall fixed, the max wall
    /// servo-controlled to `goal` (Yade's sign: negative = compression).
    pub fn set_oedometer(&mut self, axis: usize, goal: f64) {
        for k in 0..6 {
            self.walls.set_mode(k, WallMode::Fixed);
        }
        self.walls.set_mode(2 * axis + 1, WallMode::Stress(goal));
    }
    /// All six walls servo-controlled to the same stress.
    pub fn set_isotropic_stress(&mut self, goal: f64) {
        for k in 0..6 {
            self.walls.set_mode(k, WallMode::Stress(goal));
        }
    }
    /// Start internal compaction (walls fixed, radii grow toward the goal mean stress).
    pub fn start_compaction(&mut self, params: CompactionParams) {
        self.walls.start_compaction(params);
    }
    /// Stop internal compaction (radii stay as they are).
    pub fn stop_compaction(&mut self) {
        self.walls.stop_compaction();
    }
    /// Friction angle of the spheres and of every existing contact, `tan(min(φ_s, φ_other))`
    /// (Yade's `setContactFriction`).
    pub fn set_contact_friction(&mut self, angle: f64) {
        self.sphere_material.friction_angle = angle;
        let t_ss = angle.tan();
        let t_sw = angle.min(self.wall_material.friction_angle).tan();
        self.pairs.set_tan_phi(t_ss);
        self.wall_contacts.set_tan_phi(t_sw);
    }
    /// Make sphere `id` kinematic (`true`: all degrees of freedom blocked, it moves with the
    /// velocity it is given and is left out of the unbalanced force and the time step) or free.
    pub fn set_sphere_fixed(&mut self, id: usize, fixed: bool) {
        let k = self.order.internal(id);
        self.fixed[k] = fixed;
    }
    /// Set a sphere's velocity and angular velocity (tests, imposed kinematics).
    pub fn set_sphere_velocity(&mut self, id: usize, vel: V3, ang_vel: V3) {
        let k = self.order.internal(id);
        self.vel[k] = vel;
        self.ang_vel[k] = ang_vel;
    }
    /// Scale every sphere radius by `m` with Yade's `growParticles` bookkeeping
    /// (mass × m³, inertia × m⁵, existing contacts' kn and ks × m).
    pub fn grow_particles(&mut self, m: f64) {
        let m3 = m * m * m;
        let m5 = m3 * m * m;
        let mut growth: f64 = 0.0;
        let mut since_rebuild: f64 = 0.0;
        let has_ref = self.verlet.ref_radius.len() == self.len();
        for i in 0..self.len() {
            let r = self.radius[i];
            self.radius[i] *= m;
            growth = growth.max(self.radius[i] - r);
            if has_ref {
                since_rebuild = since_rebuild.max(self.radius[i] - self.verlet.ref_radius[i]);
            }
            self.mass[i] *= m3;
            self.inertia[i] *= m5;
            if let (Some(sm), Some(si)) =
                (self.scaled_mass.get_mut(i), self.scaled_inertia.get_mut(i))
            {
                *sm *= m3;
                *si *= m5;
            }
        }
        // a pair's gap closes by at most twice the largest growth (with margin for round-off)
        self.verlet.motion += growth * (1.0 + 1e-12);
        self.verlet.growth_since_rebuild = since_rebuild;
        self.pairs.scale_stiffness(m);
        self.wall_contacts.scale_stiffness(m);
    }

    // ---------------------------------------------------------------- running

    fn parallel(&self) -> bool {
        self.len() >= self.params.parallel_min_spheres
    }

    /// Run `n` iterations.
    ///
    /// On the parallel path the iterations run on a worker thread of rayon's pool (inside
    /// `rayon::scope`), so each step's parallel parts are shared with the other workers
    /// without this thread handing every one of them to the pool and sleeping until it is
    /// done. The results are the same either way.
    pub fn run(&mut self, n: u64) {
        if self.parallel() && rayon::current_thread_index().is_none() {
            rayon::scope(|_| self.run(n));
            return;
        }
        for _ in 0..n {
            self.step();
        }
    }

    /// An error if a sphere's position or velocity is not finite.
    pub(super) fn check_finite(&self) -> Result<(), DemError> {
        for (i, (p, v)) in self.pos.iter().zip(&self.vel).enumerate() {
            if !(p.iter().all(|x| x.is_finite()) && v.iter().all(|x| x.is_finite())) {
                return Err(DemError::NonFinite {
                    iteration: self.iter,
                    sphere: i,
                });
            }
        }
        Ok(())
    }

    /// One DEM iteration.
    pub fn step(&mut self) {
        let t0 = Instant::now();
        if self.verlet.needs_rebuild {
            self.rebuild_neighbors();
        }
        let t1 = Instant::now();
        self.compute_forces();
        let t2 = Instant::now();
        if self.timestep.due(&self.params, self.iter) {
            self.update_timestep();
        }
        let t3 = Instant::now();
        self.apply_control();
        let t4 = Instant::now();
        self.integrate();
        let t5 = Instant::now();
        self.iter += 1;
        self.time += self.timestep.dt();
        self.times.neighbors += t1 - t0;
        self.times.forces += t2 - t1;
        self.times.timestep += t3 - t2;
        self.times.control += t4 - t3;
        self.times.integration += t5 - t4;
    }

    // ---------------------------------------------------------------- 1. detection

    #[inline(never)]
    fn rebuild_neighbors(&mut self) {
        let r_min = self.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let parallel = self.parallel();
        let v = &mut self.verlet;
        v.skin = self.params.skin_factor * r_min;
        let keys = sphere_pairs(&self.pos, &self.radius, v.skin, parallel);
        self.pairs.rebuild(keys, &self.pos, &self.radius, v.motion);
        v.coord_scale = self.pos.iter().map(|x| x.amax()).fold(0.0, f64::max) + v.skin;
        let planes = self.walls.planes();
        self.wall_contacts
            .rebuild(&self.pos, &self.radius, &planes, v.skin);
        v.ref_pos = self.pos.clone();
        v.ref_radius = self.radius.clone();
        v.growth_since_rebuild = 0.0;
        v.ref_wall = self.walls.positions();
        v.max_move = 0.0;
        v.needs_rebuild = false;
        v.rebuilds += 1;
    }

    // ---------------------------------------------------------------- 2. forces

    /// Contact forces and torques of this step per sphere and wall, and the walls' permanent
    /// forces (the spheres' are added by the integrator, which reads the sums anyway).
    ///
    /// Sphere contacts first ([`SpherePairs`]: in pair order, on the serial and the parallel
    /// path alike, so both give the same bits), then the wall contacts in (sphere, wall) order
    /// ([`WallContacts::step`]), their forces on the walls summed in that order.
    #[inline(never)]
    fn compute_forces(&mut self) {
        let dt = self.timestep.dt();
        let parallel = self.parallel();
        let bodies = Bodies::new(&self.pos, &self.radius, &self.vel, &self.ang_vel);
        let (force, torque) = (&mut self.force, &mut self.torque);
        let (material, motion) = (&self.sphere_material, self.verlet.motion);
        if parallel {
            self.pairs
                .step_parallel(&bodies, dt, material, motion, force, torque);
        } else {
            force.iter_mut().for_each(|f| *f = V3::zeros());
            torque.iter_mut().for_each(|t| *t = V3::zeros());
            self.pairs
                .step_serial(&bodies, dt, material, motion, force, torque);
        }
        let scene = WallScene {
            pos: &self.pos,
            vel: &self.vel,
            ang_vel: &self.ang_vel,
            radius: &self.radius,
            planes: self.walls.planes(),
            sphere_material: self.sphere_material,
            wall_material: self.wall_material,
            dt,
        };
        let on_walls = self.wall_contacts.step(&scene, parallel, force, torque);
        self.walls.set_forces(on_walls);
    }

    // ---------------------------------------------------------------- 3. time step

    /// The global-stiffness time step ([`TimeStep::update`]) from the loaded contacts: the
    /// sphere contacts in pair order (each for its two spheres), then the wall contacts.
    #[inline(never)]
    fn update_timestep(&mut self) {
        let mut k = Stiffness::new(self.len());
        for (i, j, c) in self.pairs.loaded() {
            let normal = V3::from(c.normal);
            k.add(i, &normal, &c.phys, self.radius[i]);
            k.add(j, &normal, &c.phys, self.radius[j]);
        }
        for (i, _, c) in self.wall_contacts.loaded() {
            k.add(i, &c.normal, &c.phys, self.radius[i]);
        }
        let (mass, inertia, fixed) = (&self.mass, &self.inertia, &self.fixed);
        self.timestep.update(&self.params, &k, mass, inertia, fixed);
        if self.params.density_scaling {
            self.timestep.scaled_inertia(
                &self.params,
                &k,
                (mass, inertia),
                fixed,
                (&mut self.scaled_mass, &mut self.scaled_inertia),
            );
        }
    }

    // ---------------------------------------------------------------- 4. control

    /// The walls' control ([`Walls::control`], with the wall stiffness of the loaded wall
    /// contacts), and the radius growth of a compaction.
    fn apply_control(&mut self) {
        let contacts = &self.wall_contacts;
        let (iter, dt) = (self.iter, self.timestep.dt());
        let growth = self
            .walls
            .control(&self.control, iter, dt, || contacts.stiffness());
        if let Some(m) = growth {
            self.grow_particles(m);
        }
    }

    // ---------------------------------------------------------------- 5. integration

    /// `NewtonIntegrator` for free spheres: `a = F/m + g`, then Cundall's damping per component
    /// `a_k ← a_k (1 − d·sign(a_k (v_k + ½ dt a_k)))` (v is the half-step velocity, so
    /// `v + ½ dt a` estimates the on-step velocity); `v += dt a`, `x += dt v`; the same for
    /// rotations with the angular velocity. Walls move with their velocity.
    #[inline(never)]
    fn integrate(&mut self) {
        let dt = self.timestep.dt();
        let constants = Leapfrog {
            dt,
            damping: self.params.damping,
            gravity: self.params.gravity,
        };
        let s = Spheres {
            pos: self.pos.as_mut_ptr(),
            vel: self.vel.as_mut_ptr(),
            ang_vel: self.ang_vel.as_mut_ptr(),
            force: self.force.as_mut_ptr(),
            torque: self.torque.as_mut_ptr(),
            perm: self.perm_any,
            perm_force: self.perm_force.as_ptr(),
            perm_torque: self.perm_torque.as_ptr(),
            mass: if self.params.density_scaling {
                self.scaled_mass.as_ptr()
            } else {
                self.mass.as_ptr()
            },
            inertia: if self.params.density_scaling {
                self.scaled_inertia.as_ptr()
            } else {
                self.inertia.as_ptr()
            },
            ref_pos: self.verlet.ref_pos.as_ptr(),
            fixed: self.fixed.as_ptr(),
        };
        let n = self.len();
        const RUN: usize = 1024;
        // SAFETY: every array holds n spheres, and each run of spheres is integrated once, by
        // one task
        let run = |k: usize| unsafe {
            let lo = k * RUN;
            integrate_range(&constants, &s, lo, n.min(lo + RUN))
        };
        let maxima = if self.parallel() {
            (0..n.div_ceil(RUN))
                .into_par_iter()
                .map(run)
                .reduce(RunMaxima::default, RunMaxima::max)
        } else {
            (0..n.div_ceil(RUN))
                .map(run)
                .fold(RunMaxima::default(), RunMaxima::max)
        };
        let v = &mut self.verlet;
        // an upper bound of max_b (|Δx_b| + Δr_b)
        let max_move = maxima.dx2.sqrt() + v.growth_since_rebuild;
        // |Δx| ≤ |v| dt (1 + 2u) + √3 u |x| per sphere and step (u = 2⁻⁵³)
        v.motion += maxima.v2.sqrt() * dt * (1.0 + 1e-12) + 1e-15 * v.coord_scale;
        let wall_move = self.walls.advance(dt, &v.ref_wall);
        v.max_move = max_move;
        if 2.0 * max_move >= v.skin || max_move + wall_move >= v.skin {
            v.needs_rebuild = true;
        }
    }
}

/// `x > 0` (false for NaN).
fn is_positive(x: f64) -> bool {
    x > 0.0
}
