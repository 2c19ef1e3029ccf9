//! `throats.csv`: reading, and the comparison of throats matched by their sorted facet ids
//! (entry radius, and the method family: the part of `method` before the first `-`, because the
//! Yade side writes `msp` where the Rust side can say `msp-bisect` or `msp-gap`).

use super::agreement::{Gate, Note, Section};
use super::error::CompareError;
use super::matching::{match_rows, Indexed, Keyed, Matching};
use super::quantity::{exact_column, float_column, key_sets};
use super::stats::relative_difference;
use super::table::{columns, CsvTable};
use super::tolerances::Tolerances;
use crate::output::contract;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

pub(crate) const FILE: &str = contract::THROATS;

/// One row of `throats.csv`.
#[derive(Clone, Debug)]
pub(crate) struct Throat {
    pub key: [u32; 3],
    pub line: u64,
    pub entry_radius: f64,
    /// Interned per table: a few distinct values over many rows.
    pub method: Arc<str>,
    pub family: Arc<str>,
}

impl Keyed for Throat {
    type Key = [u32; 3];
    fn key(&self) -> [u32; 3] {
        self.key
    }
    fn line(&self) -> u64 {
        self.line
    }
}

/// One side's `throats.csv`.
pub(crate) struct ThroatTable {
    pub throats: Indexed<Throat>,
    /// Rows whose a, b, c were not in ascending order (sorted before matching).
    pub unsorted: usize,
}

/// The method family: `msp-bisect` → `msp`, `inscribed` → `inscribed`.
pub(crate) fn family(method: &str) -> &str {
    method.split('-').next().unwrap_or(method)
}

pub(crate) fn read(path: &Path) -> Result<ThroatTable, CompareError> {
    let mut t = CsvTable::open(path)?;
    let ids = columns(&t, contract::THROAT_KEY)?;
    let c = contract::THROATS_COLUMNS;
    let [entry_radius, method] = columns(&t, [c[3], c[4]])?;
    let mut interned: HashMap<String, (Arc<str>, Arc<str>)> = HashMap::new();
    let mut rows = Vec::new();
    let mut unsorted = 0;
    t.for_each_row(|row| {
        let (key, sorted) = row.sorted_key(&ids)?;
        unsorted += usize::from(!sorted);
        let text = row.text(&method);
        if text.is_empty() {
            return Err(row.error(&method, text, "a method name"));
        }
        let (m, f) = match interned.get(text) {
            Some(pair) => pair.clone(),
            None => {
                let pair: (Arc<str>, Arc<str>) = (text.into(), family(text).into());
                interned.insert(text.to_owned(), pair.clone());
                pair
            }
        };
        rows.push(Throat {
            key,
            line: row.line(),
            entry_radius: row.f64(&entry_radius)?,
            method: m,
            family: f,
        });
        Ok(())
    })?;
    Ok(ThroatTable {
        throats: Indexed::new(t.path(), rows)?,
        unsorted,
    })
}

