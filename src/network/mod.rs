//! The pore network of a packing: pores (finite cells of the regular triangulation, walls
//! included as Yade's fictitious spheres) and throats (facets shared by two finite cells), with
//! volumes, body radii, entry radii and reservoir classes.
//!
//! This module owns turning a packing and a triangulation into those arrays, under the
//! switches of [`NetworkOptions`], and turning the arrays into drainage's plain-data input
//! ([`PoreNetwork::drainage_input`]). It knows nothing of invasion, forces or files.

mod build;
mod checks;
mod drainage_input;

pub use build::{build_network, NetworkError};
pub use checks::{both_reservoirs_warning, NetworkChecks};

use crate::profile::NetworkOptions;
use crate::walls::WallSpheres;
use serde::{Deserialize, Serialize};

/// Facet `j` of a cell is the triangle opposite vertex `j`, with its vertices in this order
/// (docs/yade-2pfv.md §0).
pub const FACET_VERTICES: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];

/// Reservoir class of a pore: cells touching the W or NW face of the box. A cell touching both
/// is NW (Yade initialises the NW face after the W face).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reservoir {
    None,
    W,
    NW,
}

impl Reservoir {
    pub fn as_str(self) -> &'static str {
        match self {
            Reservoir::None => "none",
            Reservoir::W => "W",
            Reservoir::NW => "NW",
        }
    }
}

/// The two reservoir faces, as wall indices 0..6 (xmin, xmax, ymin, ymax, zmin, zmax).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReservoirFaces {
    pub wetting: usize,
    pub non_wetting: usize,
}

impl Default for ReservoirFaces {
    /// Yade's hard-coded choice: W = ymin, NW = ymax.
    fn default() -> Self {
        ReservoirFaces {
            wetting: 2,
            non_wetting: 3,
        }
    }
}

/// How a throat's entry radius was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ThroatMethod {
    /// MS-P, Yade's decision tree returned r_max.
    MspRmax,
    /// MS-P, the largest half-gap (Yade's r_min branch).
    MspGap,
    /// MS-P root by bisection (yade) or converged solver (exact).
    MspBisect,
    /// MS-P with the wall(s) as planes (exact profile, throats with a wall vertex).
    MspPlane,
    /// |inscribed circle| with the huge wall spheres (yade profile, throats with a wall vertex).
    Inscribed,
}

impl ThroatMethod {
    /// The `method` string of `throats.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            ThroatMethod::MspRmax => "msp-rmax",
            ThroatMethod::MspGap => "msp-gap",
            ThroatMethod::MspBisect => "msp-bisect",
            ThroatMethod::MspPlane => "msp-plane",
            ThroatMethod::Inscribed => "inscribed",
        }
    }
}

/// Wall-clock time of each stage of [`build_network`], in seconds.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NetworkTimings {
    /// The whole triangulation stage: CGAL, the copy out, freeing CGAL's structure.
    pub triangulation_s: f64,
    /// Of which inserting the points in CGAL.
    pub triangulation_cgal_s: f64,
    /// Of which copying cells and neighbours out of CGAL and freeing it.
    pub triangulation_copy_s: f64,
    pub volumes_s: f64,
    pub body_radius_s: f64,
    pub throats_s: f64,
}

/// A pore network as a struct of arrays: `pore_*` indexed by pore id (the cell index in CGAL's
/// finite-cell order), `throat_*` by throat id.
#[derive(Clone, Debug, Default)]
pub struct PoreNetwork {
    /// Number of real spheres N; wall k has vertex id N + k.
    pub n_spheres: usize,
    pub walls: Option<WallSpheres>,
    pub options: Option<NetworkOptions>,
    pub reservoir_faces: ReservoirFaces,
    /// Spheres that are not vertices of the triangulation.
    pub hidden: Vec<u32>,

    /// Vertex ids of each pore in CGAL storage order.
    pub pore_vertices: Vec<[u32; 4]>,
    /// Pore across facet j, or [`crate::triangulation::INFINITE`].
    pub pore_neighbors: Vec<[u32; 4]>,
    /// Throat across facet j, or `u32::MAX` (hull facet).
    pub pore_throats: Vec<[u32; 4]>,
    pub pore_n_walls: Vec<u8>,
    /// Cell volume (signed for cells without wall vertices, as Yade).
    pub pore_volume: Vec<f64>,
    /// |cell volume| − solid volume.
    pub pore_void_volume: Vec<f64>,
    /// Inscribed sphere radius; NaN when not computed (body criterion off).
    pub pore_body_radius: Vec<f64>,
    /// The pore has the W-reservoir face's wall as a vertex.
    pub pore_touches_w: Vec<bool>,
    /// The pore has the NW-reservoir face's wall as a vertex.
    pub pore_touches_nw: Vec<bool>,

    /// The two pores of each throat, (smaller id, larger id).
    pub throat_pores: Vec<[u32; 2]>,
    /// Facet index j of the throat in the larger-id pore (whose vertex order is used).
    pub throat_facet: Vec<u8>,
    pub throat_entry_radius: Vec<f64>,
    pub throat_method: Vec<ThroatMethod>,
    /// |ΔF(r)|/L(r) at the returned radius (exact profile; NaN otherwise).
    pub throat_msp_residual: Vec<f64>,

    pub timings: NetworkTimings,
}

impl PoreNetwork {
    pub fn n_pores(&self) -> usize {
        self.pore_vertices.len()
    }

    pub fn n_throats(&self) -> usize {
        self.throat_pores.len()
    }

    /// The reservoir class of pore `p` (NW when it touches both faces).
    pub fn reservoir(&self, p: usize) -> Reservoir {
        if self.pore_touches_nw[p] {
            Reservoir::NW
        } else if self.pore_touches_w[p] {
            Reservoir::W
        } else {
            Reservoir::None
        }
    }

    /// True when vertex id `v` is a wall.
    pub fn is_wall(&self, v: u32) -> bool {
        v as usize >= self.n_spheres
    }

    /// The sorted vertex ids of pore `p` (its key across codes).
    pub fn pore_key(&self, p: usize) -> [u32; 4] {
        let mut k = self.pore_vertices[p];
        k.sort_unstable();
        k
    }

    /// The three vertex ids of throat `t` in the facet order of its larger-id pore.
    pub fn throat_vertices(&self, t: usize) -> [u32; 3] {
        let cell = self.pore_vertices[self.throat_pores[t][1] as usize];
        FACET_VERTICES[self.throat_facet[t] as usize].map(|i| cell[i])
    }

    /// The sorted vertex ids of throat `t`.
    pub fn throat_key(&self, t: usize) -> [u32; 3] {
        let mut k = self.throat_vertices(t);
        k.sort_unstable();
        k
    }

    /// The four vertices of pore `c` as geometry (the packing the network was built from).
    pub fn cell_vertices(
        &self,
        packing: &crate::packing::Packing,
        c: usize,
    ) -> [crate::geometry::CellVertex; 4] {
        let walls = self
            .walls
            .as_ref()
            .expect("a network built from a packing has walls");
        self.pore_vertices[c].map(|id| crate::geometry::CellVertex::of(id, packing, walls))
    }

    /// Number of pores by number of wall vertices (0..=3; 4 never occurs).
    pub fn pores_by_walls(&self) -> [usize; 5] {
        let mut c = [0; 5];
        for &n in &self.pore_n_walls {
            c[n as usize] += 1;
        }
        c
    }
}
