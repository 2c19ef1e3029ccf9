//! The `converged` equilibrium criterion (issue 16): a skeleton with a known static answer
//! reaches it within the tolerance, a tighter tolerance gets closer to it, and a coupled run
//! whose pc step cannot reach equilibrium fails naming the step, the pc and the key, leaving no
//! results behind.

use nalgebra::Vector3;
use std::path::Path;
use std::process::Command;
use twophase::dem::{Dem, DemParams, Equilibrium, EquilibriumMode, FrictMat};
use twophase::packing::{Aabb, Packing};

const N: usize = 6;
const R: f64 = 0.5;
const SIGMA: f64 = 1e5;

/// A column of `N` spheres of radius `R` touching each other and the box (width 2R) along y,
/// the top wall stress-controlled at −`SIGMA`, the others fixed.
fn column() -> Dem {
    let pos = (0..N)
        .map(|i| Vector3::new(0.0, R + 2.0 * R * i as f64, 0.0))
        .collect();
    let packing = Packing::new(pos, vec![R; N]);
    let bbox = Aabb {
        min: [-R, 0.0, -R],
        max: [R, 2.0 * R * N as f64, R],
    };
    let mut dem = Dem::new(
        &packing,
        &bbox,
        FrictMat::default(),
        FrictMat::frictionless_wall(),
        DemParams::default(),
    )
    .unwrap();
    dem.control.max_vel = 10.0;
    dem.set_oedometer(1, -SIGMA);
    dem
}

/// The column's static strain under the load: every one of the N + 1 contacts (sphere–sphere
/// and sphere–wall, all of stiffness E·R) carries the top wall's force σ·(2R)²; the strain is
/// Yade's ln(h/h0).
fn static_strain() -> f64 {
    let kn = FrictMat::default().young * R;
    let force = SIGMA * (2.0 * R) * (2.0 * R);
    let h0 = 2.0 * R * N as f64;
    ((h0 - (N + 1) as f64 * force / kn) / h0).ln()
}

fn converged(strain_tolerance: f64) -> Equilibrium {
    Equilibrium {
        mode: Some(EquilibriumMode::Converged),
        unbalanced_tolerance: 1e-3,
        stress_tolerance: Some(1e-3),
        strain_tolerance,
        max_iterations: 2_000_000,
        ..Equilibrium::default()
    }
}

#[test]
fn an_elastic_column_reaches_its_static_strain_within_the_tolerance() {
    let exact = static_strain();
    let mut errors = Vec::new();
    for tol in [0.3, 0.1, 0.03, 0.01, 0.003] {
        let mut dem = column();
        let rep = dem.run_until_equilibrium(&converged(tol)).unwrap();
        let e = dem.strain()[1];
        let err = ((e - exact) / exact).abs();
        // the strain stayed within tol × its increment over the last half of the run, and the
        // top stress within its tolerance (the column is linear: the same relative strain)
        assert!(
            err <= tol + 1e-3,
            "tolerance {tol}: strain {e:e} vs static {exact:e} ({err:e}), {rep:?}"
        );
        assert!(rep.strain_motion <= rep.strain_tolerance, "{rep:?}");
        assert!(rep.unbalanced < 1e-3 && rep.stress_error < 1e-3, "{rep:?}");
        errors.push((tol, err, rep.iterations));
    }
    // tightening the tolerance moves the answer toward the static one, at more cost
    for w in errors.windows(2) {
        assert!(w[1].1 <= w[0].1, "error grew when tightening: {errors:?}");
        assert!(
            w[1].2 >= w[0].2,
            "fewer iterations when tightening: {errors:?}"
        );
    }
    assert!(errors.last().unwrap().1 < errors[0].1, "{errors:?}");
}

