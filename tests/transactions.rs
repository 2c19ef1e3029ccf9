//! A results directory holds exactly one run: after an error at any write, or a SIGINT/SIGTERM
//! at any moment, it is the previous run or the new one, never a mix, and nothing is left
//! beside it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_twophase");

fn packing() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data/n1000/packing.txt")
}

/// `twophase drain` of n1000, both profiles, with surface tension `gamma`.
fn drain(out: &Path, gamma: &str) -> Command {
    let mut c = Command::new(BIN);
    c.args(["drain", "--packing"])
        .arg(packing())
        .args(["--profile", "both", "--surface-tension", gamma, "--out"])
        .arg(out);
    c
}

/// Every file under `dir` with its bytes (run.json and report.md hold timings: their names
/// only).
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let name = p.file_name().unwrap().to_string_lossy();
                let bytes = if name == "run.json" || name == "report.md" {
                    Vec::new()
                } else {
                    std::fs::read(&p).unwrap()
                };
                out.insert(p.strip_prefix(root).unwrap().to_path_buf(), bytes);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// The entries of `parent` (the results directory and nothing else is expected).
fn siblings(parent: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_failure_at_any_write_leaves_the_previous_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    assert!(drain(&out, "0.0728").output().unwrap().status.success());
    let old = tree(&out);
    let mut failed = 0;
    for k in 1.. {
        let o = drain(&out, "5")
            .env("TWOPHASE_FAILPOINT", format!("write:{k}"))
            .output()
            .unwrap();
        if o.status.success() {
            break; // past the last write
        }
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("injected failure"), "{err}");
        assert!(
            err.contains("/out/"),
            "names the file in the results directory: {err}"
        );
        assert_eq!(
            tree(&out),
            old,
            "write {k} failed: the previous run is intact"
        );
        assert_eq!(
            siblings(d.path()),
            ["out"],
            "write {k}: nothing left beside it"
        );
        failed += 1;
    }
    assert!(failed >= 10, "{failed} writes tested");
    // and then the new run replaced it whole
    let new = tree(&out);
    assert_ne!(new, old);
    assert_eq!(
        new.keys().collect::<Vec<_>>(),
        old.keys().collect::<Vec<_>>()
    );
}

#[test]
fn a_signal_at_any_moment_leaves_one_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let reference = d.path().join("reference");
    assert!(drain(&reference, "5").output().unwrap().status.success());
    let new = tree(&reference);
    std::fs::remove_dir_all(&reference).unwrap();
    assert!(drain(&out, "0.0728").output().unwrap().status.success());
    let old = tree(&out);
    let (mut x, mut outcomes) = (12345u64, [0usize; 2]);
    for i in 0..50 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let delay = Duration::from_millis((x >> 33) % 350);
        let mut child = drain(&out, "5")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(delay);
        let signal = if i % 2 == 0 { "-INT" } else { "-TERM" };
        let _ = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status();
        child.wait().unwrap();
        let now = tree(&out);
        let which = if now == old {
            0
        } else if now == new {
            1
        } else {
            panic!("after {signal} at {delay:?}: neither the old run nor the new one");
        };
        outcomes[which] += 1;
        assert_eq!(siblings(d.path()), ["out"], "after {signal} at {delay:?}");
        if which == 1 {
            // start again from the old run
            assert!(drain(&out, "0.0728").output().unwrap().status.success());
        }
    }
    assert!(outcomes[0] > 0, "some runs were interrupted: {outcomes:?}");
}

#[test]
fn a_directory_that_is_not_results_is_never_replaced() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("thesis.tex"), "mine").unwrap();
    let o = drain(d.path(), "5").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a twophase results directory"));
    assert_eq!(siblings(d.path()), ["thesis.tex"]);
}
