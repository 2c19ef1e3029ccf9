//! Capillary-pressure schedules: explicit lists, numpy-`arange` ranges in normalised units, or
//! "every event".

use super::DrainageError;
use std::str::FromStr;

/// How pressures are made dimensionless: `pc = pc_norm · γ / L`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalisation {
    /// γ, the surface tension (Yade `surfaceTension`).
    pub surface_tension: f64,
    /// L, the normalising length (the scene's mean diameter D̄).
    pub length: f64,
}

impl Default for Normalisation {
    /// γ = 1, L = 1: `pc_norm = pc`.
    fn default() -> Self {
        Normalisation {
            surface_tension: 1.0,
            length: 1.0,
        }
    }
}

impl Normalisation {
    /// `pc = (pc_norm · γ) / L`, in that order, which is the order of Yade's example script
    /// (`bndCondValue[2] = (-1.0)*pg*γ/L`, `Pc = 0 − bndCondValue[2]`), bit for bit.
    pub fn pressure(&self, pc_norm: f64) -> f64 {
        (pc_norm * self.surface_tension) / self.length
    }

    /// `pc_norm = (pc · L) / γ`.
    pub fn normalised(&self, pc: f64) -> f64 {
        (pc * self.length) / self.surface_tension
    }
}

/// The schedule a user asks for (a scene's `[schedule]`, the CLI's `--schedule`), carried
/// unchanged from the scene to [`ScheduleSpec::resolve`], which makes it a [`Schedule`].
#[derive(Clone, Debug, PartialEq)]
pub enum ScheduleSpec {
    /// Explicit capillary pressures.
    Pressures(Vec<f64>),
    /// `numpy.arange(start, end, step)` in normalised units.
    Arange { start: f64, step: f64, end: f64 },
    /// One step per invasion event: every Haines jump (trapping at the event), or Yade's
    /// quasi-static protocol `pc = 1.000000001·getMinDrainagePc()` until it returns 0
    /// (trapping at step ends).
    Events,
}

impl ScheduleSpec {
    /// The concrete pressures, or `None` for [`ScheduleSpec::Events`]. `arange` values are in
    /// the units `values` (`pc = (pg·γ)/L`); the schedule's `pc_norm` in the units `report`
    /// (when the two are the same, `pc_norm` is the arange value itself).
    pub fn resolve(
        &self,
        values: Normalisation,
        report: Normalisation,
    ) -> Result<Option<Schedule>, DrainageError> {
        Ok(match self {
            ScheduleSpec::Events => None,
            ScheduleSpec::Pressures(p) => Some(Schedule::from_pressures(p.clone(), report)?),
            &ScheduleSpec::Arange { start, step, end } if values == report => {
                Some(Schedule::arange(start, step, end, report)?)
            }
            &ScheduleSpec::Arange { start, step, end } => {
                let pc = numpy_arange(start, step, end)?
                    .into_iter()
                    .map(|g| values.pressure(g))
                    .collect();
                Some(Schedule::from_pressures(pc, report)?)
            }
        })
    }
}

impl FromStr for ScheduleSpec {
    type Err = DrainageError;

    /// `events`, `list:P1,P2,…` (pressures) or `arange:START,STEP,END` (normalised).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |why: &str| DrainageError::BadScheduleSpec {
            spec: s.to_string(),
            why: why.to_string(),
        };
        let s_trim = s.trim();
        if s_trim == "events" {
            return Ok(ScheduleSpec::Events);
        }
        let (kind, rest) = s_trim
            .split_once(':')
            .ok_or_else(|| bad("expected `events`, `list:P1,P2,...` or `arange:START,STEP,END`"))?;
        let numbers = rest
            .split(',')
            .map(|x| {
                x.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(&format!("`{}` is not a number", x.trim())))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        match kind {
            "list" => Ok(ScheduleSpec::Pressures(numbers)),
            "arange" => match numbers[..] {
                [start, step, end] => Ok(ScheduleSpec::Arange { start, step, end }),
                _ => Err(bad("arange takes exactly three numbers: START,STEP,END")),
            },
            _ => Err(bad(&format!("unknown schedule kind `{kind}`"))),
        }
    }
}

/// A concrete, non-decreasing list of capillary pressures, with their normalised values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Schedule {
    pub pc: Vec<f64>,
    pub pc_norm: Vec<f64>,
}

impl Schedule {
    /// From explicit pressures.
    pub fn from_pressures(pc: Vec<f64>, norm: Normalisation) -> Result<Schedule, DrainageError> {
        let pc_norm = pc.iter().map(|&p| norm.normalised(p)).collect();
        let s = Schedule { pc, pc_norm };
        s.validate()?;
        Ok(s)
    }

    /// `numpy.arange(start, end, step)` in normalised units, then `pc = (pg·γ)/L`.
    ///
    /// numpy's rule, reproduced to the bit: `len = ceil((end − start)/step)` (so the last value
    /// can reach or pass `end` by rounding, e.g. `arange(1, 1.3, 0.1)` has 4 values);
    /// `v0 = start`, `v1 = start + step`, `v_i = start + i·(v1 − v0)` for i ≥ 2.
    pub fn arange(
        start: f64,
        step: f64,
        end: f64,
        norm: Normalisation,
    ) -> Result<Schedule, DrainageError> {
        let pc_norm = numpy_arange(start, step, end)?;
        let pc = pc_norm.iter().map(|&g| norm.pressure(g)).collect();
        let s = Schedule { pc, pc_norm };
        s.validate()?;
        Ok(s)
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.pc.len()
    }

    /// No steps.
    pub fn is_empty(&self) -> bool {
        self.pc.is_empty()
    }

