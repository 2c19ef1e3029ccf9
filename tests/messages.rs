//! Error messages and warnings that help (issue 14): one cause per error, inputs quoted at most
//! 80 characters, the file in every write error, packings with a byte-order mark or Latin-1
//! comments, untagged-enum errors that list what is allowed, overflow and collinearity called
//! what they are, unusable ranges with their reason, negative numbers after a flag, and
//! warnings for a stray sphere and a pore both inlet and outlet.

use std::path::Path;
use std::process::{Command, Output};
use twophase::packing::{parse_packing, read_packing, PackingError, PackingWarning};
use twophase::scene::Scene;

const GOOD: &str = "0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n0 0 1 0.1\n";

fn twophase(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twophase"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn err(text: &str) -> String {
    parse_packing(text, Path::new("p.txt"))
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("bom.txt");
    std::fs::write(&p, format!("\u{feff}{GOOD}")).unwrap();
    let (packing, _) = read_packing(&p).unwrap();
    assert_eq!(packing.len(), 4);
    assert_eq!(packing.centers[0].x, 0.0);
    // and a BOM before a comment line
    let (packing, _) = parse_packing(&format!("\u{feff}# c\n{GOOD}"), Path::new("p")).unwrap();
    assert_eq!(packing.len(), 4);
}

