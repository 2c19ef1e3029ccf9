//! The strain curves (`strain_yy` of `wrc.csv`): peak strain and pc_norm at the peak, final
//! strain, the distance between the curves on common steps, and the shape (does the skeleton
//! shrink, then swell, as the seed reports?).
//!
//! The shape test does not assume a sign convention for strain: with d_i = ε_i − ε_0, the curve
//! "shrinks then swells" when |d| peaks strictly inside the curve (not at its first or last step)
//! and the last |d| has come back by at least [`SWELL_FRACTION`] of the peak |d|.

use super::agreement::{Gate, Note, Row, Section, Worst};
use super::drainage::{WrcRow, WrcTable, STRAIN_COLUMN, WRC_FILE};
use super::format::number;
use super::matching::match_rows;
use super::stats::{absolute_difference, relative_to_first, summarize};
use super::tolerances::Tolerances;

/// The least recovery from the peak, as a fraction of the peak's distance from the initial
/// strain, that counts as swelling (smaller recoveries are noise).
pub const SWELL_FRACTION: f64 = 0.01;

/// One point of a strain curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Point {
    pub step: i64,
    pub pc_norm: f64,
    pub strain: f64,
}

/// The curve of one side, in step order.
pub(crate) fn curve(t: &WrcTable) -> Vec<Point> {
    let mut points: Vec<Point> = t
        .rows
        .rows
        .iter()
        .filter_map(|r: &WrcRow| {
            r.strain_yy.map(|strain| Point {
                step: r.step,
                pc_norm: r.pc_norm,
                strain,
            })
        })
        .collect();
    points.sort_by_key(|p| p.step);
    points
}

/// The index of the largest |value| (first on ties; NaN ignored).
fn argmax_abs(values: impl Iterator<Item = f64>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, v) in values.enumerate() {
        if v.is_nan() {
            continue;
        }
        if best.is_none_or(|(_, b)| v.abs() > b) {
            best = Some((i, v.abs()));
        }
    }
    best.map(|(i, _)| i)
}

/// The point with the largest |strain|.
pub(crate) fn peak(c: &[Point]) -> Option<Point> {
    argmax_abs(c.iter().map(|p| p.strain)).map(|i| c[i])
}

/// The shape of a curve, as the shape test sees it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Shape {
    pub shrinks_then_swells: bool,
    pub explanation: String,
}

pub(crate) fn shape(c: &[Point]) -> Shape {
    let no = |why: String| Shape {
        shrinks_then_swells: false,
        explanation: why,
    };
    if c.len() < 3 {
        return no(format!("no: {} points are too few for a shape", c.len()));
    }
    let e0 = c[0].strain;
    let d: Vec<f64> = c.iter().map(|p| p.strain - e0).collect();
    let Some(p) = argmax_abs(d.iter().copied()) else {
        return no("no: the strain is NaN throughout".into());
    };
    let (dp, last) = (d[p], d[d.len() - 1]);
    if dp == 0.0 {
        return no("no: the strain never leaves its initial value".into());
    }
    if p == c.len() - 1 {
        return no(format!(
            "no: the largest change from the initial strain is at the last step ({})",
            c[p].step
        ));
    }
    let recovery = 1.0 - last.abs() / dp.abs();
    let text = format!(
        "peak {} at step {} (pc_norm {}), {:.1} % of it recovered by step {}",
        if dp < 0.0 { "decrease" } else { "increase" },
        c[p].step,
        number(c[p].pc_norm),
        100.0 * recovery,
        c[c.len() - 1].step
    );
    if last.is_nan() || recovery < SWELL_FRACTION {
        no(format!("no: {text}"))
    } else {
        Shape {
            shrinks_then_swells: true,
            explanation: format!("yes: {text}"),
        }
    }
}

fn steps_key(a: Option<Point>, b: Option<Point>) -> String {
    let s = |p: Option<Point>| p.map_or("—".into(), |p| p.step.to_string());
    format!("steps {} / {}", s(a), s(b))
}