    /// Finite, > 0 and non-decreasing, with a finite normalised value.
    pub fn validate(&self) -> Result<(), DrainageError> {
        for (i, &p) in self.pc.iter().enumerate() {
            if !(p.is_finite() && p > 0.0) {
                return Err(DrainageError::BadPressure { step: i, value: p });
            }
            if !self.pc_norm[i].is_finite() {
                return Err(DrainageError::BadNormalisedPressure {
                    step: i,
                    pc: p,
                    pc_norm: self.pc_norm[i],
                });
            }
            if i > 0 && p < self.pc[i - 1] {
                return Err(DrainageError::DecreasingSchedule {
                    step: i,
                    value: p,
                    previous: self.pc[i - 1],
                });
            }
        }
        Ok(())
    }
}

/// The most steps an `arange` schedule may have.
pub const ARANGE_LIMIT: usize = 100_000_000;

/// The number of values of numpy's `arange(start, stop, step)`, or why it is not usable:
/// a non-finite value, a zero step, or more than [`ARANGE_LIMIT`] steps.
pub fn arange_len(start: f64, step: f64, end: f64) -> Result<usize, String> {
    if !(start.is_finite() && step.is_finite() && end.is_finite()) {
        return Err("start, step and end must be finite".into());
    }
    if step == 0.0 {
        return Err("the step is 0".into());
    }
    let len = ((end - start) / step).ceil();
    if len.is_nan() || len <= 0.0 {
        return Ok(0);
    }
    if len > ARANGE_LIMIT as f64 {
        return Err(format!(
            "too many steps: ceil((end - start)/step) = {len}, more than the limit of {ARANGE_LIMIT} (1e8); use a larger step"
        ));
    }
    Ok(len as usize)
}

/// numpy's `arange(start, stop, step)` for floats (see [`Schedule::arange`]).
pub fn numpy_arange(start: f64, step: f64, end: f64) -> Result<Vec<f64>, DrainageError> {
    let len = arange_len(start, step, end).map_err(|why| DrainageError::BadArange {
        start,
        step,
        end,
        why,
    })?;
    if len == 0 {
        return Ok(Vec::new());
    }
    let mut v = Vec::with_capacity(len);
    v.push(start);
    if len > 1 {
        let v1 = start + step;
        v.push(v1);
        let delta = v1 - start;
        for i in 2..len {
            v.push(start + (i as f64) * delta);
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arange_matches_numpy_to_the_bit() {
        // numpy 2.4: np.arange(-2, 3, 0.3), where start + i*step would differ in 14 values
        let v = numpy_arange(-2.0, 0.3, 3.0).unwrap();
        assert_eq!(v.len(), 17);
        assert_eq!(v[3], -1.0999999999999999);
        assert_eq!(v[6], -0.19999999999999973);
        assert_eq!(v[7], 0.10000000000000053);
        assert_eq!(v[16], 2.8000000000000007);
        // np.arange(1, 1.3, 0.1): four values, the last one past the end
        assert_eq!(
            numpy_arange(1.0, 0.1, 1.3).unwrap(),
            vec![1.0, 1.1, 1.2000000000000002, 1.3000000000000003]
        );
        // Yade's example: np.arange(1e-5, 15, 0.1)
        let v = numpy_arange(1e-5, 0.1, 15.0).unwrap();
        assert_eq!(v.len(), 150);
        assert_eq!(v[1], 0.10001);
        assert_eq!(v[2], 0.20001000000000002);
        assert_eq!(v[11], 1.1000100000000002);
        assert!(numpy_arange(1.0, 0.1, 0.5).unwrap().is_empty());
        assert!(numpy_arange(1.0, 0.0, 2.0).is_err());
    }

    #[test]
    fn yade_example_pressures_bit_for_bit() {
        // -((-1.0)*pg*γ/L) in Python for γ = 0.0728, L = 0.964
        let norm = Normalisation {
            surface_tension: 0.0728,
            length: 0.964,
        };
        let s = Schedule::arange(1e-5, 0.1, 15.0, norm).unwrap();
        assert_eq!(s.pc[0], 7.551867219917013e-07);
        assert_eq!(s.pc[1], 0.007552622406639005);
        assert_eq!(s.pc[75], 0.566390796680498);
        assert_eq!(s.pc[149], 1.1252289709543568);
        assert_eq!(s.pc_norm[1], 0.10001);
    }

    #[test]
    fn spec_parsing_and_validation() {
        assert_eq!(
            "events".parse::<ScheduleSpec>().unwrap(),
            ScheduleSpec::Events
        );
        assert_eq!(
            "list:1, 2.5,3e1".parse::<ScheduleSpec>().unwrap(),
            ScheduleSpec::Pressures(vec![1.0, 2.5, 30.0])
        );
        assert_eq!(
            "arange:1e-5,0.1,15".parse::<ScheduleSpec>().unwrap(),
            ScheduleSpec::Arange {
                start: 1e-5,
                step: 0.1,
                end: 15.0
            }
        );
        assert!("arange:1,2".parse::<ScheduleSpec>().is_err());
        assert!("list:1,x".parse::<ScheduleSpec>().is_err());
        assert!("foo".parse::<ScheduleSpec>().is_err());
        assert!(Schedule::from_pressures(vec![1.0, 0.5], Normalisation::default()).is_err());
        assert!(Schedule::from_pressures(vec![1.0, f64::NAN], Normalisation::default()).is_err());
        assert!(Schedule::from_pressures(vec![1.0, 1.0, 2.0], Normalisation::default()).is_ok());
    }
}
