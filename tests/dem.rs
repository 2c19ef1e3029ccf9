//! Physics and determinism of the DEM and of the packing generator.

use nalgebra::Vector3;
use twophase::dem::{CompactionParams, Dem, DemParams, Equilibrium, FrictMat, WallMode};
use twophase::pack::{generate_packing, psd_fractions, GenerateParams, PackingTarget, Psd};
use twophase::packing::{Aabb, Packing, PorosityMeasure};

type V3 = Vector3<f64>;

fn big_box() -> Aabb {
    Aabb {
        min: [-10.0; 3],
        max: [10.0; 3],
    }
}

#[test]
fn undamped_head_on_collision_conserves_energy() {
    let r = 0.5;
    let packing = Packing::new(
        vec![
            V3::new(-r - 0.0005, 0.0, 0.0),
            V3::new(r + 0.0005, 0.0, 0.0),
        ],
        vec![r, r],
    );
    let mat = FrictMat::default();
    let kn = mat.young * r; // 2·Er·Er/(Er + Er)
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * mat.density;
    let omega = (kn / (0.5 * m)).sqrt();
    let dt = 1e-4 / omega;
    let mut dem = Dem::new(
        &packing,
        &big_box(),
        mat,
        FrictMat::frictionless_wall(),
        DemParams {
            damping: 0.0,
            fixed_dt: Some(dt),
            ..DemParams::default()
        },
    )
    .unwrap();
    let v = 0.1;
    dem.set_sphere_velocity(0, V3::new(v, 0.0, 0.0), V3::zeros());
    dem.set_sphere_velocity(1, V3::new(-v, 0.0, 0.0), V3::zeros());
    let kinetic = |dem: &Dem| {
        dem.velocities()
            .iter()
            .zip(dem.masses())
            .map(|(v, m)| 0.5 * m * v.norm_squared())
            .sum::<f64>()
    };
    let e0 = kinetic(&dem);
    let mut touched = false;
    let mut max_overlap: f64 = 0.0;
    for _ in 0..200_000 {
        dem.step();
        let (c, _) = dem.contact_counts();
        if c > 0 {
            touched = true;
            max_overlap = max_overlap.max(dem.sphere_contacts().next().unwrap().1.penetration);
        } else if touched {
            break;
        }
    }
    assert!(
        touched && dem.contact_counts().0 == 0,
        "the spheres collide and separate"
    );
    // the overlap at the turning point: ½ μ v_rel² = ½ kn δ²
    let expected = (0.5 * m * (2.0 * v).powi(2) / kn).sqrt();
    assert!((max_overlap - expected).abs() < 1e-3 * expected);
    let e1 = kinetic(&dem);
    assert!(
        ((e1 - e0) / e0).abs() < 1e-6,
        "kinetic energy {e0} before, {e1} after"
    );
    // they bounce back
    assert!(dem.velocities()[0].x < 0.0 && dem.velocities()[1].x > 0.0);
}

#[test]
fn sphere_dropped_on_a_wall_rests_at_the_expected_overlap() {
    let r = 0.5;
    let packing = Packing::new(vec![V3::new(0.0, 0.0, 0.8)], vec![r]);
    let bbox = Aabb {
        min: [-5.0, -5.0, 0.0],
        max: [5.0, 5.0, 10.0],
    };
    let mat = FrictMat::default();
    let mut dem = Dem::new(
        &packing,
        &bbox,
        mat,
        FrictMat::frictionless_wall(),
        DemParams {
            gravity: [0.0, 0.0, -9.81],
            ..DemParams::default()
        },
    )
    .unwrap();
    dem.run_until_equilibrium(&Equilibrium::fixed_checks(1e-9, None, 1000, 1_000_000))
        .unwrap();
    let m = dem.masses()[0];
    let kn = mat.young * r; // sphere–wall: both radii are the sphere's
    let expected = m * 9.81 / kn;
    let (_, c) = dem.wall_contacts().next().expect("resting on the floor");
    assert!(
        ((c.penetration - expected) / expected).abs() < 1e-6,
        "overlap {} vs m g / kn = {expected}",
        c.penetration
    );
    assert!((dem.positions()[0].z - (r - expected)).abs() < 1e-9);
    // the floor carries the weight
    assert!(((-dem.walls()[4].force.z - m * 9.81) / (m * 9.81)).abs() < 1e-6);
}

