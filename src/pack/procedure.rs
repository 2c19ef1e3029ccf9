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
use crate::packing::{interior_region, measure_porosity, Aabb, Packing, PorosityMeasure};
use nalgebra::Vector3;
use std::time::Instant;

type V3 = Vector3<f64>;

/// Seconds between two progress lines within a stage.
pub const PROGRESS_SECONDS: f64 = 5.0;

/// Says when the next progress line within a stage is due.
struct Ticker(Instant);

impl Ticker {
    fn new() -> Ticker {
        Ticker(Instant::now())
    }
    fn due(&mut self) -> bool {
        if self.0.elapsed().as_secs_f64() >= PROGRESS_SECONDS {
            self.0 = Instant::now();
            true
        } else {
            false
        }
    }
}

/// One progress line of a running stage.
fn state_line(stage: &str, dem: &Dem, porosity: f64, friction_deg: f64, t: Instant) -> String {
    format!(
        "{stage}: iteration {}, porosity {porosity:.4}, mean stress {:.3e} Pa, unbalanced {:.2e}, friction {friction_deg:.3}°, dt {:.2e} s, {} list rebuilds, {:.1} s",
        dem.iteration(),
        dem.mean_stress(),
        dem.unbalanced_force(),
        dem.dt(),
        dem.rebuilds(),
        t.elapsed().as_secs_f64()
    )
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

/// Generate a packing: cloud, compaction, REFD friction decrease to the target porosity,
/// stabilisation. Returns the packing at the nominal PSD radii and the report.
///
/// When a porosity target is missed (at small N the bulk porosity of the frictionless limit
/// fluctuates by a few 0.001 from cloud to cloud), the whole procedure is repeated on new
/// clouds, up to `cloud_attempts` in all, each drawn from the seed and the attempt number; the
/// first packing within tolerance is returned, else the closest one inside the error.
pub fn generate_packing(p: &GenerateParams) -> Result<(Packing, GenerationReport), GenerateError> {
    generate_packing_with(p, &mut |_| {})
}

/// [`generate_packing`], telling `progress` one line at the end of each stage (the cloud, each
/// compaction, the stabilisation) and, within a stage, one every [`PROGRESS_SECONDS`] (the
/// iteration, porosity, stress, unbalanced force and friction).
pub fn generate_packing_with(
    p: &GenerateParams,
    progress: &mut dyn FnMut(&str),
) -> Result<(Packing, GenerationReport), GenerateError> {
    let start = Instant::now();
    let mut best: Option<(f64, GenerateError)> = None;
    for attempt in 0..p.cloud_attempts.max(1) {
        let cloud_seed = if attempt == 0 {
            p.seed
        } else {
            Rng::new(p.seed ^ (attempt as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)).next_u64()
        };
        if attempt > 0 {
            progress(&format!(
                "cloud attempt {} of {} (seed {cloud_seed}): the previous one missed the target",
                attempt + 1,
                p.cloud_attempts.max(1)
            ));
        }
        match generate_once(p, cloud_seed, start, progress) {
            Err(GenerateError::PorosityUnreachable {
                target,
                achieved,
                tolerance,
                friction_deg,
                n,
                mut result,
                ..
            }) => {
                result.1.cloud_attempts = attempt + 1;
                let miss = (achieved - target).abs();
                if best.as_ref().is_none_or(|(m, _)| miss < *m) {
                    best = Some((
                        miss,
                        GenerateError::PorosityUnreachable {
                            target,
                            achieved,
                            tolerance,
                            friction_deg,
                            n,
                            attempts: attempt + 1,
                            result,
                        },
                    ));
                } else if let Some((_, GenerateError::PorosityUnreachable { attempts, .. })) =
                    best.as_mut()
                {
                    *attempts = attempt + 1;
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
    progress: &mut dyn FnMut(&str),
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
    progress(&format!(
        "cloud: {} spheres in a cube of side {side:.4} (solid fraction {fraction:.3}), {:.1} s",
        p.n,
        start.elapsed().as_secs_f64()
    ));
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
        let (dem, looser) = compact(
            p,
            &cloud,
            &bbox,
            friction,
            d_max,
            goal,
            &mut stages,
            progress,
        )?;
        match (p.target, looser) {
            (PackingTarget::Porosity(target), Some(achieved))
                if achieved < target - p.porosity_tolerance =>
            {
                // too dense already at this friction: start again from the cloud, rougher
                attempt += 1;
                if attempt > 4 || friction >= 45.0 {
                    return Err(GenerateError::PorosityTooLoose {
                        stage: format!("compaction from {friction:.3}°"),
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
    let rep = stabilise(p, &mut dem, &radii, d_max, t, progress)?;
    let growth_now = dem.radii()[0] / radii[0];
    let stage = StageReport {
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
    };
    progress(&stage_line(&stage, &dem));
    stages.push(stage);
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
    let (porosity_region, porosity_region_capped) = match p.porosity_measure {
        PorosityMeasure::Box => (bbox, false),
        PorosityMeasure::Interior { margin } => interior_region(&bbox, margin * d_max),
    };
    if porosity_region_capped {
        let side = (0..3)
            .map(|a| bbox.max[a] - bbox.min[a])
            .fold(f64::INFINITY, f64::min);
        progress(&format!(
            "warning: the box is {:.2} largest diameters wide: the interior region is its middle largest diameter (or two thirds), so its porosity samples few spheres and part of the wall layers",
            side / d_max
        ));
    }
    let report = GenerationReport {
        n: p.n,
        seed: p.seed,
        porosity: measure_porosity(&packing, &bbox, p.porosity_measure, d_max),
        box_porosity: dem.porosity(),
        porosity_measure: p.porosity_measure,
        porosity_region,
        porosity_region_capped,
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
                tolerance: p.porosity_tolerance,
                friction_deg: friction_used,
                n: p.n,
                attempts: 1,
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
#[allow(clippy::too_many_arguments)]
fn compact(
    p: &GenerateParams,
    cloud: &Packing,
    bbox: &Aabb,
    friction_deg: f64,
    d_max: f64,
    goal: f64,
    stages: &mut Vec<StageReport>,
    progress: &mut dyn FnMut(&str),
) -> Result<(Dem, Option<f64>), GenerateError> {
    let t = Instant::now();
    let mut material = p.material;
    material.friction_angle = friction_deg.to_radians();
    let r_max = cloud.radii.iter().cloned().fold(0.0, f64::max);
    let r_min = cloud.radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let wide = r_max >= p.wide_psd_ratio * r_min;
    let mut dem_params = p.dem.clone();
    if wide {
        dem_params.skin_factor = dem_params.skin_factor.max(p.wide_skin * r_max / r_min);
    }
    let name = format!("compaction from {friction_deg:.3}°");
    let in_stage = |source: DemError| GenerateError::Stage {
        stage: name.clone(),
        source,
    };
    let mut dem = Dem::new(cloud, bbox, material, p.wall_material, dem_params).map_err(in_stage)?;
    if wide {
        dem.scale_density_to_largest();
    }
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
    let mut judged = false;
    let band = 0.5 * p.porosity_tolerance;
    let mut ticker = Ticker::new();
    loop {
        dem.run(p.check_interval);
        if ticker.due() {
            progress(&state_line(&name, &dem, porosity(&dem), friction, t));
        }
        if dem.iteration() >= eq.max_iterations {
            return Err(in_stage(DemError::NotConverged {
                iterations: dem.iteration(),
                unbalanced: dem.unbalanced_force(),
                tolerance: eq.unbalanced_tolerance,
                stress_error: dem.stress_error(),
            }));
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
            let first = !judged;
            judged = true;
            if phi <= target + band {
                // too dense at the initial friction (or at a start that was frictionless in
                // effect: friction_guess gives 1e-14° at its table's first point), or already
                // at the first look at the goal stress (lowering the friction further only
                // densifies)
                if phi < target - band
                    && (friction == friction_deg || friction_deg < p.min_friction_deg || first)
                {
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
    let stage = StageReport {
        name,
        iterations: dem.iteration(),
        seconds: t.elapsed().as_secs_f64(),
        porosity: phi,
        friction_deg: friction,
    };
    progress(&stage_line(&stage, &dem));
    stages.push(stage);
    Ok((dem, too_dense))
}

/// The line that closes a stage.
fn stage_line(s: &StageReport, dem: &Dem) -> String {
    format!(
        "{}: done, {} iterations, porosity {:.4}, mean stress {:.3e} Pa, unbalanced {:.2e}, friction {:.3}°, {:.1} s",
        s.name,
        s.iterations,
        s.porosity,
        dem.mean_stress(),
        dem.unbalanced_force(),
        s.friction_deg,
        s.seconds
    )
}

/// [`Dem::run_until_equilibrium`] at the final equilibrium (the same runs and checks, so the
/// same bits), with progress lines.
fn stabilise(
    p: &GenerateParams,
    dem: &mut Dem,
    radii: &[f64],
    d_max: f64,
    t: Instant,
    progress: &mut dyn FnMut(&str),
) -> Result<crate::dem::EquilibriumReport, GenerateError> {
    let eq = crate::dem::Equilibrium {
        max_iterations: eq_chunk(&p.final_equilibrium),
        ..p.final_equilibrium.clone()
    };
    let start = dem.iteration();
    let mut ticker = Ticker::new();
    loop {
        match dem.run_until_equilibrium(&eq) {
            Ok(mut rep) => {
                rep.iterations = dem.iteration() - start;
                return Ok(rep);
            }
            Err(DemError::NotConverged {
                unbalanced,
                tolerance,
                stress_error,
                ..
            }) => {
                if dem.iteration() - start >= p.final_equilibrium.max_iterations {
                    return Err(GenerateError::Stage {
                        stage: "stabilisation".into(),
                        source: DemError::NotConverged {
                            iterations: dem.iteration() - start,
                            unbalanced,
                            tolerance,
                            stress_error,
                        },
                    });
                }
                if ticker.due() {
                    let g = dem.radii()[0] / radii[0];
                    let phi = measure_porosity(
                        &dem.to_packing(),
                        &dem.bbox(),
                        p.porosity_measure,
                        d_max * g,
                    );
                    progress(&state_line(
                        "stabilisation",
                        dem,
                        phi,
                        p.final_friction_deg,
                        t,
                    ));
                }
            }
            Err(source) => {
                return Err(GenerateError::Stage {
                    stage: "stabilisation".into(),
                    source,
                })
            }
        }
    }
}

/// Iterations per call of `run_until_equilibrium` in [`stabilise`]: one check interval, so
/// that the chunked runs check at the same iterations as one long run.
fn eq_chunk(eq: &crate::dem::Equilibrium) -> u64 {
    eq.check_interval.max(1)
}
