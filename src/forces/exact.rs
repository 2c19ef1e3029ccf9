//! Exact-profile forces: pressure on the wetted grain and wall surfaces plus the interfacial
//! tension along the W–NW–solid contact lines of the interface throats (the formulation is
//! stated in the module doc of `forces`).
//!
//! Precomputation ([`ExactForces::new`], parallel): per cell, the unit force vectors of the
//! wetted surfaces (terms 1 and 3 of the `yade` profile, with exact wall angles and segments);
//! per throat, the state-independent contact-line geometry ([`ThroatTension`]: per body a
//! normal coefficient per unit Δp, an in-plane pull per unit γ·sin β, and κ = S_NW/L_eff).
//! Evaluation ([`ExactForces::forces`]): Σ_c u_c,k·p_c plus, at every throat whose pores
//! differ in phase, Δp·c_b·m̂ + γ·sin β·P_b — O(cells + throats), no trigonometry per state.
//! Memory: about 170 bytes per throat (80 MB for the 40k packing's 478k throats).

use super::facet::{
    area_vector, facet_of, facet_roles, project, sphere_edge_overlap, wall_of, weight,
};
use super::yade::circumcenters;
use super::{BodyForces, ForcesError, PhaseState};
use crate::geometry::vec3::{add, cross, div, dot, norm, norm2, scale, sub, Vec3};
use crate::geometry::CellVertex;
use crate::network::{PoreNetwork, FACET_VERTICES};
use crate::packing::Packing;
use crate::profile::ContactLines;
use crate::triangulation::INFINITE;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Settings of the exact profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactOptions {
    /// γ.
    pub surface_tension: f64,
    pub contact_lines: ContactLines,
}

/// What the interfaces of a state looked like.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InterfaceStats {
    /// Throats between an NW and a W pore.
    pub interfaces: usize,
    /// Of those, laid on the MS-P contact loop.
    pub msp: usize,
    /// Of those, shared by the solid lines (wall vertex, r_t ≤ 0, A_f ≤ 0, or asked for).
    pub solid_line_fallback: usize,
    /// MS-P throats with Δp·S_NW > γ·L_eff (no in-plane part).
    pub over_pressured: usize,
    /// MS-P throats where two corner menisci overlap on a grain (a signed, negative NW–solid
    /// arc, as in MS-P's L_ns).
    pub clamped_arcs: usize,
    /// Throats between two pores of the same phase at different pressures (a pressure jump
    /// without an interface; shared by the solid lines as Yade does). 0 in primary drainage.
    pub same_phase_jumps: usize,
    /// The largest Δp·S_NW/(γ·L_eff) = cos β (before clamping) over the MS-P throats.
    pub max_cos_beta: f64,
}

/// The forces of one state.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactOutcome {
    /// Total force on every body.
    pub forces: BodyForces,
    /// The interfacial (contact-line) part of `forces` alone.
    pub tension: BodyForces,
    pub stats: InterfaceStats,
}

/// The exact-profile geometry of one facet of one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactFacet {
    /// S_j into the cell (the `yade` profile's; its wall formulas use the planes already).
    pub area_vector: Vec3,
    pub area: f64,
    /// The grain sections inside the facet (0 for walls), segments beyond the far edge removed.
    pub cross_sections: [f64; 3],
    /// |S| − Σcs (not clamped).
    pub fluid_area: f64,
    /// Triangle angles at the facet vertices, towards the wall planes (0 for walls).
    pub angles: [f64; 3],
    /// Solid lines ℓ_y (grain arcs r·θ, wall segments).
    pub solid_lines: [f64; 3],
}

/// Direction from facet vertex `y` (a sphere) towards facet vertex `o`: the centre for a
/// sphere, the outward normal for a wall.
fn direction(y: &Vec3, o: &CellVertex) -> Vec3 {
    match o {
        CellVertex::Sphere { center, .. } => sub(center, y),
        CellVertex::Wall(w) => scale(&w.normal(), -1.0),
    }
}

fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    norm(&cross(a, b)).atan2(dot(a, b))
}