#[test]
fn the_extrapolated_tail_stops_no_earlier_and_no_farther_from_the_static_strain() {
    let exact = static_strain();
    for tol in [0.3, 0.1, 0.03, 0.01] {
        let run = |extrapolate: bool| {
            let mut dem = column();
            let eq = Equilibrium {
                extrapolate,
                ..converged(tol)
            };
            let rep = dem.run_until_equilibrium(&eq).unwrap();
            (((dem.strain()[1] - exact) / exact).abs(), rep)
        };
        let ((plain, p), (tail, t)) = (run(false), run(true));
        // the extra test can only delay the stop; the same trajectory up to it
        assert!(
            t.iterations >= p.iterations,
            "tolerance {tol}: {p:?} vs {t:?}"
        );
        assert!(tail <= tol + 1e-3, "tolerance {tol}: error {tail:e}, {t:?}");
        if t.iterations == p.iterations {
            assert_eq!(tail, plain, "tolerance {tol}");
        }
    }
}

#[test]
fn fixed_checks_stops_at_the_check_interval() {
    let mut dem = column();
    let eq = Equilibrium::fixed_checks(1e-3, Some(1e-3), 500, 2_000_000);
    let rep = dem.run_until_equilibrium(&eq).unwrap();
    assert_eq!(rep.iterations % 500, 0, "{rep:?}");
    assert!(!rep.first_check && rep.strain_motion == 0.0, "{rep:?}");
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_twophase")
}

