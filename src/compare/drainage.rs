//! The drainage tables: `wrc.csv` (the water-retention curve, matched by step, after checking
//! that both sides ran the same pc schedule) and `pore_states.csv` (per-pore drained and trapped
//! steps, matched by sorted vertex ids).

use super::agreement::{Gate, Note, Row, Section, Worst};
use super::error::CompareError;
use super::format::{number, percent};
use super::matching::{match_rows, Indexed, Key, Keyed};
use super::quantity::{compare_pairs, exact_column, float_column, key_sets};
use super::stats::{absolute_difference, relative_difference};
use super::table::{columns, CsvTable};
use super::tolerances::Tolerances;
use crate::output::contract;
use std::path::Path;

pub(crate) const WRC_FILE: &str = contract::WRC;
pub(crate) const STATES_FILE: &str = contract::PORE_STATES;

/// Two pc values of the same step are the same schedule when they agree to this relative
/// difference.
pub(crate) const SCHEDULE_REL: f64 = 1e-12;

/// How many pore-state mismatches the report lists.
pub(crate) const STATES_LIST_FIRST: usize = 20;

const WRC_FIXED: [&str; 6] = contract::WRC_COLUMNS;
pub(crate) const STRAIN_COLUMN: &str = contract::STRAIN_YY;

/// One row of `wrc.csv`.
#[derive(Clone, Debug)]
pub(crate) struct WrcRow {
    pub step: i64,
    pub line: u64,
    pub pc: f64,
    pub pc_norm: f64,
    pub sw: f64,
    pub n_drained: i64,
    pub n_trapped: i64,
    pub strain_yy: Option<f64>,
    /// Values of [`WrcTable::extra_names`], NaN where a column is not numeric.
    pub extras: Vec<f64>,
}

impl Keyed for WrcRow {
    type Key = i64;
    fn key(&self) -> i64 {
        self.step
    }
    fn line(&self) -> u64 {
        self.line
    }
}

/// One side's `wrc.csv`.
pub(crate) struct WrcTable {
    pub rows: Indexed<WrcRow>,
    pub has_strain: bool,
    /// Extra columns beyond the contract's (e.g. `sw_with_walls`, `stress_yy`).
    pub extra_names: Vec<String>,
    /// Extra columns with a value that is not a number (not compared).
    pub non_numeric: Vec<String>,
}

pub(crate) fn read_wrc(path: &Path) -> Result<WrcTable, CompareError> {
    let mut t = CsvTable::open(path)?;
    let [step, pc, pc_norm, sw, n_drained, n_trapped] = columns(&t, WRC_FIXED)?;
    let strain = t.optional(STRAIN_COLUMN);
    let extra_names: Vec<String> = t
        .header()
        .iter()
        .filter(|h| !WRC_FIXED.contains(&h.as_str()) && h.as_str() != STRAIN_COLUMN)
        .cloned()
        .collect();
    let extra_cols: Vec<_> = extra_names
        .iter()
        .map(|n| t.optional(n).expect("from the header"))
        .collect();
    let mut numeric = vec![true; extra_names.len()];
    let mut rows = Vec::new();
    t.for_each_row(|row| {
        let extras = extra_cols
            .iter()
            .zip(numeric.iter_mut())
            .map(|(c, ok)| {
                row.text(c).parse::<f64>().unwrap_or_else(|_| {
                    *ok = false;
                    f64::NAN
                })
            })
            .collect();
        rows.push(WrcRow {
            step: row.int_at_least(&step, 0)?,
            line: row.line(),
            pc: row.finite_f64(&pc)?,
            pc_norm: row.f64(&pc_norm)?,
            sw: row.f64(&sw)?,
            n_drained: row.int_at_least(&n_drained, 0)?,
            n_trapped: row.int_at_least(&n_trapped, 0)?,
            strain_yy: strain.as_ref().map(|c| row.f64(c)).transpose()?,
            extras,
        });
        Ok(())
    })?;
    let non_numeric = extra_names
        .iter()
        .zip(&numeric)
        .filter(|(_, ok)| !**ok)
        .map(|(n, _)| n.clone())
        .collect();
    Ok(WrcTable {
        rows: Indexed::new(t.path(), rows)?,
        has_strain: strain.is_some(),
        extra_names,
        non_numeric,
    })
}

