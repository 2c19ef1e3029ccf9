//! When a run of the DEM stops: the equilibrium criteria of [`Equilibrium`].
//!
//! * `fixed-checks` (Yade's scripts): `check_interval` iterations at a time until the
//!   unbalanced force (and the stress targets) are within tolerance. At the skeleton's
//!   stresses this usually holds at the first check, so the run's length is the check
//!   interval, whatever the skeleton does.
//! * `converged`: the box strain is sampled every `sample_interval` iterations, and the run
//!   stops at the first sample where the strain has stopped moving — over the last half of the
//!   run (the window grows with the run, so no time scale of the skeleton has to be known: a
//!   response still rising or an oscillation around its end value spans the window; at least
//!   10 and at most 100 samples), or over
//!   a window the caller gives (a few response times of the skeleton, measured on earlier
//!   runs), every axis strain stayed within `strain_tolerance` × the run's strain increment —
//!   and the unbalanced
//!   force (and the stress targets) are within tolerance. The increment is the largest axis
//!   strain change since the start, or the caller's reference when that is larger (a run that
//!   barely moves the box is judged on the caller's strain scale, not on its own). A caller
//!   that predicts the run's strain change may let a run whose predicted change is below the
//!   tolerance stop at its first check (two samples). With `extrapolate`, the strain's
//!   remaining motion, extrapolated as an exponential tail from the window's two halves
//!   ([`tail_motion`]), must be within the tolerance too: a slow creep passes the window's
//!   test long before it has arrived.
//!
//! This module owns the criteria; it drives the engine through [`Dem::run`] and reads only
//! what a script could (strain, stresses, unbalanced force).

use super::engine::{Dem, DemError};
use super::params::{Equilibrium, EquilibriumMode};
use serde::Serialize;
use std::collections::VecDeque;

/// A finished equilibrium run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EquilibriumReport {
    pub iterations: u64,
    pub unbalanced: f64,
    pub stress_error: f64,
    /// `converged`: the largest axis strain change since the start of the run.
    pub strain_increment: f64,
    /// `converged`: how far the strain still moved over the last half of the run (largest
    /// axis range), i.e. how far from rest the run stopped; 0 for `fixed-checks`.
    pub strain_motion: f64,
    /// `converged`: the absolute strain tolerance the run stopped within.
    pub strain_tolerance: f64,
    /// The run stopped at its first check because its predicted strain change was below the
    /// tolerance.
    pub first_check: bool,
    /// `converged`: iterations after which the strain stayed within the tolerance of its
    /// final value.
    pub settle_iterations: u64,
    /// `converged`: iterations until the strain first covered half of its final increment
    /// (the axis that moved most) — the skeleton's response time, whatever the tolerance.
    pub half_response_iterations: u64,
}

/// What the caller knows of a run's strain before it starts (the `converged` criterion).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StrainHint {
    /// The strain increment the tolerance is relative to when the run's own is smaller (0:
    /// the run's own only).
    pub reference_increment: f64,
    /// The strain change the caller predicts for this run.
    pub predicted_increment: Option<f64>,
    /// The window the strain's motion is measured over, iterations, when the caller knows the
    /// skeleton's response time (from earlier runs): the run then lasts at least this long,
    /// but for a stop at the first check on a prediction. `None`: the last half of the run.
    pub window: Option<u64>,
}

/// Without the caller's window, a `converged` run lasts at least this many samples (a window
/// of one sample judges nothing) ...
const MIN_SAMPLES: u64 = 10;
/// ... and its window, the last half of the run, spans at most this many samples: a window
/// growing with the run would take in every later jump of the packing (a contact slipping,
/// a pore draining), and a run that has not settled within it will not settle by waiting.
const MAX_WINDOW_SAMPLES: u64 = 100;

/// Iterations between the finiteness checks of a `converged` run.
const FINITE_CHECK_INTERVAL: u64 = 1000;

