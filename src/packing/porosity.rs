//! Porosity of a region of a packing, with sphere–box intersection volumes computed by exact
//! disc–rectangle areas integrated over slices (Gauss–Legendre), so spheres cut by the region's
//! faces count for the part inside (to ~1e-4 of a cut sphere's volume: the slice area has
//! square-root kinks where the slice circle meets a face, which Gauss–Legendre between the
//! kinks resolves only to that accuracy; plenty for a porosity); and the two porosities of a
//! packing in its box ([`PorosityMeasure`]: the whole box's, or the interior's, away from the
//! walls).

use super::{Aabb, Packing};
use serde::{Deserialize, Serialize};

/// 8-point Gauss–Legendre nodes and weights on [−1, 1].
const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_47,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_47,
    0.101_228_536_290_376_26,
];

/// ∫₀ᵘ sqrt(ρ² − t²) dt for |u| ≤ ρ.
fn half_chord_integral(u: f64, rho: f64) -> f64 {
    let u = u.clamp(-rho, rho);
    0.5 * (u * (rho * rho - u * u).max(0.0).sqrt() + rho * rho * (u / rho).asin())
}

/// ∫ over x in [a, b] (relative to the disc centre) of the length of [lo, hi] ∩ [−h(x), h(x)],
/// h(x) = sqrt(ρ² − x²), with lo < hi also relative to the centre.
fn strip_area(a: f64, b: f64, lo: f64, hi: f64, rho: f64) -> f64 {
    let a = a.max(-rho);
    let b = b.min(rho);
    if b <= a || hi <= -rho || lo >= rho || hi <= lo {
        return 0.0;
    }
    // length(x) = min(hi, h) − max(lo, −h), clipped at 0; split where h crosses |lo|, |hi|
    let mut cuts = vec![a, b];
    for y in [lo, hi] {
        if y.abs() < rho {
            let x = (rho * rho - y * y).sqrt();
            for c in [-x, x] {
                if c > a && c < b {
                    cuts.push(c);
                }
            }
        }
    }
    cuts.sort_by(|p, q| p.partial_cmp(q).unwrap());
    let mut area = 0.0;
    for w in cuts.windows(2) {
        let (x0, x1) = (w[0], w[1]);
        if x1 <= x0 {
            continue;
        }
        let xm = 0.5 * (x0 + x1);
        let hm = (rho * rho - xm * xm).max(0.0).sqrt();
        let top_is_h = hm < hi;
        let bottom_is_h = -hm > lo;
        let hint = half_chord_integral(x1, rho) - half_chord_integral(x0, rho);
        let top = if top_is_h { hint } else { hi * (x1 - x0) };
        let bottom = if bottom_is_h { -hint } else { lo * (x1 - x0) };
        let seg = top - bottom;
        // the piece is empty where the interval [max(lo,−h), min(hi,h)] is empty
        let len_mid = hm.min(hi) - (-hm).max(lo);
        if len_mid > 0.0 {
            area += seg;
        }
    }
    area.max(0.0)
}

