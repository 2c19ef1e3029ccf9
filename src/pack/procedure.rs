//! The generation procedure: cloud, compaction by radius growth with REFD (the friction
//! lowered stage by stage until the target porosity), stabilisation under stress-controlled
//! walls, rescaling to the nominal radii; repeated on new clouds when a porosity target is
//! missed.
//!
//! It drives the DEM through its public API only (a [`Dem`] scene, its walls' modes and its
//! equilibrium runs) and measures porosities with [`measure_porosity`].

use super::cloud::{random_cloud, Rng};
use super::psd::psd_fractions;
use super::{GenerateError, GenerateParams, GenerationReport, PackingTarget, StageReport};
use crate::dem::{CompactionParams, Dem, DemError};
use crate::packing::{measure_porosity, Aabb, Packing};
use nalgebra::Vector3;
use std::time::Instant;

type V3 = Vector3<f64>;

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
