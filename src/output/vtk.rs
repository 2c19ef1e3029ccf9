//! ParaView output: the pores as tetrahedra, with their phase at the saved steps as cell data.
//!
//! * [`pores_vtk`]: a legacy ASCII unstructured grid (`pores.vtk`), points written per cell (4
//!   per tetrahedron, none shared), for networks up to [`LARGE_NETWORK_PORES`] pores;
//! * [`pores_vtu`]: a VTK XML unstructured grid (`pores.vtu`), binary (raw appended data), the
//!   sphere centres shared by the cells that have them: about 60 bytes per pore instead of the
//!   legacy file's 330, for larger networks.
//!
//! Wall vertices (Yade's far-away fictitious spheres) are drawn on their wall plane: each is
//! replaced by the projection onto the plane of the mean of the cell's real vertices, so wall
//! cells keep their shape inside the box (one point per wall vertex of each cell).

use super::text::{push_f64, push_int, render_rows};
use crate::geometry::Vec3;
use crate::network::{PoreNetwork, Reservoir};
use crate::packing::Packing;
use rayon::prelude::*;
use std::fmt::Write as _;

/// Above this many pores (about 160 000 spheres) a scene writes neither the VTK file nor the
/// figures unless it asks for them (`[output] large_outputs = true`), and then writes the
/// binary `pores.vtu` rather than the legacy `pores.vtk`: at 10⁶ spheres the legacy file would
/// take 2.1 GB and half a minute.
pub const LARGE_NETWORK_PORES: usize = 1_000_000;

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

/// What both VTK writers draw: the network on its grain positions, each pore's drained and
/// trapped step, the steps whose phases are saved, a title.
#[derive(Clone, Copy)]
pub struct PoreFrames<'a> {
    pub net: &'a PoreNetwork,
    pub packing: &'a Packing,
    pub drained_step: &'a [i32],
    pub trapped_step: &'a [i32],
    pub saved: &'a [SavedStep],
    pub title: &'a str,
}

/// The parts of [`PoreFrames`], for a writer's body.
type Parts<'a> = (
    &'a PoreNetwork,
    &'a Packing,
    &'a [i32],
    &'a [i32],
    &'a [SavedStep],
    &'a str,
);

impl<'a> PoreFrames<'a> {
    fn parts(&self) -> Parts<'a> {
        let f = *self;
        (
            f.net,
            f.packing,
            f.drained_step,
            f.trapped_step,
            f.saved,
            f.title,
        )
    }
}

/// [`phase_code`] of pore `c` of `net` at `step`.
fn phase_of(net: &PoreNetwork, drained: &[i32], trapped: &[i32], c: usize, step: i32) -> u8 {
    phase_code(
        drained[c],
        trapped[c],
        net.pore_touches_w[c],
        net.pore_touches_nw[c],
        step,
    )
}

/// One saved step: its index and label.
pub struct SavedStep {
    pub step: i32,
    pub label: String,
}

/// The four points of cell `c`: sphere centres, wall vertices projected (see the module doc).
fn cell_points(net: &PoreNetwork, packing: &Packing, c: usize) -> [Vec3; 4] {
    let n = net.n_spheres;
    let walls = net.walls.expect("a network built from a packing has walls");
    let point = |id: u32| -> Vec3 {
        let c = packing.centers[id as usize];
        [c.x, c.y, c.z]
    };
    let cell = net.pore_vertices[c];
    let mut mean = [0.0; 3];
    let mut k = 0usize;
    for &v in &cell {
        if (v as usize) < n {
            let p = point(v);
            mean = [mean[0] + p[0], mean[1] + p[1], mean[2] + p[2]];
            k += 1;
        }
    }
    let k = k.max(1) as f64;
    let mean = [mean[0] / k, mean[1] / k, mean[2] / k];
    cell.map(|v| {
        if (v as usize) < n {
            point(v)
        } else {
            let w = walls.0[v as usize - n];
            let mut q = mean;
            q[w.axis] = w.plane;
            q
        }
    })
}

