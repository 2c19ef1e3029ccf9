//! The regular (weighted Delaunay) triangulation of weighted points, through CGAL.
//!
//! This module owns the call into the C++ shim (`cpp/regular_shim.cpp`) and nothing else: it
//! takes weighted points in insertion order and returns the finite cells (4 vertex ids each, in
//! CGAL's storage order), their neighbours and the hidden points. It knows nothing of walls,
//! pores or fluids.

use std::ffi::{c_char, c_void, CStr};

/// Marks "the neighbour across this facet is an infinite cell".
pub const INFINITE: u32 = u32::MAX;

/// A finite regular triangulation.
#[derive(Clone, Debug, Default)]
pub struct Triangulation {
    /// Vertex ids of each finite cell, in CGAL's vertex order (positively oriented).
    pub cells: Vec<[u32; 4]>,
    /// `neighbors[c][j]` is the cell across the facet opposite vertex `j` of cell `c`, or
    /// [`INFINITE`].
    pub neighbors: Vec<[u32; 4]>,
    /// Ids of the input points that are not vertices at the end (hidden by heavier neighbours).
    pub hidden: Vec<u32>,
    /// Seconds in CGAL (insertion and numbering the cells).
    pub cgal_s: f64,
    /// Seconds copying the cells out of CGAL and freeing it.
    pub copy_s: f64,
}

/// Why a triangulation could not be built.
#[derive(Debug, thiserror::Error)]
pub enum TriangulationError {
    #[error("point {index} has a non-finite coordinate or weight ({x}, {y}, {z}; w = {w})")]
    NonFinite {
        index: usize,
        x: f64,
        y: f64,
        z: f64,
        w: f64,
    },
    #[error("the triangulation has dimension {0} < 3 (all points coplanar or fewer than 4)")]
    Degenerate(i32),
    #[error("CGAL failed: {0}")]
    Cgal(String),
    #[error("too many points for 32-bit ids: {0}")]
    TooMany(usize),
}

extern "C" {
    fn tp_cgal_version() -> *const c_char;
    fn tp_rt_build(
        n: usize,
        xyz: *const f64,
        w: *const f64,
        ids: *const u32,
        bbox: *const f64,
        err: *mut c_char,
        err_len: usize,
    ) -> *mut c_void;
    fn tp_rt_dimension(h: *const c_void) -> i32;
    fn tp_rt_num_cells(h: *const c_void) -> usize;
    fn tp_rt_num_vertices(h: *const c_void) -> usize;
    fn tp_rt_build_seconds(h: *const c_void) -> f64;
    fn tp_rt_fill(h: *const c_void, cells: *mut u32, neighbors: *mut u32, vertex_ids: *mut u32);
    fn tp_rt_free(h: *mut c_void);
}

/// The CGAL version the shim was compiled against, e.g. `5.5.1`.
pub fn cgal_version() -> String {
    // SAFETY: the shim returns a pointer to a static NUL-terminated string.
    unsafe { CStr::from_ptr(tp_cgal_version()) }
        .to_string_lossy()
        .into_owned()
}

