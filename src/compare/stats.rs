//! Differences between two numbers and summaries (median, p99, max) of many differences.
//!
//! Non-finite values are never silently averaged away: a difference is classified as
//! [`NonFinite::No`] (both finite), [`NonFinite::Same`] (both NaN, or the same infinity: counted
//! as equal, difference 0) or [`NonFinite::Differs`] (one side non-finite, or opposite
//! infinities: difference +∞, so it is the worst entry and fails any tolerance).

/// How non-finite inputs entered a difference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NonFinite {
    /// Both values finite.
    No,
    /// Both non-finite and alike (NaN and NaN, or the same infinity); the difference is 0.
    Same,
    /// Exactly one value non-finite, or opposite infinities; the difference is +∞.
    Differs,
}

/// Classifies a pair with at least one non-finite value; `None` when both are finite.
fn non_finite(a: f64, b: f64) -> Option<NonFinite> {
    if a.is_finite() && b.is_finite() {
        None
    } else if (a.is_nan() && b.is_nan()) || (a.is_infinite() && a == b) {
        Some(NonFinite::Same)
    } else {
        Some(NonFinite::Differs)
    }
}

/// |a − b| / max(|a|, |b|), 0 when a == b (both 0 included).
pub fn relative_difference(a: f64, b: f64) -> (f64, NonFinite) {
    match non_finite(a, b) {
        Some(NonFinite::Same) => (0.0, NonFinite::Same),
        Some(_) => (f64::INFINITY, NonFinite::Differs),
        None if a == b => (0.0, NonFinite::No),
        None => ((a - b).abs() / a.abs().max(b.abs()), NonFinite::No),
    }
}

/// |a − b|.
pub fn absolute_difference(a: f64, b: f64) -> (f64, NonFinite) {
    match non_finite(a, b) {
        Some(NonFinite::Same) => (0.0, NonFinite::Same),
        Some(_) => (f64::INFINITY, NonFinite::Differs),
        None => ((a - b).abs(), NonFinite::No),
    }
}

/// |a − b| / |a|, the difference relative to the reference side A (0 when both are 0, +∞ when
/// only A is 0).
pub fn relative_to_first(a: f64, b: f64) -> (f64, NonFinite) {
    match non_finite(a, b) {
        Some(NonFinite::Same) => (0.0, NonFinite::Same),
        Some(_) => (f64::INFINITY, NonFinite::Differs),
        None if a == b => (0.0, NonFinite::No),
        None if a == 0.0 => (f64::INFINITY, NonFinite::No),
        None => ((a - b).abs() / a.abs(), NonFinite::No),
    }
}

/// Order statistics of a set of non-negative differences.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub count: usize,
    /// The middle value (mean of the two middle values for an even count).
    pub median: f64,
    /// The nearest-rank 99th percentile: the ⌈0.99·n⌉-th smallest value.
    pub p99: f64,
    pub max: f64,
    /// Index (into the input) of the first occurrence of `max`.
    pub argmax: usize,
    /// How many values are > 0.
    pub nonzero: usize,
}

