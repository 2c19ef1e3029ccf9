//! Packing generation: a random loose cloud with a particle-size distribution (PSD) by mass,
//! compacted in a box by radius growth to a confining stress with the contact friction lowered
//! until a target porosity is reached (Chareyre's REFD procedure, as Yade's triaxial scripts),
//! then stabilised under stress-controlled walls to a small unbalanced force.
//!
//! The radii are makeCloud's deterministic quantiles of the number distribution implied by the
//! PSD, and the box is sized for N and the PSD, so the PSD holds at any N (Yade's makeCloud in a
//! fixed box shrinks it for large N). Growth scales all radii by one factor; the finished
//! packing is rescaled back to the nominal radii, which leaves the stress unchanged (contact
//! stiffness ∝ radius, so forces scale with length² like the wall areas).
//!
//! Same parameters and seed → bit-identical packing, on any number of threads.

use crate::dem::{
    CompactionParams, Dem, DemError, DemParams, Equilibrium, FrictMat, WallControlParams,
};
use crate::packing::{Aabb, Packing};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::time::Instant;

type V3 = Vector3<f64>;

/// A particle-size distribution: diameters and cumulative passing fractions (non-decreasing,
/// from 0 to 1), piecewise linear, by mass or by number.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    pub sizes: Vec<f64>,
    pub cumulative: Vec<f64>,
    /// True: `cumulative` is by mass (Yade's `distributeMass=True`); false: by number.
    pub by_mass: bool,
}

impl Default for Psd {
    /// The seed paper's Table 1 as Yade's drainage example writes it: by mass 35 % d = 0.6,
    /// 35 % d = 0.85, 30 % d = 1.0–1.4.
    fn default() -> Self {
        Psd {
            sizes: vec![0.599, 0.6, 0.849, 0.85, 1.0, 1.40],
            cumulative: vec![0.0, 0.35, 0.35, 0.70, 0.70, 1.0],
            by_mass: true,
        }
    }
}

/// Why a packing could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error("invalid PSD: {0}")]
    InvalidPsd(String),
    #[error("invalid parameters: {0}")]
    InvalidParams(String),
    #[error("could not place {n} spheres in the cloud box even at solid fraction {solid_fraction:.3}")]
    Cloud { n: usize, solid_fraction: f64 },
    #[error("target porosity {target} not reached: {achieved:.4} with friction {friction_deg:.3}° (the lowest this procedure reaches for this N and box)")]
    PorosityUnreachable {
        target: f64,
        achieved: f64,
        friction_deg: f64,
    },
    #[error("target porosity {target} is looser than the compaction at the initial friction {friction_deg}° gives ({achieved:.4}); raise the initial friction")]
    PorosityTooLoose {
        target: f64,
        achieved: f64,
        friction_deg: f64,
    },
    #[error(transparent)]
    Dem(#[from] DemError),
}

impl Psd {
    /// Check sizes and fractions.
    pub fn validate(&self) -> Result<(), GenerateError> {
        let (s, c) = (&self.sizes, &self.cumulative);
        if s.len() != c.len() || s.len() < 2 {
            return Err(GenerateError::InvalidPsd(format!(
                "{} sizes and {} fractions; need the same number, at least 2",
                s.len(),
                c.len()
            )));
        }
        if c[0] != 0.0 || c[c.len() - 1] != 1.0 {
            return Err(GenerateError::InvalidPsd(
                "cumulative fractions must start at 0 and end at 1".into(),
            ));
        }
        for k in 0..s.len() {
            if !(s[k] > 0.0) || !s[k].is_finite() {
                return Err(GenerateError::InvalidPsd(format!("size {} must be > 0", s[k])));
            }
            if k > 0 && (s[k] < s[k - 1] || c[k] < c[k - 1]) {
                return Err(GenerateError::InvalidPsd(format!(
                    "sizes and fractions must be non-decreasing (item {k})"
                )));
            }
        }
        Ok(())
    }