/// Fails when a step present on both sides has different pc values.
pub(crate) fn check_schedules(a: &WrcTable, b: &WrcTable) -> Result<(), CompareError> {
    let m = match_rows(&a.rows, &b.rows);
    let mut pairs = m.pairs;
    pairs.sort_by_key(|&(i, _)| a.rows.rows[i].step);
    for (i, j) in pairs {
        let (ra, rb) = (&a.rows.rows[i], &b.rows.rows[j]);
        let (rel, _) = relative_difference(ra.pc, rb.pc);
        if rel > SCHEDULE_REL {
            return Err(CompareError::ScheduleMismatch {
                step: ra.step,
                pc_a: ra.pc,
                pc_b: rb.pc,
                rel,
                file_a: a.rows.file.clone(),
                file_b: b.rows.file.clone(),
            });
        }
    }
    Ok(())
}

/// `b`'s curve read at `a`'s steps, for schedules that differ: at each pc of `a`, `b`'s values
/// interpolated linearly in pc between its two steps around it (its own values where a step
/// has that pc; the counts of drained and trapped pores those of its last step at or below);
/// from the saturated start (sw 1, strain 0) before `b`'s first step; `b`'s last values past
/// its last step. Rows take `a`'s step, pc and pc_norm.
pub(crate) fn resample(b: &WrcTable, onto: &WrcTable) -> Result<WrcTable, CompareError> {
    let mut own: Vec<&WrcRow> = b.rows.rows.iter().collect();
    own.sort_by_key(|r| r.step);
    let mut at: Vec<&WrcRow> = onto.rows.rows.iter().collect();
    at.sort_by_key(|r| r.step);
    let start = |a: &WrcRow| WrcRow {
        step: a.step,
        line: 0,
        pc: 0.0,
        pc_norm: 0.0,
        sw: 1.0,
        n_drained: 0,
        n_trapped: 0,
        strain_yy: b.has_strain.then_some(0.0),
        extras: vec![f64::NAN; b.extra_names.len()],
    };
    let lerp = |x: f64, y: f64, t: f64| x + t * (y - x);
    let rows = at
        .iter()
        .map(|a| {
            let reached = own.partition_point(|r| r.pc <= a.pc * (1.0 + SCHEDULE_REL));
            let lo = match reached.checked_sub(1) {
                Some(k) => own[k].clone(),
                None => start(a),
            };
            let exact = reached > 0 && relative_difference(lo.pc, a.pc).0 <= SCHEDULE_REL;
            let mut row = match own.get(reached) {
                Some(hi) if !exact && hi.pc > lo.pc => {
                    let t = (a.pc - lo.pc) / (hi.pc - lo.pc);
                    WrcRow {
                        sw: lerp(lo.sw, hi.sw, t),
                        strain_yy: lo.strain_yy.zip(hi.strain_yy).map(|(x, y)| lerp(x, y, t)),
                        extras: lo
                            .extras
                            .iter()
                            .zip(&hi.extras)
                            .map(|(x, y)| lerp(*x, *y, t))
                            .collect(),
                        ..lo
                    }
                }
                _ => lo,
            };
            (row.step, row.pc, row.pc_norm) = (a.step, a.pc, a.pc_norm);
            row
        })
        .collect();
    Ok(WrcTable {
        rows: Indexed::new(&b.rows.file, rows)?,
        has_strain: b.has_strain,
        extra_names: b.extra_names.clone(),
        non_numeric: b.non_numeric.clone(),
    })
}

