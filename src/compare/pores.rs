//! `pores.csv`: reading, and the comparison of pores matched by their sorted vertex ids
//! (volume, void volume, body radius, wall count, reservoir class, and — informational — the CGAL
//! storage order and cell id when both sides give them).

use super::agreement::{Gate, Note, Section};
use super::error::CompareError;
use super::matching::{match_rows, Indexed, Keyed};
use super::quantity::{exact_column, float_column, key_sets};
use super::stats::relative_difference;
use super::table::{columns, CsvTable};
use super::tolerances::Tolerances;
use crate::output::contract;
use std::fmt;
use std::path::Path;

pub(crate) const FILE: &str = contract::PORES;

/// The reservoir class of a pore.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Reservoir {
    None,
    Wetting,
    NonWetting,
}

impl fmt::Display for Reservoir {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Reservoir::None => "none",
            Reservoir::Wetting => "W",
            Reservoir::NonWetting => "NW",
        })
    }
}

/// Four vertex ids in a given order, shown space-separated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct VertexOrder(pub [u32; 4]);

impl fmt::Display for VertexOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c, d] = self.0;
        write!(f, "{a} {b} {c} {d}")
    }
}

/// One row of `pores.csv`.
#[derive(Clone, Debug)]
pub(crate) struct Pore {
    pub key: [u32; 4],
    pub line: u64,
    pub n_walls: i64,
    pub volume: f64,
    pub void_volume: f64,
    pub body_radius: f64,
    pub reservoir: Reservoir,
    pub cell_id: Option<i64>,
    pub cgal_vertices: Option<VertexOrder>,
}

impl Keyed for Pore {
    type Key = [u32; 4];
    fn key(&self) -> [u32; 4] {
        self.key
    }
    fn line(&self) -> u64 {
        self.line
    }
}

/// One side's `pores.csv`.
pub(crate) struct PoreTable {
    pub pores: Indexed<Pore>,
    pub has_cell_id: bool,
    pub has_cgal_vertices: bool,
    /// Rows whose v0..v3 were not in ascending order (sorted before matching).
    pub unsorted: usize,
}

pub(crate) fn read(path: &Path) -> Result<PoreTable, CompareError> {
    let mut t = CsvTable::open(path)?;
    let ids = columns(&t, contract::PORE_KEY)?;
    let c = contract::PORES_COLUMNS;
    let [n_walls, volume, void_volume, body_radius, reservoir] =
        columns(&t, [c[4], c[5], c[6], c[7], c[8]])?;
    let cell_id = t.optional(c[9]);
    let cgal = t.optional(c[10]);
    let mut rows = Vec::new();
    let mut unsorted = 0;
    t.for_each_row(|row| {
        let (key, sorted) = row.sorted_key(&ids)?;
        unsorted += usize::from(!sorted);
        let res = match row.text(&reservoir) {
            "none" => Reservoir::None,
            "W" => Reservoir::Wetting,
            "NW" => Reservoir::NonWetting,
            other => return Err(row.error(&reservoir, other, "none, W or NW")),
        };
        let cell = match &cell_id {
            Some(c) if !row.text(c).is_empty() => Some(row.int(c)?),
            _ => None,
        };
        let order = match &cgal {
            Some(c) if !row.text(c).is_empty() => {
                let text = row.text(c);
                let bad = || row.error(c, text, "4 space-separated ids, a permutation of v0..v3");
                let parsed: Vec<u32> = text
                    .split_whitespace()
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad())?;
                let order: [u32; 4] = parsed.try_into().map_err(|_| bad())?;
                let mut sorted = order;
                sorted.sort_unstable();
                if sorted != key {
                    return Err(bad());
                }
                Some(VertexOrder(order))
            }
            _ => None,
        };
        rows.push(Pore {
            key,
            line: row.line(),
            n_walls: row.int_at_least(&n_walls, 0)?,
            volume: row.f64(&volume)?,
            void_volume: row.f64(&void_volume)?,
            body_radius: row.f64(&body_radius)?,
            reservoir: res,
            cell_id: cell,
            cgal_vertices: order,
        });
        Ok(())
    })?;
    Ok(PoreTable {
        pores: Indexed::new(t.path(), rows)?,
        has_cell_id: cell_id.is_some(),
        has_cgal_vertices: cgal.is_some(),
        unsorted,
    })
}

