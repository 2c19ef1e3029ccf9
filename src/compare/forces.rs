//! `forces.csv`: fluid forces per (step, body), compared relative to the largest force of the
//! step, so that bodies carrying almost no force do not dominate with huge relative errors.

use super::agreement::{Gate, Note, Section};
use super::error::CompareError;
use super::format::{number, vector};
use super::matching::{match_rows, Indexed, Key, Keyed};
use super::quantity::{compare_pairs, key_sets};
use super::stats::NonFinite;
use super::table::{columns, CsvTable};
use super::tolerances::Tolerances;
use crate::output::contract;
use std::collections::HashMap;
use std::path::Path;

pub(crate) const FILE: &str = contract::FORCES;

/// One row of `forces.csv`.
#[derive(Clone, Debug)]
pub(crate) struct Force {
    pub step: i64,
    pub body: u32,
    pub line: u64,
    pub f: [f64; 3],
}

impl Keyed for Force {
    type Key = (i64, u32);
    fn key(&self) -> (i64, u32) {
        (self.step, self.body)
    }
    fn line(&self) -> u64 {
        self.line
    }
}

pub(crate) fn read(path: &Path) -> Result<Indexed<Force>, CompareError> {
    let mut t = CsvTable::open(path)?;
    let [step, body, fx, fy, fz] = columns(&t, contract::FORCES_COLUMNS)?;
    let mut rows = Vec::new();
    t.for_each_row(|row| {
        rows.push(Force {
            step: row.int_at_least(&step, 0)?,
            body: row.id(&body)?,
            line: row.line(),
            f: [row.f64(&fx)?, row.f64(&fy)?, row.f64(&fz)?],
        });
        Ok(())
    })?;
    Indexed::new(t.path(), rows)
}

fn norm(f: &[f64; 3]) -> f64 {
    (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
}

/// The largest finite |F| of every step, over both sides.
fn step_scales(a: &Indexed<Force>, b: &Indexed<Force>) -> HashMap<i64, f64> {
    let mut scale: HashMap<i64, f64> = HashMap::new();
    for r in a.rows.iter().chain(&b.rows) {
        let n = norm(&r.f);
        let s = scale.entry(r.step).or_insert(0.0);
        if n.is_finite() && n > *s {
            *s = n;
        }
    }
    scale
}

/// |F_A − F_B| / `scale`: 0 for equal vectors (including a zero scale), non-finite components
/// classified as in `stats`.
fn force_difference(fa: &[f64; 3], fb: &[f64; 3], scale: f64) -> (f64, NonFinite) {
    let finite = |f: &[f64; 3]| f.iter().all(|x| x.is_finite());
    if !(finite(fa) && finite(fb)) {
        let alike = fa
            .iter()
            .zip(fb)
            .all(|(x, y)| (x.is_nan() && y.is_nan()) || x == y);
        return if alike {
            (0.0, NonFinite::Same)
        } else {
            (f64::INFINITY, NonFinite::Differs)
        };
    }
    let d = [fa[0] - fb[0], fa[1] - fb[1], fa[2] - fb[2]];
    let dn = norm(&d);
    if dn == 0.0 {
        (0.0, NonFinite::No)
    } else {
        (dn / scale, NonFinite::No)
    }
}

pub(crate) fn compare(a: &Indexed<Force>, b: &Indexed<Force>, tol: Option<&Tolerances>) -> Section {
    let m = match_rows(a, b);
    let mut s = Section::new(FILE);
    let (row, notes) = key_sets("(step, body) rows", "(step, body) rows", a, b, &m);
    s.rows.push(row);
    s.notes.extend(notes);
    let scale = step_scales(a, b);
    let c = compare_pairs(
        "|ΔF| / max |F| of step",
        a,
        b,
        &m,
        |x, y| force_difference(&x.f, &y.f, scale[&x.step]),
        |x| vector(&x.f),
        |y| vector(&y.f),
    );
    let mut row = c.row;
    if let Some((i, _)) = c.worst_pair {
        let step = a.rows[i].step;
        s.notes.push(Note::new(format!(
            "largest difference at {}: the largest |F| of step {step} is {}",
            a.rows[i].key().describe(),
            number(scale[&step])
        )));
    }
    if let Some(limit) = tol.and_then(|t| t.forces().rel_to_max) {
        row.gate = Some(
            Gate::at_most(row.max, limit).and(m.identical_sets(), "the (step, body) sets differ"),
        );
    }
    s.rows.push(row);
    s.notes.extend(c.notes);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_is_relative_to_the_largest_force_of_the_step() {
        assert_eq!(
            force_difference(&[1.0, 0.0, 0.0], &[1.0, 0.0, 0.0], 0.0),
            (0.0, NonFinite::No)
        );
        assert_eq!(
            force_difference(&[0.0; 3], &[0.0; 3], 0.0),
            (0.0, NonFinite::No)
        );
        assert_eq!(
            force_difference(&[3.0, 0.0, 0.0], &[0.0, 4.0, 0.0], 10.0),
            (0.5, NonFinite::No)
        );
        assert_eq!(
            force_difference(&[f64::NAN, 0.0, 0.0], &[f64::NAN, 0.0, 0.0], 1.0),
            (0.0, NonFinite::Same)
        );
        assert_eq!(
            force_difference(&[f64::NAN, 0.0, 0.0], &[1.0, 0.0, 0.0], 1.0),
            (f64::INFINITY, NonFinite::Differs)
        );
    }

    #[test]
    fn compares_per_step() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, text).unwrap();
            read(&p).unwrap()
        };
        let h = "step,body,fx,fy,fz";
        // Step 0: largest |F| = 10 (body 1); body 0 differs by 1 → 0.1.
        // Step 1: largest |F| = 2; body 0 differs by 0.1 → 0.05.
        let a = write("a.csv", &format!("{h}\n0,0,1,0,0\n0,1,0,10,0\n1,0,2,0,0\n"));
        let b = write(
            "b.csv",
            &format!("{h}\n1,0,1.9,0,0\n0,1,0,10,0\n0,0,2,0,0\n"),
        );
        let tol = Tolerances::from_toml("[forces]\nrel_to_max = 0.1\n", Path::new("t")).unwrap();
        let s = compare(&a, &b, Some(&tol));
        let r = s.row("|ΔF| / max |F| of step").unwrap();
        assert_eq!(r.max, Some(0.1));
        assert_eq!(r.worst.as_ref().unwrap().key, "step 0 body 0");
        assert_eq!(r.worst.as_ref().unwrap().a, "(1, 0, 0)");
        assert!(!r.failed());
        let tol = Tolerances::from_toml("[forces]\nrel_to_max = 0.09\n", Path::new("t")).unwrap();
        assert!(compare(&a, &b, Some(&tol)).rows[1].failed());
    }
}