/// `states` (of the schedule of `own`) with every step moved to the first step of `onto` whose
/// pc reaches the pc of that step (−1 when none does): the step at which `onto`'s schedule
/// sees the change.
pub(crate) fn translate_states(states: &mut Indexed<PoreState>, own: &WrcTable, onto: &WrcTable) {
    let mut target: Vec<(i64, f64)> = onto.rows.rows.iter().map(|r| (r.step, r.pc)).collect();
    target.sort_by_key(|t| t.0);
    let pc_of = |step: i64| own.rows.index.get(&step).map(|&i| own.rows.rows[i].pc);
    let moved = |step: i64| -> i64 {
        if step < 0 {
            return step;
        }
        let Some(pc) = pc_of(step) else {
            return -1;
        };
        let k = target.partition_point(|t| t.1 < pc * (1.0 - SCHEDULE_REL));
        target.get(k).map_or(-1, |t| t.0)
    };
    for p in &mut states.rows {
        p.drained_step = moved(p.drained_step);
        p.trapped_step = moved(p.trapped_step);
    }
}

/// The WRC comparison; the schedules must have been checked with [`check_schedules`] (or `b`
/// resampled onto `a`'s with [`resample`]).
pub(crate) fn compare_wrc(a: &WrcTable, b: &WrcTable, tol: Option<&Tolerances>) -> Section {
    let (ta, tb) = (&a.rows, &b.rows);
    let m = match_rows(ta, tb);
    let mut s = Section::new(WRC_FILE);
    let (row, notes) = key_sets("steps", "steps", ta, tb, &m);
    s.rows.push(row);
    s.notes.extend(notes);

    let mut c = float_column("sw", ta, tb, &m, absolute_difference, |r| r.sw);
    if let Some((i, j)) = c.worst_pair {
        let (ra, rb) = (&ta.rows[i], &tb.rows[j]);
        if let Some(w) = c.row.worst.as_mut() {
            w.key = format!("{}, pc {}", ra.step.describe(), number(ra.pc));
        }
        s.notes.push(Note::new(format!(
            "largest |Δsw| = {} at step {}: pc A = {}, pc B = {} (sw A = {}, B = {})",
            number(c.row.max.unwrap_or(f64::NAN)),
            ra.step,
            number(ra.pc),
            number(rb.pc),
            number(ra.sw),
            number(rb.sw)
        )));
    }
    if let Some(limit) = tol.and_then(|t| t.drainage().sw_abs) {
        c.row.gate =
            Some(Gate::at_most(c.row.max, limit).and(m.identical_sets(), "the step sets differ"));
    }
    s.rows.push(c.row);
    s.notes.extend(c.notes);

    // The residual saturation: the last step both sides have.
    let last = m.pairs.iter().max_by_key(|&&(i, _)| ta.rows[i].step);
    let mut row = Row::new("final sw");
    if let Some(&(i, j)) = last {
        let (ra, rb) = (&ta.rows[i], &tb.rows[j]);
        row.matched = 1;
        row.max = Some(absolute_difference(ra.sw, rb.sw).0);
        row.worst = Some(Worst {
            key: format!("step {}", ra.step),
            a: number(ra.sw),
            b: number(rb.sw),
        });
    }
    s.rows.push(row);

    let c = float_column("pc_norm", ta, tb, &m, relative_difference, |r| r.pc_norm);
    s.rows.push(c.row);
    s.notes.extend(c.notes);
    for (name, get) in [
        (
            "n_drained",
            (|r: &WrcRow| r.n_drained) as fn(&WrcRow) -> i64,
        ),
        ("n_trapped", |r| r.n_trapped),
    ] {
        let (row, notes) = exact_column(name, "steps", ta, tb, &m, get);
        s.rows.push(row);
        s.notes.extend(notes);
    }
    for (ia, name) in a.extra_names.iter().enumerate() {
        let Some(ib) = b.extra_names.iter().position(|n| n == name) else {
            continue;
        };
        if a.non_numeric.contains(name) || b.non_numeric.contains(name) {
            s.notes.push(Note::new(format!(
                "extra column {name} is not numeric on both sides; not compared"
            )));
            continue;
        }
        let c = compare_pairs(
            name,
            ta,
            tb,
            &m,
            |x, y| relative_difference(x.extras[ia], y.extras[ib]),
            |x| number(x.extras[ia]),
            |y| number(y.extras[ib]),
        );
        let row = c.row;
        s.rows.push(row);
        s.notes.extend(c.notes);
    }
    for (side, t, other) in [("A", a, b), ("B", b, a)] {
        if t.has_strain && !other.has_strain {
            s.notes.push(Note::new(format!(
                "only {side} has a {STRAIN_COLUMN} column; the strain curves are not compared"
            )));
        }
        let only: Vec<&str> = t
            .extra_names
            .iter()
            .filter(|n| !other.extra_names.contains(n))
            .map(String::as_str)
            .collect();
        if !only.is_empty() {
            s.notes.push(Note::new(format!(
                "extra columns only in {side}: {}",
                only.join(", ")
            )));
        }
    }
    s
}

