//! The comparisons every table shares: the key sets, a float quantity over matched rows (with
//! its median, p99, max and worst key) and an integer or label quantity (mismatch count and the
//! first mismatches).

use super::agreement::{Note, Row, Worst};
use super::format::number;
use super::matching::{Indexed, Key, Keyed, Matching};
use super::stats::{summarize, NonFinite};
use std::fmt::Display;

/// How many only-in-A / only-in-B keys and mismatches a note lists.
pub(crate) const LIST_FIRST: usize = 5;

/// A float quantity compared over matched rows.
pub(crate) struct Compared {
    pub row: Row,
    pub notes: Vec<Note>,
    /// The matched pair holding the maximum, when it is > 0.
    pub worst_pair: Option<(usize, usize)>,
}

fn counts(row: &mut Row, m: &Matching) {
    row.matched = m.pairs.len();
    row.only_a = m.only_a.len();
    row.only_b = m.only_b.len();
}

/// The key sets themselves: matched / only A / only B, and the first keys on one side only.
pub(crate) fn key_sets<T: Keyed>(
    quantity: &str,
    what: &str,
    a: &Indexed<T>,
    b: &Indexed<T>,
    m: &Matching,
) -> (Row, Vec<Note>) {
    let mut row = Row::new(quantity);
    counts(&mut row, m);
    let mut notes = Vec::new();
    let first = |side: &Indexed<T>, rows: &[usize]| -> Vec<String> {
        rows.iter()
            .take(LIST_FIRST)
            .map(|&i| side.rows[i].key().describe())
            .collect()
    };
    if let Some(&i) = m.only_a.first() {
        row.worst = Some(Worst {
            key: a.rows[i].key().describe(),
            a: "present".into(),
            b: "absent".into(),
        });
    } else if let Some(&j) = m.only_b.first() {
        row.worst = Some(Worst {
            key: b.rows[j].key().describe(),
            a: "absent".into(),
            b: "present".into(),
        });
    }
    for (side, rows, label) in [(a, &m.only_a, "A"), (b, &m.only_b, "B")] {
        if !rows.is_empty() {
            notes.push(Note::with_items(
                format!(
                    "{} {what} only in {label}{}:",
                    rows.len(),
                    if rows.len() > LIST_FIRST {
                        format!(" (first {LIST_FIRST})")
                    } else {
                        String::new()
                    }
                ),
                first(side, rows),
            ));
        }
    }
    (row, notes)
}

/// A quantity with a difference function on matched row pairs; `show_a` and `show_b` render
/// the compared value of a row of A and of B.
pub(crate) fn compare_pairs<T: Keyed>(
    quantity: &str,
    a: &Indexed<T>,
    b: &Indexed<T>,
    m: &Matching,
    diff: impl Fn(&T, &T) -> (f64, NonFinite),
    show_a: impl Fn(&T) -> String,
    show_b: impl Fn(&T) -> String,
) -> Compared {
    let mut row = Row::new(quantity);
    counts(&mut row, m);
    let mut diffs = Vec::with_capacity(m.pairs.len());
    let (mut same, mut differs) = (0usize, 0usize);
    let mut first_differs = None;
    for &(i, j) in &m.pairs {
        let (d, nf) = diff(&a.rows[i], &b.rows[j]);
        match nf {
            NonFinite::No => {}
            NonFinite::Same => same += 1,
            NonFinite::Differs => {
                differs += 1;
                first_differs.get_or_insert((i, j));
            }
        }
        diffs.push(d);
    }
    let summary = summarize(&diffs);
    let mut worst_pair = None;
    if let Some(s) = &summary {
        row.differ = Some(s.nonzero);
        row.median = Some(s.median);
        row.p99 = Some(s.p99);
        row.max = Some(s.max);
        // Where every difference is 0 there is no worst entry to show.
        if s.max > 0.0 {
            let (i, j) = m.pairs[s.argmax];
            worst_pair = Some((i, j));
            row.worst = Some(Worst {
                key: a.rows[i].key().describe(),
                a: show_a(&a.rows[i]),
                b: show_b(&b.rows[j]),
            });
        }
    }
    let mut notes = Vec::new();
    if same > 0 {
        notes.push(Note::new(format!(
            "{quantity}: {same} matched entries are NaN or infinite on both sides alike \
             (counted as equal)"
        )));
    }
    if let Some((i, j)) = first_differs {
        notes.push(Note::new(format!(
            "{quantity}: {differs} matched entries are NaN or infinite on one side only (or \
             opposite infinities), counted as infinitely different; first: {} (A {}, B {})",
            a.rows[i].key().describe(),
            show_a(&a.rows[i]),
            show_b(&b.rows[j])
        )));
    }
    Compared {
        row,
        notes,
        worst_pair,
    }
}