    /// Cumulative number distribution at the PSD's sizes (unnormalised): by mass, a piece of
    /// mass fraction Δc spread uniformly over diameters [a, b] holds a number
    /// ∝ Δc/(b − a) · (a⁻² − b⁻²) (Yade's `psdCumm2`); a zero-width piece ∝ 2Δc/a³.
    fn cumulative_number(&self) -> Vec<f64> {
        let (s, c) = (&self.sizes, &self.cumulative);
        let mut out = vec![0.0; s.len()];
        for k in 1..s.len() {
            let dc = c[k] - c[k - 1];
            let piece = if !self.by_mass {
                dc
            } else if s[k] > s[k - 1] {
                dc / (s[k] - s[k - 1]) * (s[k - 1].powi(-2) - s[k].powi(-2))
            } else {
                2.0 * dc / s[k].powi(3)
            };
            out[k] = out[k - 1] + piece;
        }
        let total = out[s.len() - 1];
        out.iter().map(|x| x / total).collect()
    }

    /// `n` radii, largest first: makeCloud's deterministic quantiles
    /// `u_i = (n − i + ½)/(n + 1)` of the number distribution.
    pub fn radii(&self, n: usize) -> Vec<f64> {
        let cum = self.cumulative_number();
        let half: Vec<f64> = self.sizes.iter().map(|d| 0.5 * d).collect();
        (0..n)
            .map(|i| {
                let u = (n as f64 - i as f64 + 0.5) / (n as f64 + 1.0);
                let (piece, t) = psd_piece(u, &cum);
                let (a, b) = (half[piece], half[piece + 1]);
                if self.by_mass {
                    // inverse of the cumulative number within the piece (Yade's pow3Interp)
                    (t * (b.powi(-2) - a.powi(-2)) + a.powi(-2)).powf(-0.5)
                } else {
                    a + t * (b - a)
                }
            })
            .collect()
    }

    /// The pieces with a non-zero share, as (d_min, d_max, target fraction).
    pub fn classes(&self) -> Vec<(f64, f64, f64)> {
        (1..self.sizes.len())
            .filter(|&k| self.cumulative[k] > self.cumulative[k - 1])
            .map(|k| {
                (
                    self.sizes[k - 1],
                    self.sizes[k],
                    self.cumulative[k] - self.cumulative[k - 1],
                )
            })
            .collect()
    }
}

/// Yade's `psdGetPiece`: the piece `k` with `cum[k] ≤ u < cum[k+1]`, and the position in it.
fn psd_piece(u: f64, cum: &[f64]) -> (usize, f64) {
    let sz = cum.len();
    let mut i = 0;
    while i < sz && cum[i] <= u {
        i += 1;
    }
    if i == sz {
        return (sz - 2, 1.0);
    }
    let k = i - 1;
    (k, (u - cum[k]) / (cum[k + 1] - cum[k]))
}

/// One PSD class of a generated packing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PsdClass {
    pub d_min: f64,
    pub d_max: f64,
    pub target_fraction: f64,
    pub achieved_fraction: f64,
    pub count: usize,
}

/// Achieved fractions (by mass or number, as the PSD) of each class of `psd`; a sphere belongs
/// to the first class whose diameter range (with a 1e-9 relative margin) contains it.
pub fn psd_fractions(psd: &Psd, radii: &[f64]) -> Vec<PsdClass> {
    let classes = psd.classes();
    let mut amount = vec![0.0; classes.len()];
    let mut count = vec![0usize; classes.len()];
    let mut total = 0.0;
    for &r in radii {
        let d = 2.0 * r;
        let w = if psd.by_mass { d * d * d } else { 1.0 };
        total += w;
        if let Some(k) = classes
            .iter()
            .position(|&(lo, hi, _)| d >= lo * (1.0 - 1e-9) && d <= hi * (1.0 + 1e-9))
        {
            amount[k] += w;
            count[k] += 1;
        }
    }
    classes
        .iter()
        .enumerate()
        .map(|(k, &(lo, hi, f))| PsdClass {
            d_min: lo,
            d_max: hi,
            target_fraction: f,
            achieved_fraction: amount[k] / total,
            count: count[k],
        })
        .collect()
}

