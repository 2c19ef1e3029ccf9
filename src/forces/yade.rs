//! Yade-profile forces: Yade 2023.02a's `computeFacetPoreForcesWithCache` (docs/yade-2pfv.md §6), as its
//! cached path computes them.
//!
//! Precomputation ([`YadeForces::new`], once per network, parallel over cells): per cell the
//! four "unit force vectors" u_c,k — the force on vertex k of cell c per unit pressure in c —
//! accumulated over the cell's facets with a finite neighbour, in Yade's order (facet j = 0..3;
//! for each, the wall term of vertex j, then for y = 0..3 the fluid-area term and the
//! cross-section term of facet vertex y). Evaluation ([`YadeForces::forces`], O(cells)):
//! F_b = Σ_c u_c,k·p_c over the cells c in id order, exactly as Yade sums them from its second
//! `computeCapillaryForce()` on.

use super::facet::{facet_geometry_yade, weighted_circumcenter, FacetGeometry};
use super::{BodyForces, ForcesError};
use crate::geometry::vec3::{add, div, scale, sub, Vec3};
use crate::geometry::CellVertex;
use crate::network::{PoreNetwork, FACET_VERTICES};
use crate::packing::Packing;
use crate::triangulation::INFINITE;
use rayon::prelude::*;

/// The per-network cache of Yade's force computation.
#[derive(Clone, Debug, Default)]
pub struct YadeForces {
    /// N: spheres are bodies 0..N−1, walls N..N+5.
    pub n_spheres: usize,
    /// Vertex ids of each cell (storage order).
    pub pore_vertices: Vec<[u32; 4]>,
    /// u_c,k: force on vertex k of cell c per unit pressure of c.
    pub unit: Vec<[Vec3; 4]>,
    /// Facets (cell, j) with S0 ≠ 0 (their cell's unit vectors do not sum to zero).
    pub n_overlap_facets: usize,
}

/// Yade's per-facet contributions to the unit force vectors of one cell.
pub(crate) fn cell_unit_forces(
    cell: &[CellVertex; 4],
    neighbors: &[u32; 4],
    centers: &[Vec3],
    c: usize,
) -> ([Vec3; 4], usize) {
    let mut unit = [[0.0; 3]; 4];
    let mut overlaps = 0;
    for j in 0..4 {
        let nb = neighbors[j];
        if nb == INFINITE {
            continue;
        }
        let g: FacetGeometry = facet_geometry_yade(cell, j, &centers[c], &centers[nb as usize]);
        if g.overlap != 0.0 {
            overlaps += 1;
        }
        let s = g.area_vector;
        let normal = div(&s, g.area);
        let fluid = scale(&s, g.fluid_ratio);
        if let CellVertex::Wall(w) = &cell[j] {
            let proj = s[w.axis].abs();
            unit[j] = add(&unit[j], &scale(&w.normal(), -proj));
        }
        let facet_unit = scale(&[-fluid[0], -fluid[1], -fluid[2]], g.inv_solid_line);
        for (y, &k) in FACET_VERTICES[j].iter().enumerate() {
            unit[k] = add(&unit[k], &scale(&facet_unit, g.solid_lines[y]));
            if !cell[k].is_wall() {
                unit[k] = sub(&unit[k], &scale(&normal, g.cross_sections[y]));
            }
        }
    }
    (unit, overlaps)
}

/// Weighted circumcentres of every cell, in parallel.
pub(crate) fn circumcenters(
    net: &PoreNetwork,
    packing: &Packing,
) -> Result<Vec<Vec3>, ForcesError> {
    net.walls.ok_or(ForcesError::NoWalls)?;
    Ok((0..net.n_pores())
        .into_par_iter()
        .map(|c| weighted_circumcenter(&net.cell_vertices(packing, c)))
        .collect())
}

impl YadeForces {
    /// The cache of `net` (built from `packing`). O(cells), parallel over cells.
    pub fn new(net: &PoreNetwork, packing: &Packing) -> Result<YadeForces, ForcesError> {
        super::check_network(net, packing)?;
        net.walls.ok_or(ForcesError::NoWalls)?;
        let centers = circumcenters(net, packing)?;
        let per_cell: Vec<([Vec3; 4], usize)> = (0..net.n_pores())
            .into_par_iter()
            .map(|c| {
                let cell = net.cell_vertices(packing, c);
                cell_unit_forces(&cell, &net.pore_neighbors[c], &centers, c)
            })
            .collect();
        let n_overlap_facets = per_cell.iter().map(|x| x.1).sum();
        Ok(YadeForces {
            n_spheres: net.n_spheres,
            pore_vertices: net.pore_vertices.clone(),
            unit: per_cell.into_iter().map(|x| x.0).collect(),
            n_overlap_facets,
        })
    }

    /// Number of cells.
    pub fn n_pores(&self) -> usize {
        self.unit.len()
    }

    /// The force on every body for the pore pressures `pressure` (one per cell): Σ_c u_c,k·p_c,
    /// summed per body over the cells in id order (Yade's cached path, to the bit). O(cells).
    pub fn forces(&self, pressure: &[f64]) -> Result<BodyForces, ForcesError> {
        if pressure.len() != self.n_pores() {
            return Err(ForcesError::Length {
                what: "pressure",
                len: pressure.len(),
                expected: self.n_pores(),
            });
        }
        let mut out = BodyForces::zero(self.n_spheres);
        for ((verts, unit), &p) in self.pore_vertices.iter().zip(&self.unit).zip(pressure) {
            for k in 0..4 {
                let f = &mut out.force[verts[k] as usize];
                *f = add(f, &scale(&unit[k], p));
            }
        }
        Ok(out)
    }
}
