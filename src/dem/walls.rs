//! The six walls of the box and their control, Yade's `TriaxialStressController`: per wall a
//! mode (fixed, velocity, stress servo, strain rate), the wall stiffness the servo divides by,
//! the stresses and strains of the box, and internal compaction (walls still, radii grown
//! toward a mean stress).
//!
//! This module owns the walls' state and the control law; it must not touch the spheres:
//! compaction only says by which factor the radii grow ([`Walls::control`]), and the engine
//! grows them. The walls' contacts with the spheres are `wall_contacts.rs`'s.

use super::contact::WallPlane;
use super::params::{CompactionParams, WallControlParams};
use crate::packing::Aabb;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// How a wall moves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallMode {
    /// Does not move (Yade: `wall_*_activated = False`).
    Fixed,
    /// Moves along its axis at this velocity.
    Velocity(f64),
    /// Servo-controlled to this normal stress, Yade's sign (negative = compression), as
    /// `TriaxialStressController::controlExternalStress`.
    Stress(f64),
    /// Servo-controlled to this strain rate of its axis (Yade's `stressMask` bit off).
    StrainRate(f64),
}

/// One of the six walls, id `N + k` with k in the order xmin, xmax, ymin, ymax, zmin, zmax.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    pub plane: WallPlane,
    pub mode: WallMode,
    /// Force on the wall from the spheres this step, plus its permanent force.
    pub force: V3,
    pub perm_force: V3,
    /// Sum of `kn` of the wall's loaded contacts (updated every `stiffness_interval`).
    pub stiffness: f64,
    previous_translation: f64,
}

/// Axis and inward normal sign of wall `k`.
pub(super) fn axis_sign(k: usize) -> (usize, f64) {
    (k / 2, if k.is_multiple_of(2) { 1.0 } else { -1.0 })
}

#[derive(Clone, Copy, Debug)]
struct CompactionState {
    params: CompactionParams,
    max_multiplier: f64,
}

/// The six walls, in id order, the compaction if one runs, and the strain reference.
#[derive(Clone, Debug)]
pub(super) struct Walls {
    walls: [Wall; 6],
    compaction: Option<CompactionState>,
    ref_size: [f64; 3],
}

impl Walls {
    /// Fixed walls on the faces of `bbox`, which is the strain reference.
    pub fn new(bbox: &Aabb) -> Walls {
        let walls = std::array::from_fn(|k| {
            let (axis, inward) = axis_sign(k);
            Wall {
                plane: WallPlane {
                    axis,
                    inward,
                    position: if inward > 0.0 {
                        bbox.min[axis]
                    } else {
                        bbox.max[axis]
                    },
                    velocity: 0.0,
                },
                mode: WallMode::Fixed,
                force: V3::zeros(),
                perm_force: V3::zeros(),
                stiffness: 0.0,
                previous_translation: 0.0,
            }
        });
        let mut walls = Walls {
            walls,
            compaction: None,
            ref_size: [0.0; 3],
        };
        walls.reset_strain_reference();
        walls
    }

    pub fn walls(&self) -> &[Wall; 6] {
        &self.walls
    }

    pub fn planes(&self) -> [WallPlane; 6] {
        self.walls.map(|w| w.plane)
    }

    /// The box between the walls.
    pub fn bbox(&self) -> Aabb {
        let mut min = [0.0; 3];
        let mut max = [0.0; 3];
        for a in 0..3 {
            min[a] = self.walls[2 * a].plane.position;
            max[a] = self.walls[2 * a + 1].plane.position;
        }
        Aabb { min, max }
    }

    /// Wall plane coordinates in id order.
    pub fn positions(&self) -> [f64; 6] {
        std::array::from_fn(|k| self.walls[k].plane.position)
    }

    /// Box sides (width, height, depth) between the walls.
    pub fn size(&self) -> [f64; 3] {
        std::array::from_fn(|a| {
            self.walls[2 * a + 1].plane.position - self.walls[2 * a].plane.position
        })
    }

    /// Logarithmic strain per axis `ln(L/L0)` (Yade's `triax.strain`, extension positive).
    pub fn strain(&self) -> [f64; 3] {
        let s = self.size();
        std::array::from_fn(|a| (s[a] / self.ref_size[a]).ln())
    }

    /// Take the current box as the strain reference.
    pub fn reset_strain_reference(&mut self) {
        self.ref_size = self.size();
    }

    /// Normal stress on wall `k` (Yade's `triax.stress(k)` component along the wall's axis;
    /// negative = compression), from the wall force including its permanent force.
    pub fn stress(&self, k: usize) -> f64 {
        let (axis, inward) = axis_sign(k);
        let s = self.size();
        let area = s[(axis + 1) % 3] * s[(axis + 2) % 3];
        inward * self.walls[k].force[axis] / area
    }

    /// Mean of the six wall stresses (Yade's `triax.meanStress`).
    pub fn mean_stress(&self) -> f64 {
        (0..6).map(|k| self.stress(k)).sum::<f64>() / 6.0
    }