impl Dem {
    /// Runs until the criterion of `eq` holds (`mode` `None`: `fixed-checks`), without a hint.
    pub fn run_until_equilibrium(
        &mut self,
        eq: &Equilibrium,
    ) -> Result<EquilibriumReport, DemError> {
        self.run_until_equilibrium_with(eq, &StrainHint::default())
    }

    /// Runs until the criterion of `eq` holds; `hint` is read by `converged` only.
    pub fn run_until_equilibrium_with(
        &mut self,
        eq: &Equilibrium,
        hint: &StrainHint,
    ) -> Result<EquilibriumReport, DemError> {
        match eq.mode.unwrap_or(EquilibriumMode::FixedChecks) {
            EquilibriumMode::FixedChecks => self.run_fixed_checks(eq),
            EquilibriumMode::Converged => self.run_converged(eq, hint),
        }
    }

    /// `check_interval` iterations at a time until the unbalanced force (and, if asked, every
    /// stress target) is within tolerance.
    fn run_fixed_checks(&mut self, eq: &Equilibrium) -> Result<EquilibriumReport, DemError> {
        let start = self.iteration();
        loop {
            self.run(eq.check_interval);
            self.check_finite()?;
            let unbalanced = self.unbalanced_force();
            let stress_error = self.stress_error();
            let stress_ok = eq.stress_tolerance.is_none_or(|t| stress_error < t);
            if unbalanced < eq.unbalanced_tolerance && stress_ok {
                return Ok(EquilibriumReport {
                    iterations: self.iteration() - start,
                    unbalanced,
                    stress_error,
                    strain_increment: 0.0,
                    strain_motion: 0.0,
                    strain_tolerance: 0.0,
                    first_check: false,
                    settle_iterations: 0,
                    half_response_iterations: 0,
                });
            }
            if self.iteration() - start >= eq.max_iterations {
                return Err(DemError::NotConverged {
                    iterations: self.iteration() - start,
                    unbalanced,
                    tolerance: eq.unbalanced_tolerance,
                    stress_error,
                });
            }
        }
    }

    /// The `converged` criterion (see the module doc).
    fn run_converged(
        &mut self,
        eq: &Equilibrium,
        hint: &StrainHint,
    ) -> Result<EquilibriumReport, DemError> {
        let start = self.iteration();
        let e0 = self.strain();
        let mut window = [(); 3].map(|_| WindowRange::default());
        for (w, e) in window.iter_mut().zip(e0) {
            w.push(0, e);
        }
        let mut history = vec![e0];
        let first_check_allowed = eq.first_check_stop
            && hint
                .predicted_increment
                .is_some_and(|p| p.abs() < eq.strain_tolerance * hint.reference_increment);
        let window_samples = hint.window.map(|w| w.div_ceil(eq.sample_interval).max(1));
        let min_samples = window_samples.unwrap_or(MIN_SAMPLES).max(2);
        let mut finite_at = start + FINITE_CHECK_INTERVAL;
        let mut sample = 0u64;
        loop {
            self.run(eq.sample_interval);
            sample += 1;
            let n = self.iteration() - start;
            if self.iteration() >= finite_at {
                self.check_finite()?;
                finite_at = self.iteration() + FINITE_CHECK_INTERVAL;
            }
            let e = self.strain();
            history.push(e);
            // the window: the caller's, else samples from the middle of the run on
            let from = match window_samples {
                Some(w) => sample.saturating_sub(w),
                None => sample
                    .div_ceil(2)
                    .max(sample.saturating_sub(MAX_WINDOW_SAMPLES)),
            };
            let mut motion: f64 = 0.0;
            let mut increment: f64 = 0.0;
            for a in 0..3 {
                window[a].push(sample, e[a]);
                window[a].drop_before(from);
                motion = motion.max(window[a].range());
                increment = increment.max((e[a] - e0[a]).abs());
            }
            let tolerance = eq.strain_tolerance * increment.max(hint.reference_increment);
            let first_check = sample == 2 && first_check_allowed;
            let settled = sample >= min_samples
                && motion <= tolerance
                && (!eq.extrapolate || tail_motion(&history, from) <= tolerance);
            let strain_ok = settled || first_check;
            let stress_error = self.stress_error();
            let stress_ok = eq.stress_tolerance.is_none_or(|t| stress_error < t);
            let mut unbalanced = f64::NAN;
            if strain_ok && stress_ok {
                unbalanced = self.unbalanced_force();
                if unbalanced < eq.unbalanced_tolerance {
                    self.check_finite()?;
                    return Ok(EquilibriumReport {
                        iterations: n,
                        unbalanced,
                        stress_error,
                        strain_increment: increment,
                        strain_motion: motion,
                        strain_tolerance: tolerance,
                        first_check: first_check && !settled,
                        settle_iterations: settle_samples(&history, tolerance) * eq.sample_interval,
                        half_response_iterations: half_response_samples(&history)
                            * eq.sample_interval,
                    });
                }
            }
            if n >= eq.max_iterations {
                self.check_finite()?;
                if unbalanced.is_nan() {
                    unbalanced = self.unbalanced_force();
                }
                return Err(DemError::StrainNotConverged {
                    iterations: n,
                    strain_motion: motion,
                    strain_tolerance: tolerance,
                    increment: increment.max(hint.reference_increment),
                    unbalanced,
                    stress_error,
                });
            }
        }
    }
}

