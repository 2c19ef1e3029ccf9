//! Numerical stability at the extremes (issue 13): inputs that used to give NaN, infinities or
//! silent nonsense give a clear error or a finite answer, and the exact profile's drainage does
//! not depend on how the spheres are numbered or on the scale.

#[path = "common/pore_sets.rs"]
mod pore_sets;
use std::path::{Path, PathBuf};
use std::process::Command;
use twophase::drainage::*;
use twophase::network::{build_network, ReservoirFaces};
use twophase::packing::{read_packing, Packing};
use twophase::profile::Profile;

const BIN: &str = env!("CARGO_BIN_EXE_twophase");

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn drain_cli(args: &[&str]) -> (i32, String) {
    let o = Command::new(BIN).arg("drain").args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn pressures_must_be_positive_and_their_normalised_value_finite() {
    let d = tempfile::tempdir().unwrap();
    let p = root().join("reference-data/loose30/packing.txt");
    let p = p.to_str().unwrap();
    let out = d.path().join("o");
    let out = out.to_str().unwrap();
    let (code, err) = drain_cli(&["--packing", p, "--out", out, "--schedule", "list:0,1"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`pc` has the value 0") && err.contains("> 0"),
        "{err}"
    );
    let (code, err) = drain_cli(&[
        "--packing",
        p,
        "--out",
        out,
        "--schedule",
        "list:1e307,1e308",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("pc 1e308") && err.contains("pc̄ = pc·L/γ = inf"),
        "{err}"
    );
    let (code, err) = drain_cli(&["--packing", p, "--out", out, "--schedule", "arange:0,0.1,1"]);
    assert_eq!(code, 2);
    assert!(err.contains("start > 0"), "{err}");
    assert!(!Path::new(out).exists(), "nothing written");
    // 1e-12 … 1e12 in normalised units, 1e5 steps: finite throughout
    let (code, err) = drain_cli(&[
        "--packing",
        p,
        "--out",
        out,
        "--profile",
        "both",
        "--schedule",
        "arange:1e-12,1e7,1e12",
    ]);
    assert_eq!(code, 0, "{err}");
    for profile in ["yade", "exact"] {
        let wrc = std::fs::read_to_string(Path::new(out).join(profile).join("wrc.csv")).unwrap();
        assert_eq!(wrc.lines().count(), 100_001, "{profile}");
        assert!(
            !wrc.contains("NaN") && !wrc.contains("inf"),
            "{profile}: every value finite"
        );
    }
}

#[test]
fn no_pore_in_the_saturation_is_an_error_not_nan() {
    let net = DrainageNetwork {
        pore_volume: vec![1.0, 1.0],
        pore_entry_pressure: vec![0.0; 2],
        touches_w: vec![true, false],
        touches_nw: vec![false, true],
        in_saturation: vec![false, false],
        in_saturation_with_walls: vec![false, false],
        throat_pores: vec![[0, 1]],
        throat_entry_pressure: vec![1.0],
    };
    let s = Schedule::from_pressures(vec![1.0, 2.0], Normalisation::default()).unwrap();
    for profile in [Profile::Yade, Profile::Exact] {
        let e = drain(
            &net,
            &profile.options().drainage,
            Rules::YADE,
            Some(&s),
            Normalisation::default(),
        )
        .unwrap_err();
        assert!(
            matches!(e, DrainageError::NoInteriorPore { n_counted: 0, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("sw is undefined"), "{e}");
    }
}

/// The drained and trapped sets of the exact profile's event-resolved drainage, keyed by the
/// sorted vertex ids (`perm[new] = old` maps a permuted packing's ids back).
fn exact_states(p: &Packing, perm: Option<&[usize]>) -> Vec<([u32; 4], bool, bool)> {
    let opts = Profile::Exact.options();
    let net = build_network(p, None, &opts.network, ReservoirFaces::default(), true).unwrap();
    crate::pore_sets::drained_pore_sets(&net, &opts, p.len(), perm)
}

#[test]
fn exact_drainage_is_independent_of_numbering_and_scale() {
    let (p0, _) = read_packing(&root().join("reference-data/n1000/packing.txt")).unwrap();
    let base = exact_states(&p0, None);
    for s in [1e-6, 1e-3, 0.37, 1e3, 1e6] {
        let scaled = Packing::new(
            p0.centers.iter().map(|c| c * s).collect(),
            p0.radii.iter().map(|r| r * s).collect(),
        );
        assert_eq!(exact_states(&scaled, None), base, "scale {s}");
    }
    let n = p0.len();
    let mut perm: Vec<usize> = (0..n).collect();
    let mut x: u64 = 7;
    for i in (1..n).rev() {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        perm.swap(i, (x >> 33) as usize % (i + 1));
    }
    let permuted = Packing::new(
        perm.iter().map(|&o| p0.centers[o]).collect(),
        perm.iter().map(|&o| p0.radii[o]).collect(),
    );
    assert_eq!(exact_states(&permuted, Some(&perm)), base, "sphere order");
}