/// The circular segment of a circle of radius r beyond a line at distance d (0 if d ≥ r).
fn segment(r: f64, d: f64) -> f64 {
    if d >= r {
        0.0
    } else {
        r * r * (d / r).acos() - d * (r * r - d * d).sqrt()
    }
}

/// Exact-profile facet geometry of facet `j` of `cell` (circumcentres for the orientation).
pub fn exact_facet(cell: &[CellVertex; 4], j: usize, c_cell: &Vec3, c_nb: &Vec3) -> ExactFacet {
    let f = facet_of(cell, j);
    let s = area_vector(&f, c_cell, c_nb);
    let area = norm2(&s).sqrt();
    let roles = facet_roles(&f);
    let mut angles = [0.0; 3];
    let mut cross_sections = [0.0; 3];
    let mut solid_lines = [0.0; 3];
    for y in 0..3 {
        let CellVertex::Sphere { center, radius } = f[y] else {
            continue;
        };
        let (o1, o2) = (&f[(y + 1) % 3], &f[(y + 2) % 3]);
        let theta = angle_between(&direction(&center, o1), &direction(&center, o2));
        let seg = match roles.n_walls {
            0 => sphere_edge_overlap(&f[y], o1, o2),
            1 => {
                // The quadrilateral's far vertical edge: the line through the other sphere
                // along the wall normal, between it and the wall.
                let w = wall_of(&f[roles.walls[0]]);
                let other = if o1.is_wall() { o2 } else { o1 };
                let s_pt = other.point();
                let h = |p: &Vec3| (p[w.axis] - w.plane) * w.inward;
                if h(&center) <= h(&s_pt) {
                    let mut d = sub(&center, &s_pt);
                    d[w.axis] = 0.0;
                    segment(radius, norm(&d))
                } else {
                    0.0
                }
            }
            _ => 0.0,
        };
        angles[y] = theta;
        cross_sections[y] = 0.5 * radius * radius * theta - seg;
        solid_lines[y] = radius * theta;
    }
    match roles.n_walls {
        1 => {
            let w = wall_of(&f[roles.walls[0]]);
            let a = project(&f[roles.reals[0]].point(), &w);
            let b = project(&f[roles.reals[1]].point(), &w);
            solid_lines[roles.walls[0]] = norm(&sub(&a, &b));
        }
        2 => {
            let [f1, f2] = roles.walls;
            let (w1, w2) = (wall_of(&f[f1]), wall_of(&f[f2]));
            let x = f[roles.reals[0]].point();
            solid_lines[f1] = (w2.plane - x[w2.axis]).abs();
            solid_lines[f2] = (w1.plane - x[w1.axis]).abs();
        }
        3 => solid_lines = [0.0; 3],
        _ => {}
    }
    ExactFacet {
        area_vector: s,
        area,
        cross_sections,
        fluid_area: area - cross_sections.iter().sum::<f64>(),
        angles,
        solid_lines,
    }
}

/// The MS-P contact loop of a throat of three spheres at meniscus radius `rt` (docs/yade-2pfv.md §4.2's
/// geometry, in the throat plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLoop {
    /// Per grain k (facet order): length r_k·ψ_k of its NW–solid arc (signed: < 0 when the
    /// grain's two corner menisci overlap on it, as in MS-P's L_ns).
    pub solid_arc: [f64; 3],
    /// Per grain k: ∫ν̂ dl over its NW–solid arc (in-plane, away from the grain).
    pub solid_pull: [Vec3; 3],
    /// Per corner k (the meniscus between the two grains other than k): r_t·φ.
    pub meniscus_arc: [f64; 3],
    /// Per corner k: ∫ν̂ dl over its arc (in-plane, into the NW section).
    pub meniscus_pull: [Vec3; 3],
    /// Per corner k: the W corner section sw, MS-P's formula (< 0 when the meniscus arc
    /// bulges past the triangle edge, as at a gap barely bridged).
    pub corner_area: [f64; 3],
    /// S_NW = (triangle − Σ½r²θ) − Σsw, as MS-P (may be < 0 for a degenerate r_t).
    pub s_nw: f64,
    /// A grain's two corner menisci overlap (some ψ_k < 0).
    pub clamped: bool,
}

