//! The Rust DEM against Yade 2023.02a's on the standard tests of `yade-scripts/dem_check.py`,
//! whose results are in `reference-data/dem/` (see its `run.json` for the provenance).
//!
//! Imposed-kinematics tests (two spheres, sphere–wall) and the single-sphere drop are not
//! chaotic: they must agree to round-off. The oedometric cycle on the 1000-sphere packing is
//! chaotic at the grain scale, so only its macroscopic response is compared: strains and moduli
//! within 5 %.

use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use twophase::dem::{Dem, DemParams, Equilibrium, FrictMat, WallMode};
use twophase::packing::{read_packing, Aabb, Packing};

type V3 = Vector3<f64>;

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference-data/dem")
        .join(name)
}

/// A CSV file as rows of column name → value (numbers; non-numeric cells as NaN).
fn read_csv(name: &str) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(reference(name))
        .unwrap_or_else(|e| panic!("{}: {e}", reference(name).display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.to_string())
        .collect();
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(|s| s.to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or(f64::NAN)
}

fn vec3(row: &HashMap<String, String>, prefix: &str) -> V3 {
    V3::new(
        num(row, &format!("{prefix}_x")),
        num(row, &format!("{prefix}_y")),
        num(row, &format!("{prefix}_z")),
    )
}

fn sphere_material(friction_deg: f64) -> FrictMat {
    FrictMat {
        friction_angle: friction_deg.to_radians(),
        ..FrictMat::default()
    }
}

fn kinematic_params() -> DemParams {
    DemParams {
        damping: 0.0,
        fixed_dt: Some(1e-4),
        ..DemParams::default()
    }
}

/// The imposed velocities of `dem_check.py::kinematics` (body 1 there; `pos` its centre).
fn kinematics(step: usize, wall: bool, pos: V3) -> (V3, V3) {
    let v = 0.05;
    let z = V3::zeros();
    if wall {
        return match step {
            0..=599 => (V3::new(0.0, 0.0, -v), z),
            600..=1599 => (V3::new(v, 0.0, 0.0), z),
            1600..=2099 => (z, V3::new(0.0, 3.0, 0.0)),
            2100..=2599 => (z, V3::new(0.0, 0.0, 5.0)),
            _ => (V3::new(0.0, 0.0, v), z),
        };
    }
    match step {
        0..=599 => (V3::new(-v, 0.0, 0.0), z),
        600..=1599 => (V3::new(0.0, v, 0.0), z),
        1600..=2599 => {
            let w = 0.5;
            (V3::new(-w * pos.y, w * pos.x, 0.0), z)
        }
        2600..=3099 => (z, pos.normalize() * 5.0),
        _ => (V3::new(v, 0.0, 0.0), z),
    }
}

/// Compare one imposed-kinematics run with Yade's row by row. `contact` gives the contact
/// state of the pair (normal force, shear force) if it exists; `body` is the moved sphere.
fn compare_kinematic(dem: &mut Dem, wall: bool, file: &str, body: usize) {
    let rows = read_csv(file);
    let scale = rows.iter().map(|r| vec3(r, "f").norm()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    let mut contact_steps = 0;
    for (step, row) in rows.iter().enumerate() {
        let (v, w) = kinematics(step, wall, dem.positions()[body]);
        dem.set_sphere_velocity(body, v, w);
        dem.step();
        let state = if wall {
            dem.wall_contacts().find(|(k, _)| k.1 == 4).map(|(_, c)| c)
        } else {
            dem.sphere_contacts().next().map(|(_, c)| c)
        };
        let yade_contact = num(row, "contact") == 1.0;
        assert_eq!(
            state.is_some(),
            yade_contact,
            "{file} step {step}: contact exists in one code only"
        );
        let pos = dem.positions()[body];
        let yade_pos = V3::new(num(row, "x"), num(row, "y"), num(row, "z"));
        assert!(
            (pos - yade_pos).norm() < 1e-12,
            "{file} step {step}: position {pos:?} vs Yade {yade_pos:?}"
        );
        if let Some(c) = state {
            contact_steps += 1;
            let un = num(row, "penetration");
            assert!(
                (c.penetration - un).abs() < 1e-12,
                "{file} step {step}: penetration {} vs {un}",
                c.penetration
            );
            for (ours, theirs) in [
                (c.normal_force(), vec3(row, "fn")),
                (c.shear_force, vec3(row, "fs")),
                (dem.forces()[body], vec3(row, "f")),
                (dem.torques()[body], vec3(row, "t")),
            ] {
                worst = worst.max((ours - theirs).norm() / scale);
            }
        }
    }
    assert!(contact_steps > 1000, "{file}: the contact must last");
    assert!(
        worst < 1e-9,
        "{file}: largest force difference {worst:e} of the largest force"
    );
}

#[test]
fn two_spheres_match_yade_under_imposed_kinematics() {
    let packing = Packing::new(
        vec![V3::zeros(), V3::new(0.9 + 0.002, 0.0, 0.0)],
        vec![0.5, 0.4],
    );
    let bbox = Aabb {
        min: [-10.0; 3],
        max: [10.0; 3],
    };
    let mut dem = Dem::new(
        &packing,
        &bbox,
        sphere_material(30.0),
        sphere_material(20.0),
        kinematic_params(),
    )
    .unwrap();
    dem.set_sphere_fixed(0, true);
    dem.set_sphere_fixed(1, true);
    compare_kinematic(&mut dem, false, "two_spheres.csv", 1);
}

#[test]
fn sphere_on_a_wall_matches_yade_under_imposed_kinematics() {
    let packing = Packing::new(vec![V3::new(0.0, 0.0, 0.5 + 0.002)], vec![0.5]);
    let bbox = Aabb {
        min: [-5.0, -5.0, 0.0],
        max: [5.0, 5.0, 10.0],
    };
    let mut dem = Dem::new(
        &packing,
        &bbox,
        sphere_material(30.0),
        sphere_material(20.0),
        kinematic_params(),
    )
    .unwrap();
    dem.set_sphere_fixed(0, true);
    compare_kinematic(&mut dem, true, "sphere_wall.csv", 0);
}

#[test]
fn dropped_sphere_follows_yade_to_rest() {
    let rows = read_csv("drop.csv");
    let packing = Packing::new(vec![V3::new(0.0, 0.0, 1.0)], vec![0.5]);
    let bbox = Aabb {
        min: [-5.0, -5.0, 0.0],
        max: [5.0, 5.0, 10.0],
    };
    let mat = sphere_material(30.0);
    let mut dem = Dem::new(
        &packing,
        &bbox,
        mat,
        mat,
        DemParams {
            damping: 0.2,
            gravity: [0.0, 0.0, -9.81],
            fixed_dt: Some(1e-4),
            ..DemParams::default()
        },
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    let mut k = 0;
    for step in 0..30000usize {
        dem.step();
        if step % 10 == 9 {
            let z = dem.positions()[0].z;
            worst = worst.max((z - num(&rows[k], "z")).abs());
            k += 1;
        }
    }
    assert_eq!(k, rows.len());
    assert!(worst < 1e-9, "largest height difference {worst:e}");
}

/// Run the oedometric cycle of `dem_check.py` on `packing`; one row per stage:
/// (goal, six wall stresses, three strains).
fn oedometer(packing: &Packing, stresses: &[f64]) -> Vec<(f64, [f64; 6], [f64; 3])> {
    let bbox = packing.extents();
    let mut dem = Dem::new(
        packing,
        &bbox,
        sphere_material(30.0),
        FrictMat::frictionless_wall(),
        DemParams::default(),
    )
    .unwrap();
    dem.control.max_vel = 10.0;
    let eq = Equilibrium::fixed_checks(0.001, Some(0.001), 200, 2_000_000);
    let row = |dem: &Dem, goal: f64| {
        (
            goal,
            std::array::from_fn(|k| dem.wall_stress(k)),
            dem.strain(),
        )
    };
    dem.set_isotropic_stress(-1e5);
    dem.run_until_equilibrium(&eq).unwrap();
    let mut rows = vec![row(&dem, 1e5)];
    dem.reset_strain_reference();
    for &sigma in stresses {
        dem.set_oedometer(1, -sigma);
        assert_eq!(dem.walls()[3].mode, WallMode::Stress(-sigma));
        dem.run_until_equilibrium(&eq).unwrap();
        rows.push(row(&dem, sigma));
    }
    rows
}

#[test]
fn oedometric_cycle_matches_yade_within_5_percent() {
    let path = reference("oedometer.csv");
    if !path.exists() {
        panic!("{} missing: run yade-scripts/dem_check.py", path.display());
    }
    let yade = read_csv("oedometer.csv");
    let stresses: Vec<f64> = yade[1..].iter().map(|r| num(r, "goal")).collect();
    let packing_path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data/n1000/packing.txt");
    let (packing, _) = read_packing(&packing_path).unwrap();
    let ours = oedometer(&packing, &stresses);
    let e_yade: Vec<f64> = yade.iter().map(|r| num(r, "e_y")).collect();
    let e_ours: Vec<f64> = ours.iter().map(|r| r.2[1]).collect();
    let peak = (1..stresses.len() + 1)
        .max_by(|&a, &b| stresses[a - 1].partial_cmp(&stresses[b - 1]).unwrap())
        .unwrap();
    let s0 = stresses[0];
    let s_peak = stresses[peak - 1];
    // secant moduli of loading (first stage → peak) and unloading (peak → last stage)
    let last = stresses.len();
    let m = |e: &[f64], a: usize, b: usize, sa: f64, sb: f64| (sb - sa) / (e[a] - e[b]);
    let m_load = (
        m(&e_yade, 1, peak, s0, s_peak),
        m(&e_ours, 1, peak, s0, s_peak),
    );
    let m_unload = (
        m(&e_yade, last, peak, stresses[last - 1], s_peak),
        m(&e_ours, last, peak, stresses[last - 1], s_peak),
    );
    println!("stage  goal        e_y Yade        e_y Rust        rel");
    for k in 1..=last {
        println!(
            "{k:5}  {:9.3e}  {:14.6e}  {:14.6e}  {:+.3}",
            stresses[k - 1],
            e_yade[k],
            e_ours[k],
            (e_ours[k] - e_yade[k]) / e_yade[peak].abs()
        );
    }
    println!(
        "loading modulus Yade {:.4e} Rust {:.4e}; unloading Yade {:.4e} Rust {:.4e}",
        m_load.0, m_load.1, m_unload.0, m_unload.1
    );
    assert!(
        ((m_load.1 - m_load.0) / m_load.0).abs() < 0.05,
        "loading modulus {:?}",
        m_load
    );
    assert!(
        ((m_unload.1 - m_unload.0) / m_unload.0).abs() < 0.05,
        "unloading modulus {:?}",
        m_unload
    );
    // every point of the curve within 5 % of the peak strain
    for k in 1..=last {
        assert!(
            (e_ours[k] - e_yade[k]).abs() < 0.05 * e_yade[peak].abs(),
            "stage {k}: strain {} vs Yade {}",
            e_ours[k],
            e_yade[k]
        );
    }
    // lateral stress at the peak (K0 σ_v) within 5 %
    let lat_yade = num(&yade[peak], "s_xmin");
    let lat_ours = ours[peak].1[0];
    println!("lateral stress at the peak: Yade {lat_yade:.4e} Rust {lat_ours:.4e}");
    assert!(
        ((lat_ours - lat_yade) / lat_yade).abs() < 0.05,
        "lateral stress at the peak {lat_ours} vs {lat_yade}"
    );
}
