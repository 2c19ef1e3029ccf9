//! ParaView output: the pores as tetrahedra of a legacy VTK unstructured grid, with their
//! phase at the saved steps as cell data.
//!
//! Wall vertices (Yade's far-away fictitious spheres) are drawn on their wall plane: each is
//! replaced by the projection onto the plane of the mean of the cell's real vertices, so wall
//! cells keep their shape inside the box. Points are written per cell (4 per tetrahedron), so
//! no point is shared between a wall cell and its neighbours.

use crate::geometry::Vec3;
use crate::network::PoreNetwork;
use crate::packing::Packing;
use std::fmt::Write as _;

/// Phase code of a pore at a step: 0 wetting, 1 non-wetting, 2 trapped wetting, 3 W reservoir,
/// 4 NW reservoir.
pub fn phase_code(
    drained_step: i32,
    trapped_step: i32,
    reservoir_w: bool,
    reservoir_nw: bool,
    step: i32,
) -> u8 {
    if reservoir_nw {
        4
    } else if reservoir_w {
        3
    } else if drained_step >= 0 && drained_step <= step {
        1
    } else if trapped_step >= 0 && trapped_step <= step {
        2
    } else {
        0
    }
}

/// One saved step: its index and label.
pub struct SavedStep {
    pub step: i32,
    pub label: String,
}

/// The legacy-VTK text of the network, with `drained_step`, `trapped_step`, `reservoir`,
/// `void_volume` and one `phase_<label>` array per saved step (codes of [`phase_code`]).
pub fn pores_vtk(
    net: &PoreNetwork,
    packing: &Packing,
    drained_step: &[i32],
    trapped_step: &[i32],
    saved: &[SavedStep],
    title: &str,
) -> String {
    let n = net.n_spheres;
    let walls = net.walls.expect("a network built from a packing has walls");
    let point = |id: u32| -> Vec3 {
        let c = packing.centers[id as usize];
        [c.x, c.y, c.z]
    };
    let n_cells = net.n_pores();
    let mut s = String::with_capacity(n_cells * 200);
    let _ = writeln!(
        s,
        "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET UNSTRUCTURED_GRID"
    );
    let _ = writeln!(s, "POINTS {} double", 4 * n_cells);
    for cell in &net.pore_vertices {
        let real: Vec<Vec3> = cell
            .iter()
            .filter(|&&v| (v as usize) < n)
            .map(|&v| point(v))
            .collect();
        let mean = real
            .iter()
            .fold([0.0; 3], |m, p| [m[0] + p[0], m[1] + p[1], m[2] + p[2]]);
        let k = real.len().max(1) as f64;
        let mean = [mean[0] / k, mean[1] / k, mean[2] / k];
        for &v in cell {
            let p = if (v as usize) < n {
                point(v)
            } else {
                let w = walls.0[v as usize - n];
                let mut q = mean;
                q[w.axis] = w.plane;
                q
            };
            let _ = writeln!(s, "{:?} {:?} {:?}", p[0], p[1], p[2]);
        }
    }
    let _ = writeln!(s, "CELLS {} {}", n_cells, 5 * n_cells);
    for c in 0..n_cells {
        let b = 4 * c;
        let _ = writeln!(s, "4 {} {} {} {}", b, b + 1, b + 2, b + 3);
    }
    let _ = writeln!(s, "CELL_TYPES {n_cells}");
    for _ in 0..n_cells {
        s.push_str("10\n");
    }
    let _ = writeln!(s, "CELL_DATA {n_cells}");
    let int_array = |s: &mut String, name: &str, values: &mut dyn Iterator<Item = i64>| {
        let _ = writeln!(s, "SCALARS {name} int 1\nLOOKUP_TABLE default");
        for v in values {
            let _ = writeln!(s, "{v}");
        }
    };
    int_array(
        &mut s,
        "drained_step",
        &mut drained_step.iter().map(|&x| x as i64),
    );
    int_array(
        &mut s,
        "trapped_step",
        &mut trapped_step.iter().map(|&x| x as i64),
    );
    int_array(
        &mut s,
        "n_walls",
        &mut net.pore_n_walls.iter().map(|&x| x as i64),
    );
    int_array(
        &mut s,
        "reservoir",
        &mut (0..n_cells).map(|p| match net.reservoir(p) {
            crate::network::Reservoir::None => 0,
            crate::network::Reservoir::W => 1,
            crate::network::Reservoir::NW => 2,
        }),
    );
    let _ = writeln!(s, "SCALARS void_volume double 1\nLOOKUP_TABLE default");
    for v in &net.pore_void_volume {
        let _ = writeln!(s, "{v:?}");
    }
    for st in saved {
        let name = format!("phase_{}", st.label);
        int_array(
            &mut s,
            &name,
            &mut (0..n_cells).map(|c| {
                phase_code(
                    drained_step[c],
                    trapped_step[c],
                    net.pore_touches_w[c],
                    net.pore_touches_nw[c],
                    st.step,
                ) as i64
            }),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_codes() {
        assert_eq!(phase_code(-1, -1, false, false, 5), 0);
        assert_eq!(phase_code(3, -1, false, false, 5), 1);
        assert_eq!(phase_code(7, -1, false, false, 5), 0);
        assert_eq!(phase_code(-1, 4, false, false, 5), 2);
        assert_eq!(phase_code(-1, -1, true, false, 5), 3);
        assert_eq!(phase_code(-1, -1, true, true, 5), 4);
    }
}