fn unit(v: &Vec3) -> Vec3 {
    div(v, norm(v))
}

/// The contact loop of the throat (p_k, r_k), k = 0..3, at meniscus radius `rt` > 0.
pub fn msp_contact_loop(p: &[Vec3; 3], r: &[f64; 3], rt: f64) -> ContactLoop {
    // alpha[k][g]: for corner k (the meniscus between grains i = k+1 and j = k+2, mod 3, its
    // centre O on k's side of edge ij), the angle at grain g ∈ {i, j} between the edge and the
    // direction to O. Directions are built from angles in local frames, so that a semicircular
    // meniscus (a gap just bridged, φ = π) stays well defined.
    let mut alpha = [[0.0; 3]; 3];
    let mut meniscus_arc = [0.0; 3];
    let mut meniscus_pull = [[0.0; 3]; 3];
    let mut corner_area = [0.0; 3];
    // In-plane unit vector at `p[from]` perpendicular to the edge towards `p[to]`, pointing
    // towards `p[third]`.
    let frame = |from: usize, to: usize, third: usize| -> (Vec3, Vec3, f64) {
        let e = sub(&p[to], &p[from]);
        let d = norm(&e);
        let ex = div(&e, d);
        let q = sub(&p[third], &p[from]);
        let fy = unit(&sub(&q, &scale(&ex, dot(&q, &ex))));
        (ex, fy, d)
    };
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let (ex, fy, d) = frame(i, j, k);
        let (ri, rj) = (r[i] + rt, r[j] + rt);
        let a = (ri * ri - rj * rj + d * d) / (2.0 * d);
        let h = (ri * ri - a * a).max(0.0).sqrt();
        let ai = h.atan2(a);
        let aj = h.atan2(d - a);
        alpha[k][i] = ai;
        alpha[k][j] = aj;
        let phi = PI - ai - aj;
        meniscus_arc[k] = rt * phi;
        // ∫ν̂ dl: from the arc towards O, 2·r_t·sin(φ/2) along the bisector of the angle at O.
        let delta = 0.5 * (ai - aj);
        let towards_o = add(&scale(&ex, -delta.sin()), &scale(&fy, delta.cos()));
        meniscus_pull[k] = scale(&towards_o, 2.0 * rt * (0.5 * phi).sin());
        corner_area[k] =
            0.5 * d * h - 0.5 * phi * rt * rt - 0.5 * ai * r[i] * r[i] - 0.5 * aj * r[j] * r[j];
    }
    let mut solid_arc = [0.0; 3];
    let mut solid_pull = [[0.0; 3]; 3];
    let mut clamped = false;
    let mut s_void = 0.5 * norm(&cross(&sub(&p[1], &p[0]), &sub(&p[2], &p[0])));
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let (ex, fy, _) = frame(k, i, j);
        let theta = angle_between(&sub(&p[i], &p[k]), &sub(&p[j], &p[k]));
        s_void -= 0.5 * theta * r[k] * r[k];
        // Grain k touches corner j (the meniscus k–i, at angle alpha[j][k] from edge k→i) and
        // corner i (the meniscus k–j, at alpha[i][k] from edge k→j).
        let (from_ki, from_kj) = (alpha[j][k], alpha[i][k]);
        // ψ < 0: the two corner menisci overlap on grain k; the arc is then signed, as in
        // MS-P's L_ns (the loop stays closed as a signed path).
        let psi = theta - from_ki - from_kj;
        clamped |= psi < 0.0;
        solid_arc[k] = r[k] * psi;
        let mid = 0.5 * (from_ki + theta - from_kj);
        let away = add(&scale(&ex, mid.cos()), &scale(&fy, mid.sin()));
        solid_pull[k] = scale(&away, 2.0 * r[k] * (0.5 * psi).sin());
    }
    ContactLoop {
        solid_arc,
        solid_pull,
        meniscus_arc,
        meniscus_pull,
        corner_area,
        s_nw: s_void - corner_area.iter().sum::<f64>(),
        clamped,
    }
}