pub(crate) fn compare(a: &PoreTable, b: &PoreTable, tol: Option<&Tolerances>) -> Section {
    let (pa, pb) = (&a.pores, &b.pores);
    let m = match_rows(pa, pb);
    let mut s = Section::new(FILE);
    let identical = tol.is_some_and(Tolerances::pores_identical);
    let limits = tol.map(Tolerances::pores).unwrap_or_default();
    let nonempty = !m.pairs.is_empty();

    let (mut row, notes) = key_sets("pore set", "pores", pa, pb, &m);
    if identical {
        row.gate =
            Some(Gate::require("identical", m.identical_sets()).and(nonempty, "nothing matched"));
    }
    s.rows.push(row);
    s.notes.extend(notes);

    type Get = fn(&Pore) -> f64;
    let floats: [(&str, Get, Option<f64>); 3] = [
        ("volume", |p| p.volume, limits.volume),
        ("void_volume", |p| p.void_volume, limits.void_volume),
        ("body_radius", |p| p.body_radius, limits.body_radius),
    ];
    for (name, get, limit) in floats {
        let mut c = float_column(name, pa, pb, &m, relative_difference, get);
        if let Some(limit) = limit {
            c.row.gate = Some(Gate::at_most(c.row.max, limit));
        }
        s.rows.push(c.row);
        s.notes.extend(c.notes);
    }

    let exact_gate = |differ: Option<usize>| {
        Gate::require("identical (pores_identical)", differ == Some(0))
            .and(nonempty, "nothing matched")
    };
    let (mut row, notes) = exact_column("n_walls", "pores", pa, pb, &m, |p| p.n_walls);
    if identical {
        row.gate = Some(exact_gate(row.differ));
    }
    s.rows.push(row);
    s.notes.extend(notes);
    let (mut row, notes) = exact_column("reservoir", "pores", pa, pb, &m, |p| p.reservoir);
    if identical {
        row.gate = Some(exact_gate(row.differ));
    }
    s.rows.push(row);
    s.notes.extend(notes);

    if a.has_cgal_vertices && b.has_cgal_vertices {
        let both = super::matching::Matching {
            pairs: m
                .pairs
                .iter()
                .copied()
                .filter(|&(i, j)| {
                    pa.rows[i].cgal_vertices.is_some() && pb.rows[j].cgal_vertices.is_some()
                })
                .collect(),
            ..Default::default()
        };
        let (row, notes) = exact_column("cgal_vertices order", "pores", pa, pb, &both, |p| {
            p.cgal_vertices.unwrap_or(VertexOrder([0; 4]))
        });
        s.notes.push(Note::new(format!(
            "CGAL storage order (informational): {} of {} matched pores with cgal_vertices on \
             both sides have the same vertex order",
            row.matched - row.differ.unwrap_or(0),
            row.matched
        )));
        s.rows.push(row);
        s.notes.extend(notes);
    }
    if a.has_cell_id && b.has_cell_id {
        let both = super::matching::Matching {
            pairs: m
                .pairs
                .iter()
                .copied()
                .filter(|&(i, j)| pa.rows[i].cell_id.is_some() && pb.rows[j].cell_id.is_some())
                .collect(),
            ..Default::default()
        };
        let (row, notes) = exact_column("cell_id", "pores", pa, pb, &both, |p| {
            p.cell_id.unwrap_or(-1)
        });
        s.notes.push(Note::new(format!(
            "cell ids (informational): {} of {} matched pores with cell_id on both sides have \
             the same cell id",
            row.matched - row.differ.unwrap_or(0),
            row.matched
        )));
        s.rows.push(row);
        s.notes.extend(notes);
    }
    for (side, t) in [("A", a), ("B", b)] {
        if t.unsorted > 0 {
            s.notes.push(Note::new(format!(
                "{} rows of {side}'s {FILE} list v0..v3 out of ascending order (the contract \
                 asks for sorted ids; they were sorted before matching)",
                t.unsorted
            )));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(dir: &Path, name: &str, text: &str) -> Result<PoreTable, CompareError> {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        read(&path)
    }

    const HEADER: &str = "v0,v1,v2,v3,n_walls,volume,void_volume,body_radius,reservoir";

    #[test]
    fn reads_optional_columns_and_checks_cgal_order() {
        let dir = tempfile::tempdir().unwrap();
        let t = table(
            dir.path(),
            "a.csv",
            &format!("{HEADER},cell_id,cgal_vertices\n0,1,2,3,0,1.5,0.5,0.2,none,7,3 1 2 0\n"),
        )
        .unwrap();
        let p = &t.pores.rows[0];
        assert_eq!(p.cell_id, Some(7));
        assert_eq!(p.cgal_vertices, Some(VertexOrder([3, 1, 2, 0])));
        let err = table(
            dir.path(),
            "b.csv",
            &format!("{HEADER},cgal_vertices\n0,1,2,3,0,1.5,0.5,0.2,none,3 1 2 9\n"),
        )
        .err()
        .unwrap()
        .to_string();
        assert!(err.contains("b.csv:2") && err.contains("3 1 2 9"), "{err}");
        let err = table(
            dir.path(),
            "c.csv",
            &format!("{HEADER}\n0,1,2,3,0,1.5,0.5,0.2,wet\n"),
        )
        .err()
        .unwrap()
        .to_string();
        assert!(err.contains("c.csv:2") && err.contains("\"wet\""), "{err}");
    }

    #[test]
    fn compares_matched_pores_and_gates_the_set() {
        let dir = tempfile::tempdir().unwrap();
        let a = table(
            dir.path(),
            "a.csv",
            &format!(
                "{HEADER},cgal_vertices\n0,1,2,3,0,1,0.5,0.2,none,0 1 2 3\n1,2,3,4,1,2,1,0.3,W,1 2 3 4\n"
            ),
        )
        .unwrap();
        let b = table(
            dir.path(),
            "b.csv",
            &format!(
                "{HEADER},cgal_vertices\n4,3,2,1,1,2,1,0.3,NW,2 1 3 4\n0,1,2,3,0,1.5,0.5,0.2,none,0 1 2 3\n2,3,4,5,0,1,1,1,none,2 3 4 5\n"
            ),
        )
        .unwrap();
        assert_eq!(b.unsorted, 1);
        let tol = Tolerances::from_toml(
            "[network]\npores_identical = true\n[network.pores]\nvolume = 0.5\nvoid_volume = 0\n",
            Path::new("t.toml"),
        )
        .unwrap();
        let s = compare(&a, &b, Some(&tol));
        let set = s.row("pore set").unwrap();
        assert_eq!((set.matched, set.only_a, set.only_b), (2, 0, 1));
        assert!(set.failed());
        let vol = s.row("volume").unwrap();
        assert_eq!(vol.max, Some(1.0 / 3.0));
        assert_eq!(vol.worst.as_ref().unwrap().key, "[0,1,2,3]");
        assert!(!vol.failed());
        assert!(!s.row("void_volume").unwrap().failed());
        assert!(s.row("body_radius").unwrap().gate.is_none());
        let res = s.row("reservoir").unwrap();
        assert_eq!(res.differ, Some(1));
        assert!(res.failed());
        assert_eq!(s.row("cgal_vertices order").unwrap().differ, Some(1));
        assert!(s.row("cgal_vertices order").unwrap().gate.is_none());
        assert!(s.row("cell_id").is_none());
    }
}