#[test]
fn permanent_force_is_carried_at_equilibrium() {
    // a sphere pressed on the floor by a permanent force instead of gravity
    let r = 0.4;
    let packing = Packing::new(vec![V3::new(1.0, 2.0, 0.5)], vec![r]);
    let bbox = Aabb {
        min: [-5.0, -5.0, 0.0],
        max: [5.0, 5.0, 10.0],
    };
    let mat = FrictMat::default();
    let mut dem = Dem::new(&packing, &bbox, mat, mat, DemParams::default()).unwrap();
    let f = 1e4;
    dem.set_permanent_force(0, V3::new(0.0, 0.0, -f));
    dem.run_until_equilibrium(&Equilibrium::fixed_checks(1e-8, None, 1000, 1_000_000))
        .unwrap();
    let (_, c) = dem.wall_contacts().next().unwrap();
    assert!(((c.penetration - f / (mat.young * r)) / (f / (mat.young * r))).abs() < 1e-6);
    // a permanent force on a wall is part of the wall force (Yade's getForce after sync)
    dem.set_permanent_force(dem.len() + 4, V3::new(0.0, 0.0, 7.0));
    dem.step();
    assert!((dem.walls()[4].force.z - (-f + 7.0)).abs() < 1e-6 * f);
}

fn small_packing(n: usize, seed: u64) -> (Packing, Aabb) {
    let p = GenerateParams {
        n,
        seed,
        target: PackingTarget::FixedFriction,
        initial_friction_deg: Some(15.0),
        ..GenerateParams::default()
    };
    let (packing, report) = generate_packing(&p).unwrap();
    (packing, report.bbox)
}

#[test]
fn same_seed_gives_the_same_packing_bit_for_bit() {
    let (a, _) = small_packing(150, 3);
    let (b, _) = small_packing(150, 3);
    assert_eq!(a, b);
    let (c, _) = small_packing(150, 4);
    assert_ne!(a, c);
}

/// A DEM scene of `packing` in `bbox` with these walls and parallel threshold, run by `f` on a
/// pool of `threads` threads.
fn on_pool<T: Send>(
    threads: usize,
    (packing, bbox): (&Packing, &Aabb),
    wall: FrictMat,
    parallel_min_spheres: usize,
    f: impl FnOnce(Dem) -> T + Send,
) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let dem = Dem::new(
            packing,
            bbox,
            FrictMat::default(),
            wall,
            DemParams {
                parallel_min_spheres,
                ..DemParams::default()
            },
        )
        .unwrap();
        f(dem)
    })
}

#[test]
fn parallel_results_do_not_depend_on_the_thread_count() {
    let (packing, bbox) = small_packing(300, 5);
    let run = |threads: usize, parallel_min_spheres: usize, steps: u64| {
        let scene = (&packing, &bbox);
        on_pool(
            threads,
            scene,
            FrictMat::frictionless_wall(),
            parallel_min_spheres,
            |mut dem| {
                dem.set_oedometer(1, -3e5);
                dem.run(steps);
                (dem.to_packing(), dem.wall_positions(), dem.forces())
            },
        )
    };
    let one = run(1, 0, 500);
    let two = run(2, 0, 500);
    let three = run(3, 0, 500);
    assert_eq!(one, two);
    assert_eq!(one, three);
    // the serial path sums in another order: the same physics to round-off over a short run
    let (a, b) = (run(1, usize::MAX, 20), run(2, 0, 20));
    let scale = a.2.iter().map(|f| f.norm()).fold(0.0, f64::max);
    for (fa, fb) in a.2.iter().zip(&b.2) {
        assert!((fa - fb).norm() < 1e-9 * scale);
    }
}

#[test]
fn oedometer_reaches_the_top_stress_with_fixed_lateral_walls() {
    let (packing, bbox) = small_packing(300, 6);
    let mut dem = Dem::new(
        &packing,
        &bbox,
        FrictMat::default(),
        FrictMat::frictionless_wall(),
        DemParams::default(),
    )
    .unwrap();
    dem.control.max_vel = 10.0;
    dem.set_isotropic_stress(-1e5);
    dem.run_until_equilibrium(&Equilibrium::default()).unwrap();
    let lateral = [dem.wall_positions()[0], dem.wall_positions()[1]];
    dem.reset_strain_reference();
    dem.set_oedometer(1, -2e5);
    dem.run_until_equilibrium(&Equilibrium::default()).unwrap();
    assert!(((dem.wall_stress(3) + 2e5) / 2e5).abs() < 1e-3);
    assert_eq!([dem.wall_positions()[0], dem.wall_positions()[1]], lateral);
    assert_eq!(dem.walls()[2].mode, WallMode::Fixed);
    let e = dem.strain();
    assert!(e[1] < 0.0 && e[0] == 0.0 && e[2] == 0.0, "{e:?}");
    assert!(dem.unbalanced_force() < 1e-3);
}

