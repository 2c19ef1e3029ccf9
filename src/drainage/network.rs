//! The plain-data input of drainage ([`DrainageNetwork`]), the invasion rules ([`Rules`]) and the
//! compact graph the algorithms walk ([`Graph`]).
//!
//! The pore-network module converts its `PoreNetwork` into a [`DrainageNetwork`]; the generic
//! CSV reader builds one from OpenPNM-style arrays. Nothing here knows about geometry.

use super::DrainageError;
pub(crate) use crate::prefetch::prefetch;

/// A pore network reduced to what drainage needs: struct of arrays, indexed by pore and throat.
///
/// Conventions (Yade 2023.02a, docs/yade-2pfv.md §5):
/// * a pore with `touches_w` or `touches_nw` is a *reservoir* pore (Yade's `Pcondition` cells):
///   it is never drained and never counted unless a saturation set includes it explicitly;
///   `touches_nw` pores (including those touching both faces) are non-wetting (NW) from the
///   start and are where invasion starts; `touches_w` pores (including both) are the sources of
///   the wetting (W) flood that decides trapping;
/// * a throat conducts the wetting phase whatever its entry pressure (Yade's W flood ignores
///   the throat radius), so a throat that can never be invaded must still be listed, with an
///   entry pressure of `+inf` (or NaN);
/// * `NaN` entry pressures never invade (every comparison with NaN is false in Yade); they are
///   treated as `+inf`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrainageNetwork {
    /// Void volume of each pore: the weight of the saturation.
    pub pore_volume: Vec<f64>,
    /// Body criterion γ/R_body; `-inf` (or 0.0 with positive pressures) when it is off.
    pub pore_entry_pressure: Vec<f64>,
    /// The pore touches the W-reservoir face (Yade: `boundingCells[2]`, ymin; generic: outlet).
    pub touches_w: Vec<bool>,
    /// The pore touches the NW-reservoir face (Yade: `boundingCells[3]`, ymax; generic: inlet).
    pub touches_nw: Vec<bool>,
    /// Counted in `sw` (Yade default `getSaturation(False)`: not reservoir, no wall vertex).
    pub in_saturation: Vec<bool>,
    /// Counted in `sw_with_walls` (Yade `getSaturation(True)`: not reservoir).
    pub in_saturation_with_walls: Vec<bool>,
    /// The two pores of each throat.
    pub throat_pores: Vec<[u32; 2]>,
    /// Throat criterion γ/r_t; `+inf` or NaN: never invades (r_t ≤ 0 or NaN in Yade).
    pub throat_entry_pressure: Vec<f64>,
}

impl DrainageNetwork {
    /// Number of pores.
    pub fn n_pores(&self) -> usize {
        self.pore_volume.len()
    }

    /// Number of throats.
    pub fn n_throats(&self) -> usize {
        self.throat_pores.len()
    }

    /// A reservoir pore (Yade's `Pcondition`): touches either reservoir face.
    pub fn is_reservoir(&self, pore: usize) -> bool {
        self.touches_w[pore] || self.touches_nw[pore]
    }

    /// The saturation has something to weigh: some pore counts in `sw` and their volume is
    /// positive (else every sw is 0/0).
    pub fn check_saturation_set(&self) -> Result<(), DrainageError> {
        let counted: Vec<f64> = (0..self.n_pores().min(self.in_saturation.len()))
            .filter(|&p| self.in_saturation[p])
            .map(|p| self.pore_volume[p])
            .collect();
        let volume: f64 = counted.iter().sum();
        if volume.is_nan() || volume <= 0.0 {
            return Err(DrainageError::NoInteriorPore {
                n_pores: self.n_pores(),
                n_counted: counted.len(),
                volume,
            });
        }
        Ok(())
    }

