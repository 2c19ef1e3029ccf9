//! twophase: the two-phase pore-scale finite-volume method (2PFV) for quasi-static primary
//! drainage in sphere packings, with a `yade` fidelity profile that reproduces Yade 2023.02a's
//! `TwoPhaseFlowEngine` pore by pore and an `exact` profile that does the method right.
//!
//! The pipeline runs one way: packing → triangulation → network → drainage → forces → DEM →
//! output; `compare` puts two results directories side by side.

pub mod check;
pub mod compare;
pub mod coupling;
pub mod dem;
pub mod drainage;
pub mod forces;
pub mod geometry;
pub mod method;
pub mod network;
pub mod output;
pub mod pack;
pub mod packing;
pub mod pipeline;
mod prefetch;
pub mod profile;
pub mod scene;
pub mod study;
pub mod triangulation;
pub mod walls;