#[test]
fn internal_compaction_reaches_the_goal_mean_stress() {
    let psd = Psd::default();
    let radii = psd.radii(200);
    let solid: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    let side = (solid / 0.3).cbrt();
    let mut rng = twophase::pack::Rng::new(11);
    let centers = twophase::pack::random_cloud(&radii, side, &mut rng, 1000).unwrap();
    let bbox = Aabb {
        min: [0.0; 3],
        max: [side; 3],
    };
    let mut dem = Dem::new(
        &Packing::new(centers, radii),
        &bbox,
        FrictMat::default(),
        FrictMat::frictionless_wall(),
        DemParams::default(),
    )
    .unwrap();
    dem.start_compaction(CompactionParams {
        goal: -5e4,
        final_max_multiplier: 1.0001,
        ..CompactionParams::default()
    });
    let rep = dem
        .run_until_equilibrium(&Equilibrium::fixed_checks(0.01, Some(0.01), 200, 500_000))
        .unwrap();
    assert!(rep.stress_error < 0.01);
    assert!(((dem.mean_stress() + 5e4) / 5e4).abs() < 0.01);
    assert_eq!(dem.box_size(), [side; 3], "walls stay put");
}

#[test]
fn generated_packing_has_the_psd_and_the_target_porosity() {
    let target = 0.37;
    let p = GenerateParams {
        n: 600,
        seed: 2,
        target: PackingTarget::Porosity(target),
        porosity_measure: PorosityMeasure::Interior { margin: 1.0 },
        ..GenerateParams::default()
    };
    let (packing, report) = generate_packing(&p).unwrap();
    assert_eq!(packing.len(), 600);
    assert!(
        (report.porosity - target).abs() <= 0.005,
        "porosity {} for target {target}",
        report.porosity
    );
    assert!(report.unbalanced_force < 1e-3);
    assert!(((report.mean_stress + 1e5) / 1e5).abs() < 1e-3);
    for c in psd_fractions(&Psd::default(), &packing.radii) {
        assert!(
            (c.achieved_fraction - c.target_fraction).abs() < 0.02,
            "{c:?}"
        );
    }
    // the radii are the nominal PSD's, the spheres inside the box
    assert_eq!(packing.radii, Psd::default().radii(600));
    let e = packing.extents();
    for a in 0..3 {
        assert!(e.min[a] > report.bbox.min[a] - 0.01 && e.max[a] < report.bbox.max[a] + 0.01);
    }
}

/// The 5k packing: several tasks on the parallel path, with bodies shared between them, and
/// several chunks of wall contacts; frictionless walls (the project's) and frictional ones, with
/// permanent forces on some spheres.
#[test]
fn parallel_path_gives_the_serial_bits() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data/n5000/packing.txt");
    let (packing, _) = twophase::packing::read_packing(&path).unwrap();
    for wall in [FrictMat::frictionless_wall(), FrictMat::default()] {
        let run = |threads: usize, parallel_min_spheres: usize| {
            let bbox = packing.extents();
            on_pool(
                threads,
                (&packing, &bbox),
                wall,
                parallel_min_spheres,
                |mut dem| {
                    dem.control.max_vel = 10.0;
                    dem.set_isotropic_stress(-2e5);
                    dem.run(150);
                    dem.set_contact_friction(0.2);
                    dem.set_oedometer(2, -4e5);
                    for id in (0..packing.len()).step_by(7) {
                        dem.set_permanent_force(id, Vector3::new(1e-3, -2e-3, 5e-3));
                        dem.set_permanent_torque(id, Vector3::new(0.0, 1e-6, -1e-6));
                    }
                    dem.run(150);
                    let contacts: Vec<_> = dem.sphere_contacts().collect();
                    let wall_contacts: Vec<_> = dem.wall_contacts().collect();
                    let wall_forces = dem.walls().map(|w| w.force);
                    (
                        dem.to_packing(),
                        dem.velocities(),
                        dem.forces(),
                        dem.torques(),
                        contacts,
                        wall_contacts,
                        wall_forces,
                    )
                },
            )
        };
        let serial = run(1, usize::MAX);
        assert!(serial.4.len() > 8000, "{} contacts", serial.4.len());
        assert!(serial.5.len() > 500, "{} wall contacts", serial.5.len());
        assert_eq!(serial, run(1, 0));
        assert_eq!(serial, run(2, 0));
    }
}