/// The largest ratio of the strain change over the second half of the window to that over
/// the first that [`tail_motion`] trusts as a decay (a tail of at most 49 half-windows): a
/// ratio at or above it (a strain at rest, whose changes are rounding, or a drift that is not
/// decaying) counts as this slow a decay, so a strain moving by less than 1/49 of the
/// tolerance over the last half-window passes whatever its trend.
const MAX_TAIL_RATIO: f64 = 0.98;

/// How far the strain is still to move, extrapolated from the window `history[from..]`: per
/// axis, the changes d₁ and d₂ over the window's two halves (equal spans, the later ending at
/// the last sample) are taken as two terms of a geometric series, the rest of which is
/// |d₂|·q/(1 − q) with q = d₂/d₁ (an exponential approach to rest: Aitken's Δ² estimate of
/// the distance to the limit). Changes of opposite signs (an oscillation, whose amplitude the
/// window's range already bounds) or a flat half give 0. The largest axis's.
pub(crate) fn tail_motion(history: &[[f64; 3]], from: u64) -> f64 {
    let last = history.len() - 1;
    let half = (last - (from as usize).min(last)) / 2;
    if half == 0 {
        return 0.0;
    }
    let (a, b, c) = (
        &history[last - 2 * half],
        &history[last - half],
        &history[last],
    );
    (0..3)
        .map(|k| {
            let (d1, d2) = (b[k] - a[k], c[k] - b[k]);
            if d1 * d2 <= 0.0 {
                return 0.0;
            }
            let q = (d2 / d1).min(MAX_TAIL_RATIO);
            d2.abs() * q / (1.0 - q)
        })
        .fold(0.0, f64::max)
}

/// Samples after which every sample of `history` stays within `tolerance` of the last one
/// (every axis).
fn settle_samples(history: &[[f64; 3]], tolerance: f64) -> u64 {
    let last = history[history.len() - 1];
    let outside = |e: &[f64; 3]| (0..3).any(|a| (e[a] - last[a]).abs() > tolerance);
    history
        .iter()
        .rposition(outside)
        .map_or(0, |i| i as u64 + 1)
}

/// Samples until the axis that moved most first covered half of its final change.
fn half_response_samples(history: &[[f64; 3]]) -> u64 {
    let (first, last) = (history[0], history[history.len() - 1]);
    let axis = (0..3)
        .max_by(|&a, &b| {
            (last[a] - first[a])
                .abs()
                .total_cmp(&(last[b] - first[b]).abs())
        })
        .unwrap_or(0);
    let half = 0.5 * (last[axis] - first[axis]).abs();
    history
        .iter()
        .position(|e| (e[axis] - first[axis]).abs() >= half)
        .unwrap_or(0) as u64
}

