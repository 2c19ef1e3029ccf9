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
    #[error(
        "could not place {n} spheres in the cloud box even at solid fraction {solid_fraction:.3}"
    )]
    Cloud { n: usize, solid_fraction: f64 },
    /// The procedure ran to the end (a stable packing at the confining stress) but its porosity
    /// is outside the tolerance; the packing and its report are in `result`.
    #[error("target porosity {target} not reached: {achieved:.4} with friction {friction_deg:.3}° (at N = {n} the bulk porosity fluctuates by a few 0.001 from seed to seed; the frictionless limit of this PSD is ≈ 0.342)")]
    PorosityUnreachable {
        target: f64,
        achieved: f64,
        friction_deg: f64,
        n: usize,
        result: Box<(Packing, GenerationReport)>,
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
            if s[k].is_nan() || s[k] <= 0.0 || !s[k].is_finite() {
                return Err(GenerateError::InvalidPsd(format!(
                    "size {} must be > 0",
                    s[k]
                )));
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

/// Which porosity the target refers to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum PorosityMeasure {
    /// `(V_box − ΣV_i)/V_box` between the walls (Yade's `triax.porosity`). Includes the loose
    /// layers along the walls, so it is 0.03–0.05 above the bulk value at N ≤ 5000.
    Box,
    /// The porosity of the box shrunk by `margin` largest PSD diameters on every side, with the
    /// spheres cut by its faces counted for their part inside: the bulk porosity, free of the
    /// wall layers, which is what a porosity quoted for a granular material means.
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
        PorosityMeasure::Interior { margin } => super::porosity::region_porosity(
            packing,
            &super::porosity::shrink(bbox, margin * d_max),
        ),
    }
}

