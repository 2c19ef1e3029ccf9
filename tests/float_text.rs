//! The tables' fast float formatter writes every f64 exactly as `{:?}` does: random bit
//! patterns (every exponent, sign and mantissa alike), random "nice" decimals, and the edge
//! cases: both layout thresholds (1e-4, 1e16) and their neighbours, subnormals, powers of two
//! and ten, integers around 2^53, values with 1 to 17 significant digits; and the exact ties
//! (x half-way between two shortest decimals), where Ryū itself would differ.

use proptest::prelude::*;
use twophase::output::text::push_f64;

fn fast(x: f64) -> String {
    let mut v = Vec::new();
    push_f64(&mut v, x);
    String::from_utf8(v).unwrap()
}

fn check(x: f64) {
    assert_eq!(fast(x), format!("{x:?}"), "bits {:#018x}", x.to_bits());
}

/// The values one ulp around `x`, and `x`.
fn around(x: f64) -> [f64; 3] {
    let b = x.to_bits();
    [f64::from_bits(b - 1), x, f64::from_bits(b + 1)]
}

#[test]
fn edge_cases() {
    let mut xs = vec![
        0.0,
        -0.0,
        f64::NAN,
        -f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        5e-324,
        1.0,
        0.1,
        0.3,
        1.0 / 3.0,
        2.0 / 3.0,
        100000.0,
        123456789.0,
    ];
    for t in [1e-4, 1e-5, 1e16, 1e15, 1e17, 1e-3] {
        xs.extend(around(t));
        xs.extend(around(-t));
    }
    // subnormals: the smallest, the largest, a spread between
    for k in 0..64u64 {
        xs.push(f64::from_bits(1 + k * 0x0000_4000_0000_0000 / 64));
        xs.push(f64::from_bits(0x000f_ffff_ffff_ffff - k));
    }
    for e in -1074..=1023 {
        let p = 2f64.powi(e);
        xs.extend(around(p));
    }
    for e in -323..=308 {
        let p: f64 = format!("1e{e}").parse().unwrap();
        if p.is_finite() && p > 0.0 {
            xs.extend(around(p));
        }
    }
    let two53 = 9007199254740992.0f64;
    for k in -1000..1000 {
        xs.push(two53 + k as f64);
        xs.push(2.0 * two53 + 2.0 * k as f64);
    }
    for digits in 1..=17 {
        let m: f64 = "1234567890123456789"[..digits].parse().unwrap();
        for e in [-320, -40, -5, -4, -1, 0, 3, 15, 16, 20, 300] {
            xs.push(m * 10f64.powi(e));
        }
    }
    for x in xs {
        check(x);
        check(-x);
    }
}

/// Exactly half-way cases: short dyadic fractions m/2^n (their decimal expansion ends in 5) and
/// large integers, where Ryū rounds to even and `{:?}` away from zero.
#[test]
fn ties() {
    let mut state = 7u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        state >> 11
    };
    for n in 0..1100 {
        for _ in 0..200 {
            let bits = (next() % 53) as u32;
            let m = (next() & ((1u64 << bits) - 1)) | 1;
            let x = m as f64 * 2f64.powi(-n);
            if x.is_finite() && x != 0.0 {
                check(x);
            }
        }
    }
    for e in 0..200 {
        for _ in 0..200 {
            let m = next() | 1;
            check((m >> (next() % 12)) as f64 * 2f64.powi(e));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200_000))]

    #[test]
    fn random_bit_patterns(bits in any::<u64>()) {
        let x = f64::from_bits(bits);
        prop_assert_eq!(fast(x), format!("{x:?}"));
    }

    #[test]
    fn random_decimals(m in 1u64..100_000_000_000_000_000, e in -330i32..310) {
        let x: f64 = format!("{m}e{e}").parse().unwrap();
        prop_assert_eq!(fast(x), format!("{x:?}"));
    }
}