/// The state-independent part of one throat's contact-line force, seen with the NW phase in
/// pore `throat_pores[t][0]` (the other orientation flips the normal parts only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThroatTension {
    /// The facet's three bodies (facet order of pore `throat_pores[t][0]`).
    pub bodies: [u32; 3],
    /// Unit normal of the throat from pore `throat_pores[t][0]` towards pore `[1]`.
    pub normal: Vec3,
    /// MS-P loop: normal force on each body per unit Δp, along the normal from NW to W
    /// (κ·arc lengths plus the corner shares).
    pub normal_coeff: [f64; 3],
    /// MS-P loop: ∫ν̂ dl per body (in the throat plane; times γ·sin β).
    pub pull: [Vec3; 3],
    /// MS-P loop: κ = S_NW/L_eff, so that γ·cos β = Δp·κ.
    pub kappa: f64,
    /// Solid-line sharing: A_f·ℓ_y/Σℓ per body (0 when Σℓ = 0).
    pub solid_line_coeff: [f64; 3],
    /// The MS-P loop applies (three spheres, r_t > 0, A_f > 0, L_eff > 0).
    pub msp: bool,
    /// Some grain's two corner menisci overlap (a signed arc).
    pub signed_arc: bool,
}

impl ThroatTension {
    fn new(
        facet: &[CellVertex; 3],
        bodies: [u32; 3],
        g: &ExactFacet,
        entry_radius: f64,
    ) -> ThroatTension {
        let normal = scale(&g.area_vector, -1.0 / g.area);
        let total: f64 = g.solid_lines.iter().sum();
        let solid_line_coeff = if total > 0.0 {
            g.solid_lines.map(|l| g.fluid_area * l / total)
        } else {
            [0.0; 3]
        };
        let mut t = ThroatTension {
            bodies,
            normal,
            normal_coeff: [0.0; 3],
            pull: [[0.0; 3]; 3],
            kappa: 0.0,
            solid_line_coeff,
            msp: false,
            signed_arc: false,
        };
        let candidate = facet.iter().all(|v| !v.is_wall())
            && entry_radius > 0.0
            && entry_radius.is_finite()
            && g.fluid_area > 0.0;
        if !candidate {
            return t;
        }
        let pts = facet.map(|v| v.point());
        let radii = facet.map(|v| weight(&v).sqrt());
        let lp = msp_contact_loop(&pts, &radii, entry_radius);
        let l_eff: f64 = lp.solid_arc.iter().chain(&lp.meniscus_arc).sum();
        if l_eff <= 0.0 || !l_eff.is_finite() {
            return t;
        }
        let s_nw = lp.s_nw.clamp(0.0, g.fluid_area);
        let kappa = s_nw / l_eff;
        // The jump on the rest of the section, A_f − S_NW = Σsw + (segments, clamping), is
        // held by the corner menisci: each its own sw plus an equal part of the remainder.
        let corners: f64 = lp.corner_area.iter().sum();
        let extra = (g.fluid_area - s_nw - corners) / 3.0;
        for k in 0..3 {
            t.normal_coeff[k] += kappa * lp.solid_arc[k];
            t.pull[k] = add(&t.pull[k], &lp.solid_pull[k]);
            let corner = kappa * lp.meniscus_arc[k] + lp.corner_area[k] + extra;
            let half_pull = scale(&lp.meniscus_pull[k], 0.5);
            for g in [(k + 1) % 3, (k + 2) % 3] {
                t.normal_coeff[g] += 0.5 * corner;
                t.pull[g] = add(&t.pull[g], &half_pull);
            }
        }
        t.kappa = kappa;
        t.msp = true;
        t.signed_arc = lp.clamped;
        t
    }
}

/// The per-network part of the exact profile: wetted-surface unit vectors per cell and the
/// state-independent contact-line geometry per throat. Plain data, built once.
#[derive(Clone, Debug, Default)]
pub struct ExactForces {
    /// N: spheres are bodies 0..N−1, walls N..N+5.
    pub n_spheres: usize,
    /// Vertex ids of each cell (storage order).
    pub pore_vertices: Vec<[u32; 4]>,
    /// The two pores of each throat.
    pub throat_pores: Vec<[u32; 2]>,
    /// Wetted-surface unit force vectors per cell (terms 1 and 3, exact wall angles and
    /// segments).
    pub unit: Vec<[Vec3; 4]>,
    /// Per throat.
    pub throats: Vec<ThroatTension>,
}