/// `twophase run scenes/coupled-n1000.toml` in the exact profile, figures off, to `end` of the
/// schedule, with `sets` (KEY=VALUE) more, into `out` in a fresh directory.
fn run_coupled_exact(end: &str, sets: &[&str]) -> (std::process::Output, tempfile::TempDir) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let d = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(bin());
    cmd.current_dir(root)
        .args(["run", "scenes/coupled-n1000.toml"])
        .args([
            "--set",
            "profile=exact",
            "--set",
            &format!("schedule.end={end}"),
        ])
        .args(["--set", "output.plots=false", "--set", "output.vtk=false"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = cmd.arg("--out").arg(d.path().join("out")).output().unwrap();
    (o, d)
}

#[test]
fn a_step_that_cannot_settle_fails_naming_the_step_the_pc_and_the_key() {
    let (o, d) = run_coupled_exact(
        "0.5",
        &[
            "deformation.step_equilibrium.mode=converged",
            "deformation.step_equilibrium.strain_tolerance=1e-9",
            "deformation.step_equilibrium.check_interval=100",
            "deformation.step_equilibrium.max_iterations=300",
        ],
    );
    let out = d.path().join("out");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("pc step 0 (pc = "), "{err}");
    assert!(
        err.contains("`deformation.step_equilibrium.max_iterations` (now 300)"),
        "{err}"
    );
    assert!(err.contains("after 300 iterations"), "{err}");
    // no partial results: neither the directory nor a staging sibling
    assert!(!out.exists(), "{} was written", out.display());
    let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

/// The first `start_steps` pc steps run to `start_equilibrium` (here 700 iterations a check:
/// their iteration counts are multiples of 700), the later ones to `step_equilibrium`
/// (`converged`: samples of 10); a start step that cannot settle names the start criterion's key.
#[test]
fn the_first_start_steps_run_to_the_start_criterion() {
    let (o, d) = run_coupled_exact(
        "0.5",
        &[
            "deformation.start_steps=2",
            "deformation.start_equilibrium.check_interval=700",
        ],
    );
    let out = d.path().join("out");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let it = wrc_column(&out, "iterations");
    assert!(it.len() >= 4, "{it:?}");
    for (k, n) in it.iter().enumerate().take(2) {
        assert!(
            *n >= 700.0 && n % 700.0 == 0.0,
            "start step {k}: {n} iterations"
        );
    }
    // the later steps are converged runs, not checks of 700 (their first sample is at 10)
    assert!(it[2..].iter().any(|n| n % 700.0 != 0.0), "{it:?}");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        run["deformation"]["params"]["start_steps"], 2,
        "{}",
        run["deformation"]["params"]
    );

    let (o, d) = run_coupled_exact(
        "0.5",
        &[
            "deformation.start_steps=1",
            "deformation.start_equilibrium.unbalanced_tolerance=1e-300",
            "deformation.start_equilibrium.check_interval=100",
            "deformation.start_equilibrium.max_iterations=300",
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("pc step 0 (pc = "), "{err}");
    assert!(
        err.contains("`deformation.start_equilibrium.max_iterations` (now 300)"),
        "{err}"
    );
    assert!(!d.path().join("out").exists());
}

/// The strain column of `wrc.csv` in `dir`, step by step.
fn strain_column(dir: &Path) -> Vec<f64> {
    wrc_column(dir, "strain_yy")
}

/// Column `name` of `wrc.csv` in `dir`, step by step.
fn wrc_column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("wrc.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect()
}

/// The exact profile settles the oedometer set-up until its strain has stayed put over a whole
/// settle length before it takes the strain reference: the set-up's transient (+1.8e-7 on
/// n1000 when the settle stopped on a turning point of it, 9 % of the peak) is not recorded as
/// the drainage's strain. At pc ≈ 0 (step 0) the strain is then small against the strain the
/// first pc steps make.
#[test]
fn the_exact_set_up_is_at_rest_before_the_first_pc_step() {
    let (o, d) = run_coupled_exact("0.8", &[]);
    let out = d.path().join("out");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = strain_column(&out);
    assert!(e.len() >= 6, "{e:?}");
    assert!(
        e[0].abs() < 0.25 * e[5].abs(),
        "step 0 {:e}, step 5 {:e}",
        e[0],
        e[5]
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let settle = run["deformation"]["equilibrium"]["settle_iterations"]
        .as_u64()
        .unwrap();
    assert!(settle >= 2000, "settled {settle} iterations");
}

#[test]
fn the_mode_is_a_scene_key_and_the_yade_profile_keeps_fixed_checks() {
    use twophase::profile::Profile;
    use twophase::scene::Scene;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::from_file(&root.join("scenes/coupled-n1000.toml")).unwrap();
    assert_eq!(
        scene.options(Profile::Yade).deformation.step_equilibrium,
        EquilibriumMode::FixedChecks
    );
    assert_eq!(
        scene.options(Profile::Exact).deformation.step_equilibrium,
        EquilibriumMode::Converged
    );
    let o = ["deformation.step_equilibrium.mode=converged"
        .parse()
        .unwrap()];
    let set = Scene::from_file_with(&root.join("scenes/coupled-n1000.toml"), &o).unwrap();
    assert_eq!(
        set.options(Profile::Yade).deformation.step_equilibrium,
        EquilibriumMode::Converged
    );
    let bad = ["deformation.step_equilibrium.mode=sometimes"
        .parse()
        .unwrap()];
    let e = Scene::from_file_with(&root.join("scenes/coupled-n1000.toml"), &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sometimes"), "{e}");
    let bad = ["deformation.step_equilibrium.strain_tolerance=0"
        .parse()
        .unwrap()];
    let e = Scene::from_file_with(&root.join("scenes/coupled-n1000.toml"), &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("strain_tolerance"), "{e}");
    let bad = ["deformation.stress_damping=1".parse().unwrap()];
    let e = Scene::from_file_with(&root.join("scenes/coupled-n1000.toml"), &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("stress_damping") && e.contains("[0, 1)"), "{e}");
}

#[test]
fn pack_final_stage_under_converged_records_its_iterations() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("p.txt");
    let report = d.path().join("p.json");
    let o = Command::new(bin())
        .args([
            "pack",
            "--n",
            "200",
            "--seed",
            "2",
            "--final-equilibrium",
            "converged",
        ])
        .arg("--out")
        .arg(&out)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(j["params"]["final_equilibrium"]["mode"], "converged");
    let stages = j["report"]["stages"].as_array().unwrap();
    let last = stages.last().unwrap();
    assert_eq!(last["name"], "stabilisation");
    // at least the criterion's minimum run (10 samples of 10 iterations)
    assert!(last["iterations"].as_u64().unwrap() >= 100, "{last}");
    let bad = Command::new(bin())
        .args(["pack", "--n", "200", "--final-equilibrium", "sometimes"])
        .arg("--out")
        .arg(d.path().join("q.txt"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sometimes"));
}