/// One row of `pore_states.csv`.
#[derive(Clone, Debug)]
pub(crate) struct PoreState {
    pub key: [u32; 4],
    pub line: u64,
    pub drained_step: i64,
    pub trapped_step: i64,
}

impl Keyed for PoreState {
    type Key = [u32; 4];
    fn key(&self) -> [u32; 4] {
        self.key
    }
    fn line(&self) -> u64 {
        self.line
    }
}

pub(crate) fn read_states(path: &Path) -> Result<Indexed<PoreState>, CompareError> {
    let mut t = CsvTable::open(path)?;
    let ids = columns(&t, contract::PORE_KEY)?;
    let [drained, trapped] = columns(&t, contract::PORE_STATES_COLUMNS)?;
    let mut rows = Vec::new();
    t.for_each_row(|row| {
        rows.push(PoreState {
            key: row.sorted_key(&ids)?.0,
            line: row.line(),
            drained_step: row.int_at_least(&drained, -1)?,
            trapped_step: row.int_at_least(&trapped, -1)?,
        });
        Ok(())
    })?;
    Indexed::new(t.path(), rows)
}

pub(crate) fn compare_states(
    a: &Indexed<PoreState>,
    b: &Indexed<PoreState>,
    tol: Option<&Tolerances>,
) -> Section {
    let m = match_rows(a, b);
    let mut s = Section::new(STATES_FILE);
    let (row, notes) = key_sets("pore set", "pores", a, b, &m);
    s.rows.push(row);
    s.notes.extend(notes);
    let identical = tol.is_some_and(|t| t.drainage().drained_step_identical == Some(true));
    let matched = m.pairs.len();
    for (name, get) in [
        (
            "drained_step",
            (|p: &PoreState| p.drained_step) as fn(&PoreState) -> i64,
        ),
        ("trapped_step", |p| p.trapped_step),
    ] {
        let (mut row, _) = exact_column(name, "pores", a, b, &m, get);
        let differ = row.differ.unwrap_or(0);
        s.notes.push(Note::new(format!(
            "same {name}: {} ({} of {matched} matched pores)",
            percent(matched - differ, matched),
            matched - differ
        )));
        if identical {
            row.gate =
                Some(Gate::require("identical", differ == 0).and(matched > 0, "nothing matched"));
        }
        s.rows.push(row);
    }
    let mismatches: Vec<(usize, usize)> = m
        .pairs
        .iter()
        .copied()
        .filter(|&(i, j)| {
            let (pa, pb) = (&a.rows[i], &b.rows[j]);
            pa.drained_step != pb.drained_step || pa.trapped_step != pb.trapped_step
        })
        .collect();
    if !mismatches.is_empty() {
        let items = mismatches
            .iter()
            .take(STATES_LIST_FIRST)
            .map(|&(i, j)| {
                let (pa, pb) = (&a.rows[i], &b.rows[j]);
                format!(
                    "{}: drained_step A {}, B {}; trapped_step A {}, B {}",
                    pa.key.describe(),
                    pa.drained_step,
                    pb.drained_step,
                    pa.trapped_step,
                    pb.trapped_step
                )
            })
            .collect();
        s.notes.push(Note::with_items(
            format!(
                "{} matched pores differ in drained_step or trapped_step{}:",
                mismatches.len(),
                if mismatches.len() > STATES_LIST_FIRST {
                    format!(" (first {STATES_LIST_FIRST})")
                } else {
                    String::new()
                }
            ),
            items,
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wrc(dir: &Path, name: &str, text: &str) -> WrcTable {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        read_wrc(&p).unwrap()
    }

    const H: &str = "step,pc,pc_norm,sw,n_drained,n_trapped";

    #[test]
    fn wrc_sw_difference_and_schedule_check() {
        let dir = tempfile::tempdir().unwrap();
        let a = wrc(
            dir.path(),
            "a.csv",
            &format!(
                "{H},sw_with_walls\n0,100,1,1,0,0,1\n1,200,2,0.5,3,0,0.6\n2,300,3,0.25,6,1,0.3\n"
            ),
        );
        let b = wrc(
            dir.path(),
            "b.csv",
            &format!("{H},sw_with_walls,note\n1,200,2,0.4,4,0,0.6,x\n0,100,1,1,0,0,1,y\n"),
        );
        check_schedules(&a, &b).unwrap();
        let tol = Tolerances::from_toml("[drainage]\nsw_abs = 0.5\n", Path::new("t")).unwrap();
        let s = compare_wrc(&a, &b, Some(&tol));
        let sw = s.row("sw").unwrap();
        assert!((sw.max.unwrap() - 0.1).abs() < 1e-15);
        assert_eq!(sw.worst.as_ref().unwrap().key, "step 1, pc 200");
        // The difference is within 0.5 but B lacks step 2.
        assert!(sw.failed());
        assert_eq!(s.row("steps").unwrap().only_a, 1);
        assert_eq!(s.row("n_drained").unwrap().differ, Some(1));
        assert_eq!(s.row("sw_with_walls").unwrap().max, Some(0.0));
        assert!(s.notes.iter().any(|n| n.text.contains("only in B: note")));

        let c = wrc(
            dir.path(),
            "c.csv",
            &format!("{H}\n0,100,1,1,0,0\n1,201,2,0.5,3,0\n"),
        );
        let err = check_schedules(&a, &c).unwrap_err().to_string();
        assert!(
            err.contains("step 1") && err.contains("200") && err.contains("201"),
            "{err}"
        );
    }

    #[test]
    fn pore_states_fraction_and_mismatch_list() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, text).unwrap();
            read_states(&p).unwrap()
        };
        let h = "v0,v1,v2,v3,drained_step,trapped_step";
        let a = write(
            "a.csv",
            &format!("{h}\n0,1,2,3,1,-1\n1,2,3,4,2,-1\n2,3,4,5,-1,3\n"),
        );
        let b = write(
            "b.csv",
            &format!("{h}\n3,2,1,0,1,-1\n1,2,3,4,3,-1\n2,3,4,5,-1,-1\n"),
        );
        let tol = Tolerances::from_toml(
            "[drainage]\ndrained_step_identical = true\n",
            Path::new("t"),
        )
        .unwrap();
        let s = compare_states(&a, &b, Some(&tol));
        assert_eq!(s.row("drained_step").unwrap().differ, Some(1));
        assert!(s.row("drained_step").unwrap().failed());
        assert!(s.row("trapped_step").unwrap().failed());
        assert!(s
            .notes
            .iter()
            .any(|n| n.text.contains("same drained_step: 66.67 %")));
        let list = s
            .notes
            .iter()
            .find(|n| n.text.starts_with("2 matched pores differ"))
            .unwrap();
        assert_eq!(list.items.len(), 2);
        assert!(list.items[0].starts_with("[1,2,3,4]: drained_step A 2, B 3"));
        let err = {
            let p = dir.path().join("bad.csv");
            std::fs::write(&p, format!("{h}\n0,1,2,3,-2,-1\n")).unwrap();
            read_states(&p).err().unwrap().to_string()
        };
        assert!(err.contains("bad.csv:2") && err.contains("\"-2\""), "{err}");
    }
}