    /// Largest relative error of the stress targets: every stress-controlled wall, and the
    /// compaction goal on the mean stress. 0 when there is none.
    pub fn stress_error(&self) -> f64 {
        let mut e: f64 = 0.0;
        if let Some(c) = &self.compaction {
            e = e.max(((c.params.goal - self.mean_stress()) / c.params.goal).abs());
        } else {
            for k in 0..6 {
                if let WallMode::Stress(goal) = self.walls[k].mode {
                    if goal != 0.0 {
                        e = e.max(((goal - self.stress(k)) / goal).abs());
                    }
                }
            }
        }
        e
    }

    /// Set how wall `k` (0..6) moves.
    pub fn set_mode(&mut self, k: usize, mode: WallMode) {
        self.walls[k].mode = mode;
    }

    /// Permanent force on wall `k`.
    pub fn set_permanent_force(&mut self, k: usize, f: V3) {
        self.walls[k].perm_force = f;
    }

    /// Remove the walls' permanent forces.
    pub fn clear_permanent_forces(&mut self) {
        for w in &mut self.walls {
            w.perm_force = V3::zeros();
        }
    }

    /// Start internal compaction (walls still, radii grow toward the goal mean stress).
    pub fn start_compaction(&mut self, params: CompactionParams) {
        self.compaction = Some(CompactionState {
            max_multiplier: params.max_multiplier,
            params,
        });
    }

    /// Stop internal compaction.
    pub fn stop_compaction(&mut self) {
        self.compaction = None;
    }

    /// The walls' forces of this step: `contact[k]` from the spheres, plus the permanent force.
    pub fn set_forces(&mut self, contact: [V3; 6]) {
        for (w, f) in self.walls.iter_mut().zip(contact) {
            w.force = f + w.perm_force;
        }
    }

    /// `TriaxialStressController` at iteration `iter`: the wall stiffness from `stiffness()`
    /// (per wall the sum of `kn` of its loaded contacts) every `stiffness_interval` iterations
    /// and during the first 100; then either compaction (walls still; every `interval`
    /// iterations, the factor by which every radius is to grow, returned) or the walls'
    /// velocities by their modes, the stress servo moving a wall by the stiffness-estimated
    /// correction capped at `max_vel`, damped by `stress_damping` and smoothed over the steps.
    #[inline(never)]
    pub fn control(
        &mut self,
        control: &WallControlParams,
        iter: u64,
        dt: f64,
        stiffness: impl FnOnce() -> [f64; 6],
    ) -> Option<f64> {
        let size = self.size();
        if iter.is_multiple_of(control.stiffness_interval) || iter < 100 {
            for (w, k) in self.walls.iter_mut().zip(stiffness()) {
                w.stiffness = k;
            }
        }
        if let Some(mut comp) = self.compaction {
            for w in &mut self.walls {
                w.plane.velocity = 0.0;
            }
            if !iter.is_multiple_of(comp.params.interval) {
                return None;
            }
            let mean = self.mean_stress();
            let goal = comp.params.goal;
            if goal.abs() <= mean.abs() {
                comp.max_multiplier = comp.params.final_max_multiplier;
            }
            let m = if mean == 0.0 {
                comp.max_multiplier
            } else if goal < 0.0 {
                1.0 + (goal - mean) / goal * (comp.max_multiplier - 1.0)
            } else {
                1.0 + (mean - goal) / goal * (comp.max_multiplier - 1.0)
            };
            self.compaction = Some(comp);
            return Some(m);
        }
        let total = size[0] + size[1] + size[2];
        for k in 0..6 {
            let (axis, inward) = axis_sign(k);
            let w = &mut self.walls[k];
            match w.mode {
                WallMode::Fixed => w.plane.velocity = 0.0,
                WallMode::Velocity(v) => w.plane.velocity = v,
                WallMode::StrainRate(rate) => {
                    let target = -inward * 0.5 * rate * size[axis];
                    w.plane.velocity +=
                        (target - w.plane.velocity) * (1.0 - control.strain_damping);
                }
                WallMode::Stress(goal) => {
                    let area = size[(axis + 1) % 3] * size[(axis + 2) % 3];
                    let max_vel = 3.0 * size[axis] / total * control.max_vel;
                    let mut t = inward * w.force[axis] - goal * area;
                    if t != 0.0 {
                        if w.stiffness != 0.0 {
                            t /= w.stiffness;
                            t = t.abs().min(max_vel * dt) * t.signum();
                        } else {
                            t = max_vel * t.signum() * dt;
                        }
                    }
                    w.previous_translation =
                        (1.0 - control.stress_damping) * t * inward + 0.8 * w.previous_translation;
                    w.plane.velocity = w.previous_translation / dt;
                }
            }
        }
        None
    }

    /// Move every wall by its velocity over `dt`; returns the largest distance of a wall from
    /// its position in `reference`.
    pub fn advance(&mut self, dt: f64, reference: &[f64; 6]) -> f64 {
        let mut moved: f64 = 0.0;
        for (k, w) in self.walls.iter_mut().enumerate() {
            w.plane.position += w.plane.velocity * dt;
            moved = moved.max((w.plane.position - reference[k]).abs());
        }
        moved
    }
}
