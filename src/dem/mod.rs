//! The discrete element method (DEM) for the deformable skeleton: spheres and six axis-aligned
//! walls, Yade's Cundall–Strack linear elastic–plastic contact law, leapfrog integration with
//! Cundall damping, a global-stiffness time step, wall servo-control (fixed, velocity, stress,
//! strain rate) and internal compaction by radius growth.
//!
//! This module owns the mechanics only: it takes a [`Packing`](crate::packing::Packing) and a
//! box, applies whatever permanent forces a caller sets (fluid forces from the drainage, for
//! example), and brings the skeleton to equilibrium. It knows nothing of pores or fluids, and
//! it does not generate packings (that is [`crate::pack`], which drives it). Of the rest of the
//! crate it imports only the plain types of [`crate::packing`].
//!
//! What is Yade's, and where (Yade 2020 trunk / 2023.02a):
//! - contact physics: `Ip2_FrictMat_FrictMat_FrictPhys` ([`material::contact_physics`]);
//! - contact geometry: `Ig2_Sphere_Sphere_ScGeom` (ratcheting-free relative velocity),
//!   `Ig2_Box_Sphere_ScGeom` (walls as zero-thickness boxes), `ScGeom::precompute` and
//!   `ScGeom::rotate` ([`contact`]);
//! - contact law: `Law2_ScGeom_FrictPhys_CundallStrack` ([`contact::cundall_strack`]; for the
//!   sphere–sphere contacts, run four at a time in `contact_lanes.rs` with the arithmetic of
//!   [`contact::sphere_sphere_step`], over the pair list of `pairs.rs`, split for threads in
//!   `parallel.rs`; the sphere–wall contacts in `wall_contacts.rs`);
//! - integration: `NewtonIntegrator` with its second-order Cundall damping (`integrate.rs`);
//! - time step: `GlobalStiffnessTimeStepper` (`timestep.rs`);
//! - walls and compaction: `TriaxialStressController` (`walls.rs`);
//! - equilibrium: `Shop::unbalancedForce` ([`Dem::unbalanced_force`]); Yade's scripts'
//!   check every 1000 iterations, and a criterion of our own on the box strain
//!   (`equilibrium.rs`).
//!
//! `engine.rs` holds the scene ([`Dem`]) and runs these stages in Yade's engine order.
//!
//! Differences, each deliberate: walls are half-spaces (Yade's boxes are finite, 1.5× the
//! sample, which is the same while every sphere centre projects onto the face); sphere
//! orientations are not integrated (nothing in this contact law reads them); every body's force
//! sum runs in pair order, on the serial and the parallel path alike, so results are
//! bit-identical on either path and any number of threads; spheres are stored in Morton order
//! internally (ids in the API are always packing-file order).
//!
//! For the coupled drainage: [`Dem::set_permanent_force`] (spheres `0..N`, walls `N..N+6`),
//! [`Dem::set_oedometer`] (or [`Dem::set_wall_mode`] per wall, e.g. `StrainRate(0.0)` for
//! Yade's "activated" lateral walls), [`Dem::run_until_equilibrium`], then
//! [`Dem::wall_positions`], [`Dem::strain`], [`Dem::wall_stress`], [`Dem::positions`].

pub mod contact;
mod contact_lanes;
mod engine;
mod equilibrium;
mod integrate;
mod lanes;
pub mod material;
mod neighbors;
mod ordering;
mod pairs;
mod parallel;
pub mod params;
mod timestep;
mod wall_contacts;
mod walls;

pub use contact::{ContactForce, ContactState, Kinematics, ScGeom, WallPlane};
pub use engine::{Dem, DemError, StageTimes};
pub use equilibrium::{EquilibriumReport, StrainHint};
pub use material::{contact_physics, ContactPhysics, FrictMat};
pub use params::{
    CompactionParams, DemParams, Equilibrium, EquilibriumMode, WallControlParams,
    DEFAULT_SAMPLE_INTERVAL, DEFAULT_STRAIN_TOLERANCE,
};
pub use walls::{Wall, WallMode};
