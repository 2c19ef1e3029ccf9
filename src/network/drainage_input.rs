//! A pore network as drainage's plain-data input: the one conversion from geometry (radii,
//! volumes, wall vertices) to what invasion reads (pressures, weights, reservoir flags).

use super::PoreNetwork;
use crate::drainage::DrainageNetwork;

impl PoreNetwork {
    /// The drainage input under surface tension γ = `surface_tension`:
    ///
    /// * void volumes as the saturation weights;
    /// * the body criterion γ/R_body, or 0 when `body_criterion` is off (every pc > 0 passes);
    /// * the reservoir flags of the two faces;
    /// * the saturation sets — Yade's `getSaturation(False)`: no reservoir, no wall vertex;
    ///   `getSaturation(True)`: no reservoir;
    /// * the throat criterion γ/r_t, +∞ for r_t ≤ 0 (Yade never invades those), NaN kept.
    pub fn drainage_input(&self, surface_tension: f64, body_criterion: bool) -> DrainageNetwork {
        let n = self.n_pores();
        let reservoir = |p: usize| self.pore_touches_w[p] || self.pore_touches_nw[p];
        DrainageNetwork {
            pore_volume: self.pore_void_volume.clone(),
            pore_entry_pressure: if body_criterion {
                self.pore_body_radius
                    .iter()
                    .map(|&r| surface_tension / r)
                    .collect()
            } else {
                vec![0.0; n]
            },
            in_saturation: (0..n)
                .map(|p| !reservoir(p) && self.pore_n_walls[p] == 0)
                .collect(),
            in_saturation_with_walls: (0..n).map(|p| !reservoir(p)).collect(),
            touches_w: self.pore_touches_w.clone(),
            touches_nw: self.pore_touches_nw.clone(),
            throat_pores: self.throat_pores.clone(),
            throat_entry_pressure: self
                .throat_entry_radius
                .iter()
                .map(|&r| {
                    if r > 0.0 {
                        surface_tension / r
                    } else if r.is_nan() {
                        r
                    } else {
                        f64::INFINITY
                    }
                })
                .collect(),
        }
    }
}
