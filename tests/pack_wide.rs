//! `twophase pack` at the edges (issue 13): a wide PSD (radius ratio 20) that finishes at its
//! porosity target, a porosity at N = 50 that is a porosity (the interior region capped, not
//! empty), and a target that cannot be reached: a clear error naming the stage, the value
//! reached and the target, and no file unless `--partial`.
//!
//! The 2000-sphere runs of the issue (ratios 20 and 50, by number and by mass) are timed by
//! `scripts/pack_wide.sh`, not here.

use std::path::Path;
use std::process::Command;
use twophase::pack::{generate_packing, GenerateParams, PackingTarget, Psd};
use twophase::packing::porosity::region_porosity as region_porosity_of;
use twophase::packing::read_packing;

fn twophase(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twophase"))
        .args(args)
        .output()
        .expect("twophase runs")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("twophase-pack-wide-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn radius_ratio_20_by_number_reaches_its_porosity() {
    let d = tmp("r20");
    let out = d.join("packing.txt");
    let o = twophase(&[
        "pack",
        "--n",
        "1000",
        "--psd",
        "0.05,1:0,1",
        "--psd-by-number",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // a progress line per stage
    for stage in [
        "pack: cloud:",
        "pack: compaction from",
        "pack: stabilisation: done",
    ] {
        assert!(stderr.contains(stage), "no {stage:?} in {stderr}");
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("run.json")).unwrap()).unwrap();
    let phi = run["porosity"].as_f64().unwrap();
    assert!((phi - 0.34).abs() <= 0.005, "porosity {phi}");
    assert_eq!(run["target_reached"], serde_json::Value::Bool(true));
    // the file's spheres give that porosity in the recorded region, and have the PSD's radii
    let (packing, _) = read_packing(&out).unwrap();
    assert_eq!(packing.len(), 1000);
    let region: twophase::packing::Aabb =
        serde_json::from_value(run["report"]["porosity_region"].clone()).unwrap();
    let again = region_porosity_of(&packing, &region);
    assert!((again - phi).abs() < 1e-3, "{again} vs {phi}");
    let r_max = packing.radii.iter().cloned().fold(0.0, f64::max);
    let r_min = packing.radii.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(r_max / r_min > 18.0, "ratio {}", r_max / r_min);
}

#[test]
fn porosity_at_n_50_is_a_porosity() {
    // 50 spheres of the seed's PSD fill a box under 3 largest diameters wide: the interior
    // region without its cap would be a sliver or empty (the old report: porosity 1.0)
    let p = GenerateParams {
        n: 50,
        target: PackingTarget::FixedFriction,
        ..GenerateParams::default()
    };
    let (packing, report) = generate_packing(&p).unwrap();
    assert!(report.porosity_region_capped, "{report:?}");
    assert!(
        report.porosity > 0.2 && report.porosity < 0.55,
        "porosity {}",
        report.porosity
    );
    let r = report.porosity_region;
    for a in 0..3 {
        let side = report.bbox.max[a] - report.bbox.min[a];
        let kept = r.max[a] - r.min[a];
        // the middle largest diameter (1.4), or two thirds of the side if less
        assert!(
            kept >= 1.4f64.min(2.0 * side / 3.0) - 1e-9,
            "axis {a}: {kept} of {side}"
        );
    }
    assert!((region_porosity_of(&packing, &r) - report.porosity).abs() < 1e-12);
    // the box porosity (wall layers included) is looser than the interior's
    assert!(report.box_porosity > report.porosity);
    assert_eq!(packing.radii, Psd::default().radii(50));
}

#[test]
fn unreachable_target_is_a_clear_error_and_writes_nothing() {
    let d = tmp("miss");
    let out = d.join("packing.txt");
    let args = [
        "pack",
        "--n",
        "300",
        "--porosity",
        "0.30",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = twophase(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    let last = stderr.lines().last().unwrap_or("");
    for part in [
        "stage stabilisation",
        "reached",
        "target 0.3 ± 0.005",
        "nothing written",
    ] {
        assert!(last.contains(part), "no {part:?} in {last:?}");
    }
    assert!(!out.exists(), "a packing was written");
    assert!(!d.join("run.json").exists(), "a run.json was written");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
    // --partial writes the packing reached, says so, and exits 1
    let mut partial = args.to_vec();
    partial.push("--partial");
    let o = twophase(&partial);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.is_file() && Path::new(&d.join("run.json")).is_file());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["target_reached"], serde_json::Value::Bool(false));
    assert!((run["porosity"].as_f64().unwrap() - 0.30).abs() > 0.005);
}