/// What the compaction aims at.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum PackingTarget {
    /// Lower the friction from `initial_friction_deg` until the box porosity reaches this value.
    Porosity(f64),
    /// Compact at a fixed friction (`initial_friction_deg`), whatever porosity results
    /// (Yade's example procedure: 15°).
    FixedFriction,
}

/// Every knob of the generator, with defaults that follow Yade's drainage example where it has
/// one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerateParams {
    pub n: usize,
    pub psd: Psd,
    pub seed: u64,
    pub target: PackingTarget,
    /// Allowed porosity error (the procedure aims at the target from above).
    pub porosity_tolerance: f64,
    /// Confining stress (Pa, compressive positive); Yade's example: 1e5.
    pub confining_stress: f64,
    /// Sphere material; its friction angle is set by the procedure.
    pub material: FrictMat,
    /// Wall material (frictionless in Yade's example).
    pub wall_material: FrictMat,
    /// Friction during the first compaction (degrees).
    pub initial_friction_deg: f64,
    /// Friction during the final stabilisation (degrees; Yade's example: 30).
    pub final_friction_deg: f64,
    /// Solid fraction of the initial random cloud.
    pub cloud_solid_fraction: f64,
    /// Friction factor per REFD stage.
    pub friction_decay: f64,
    /// Smallest friction tried (degrees) before declaring the target unreachable.
    pub min_friction_deg: f64,
    /// Iterations per REFD stage.
    pub refd_iterations: u64,
    pub dem: DemParams,
    pub control: WallControlParams,
    pub compaction: CompactionParams,
    /// Equilibrium after the first compaction (Yade's example: unbalanced < 0.01, stress 0.1 %).
    pub compaction_equilibrium: Equilibrium,
    /// Equilibrium of the finished packing (unbalanced < 0.001, stress 0.1 %).
    pub final_equilibrium: Equilibrium,
}

impl Default for GenerateParams {
    fn default() -> Self {
        GenerateParams {
            n: 1000,
            psd: Psd::default(),
            seed: 1,
            target: PackingTarget::Porosity(0.34),
            porosity_tolerance: 0.005,
            confining_stress: 1e5,
            material: FrictMat::default(),
            wall_material: FrictMat::frictionless_wall(),
            initial_friction_deg: 15.0,
            final_friction_deg: 30.0,
            cloud_solid_fraction: 0.25,
            friction_decay: 0.8,
            min_friction_deg: 0.05,
            refd_iterations: 500,
            dem: DemParams::default(),
            control: WallControlParams {
                max_vel: 10.0,
                ..WallControlParams::default()
            },
            compaction: CompactionParams::default(),
            compaction_equilibrium: Equilibrium {
                unbalanced_tolerance: 0.01,
                stress_tolerance: Some(0.001),
                check_interval: 200,
                max_iterations: 2_000_000,
            },
            final_equilibrium: Equilibrium {
                unbalanced_tolerance: 0.001,
                stress_tolerance: Some(0.001),
                check_interval: 200,
                max_iterations: 2_000_000,
            },
        }
    }
}

/// One stage of the procedure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    pub name: String,
    pub iterations: u64,
    pub seconds: f64,
    pub porosity: f64,
    pub friction_deg: f64,
}

/// What the generator did and reached.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationReport {
    pub n: usize,
    pub seed: u64,
    /// Box porosity `(V_box − ΣV_i)/V_box` between the final walls.
    pub porosity: f64,
    /// Mean wall stress, Yade's sign (negative = compression).
    pub mean_stress: f64,
    pub unbalanced_force: f64,
    pub iterations: u64,
    /// Friction angle at the end of compaction (the one that reached the porosity).
    pub compaction_friction_deg: f64,
    pub psd: Vec<PsdClass>,
    /// The final walls (rescaled to the nominal radii).
    pub bbox: Aabb,
    pub cloud_side: f64,
    pub growth_factor: f64,
    pub contacts: usize,
    pub wall_contacts: usize,
    pub seconds: f64,
    pub stages: Vec<StageReport>,
}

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