/// The reservoir code of the VTK files: 0 none, 1 W, 2 NW.
fn reservoir_code(net: &PoreNetwork, p: usize) -> u8 {
    match net.reservoir(p) {
        Reservoir::None => 0,
        Reservoir::W => 1,
        Reservoir::NW => 2,
    }
}

/// The legacy-VTK text of the network, with `drained_step`, `trapped_step`, `reservoir`,
/// `void_volume` and one `phase_<label>` array per saved step (codes of [`phase_code`]).
pub fn pores_vtk(frames: &PoreFrames) -> String {
    let (net, packing, drained_step, trapped_step, saved, title) = frames.parts();
    let n_cells = net.n_pores();
    let mut s = String::with_capacity(n_cells * 330);
    let _ = writeln!(
        s,
        "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET UNSTRUCTURED_GRID"
    );
    let header = format!("POINTS {} double\n", 4 * n_cells);
    s.push_str(&render_rows(&header, n_cells, 4 * 60, |c, out| {
        for p in cell_points(net, packing, c) {
            push_f64(out, p[0]);
            out.push(b' ');
            push_f64(out, p[1]);
            out.push(b' ');
            push_f64(out, p[2]);
            out.push(b'\n');
        }
    }));
    let header = format!("CELLS {} {}\n", n_cells, 5 * n_cells);
    s.push_str(&render_rows(&header, n_cells, 40, |c, out| {
        let b = 4 * c;
        out.extend_from_slice(b"4");
        for k in 0..4 {
            out.push(b' ');
            push_int(out, b + k);
        }
        out.push(b'\n');
    }));
    let _ = writeln!(s, "CELL_TYPES {n_cells}");
    s.push_str(&"10\n".repeat(n_cells));
    let _ = writeln!(s, "CELL_DATA {n_cells}");
    let int_array = |s: &mut String, name: &str, value: &(dyn Fn(usize) -> i64 + Sync)| {
        let header = format!("SCALARS {name} int 1\nLOOKUP_TABLE default\n");
        s.push_str(&render_rows(&header, n_cells, 4, |c, out| {
            push_int(out, value(c));
            out.push(b'\n');
        }));
    };
    int_array(&mut s, "drained_step", &|c| drained_step[c] as i64);
    int_array(&mut s, "trapped_step", &|c| trapped_step[c] as i64);
    int_array(&mut s, "n_walls", &|c| net.pore_n_walls[c] as i64);
    int_array(&mut s, "reservoir", &|c| reservoir_code(net, c) as i64);
    let header = "SCALARS void_volume double 1\nLOOKUP_TABLE default\n";
    s.push_str(&render_rows(header, n_cells, 24, |c, out| {
        push_f64(out, net.pore_void_volume[c]);
        out.push(b'\n');
    }));
    for st in saved {
        let name = format!("phase_{}", st.label);
        int_array(&mut s, &name, &|c| {
            phase_of(net, drained_step, trapped_step, c, st.step) as i64
        });
    }
    s
}

/// A VTK XML file of raw appended arrays being assembled: the XML part and the data part.
struct Vtu {
    xml: String,
    data: Vec<u8>,
}

impl Vtu {
    /// Declares a `DataArray` whose bytes are appended (each block: its length as UInt64, then
    /// the values, little-endian).
    fn array(&mut self, vtk_type: &str, name: &str, components: usize, bytes: &[u8]) {
        let _ = writeln!(
            self.xml,
            "        <DataArray type=\"{vtk_type}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"appended\" offset=\"{}\"/>",
            self.data.len()
        );
        self.data
            .extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        self.data.extend_from_slice(bytes);
    }
}

fn le_bytes<T: Copy + Send + Sync, const W: usize>(
    values: &[T],
    to: impl Fn(T) -> [u8; W] + Sync,
) -> Vec<u8> {
    let chunks: Vec<Vec<u8>> = values
        .par_chunks(1 << 16)
        .map(|c| c.iter().flat_map(|&v| to(v)).collect())
        .collect();
    chunks.concat()
}