    /// Checks array lengths, throat endpoints and volumes.
    pub fn validate(&self) -> Result<(), DrainageError> {
        let n = self.n_pores();
        let lens = [
            ("pore_entry_pressure", self.pore_entry_pressure.len()),
            ("touches_w", self.touches_w.len()),
            ("touches_nw", self.touches_nw.len()),
            ("in_saturation", self.in_saturation.len()),
            (
                "in_saturation_with_walls",
                self.in_saturation_with_walls.len(),
            ),
        ];
        for (name, len) in lens {
            if len != n {
                return Err(DrainageError::LengthMismatch {
                    array: name,
                    len,
                    expected: n,
                });
            }
        }
        if self.throat_entry_pressure.len() != self.n_throats() {
            return Err(DrainageError::LengthMismatch {
                array: "throat_entry_pressure",
                len: self.throat_entry_pressure.len(),
                expected: self.n_throats(),
            });
        }
        if n >= u32::MAX as usize || self.n_throats() >= u32::MAX as usize {
            return Err(DrainageError::TooLarge);
        }
        for (i, v) in self.pore_volume.iter().enumerate() {
            if !v.is_finite() {
                return Err(DrainageError::BadVolume { pore: i, value: *v });
            }
        }
        for (t, &[a, b]) in self.throat_pores.iter().enumerate() {
            if a as usize >= n || b as usize >= n || a == b {
                return Err(DrainageError::BadThroat {
                    throat: t,
                    pores: [a, b],
                    n_pores: n,
                });
            }
        }
        Ok(())
    }
}

/// Whether an entry pressure is crossed when the capillary pressure equals it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Criterion {
    /// `pc > entry` (Yade: `p(cell) − p(nb) > γ/r_t` and `> γ/R_body`, both strict).
    Strict,
    /// `pc ≥ entry` (OpenPNM: a throat opens when pc ≥ its entry pressure).
    NonStrict,
}

impl Criterion {
    /// Does capillary pressure `pc` cross entry pressure `entry`? (false for NaN)
    pub fn crosses(self, pc: f64, entry: f64) -> bool {
        match self {
            Criterion::Strict => pc > entry,
            Criterion::NonStrict => pc >= entry,
        }
    }
}

/// The rules of invasion that differ between conventions; every field is a named switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rules {
    /// `>` or `≥`.
    pub criterion: Criterion,
    /// The invasion front may pass *through* W-reservoir pores (OpenPNM outlets are invaded like
    /// any pore, and the front continues beyond them) while they stay wetting, count as
    /// wetting and keep feeding the W flood. Yade: false (Pcondition cells are skipped).
    pub w_reservoir_passable: bool,
    /// Wetting-phase trapping (Yade `isPhaseTrapped`; OpenPNM `apply_trapping`).
    pub trapping: bool,
}

impl Rules {
    /// Yade 2023.02a `TwoPhaseFlowEngine::invasion1` with `isPhaseTrapped = True`.
    pub const YADE: Rules = Rules {
        criterion: Criterion::Strict,
        w_reservoir_passable: false,
        trapping: true,
    };
    /// OpenPNM 3.6 `InvasionPercolation` followed by `apply_trapping`.
    pub const OPENPNM: Rules = Rules {
        criterion: Criterion::NonStrict,
        w_reservoir_passable: true,
        trapping: true,
    };
}

impl Default for Rules {
    fn default() -> Self {
        Rules::YADE
    }
}

/// The role of a pore in invasion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Class {
    /// Not a reservoir pore: can drain, can be trapped.
    Interior,
    /// Touches only the W face: a W source, never drained (maybe passable).
    WReservoir,
    /// Touches the NW face (possibly also the W face): NW from the start.
    NwReservoir,
}

/// Maps an entry pressure to the comparison key: NaN → +inf (never crosses), −0.0 → 0.0.
pub(crate) fn clean_key(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x + 0.0
    }
}

/// Order-preserving map from non-NaN `f64` (−0.0 folded into 0.0) to `u64`.
pub(crate) fn ordered_bits(x: f64) -> u64 {
    let bits = (x + 0.0).to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    }
}

/// Inverse of [`ordered_bits`].
pub(crate) fn from_ordered_bits(u: u64) -> f64 {
    if u >> 63 == 1 {
        f64::from_bits(u & !(1 << 63))
    } else {
        f64::from_bits(!u)
    }
}

