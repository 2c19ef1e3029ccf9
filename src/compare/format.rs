//! How the comparison writes numbers: values as read (round-trip) and statistics to three
//! significant digits. Used by the agreement data (tolerances in gates), the per-file
//! comparisons (worst values, notes) and the report; it depends on nothing else in `compare`.

/// A value as it was read: shortest round-trip form, in exponent form when very small or large.
pub fn number(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else if v == 0.0 {
        "0".into()
    } else if (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A statistic, to three significant digits.
pub fn statistic(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return number(v);
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// A vector as three values as read: `(x, y, z)`.
pub(crate) fn vector(f: &[f64; 3]) -> String {
    format!("({}, {}, {})", number(f[0]), number(f[1]), number(f[2]))
}

/// `part` of `whole` in percent with two decimals, `—` when `whole` is 0.
pub(crate) fn percent(part: usize, whole: usize) -> String {
    if whole == 0 {
        "—".into()
    } else {
        format!("{:.2} %", 100.0 * part as f64 / whole as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [1e-12, 0.1, 1.0 / 3.0, 123456.789, 1e300, -2.5e-7, 5e-324] {
            assert_eq!(number(v).parse::<f64>().unwrap(), v, "{}", number(v));
        }
        assert_eq!(number(0.0), "0");
        assert_eq!(number(1e-12), "1e-12");
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn statistics_have_three_significant_digits() {
        assert_eq!(statistic(1.0 / 3.0), "0.333");
        assert_eq!(statistic(12.345), "12.3");
        assert_eq!(statistic(3.21e-13), "3.21e-13");
        assert_eq!(statistic(0.0), "0");
        assert_eq!(statistic(f64::INFINITY), "inf");
    }

    #[test]
    fn vectors_and_percentages() {
        assert_eq!(vector(&[1.0, -2.5e-7, 0.0]), "(1, -2.5e-7, 0)");
        assert_eq!(percent(1, 3), "33.33 %");
        assert_eq!(percent(0, 0), "—");
    }
}