/// The binary VTK XML (`.vtu`) file of the network: points = the N sphere centres, then one
/// point per wall vertex of each cell (projected as in [`pores_vtk`]); the same cell arrays as
/// [`pores_vtk`] (`drained_step`, `trapped_step` as Int32, `n_walls`, `reservoir` and the
/// phases as UInt8, `void_volume` as Float64). Little-endian, raw appended data with UInt64
/// block headers, Int32 connectivity and offsets (Int64 when the counts need it).
pub fn pores_vtu(frames: &PoreFrames) -> Vec<u8> {
    let (net, packing, drained_step, trapped_step, saved, title) = frames.parts();
    let n = net.n_spheres;
    let n_cells = net.n_pores();
    // wall points: one per wall vertex of each cell, numbered after the spheres in cell order
    let mut wall_start = Vec::with_capacity(n_cells + 1);
    let mut acc = n as u64;
    for &k in &net.pore_n_walls {
        wall_start.push(acc);
        acc += u64::from(k);
    }
    let n_points = acc as usize;
    let mut points: Vec<f64> = Vec::with_capacity(3 * n_points);
    for c in &packing.centers {
        points.extend_from_slice(&[c.x, c.y, c.z]);
    }
    for c in (0..n_cells).filter(|&c| net.pore_n_walls[c] > 0) {
        let p = cell_points(net, packing, c);
        for (j, &v) in net.pore_vertices[c].iter().enumerate() {
            if v as usize >= n {
                points.extend_from_slice(&p[j]);
            }
        }
    }
    let connectivity: Vec<u64> = (0..n_cells)
        .into_par_iter()
        .flat_map_iter(|c| {
            let mut w = wall_start[c];
            net.pore_vertices[c].map(|v| {
                if (v as usize) < n {
                    u64::from(v)
                } else {
                    w += 1;
                    w - 1
                }
            })
        })
        .collect();
    let wide = n_points >= i32::MAX as usize || 4 * n_cells >= i32::MAX as usize;
    let ints = |v: &[u64]| -> (&'static str, Vec<u8>) {
        if wide {
            ("Int64", le_bytes(v, |x| (x as i64).to_le_bytes()))
        } else {
            ("Int32", le_bytes(v, |x| (x as i32).to_le_bytes()))
        }
    };
    let mut f = Vtu {
        xml: String::new(),
        data: Vec::with_capacity(n_cells * 60 + n_points * 24),
    };
    let _ = write!(
        f.xml,
        "<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">\n      <Points>\n",
        title.replace("--", "- -")
    );
    f.array("Float64", "Points", 3, &le_bytes(&points, f64::to_le_bytes));
    drop(points);
    f.xml.push_str("      </Points>\n      <Cells>\n");
    let (t, b) = ints(&connectivity);
    drop(connectivity);
    f.array(t, "connectivity", 1, &b);
    let offsets: Vec<u64> = (1..=n_cells as u64).map(|c| 4 * c).collect();
    let (t, b) = ints(&offsets);
    f.array(t, "offsets", 1, &b);
    f.array("UInt8", "types", 1, &vec![10u8; n_cells]);
    f.xml
        .push_str("      </Cells>\n      <CellData Scalars=\"drained_step\">\n");
    f.array(
        "Int32",
        "drained_step",
        1,
        &le_bytes(drained_step, i32::to_le_bytes),
    );
    f.array(
        "Int32",
        "trapped_step",
        1,
        &le_bytes(trapped_step, i32::to_le_bytes),
    );
    f.array("UInt8", "n_walls", 1, &net.pore_n_walls);
    let reservoir: Vec<u8> = (0..n_cells).map(|c| reservoir_code(net, c)).collect();
    f.array("UInt8", "reservoir", 1, &reservoir);
    f.array(
        "Float64",
        "void_volume",
        1,
        &le_bytes(&net.pore_void_volume, f64::to_le_bytes),
    );
    for st in saved {
        let phase: Vec<u8> = (0..n_cells)
            .into_par_iter()
            .map(|c| phase_of(net, drained_step, trapped_step, c, st.step))
            .collect();
        f.array("UInt8", &format!("phase_{}", st.label), 1, &phase);
    }
    f.xml.push_str(
        "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _",
    );
    let mut out = f.xml.into_bytes();
    out.reserve(f.data.len() + 32);
    out.extend_from_slice(&f.data);
    out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    out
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