/// A float column compared with `diff` (relative or absolute).
pub(crate) fn float_column<T: Keyed>(
    quantity: &str,
    a: &Indexed<T>,
    b: &Indexed<T>,
    m: &Matching,
    diff: fn(f64, f64) -> (f64, NonFinite),
    get: impl Fn(&T) -> f64,
) -> Compared {
    compare_pairs(
        quantity,
        a,
        b,
        m,
        |x, y| diff(get(x), get(y)),
        |x| number(get(x)),
        |y| number(get(y)),
    )
}

/// An integer or label column: how many matched rows differ, the first of them.
pub(crate) fn exact_column<T: Keyed, V: PartialEq + Display>(
    quantity: &str,
    what: &str,
    a: &Indexed<T>,
    b: &Indexed<T>,
    m: &Matching,
    get: impl Fn(&T) -> V,
) -> (Row, Vec<Note>) {
    let mut row = Row::new(quantity);
    counts(&mut row, m);
    let mut differ = 0;
    let mut first = Vec::new();
    for &(i, j) in &m.pairs {
        let (va, vb) = (get(&a.rows[i]), get(&b.rows[j]));
        if va != vb {
            differ += 1;
            if first.len() < LIST_FIRST {
                first.push((i, va.to_string(), vb.to_string()));
            }
        }
    }
    row.differ = Some(differ);
    let mut notes = Vec::new();
    if let Some((i, va, vb)) = first.first() {
        row.worst = Some(Worst {
            key: a.rows[*i].key().describe(),
            a: va.clone(),
            b: vb.clone(),
        });
        notes.push(Note::with_items(
            format!(
                "{quantity}: {differ} of {} matched {what} differ{}:",
                m.pairs.len(),
                if differ > LIST_FIRST {
                    format!(" (first {LIST_FIRST})")
                } else {
                    String::new()
                }
            ),
            first
                .iter()
                .map(|(i, va, vb)| format!("{}: A {va}, B {vb}", a.rows[*i].key().describe()))
                .collect(),
        ));
    }
    (row, notes)
}

#[cfg(test)]
mod tests {
    use super::super::matching::match_rows;
    use super::super::stats::relative_difference;
    use super::*;
    use std::path::Path;

    struct R(u32, f64, i64);
    impl Keyed for R {
        type Key = [u32; 1];
        fn key(&self) -> [u32; 1] {
            [self.0]
        }
        fn line(&self) -> u64 {
            0
        }
    }

    fn table(rows: Vec<R>) -> Indexed<R> {
        Indexed::new(Path::new("t.csv"), rows).unwrap()
    }

    #[test]
    fn float_column_finds_the_worst_key_and_flags_non_finite_values() {
        let a = table(vec![
            R(0, 1.0, 0),
            R(1, 2.0, 0),
            R(2, f64::NAN, 0),
            R(3, 4.0, 0),
        ]);
        let b = table(vec![
            R(3, 4.0, 0),
            R(2, f64::NAN, 0),
            R(1, 1.0, 0),
            R(0, 1.0, 0),
        ]);
        let m = match_rows(&a, &b);
        let c = float_column("x", &a, &b, &m, relative_difference, |r| r.1);
        assert_eq!(c.row.max, Some(0.5));
        assert_eq!(c.row.differ, Some(1));
        let w = c.row.worst.unwrap();
        assert_eq!(
            (w.key.as_str(), w.a.as_str(), w.b.as_str()),
            ("[1]", "2", "1")
        );
        assert_eq!(c.notes.len(), 1);
        assert!(c.notes[0].text.contains("both sides alike"));

        let b = table(vec![R(0, 1.0, 0), R(1, 2.0, 0), R(2, 3.0, 0), R(3, 4.0, 0)]);
        let m = match_rows(&a, &b);
        let c = float_column("x", &a, &b, &m, relative_difference, |r| r.1);
        assert_eq!(c.row.max, Some(f64::INFINITY));
        assert_eq!(c.row.worst.unwrap().key, "[2]");
        assert!(c.notes[0].text.contains("one side only"));
    }

    #[test]
    fn exact_column_counts_mismatches_and_key_sets_list_extras() {
        let a = table(vec![R(0, 0.0, 1), R(1, 0.0, 2), R(2, 0.0, 3), R(9, 0.0, 0)]);
        let b = table(vec![R(0, 0.0, 1), R(1, 0.0, 5), R(2, 0.0, 6), R(7, 0.0, 0)]);
        let m = match_rows(&a, &b);
        let (row, notes) = exact_column("n", "rows", &a, &b, &m, |r| r.2);
        assert_eq!((row.matched, row.differ), (3, Some(2)));
        assert_eq!(row.worst.unwrap().key, "[1]");
        assert_eq!(notes[0].items, vec!["[1]: A 2, B 5", "[2]: A 3, B 6"]);
        let (row, notes) = key_sets("set", "rows", &a, &b, &m);
        assert_eq!((row.only_a, row.only_b), (1, 1));
        assert_eq!(notes[0].items, vec!["[9]"]);
        assert_eq!(notes[1].items, vec!["[7]"]);
    }
}