fn show(p: Option<Point>, get: fn(&Point) -> f64) -> String {
    p.map_or("—".into(), |p| number(get(&p)))
}

/// The strain section; `b_own` is `b`'s own table when `b` was resampled onto `a`'s steps
/// (peaks, final strains and shapes are those of the curves as they were computed; distances
/// are on `a`'s steps).
pub(crate) fn compare(
    a: &WrcTable,
    b: &WrcTable,
    b_own: &WrcTable,
    tol: Option<&Tolerances>,
) -> Section {
    let (ca, cb) = (curve(a), curve(b_own));
    let limits = tol.map(Tolerances::strain).unwrap_or_default();
    let m = match_rows(&a.rows, &b.rows);
    let mut s = Section::new(format!("{WRC_FILE}: {STRAIN_COLUMN}"));
    let base = |quantity: &str| Row {
        matched: m.pairs.len(),
        only_a: m.only_a.len(),
        only_b: m.only_b.len(),
        ..Row::new(quantity)
    };

    let (pa, pb) = (peak(&ca), peak(&cb));
    let both = pa.zip(pb);
    let mut row = base("peak strain");
    row.max = both.map(|(x, y)| relative_to_first(x.strain, y.strain).0);
    row.worst = Some(Worst {
        key: steps_key(pa, pb),
        a: show(pa, |p| p.strain),
        b: show(pb, |p| p.strain),
    });
    if let Some(limit) = limits.peak_rel {
        row.gate = Some(Gate::at_most(row.max, limit));
    }
    s.rows.push(row);

    let mut row = base("pc_norm at peak");
    row.max = both.map(|(x, y)| absolute_difference(x.pc_norm, y.pc_norm).0);
    row.worst = Some(Worst {
        key: steps_key(pa, pb),
        a: show(pa, |p| p.pc_norm),
        b: show(pb, |p| p.pc_norm),
    });
    if let Some(limit) = limits.peak_pc_norm_abs {
        row.gate = Some(Gate::at_most(row.max, limit));
    }
    s.rows.push(row);

    let (fa, fb) = (ca.last().copied(), cb.last().copied());
    let mut row = base("final strain");
    row.max = fa
        .zip(fb)
        .map(|(x, y)| relative_to_first(x.strain, y.strain).0);
    row.worst = Some(Worst {
        key: steps_key(fa, fb),
        a: show(fa, |p| p.strain),
        b: show(fb, |p| p.strain),
    });
    if let Some(limit) = limits.final_rel {
        row.gate = Some(Gate::at_most(row.max, limit));
    }
    s.rows.push(row);
    let mut row = base("final strain, absolute");
    row.max = fa
        .zip(fb)
        .map(|(x, y)| absolute_difference(x.strain, y.strain).0);
    if let Some(limit) = limits.final_abs {
        row.gate = Some(Gate::at_most(row.max, limit));
    }
    s.rows.push(row);

    // Common steps (both sides have a strain there), in step order.
    let mut common: Vec<(Point, Point)> = Vec::new();
    for &(i, j) in &m.pairs {
        let (ra, rb) = (&a.rows.rows[i], &b.rows.rows[j]);
        if let (Some(ea), Some(eb)) = (ra.strain_yy, rb.strain_yy) {
            common.push((
                Point {
                    step: ra.step,
                    pc_norm: ra.pc_norm,
                    strain: ea,
                },
                Point {
                    step: rb.step,
                    pc_norm: rb.pc_norm,
                    strain: eb,
                },
            ));
        }
    }
    common.sort_by_key(|(p, _)| p.step);
    let deltas: Vec<f64> = common
        .iter()
        .map(|(x, y)| absolute_difference(x.strain, y.strain).0)
        .collect();
    let mut row = base("|Δstrain| per step");
    if let Some(sum) = summarize(&deltas) {
        let (x, y) = common[sum.argmax];
        row.differ = Some(sum.nonzero);
        row.median = Some(sum.median);
        row.p99 = Some(sum.p99);
        row.max = Some(sum.max);
        if sum.max > 0.0 {
            row.worst = Some(Worst {
                key: format!("step {}", x.step),
                a: number(x.strain),
                b: number(y.strain),
            });
        }
    }
    s.rows.push(row);
    let mut row = base("L2 distance");
    if !common.is_empty() {
        row.max = Some(deltas.iter().map(|d| d * d).sum::<f64>().sqrt());
    }
    if let Some(limit) = limits.l2_abs {
        row.gate = Some(Gate::at_most(row.max, limit).and(!common.is_empty(), "no common steps"));
    }
    s.rows.push(row);
    s.notes.push(Note::new(format!(
        "L2 distance = sqrt(Σ (ε_A − ε_B)²) over the {} common steps; the curves' own L2 norms \
         there are {} (A) and {} (B)",
        common.len(),
        number(
            common
                .iter()
                .map(|(x, _)| x.strain.powi(2))
                .sum::<f64>()
                .sqrt()
        ),
        number(
            common
                .iter()
                .map(|(_, y)| y.strain.powi(2))
                .sum::<f64>()
                .sqrt()
        ),
    )));

    let (sa, sb) = (shape(&ca), shape(&cb));
    let mut row = base("shrinks then swells");
    row.worst = Some(Worst {
        key: "whole curve".into(),
        a: if sa.shrinks_then_swells { "yes" } else { "no" }.into(),
        b: if sb.shrinks_then_swells { "yes" } else { "no" }.into(),
    });
    if limits.shrink_then_swell == Some(true) {
        row.gate = Some(Gate::require(
            "both",
            sa.shrinks_then_swells && sb.shrinks_then_swells,
        ));
    }
    s.rows.push(row);
    s.notes.push(Note::with_items(
        format!(
            "shape (change from the initial strain; swelling = at least {} % of the peak \
             change recovered by the last step):",
            100.0 * SWELL_FRACTION
        ),
        vec![
            format!("A: {}", sa.explanation),
            format!("B: {}", sb.explanation),
        ],
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(strains: &[f64]) -> Vec<Point> {
        strains
            .iter()
            .enumerate()
            .map(|(i, &e)| Point {
                step: i as i64,
                pc_norm: i as f64,
                strain: e,
            })
            .collect()
    }

    #[test]
    fn peak_is_the_largest_magnitude() {
        let c = pts(&[0.0, -1e-6, -3e-6, 2e-6, -1e-6]);
        assert_eq!(peak(&c).unwrap().step, 2);
        assert!(peak(&[]).is_none());
    }

    #[test]
    fn shrink_then_swell_in_either_sign_convention() {
        assert!(shape(&pts(&[0.0, -1e-6, -2e-6, -1e-6])).shrinks_then_swells);
        assert!(shape(&pts(&[0.0, 1e-6, 2e-6, 1.5e-6])).shrinks_then_swells);
        // An offset initial strain does not matter.
        assert!(shape(&pts(&[5.0, 4.0, 3.0, 4.0])).shrinks_then_swells);
    }

    #[test]
    fn monotone_flat_or_barely_recovering_curves_do_not_swell() {
        let s = shape(&pts(&[0.0, -1e-6, -2e-6, -3e-6]));
        assert!(!s.shrinks_then_swells);
        assert!(s.explanation.contains("last step"), "{}", s.explanation);
        assert!(!shape(&pts(&[0.0, 0.0, 0.0])).shrinks_then_swells);
        assert!(!shape(&pts(&[0.0, -1.0, -0.995])).shrinks_then_swells);
        assert!(shape(&pts(&[0.0, -1.0, -0.98])).shrinks_then_swells);
        assert!(!shape(&pts(&[0.0, -1.0])).shrinks_then_swells);
    }
}