/// Generate a packing: cloud, compaction, REFD friction decrease to the target porosity,
/// stabilisation. Returns the packing at the nominal PSD radii and the report.
pub fn generate_packing(p: &GenerateParams) -> Result<(Packing, GenerationReport), GenerateError> {
    let start = Instant::now();
    p.psd.validate()?;
    if p.n < 4 {
        return Err(GenerateError::InvalidParams(format!("n = {} < 4", p.n)));
    }
    if !(p.confining_stress > 0.0) {
        return Err(GenerateError::InvalidParams(
            "the confining stress must be > 0".into(),
        ));
    }
    if let PackingTarget::Porosity(t) = p.target {
        if !(t > 0.0 && t < 1.0) {
            return Err(GenerateError::InvalidParams(format!(
                "target porosity {t} must be in (0, 1)"
            )));
        }
    }
    let radii = p.psd.radii(p.n);
    let solid: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
        .sum();
    // the cloud: shrink the solid fraction until every sphere finds room
    let mut rng = Rng::new(p.seed);
    let mut fraction = p.cloud_solid_fraction;
    let (side, centers) = loop {
        let side = (solid / fraction).cbrt();
        if let Some(c) = random_cloud(&radii, side, &mut rng, 1000) {
            break (side, c);
        }
        fraction *= 0.9;
        if fraction < 1e-3 {
            return Err(GenerateError::Cloud {
                n: p.n,
                solid_fraction: fraction,
            });
        }
    };
    let cloud = Packing::new(centers, radii.clone());
    let bbox = Aabb {
        min: [0.0; 3],
        max: [side; 3],
    };
    let mut material = p.material;
    material.friction_angle = p.initial_friction_deg.to_radians();
    let mut dem = Dem::new(&cloud, &bbox, material, p.wall_material, p.dem.clone())?;
    dem.control = p.control.clone();
    let goal = -p.confining_stress;
    let mut stages = Vec::new();
    let mut friction = p.initial_friction_deg;
    let stage = |dem: &Dem, name: &str, iterations: u64, t: Instant, friction: f64| StageReport {
        name: name.to_string(),
        iterations,
        seconds: t.elapsed().as_secs_f64(),
        porosity: dem.porosity(),
        friction_deg: friction,
    };
    // 1. internal compaction at the initial friction
    let t = Instant::now();
    dem.start_compaction(CompactionParams {
        goal,
        ..p.compaction
    });
    let rep = dem.run_until_equilibrium(&p.compaction_equilibrium)?;
    stages.push(stage(&dem, "compaction", rep.iterations, t, friction));
    // 2. REFD: lower the friction, compaction on, until the porosity reaches the target
    if let PackingTarget::Porosity(target) = p.target {
        if dem.porosity() < target - p.porosity_tolerance {
            return Err(GenerateError::PorosityTooLoose {
                target,
                achieved: dem.porosity(),
                friction_deg: p.initial_friction_deg,
            });
        }
        let t = Instant::now();
        let it0 = dem.iteration();
        while dem.porosity() > target {
            if friction <= p.min_friction_deg {
                let rep = dem.run_until_equilibrium(&p.compaction_equilibrium)?;
                let _ = rep;
                if dem.porosity() > target + p.porosity_tolerance {
                    return Err(GenerateError::PorosityUnreachable {
                        target,
                        achieved: dem.porosity(),
                        friction_deg: friction,
                    });
                }
                break;
            }
            friction = (friction * p.friction_decay).max(p.min_friction_deg);
            dem.set_contact_friction(friction.to_radians());
            dem.run(p.refd_iterations);
        }
        stages.push(stage(&dem, "refd", dem.iteration() - it0, t, friction));
    }
    // 3. stabilisation: compaction off, final friction, stress-controlled walls
    let t = Instant::now();
    dem.stop_compaction();
    dem.set_contact_friction(p.final_friction_deg.to_radians());
    dem.set_isotropic_stress(goal);
    let rep = dem.run_until_equilibrium(&p.final_equilibrium)?;
    stages.push(stage(&dem, "stabilisation", rep.iterations, t, p.final_friction_deg));
    // rescale to the nominal radii (all radii grew by the same factor)
    let growth = dem.radii().iter().zip(&radii).map(|(g, r)| g / r).sum::<f64>() / p.n as f64;
    let inv = 1.0 / growth;
    let b = dem.bbox();
    let origin = V3::new(b.min[0], b.min[1], b.min[2]);
    let centers: Vec<V3> = dem.positions().iter().map(|x| (x - origin) * inv).collect();
    let packing = Packing::new(centers, radii.clone());
    let bbox = Aabb {
        min: [0.0; 3],
        max: std::array::from_fn(|a| (b.max[a] - b.min[a]) * inv),
    };
    let (contacts, wall_contacts) = dem.contact_counts();
    let report = GenerationReport {
        n: p.n,
        seed: p.seed,
        porosity: dem.porosity(),
        mean_stress: dem.mean_stress(),
        unbalanced_force: dem.unbalanced_force(),
        iterations: dem.iteration(),
        compaction_friction_deg: friction,
        psd: psd_fractions(&p.psd, &radii),
        bbox,
        cloud_side: side,
        growth_factor: growth,
        contacts,
        wall_contacts,
        seconds: start.elapsed().as_secs_f64(),
        stages,
    };
    Ok((packing, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn radii_follow_the_psd_by_mass() {
        let psd = Psd::default();
        for n in [1000, 5000, 40000] {
            let r = psd.radii(n);
            assert_eq!(r.len(), n);
            assert!(r.windows(2).all(|w| w[0] >= w[1]), "largest first");
            for c in psd_fractions(&psd, &r) {
                assert!(
                    (c.achieved_fraction - c.target_fraction).abs() < 0.02,
                    "n={n}: class {}–{}: {} vs {}",
                    c.d_min,
                    c.d_max,
                    c.achieved_fraction,
                    c.target_fraction
                );
            }
            let counted: usize = psd_fractions(&psd, &r).iter().map(|c| c.count).sum();
            assert_eq!(counted, n, "every sphere is in a class");
        }
    }

    #[test]
    fn by_number_psd_is_linear_in_the_quantile() {
        let psd = Psd {
            sizes: vec![1.0, 2.0],
            cumulative: vec![0.0, 1.0],
            by_mass: false,
        };
        let r = psd.radii(3);
        // u = 3.5/4, 2.5/4, 1.5/4 → d = 1 + u
        assert_relative_eq!(r[0], 0.5 * (1.0 + 3.5 / 4.0), max_relative = 1e-15);
        assert_relative_eq!(r[2], 0.5 * (1.0 + 1.5 / 4.0), max_relative = 1e-15);
    }

    #[test]
    fn invalid_psd_is_rejected() {
        let bad = Psd {
            sizes: vec![1.0, 0.5],
            cumulative: vec![0.0, 1.0],
            by_mass: true,
        };
        assert!(bad.validate().is_err());
        let bad = Psd {
            sizes: vec![1.0, 2.0],
            cumulative: vec![0.1, 1.0],
            by_mass: true,
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn cloud_has_no_overlap_and_stays_in_the_box() {
        let psd = Psd::default();
        let r = psd.radii(500);
        let solid: f64 = r.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).sum();
        let side = (solid / 0.25).cbrt();
        let mut rng = Rng::new(7);
        let c = random_cloud(&r, side, &mut rng, 1000).expect("room at 25 %");
        for i in 0..c.len() {
            for a in 0..3 {
                assert!(c[i][a] >= r[i] && c[i][a] <= side - r[i]);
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