impl ExactForces {
    /// Precomputes the exact profile of `net` (built from `packing`). O(cells + throats),
    /// parallel.
    pub fn new(net: &PoreNetwork, packing: &Packing) -> Result<Self, ForcesError> {
        super::check_network(net, packing)?;
        net.walls.ok_or(ForcesError::NoWalls)?;
        let centers = circumcenters(net, packing)?;
        let unit = (0..net.n_pores())
            .into_par_iter()
            .map(|c| {
                let cell = net.cell_vertices(packing, c);
                let mut u = [[0.0; 3]; 4];
                for j in 0..4 {
                    let nb = net.pore_neighbors[c][j];
                    if nb == INFINITE {
                        continue;
                    }
                    let g = exact_facet(&cell, j, &centers[c], &centers[nb as usize]);
                    if let CellVertex::Wall(w) = &cell[j] {
                        let proj = g.area_vector[w.axis].abs();
                        u[j] = add(&u[j], &scale(&w.normal(), -proj));
                    }
                    if g.area > 0.0 {
                        let n = div(&g.area_vector, g.area);
                        for (y, &k) in FACET_VERTICES[j].iter().enumerate() {
                            u[k] = sub(&u[k], &scale(&n, g.cross_sections[y]));
                        }
                    }
                }
                u
            })
            .collect();
        let throats = (0..net.n_throats())
            .into_par_iter()
            .map(|t| {
                let [a, b] = net.throat_pores[t].map(|x| x as usize);
                let j = (0..4)
                    .find(|&j| net.pore_throats[a][j] as usize == t)
                    .expect("pore_throats lists every throat of a pore");
                let cell = net.cell_vertices(packing, a);
                let g = exact_facet(&cell, j, &centers[a], &centers[b]);
                let bodies = FACET_VERTICES[j].map(|i| net.pore_vertices[a][i]);
                ThroatTension::new(&facet_of(&cell, j), bodies, &g, net.throat_entry_radius[t])
            })
            .collect();
        Ok(ExactForces {
            n_spheres: net.n_spheres,
            pore_vertices: net.pore_vertices.clone(),
            throat_pores: net.throat_pores.clone(),
            unit,
            throats,
        })
    }