/// "msp-bisect 120, inscribed 30" in descending count, then name.
fn census<'a>(values: impl Iterator<Item = &'a str>) -> String {
    let mut counts: HashMap<&str, usize> = HashMap::new();
    for v in values {
        *counts.entry(v).or_default() += 1;
    }
    let mut list: Vec<(&str, usize)> = counts.into_iter().collect();
    list.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(y.0)));
    list.iter()
        .map(|(name, n)| format!("{name} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn compare(a: &ThroatTable, b: &ThroatTable, tol: Option<&Tolerances>) -> Section {
    let (ta, tb) = (&a.throats, &b.throats);
    let m = match_rows(ta, tb);
    let mut s = Section::new(FILE);

    let (mut row, notes) = key_sets("throat set", "throats", ta, tb, &m);
    if tol.is_some_and(Tolerances::throats_identical) {
        row.gate = Some(
            Gate::require("identical", m.identical_sets())
                .and(!m.pairs.is_empty(), "nothing matched"),
        );
    }
    s.rows.push(row);
    s.notes.extend(notes);

    let mut c = float_column("entry_radius", ta, tb, &m, relative_difference, |t| {
        t.entry_radius
    });
    if let Some(limit) = tol.and_then(|t| t.throats().entry_radius) {
        c.row.gate = Some(Gate::at_most(c.row.max, limit));
    }
    s.rows.push(c.row);
    s.notes.extend(c.notes);

    // The same statistics on the throats with and without a wall vertex (informational): the
    // profiles treat them differently. Walls are the six largest vertex ids (every wall is a
    // vertex of some throat).
    if let Some(max_id) = ta.rows.iter().map(|t| t.key[2]).max() {
        let is_wall_throat = |t: &Throat| t.key[2] + 6 > max_id;
        for (label, wall) in [("interior throats", false), ("wall throats", true)] {
            let subset = Matching {
                pairs: m
                    .pairs
                    .iter()
                    .copied()
                    .filter(|&(i, _)| is_wall_throat(&ta.rows[i]) == wall)
                    .collect(),
                only_a: Vec::new(),
                only_b: Vec::new(),
            };
            if subset.pairs.is_empty() {
                continue;
            }
            let quantity = format!("entry_radius, {label}");
            let c = float_column(&quantity, ta, tb, &subset, relative_difference, |t| {
                t.entry_radius
            });
            s.rows.push(c.row);
        }
    }

    let (row, notes) = exact_column("method family", "throats", ta, tb, &m, |t| t.family.clone());
    let differ = row.differ.unwrap_or(0);
    s.rows.push(row);
    s.notes.extend(notes);
    if differ > 0 {
        let pairs = census(
            m.pairs
                .iter()
                .map(|&(i, j)| (&ta.rows[i].family, &tb.rows[j].family))
                .filter(|(x, y)| x != y)
                .map(|(x, y)| format!("{x} → {y}"))
                .collect::<Vec<_>>()
                .iter()
                .map(String::as_str),
        );
        s.notes.push(Note::new(format!(
            "method family changes among matched throats (A → B): {pairs}"
        )));
    }
    s.notes.push(Note::with_items(
        "methods:",
        vec![
            format!("A: {}", census(ta.rows.iter().map(|t| &*t.method))),
            format!("B: {}", census(tb.rows.iter().map(|t| &*t.method))),
        ],
    ));
    for (side, t) in [("A", a), ("B", b)] {
        if t.unsorted > 0 {
            s.notes.push(Note::new(format!(
                "{} rows of {side}'s {FILE} list a, b, c out of ascending order (sorted before \
                 matching)",
                t.unsorted
            )));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn family_is_the_part_before_the_first_dash() {
        assert_eq!(family("msp-bisect"), "msp");
        assert_eq!(family("msp-plane-x"), "msp");
        assert_eq!(family("msp"), "msp");
        assert_eq!(family("inscribed"), "inscribed");
    }

    #[test]
    fn compares_entry_radius_and_families() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, text).unwrap();
            read(&p).unwrap()
        };
        let a = write(
            "a.csv",
            "a,b,c,entry_radius,method,msp_residual\n0,1,2,0.1,msp-bisect,1e-9\n1,2,3,0.2,msp-gap,0\n2,3,9,0.25,inscribed,0\n",
        );
        let b = write(
            "b.csv",
            "a,b,c,entry_radius,method\n2,1,3,0.2,msp\n0,1,2,0.1,msp\n2,3,9,0.5,msp\n",
        );
        assert_eq!(b.unsorted, 1);
        let tol =
            Tolerances::from_toml("[network.throats]\nentry_radius = 1e-12\n", Path::new("t"))
                .unwrap();
        let s = compare(&a, &b, Some(&tol));
        assert!(s.row("throat set").unwrap().gate.is_none());
        let r = s.row("entry_radius").unwrap();
        assert_eq!(r.max, Some(0.5));
        assert_eq!(r.worst.as_ref().unwrap().key, "[2,3,9]");
        assert!(r.failed());
        let f = s.row("method family").unwrap();
        assert_eq!(f.differ, Some(1));
        assert!(f.gate.is_none());
        assert!(s.notes.iter().any(|n| n.text.contains("inscribed → msp 1")));
    }
}
