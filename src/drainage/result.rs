//! Per-pore outcomes and the water-retention curve (WRC) built from them.

use super::network::DrainageNetwork;
use super::schedule::Schedule;

/// "Never" in `drained_step` / `trapped_step`.
pub const NEVER: i32 = -1;

/// One row of `wrc.csv`: the state at the end of schedule step `step`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrcRow {
    /// 0-based index in the schedule.
    pub step: u32,
    pub pc: f64,
    pub pc_norm: f64,
    /// Wetting saturation over `in_saturation` pores (Yade `getSaturation(False)`).
    pub sw: f64,
    /// Wetting saturation over `in_saturation_with_walls` pores (Yade `getSaturation(True)`).
    pub sw_with_walls: f64,
    /// Interior (non-reservoir) pores drained so far.
    pub n_drained: u32,
    /// Interior pores trapped so far.
    pub n_trapped: u32,
}

/// The outcome of a drainage over a schedule.
///
/// Per-pore steps are 0-based schedule indices, [`NEVER`] = −1. Reservoir pores: NW-reservoir
/// pores have `drained_step = 0` (non-wetting at every step, never counted in `n_drained`),
/// W-reservoir pores −1; reservoir pores are never trapped. A trapped pore never drains
/// (`drained_step = −1`) and counts as wetting in both saturations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrainageResult {
    pub schedule: Schedule,
    pub drained_step: Vec<i32>,
    pub trapped_step: Vec<i32>,
    pub wrc: Vec<WrcRow>,
}

/// Neumaier-compensated sum: the saturation sums are accurate to a few ulps whatever the order.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    pub fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }

    pub fn value(&self) -> f64 {
        self.s + self.c
    }
}

impl DrainageResult {
    /// Builds the WRC from the per-pore steps. O(N + K).
    ///
    /// The wetting volume at step k is the compensated sum of the volumes of pores still wetting
    /// after step k (accumulated backwards per step), so a fully drained set gives exactly 0.
    pub fn from_steps(
        net: &DrainageNetwork,
        schedule: Schedule,
        drained_step: Vec<i32>,
        trapped_step: Vec<i32>,
    ) -> DrainageResult {
        let k = schedule.len();
        let n = net.n_pores();
        // Per-step buckets of newly drained volume (index k = never within the schedule).
        let mut drained_vol = vec![Sum::default(); k + 1];
        let mut drained_vol_walls = vec![Sum::default(); k + 1];
        let mut n_drained = vec![0u32; k + 1];
        let mut n_trapped = vec![0u32; k + 1];
        for p in 0..n {
            let d = drained_step[p];
            let bucket = if d >= 0 && (d as usize) < k {
                d as usize
            } else {
                k
            };
            let v = net.pore_volume[p];
            if net.in_saturation[p] {
                drained_vol[bucket].add(v);
            }
            if net.in_saturation_with_walls[p] {
                drained_vol_walls[bucket].add(v);
            }
            if !net.is_reservoir(p) {
                n_drained[bucket] += 1;
                let t = trapped_step[p];
                n_trapped[if t >= 0 && (t as usize) < k {
                    t as usize
                } else {
                    k
                }] += 1;
            }
        }
        // wet[j] = volume wetting after step j = Σ_{i > j} drained_vol[i] (bucket k = never);
        // the total is the same accumulation carried on to i = 0, so "nothing drained" gives
        // sw = 1 exactly and "everything drained" sw = 0 exactly.
        let suffix = |buckets: &[Sum]| -> (Vec<f64>, f64) {
            let mut out = vec![0.0; k];
            let mut acc = Sum::default();
            acc.add(buckets[k].value());
            for j in (0..k).rev() {
                out[j] = acc.value();
                acc.add(buckets[j].value());
            }
            (out, acc.value())
        };
        let (wet, tot) = suffix(&drained_vol);
        let (wet_walls, tot_walls) = suffix(&drained_vol_walls);
        let mut wrc = Vec::with_capacity(k);
        let (mut nd, mut nt) = (0u32, 0u32);
        for j in 0..k {
            nd += n_drained[j];
            nt += n_trapped[j];
            wrc.push(WrcRow {
                step: j as u32,
                pc: schedule.pc[j],
                pc_norm: schedule.pc_norm[j],
                sw: wet[j] / tot,
                sw_with_walls: wet_walls[j] / tot_walls,
                n_drained: nd,
                n_trapped: nt,
            });
        }
        DrainageResult {
            schedule,
            drained_step,
            trapped_step,
            wrc,
        }
    }

    /// Is pore `p` non-wetting at the end of step `k`?
    pub fn is_drained_at(&self, p: usize, k: usize) -> bool {
        let d = self.drained_step[p];
        d >= 0 && d as usize <= k
    }

    /// Is pore `p` trapped at the end of step `k`?
    pub fn is_trapped_at(&self, p: usize, k: usize) -> bool {
        let t = self.trapped_step[p];
        t >= 0 && t as usize <= k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drainage::schedule::Normalisation;

    #[test]
    fn wrc_counts_and_saturations() {
        let net = DrainageNetwork {
            pore_volume: vec![1.0, 2.0, 3.0, 4.0],
            pore_entry_pressure: vec![0.0; 4],
            touches_w: vec![false, false, false, true],
            touches_nw: vec![true, false, false, false],
            in_saturation: vec![false, true, true, false],
            in_saturation_with_walls: vec![true, true, true, true],
            throat_pores: vec![],
            throat_entry_pressure: vec![],
        };
        let s = Schedule::from_pressures(vec![1.0, 2.0, 3.0], Normalisation::default()).unwrap();
        let r = DrainageResult::from_steps(&net, s, vec![0, 1, NEVER, NEVER], vec![-1, -1, 2, -1]);
        assert_eq!(r.wrc.len(), 3);
        assert_eq!(r.wrc[0].sw, 1.0);
        assert_eq!(r.wrc[1].sw, 3.0 / 5.0);
        assert_eq!(r.wrc[0].sw_with_walls, 9.0 / 10.0);
        assert_eq!(r.wrc[1].sw_with_walls, 7.0 / 10.0);
        assert_eq!(
            r.wrc.iter().map(|w| w.n_drained).collect::<Vec<_>>(),
            vec![0, 1, 1]
        );
        assert_eq!(
            r.wrc.iter().map(|w| w.n_trapped).collect::<Vec<_>>(),
            vec![0, 0, 1]
        );
        assert!(r.is_drained_at(1, 1) && !r.is_drained_at(1, 0));
        assert!(r.is_trapped_at(2, 2) && !r.is_trapped_at(2, 1));
    }

    #[test]
    fn compensated_sum_is_exact_on_cancellation() {
        let mut s = Sum::default();
        for x in [1e16, 1.0, -1e16, 1.0] {
            s.add(x);
        }
        assert_eq!(s.value(), 2.0);
    }
}