/// Volume of the sphere (centre `c`, radius `r`) inside the box `b`.
pub fn sphere_box_volume(c: [f64; 3], r: f64, b: &Aabb) -> f64 {
    let mut inside = true;
    for ((&x, &lo), &hi) in c.iter().zip(&b.min).zip(&b.max) {
        if x + r <= lo || x - r >= hi {
            return 0.0;
        }
        if x - r < lo || x + r > hi {
            inside = false;
        }
    }
    if inside {
        return 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    }
    // slices along z; the slice area is smooth between the heights where the slice circle
    // touches a face line or a corner of the rectangle: Gauss–Legendre between those
    let z0 = (b.min[2] - c[2]).max(-r);
    let z1 = (b.max[2] - c[2]).min(r);
    let (dx, dy) = (
        [b.min[0] - c[0], b.max[0] - c[0]],
        [b.min[1] - c[1], b.max[1] - c[1]],
    );
    let mut cuts = vec![z0, z1];
    let mut add = |d2: f64| {
        if d2 < r * r {
            let z = (r * r - d2).sqrt();
            for zc in [-z, z] {
                if zc > z0 && zc < z1 {
                    cuts.push(zc);
                }
            }
        }
    };
    for d in dx.iter().chain(&dy) {
        add(d * d);
    }
    for x in dx {
        for y in dy {
            add(x * x + y * y);
        }
    }
    cuts.sort_by(|p, q| p.partial_cmp(q).unwrap());
    let mut v = 0.0;
    for w in cuts.windows(2) {
        let (za, zb) = (w[0], w[1]);
        let h = zb - za;
        if h <= 0.0 {
            continue;
        }
        for k in 0..8 {
            let z = za + 0.5 * h * (1.0 + GL_X[k]);
            let rho = (r * r - z * z).max(0.0).sqrt();
            let area = strip_area(dx[0], dx[1], dy[0], dy[1], rho);
            v += 0.5 * h * GL_W[k] * area;
        }
    }
    v
}

/// Porosity of `region`: 1 − (solid volume inside it)/(its volume).
pub fn region_porosity(packing: &Packing, region: &Aabb) -> f64 {
    let solid: f64 = packing
        .centers
        .iter()
        .zip(&packing.radii)
        .map(|(c, &r)| sphere_box_volume([c.x, c.y, c.z], r, region))
        .sum();
    1.0 - solid / region.volume()
}

/// The box shrunk by `margin` on every side.
pub fn shrink(b: &Aabb, margin: f64) -> Aabb {
    Aabb {
        min: std::array::from_fn(|a| b.min[a] + margin),
        max: std::array::from_fn(|a| b.max[a] - margin),
    }
}

/// The region of the interior measure of `b` with margin `margin` (a length): the box shrunk
/// by `margin` on every side where that leaves at least `margin` (one largest diameter, by
/// default) along each axis; along an axis narrower than 3 margins (a few spheres, or a wide
/// PSD whose largest spheres are few) the region is the middle `min(margin, ⅔ side)` of the
/// box instead, so it is never empty or a sliver. Returns the region and whether an axis was
/// capped so.
pub fn interior_region(b: &Aabb, margin: f64) -> (Aabb, bool) {
    let mut capped = false;
    let m: [f64; 3] = std::array::from_fn(|a| {
        let side = b.max[a] - b.min[a];
        if side - 2.0 * margin >= margin {
            margin
        } else {
            capped = true;
            0.5 * (side - margin.min(2.0 * side / 3.0))
        }
    });
    (
        Aabb {
            min: std::array::from_fn(|a| b.min[a] + m[a]),
            max: std::array::from_fn(|a| b.max[a] - m[a]),
        },
        capped,
    )
}

/// Which porosity of a packing in its box (the packing generator's target, for one).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum PorosityMeasure {
    /// `(V_box − ΣV_i)/V_box` between the walls (Yade's `triax.porosity`). Includes the loose
    /// layers along the walls, so it is 0.03–0.05 above the bulk value at N ≤ 5000.
    Box,
    /// The porosity of the box shrunk by `margin` largest PSD diameters on every side, with the
    /// spheres cut by its faces counted for their part inside: the bulk porosity, free of the
    /// wall layers, which is what a porosity quoted for a granular material means. Where the
    /// box is narrower than 3 margins along an axis (a few spheres, or a wide PSD whose
    /// largest spheres are few), the region is the middle margin (or ⅔ of the side if less)
    /// along that axis, so it is never empty ([`interior_region`] says when).
    Interior { margin: f64 },
}

impl Default for PorosityMeasure {
    fn default() -> Self {
        PorosityMeasure::Interior { margin: 1.0 }
    }
}

