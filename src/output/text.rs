//! Fast text for the tables: floats exactly as Rust's `{:?}` writes them, integers as `{}`,
//! appended to byte buffers without going through `core::fmt`, and tables rendered in parallel
//! in chunks of rows joined in row order (so the bytes do not depend on the threads).
//!
//! `{:?}` of an `f64` is the shortest decimal that reads back to the same value, the closest to
//! it of those, in positional form (`0.001`, `100000.0`) for 1e-4 ≤ |x| < 1e16 or x = ±0, else
//! in exponent form (`1e-5`, `1.5e16`), and `NaN`, `inf`, `-inf`. Ryū (the `ryu` crate) computes
//! the same digits and uses the same layout, with two differences that [`push_f64`] undoes:
//!
//! * Ryū keeps positional form down to 1e-5: that decade is rewritten in exponent form;
//! * when x lies exactly half-way between the two closest shortest decimals (2^-25 =
//!   2.98023223876953125e-8 between …312e-8 and …313e-8), Ryū takes the even one and `{:?}`
//!   the one away from zero. Such an x is m·2^k with k + 1 equal to the decimal exponent of the
//!   last digit; every x whose k is within reach of that (short dyadic fractions, integers above
//!   ~4e14, subnormals) is written by `{:?}` itself, which is rare in the tables' data.
//!
//! `tests/float_text.rs` checks the equality on random bit patterns, random decimals, ties, and
//! the edge cases (thresholds, subnormals, powers of two and ten, integers near 2^53).

use rayon::prelude::*;

/// The most characters of an input that an error message quotes.
pub const QUOTE_LIMIT: usize = 80;

/// `s` quoted for an error message (as `{:?}` writes it), cut to its first [`QUOTE_LIMIT`]
/// characters with `…` and its full length when longer, so a huge input line is never echoed
/// whole.
pub fn quote(s: &str) -> String {
    let n = s.chars().count();
    if n <= QUOTE_LIMIT {
        return format!("{s:?}");
    }
    let head: String = s.chars().take(QUOTE_LIMIT).collect();
    let quoted = format!("{head:?}");
    format!("{}…\" ({n} characters)", &quoted[..quoted.len() - 1])
}

/// `s` as it is when at most [`QUOTE_LIMIT`] characters, else its first [`QUOTE_LIMIT`]
/// characters, `…` and its full length (for values quoted bare, such as numbers).
pub fn clip(s: &str) -> String {
    let n = s.chars().count();
    if n <= QUOTE_LIMIT {
        return s.to_string();
    }
    let head: String = s.chars().take(QUOTE_LIMIT).collect();
    format!("{head}… ({n} characters)")
}

/// `s` with every quoted input line (a TOML parser's snippet, `12 | text` and its `   | ^`
/// marker line) longer than 120 characters cut to its first 120 (`…` and the line's length).
pub fn clip_lines(s: &str) -> String {
    const LINE: usize = QUOTE_LIMIT + 40;
    let snippet = |l: &str| {
        l.trim_start_matches(|c: char| c == ' ' || c.is_ascii_digit())
            .starts_with('|')
    };
    s.split('\n')
        .map(|l| {
            let n = l.chars().count();
            if n <= LINE || !snippet(l) {
                l.to_string()
            } else {
                let head: String = l.chars().take(LINE).collect();
                format!("{head}… ({n} characters)")
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Appends `x` as `format!("{x:?}")` would write it.
pub fn push_f64(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if may_be_a_tie(x) {
        use std::io::Write as _;
        let _ = write!(out, "{x:?}");
        return;
    }
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(x).as_bytes();
    let (sign, body) = match s.split_first() {
        Some((b'-', rest)) => (&s[..1], rest),
        _ => (&s[..0], s),
    };
    // Ryū writes 1e-5 ≤ |x| < 1e-4 as 0.0000ddd; `{:?}` as d.dde-5.
    if let Some(digits) = body.strip_prefix(b"0.0000") {
        out.extend_from_slice(sign);
        out.push(digits[0]);
        if digits.len() > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.extend_from_slice(b"e-5");
    } else {
        out.extend_from_slice(s);
    }
}

/// Whether `x` (finite) could lie exactly half-way between two shortest decimals, where Ryū and
/// `{:?}` round differently (zero cannot). Half-way means 2·x·10^-j is an odd integer, j the
/// decimal exponent of the last of the L ≤ 17 digits; with x = m·2^k (m odd) that needs
/// k + 1 = j, and j lies in [⌊log10 |x|⌋ − 17, ⌊log10 |x|⌋ + 1]. The test below uses an
/// estimate of ⌊log10 |x|⌋ within ±1 and a margin of 2 more on each side; subnormals always pass.
fn may_be_a_tie(x: f64) -> bool {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    if biased == 0 {
        return frac != 0; // subnormal (zero is exact)
    }
    let m = frac | (1u64 << 52);
    let k = biased - 1075 + i64::from(m.trailing_zeros());
    let exp2 = biased - 1023; // ⌊log2 |x|⌋
    let est = (exp2 * 30103).div_euclid(100000); // ⌊log10 |x|⌋ or one less
    let j = k + 1;
    j >= est - 20 && j <= est + 4
}

/// Appends an integer as `{}` writes it.
pub fn push_int(out: &mut Vec<u8>, x: impl itoa::Integer) {
    let mut buf = itoa::Buffer::new();
    out.extend_from_slice(buf.format(x).as_bytes());
}

/// Rows per chunk of [`render_rows`].
const CHUNK_ROWS: usize = 1 << 15;

/// `header` then rows `0..n`, each appended by `row(i, buffer)`, rendered in parallel chunks
/// and joined in row order. `row_bytes` is a guess of a row's length (for capacity).
pub fn render_rows(
    header: &str,
    n: usize,
    row_bytes: usize,
    row: impl Fn(usize, &mut Vec<u8>) + Sync,
) -> String {
    let chunks: Vec<Vec<u8>> = (0..n.div_ceil(CHUNK_ROWS))
        .into_par_iter()
        .map(|k| {
            let rows = k * CHUNK_ROWS..((k + 1) * CHUNK_ROWS).min(n);
            let mut out = Vec::with_capacity(rows.len() * row_bytes);
            for i in rows {
                row(i, &mut out);
            }
            out
        })
        .collect();
    let mut out = Vec::with_capacity(header.len() + chunks.iter().map(Vec::len).sum::<usize>());
    out.extend_from_slice(header.as_bytes());
    for c in chunks {
        out.extend_from_slice(&c);
    }
    String::from_utf8(out).expect("tables are ASCII and UTF-8 column names")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(x: f64) -> String {
        let mut v = Vec::new();
        push_f64(&mut v, x);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn layout_matches_debug_at_the_thresholds() {
        for x in [
            0.0,
            -0.0,
            1e-4,
            9.999999999999999e-5,
            1e-5,
            -1.5e-5,
            9.99999999999e-6,
            1e16,
            9999999999999998.0,
            1.2345e16,
            0.1,
            100000.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
        ] {
            assert_eq!(text(x), format!("{x:?}"), "{x:e}");
        }
    }

    #[test]
    fn rows_in_order_whatever_the_chunks() {
        let n = 3 * CHUNK_ROWS + 17;
        let s = render_rows("h\n", n, 8, |i, out| {
            push_int(out, i);
            out.push(b'\n');
        });
        let expected: String = std::iter::once("h\n".to_string())
            .chain((0..n).map(|i| format!("{i}\n")))
            .collect();
        assert_eq!(s, expected);
    }
}