/// The range (max − min) of a sampled value over a window whose start only moves forward:
/// two monotonic queues of (sample, value), O(1) amortised per sample.
#[derive(Clone, Debug, Default)]
struct WindowRange {
    max: VecDeque<(u64, f64)>,
    min: VecDeque<(u64, f64)>,
}

impl WindowRange {
    fn push(&mut self, sample: u64, v: f64) {
        while self.max.back().is_some_and(|&(_, m)| m <= v) {
            self.max.pop_back();
        }
        self.max.push_back((sample, v));
        while self.min.back().is_some_and(|&(_, m)| m >= v) {
            self.min.pop_back();
        }
        self.min.push_back((sample, v));
    }

    /// Forget the samples before `from`.
    fn drop_before(&mut self, from: u64) {
        while self.max.front().is_some_and(|&(s, _)| s < from) {
            self.max.pop_front();
        }
        while self.min.front().is_some_and(|&(s, _)| s < from) {
            self.min.pop_front();
        }
    }

    fn range(&self) -> f64 {
        match (self.max.front(), self.min.front()) {
            (Some(&(_, hi)), Some(&(_, lo))) => hi - lo,
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_motion_is_the_rest_of_a_geometric_approach() {
        // e_k = 1 − q^k: the change over the last half-window is (1 − q^h)·q^(k−h), the rest
        // q^k; the estimate is exact for such a series
        for (q, h) in [(0.9f64, 4usize), (0.5, 3), (0.99, 10), (0.999, 10)] {
            let n = 40;
            let history: Vec<[f64; 3]> = (0..=n)
                .map(|k| {
                    let e = 1.0 - q.powi(k as i32);
                    [e, -2.0 * e, 0.0]
                })
                .collect();
            let from = (n - 2 * h) as u64;
            let rest = 2.0 * q.powi(n as i32);
            let ratio = q.powi(h as i32);
            let got = tail_motion(&history, from);
            if ratio <= MAX_TAIL_RATIO {
                assert!(
                    (got - rest).abs() <= 1e-9 * rest,
                    "q {q}: {got:e} vs {rest:e}"
                );
            } else {
                // slower than the longest tail trusted: capped
                assert!(got < rest, "q {q}: {got:e} vs {rest:e}");
            }
        }
    }

    #[test]
    fn tail_motion_is_zero_for_oscillations_and_rest_and_capped_for_drifts() {
        let osc: Vec<[f64; 3]> = (0..20)
            .map(|k| [if k % 8 < 4 { 1.0 } else { -1.0 }; 3])
            .collect();
        assert_eq!(tail_motion(&osc, 12), 0.0);
        assert_eq!(tail_motion(&vec![[3.0; 3]; 20], 10), 0.0);
        // a drift at a constant rate: taken as the slowest trusted tail, 49 half-windows
        let drift: Vec<[f64; 3]> = (0..20).map(|k| [k as f64, 0.0, 0.0]).collect();
        let got = tail_motion(&drift, 9);
        let want = 5.0 * MAX_TAIL_RATIO / (1.0 - MAX_TAIL_RATIO);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        // a window of one sample has no halves
        assert_eq!(tail_motion(&drift, 19), 0.0);
    }

    #[test]
    fn window_range_follows_a_moving_window() {
        let values = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0];
        let mut w = WindowRange::default();
        for (s, &v) in values.iter().enumerate() {
            let s = s as u64;
            w.push(s, v);
            let from = s.div_ceil(2);
            w.drop_before(from);
            let slice = &values[from as usize..=s as usize];
            let hi = slice.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let lo = slice.iter().cloned().fold(f64::INFINITY, f64::min);
            assert_eq!(w.range(), hi - lo, "sample {s}");
        }
    }
}
