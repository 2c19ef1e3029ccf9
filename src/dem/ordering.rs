//! The spheres' internal order: along a Morton (Z-order) curve of their centres, so that
//! neighbours in space are neighbours in memory (the 40k-sphere step is ~5× faster than in
//! file order), and the maps between that order and the sphere ids (packing-file order).
//!
//! This module owns the permutation only; it moves no data but what it is given, and every
//! id the DEM's API takes or returns goes through it.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// A permutation of the spheres: internal index `k` is sphere id `order[k]`, and sphere id `e`
/// is at internal index `index[e]`.
#[derive(Clone, Debug)]
pub(super) struct SphereOrder {
    order: Vec<u32>,
    index: Vec<u32>,
}

impl SphereOrder {
    /// The Morton order of `centers` (by id).
    pub fn morton(centers: &[V3]) -> SphereOrder {
        let order = morton_order(centers);
        let mut index = vec![0u32; order.len()];
        for (k, &e) in order.iter().enumerate() {
            index[e as usize] = k as u32;
        }
        SphereOrder { order, index }
    }

    /// Internal index of sphere `id`.
    #[inline]
    pub fn internal(&self, id: usize) -> usize {
        self.index[id] as usize
    }

    /// Sphere id at internal index `k`.
    #[inline]
    pub fn id(&self, k: usize) -> u32 {
        self.order[k]
    }

    /// `by_id` (one value per sphere id) in internal order.
    pub fn to_internal<T: Copy>(&self, by_id: &[T]) -> Vec<T> {
        self.order.iter().map(|&e| by_id[e as usize]).collect()
    }

    /// `values` (internal order) in sphere-id order.
    pub fn to_ids<T: Copy>(&self, values: &[T]) -> Vec<T> {
        self.index.iter().map(|&k| values[k as usize]).collect()
    }
}

/// Sphere ids sorted along a Morton (Z-order) curve of their centres on a 1024³ grid over the
/// centres' bounding box; ties keep the id order.
fn morton_order(centers: &[V3]) -> Vec<u32> {
    let mut lo = V3::repeat(f64::INFINITY);
    let mut hi = V3::repeat(f64::NEG_INFINITY);
    for c in centers {
        lo = lo.inf(c);
        hi = hi.sup(c);
    }
    let spread = |mut x: u64| {
        // insert two zero bits between the 10 low bits of x
        x &= 0x3ff;
        x = (x | (x << 16)) & 0x030000ff;
        x = (x | (x << 8)) & 0x0300f00f;
        x = (x | (x << 4)) & 0x030c30c3;
        (x | (x << 2)) & 0x09249249
    };
    let mut keys: Vec<(u64, u32)> = centers
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut code = 0u64;
            for a in 0..3 {
                let extent = hi[a] - lo[a];
                let t = if extent > 0.0 {
                    (c[a] - lo[a]) / extent
                } else {
                    0.0
                };
                let q = (t * 1023.0).round().clamp(0.0, 1023.0) as u64;
                code |= spread(q) << a;
            }
            (code, i as u32)
        })
        .collect();
    keys.sort_unstable();
    keys.into_iter().map(|(_, i)| i).collect()
}