/// Compressed sparse adjacency (CSR) of the network with cleaned keys.
///
/// Data structure: `offsets[p]..offsets[p+1]` indexes `adj`, one 16-byte [`Adjacent`] per
/// throat end holding the throat, the neighbour and the key of crossing into it, so the four
/// throats of a tetrahedral pore fill one cache line. Built by a counting pass in O(N + T).
pub(crate) struct Graph {
    pub offsets: Vec<u32>,
    pub adj: Vec<Adjacent>,
    pub class: Vec<Class>,
    /// Adjacent to a `touches_w` pore (the W flood enters it directly), or is one.
    pub near_w: Vec<bool>,
    pub rules: Rules,
}

/// One throat end seen from a pore.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Adjacent {
    /// [`ordered_bits`] of max(throat, body) entry pressure of crossing into `pore`; `+inf` when
    /// `pore` cannot be entered.
    pub key: u64,
    pub throat: u32,
    /// The pore on the other side.
    pub pore: u32,
}

/// [`ordered_bits`] of `+inf`.
pub(crate) const INF_BITS: u64 = 0xfff0_0000_0000_0000;

impl Graph {
    pub fn new(net: &DrainageNetwork, rules: Rules) -> Result<Graph, DrainageError> {
        net.validate()?;
        let n = net.n_pores();
        let class: Vec<Class> = (0..n)
            .map(|p| {
                if net.touches_nw[p] {
                    Class::NwReservoir
                } else if net.touches_w[p] {
                    Class::WReservoir
                } else {
                    Class::Interior
                }
            })
            .collect();
        let enterable = |q: usize| match class[q] {
            Class::Interior => true,
            Class::WReservoir => rules.w_reservoir_passable,
            Class::NwReservoir => false,
        };
        // key bits of entering each pore's body, +inf when it cannot be entered
        let body: Vec<u64> = (0..n)
            .map(|q| {
                if enterable(q) {
                    ordered_bits(clean_key(net.pore_entry_pressure[q]))
                } else {
                    INF_BITS
                }
            })
            .collect();
        let mut offsets = vec![0u32; n + 1];
        for &[a, b] in &net.throat_pores {
            offsets[a as usize + 1] += 1;
            offsets[b as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut adj = vec![Adjacent::default(); 2 * net.n_throats()];
        for (t, &[a, b]) in net.throat_pores.iter().enumerate() {
            let throat = ordered_bits(clean_key(net.throat_entry_pressure[t]));
            adj[fill[a as usize] as usize] = Adjacent {
                key: throat.max(body[b as usize]),
                throat: t as u32,
                pore: b,
            };
            fill[a as usize] += 1;
            adj[fill[b as usize] as usize] = Adjacent {
                key: throat.max(body[a as usize]),
                throat: t as u32,
                pore: a,
            };
            fill[b as usize] += 1;
        }
        let mut near_w = net.touches_w.clone();
        for &[a, b] in &net.throat_pores {
            if net.touches_w[a as usize] {
                near_w[b as usize] = true;
            }
            if net.touches_w[b as usize] {
                near_w[a as usize] = true;
            }
        }
        Ok(Graph {
            offsets,
            adj,
            class,
            near_w,
            rules,
        })
    }

    pub fn n_pores(&self) -> usize {
        self.class.len()
    }

    /// The throat ends of pore `p`.
    pub fn neighbours(&self, p: usize) -> &[Adjacent] {
        &self.adj[self.offsets[p] as usize..self.offsets[p + 1] as usize]
    }

    /// Asks for the cache line of pore `p`'s offset (a hint, ahead of [`Graph::prefetch_ends`]).
    #[inline(always)]
    pub fn prefetch_offset(&self, p: usize) {
        prefetch(&self.offsets[p]);
    }

    /// Asks for the cache lines of pore `p`'s throat ends (reads its offset). Pores are visited
    /// in no spatial order, so the algorithms that know which pores come next say so ahead.
    #[inline(always)]
    pub fn prefetch_ends(&self, p: usize) {
        let o = self.offsets[p] as usize;
        if let Some(a) = self.adj.get(o) {
            prefetch(a);
            prefetch(self.adj.as_ptr().wrapping_add(o + 3));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_bits_preserves_order_and_round_trips() {
        let xs = [
            f64::NEG_INFINITY,
            -1e300,
            -1.0,
            -1e-300,
            0.0,
            1e-310,
            1e-300,
            1.0,
            2.5,
            1e300,
            f64::INFINITY,
        ];
        for w in xs.windows(2) {
            assert!(ordered_bits(w[0]) < ordered_bits(w[1]), "{w:?}");
        }
        for &x in &xs {
            assert_eq!(from_ordered_bits(ordered_bits(x)), x);
        }
        assert_eq!(ordered_bits(-0.0), ordered_bits(0.0));
    }

    #[test]
    fn nan_keys_never_cross() {
        assert_eq!(clean_key(f64::NAN), f64::INFINITY);
        assert!(!Criterion::Strict.crosses(1e300, clean_key(f64::NAN)));
        assert!(!Criterion::NonStrict.crosses(1e300, clean_key(f64::NAN)));
        assert!(Criterion::NonStrict.crosses(2.0, 2.0));
        assert!(!Criterion::Strict.crosses(2.0, 2.0));
    }

    #[test]
    fn validate_rejects_bad_throats_and_lengths() {
        let mut net = DrainageNetwork {
            pore_volume: vec![1.0, 1.0],
            pore_entry_pressure: vec![0.0, 0.0],
            touches_w: vec![true, false],
            touches_nw: vec![false, true],
            in_saturation: vec![false, false],
            in_saturation_with_walls: vec![false, false],
            throat_pores: vec![[0, 1]],
            throat_entry_pressure: vec![1.0],
        };
        assert!(net.validate().is_ok());
        net.throat_pores[0] = [0, 2];
        assert!(matches!(
            net.validate(),
            Err(DrainageError::BadThroat { throat: 0, .. })
        ));
        net.throat_pores[0] = [1, 1];
        assert!(net.validate().is_err());
        net.throat_pores[0] = [0, 1];
        net.touches_w.pop();
        assert!(matches!(
            net.validate(),
            Err(DrainageError::LengthMismatch {
                array: "touches_w",
                ..
            })
        ));
        net.touches_w.push(false);
        net.pore_volume[1] = f64::NAN;
        assert!(matches!(
            net.validate(),
            Err(DrainageError::BadVolume { pore: 1, .. })
        ));
    }

    #[test]
    fn graph_classes_keys_and_near_w() {
        // 0: W face (NaN body), 1: interior, 2: both faces, 3: NW face, 4: interior
        let net = DrainageNetwork {
            pore_volume: vec![1.0; 5],
            pore_entry_pressure: vec![f64::NAN, 0.0, 0.0, 0.0, 0.0],
            touches_w: vec![true, false, true, false, false],
            touches_nw: vec![false, false, true, true, false],
            in_saturation: vec![false, true, false, false, true],
            in_saturation_with_walls: vec![false, true, false, false, true],
            throat_pores: vec![[0, 1], [1, 4], [2, 4], [3, 4]],
            throat_entry_pressure: vec![1.0, f64::NAN, 2.0, 3.0],
        };
        let g = Graph::new(&net, Rules::YADE).unwrap();
        assert_eq!(
            g.class,
            vec![
                Class::WReservoir,
                Class::Interior,
                Class::NwReservoir,
                Class::NwReservoir,
                Class::Interior
            ]
        );
        assert_eq!(g.near_w, vec![true, true, true, false, true]);
        assert_eq!(g.neighbours(4).len(), 3);
        let key = |g: &Graph, p: usize, q: u32| {
            let a = g.neighbours(p).iter().find(|a| a.pore == q).unwrap();
            from_ordered_bits(a.key)
        };
        assert_eq!(key(&g, 1, 4), f64::INFINITY, "NaN throat");
        assert_eq!(key(&g, 4, 1), f64::INFINITY, "NaN throat");
        assert_eq!(key(&g, 3, 4), 3.0);
        assert_eq!(
            key(&g, 1, 0),
            f64::INFINITY,
            "a W reservoir pore cannot be entered"
        );
        assert_eq!(key(&g, 4, 2), f64::INFINITY, "nor an NW one");
        let g = Graph::new(&net, Rules::OPENPNM).unwrap();
        assert_eq!(key(&g, 1, 0), f64::INFINITY, "NaN body");
        assert_eq!(key(&g, 4, 1), f64::INFINITY);
        assert_eq!(ordered_bits(f64::INFINITY), INF_BITS);
    }
}
