//! Reading and writing the packing text format, with validation.

use super::Packing;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why a packing file was rejected. Every variant names the file and, where there is one,
/// the 1-based line and the offending text.
#[derive(Debug, thiserror::Error)]
pub enum PackingError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: column {column}: cannot parse {value:?} as a number")]
    Parse {
        file: PathBuf,
        line: usize,
        column: usize,
        value: String,
    },
    #[error("{file}:{line}: column {column}: {value} is not finite")]
    NonFinite {
        file: PathBuf,
        line: usize,
        column: usize,
        value: String,
    },
    #[error("{file}:{line}: radius {value} must be > 0")]
    NonPositiveRadius {
        file: PathBuf,
        line: usize,
        value: String,
    },
    #[error("{file}:{line}: expected 4 columns (x y z r), found {found}: {text:?}")]
    Columns {
        file: PathBuf,
        line: usize,
        found: usize,
        text: String,
    },
    #[error("{file}: a packing needs at least 4 spheres, found {found}")]
    TooFew { file: PathBuf, found: usize },
    #[error("{file}:{line}: sphere at ({x}, {y}, {z}) has the same centre as the sphere on line {first_line}")]
    Duplicate {
        file: PathBuf,
        line: usize,
        first_line: usize,
        x: f64,
        y: f64,
        z: f64,
    },
    #[error("{file}: all {count} sphere centres are coplanar (largest distance from the plane of lines {l0}, {l1}, {l2}: {distance:e}); a 3-D triangulation needs non-coplanar centres")]
    Coplanar {
        file: PathBuf,
        count: usize,
        l0: usize,
        l1: usize,
        l2: usize,
        distance: f64,
    },
}

/// Something suspicious but usable in a packing.
#[derive(Clone, Debug, PartialEq)]
pub enum PackingWarning {
    /// `count` pairs of spheres overlap (centre distance < r_i + r_j); `max_relative` is the
    /// largest overlap divided by the smaller radius.
    Overlaps { count: usize, max_relative: f64 },
}

impl std::fmt::Display for PackingWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PackingWarning::Overlaps {
                count,
                max_relative,
            } => write!(
                f,
                "{count} overlapping sphere pairs (largest overlap {:.3e} of the smaller radius)",
                max_relative
            ),
        }
    }
}

/// Read and validate a packing file.
pub fn read_packing(path: &Path) -> Result<(Packing, Vec<PackingWarning>), PackingError> {
    let text = std::fs::read_to_string(path).map_err(|source| PackingError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_packing(&text, path)
}

/// Parse and validate packing text; `file` names the source in error messages.
pub fn parse_packing(
    text: &str,
    file: &Path,
) -> Result<(Packing, Vec<PackingWarning>), PackingError> {
    let file_buf = || file.to_path_buf();
    let mut centers = Vec::new();
    let mut radii = Vec::new();
    let mut lines = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 4 {
            return Err(PackingError::Columns {
                file: file_buf(),
                line,
                found: fields.len(),
                text: content.to_string(),
            });
        }
        let mut v = [0.0f64; 4];
        for (k, field) in fields.iter().enumerate() {
            let x: f64 = field.parse().map_err(|_| PackingError::Parse {
                file: file_buf(),
                line,
                column: k + 1,
                value: field.to_string(),
            })?;
            if !x.is_finite() {
                return Err(PackingError::NonFinite {
                    file: file_buf(),
                    line,
                    column: k + 1,
                    value: field.to_string(),
                });
            }
            v[k] = x;
        }
        if v[3] <= 0.0 {
            return Err(PackingError::NonPositiveRadius {
                file: file_buf(),
                line,
                value: fields[3].to_string(),
            });
        }
        centers.push(Vector3::new(v[0], v[1], v[2]));
        radii.push(v[3]);
        lines.push(line);
    }
    if centers.len() < 4 {
        return Err(PackingError::TooFew {
            file: file_buf(),
            found: centers.len(),
        });
    }
    check_duplicates(&centers, &lines, file)?;
    check_coplanar(&centers, &lines, file)?;
    let packing = Packing::new(centers, radii);
    let mut warnings = Vec::new();
    let (count, max_relative) = overlapping_pairs(&packing);
    if count > 0 {
        warnings.push(PackingWarning::Overlaps {
            count,
            max_relative,
        });
    }
    Ok((packing, warnings))
}

fn check_duplicates(
    centers: &[Vector3<f64>],
    lines: &[usize],
    file: &Path,
) -> Result<(), PackingError> {
    // Bit patterns as keys: `-0.0` and `0.0` are the same point, so normalise the sign of zero.
    let key = |c: &Vector3<f64>| -> [u64; 3] {
        let b = |x: f64| if x == 0.0 { 0u64 } else { x.to_bits() };
        [b(c.x), b(c.y), b(c.z)]
    };
    let mut seen: HashMap<[u64; 3], usize> = HashMap::with_capacity(centers.len());
    for (i, c) in centers.iter().enumerate() {
        if let Some(&first) = seen.get(&key(c)) {
            return Err(PackingError::Duplicate {
                file: file.to_path_buf(),
                line: lines[i],
                first_line: lines[first],
                x: c.x,
                y: c.y,
                z: c.z,
            });
        }
        seen.insert(key(c), i);
    }
    Ok(())
}