/// Regular triangulation of the weighted points `(points[i], weights[i])` with vertex ids
/// `ids[i]`, inserted one by one in the given order (no spatial sort), so that the cell and
/// vertex order equal those of any code that inserts the same sequence into the same CGAL.
///
/// Ids must be unique and `< u32::MAX`. `dense_box` (min and max corners), where most points
/// lie, lets each point location start next to the new point; it changes only the speed, not
/// the triangulation (the located cell does not depend on the walk's start).
pub fn regular_triangulation(
    points: &[[f64; 3]],
    weights: &[f64],
    ids: &[u32],
    dense_box: Option<([f64; 3], [f64; 3])>,
) -> Result<Triangulation, TriangulationError> {
    assert_eq!(points.len(), weights.len());
    assert_eq!(points.len(), ids.len());
    if points.len() >= u32::MAX as usize {
        return Err(TriangulationError::TooMany(points.len()));
    }
    for (index, (p, &w)) in points.iter().zip(weights).enumerate() {
        if !(p.iter().all(|x| x.is_finite()) && w.is_finite()) {
            return Err(TriangulationError::NonFinite {
                index,
                x: p[0],
                y: p[1],
                z: p[2],
                w,
            });
        }
    }
    let mut err = vec![0 as c_char; 512];
    let bbox: Option<[f64; 6]> =
        dense_box.map(|(lo, hi)| [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]);
    // SAFETY: the pointers are valid for the lengths passed; the shim copies what it needs and
    // returns either null (with a message) or a handle we free below.
    unsafe {
        let h = tp_rt_build(
            points.len(),
            points.as_ptr() as *const f64,
            weights.as_ptr(),
            ids.as_ptr(),
            bbox.as_ref().map_or(std::ptr::null(), |b| b.as_ptr()),
            err.as_mut_ptr(),
            err.len(),
        );
        if h.is_null() {
            let msg = CStr::from_ptr(err.as_ptr()).to_string_lossy().into_owned();
            return Err(TriangulationError::Cgal(msg));
        }
        let dim = tp_rt_dimension(h);
        if dim < 3 {
            tp_rt_free(h);
            return Err(TriangulationError::Degenerate(dim));
        }
        let cgal_s = tp_rt_build_seconds(h);
        let t = std::time::Instant::now();
        let nc = tp_rt_num_cells(h);
        let nv = tp_rt_num_vertices(h);
        // The shim writes straight into these (no copy on either side); the infinite cell's
        // index is already INFINITE (u32::MAX).
        let mut cells = vec![[0u32; 4]; nc];
        let mut neighbors = vec![[0u32; 4]; nc];
        let mut vertex_ids = vec![0u32; nv];
        tp_rt_fill(
            h,
            cells.as_mut_ptr() as *mut u32,
            neighbors.as_mut_ptr() as *mut u32,
            vertex_ids.as_mut_ptr(),
        );
        tp_rt_free(h);
        let max_id = ids.iter().copied().max().unwrap_or(0) as usize;
        let mut present = vec![false; max_id + 1];
        for &v in &vertex_ids {
            if let Some(p) = present.get_mut(v as usize) {
                *p = true;
            }
        }
        let hidden = ids
            .iter()
            .copied()
            .filter(|&id| !present[id as usize])
            .collect();
        Ok(Triangulation {
            cells,
            neighbors,
            hidden,
            cgal_s,
            copy_s: t.elapsed().as_secs_f64(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_tetrahedron() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let t = regular_triangulation(&pts, &[0.0; 4], &[10, 11, 12, 13], None).unwrap();
        assert_eq!(t.cells.len(), 1);
        assert!(t.hidden.is_empty());
        let mut v = t.cells[0];
        v.sort();
        assert_eq!(v, [10, 11, 12, 13]);
        assert_eq!(t.neighbors[0], [INFINITE; 4]);
    }

    #[test]
    fn heavy_point_hides_light_one() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.25, 0.25, 0.25],
        ];
        // The centre point has a negative power distance advantage: all others are heavy.
        let t = regular_triangulation(&pts, &[1.0, 1.0, 1.0, 1.0, 0.0], &[0, 1, 2, 3, 4], None)
            .unwrap();
        assert_eq!(t.hidden, vec![4]);
    }

    #[test]
    fn location_hints_do_not_change_the_triangulation() {
        // A random cloud of weighted points plus six far "walls" inserted first, as the network
        // does: the hinted build must give the same cells, in the same order, with the same
        // vertex order and neighbours.
        let mut state = 12345u64;
        let mut unit = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        // Wall spheres of radius 5e4 tangent to the faces of the unit box from outside.
        let mut pts = vec![
            [-5e4, 0.5, 0.5],
            [1.0 + 5e4, 0.5, 0.5],
            [0.5, -5e4, 0.5],
            [0.5, 1.0 + 5e4, 0.5],
            [0.5, 0.5, -5e4],
            [0.5, 0.5, 1.0 + 5e4],
        ];
        let mut w = vec![5e4 * 5e4; 6];
        for _ in 0..3000 {
            pts.push([unit(), unit(), unit()]);
            let r = 0.01 + 0.02 * unit();
            w.push(r * r);
        }
        let ids: Vec<u32> = (0..pts.len() as u32).collect();
        let plain = regular_triangulation(&pts, &w, &ids, None).unwrap();
        let hinted = regular_triangulation(&pts, &w, &ids, Some(([0.0; 3], [1.0; 3]))).unwrap();
        assert!(plain.cells.len() > 10_000, "{} cells", plain.cells.len());
        assert_eq!(plain.cells, hinted.cells);
        assert_eq!(plain.neighbors, hinted.neighbors);
        assert_eq!(plain.hidden, hinted.hidden);
    }

    #[test]
    fn coplanar_is_an_error() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(matches!(
            regular_triangulation(&pts, &[0.0; 4], &[0, 1, 2, 3], None),
            Err(TriangulationError::Degenerate(2))
        ));
    }

    #[test]
    fn non_finite_is_rejected() {
        let pts = [
            [0.0, 0.0, f64::NAN],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        assert!(regular_triangulation(&pts, &[0.0; 4], &[0, 1, 2, 3], None).is_err());
    }
}
