//! Pore pressures of a drainage state, in a chosen gauge (docs/yade-2pfv.md §5.2 step 1, §6.2).
//!
//! At the end of schedule step k (capillary pressure pc_k), Yade's `updatePressure` leaves
//! every cell at one of three pressures: NW pores (drained, and the NW-reservoir cells) at P_n;
//! W pores connected to the W reservoir (and the W-reservoir cells) at P_w; trapped W pores at
//! P_n − trapCapP, with trapCapP = P_n − P_w of the step that trapped them, pc_t. Only the
//! gauge differs between the two choices here:
//!
//! | gauge | P_w | P_n | trapped W |
//! |---|---|---|---|
//! | [`Gauge::YadeExample`] | −pc_k | 0 | −pc_t |
//! | [`Gauge::WettingZero`] | 0 | pc_k | pc_k − pc_t |
//!
//! `YadeExample` is what Yade's example and `yade-scripts/drainage.py` impose
//! (`bndCondValue = [0,0,−pc,0,0,0]`), and what `yade-scripts/forces.py` records by default.
//! Sphere forces do not depend on the gauge; wall forces do (a uniform shift c moves wall k by
//! −c·A_k·n_k, A_k the area of its face).

use crate::drainage::{DrainageNetwork, DrainageResult};
use serde::{Deserialize, Serialize};

/// Where the pressure zero is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Gauge {
    /// P_w = −pc at the W face, P_n = 0 (Yade's example; `forces.py` GAUGE=example).
    YadeExample,
    /// P_w = 0, P_n = pc (`forces.py` GAUGE=wetting-zero).
    WettingZero,
}

impl Gauge {
    /// The name `forces.py` records in `run.json` (`example`, `wetting-zero`).
    pub fn name(self) -> &'static str {
        match self {
            Gauge::YadeExample => "example",
            Gauge::WettingZero => "wetting-zero",
        }
    }

    /// The gauge named `s` (as [`Gauge::name`]).
    pub fn from_name(s: &str) -> Option<Gauge> {
        match s {
            "example" | "yade-example" => Some(Gauge::YadeExample),
            "wetting-zero" => Some(Gauge::WettingZero),
            _ => None,
        }
    }

    /// (P_w, P_n) at capillary pressure `pc`, in Yade's arithmetic: P_w = −pc exactly
    /// (`(−1.0)·pg·γ/L`), P_n = pc.
    pub fn reservoir_pressures(self, pc: f64) -> (f64, f64) {
        match self {
            Gauge::YadeExample => (-pc, 0.0),
            Gauge::WettingZero => (0.0, pc),
        }
    }
}

/// The phase and pressure of every pore at one step.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseState {
    /// 0-based schedule step.
    pub step: usize,
    /// pc of the step.
    pub pc: f64,
    pub gauge: Gauge,
    /// Pressure of each pore.
    pub pressure: Vec<f64>,
    /// The pore holds the NW phase (drained or NW reservoir).
    pub non_wetting: Vec<bool>,
    /// The pore is a trapped W pore.
    pub trapped: Vec<bool>,
}

/// The pore pressures at the end of step `step` of `result` (a drainage of `input`), in
/// `gauge`. Trapped pores use the pc of the step that trapped them (Yade's `trapCapP`), with
/// Yade's arithmetic: P_n − trapCapP where trapCapP = P_n(t) − P_w(t).
///
/// Panics if `step` is outside the schedule.
pub fn phase_state(
    input: &DrainageNetwork,
    result: &DrainageResult,
    step: usize,
    gauge: Gauge,
) -> PhaseState {
    let pcs = &result.schedule.pc;
    assert!(
        step < pcs.len(),
        "step {step} outside the schedule of {} steps",
        pcs.len()
    );
    let pc = pcs[step];
    let (p_w, p_n) = gauge.reservoir_pressures(pc);
    let n = input.n_pores();
    let mut pressure = vec![p_w; n];
    let mut non_wetting = vec![false; n];
    let mut trapped = vec![false; n];
    for p in 0..n {
        if input.touches_nw[p] || result.is_drained_at(p, step) {
            pressure[p] = p_n;
            non_wetting[p] = true;
        } else if result.is_trapped_at(p, step) {
            let t = result.trapped_step[p] as usize;
            let (w_t, n_t) = gauge.reservoir_pressures(pcs[t]);
            let trap_cap_p = n_t - w_t;
            pressure[p] = p_n - trap_cap_p;
            trapped[p] = true;
        }
    }
    PhaseState {
        step,
        pc,
        gauge,
        pressure,
        non_wetting,
        trapped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drainage::{Normalisation, Schedule};

    #[test]
    fn three_pressures_in_both_gauges() {
        // Pores: 0 NW reservoir, 1 drained at step 1, 2 trapped at step 1, 3 W reservoir.
        let input = DrainageNetwork {
            pore_volume: vec![1.0; 4],
            pore_entry_pressure: vec![0.0; 4],
            touches_w: vec![false, false, false, true],
            touches_nw: vec![true, false, false, false],
            in_saturation: vec![false, true, true, false],
            in_saturation_with_walls: vec![false, true, true, false],
            throat_pores: vec![],
            throat_entry_pressure: vec![],
        };
        let s = Schedule::from_pressures(vec![1.0, 2.5, 4.0], Normalisation::default()).unwrap();
        let r = DrainageResult::from_steps(&input, s, vec![0, 1, -1, -1], vec![-1, -1, 1, -1]);
        let y = phase_state(&input, &r, 2, Gauge::YadeExample);
        assert_eq!(y.pressure, vec![0.0, 0.0, -2.5, -4.0]);
        assert_eq!(y.non_wetting, vec![true, true, false, false]);
        assert_eq!(y.trapped, vec![false, false, true, false]);
        let w = phase_state(&input, &r, 2, Gauge::WettingZero);
        assert_eq!(w.pressure, vec![4.0, 4.0, 1.5, 0.0]);
        // Same differences in both gauges.
        for p in 0..4 {
            assert_eq!(w.pressure[p] - y.pressure[p], 4.0);
        }
        let first = phase_state(&input, &r, 0, Gauge::YadeExample);
        assert_eq!(first.pressure, vec![0.0, -1.0, -1.0, -1.0]);
        assert_eq!(
            Gauge::from_name(Gauge::WettingZero.name()),
            Some(Gauge::WettingZero)
        );
    }
}
