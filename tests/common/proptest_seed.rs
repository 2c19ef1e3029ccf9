//! The configuration of every property test: cases drawn from one fixed seed, so that
//! `cargo test` (and `make test`, and CI) meets the same cases on every machine and every run.
//! A tolerance is then judged on known cases instead of being retuned whenever a run happens
//! to draw a new one.
//!
//! Exploring new cases is a separate, deliberate run: `make proptest-long` sets proptest's
//! own environment variables `PROPTEST_RNG_SEED` (a fresh random seed, printed) and
//! `PROPTEST_CASES`, which the `proptest!` macro applies on top of this configuration. A
//! failure found that way is saved to the test file's `*.proptest-regressions`, and every run
//! replays the saved failures first, seeded or not.
//!
//! One file for the integration tests (`#[path = "common/proptest_seed.rs"] mod proptest_seed;`)
//! and the library's unit tests (`geometry::proptest_seed`, the same file by `#[path]`).

use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

/// The seed of every property test (any fixed value would do; changing it draws new cases).
const SEED: u64 = 0x5EED_2FF5_0000_0001;

/// `cases` cases from the fixed seed, with proptest's default failure persistence.
pub fn fixed_seed(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(SEED),
        ..Config::default()
    }
}