/// Friction angle (degrees) expected to give `porosity` (interior measure) at 1e5 Pa with the
/// default material: measured on 1000-sphere packings of the default PSD (0° → 0.342,
/// 5° → 0.367, 15° → 0.386); a first guess that REFD refines from above.
pub fn friction_guess(porosity: f64) -> f64 {
    const TABLE: [(f64, f64); 4] = [(0.345, 0.0), (0.367, 5.0), (0.386, 15.0), (0.40, 30.0)];
    if porosity <= TABLE[0].0 {
        return 0.0;
    }
    for w in TABLE.windows(2) {
        let ((p0, f0), (p1, f1)) = (w[0], w[1]);
        if porosity <= p1 {
            return f0 + (porosity - p0) / (p1 - p0) * (f1 - f0);
        }
    }
    TABLE[TABLE.len() - 1].1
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
    /// Which porosity the target refers to.
    pub porosity_measure: PorosityMeasure,
    /// Confining stress (Pa, compressive positive); Yade's example: 1e5.
    pub confining_stress: f64,
    /// Sphere material; its friction angle is set by the procedure.
    pub material: FrictMat,
    /// Wall material (frictionless in Yade's example).
    pub wall_material: FrictMat,
    /// Friction during the first compaction (degrees); `None`: from [`friction_guess`] for a
    /// porosity target, 15° (Yade's example) otherwise.
    pub initial_friction_deg: Option<f64>,
    /// Friction during the final stabilisation (degrees; Yade's example: 30).
    pub final_friction_deg: f64,
    /// Solid fraction of the initial random cloud.
    pub cloud_solid_fraction: f64,
    /// Clouds tried at most when a porosity target is missed (see [`generate_packing`]).
    pub cloud_attempts: usize,
    /// Friction factor per REFD stage.
    pub friction_decay: f64,
    /// Smallest friction tried (degrees) before declaring the target unreachable.
    pub min_friction_deg: f64,
    /// Iterations at most per REFD stage (a stage also ends at coarse equilibrium).
    pub refd_iterations: u64,
    /// Iterations between porosity and equilibrium checks during compaction.
    pub check_interval: u64,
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
            porosity_measure: PorosityMeasure::default(),
            confining_stress: 1e5,
            material: FrictMat::default(),
            wall_material: FrictMat::frictionless_wall(),
            initial_friction_deg: None,
            final_friction_deg: 30.0,
            cloud_solid_fraction: 0.25,
            cloud_attempts: 4,
            friction_decay: 0.8,
            min_friction_deg: 0.05,
            refd_iterations: 2000,
            check_interval: 200,
            dem: DemParams::default(),
            control: WallControlParams {
                max_vel: 10.0,
                ..WallControlParams::default()
            },
            // Yade's growth rates, but a 10× faster final adjustment (1e-4 per control step) so
            // the stress settles in a few hundred iterations rather than thousands
            compaction: CompactionParams {
                final_max_multiplier: 1.0001,
                ..CompactionParams::default()
            },
            compaction_equilibrium: Equilibrium {
                unbalanced_tolerance: 0.01,
                stress_tolerance: Some(0.01),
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
    /// Porosity by the target's measure (interior by default).
    pub porosity: f64,
    /// Box porosity `(V_box − ΣV_i)/V_box` between the final walls (Yade's `triax.porosity`).
    pub box_porosity: f64,
    pub porosity_measure: PorosityMeasure,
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
    /// Clouds drawn (1 unless a porosity target was missed on the first).
    pub cloud_attempts: usize,
    /// Seed of the cloud that was kept (the seed itself on the first attempt).
    pub cloud_seed: u64,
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
///
/// When a porosity target is missed (at small N the bulk porosity of the frictionless limit
/// fluctuates by a few 0.001 from cloud to cloud), the whole procedure is repeated on new
/// clouds, up to `cloud_attempts` in all, each drawn from the seed and the attempt number; the
/// first packing within tolerance is returned, else the closest one inside the error.
pub fn generate_packing(p: &GenerateParams) -> Result<(Packing, GenerationReport), GenerateError> {
    let start = Instant::now();
    let mut best: Option<(f64, GenerateError)> = None;
    for attempt in 0..p.cloud_attempts.max(1) {
        let cloud_seed = if attempt == 0 {
            p.seed
        } else {
            Rng::new(p.seed ^ (attempt as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)).next_u64()
        };
        match generate_once(p, cloud_seed, start) {
            Err(GenerateError::PorosityUnreachable {
                target,
                achieved,
                friction_deg,
                n,
                mut result,
            }) => {
                result.1.cloud_attempts = attempt + 1;
                let miss = (achieved - target).abs();
                if best.as_ref().is_none_or(|(m, _)| miss < *m) {
                    best = Some((
                        miss,
                        GenerateError::PorosityUnreachable {
                            target,
                            achieved,
                            friction_deg,
                            n,
                            result,
                        },
                    ));
                }
            }
            Ok((packing, mut report)) => {
                report.cloud_attempts = attempt + 1;
                report.seconds = start.elapsed().as_secs_f64();
                return Ok((packing, report));
            }
            Err(e) => return Err(e),
        }
    }
    Err(best.expect("at least one attempt").1)
}

fn generate_once(
    p: &GenerateParams,
    cloud_seed: u64,
    start: Instant,
) -> Result<(Packing, GenerationReport), GenerateError> {
    p.psd.validate()?;
    if p.n < 4 {
        return Err(GenerateError::InvalidParams(format!("n = {} < 4", p.n)));
    }
    if p.confining_stress.is_nan() || p.confining_stress <= 0.0 {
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
    let mut rng = Rng::new(cloud_seed);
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
    let d_max = p.psd.sizes[p.psd.sizes.len() - 1];
    let goal = -p.confining_stress;
    let mut friction = p.initial_friction_deg.unwrap_or(match p.target {
        PackingTarget::Porosity(t) => friction_guess(t + p.porosity_tolerance),
        PackingTarget::FixedFriction => 15.0,
    });
    let mut stages = Vec::new();
    let mut attempt = 0;
    let dem = loop {
        let (dem, looser) = compact(p, &cloud, &bbox, friction, d_max, goal, &mut stages)?;
        match (p.target, looser) {
            (PackingTarget::Porosity(target), Some(achieved))
                if achieved < target - p.porosity_tolerance =>
            {
                // too dense already at this friction: start again from the cloud, rougher
                attempt += 1;
                if attempt > 4 || friction >= 45.0 {
                    return Err(GenerateError::PorosityTooLoose {
                        target,
                        achieved,
                        friction_deg: friction,
                    });
                }
                friction = (2.0 * friction).max(friction + 5.0).min(45.0);
            }
            _ => break dem,
        }
    };
    let mut dem = dem;
    let friction_used = dem.sphere_material().friction_angle.to_degrees();
    // stabilisation: compaction off, final friction, stress-controlled walls
    let t = Instant::now();
    dem.stop_compaction();
    dem.set_contact_friction(p.final_friction_deg.to_radians());
    dem.set_isotropic_stress(goal);
    let rep = dem.run_until_equilibrium(&p.final_equilibrium)?;
    let growth_now = dem.radii()[0] / radii[0];
    stages.push(StageReport {
        name: "stabilisation".into(),
        iterations: rep.iterations,
        seconds: t.elapsed().as_secs_f64(),
        porosity: measure_porosity(
            &dem.to_packing(),
            &dem.bbox(),
            p.porosity_measure,
            d_max * growth_now,
        ),
        friction_deg: p.final_friction_deg,
    });
    // rescale to the nominal radii (all radii grew by the same factor)
    let growth = dem
        .radii()
        .iter()
        .zip(&radii)
        .map(|(g, r)| g / r)
        .sum::<f64>()
        / p.n as f64;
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
        porosity: measure_porosity(&packing, &bbox, p.porosity_measure, d_max),
        box_porosity: dem.porosity(),
        porosity_measure: p.porosity_measure,
        mean_stress: dem.mean_stress(),
        unbalanced_force: dem.unbalanced_force(),
        iterations: dem.iteration(),
        compaction_friction_deg: friction_used,
        psd: psd_fractions(&p.psd, &radii),
        bbox,
        cloud_side: side,
        cloud_attempts: 1,
        cloud_seed,
        growth_factor: growth,
        contacts,
        wall_contacts,
        seconds: start.elapsed().as_secs_f64(),
        stages,
    };
    if let PackingTarget::Porosity(target) = p.target {
        if (report.porosity - target).abs() > p.porosity_tolerance {
            return Err(GenerateError::PorosityUnreachable {
                target,
                achieved: report.porosity,
                friction_deg: friction_used,
                n: p.n,
                result: Box::new((packing, report)),
            });
        }
    }
    Ok((packing, report))
}

/// Internal compaction of the cloud at `friction`, with REFD (friction lowered stage by stage,
/// compaction on) until, with the mean stress at its goal, the porosity is in the upper half of
/// the tolerance band or lower, or the packing is at coarse equilibrium without friction.
/// Returns the scene and, when the initial friction already gave a porosity below the lower
/// half band, that porosity (the caller starts again rougher).
fn compact(
    p: &GenerateParams,
    cloud: &Packing,
    bbox: &Aabb,
    friction_deg: f64,
    d_max: f64,
    goal: f64,
    stages: &mut Vec<StageReport>,
) -> Result<(Dem, Option<f64>), GenerateError> {
    let t = Instant::now();
    let mut material = p.material;
    material.friction_angle = friction_deg.to_radians();
    let mut dem = Dem::new(cloud, bbox, material, p.wall_material, p.dem.clone())?;
    dem.control = p.control.clone();
    dem.start_compaction(CompactionParams {
        goal,
        ..p.compaction
    });
    let r0 = cloud.radii[0];
    let porosity = |dem: &Dem| {
        let g = dem.radii()[0] / r0;
        measure_porosity(
            &dem.to_packing(),
            &dem.bbox(),
            p.porosity_measure,
            d_max * g,
        )
    };
    let eq = &p.compaction_equilibrium;
    let at_equilibrium = |dem: &Dem| {
        dem.unbalanced_force() < eq.unbalanced_tolerance
            && eq
                .stress_tolerance
                .is_none_or(|tol| dem.stress_error() < tol)
    };
    let mut friction = friction_deg;
    let mut stage_start = dem.iteration();
    let mut too_dense = None;
    let band = 0.5 * p.porosity_tolerance;
    loop {
        dem.run(p.check_interval);
        if dem.iteration() >= eq.max_iterations {
            return Err(DemError::NotConverged {
                iterations: dem.iteration(),
                unbalanced: dem.unbalanced_force(),
                tolerance: eq.unbalanced_tolerance,
                stress_error: dem.stress_error(),
            }
            .into());
        }
        let equilibrium = at_equilibrium(&dem);
        let target = match p.target {
            PackingTarget::Porosity(t) => t,
            PackingTarget::FixedFriction => {
                if equilibrium {
                    break;
                }
                continue;
            }
        };
        // judge the porosity only once the stress is at its goal
        let stress_ok = eq
            .stress_tolerance
            .is_none_or(|tol| dem.stress_error() < tol);
        if stress_ok {
            let phi = porosity(&dem);
            if phi <= target + band {
                if phi < target - band && friction == friction_deg {
                    too_dense = Some(phi);
                }
                break;
            }
        }
        if equilibrium || dem.iteration() - stage_start >= p.refd_iterations {
            if friction == 0.0 {
                // frictionless packings keep densifying slowly: stop only at the final
                // equilibrium tolerance
                if stress_ok && dem.unbalanced_force() < p.final_equilibrium.unbalanced_tolerance {
                    break;
                }
            } else {
                friction = if friction * p.friction_decay < p.min_friction_deg {
                    0.0
                } else {
                    friction * p.friction_decay
                };
                dem.set_contact_friction(friction.to_radians());
            }
            stage_start = dem.iteration();
        }
    }
    let phi = porosity(&dem);
    stages.push(StageReport {
        name: format!("compaction from {friction_deg:.3}°"),
        iterations: dem.iteration(),
        seconds: t.elapsed().as_secs_f64(),
        porosity: phi,
        friction_deg: friction,
    });
    Ok((dem, too_dense))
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
