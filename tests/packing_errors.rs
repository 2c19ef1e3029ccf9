//! Every bad packing input gives its own clear error (file, line, value), through the library
//! and through the CLI, and the CLI writes nothing.

use std::path::Path;
use std::process::Command;
use twophase::packing::{parse_packing, PackingError, PackingWarning};

const GOOD: &str = "0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n0 0 1 0.1\n";

fn err(text: &str) -> PackingError {
    parse_packing(text, Path::new("p.txt")).expect_err("must be rejected")
}

#[test]
fn unparsable_number() {
    let e = err("0 0 0 0.1\n1 0 0 0.1\n0 1x 0 0.1\n0 0 1 0.1\n");
    assert!(
        matches!(e, PackingError::Parse { line: 3, column: 2, ref value, .. } if value == "1x")
    );
    assert_eq!(
        e.to_string(),
        "p.txt:3: column 2: cannot parse \"1x\" as a number"
    );
}

#[test]
fn nan_and_inf() {
    for bad in ["nan", "NaN", "inf", "-inf", "infinity"] {
        let e = err(&format!("0 0 0 0.1\n1 0 {bad} 0.1\n0 1 0 0.1\n0 0 1 0.1\n"));
        assert!(
            matches!(e, PackingError::NonFinite { line: 2, column: 3, ref value, .. } if value == bad),
            "{bad}: {e}"
        );
        assert!(e.to_string().starts_with("p.txt:2: column 3:"), "{e}");
    }
}

#[test]
fn non_positive_radius() {
    for bad in ["0", "-0.3", "-0"] {
        let e = err(&format!("0 0 0 0.1\n1 0 0 0.1\n0 1 0 {bad}\n0 0 1 0.1\n"));
        assert!(
            matches!(e, PackingError::NonPositiveRadius { line: 3, .. }),
            "{e}"
        );
        assert_eq!(e.to_string(), format!("p.txt:3: radius {bad} must be > 0"));
    }
}

#[test]
fn wrong_number_of_columns() {
    let e = err("0 0 0 0.1\n1 0 0\n");
    assert!(
        matches!(
            e,
            PackingError::Columns {
                line: 2,
                found: 3,
                ..
            }
        ),
        "{e}"
    );
    let e = err("0 0 0 0.1 7\n");
    assert!(
        matches!(
            e,
            PackingError::Columns {
                line: 1,
                found: 5,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn fewer_than_four_spheres() {
    let e = err("# only three\n0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n");
    assert!(matches!(e, PackingError::TooFew { found: 3, .. }), "{e}");
    assert!(matches!(
        err("# nothing\n"),
        PackingError::TooFew { found: 0, .. }
    ));
}

#[test]
fn exact_duplicate_spheres() {
    let e = err(&format!("{GOOD}# again\n1 0 0 0.1\n"));
    assert!(
        matches!(
            e,
            PackingError::Duplicate {
                line: 6,
                first_line: 2,
                ..
            }
        ),
        "{e}"
    );
    // -0 and 0 are the same centre.
    let e = err(&format!("{GOOD}-0 -0 1 0.2\n"));
    assert!(
        matches!(
            e,
            PackingError::Duplicate {
                line: 5,
                first_line: 4,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn all_centres_coplanar() {
    let e = err("0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n1 1 0 0.1\n2 3 0 0.1\n");
    assert!(matches!(e, PackingError::Coplanar { count: 5, .. }), "{e}");
    // Collinear centres are called collinear (tests/messages.rs); nearly coplanar (1e-14 of
    // the size) is coplanar.
    assert!(matches!(
        err("0 0 0 0.1\n1 0 0 0.1\n2 0 0 0.1\n3 0 0 0.1\n"),
        PackingError::Collinear { .. }
    ));
    assert!(matches!(
        err("0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n1 1 1e-14 0.1\n"),
        PackingError::Coplanar { .. }
    ));
}

#[test]
fn overlapping_pairs_are_a_warning_with_a_count() {
    let text = "0 0 0 0.6\n1 0 0 0.6\n0 1 0 0.6\n0 0 3 0.1\n";
    let (p, w) = parse_packing(text, Path::new("p.txt")).unwrap();
    assert_eq!(p.len(), 4);
    match &w[..] {
        [PackingWarning::Overlaps { count, .. }] => assert_eq!(*count, 2), // 0–1 and 0–2; 1–2 are 1.41 apart
        other => panic!("{other:?}"),
    }
}

#[test]
fn cli_reports_the_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let packing = dir.path().join("bad.txt");
    std::fs::write(&packing, "0 0 0 0.1\n1 0 0 -2\n0 1 0 0.1\n0 0 1 0.1\n").unwrap();
    let out = dir.path().join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_twophase"))
        .args(["network", "--packing"])
        .arg(&packing)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("bad.txt:2: radius -2 must be > 0"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn cli_missing_file() {
    let run = Command::new(env!("CARGO_BIN_EXE_twophase"))
        .args([
            "network",
            "--packing",
            "/nonexistent/p.txt",
            "--out",
            "/tmp/never",
        ])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("/nonexistent/p.txt: cannot read"));
}
