//! The binary `pores.vtu` of large networks reads back with an independent VTK reader (Python
//! `meshio`, from PyPI) with the expected counts, points, cells and cell data. Skips, saying
//! so, when python3 or meshio is missing (`pip install meshio`).

use std::path::Path;
use std::process::Command;
use twophase::drainage::{drain_stepped, Normalisation, Rules, Schedule};
use twophase::network::build_network;
use twophase::output::vtk::{pores_vtu, PoreFrames, SavedStep};
use twophase::packing::read_packing;
use twophase::profile::{NetworkOptions, Profile};

const READER: &str = r#"
import json, struct, sys
import meshio
m = meshio.read(sys.argv[1])
# floats as their bit patterns: JSON readers need not round decimals correctly
bits = lambda x: struct.unpack("<Q", struct.pack("<d", float(x)))[0]
cells = m.cells_dict["tetra"]
out = {
    "n_points": int(m.points.shape[0]),
    "n_cells": int(cells.shape[0]),
    "block_types": [b.type for b in m.cells],
    "cells_head": cells[:50].tolist(),
    "points_head": [[bits(x) for x in p] for p in m.points[:50]],
    "last_point": [bits(x) for x in m.points[-1]],
    "data": {k: [bits(x) for x in v[0].ravel()] for k, v in m.cell_data.items()},
}
json.dump(out, sys.stdout)
"#;

fn meshio_available() -> bool {
    Command::new("python3")
        .args(["-c", "import meshio"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

#[test]
fn vtu_reads_back_with_meshio() {
    if !meshio_available() {
        eprintln!("skipping vtu_reads_back_with_meshio: python3 with meshio not found (pip install meshio)");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (packing, _) = read_packing(&root.join("reference-data/n1000/packing.txt")).unwrap();
    let options = NetworkOptions::for_profile(Profile::Yade);
    let net = build_network(&packing, None, &options, Default::default(), true).unwrap();
    let input = net.drainage_input(10.0, true);
    let units = Normalisation {
        surface_tension: 10.0,
        length: 0.2,
    };
    let schedule = Schedule::arange(1e-5, 0.5, 15.0, units).unwrap();
    let r = drain_stepped(&input, Rules::YADE, &schedule).unwrap();
    let saved = [
        SavedStep {
            step: 5,
            label: "step0005".into(),
        },
        SavedStep {
            step: 29,
            label: "step0029".into(),
        },
    ];
    let bytes = pores_vtu(&PoreFrames {
        net: &net,
        packing: &packing,
        drained_step: &r.drained_step,
        trapped_step: &r.trapped_step,
        saved: &saved,
        title: "test",
    });
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("pores.vtu");
    std::fs::write(&file, &bytes).unwrap();
    let out = Command::new("python3")
        .args(["-c", READER, file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "meshio failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    let n = packing.len();
    let wall_vertices: usize = net.pore_n_walls.iter().map(|&k| k as usize).sum();
    assert_eq!(v["n_points"], n + wall_vertices);
    assert_eq!(v["n_cells"], net.n_pores());
    assert_eq!(v["block_types"], serde_json::json!(["tetra"]));
    // interior cells point at the sphere centres themselves
    let cells = v["cells_head"].as_array().unwrap();
    for (c, cell) in cells.iter().enumerate() {
        let ids: Vec<u64> = cell
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        for (j, &id) in ids.iter().enumerate() {
            let vtx = net.pore_vertices[c][j] as usize;
            if vtx < n {
                assert_eq!(id as usize, vtx, "cell {c} vertex {j}");
            } else {
                assert!(id as usize >= n, "a wall vertex is a point of its own");
            }
        }
    }
    for (i, p) in v["points_head"].as_array().unwrap().iter().enumerate() {
        let c = packing.centers[i];
        let p: Vec<f64> = p
            .as_array()
            .unwrap()
            .iter()
            .map(|x| f64::from_bits(x.as_u64().unwrap()))
            .collect();
        assert_eq!(p, vec![c.x, c.y, c.z], "point {i}");
    }
    // the last point is a projected wall vertex: on a wall plane
    let walls = net.walls.unwrap();
    let last: Vec<f64> = v["last_point"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| f64::from_bits(x.as_u64().unwrap()))
        .collect();
    assert!(
        walls.0.iter().any(|w| last[w.axis] == w.plane),
        "{last:?} on no wall plane"
    );
    let data = &v["data"];
    let column = |name: &str| -> Vec<f64> {
        data[name]
            .as_array()
            .unwrap_or_else(|| panic!("no {name} in {data}"))
            .iter()
            .map(|x| f64::from_bits(x.as_u64().unwrap()))
            .collect()
    };
    let as_f64 = |xs: &[i32]| xs.iter().map(|&x| x as f64).collect::<Vec<_>>();
    assert_eq!(column("drained_step"), as_f64(&r.drained_step));
    assert_eq!(column("trapped_step"), as_f64(&r.trapped_step));
    assert_eq!(column("void_volume"), net.pore_void_volume);
    let walls_col: Vec<f64> = net.pore_n_walls.iter().map(|&k| k as f64).collect();
    assert_eq!(column("n_walls"), walls_col);
    let nw: usize = column("reservoir").iter().filter(|&&x| x == 2.0).count();
    assert_eq!(nw, net.pore_touches_nw.iter().filter(|&&b| b).count());
    let drained_at_29 = column("phase_step0029")
        .iter()
        .filter(|&&x| x == 1.0)
        .count();
    assert_eq!(drained_at_29, r.wrc[29].n_drained as usize);
    assert!(drained_at_29 > 0, "the schedule drains something");
}