/// The porosity of `packing` in `bbox` by `measure`; `d_max` is the current largest PSD
/// diameter (the margin unit).
pub fn measure_porosity(
    packing: &Packing,
    bbox: &Aabb,
    measure: PorosityMeasure,
    d_max: f64,
) -> f64 {
    match measure {
        PorosityMeasure::Box => 1.0 - packing.solid_volume() / bbox.volume(),
        PorosityMeasure::Interior { margin } => {
            region_porosity(packing, &interior_region(bbox, margin * d_max).0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn half_sphere_and_quarter_sphere() {
        let b = Aabb {
            min: [0.0, -5.0, -5.0],
            max: [5.0, 5.0, 5.0],
        };
        let v = sphere_box_volume([0.0, 0.0, 0.0], 1.0, &b);
        assert_relative_eq!(v, 2.0 / 3.0 * PI, max_relative = 1e-4);
        let b = Aabb {
            min: [0.0, 0.0, -5.0],
            max: [5.0, 5.0, 5.0],
        };
        let v = sphere_box_volume([0.0, 0.0, 0.0], 1.0, &b);
        assert_relative_eq!(v, 1.0 / 3.0 * PI, max_relative = 1e-4);
        let b = Aabb {
            min: [0.0, 0.0, 0.0],
            max: [5.0, 5.0, 5.0],
        };
        let v = sphere_box_volume([0.0, 0.0, 0.0], 1.0, &b);
        assert_relative_eq!(v, 1.0 / 6.0 * PI, max_relative = 1e-4);
    }

    #[test]
    fn spherical_cap() {
        // cap of height h = 0.4 of a unit sphere: π h² (3 − h)/3
        let b = Aabb {
            min: [-5.0, -5.0, 0.6],
            max: [5.0, 5.0, 5.0],
        };
        let v = sphere_box_volume([0.0, 0.0, 0.0], 1.0, &b);
        let h: f64 = 0.4;
        assert_relative_eq!(v, PI * h * h * (3.0 - h) / 3.0, max_relative = 1e-4);
        // a cap cut sideways (x face)
        let b = Aabb {
            min: [0.6, -5.0, -5.0],
            max: [5.0, 5.0, 5.0],
        };
        let v = sphere_box_volume([0.0, 0.0, 0.0], 1.0, &b);
        assert_relative_eq!(v, PI * h * h * (3.0 - h) / 3.0, max_relative = 1e-4);
    }

    #[test]
    fn interior_region_of_a_narrow_box_is_not_empty() {
        let b = Aabb {
            min: [0.0, 0.0, 0.0],
            max: [10.0, 2.0, 1.2],
        };
        let (r, capped) = interior_region(&b, 1.0);
        assert!(capped);
        // x: shrunk by the margin; y: the middle margin; z: the middle ⅔
        for (got, want) in r
            .min
            .iter()
            .chain(&r.max)
            .zip([1.0, 0.5, 0.2, 9.0, 1.5, 1.0])
        {
            assert!((got - want).abs() < 1e-12, "{r:?}");
        }
        let (r, capped) = interior_region(&b, 0.375);
        assert!(!capped);
        assert_eq!(r.min, [0.375, 0.375, 0.375]);
        // a single sphere filling the box: the capped region (its middle half) is inside it
        let p = Packing::new(vec![nalgebra::Vector3::new(1.0, 1.0, 1.0)], vec![1.0]);
        let b = Aabb {
            min: [0.0; 3],
            max: [2.0; 3],
        };
        let phi = measure_porosity(&p, &b, PorosityMeasure::Interior { margin: 1.0 }, 1.0);
        assert!(phi.abs() < 1e-3, "{phi}");
    }

    #[test]
    fn slab_through_the_middle() {
        // |y| < 0.5 slab of a unit sphere: π (2·0.5 − 2·0.5³/3)
        let b = Aabb {
            min: [-5.0, -0.5, -5.0],
            max: [5.0, 0.5, 5.0],
        };
        let v = sphere_box_volume([0.0, 0.0, 0.0], 1.0, &b);
        assert_relative_eq!(v, PI * (1.0 - 0.25 / 3.0), max_relative = 1e-4);
    }
}