    /// The forces of `state` (pressures and phases of every pore). O(cells + throats).
    pub fn forces(
        &self,
        state: &PhaseState,
        options: &ExactOptions,
    ) -> Result<ExactOutcome, ForcesError> {
        let n_pores = self.unit.len();
        for (what, len) in [
            ("pressure", state.pressure.len()),
            ("non_wetting", state.non_wetting.len()),
        ] {
            if len != n_pores {
                return Err(ForcesError::Length {
                    what,
                    len,
                    expected: n_pores,
                });
            }
        }
        let mut forces = BodyForces::zero(self.n_spheres);
        for ((verts, u), &p) in self
            .pore_vertices
            .iter()
            .zip(&self.unit)
            .zip(&state.pressure)
        {
            for k in 0..4 {
                let f = &mut forces.force[verts[k] as usize];
                *f = add(f, &scale(&u[k], p));
            }
        }
        let gamma = options.surface_tension;
        let mut tension = BodyForces::zero(self.n_spheres);
        let mut stats = InterfaceStats::default();
        for (pores, tt) in self.throat_pores.iter().zip(&self.throats) {
            let [a, b] = pores.map(|x| x as usize);
            let (nw_is_a, interface) = if state.non_wetting[a] != state.non_wetting[b] {
                (state.non_wetting[a], true)
            } else if state.pressure[a] != state.pressure[b] {
                (state.pressure[a] > state.pressure[b], false)
            } else {
                continue;
            };
            let dp = (state.pressure[a] - state.pressure[b]).abs();
            // m̂: from the NW pore towards the W pore.
            let m = if nw_is_a {
                tt.normal
            } else {
                scale(&tt.normal, -1.0)
            };
            let use_msp = interface && tt.msp && options.contact_lines != ContactLines::SolidLines;
            if interface {
                stats.interfaces += 1;
            } else {
                stats.same_phase_jumps += 1;
            }
            if use_msp {
                stats.msp += 1;
                stats.clamped_arcs += tt.signed_arc as usize;
                let q = dp * tt.kappa;
                stats.max_cos_beta = stats.max_cos_beta.max(q / gamma);
                let g_in = if options.contact_lines == ContactLines::Msp {
                    if q > gamma {
                        stats.over_pressured += 1;
                    }
                    (gamma * gamma - q * q).max(0.0).sqrt()
                } else {
                    0.0
                };
                for k in 0..3 {
                    let f = add(
                        &scale(&m, dp * tt.normal_coeff[k]),
                        &scale(&tt.pull[k], g_in),
                    );
                    let x = &mut tension.force[tt.bodies[k] as usize];
                    *x = add(x, &f);
                }
            } else {
                if interface {
                    stats.solid_line_fallback += 1;
                }
                for k in 0..3 {
                    let x = &mut tension.force[tt.bodies[k] as usize];
                    *x = add(x, &scale(&m, dp * tt.solid_line_coeff[k]));
                }
            }
        }
        for (f, t) in forces.force.iter_mut().zip(&tension.force) {
            *f = add(f, t);
        }
        Ok(ExactOutcome {
            forces,
            tension,
            stats,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::msp::{msp_yade, MspBranch, MspTriangle};
    use approx::assert_relative_eq;

    #[test]
    fn contact_loop_closes_and_matches_msp() {
        // A throat of three unequal spheres; at the MS-P root the loop's length and NW section
        // satisfy L = S_NW / r (ΔF = 0).
        let p = [[0.0, 0.0, 0.0], [2.3, 0.1, 0.0], [1.0, 1.9, 0.2]];
        let r = [1.05, 1.1, 0.95];
        let m = msp_yade(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
        assert_eq!(m.branch, MspBranch::Bisect);
        let lp = msp_contact_loop(&p, &r, m.radius);
        assert!(!lp.clamped);
        let l: f64 = lp.solid_arc.iter().chain(&lp.meniscus_arc).sum();
        let tri = MspTriangle::new(&p[0], r[0], &p[1], r[1], &p[2], r[2]);
        // ΔF(r) = L − S_NW/r; our L and S_NW give the same value.
        assert_relative_eq!(
            l - lp.s_nw / m.radius,
            tri.delta_force(m.radius),
            epsilon = 1e-10 * l
        );
        // Yade's bisection stops at 1e-6·r_max: ΔF is small against L there.
        assert!((l - lp.s_nw / m.radius).abs() < 1e-4 * l);
        // The loop is closed: the in-plane pulls sum to zero.
        let mut s = [0.0; 3];
        for k in 0..3 {
            s = add(&s, &add(&lp.solid_pull[k], &lp.meniscus_pull[k]));
        }
        assert!(norm(&s) < 1e-12 * l, "{s:?}");
        // The pulls lie in the throat plane.
        let n = cross(&sub(&p[1], &p[0]), &sub(&p[2], &p[0]));
        for k in 0..3 {
            assert!(dot(&lp.solid_pull[k], &n).abs() < 1e-12 * norm(&n));
        }
    }

    #[test]
    fn inscribed_radius_loop_is_a_circle() {
        // Equal spheres at the corners of an equilateral triangle: at the inscribed radius the
        // three menisci share the centre and the NW section is the inscribed disc.
        let h = 3f64.sqrt() / 2.0;
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, h, 0.0]];
        let r = [0.3; 3];
        let rin = 1.0 / 3f64.sqrt() - 0.3;
        let lp = msp_contact_loop(&p, &r, rin);
        let l: f64 = lp.solid_arc.iter().chain(&lp.meniscus_arc).sum();
        assert_relative_eq!(l, 2.0 * PI * rin, max_relative = 1e-7);
        assert_relative_eq!(lp.s_nw, PI * rin * rin, max_relative = 1e-7);
        for a in lp.solid_arc {
            assert!(a < 1e-7);
        }
    }
}
