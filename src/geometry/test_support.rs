//! Shared helpers of the exact-kernel tests: vertices and a small deterministic generator.

use super::{CellVertex, Vec3};
use crate::walls::WallSphere;

pub(crate) fn sphere(c: Vec3, r: f64) -> CellVertex {
    CellVertex::Sphere {
        center: c,
        radius: r,
    }
}

/// A wall plane as Yade places it: the far sphere of radius `far` behind the plane.
pub(crate) fn wall_far(axis: usize, inward: f64, plane: f64, mid: Vec3, far: f64) -> CellVertex {
    let mut center = mid;
    center[axis] = plane - inward * far;
    CellVertex::Wall(WallSphere {
        axis,
        inward,
        plane,
        center,
        radius: far,
    })
}

pub(crate) fn wall(axis: usize, inward: f64, plane: f64) -> CellVertex {
    wall_far(axis, inward, plane, [0.5; 3], 1e5)
}

/// xorshift64*: reproducible uniform numbers in [0, 1).
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// Scales every length of a vertex by `s` (wall planes and far spheres included).
pub(crate) fn scaled(v: &CellVertex, s: f64) -> CellVertex {
    match *v {
        CellVertex::Sphere { center, radius } => {
            sphere([center[0] * s, center[1] * s, center[2] * s], radius * s)
        }
        CellVertex::Wall(w) => CellVertex::Wall(WallSphere {
            plane: w.plane * s,
            center: [w.center[0] * s, w.center[1] * s, w.center[2] * s],
            radius: w.radius * s,
            ..w
        }),
    }
}

/// Median and maximum of a sample.
pub(crate) fn median_max(x: &mut [f64]) -> (f64, f64) {
    x.sort_by(f64::total_cmp);
    (x[x.len() / 2], x[x.len() - 1])
}