/// Summarises `values` (NaN is treated as +∞); `None` for an empty slice. O(n).
pub fn summarize(values: &[f64]) -> Option<Summary> {
    if values.is_empty() {
        return None;
    }
    let clean = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let mut argmax = 0;
    let mut max = clean(values[0]);
    let mut nonzero = 0;
    for (i, &v) in values.iter().enumerate() {
        let v = clean(v);
        if v > max {
            max = v;
            argmax = i;
        }
        if v != 0.0 {
            nonzero += 1;
        }
    }
    let n = values.len();
    let rank = ((0.99 * n as f64).ceil() as usize).clamp(1, n);
    let (median, p99) = if nonzero == 0 {
        (0.0, 0.0)
    } else {
        // Two O(n) selections instead of a sort.
        let mut v: Vec<f64> = values.iter().map(|&v| clean(v)).collect();
        let p99 = *v.select_nth_unstable_by(rank - 1, f64::total_cmp).1;
        let (left, &mut hi, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
        let median = if n % 2 == 1 {
            hi
        } else {
            // The left part holds the n/2 smallest values: its maximum is the lower middle.
            let lo = left.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo == hi {
                lo
            } else {
                lo + (hi - lo) / 2.0
            }
        };
        (median, p99)
    };
    Some(Summary {
        count: n,
        median,
        p99,
        max,
        argmax,
        nonzero,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_difference_is_symmetric_and_zero_for_equal_values() {
        assert_eq!(relative_difference(0.0, 0.0), (0.0, NonFinite::No));
        assert_eq!(relative_difference(2.0, 2.0), (0.0, NonFinite::No));
        assert_eq!(relative_difference(1.0, 2.0), (0.5, NonFinite::No));
        assert_eq!(relative_difference(2.0, 1.0), (0.5, NonFinite::No));
        assert_eq!(relative_difference(0.0, 3.0), (1.0, NonFinite::No));
        assert_eq!(relative_difference(-1.0, 1.0), (2.0, NonFinite::No));
    }

    #[test]
    fn non_finite_values_are_flagged() {
        assert_eq!(
            relative_difference(f64::NAN, f64::NAN),
            (0.0, NonFinite::Same)
        );
        assert_eq!(
            relative_difference(f64::INFINITY, f64::INFINITY),
            (0.0, NonFinite::Same)
        );
        assert_eq!(
            relative_difference(f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, NonFinite::Differs)
        );
        assert_eq!(
            relative_difference(1.0, f64::NAN),
            (f64::INFINITY, NonFinite::Differs)
        );
        assert_eq!(
            absolute_difference(f64::NAN, 0.0),
            (f64::INFINITY, NonFinite::Differs)
        );
        assert_eq!(
            relative_to_first(f64::NAN, f64::NAN),
            (0.0, NonFinite::Same)
        );
    }

    #[test]
    fn relative_to_first_uses_the_first_value() {
        assert_eq!(relative_to_first(2.0, 1.0), (0.5, NonFinite::No));
        assert_eq!(relative_to_first(1.0, 2.0), (1.0, NonFinite::No));
        assert_eq!(relative_to_first(0.0, 0.0), (0.0, NonFinite::No));
        assert_eq!(relative_to_first(0.0, 1.0), (f64::INFINITY, NonFinite::No));
    }

    #[test]
    fn summary_of_one_to_hundred() {
        let values: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let s = summarize(&values).unwrap();
        assert_eq!(s.count, 100);
        assert_eq!(s.median, 50.5);
        assert_eq!(s.p99, 99.0);
        assert_eq!(s.max, 100.0);
        assert_eq!(s.argmax, 0);
        assert_eq!(s.nonzero, 100);
    }

    #[test]
    fn summary_of_odd_count_and_single_value() {
        let s = summarize(&[0.0, 3.0, 1.0]).unwrap();
        assert_eq!(
            (s.median, s.p99, s.max, s.argmax, s.nonzero),
            (1.0, 3.0, 3.0, 1, 2)
        );
        let s = summarize(&[7.0]).unwrap();
        assert_eq!((s.median, s.p99, s.max, s.argmax), (7.0, 7.0, 7.0, 0));
        assert!(summarize(&[]).is_none());
    }

    #[test]
    fn all_zero_differences_summarise_to_zero() {
        let s = summarize(&[0.0; 8]).unwrap();
        assert_eq!(
            (s.median, s.p99, s.max, s.argmax, s.nonzero),
            (0.0, 0.0, 0.0, 0, 0)
        );
        let s = summarize(&[0.0, 0.0, 0.0, 4.0]).unwrap();
        assert_eq!((s.median, s.p99, s.max, s.argmax), (0.0, 4.0, 4.0, 3));
    }

    #[test]
    fn p99_of_two_hundred_values_is_the_198th() {
        let values: Vec<f64> = (1..=200).map(f64::from).collect();
        assert_eq!(summarize(&values).unwrap().p99, 198.0);
    }

    #[test]
    fn argmax_is_the_first_maximum_and_nan_counts_as_infinite() {
        let s = summarize(&[1.0, 5.0, 2.0, 5.0]).unwrap();
        assert_eq!(s.argmax, 1);
        let s = summarize(&[1.0, f64::NAN, f64::INFINITY]).unwrap();
        assert_eq!((s.argmax, s.max), (1, f64::INFINITY));
        let s = summarize(&[f64::INFINITY, f64::INFINITY]).unwrap();
        assert_eq!(s.median, f64::INFINITY);
    }
}