/// Rejects point sets whose affine hull is not 3-D. The test is relative: the largest distance
/// of a centre from the plane through three well-spread centres must exceed 1e-12 of the
/// set's diameter.
fn check_coplanar(
    centers: &[Vector3<f64>],
    lines: &[usize],
    file: &Path,
) -> Result<(), PackingError> {
    let p0 = centers[0];
    let (i1, d1) = argmax(centers, |c| (c - p0).norm());
    let u = centers[i1] - p0;
    let (i2, _) = argmax(centers, |c| u.cross(&(c - p0)).norm());
    let n = u.cross(&(centers[i2] - p0));
    let n_norm = n.norm();
    let distance = if n_norm > 0.0 {
        argmax(centers, |c| (n.dot(&(c - p0)) / n_norm).abs()).1
    } else {
        0.0
    };
    if distance.is_nan() || distance <= 1e-12 * d1 {
        return Err(PackingError::Coplanar {
            file: file.to_path_buf(),
            count: centers.len(),
            l0: lines[0],
            l1: lines[i1],
            l2: lines[i2],
            distance,
        });
    }
    Ok(())
}

fn argmax(centers: &[Vector3<f64>], f: impl Fn(&Vector3<f64>) -> f64) -> (usize, f64) {
    centers
        .iter()
        .enumerate()
        .map(|(i, c)| (i, f(c)))
        .fold(
            (0, f64::NEG_INFINITY),
            |best, x| if x.1 > best.1 { x } else { best },
        )
}

/// Counts pairs with centre distance < r_i + r_j, in O(N) expected time with a uniform grid of
/// cell size 2·r_max.
pub(crate) fn overlapping_pairs(packing: &Packing) -> (usize, f64) {
    let (_, r_max) = packing.radius_range();
    let bbox = packing.extents();
    let h = 2.0 * r_max;
    let dims: [usize; 3] = std::array::from_fn(|a| {
        (((bbox.max[a] - bbox.min[a]) / h).floor() as usize + 1).clamp(1, 1 << 20)
    });
    let cell_of = |c: &Vector3<f64>| -> [usize; 3] {
        std::array::from_fn(|a| (((c[a] - bbox.min[a]) / h) as usize).min(dims[a] - 1))
    };
    let mut grid: HashMap<[usize; 3], Vec<usize>> = HashMap::new();
    for (i, c) in packing.centers.iter().enumerate() {
        grid.entry(cell_of(c)).or_default().push(i);
    }
    let mut count = 0;
    let mut max_relative = 0.0f64;
    for (i, ci) in packing.centers.iter().enumerate() {
        let g = cell_of(ci);
        for dx in -1i64..=1 {
            for dy in -1i64..=1 {
                for dz in -1i64..=1 {
                    let n = [g[0] as i64 + dx, g[1] as i64 + dy, g[2] as i64 + dz];
                    if n.iter().any(|&v| v < 0) {
                        continue;
                    }
                    let key = [n[0] as usize, n[1] as usize, n[2] as usize];
                    let Some(bucket) = grid.get(&key) else {
                        continue;
                    };
                    for &j in bucket {
                        if j <= i {
                            continue;
                        }
                        let (ri, rj) = (packing.radii[i], packing.radii[j]);
                        let d = (packing.centers[j] - ci).norm();
                        if d < ri + rj {
                            count += 1;
                            max_relative = max_relative.max((ri + rj - d) / ri.min(rj));
                        }
                    }
                }
            }
        }
    }
    (count, max_relative)
}

/// Write a packing in the text format, with floats that read back exactly.
pub fn write_packing(path: &Path, packing: &Packing, header: &str) -> std::io::Result<()> {
    let mut out = String::with_capacity(packing.len() * 80);
    for line in header.lines() {
        let _ = writeln!(out, "# {line}");
    }
    let _ = writeln!(out, "#format x_y_z_r");
    for (c, r) in packing.centers.iter().zip(&packing.radii) {
        let _ = writeln!(out, "{:?} {:?} {:?} {:?}", c.x, c.y, c.z, r);
    }
    crate::output::write_atomic(path, out.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<(Packing, Vec<PackingWarning>), PackingError> {
        parse_packing(text, Path::new("test.txt"))
    }

    const TETRA: &str = "0 0 0 0.1\n1 0 0 0.1\n0 1 0 0.1\n0 0 1 0.1\n";

    #[test]
    fn reads_comments_anywhere() {
        let text = format!("# header\n{TETRA}# trailing\n\n");
        let (p, w) = parse(&text).unwrap();
        assert_eq!(p.len(), 4);
        assert!(w.is_empty());
    }

    #[test]
    fn counts_overlaps() {
        let text = "0 0 0 0.6\n1 0 0 0.6\n0 3 0 0.1\n0 0 3 0.1\n";
        let (_, w) = parse(text).unwrap();
        assert_eq!(
            w,
            vec![PackingWarning::Overlaps {
                count: 1,
                max_relative: (1.2 - 1.0) / 0.6
            }]
        );
    }

    #[test]
    fn error_messages_name_line_and_value() {
        let e = parse("0 0 0 0.1\n1 0 0 -0.3\n").unwrap_err();
        assert_eq!(e.to_string(), "test.txt:2: radius -0.3 must be > 0");
    }
}
