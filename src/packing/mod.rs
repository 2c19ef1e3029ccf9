//! Sphere packings: centres and radii, their bounding box, and the Yade text format.
//!
//! This module owns the packing as plain data, its file format and its porosity. It knows
//! nothing of triangulations, fluids or mechanics: it imports no other module of the crate but
//! the atomic file write and the error-message quoting of [`crate::output`]; packings are generated in [`crate::pack`]. A packing file has one sphere per line, `x y z r`, whitespace
//! separated, with `#` comment lines anywhere (so `yade.export.text` output and `ymport.text`
//! input both work); a UTF-8 byte-order mark is skipped and comment lines may hold non-UTF-8
//! bytes (Latin-1). Every malformed input is rejected with the file, line and value (quoted to
//! at most 80 characters).

mod io;
pub mod porosity;

pub use io::{
    packing_text, parse_packing, read_packing, write_packing, PackingError, PackingWarning,
    FAR_SPHERE_FACTOR, OVERFLOW_LIMIT,
};
pub use porosity::{interior_region, measure_porosity, PorosityMeasure};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// An axis-aligned box, `min` and `max` corners.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    /// Edge lengths along x, y, z.
    pub fn extent(&self) -> [f64; 3] {
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }

    /// Volume of the box.
    pub fn volume(&self) -> f64 {
        let e = self.extent();
        e[0] * e[1] * e[2]
    }
}

/// A packing of spheres: sphere `i` has centre `centers[i]` and radius `radii[i]`.
///
/// Ids are positions in these arrays (file order). The walls of the box, when a later stage
/// needs them, get ids `N..N+5` in the order xmin, xmax, ymin, ymax, zmin, zmax.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Packing {
    pub centers: Vec<Vector3<f64>>,
    pub radii: Vec<f64>,
}

impl Packing {
    /// A packing from centres and radii (no validation; see [`Packing::validate`]).
    pub fn new(centers: Vec<Vector3<f64>>, radii: Vec<f64>) -> Self {
        assert_eq!(centers.len(), radii.len(), "one radius per centre");
        Packing { centers, radii }
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.radii.len()
    }

    /// True when the packing has no sphere.
    pub fn is_empty(&self) -> bool {
        self.radii.is_empty()
    }

    /// The spheres' extents: `min_i (x_i − r_i)` and `max_i (x_i + r_i)` per axis, as Yade's
    /// `boundaryUseMaxMin` computes them.
    pub fn extents(&self) -> Aabb {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for (c, &r) in self.centers.iter().zip(&self.radii) {
            for a in 0..3 {
                min[a] = min[a].min(c[a] - r);
                max[a] = max[a].max(c[a] + r);
            }
        }
        Aabb { min, max }
    }

    /// Smallest and largest radius.
    pub fn radius_range(&self) -> (f64, f64) {
        self.radii
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &r| {
                (lo.min(r), hi.max(r))
            })
    }

    /// Number-mean sphere diameter, the default normalisation length of pc̄.
    pub fn mean_diameter(&self) -> f64 {
        2.0 * self.radii.iter().sum::<f64>() / self.radii.len() as f64
    }

    /// Total sphere volume (overlaps not corrected).
    pub fn solid_volume(&self) -> f64 {
        self.radii
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }

    /// Multiply every length by `s` (centres and radii).
    pub fn scaled(&self, s: f64) -> Packing {
        Packing {
            centers: self.centers.iter().map(|c| c * s).collect(),
            radii: self.radii.iter().map(|r| r * s).collect(),
        }
    }
}
