//! `twophase drain` on generic networks: outputs, profiles, conventions and clean failures.

use std::path::Path;
use std::process::Command;

fn write(dir: &Path, pores: &str, throats: &str) {
    std::fs::write(dir.join("pores.csv"), pores).unwrap();
    std::fs::write(dir.join("throats.csv"), throats).unwrap();
}

fn drain(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twophase"))
        .arg("drain")
        .args(args)
        .output()
        .unwrap()
}

// NW inlet 0 – 1 – 2 – outlet 3, and a pocket 4 off 1.
const PORES: &str = "id,volume,is_inlet,is_outlet\n0,1,1,0\n1,1,0,0\n2,2,0,0\n3,1,0,1\n4,1,0,0\n";
const THROATS: &str =
    "id,pore1,pore2,entry_pressure\n10,0,1,1.0\n11,1,2,2.0\n12,2,3,3.0\n13,1,4,5.0\n";

#[test]
fn exact_profile_writes_all_tables() {
    let net = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    write(net.path(), PORES, THROATS);
    let o = drain(&[
        "--network",
        net.path().to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wrc = std::fs::read_to_string(out.path().join("wrc.csv")).unwrap();
    // events: 1 at 1 (traps the pocket 4), 2 at 2
    assert_eq!(
        wrc,
        "step,pc,pc_norm,sw,n_drained,n_trapped,sw_with_walls\n\
         0,1.0,1.0,0.75,1,1,0.6666666666666666\n\
         1,2.0,2.0,0.25,2,1,0.3333333333333333\n"
    );
    let states = std::fs::read_to_string(out.path().join("pore_states.csv")).unwrap();
    assert_eq!(
        states,
        "id,drained_step,trapped_step\n0,0,-1\n1,0,-1\n2,1,-1\n3,-1,-1\n4,-1,0\n"
    );
    let events = std::fs::read_to_string(out.path().join("events.csv")).unwrap();
    assert_eq!(
        events,
        "order,pc,entry_pressure,throat,id,n_trapped,level\n0,1.0,1.0,0,1,1,0\n1,2.0,2.0,1,2,0,1\n"
    );
    assert!(out.path().join("pore_events.csv").exists());
}

#[test]
fn yade_profile_with_a_normalised_schedule_and_openpnm_convention() {
    let net = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    write(net.path(), PORES, THROATS);
    let o = drain(&[
        "--network",
        net.path().to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--profile",
        "yade",
        "--schedule",
        "arange:0.5,1,4",
        "--surface-tension",
        "2",
        "--length",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wrc = std::fs::read_to_string(out.path().join("wrc.csv")).unwrap();
    // pc = 1, 3, 5, 7: strict, so 1 does not open throat 10; 3 opens 10 and 11 (closure)
    assert!(
        wrc.contains("\n0,1.0,0.5,1.0,0,0,0.8333333333333334\n"),
        "{wrc}"
    );
    assert!(wrc.contains("\n1,3.0,1.5,"), "{wrc}");
    assert!(!out.path().join("events.csv").exists());

    let o = drain(&[
        "--network",
        net.path().to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--convention",
        "openpnm",
        "--schedule",
        "list:1,3",
    ]);
    assert!(o.status.success());
    let states = std::fs::read_to_string(out.path().join("pore_states.csv")).unwrap();
    // ≥: pc = 1 opens throat 10; the pocket 4 is trapped by that event
    assert_eq!(
        states,
        "id,drained_step,trapped_step\n0,0,-1\n1,0,-1\n2,1,-1\n3,-1,-1\n4,-1,0\n"
    );
}

#[test]
fn bad_input_fails_cleanly_and_writes_nothing() {
    let cases = [
        (
            "id,volume,is_inlet,is_outlet\n0,1,1,0\n1,-2,0,1\n",
            THROATS,
            "pores.csv: line 3: volume `-2` is negative",
        ),
        (
            PORES,
            "id,pore1,pore2,entry_pressure\n10,0,1,x\n",
            "throats.csv: line 2: entry_pressure `x` is not a number",
        ),
        (
            PORES,
            "id,pore1,pore2,entry_pressure\n10,0,99,1\n",
            "throats.csv: line 2: pore2 99 is not a pore id in pores.csv",
        ),
        (
            "id,volume,is_inlet,is_outlet\n0,1,0,0\n1,1,0,1\n",
            THROATS,
            "no pore has is_inlet set",
        ),
        (
            "id,volume,is_inlet,is_outlet\n0,1,1,0\n1,1,0,0\n",
            "id,pore1,pore2,entry_pressure\n10,0,1,1\n",
            "no pore has is_outlet set: trapping needs an outlet",
        ),
    ];
    for (pores, throats, msg) in cases {
        let net = tempfile::tempdir().unwrap();
        let out = tempfile::tempdir().unwrap();
        let out_dir = out.path().join("results");
        write(net.path(), pores, throats);
        let o = drain(&[
            "--network",
            net.path().to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(msg), "expected `{msg}` in: {err}");
        assert!(!out_dir.exists(), "nothing may be written on error");
    }
    let o = drain(&[
        "--network",
        "/nonexistent",
        "--out",
        "/tmp/x",
        "--schedule",
        "list:2,1",
    ]);
    assert!(!o.status.success());
    let o = drain(&["--network", "/nonexistent", "--out", "/tmp/x"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/pores.csv"));
}

/// The network of PORES/THROATS under OpenPNM's names: no id columns (ids are row numbers, so
/// the throat ids differ from THROATS' 10..13), dotted names, an object prefix, floats for
/// the connections (as pandas writes a column with gaps).
#[test]
fn openpnm_column_names_and_its_single_file_export() {
    use twophase::drainage::generic::{parse_generic, read_generic};
    let canonical = parse_generic(
        Path::new("pores.csv"),
        PORES,
        Path::new("throats.csv"),
        THROATS,
    )
    .unwrap();
    let pores = "pore.coords[0],pore.volume,pore.inlet,pore.outlet\n\
                 0,1,True,False\n0,1,False,False\n0,2,False,False\n0,1,False,True\n0,1,False,False\n";
    let throats = "net.throat.conns[0],net.throat.conns[1],net.throat.entry_pressure\n\
                   0.0,1.0,1.0\n1.0,2.0,2.0\n2.0,3.0,3.0\n1.0,4.0,5.0\n";
    let g = parse_generic(Path::new("p.csv"), pores, Path::new("t.csv"), throats).unwrap();
    assert_eq!(g.network, canonical.network);
    assert_eq!(g.pore_ids, canonical.pore_ids);
    assert_eq!(g.throat_ids, vec![0, 1, 2, 3]);
    // pore_id / throat_id
    let g = parse_generic(
        Path::new("p.csv"),
        &PORES.replacen("id,", "pore_id,", 1),
        Path::new("t.csv"),
        &THROATS.replacen("id,", "throat_id,", 1),
    )
    .unwrap();
    assert_eq!(g, canonical);

    // one file, as network_to_csv writes it: throat rows, pore columns empty past Np
    let joined = "throat.conns[0],throat.conns[1],throat.entry_pressure,pore.volume,pore.inlet,pore.outlet\n\
                  0,1,1.0,1.0,True,False\n1,2,2.0,1.0,False,False\n2,3,3.0,2.0,False,False\n\
                  1,4,5.0,1.0,False,True\n,,,1.0,False,False\n";
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("net.csv");
    std::fs::write(&file, joined).unwrap();
    let g = read_generic(&file).unwrap();
    assert_eq!(g.network, canonical.network);
    let out = tempfile::tempdir().unwrap();
    let o = drain(&[
        "--network",
        file.to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wrc = std::fs::read_to_string(out.path().join("wrc.csv")).unwrap();
    assert!(
        wrc.ends_with("1,2.0,2.0,0.25,2,1,0.3333333333333333\n"),
        "{wrc}"
    );

    // a missing column lists its names
    let e = parse_generic(
        Path::new("p.csv"),
        "pore.volume,pore.inlet\n1,1\n",
        Path::new("t.csv"),
        THROATS,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "p.csv: missing column `is_outlet` (under any of the names `is_outlet`, `pore.outlet`, `pore.is_outlet`; header has: pore.volume,pore.inlet)"
    );
}