#[test]
fn latin1_bytes_are_accepted_in_comments_and_refused_elsewhere_with_the_line() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("latin1.txt");
    let mut bytes = b"# caf\xe9, made by hand\n".to_vec();
    bytes.extend_from_slice(GOOD.as_bytes());
    bytes.extend_from_slice(b"  # trailing \xe9\xff comment\n");
    std::fs::write(&p, &bytes).unwrap();
    let (packing, _) = read_packing(&p).unwrap();
    assert_eq!(packing.len(), 4);

    let mut bytes = GOOD.as_bytes().to_vec();
    bytes.extend_from_slice(b"1 1 caf\xe9 0.1\n");
    std::fs::write(&p, &bytes).unwrap();
    let e = read_packing(&p).unwrap_err();
    assert!(
        matches!(
            e,
            PackingError::NotUtf8 {
                line: 5,
                column: 8,
                byte: 0xE9,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        format!(
            "{}: not UTF-8 text: line 5 (column 8) has the byte 0xE9; non-UTF-8 bytes are accepted in `#` comment lines only",
            p.display()
        )
    );
}

#[test]
fn a_huge_line_is_quoted_to_80_characters() {
    let line = "1 ".repeat(200_000);
    let e = err(&format!("{line}\n{GOOD}"));
    assert!(e.len() < 200, "{} characters: {}", e.len(), &e[..300]);
    assert_eq!(
        e,
        format!(
            "p.txt:1: expected 4 columns (x y z r), found 200000: \"{}…\" (399999 characters)",
            &line[..80]
        )
    );
    // a single huge field too
    let digits = "9".repeat(100_000);
    let e = err(&format!("{GOOD}0 0 {digits}x 1\n"));
    assert!(e.len() < 200, "{}", e.len());
    assert!(e.ends_with("…\" (100001 characters) as a number"), "{e}");
}

#[test]
fn huge_coordinates_and_radii_are_called_overflow() {
    let e = err(&format!("{GOOD}1e308 0 0 0.1\n"));
    assert_eq!(
        e,
        "p.txt:5: column 1: 1e308 overflows: coordinates and radii must be within ±1e100 so that volumes (lengths cubed) stay finite in double precision; rescale the packing"
    );
    let e = err(&format!("{GOOD}0 0 0.5 1e200\n"));
    assert!(e.starts_with("p.txt:5: column 4: 1e200 overflows"), "{e}");
    assert!(!e.contains("coplanar") && !e.contains("point 0"), "{e}");
}

#[test]
fn collinear_centres_are_called_collinear() {
    let e = err("0 0 0 0.1\n1 0 0 0.1\n2 0 0 0.1\n3 0 0 0.1\n4 0 0 0.1\n");
    assert_eq!(
        e,
        "p.txt: all 5 sphere centres are collinear (on the line through lines 1 and 5); a 3-D triangulation needs non-coplanar centres"
    );
    // coplanar stays coplanar
    assert!(err("0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n1 1 0 0.1\n").contains("coplanar"));
}

#[test]
fn a_sphere_far_from_the_rest_is_a_warning() {
    let (_, w) = parse_packing(GOOD, Path::new("p")).unwrap();
    assert!(w.is_empty(), "{w:?}");
    let text = format!("{GOOD}0.5 0.5 0.5 0.1\n1e6 0 0 0.1\n");
    let (_, w) = parse_packing(&text, Path::new("p")).unwrap();
    let far: Vec<_> = w
        .iter()
        .filter_map(|w| match w {
            PackingWarning::FarSphere { line, diameter, .. } => Some((*line, *diameter)),
            _ => None,
        })
        .collect();
    assert_eq!(far.len(), 1, "{w:?}");
    assert_eq!(far[0].0, 6);
    assert!((far[0].1 - 3f64.sqrt()).abs() < 1e-12);
    // 9 box diameters away: no warning
    let text = format!(
        "{GOOD}0.5 0.5 0.5 0.1\n{} 0 0 0.1\n",
        1.0 + 9.0 * 3f64.sqrt()
    );
    let (_, w) = parse_packing(&text, Path::new("p")).unwrap();
    assert!(w.is_empty(), "{w:?}");

    // through the CLI: stderr and run.json
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("far.txt");
    std::fs::write(&p, format!("{GOOD}0.5 0.5 0.5 0.1\n1e6 0 0 0.1\n")).unwrap();
    let out = d.path().join("out");
    let o = twophase(&[
        "network",
        "--packing",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = "line 6: the sphere at (1000000, 0, 0) lies 1.000e6 from the box of the other spheres, 577350 times that box's diameter 1.732e0 (more than 10): a stray sphere? The box, the walls and the network span it";
    assert!(
        stderr(&o).contains(&format!("warning: {}: {line}", p.display())),
        "{}",
        stderr(&o)
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let warnings: Vec<&str> = run["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(warnings.contains(&line), "{warnings:?}");
}

#[test]
fn a_pore_both_inlet_and_outlet_is_a_warning() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("pores.csv"),
        "id,volume,is_inlet,is_outlet\n0,1,1,1\n1,1,0,0\n2,1,0,1\n",
    )
    .unwrap();
    std::fs::write(
        d.path().join("throats.csv"),
        "id,pore1,pore2,entry_pressure\n0,0,1,1\n1,1,2,2\n",
    )
    .unwrap();
    let out = d.path().join("out");
    let o = twophase(&[
        "drain",
        "--network",
        d.path().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = "network: 1 pores both inlet and outlet (touching the W and the NW reservoir): non-wetting from the start, never counted in sw";
    assert!(stderr(&o).contains(line), "{}", stderr(&o));
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["warnings"], serde_json::json!([line]));
    // a packing network counts them in `checks`
    let p = d.path().join("p.txt");
    std::fs::write(&p, format!("{GOOD}0.4 0.4 0.4 0.1\n")).unwrap();
    let net = d.path().join("net");
    let o = twophase(&[
        "network",
        "--packing",
        p.to_str().unwrap(),
        "--out",
        net.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(net.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["checks"]["both_reservoirs"], 0);
}

#[test]
fn untagged_enum_errors_list_what_is_allowed() {
    let e = Scene::from_toml(
        "packing = \"p\"\n[normalisation]\nlength = \"foo\"\n",
        Path::new("s.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            "unknown length \"foo\": expected a number (a length > 0), \"number-mean-diameter\" or \"yade-example\""
        ),
        "{e}"
    );
    assert!(e.starts_with("s.toml: ") && !e.contains("untagged"), "{e}");
    let e = Scene::from_toml(
        "packing = \"p\"\n[normalisation]\nlength = true\n",
        Path::new("s.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            "expected a number (a length > 0), \"number-mean-diameter\" or \"yade-example\""
        ),
        "{e}"
    );
    // the allowed forms still read
    for (v, ok) in [("2.5", true), ("3", true), ("\"yade-example\"", true)] {
        let s = Scene::from_toml(
            &format!("packing = \"p\"\n[schedule]\nevents = true\n[normalisation]\nlength = {v}\n"),
            Path::new("s.toml"),
        );
        assert_eq!(s.is_ok(), ok, "{v}: {:?}", s.err());
    }
}

#[test]
fn an_unusable_range_names_the_file_the_key_and_the_reason() {
    let e = Scene::from_toml(
        "packing = \"p\"\n[schedule]\nstart = 0.000000001\nstep = 0.000000001\nend = 1\n",
        Path::new("s.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("s.toml: "), "{e}");
    assert!(
        e.contains("`schedule`: start 0.000000001, step 0.000000001, end 1 is not a usable range: too many steps: ceil((end - start)/step) = 999999999, more than the limit of 100000000 (1e8); use a larger step"),
        "{e}"
    );
    let o = twophase(&[
        "drain",
        "--packing",
        "reference-data/loose30/packing.txt",
        "--schedule",
        "arange:0.000000001,0.000000001,1",
        "--out",
        "/tmp/never-written-messages",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--schedule: start 0.000000001, step 0.000000001, end 1 is not a usable range: too many steps"),
        "{}",
        stderr(&o)
    );
    // the library's own error says why too
    let e = twophase::drainage::numpy_arange(0.0, 0.0, 1.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "arange(0, 1, 0) is not a usable range: the step is 0"
    );
}

#[test]
fn negative_numbers_follow_their_flag_without_equals() {
    let d = tempfile::tempdir().unwrap();
    let o = twophase(&[
        "drain",
        "--packing",
        "reference-data/loose30/packing.txt",
        "--surface-tension",
        "-1",
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "twophase: error: <command line>: `surface_tension`: -1 must be a finite number > 0\n"
    );
    let o = twophase(&[
        "pack",
        "--n",
        "10",
        "--friction",
        "-5",
        "--out",
        d.path().join("p.txt").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "twophase: error: `--friction` = -5: must be in [0, 90)\n"
    );
}

#[test]
fn one_cause_per_error_and_the_file_in_write_errors() {
    let o = twophase(&[
        "network",
        "--packing",
        "/nonexistent/p.txt",
        "--out",
        "/tmp/never",
    ]);
    let e = stderr(&o);
    assert_eq!(e.matches("(os error 2)").count(), 1, "{e}");
    assert_eq!(e.matches("No such file").count(), 1, "{e}");

    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("afile");
    std::fs::write(&file, "x").unwrap();
    let target = file.join("p.txt");
    let o = twophase(&["pack", "--n", "10", "--out", target.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains(&format!("{}: cannot write", target.display())),
        "{e}"
    );
    assert_eq!(e.matches("(os error").count(), 1, "{e}");
}

#[test]
fn a_huge_scene_line_is_not_echoed_whole() {
    let text = format!("packing = \"p\"\nx = [{} 1 2]\n", "1,".repeat(100_000));
    let e = Scene::from_toml(&text, Path::new("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.len() < 1000, "{} characters", e.len());
    assert!(
        e.starts_with("s.toml: TOML parse error at line 2, column 200009"),
        "{e}"
    );
    assert!(e.contains(" characters)\n"), "{e}");
}
