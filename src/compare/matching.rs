//! Matching rows of two tables by key: sorted vertex ids for pores and throats, the step for WRC
//! rows, (step, body) for forces.
//!
//! One hash map per side, keyed by the id array: O(n) to build and to match. Output orders follow
//! the files (A's order for matched and only-in-A rows, B's order for only-in-B rows), so reports
//! are reproducible although hash-map order is not.

use super::error::CompareError;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};
use std::path::{Path, PathBuf};

/// A fast, non-cryptographic hasher for id keys: FxHash-style mixing per word, then the
/// murmur3 finaliser, because hashbrown picks buckets by the low bits, which a bare
/// multiply leaves poorly mixed. The keys come from our own files, so hash flooding is not a
/// concern; SipHash cost a quarter of the run time on 480k throats.
#[derive(Clone, Copy, Default)]
pub(crate) struct IdHasher(u64);

impl IdHasher {
    #[inline]
    fn add(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0xf135_7aea_2e62_a9c5);
    }
}

impl Hasher for IdHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        // Id arrays arrive here as whole u32s; no slice copies (they are slow with debug checks).
        let mut words = bytes.chunks_exact(4);
        for w in &mut words {
            self.add(u64::from(u32::from_le_bytes([w[0], w[1], w[2], w[3]])));
        }
        for &b in words.remainder() {
            self.add(u64::from(b));
        }
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    #[inline]
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}

pub(crate) type IdMap<K, V> = HashMap<K, V, BuildHasherDefault<IdHasher>>;

/// A row key that can be shown in a report.
pub(crate) trait Key: Copy + Eq + Hash {
    fn describe(&self) -> String;
}

impl<const N: usize> Key for [u32; N] {
    fn describe(&self) -> String {
        let ids: Vec<String> = self.iter().map(u32::to_string).collect();
        format!("[{}]", ids.join(","))
    }
}

/// A WRC step.
impl Key for i64 {
    fn describe(&self) -> String {
        format!("step {self}")
    }
}

/// A (step, body) pair of `forces.csv`.
impl Key for (i64, u32) {
    fn describe(&self) -> String {
        format!("step {} body {}", self.0, self.1)
    }
}

/// A row with a key and the line it was read from.
pub(crate) trait Keyed {
    type Key: Key;
    fn key(&self) -> Self::Key;
    fn line(&self) -> u64;
}

/// The rows of one table, in file order, with an index from key to row.
pub(crate) struct Indexed<T: Keyed> {
    pub file: PathBuf,
    pub rows: Vec<T>,
    pub index: IdMap<T::Key, usize>,
}

impl<T: Keyed> Indexed<T> {
    /// Indexes `rows`; a key that appears twice is an error naming both lines.
    pub fn new(file: &Path, rows: Vec<T>) -> Result<Self, CompareError> {
        let mut index = IdMap::with_capacity_and_hasher(rows.len(), Default::default());
        for (i, row) in rows.iter().enumerate() {
            if let Some(first) = index.insert(row.key(), i) {
                return Err(CompareError::DuplicateKey {
                    file: file.to_path_buf(),
                    line: row.line(),
                    first_line: rows[first].line(),
                    key: row.key().describe(),
                });
            }
        }
        Ok(Indexed {
            file: file.to_path_buf(),
            rows,
            index,
        })
    }
}

/// Which rows of A and B have the same key.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct Matching {
    /// (row in A, row in B), in A's order.
    pub pairs: Vec<(usize, usize)>,
    /// Rows of A whose key B lacks, in A's order.
    pub only_a: Vec<usize>,
    /// Rows of B whose key A lacks, in B's order.
    pub only_b: Vec<usize>,
}

impl Matching {
    pub fn identical_sets(&self) -> bool {
        self.only_a.is_empty() && self.only_b.is_empty()
    }
}

pub(crate) fn match_rows<T: Keyed>(a: &Indexed<T>, b: &Indexed<T>) -> Matching {
    let mut seen_b = vec![false; b.rows.len()];
    let mut m = Matching {
        pairs: Vec::with_capacity(a.rows.len().min(b.rows.len())),
        ..Matching::default()
    };
    for (i, row) in a.rows.iter().enumerate() {
        match b.index.get(&row.key()) {
            Some(&j) => {
                seen_b[j] = true;
                m.pairs.push((i, j));
            }
            None => m.only_a.push(i),
        }
    }
    m.only_b = (0..b.rows.len()).filter(|&j| !seen_b[j]).collect();
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    struct R([u32; 2], u64);
    impl Keyed for R {
        type Key = [u32; 2];
        fn key(&self) -> [u32; 2] {
            self.0
        }
        fn line(&self) -> u64 {
            self.1
        }
    }

    fn table(keys: &[[u32; 2]]) -> Indexed<R> {
        let rows = keys
            .iter()
            .enumerate()
            .map(|(i, &k)| R(k, i as u64 + 2))
            .collect();
        Indexed::new(Path::new("t.csv"), rows).unwrap()
    }

    #[test]
    fn permuted_rows_match_completely() {
        let a = table(&[[0, 1], [1, 2], [2, 3]]);
        let b = table(&[[2, 3], [0, 1], [1, 2]]);
        let m = match_rows(&a, &b);
        assert_eq!(m.pairs, vec![(0, 1), (1, 2), (2, 0)]);
        assert!(m.identical_sets());
    }

    #[test]
    fn missing_and_extra_rows_are_reported_in_file_order() {
        let a = table(&[[0, 1], [5, 6], [1, 2], [7, 8]]);
        let b = table(&[[9, 10], [1, 2], [0, 1], [3, 4]]);
        let m = match_rows(&a, &b);
        assert_eq!(m.pairs, vec![(0, 2), (2, 1)]);
        assert_eq!(m.only_a, vec![1, 3]);
        assert_eq!(m.only_b, vec![0, 3]);
        assert!(!m.identical_sets());
    }

    #[test]
    fn duplicate_keys_name_both_lines() {
        let rows = vec![R([0, 1], 2), R([1, 2], 3), R([0, 1], 4)];
        let err = Indexed::new(Path::new("p.csv"), rows).err().unwrap();
        let text = err.to_string();
        assert!(
            text.contains("p.csv:4") && text.contains("line 2"),
            "{text}"
        );
        assert!(text.contains("[0,1]"), "{text}");
    }

    #[test]
    fn id_hasher_spreads_neighbouring_keys_over_the_low_bits() {
        use std::hash::BuildHasher;
        let build = BuildHasherDefault::<IdHasher>::default();
        let mut buckets = std::collections::HashSet::new();
        for i in 0..4096u32 {
            buckets.insert(build.hash_one([i, i + 1, i + 2]) & 0xfff);
        }
        // 4096 random values in 4096 buckets fill about 63 % of them.
        assert!(buckets.len() > 2300, "{} buckets", buckets.len());
        assert_ne!(build.hash_one([1u32, 2, 3]), build.hash_one([1u32, 3, 2]));
    }

    #[test]
    fn keys_describe_themselves() {
        assert_eq!([1u32, 2, 3, 4].describe(), "[1,2,3,4]");
        assert_eq!(7i64.describe(), "step 7");
        assert_eq!((3i64, 9u32).describe(), "step 3 body 9");
    }
}
