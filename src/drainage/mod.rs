//! Quasi-static primary drainage with wetting-phase trapping, in both fidelity profiles.
//!
//! Owns: the plain-data input ([`DrainageNetwork`]), the pc schedule ([`Schedule`]), the
//! invasion itself and its results ([`DrainageResult`]: per-pore drained/trapped steps and the
//! water-retention curve; [`EventResult`]: every Haines jump), and the reader of generic
//! (OpenPNM-style) networks. Must not: know about geometry, triangulations or forces.
//!
//! * `yade` profile — [`drain_stepped`] and [`drain_yade_protocol`]: Yade 2023.02a's stepped
//!   semantics (strict `>`, closure within a step, trapping only at the end of a step), in
//!   O((N + T) log T + K) rather than Yade's O(N) per step.
//! * `exact` profile — [`invade_events`]: event-resolved invasion percolation, trapping at the
//!   event that cuts a cluster off; read at any schedule with [`EventResult::at_schedule`] or
//!   one row per event with [`EventResult::per_level`].
//! * [`Rules`] switch the conventions: [`Rules::YADE`] or [`Rules::OPENPNM`] (`≥`, the front
//!   passes through outlets, which stay wetting).
//!
//! [`drain`] dispatches on [`DrainageOptions::invasion`], [`DrainageOptions::trapping_at`]
//! and the schedule.

mod events;
mod front;
pub mod generic;
mod network;
mod result;
mod schedule;
mod stepped;
mod trapping;

pub use events::{invade_events, invade_levels, EventResult, InvasionEvent, Trapping};
pub use network::{Criterion, DrainageNetwork, Rules};
pub use result::{DrainageResult, WrcRow, NEVER};
pub use schedule::{arange_len, numpy_arange, Normalisation, Schedule, ScheduleSpec, ARANGE_LIMIT};
pub use stepped::{drain_stepped, drain_yade_protocol, YADE_PROTOCOL_FACTOR};

use crate::profile::{DrainageOptions, Invasion, TrappingAt};

/// What can go wrong in drainage.
#[derive(Debug, thiserror::Error)]
pub enum DrainageError {
    #[error("array `{array}` has length {len}, expected {expected}")]
    LengthMismatch {
        array: &'static str,
        len: usize,
        expected: usize,
    },
    #[error("network too large: pore and throat counts must fit in u32")]
    TooLarge,
    #[error("pore {pore}: volume {value} is not finite")]
    BadVolume { pore: usize, value: f64 },
    #[error("throat {throat}: pores {pores:?} invalid for {n_pores} pores (out of range or a self-loop)")]
    BadThroat {
        throat: usize,
        pores: [u32; 2],
        n_pores: usize,
    },
    #[error(
        "schedule step {step}: pc {value:e} must be a finite number > 0 (a capillary pressure)"
    )]
    BadPressure { step: usize, value: f64 },
    #[error("schedule step {step}: pc {pc:e} gives the normalised pc̄ = pc·L/γ = {pc_norm:e}: out of range of double precision")]
    BadNormalisedPressure { step: usize, pc: f64, pc_norm: f64 },
    #[error("no pore counts in the saturation ({n_pores} pores, {n_counted} counted, total volume {volume}): every pore touches a wall or a reservoir face, so sw is undefined; use a larger packing or other reservoir faces")]
    NoInteriorPore {
        n_pores: usize,
        n_counted: usize,
        volume: f64,
    },
    #[error("schedule step {step}: pc {value} is below the previous step's {previous}; schedules must not decrease")]
    DecreasingSchedule {
        step: usize,
        value: f64,
        previous: f64,
    },
    #[error("arange({start}, {end}, {step}) is not a usable range: {why}")]
    BadArange {
        start: f64,
        step: f64,
        end: f64,
        why: String,
    },
    #[error("schedule `{}`: {why}", crate::output::text::clip(.spec))]
    BadScheduleSpec { spec: String, why: String },
    #[error("Yade's protocol stalls: the next entry pressure {pc} is ≤ 0, so 1.000000001·pc does not exceed it")]
    ProtocolStalled { pc: f64 },
    #[error("Yade's protocol schedule did not converge (a bug: please report)")]
    ProtocolDidNotConverge,
    #[error("tie tolerance {0} must be a finite number ≥ 0")]
    BadTieTolerance(f64),
}

/// A drainage with, for the exact profile, its events.
#[derive(Clone, Debug)]
pub struct Drainage {
    pub result: DrainageResult,
    pub events: Option<EventResult>,
}

/// Runs drainage of `net` over `schedule` (`None`: one step per event).
///
/// | `invasion`, `trapping_at` | `None` (events) | a schedule |
/// |---|---|---|
/// | `stepped`, `step-end` | Yade's protocol ([`drain_yade_protocol`]) | [`drain_stepped`] |
/// | any, `level` (and `event-resolved`, `step-end`: every level is a step) | one row per pressure level ([`invade_levels`], [`EventResult::per_level`]) | [`EventResult::at_schedule`] |
/// | any, `event` | one row per Haines jump ([`invade_events`], [`EventResult::per_level`]) | [`EventResult::at_schedule`] |
///
/// `norm` gives the events' `pc_norm`.
pub fn drain(
    net: &DrainageNetwork,
    options: &DrainageOptions,
    rules: Rules,
    schedule: Option<&Schedule>,
    norm: Normalisation,
) -> Result<Drainage, DrainageError> {
    net.check_saturation_set()?;
    let trapping_at = match (options.invasion, options.trapping_at) {
        // one pressure level per step: trapped at the step's end is trapped after the level
        (Invasion::EventResolved, TrappingAt::StepEnd) => TrappingAt::Level,
        (_, t) => t,
    };
    match trapping_at {
        TrappingAt::StepEnd => {
            let result = match schedule {
                None => drain_yade_protocol(net, rules, norm)?,
                Some(s) => drain_stepped(net, rules, s)?,
            };
            Ok(Drainage {
                result,
                events: None,
            })
        }
        TrappingAt::Event | TrappingAt::Level => {
            let ev = match trapping_at {
                TrappingAt::Level => invade_levels(net, rules, options.tie_tolerance)?,
                _ => invade_events(net, rules)?,
            };
            let result = match schedule {
                None => ev.per_level(net, norm)?,
                Some(s) => ev.at_schedule(net, s)?,
            };
            Ok(Drainage {
                result,
                events: Some(ev),
            })
        }
    }
}
