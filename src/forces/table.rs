//! `forces.csv`: `step,body,fx,fy,fz`, one row per body per step, floats in Rust's shortest
//! round-trip form (`{:?}`), so they read back exactly.

use super::{BodyForces, ForcesError};
use std::fmt::Write as _;

/// The text of `forces.csv` for the given (step, forces) frames, rows in step then body order.
pub fn forces_csv(frames: &[(usize, &BodyForces)]) -> String {
    let mut out = String::from("step,body,fx,fy,fz\n");
    for (step, f) in frames {
        for (b, v) in f.force.iter().enumerate() {
            let _ = writeln!(out, "{step},{b},{:?},{:?},{:?}", v[0], v[1], v[2]);
        }
    }
    out
}

/// Reads `forces.csv` text back into (step, forces) frames, for `n_spheres` spheres (each
/// step must list the N + 6 bodies in order).
pub fn read_forces_csv(
    text: &str,
    n_spheres: usize,
) -> Result<Vec<(usize, BodyForces)>, ForcesError> {
    let mut frames: Vec<(usize, BodyForces)> = Vec::new();
    let bad = |line: usize, why: String| ForcesError::Csv { line, why };
    for (i, line) in text.lines().enumerate().skip(1) {
        let ln = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != 5 {
            return Err(bad(ln, format!("{} columns, expected 5", cols.len())));
        }
        let step: usize = cols[0]
            .trim()
            .parse()
            .map_err(|_| bad(ln, format!("step `{}`", cols[0])))?;
        let body: usize = cols[1]
            .trim()
            .parse()
            .map_err(|_| bad(ln, format!("body `{}`", cols[1])))?;
        let mut f = [0.0; 3];
        for a in 0..3 {
            f[a] = cols[2 + a]
                .trim()
                .parse()
                .map_err(|_| bad(ln, format!("`{}` is not a number", cols[2 + a])))?;
        }
        if frames.last().map(|x| x.0) != Some(step) {
            frames.push((step, BodyForces::zero(n_spheres)));
        }
        let frame = &mut frames.last_mut().unwrap().1;
        if body >= frame.force.len() {
            return Err(bad(ln, format!("body {body} ≥ N + 6 = {}", n_spheres + 6)));
        }
        frame.force[body] = f;
    }
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let mut f = BodyForces::zero(1);
        f.force[0] = [0.1, -1e-300, 3.0];
        f.force[6] = [f64::MIN_POSITIVE, 1.0 / 3.0, -0.0];
        let text = forces_csv(&[(4, &f), (7, &f)]);
        assert!(text.starts_with("step,body,fx,fy,fz\n4,0,0.1,-1e-300,3.0\n"));
        let back = read_forces_csv(&text, 1).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].0, 4);
        assert_eq!(back[1].1, f);
        assert!(read_forces_csv("h\n0,9,1,2,3\n", 1).is_err());
    }
}
