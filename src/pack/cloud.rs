//! The random loose cloud a packing starts from: a small reproducible random generator and the
//! random sequential placement of spheres in a cube without overlap.
//!
//! It knows nothing of the DEM: the cloud is only the initial positions.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// xoshiro256** seeded by SplitMix64: a small, fast, reproducible generator.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
        }
    }
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Random sequential placement of `radii` (in the given order) in the box `[0, side]³` without
/// overlap (`(r_i + r_j)² < d²`), up to `max_tries` positions per sphere; a cell grid makes it
/// O(N). `None` when a sphere finds no room.
pub fn random_cloud(radii: &[f64], side: f64, rng: &mut Rng, max_tries: usize) -> Option<Vec<V3>> {
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * r_max;
    let dims = ((side / cell).floor() as usize).max(1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); dims * dims * dims];
    let cell_of = |x: f64| ((x / cell).floor().max(0.0) as usize).min(dims - 1);
    let mut pos: Vec<V3> = Vec::with_capacity(radii.len());
    for (i, &r) in radii.iter().enumerate() {
        if side <= 2.0 * r {
            return None;
        }
        let mut placed = false;
        for _ in 0..max_tries {
            let c = V3::new(
                (side - 2.0 * r) * rng.uniform() + r,
                (side - 2.0 * r) * rng.uniform() + r,
                (side - 2.0 * r) * rng.uniform() + r,
            );
            let (cx, cy, cz) = (cell_of(c.x), cell_of(c.y), cell_of(c.z));
            let mut overlap = false;
            'cells: for z in cz.saturating_sub(1)..=(cz + 1).min(dims - 1) {
                for y in cy.saturating_sub(1)..=(cy + 1).min(dims - 1) {
                    for x in cx.saturating_sub(1)..=(cx + 1).min(dims - 1) {
                        for &j in &grid[(z * dims + y) * dims + x] {
                            let reach = radii[j as usize] + r;
                            if reach * reach >= (pos[j as usize] - c).norm_squared() {
                                overlap = true;
                                break 'cells;
                            }
                        }
                    }
                }
            }
            if !overlap {
                grid[(cell_of(c.z) * dims + cell_of(c.y)) * dims + cell_of(c.x)].push(i as u32);
                pos.push(c);
                placed = true;
                break;
            }
        }
        if !placed {
            return None;
        }
    }
    Some(pos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pack::Psd;

    #[test]
    fn cloud_has_no_overlap_and_stays_in_the_box() {
        let psd = Psd::default();
        let r = psd.radii(500);
        let solid: f64 = r
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .sum();
        let side = (solid / 0.25).cbrt();
        let mut rng = Rng::new(7);
        let c = random_cloud(&r, side, &mut rng, 1000).expect("room at 25 %");
        for i in 0..c.len() {
            for x in c[i].iter() {
                assert!(*x >= r[i] && *x <= side - r[i]);
            }
            for j in 0..i {
                assert!((c[i] - c[j]).norm() > r[i] + r[j]);
            }
        }
    }

    #[test]
    fn rng_is_reproducible() {
        let mut a = Rng::new(42);
        let mut b = Rng::new(42);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let u = Rng::new(1).uniform();
        assert!((0.0..1.0).contains(&u));
    }
}
