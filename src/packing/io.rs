//! Reading and writing the packing text format, with validation.

use super::Packing;
use crate::output::text::{clip, quote};
use nalgebra::Vector3;
use rayon::prelude::*;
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
    #[error("{file}: not UTF-8 text: line {line} (column {column}) has the byte 0x{byte:02X}; non-UTF-8 bytes are accepted in `#` comment lines only")]
    NotUtf8 {
        file: PathBuf,
        line: usize,
        column: usize,
        byte: u8,
    },
    #[error("{file}:{line}: column {column}: cannot parse {} as a number", quote(.value))]
    Parse {
        file: PathBuf,
        line: usize,
        column: usize,
        value: String,
    },
    #[error("{file}:{line}: column {column}: {} is not finite", clip(.value))]
    NonFinite {
        file: PathBuf,
        line: usize,
        column: usize,
        value: String,
    },
    #[error("{file}:{line}: column {column}: {} overflows: coordinates and radii must be within ±{OVERFLOW_LIMIT:e} so that volumes (lengths cubed) stay finite in double precision; rescale the packing", clip(.value))]
    Overflow {
        file: PathBuf,
        line: usize,
        column: usize,
        value: String,
    },
    #[error("{file}:{line}: radius {} must be > 0", clip(.value))]
    NonPositiveRadius {
        file: PathBuf,
        line: usize,
        value: String,
    },
    #[error("{file}:{line}: expected 4 columns (x y z r), found {found}: {}", quote(.text))]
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
    #[error("{file}: all {count} sphere centres are collinear (on the line through lines {l0} and {l1}); a 3-D triangulation needs non-coplanar centres")]
    Collinear {
        file: PathBuf,
        count: usize,
        l0: usize,
        l1: usize,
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
    /// The sphere on `line` lies `distance` from the bounding box of all the other spheres'
    /// centres, more than [`FAR_SPHERE_FACTOR`] times that box's diagonal `diameter`.
    FarSphere {
        line: usize,
        centre: [f64; 3],
        distance: f64,
        diameter: f64,
    },
}

/// Coordinates and radii beyond ± this are refused: a volume (a length cubed) would overflow.
pub const OVERFLOW_LIMIT: f64 = 1e100;

/// A sphere farther than this many diameters of the other spheres' box from that box is warned
/// about.
pub const FAR_SPHERE_FACTOR: f64 = 10.0;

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
            PackingWarning::FarSphere {
                line,
                centre,
                distance,
                diameter,
            } => write!(
                f,
                "line {line}: the sphere at ({}, {}, {}) lies {distance:.3e} from the box of the other spheres, {:.0} times that box's diameter {diameter:.3e} (more than {FAR_SPHERE_FACTOR}): a stray sphere? The box, the walls and the network span it",
                centre[0],
                centre[1],
                centre[2],
                distance / diameter
            ),
        }
    }
}

/// Read and validate a packing file.
pub fn read_packing(path: &Path) -> Result<(Packing, Vec<PackingWarning>), PackingError> {
    let bytes = read_file(path).map_err(|source| PackingError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_packing(&packing_text(bytes, path)?, path)
}

/// A file's bytes, as `std::fs::read` gives them; a large file is read in pieces on all cores
/// (the kernel's copy and the first touch of the buffer are most of the time).
fn read_file(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::os::unix::fs::FileExt;
    const PIECE: usize = 4 << 20;
    let file = std::fs::File::open(path)?;
    let len = file.metadata()?.len() as usize;
    if len < 4 * PIECE {
        return std::fs::read(path);
    }
    let mut bytes = vec![0u8; len];
    bytes
        .par_chunks_mut(PIECE)
        .enumerate()
        .try_for_each(|(k, piece)| file.read_exact_at(piece, (k * PIECE) as u64))?;
    // a file that grew meanwhile is read again whole
    if file.read_at(&mut [0u8], len as u64)? != 0 {
        return std::fs::read(path);
    }
    Ok(bytes)
}

/// The text of a packing file's bytes: UTF-8, where `#` comment lines may hold other bytes
/// (a Latin-1 `é` in a comment; they are replaced by U+FFFD); any other line with a
/// non-UTF-8 byte is refused, naming it.
pub fn packing_text(bytes: Vec<u8>, file: &Path) -> Result<String, PackingError> {
    let bad = match String::from_utf8(bytes) {
        Ok(text) => return Ok(text),
        Err(e) => e,
    };
    let bytes = bad.as_bytes();
    let mut at = bad.utf8_error().valid_up_to();
    loop {
        let line_start = bytes[..at]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let line_end = bytes[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| at + i);
        let line = &bytes[line_start..line_end];
        let content = line
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .map(|i| &line[i..]);
        let comment = content.is_some_and(|c| c.starts_with(b"#"))
            || (line_start == 0 && line.starts_with(b"\xef\xbb\xbf#"));
        if !comment {
            return Err(PackingError::NotUtf8 {
                file: file.to_path_buf(),
                line: bytes[..line_start].iter().filter(|&&b| b == b'\n').count() + 1,
                column: at - line_start + 1,
                byte: bytes[at],
            });
        }
        match std::str::from_utf8(&bytes[line_end..]) {
            Ok(_) => break,
            Err(e) => at = line_end + e.valid_up_to(),
        }
    }
    Ok(String::from_utf8_lossy(bytes).into_owned())
}

/// A line's fault, before the file name is attached.
enum LineFault {
    Columns { found: usize, text: String },
    Parse { column: usize, value: String },
    NonFinite { column: usize, value: String },
    Overflow { column: usize, value: String },
    NonPositiveRadius { value: String },
}

impl LineFault {
    fn at(self, file: &Path, line: usize) -> PackingError {
        let file = file.to_path_buf();
        match self {
            LineFault::Columns { found, text } => PackingError::Columns {
                file,
                line,
                found,
                text,
            },
            LineFault::Parse { column, value } => PackingError::Parse {
                file,
                line,
                column,
                value,
            },
            LineFault::NonFinite { column, value } => PackingError::NonFinite {
                file,
                line,
                column,
                value,
            },
            LineFault::Overflow { column, value } => PackingError::Overflow {
                file,
                line,
                column,
                value,
            },
            LineFault::NonPositiveRadius { value } => {
                PackingError::NonPositiveRadius { file, line, value }
            }
        }
    }
}

/// The spheres of one run of whole lines, and where it stopped.
#[derive(Default)]
struct Chunk {
    centers: Vec<Vector3<f64>>,
    radii: Vec<f64>,
    /// 0-based line index within the chunk of each sphere.
    lines: Vec<u32>,
    /// Lines in the chunk (as `str::lines` counts them).
    n_lines: usize,
    /// The first faulty line (0-based within the chunk) and its fault.
    fault: Option<(usize, LineFault)>,
}

impl Chunk {
    fn with_capacity(n: usize) -> Self {
        Chunk {
            centers: Vec::with_capacity(n),
            radii: Vec::with_capacity(n),
            lines: Vec::with_capacity(n),
            ..Chunk::default()
        }
    }

    fn push(&mut self, v: [f64; 4], index: usize) {
        self.centers.push(Vector3::new(v[0], v[1], v[2]));
        self.radii.push(v[3]);
        self.lines.push(index as u32);
    }
}

/// Parses one sphere line (`None` for a blank or comment line).
fn parse_line(raw: &str) -> Result<Option<[f64; 4]>, LineFault> {
    let content = raw.trim();
    if content.is_empty() || content.starts_with('#') {
        return Ok(None);
    }
    let mut fields = [""; 4];
    let mut found = 0;
    for f in content.split_whitespace() {
        if found < 4 {
            fields[found] = f;
        }
        found += 1;
    }
    if found != 4 {
        return Err(LineFault::Columns {
            found,
            text: content.to_string(),
        });
    }
    sphere(&fields).map(Some)
}

/// Whether `b` is an ASCII byte that `char::is_whitespace` (used by `str::trim` and
/// `str::split_whitespace`) calls whitespace: it includes the vertical tab, which
/// `u8::is_ascii_whitespace` does not.
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0B | 0x0C | b'\r')
}

/// [`parse_chunk_lines`] for ASCII text (the same result): one pass over the bytes finds each
/// line's end and its fields together.
fn parse_chunk_ascii(text: &str) -> Chunk {
    let mut chunk = Chunk::with_capacity(text.len() / 64 + 1);
    let b = text.as_bytes();
    let n = b.len();
    let mut pos = 0;
    let mut index = 0;
    while pos < n {
        let start = pos;
        let mut fields = [""; 4];
        let mut found = 0;
        let mut comment = false;
        let mut i = pos;
        loop {
            while i < n && b[i] != b'\n' && is_space(b[i]) {
                i += 1;
            }
            if i == n || b[i] == b'\n' {
                break;
            }
            if found == 0 && b[i] == b'#' {
                comment = true;
                i += b[i..].iter().position(|&c| c == b'\n').unwrap_or(n - i);
                break;
            }
            let from = i;
            while i < n && !is_space(b[i]) {
                i += 1;
            }
            if found < 4 {
                fields[found] = &text[from..i];
            }
            found += 1;
        }
        pos = i + 1;
        chunk.n_lines = index + 1;
        if found > 0 && !comment {
            let parsed = if found == 4 {
                sphere(&fields)
            } else {
                Err(LineFault::Columns {
                    found,
                    text: text[start..i].trim().to_string(),
                })
            };
            match parsed {
                Ok(v) => chunk.push(v, index),
                Err(fault) => {
                    chunk.fault = Some((index, fault));
                    break;
                }
            }
        }
        index += 1;
    }
    chunk
}

/// The four numbers of a sphere line's four fields, checked.
fn sphere(fields: &[&str; 4]) -> Result<[f64; 4], LineFault> {
    let mut v = [0.0f64; 4];
    for (k, field) in fields.iter().enumerate() {
        let x: f64 = field.parse().map_err(|_| LineFault::Parse {
            column: k + 1,
            value: field.to_string(),
        })?;
        if !x.is_finite() {
            return Err(LineFault::NonFinite {
                column: k + 1,
                value: field.to_string(),
            });
        }
        if x.abs() > OVERFLOW_LIMIT {
            return Err(LineFault::Overflow {
                column: k + 1,
                value: field.to_string(),
            });
        }
        v[k] = x;
    }
    if v[3] <= 0.0 {
        return Err(LineFault::NonPositiveRadius {
            value: fields[3].to_string(),
        });
    }
    Ok(v)
}

fn parse_chunk(text: &str) -> Chunk {
    if text.is_ascii() {
        parse_chunk_ascii(text)
    } else {
        parse_chunk_lines(text)
    }
}

/// The spheres of `text`, line by line ([`str::lines`], [`parse_line`]).
fn parse_chunk_lines(text: &str) -> Chunk {
    let mut chunk = Chunk::with_capacity(text.len() / 64 + 1);
    for (index, raw) in text.lines().enumerate() {
        chunk.n_lines = index + 1;
        match parse_line(raw) {
            Ok(None) => {}
            Ok(Some(v)) => chunk.push(v, index),
            Err(fault) => {
                chunk.fault = Some((index, fault));
                break;
            }
        }
    }
    chunk
}

/// Splits `text` into about `n` runs of whole lines (each but the last ends with `\n`).
fn line_chunks(text: &str, n: usize) -> Vec<&str> {
    let bytes = text.as_bytes();
    let target = (bytes.len() / n.max(1)).max(1);
    let mut chunks = Vec::with_capacity(n + 1);
    let mut start = 0;
    while start < bytes.len() {
        let mut end = (start + target).min(bytes.len());
        while end < bytes.len() && bytes[end - 1] != b'\n' {
            end += 1;
        }
        chunks.push(&text[start..end]);
        start = end;
    }
    chunks
}

/// Parse and validate packing text; `file` names the source in error messages.
///
/// Runs of whole lines (about 256 kB each) are parsed in parallel and joined in file order; the
/// first faulty line of the file is the one reported, as a line-by-line reader would.
pub fn parse_packing(
    text: &str,
    file: &Path,
) -> Result<(Packing, Vec<PackingWarning>), PackingError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    parse_in_chunks(text, file, (text.len() >> 18).clamp(1, 1024))
}

fn parse_in_chunks(
    text: &str,
    file: &Path,
    n_chunks: usize,
) -> Result<(Packing, Vec<PackingWarning>), PackingError> {
    let pieces = line_chunks(text, n_chunks);
    let chunks: Vec<Chunk> = pieces.into_par_iter().map(parse_chunk).collect();
    let total: usize = chunks.iter().map(|c| c.radii.len()).sum();
    let mut centers = Vec::with_capacity(total);
    let mut radii = Vec::with_capacity(total);
    let mut lines = Vec::with_capacity(total);
    let mut base = 0usize;
    for chunk in chunks {
        if let Some((index, fault)) = chunk.fault {
            return Err(fault.at(file, base + index + 1));
        }
        centers.extend_from_slice(&chunk.centers);
        radii.extend_from_slice(&chunk.radii);
        lines.extend(chunk.lines.iter().map(|&l| base + l as usize + 1));
        base += chunk.n_lines;
    }
    if centers.len() < 4 {
        return Err(PackingError::TooFew {
            file: file.to_path_buf(),
            found: centers.len(),
        });
    }
    let packing = Packing::new(centers, radii);
    let pairs = close_pairs(&packing);
    if let Some((first, later)) = pairs.duplicate {
        let c = packing.centers[later];
        return Err(PackingError::Duplicate {
            file: file.to_path_buf(),
            line: lines[later],
            first_line: lines[first],
            x: c.x,
            y: c.y,
            z: c.z,
        });
    }
    check_coplanar(&packing.centers, &lines, file)?;
    let mut warnings = Vec::new();
    if pairs.overlaps > 0 {
        warnings.push(PackingWarning::Overlaps {
            count: pairs.overlaps,
            max_relative: pairs.max_relative,
        });
    }
    warnings.extend(far_spheres(&packing.centers, &lines));
    Ok((packing, warnings))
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
    if n_norm == 0.0 && d1 > 0.0 {
        return Err(PackingError::Collinear {
            file: file.to_path_buf(),
            count: centers.len(),
            l0: lines[0],
            l1: lines[i1],
        });
    }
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

/// The spheres farther from the box of the other centres than [`FAR_SPHERE_FACTOR`] times
/// its diagonal (a sphere's "others' box" is the box of all centres with the sphere's own
/// extremes replaced by the runners-up). O(N).
fn far_spheres(centers: &[Vector3<f64>], lines: &[usize]) -> Vec<PackingWarning> {
    // per axis: the two smallest and the two largest values, with the index of the extreme
    let mut lo = [(f64::INFINITY, usize::MAX, f64::INFINITY); 3];
    let mut hi = [(f64::NEG_INFINITY, usize::MAX, f64::NEG_INFINITY); 3];
    for (i, c) in centers.iter().enumerate() {
        for a in 0..3 {
            let x = c[a];
            if x < lo[a].0 {
                lo[a] = (x, i, lo[a].0);
            } else if x < lo[a].2 {
                lo[a].2 = x;
            }
            if x > hi[a].0 {
                hi[a] = (x, i, hi[a].0);
            } else if x > hi[a].2 {
                hi[a].2 = x;
            }
        }
    }
    let mut candidates: Vec<usize> = (0..3).flat_map(|a| [lo[a].1, hi[a].1]).collect();
    candidates.sort_unstable();
    candidates.dedup();
    let mut out = Vec::new();
    for i in candidates {
        if i >= centers.len() {
            continue;
        }
        let c = centers[i];
        let (mut gap, mut diag) = (0.0f64, 0.0f64);
        for a in 0..3 {
            let l = if lo[a].1 == i { lo[a].2 } else { lo[a].0 };
            let h = if hi[a].1 == i { hi[a].2 } else { hi[a].0 };
            diag += (h - l) * (h - l);
            let d = (l - c[a]).max(c[a] - h).max(0.0);
            gap += d * d;
        }
        let (gap, diag) = (gap.sqrt(), diag.sqrt());
        if gap > FAR_SPHERE_FACTOR * diag {
            out.push(PackingWarning::FarSphere {
                line: lines[i],
                centre: [c.x, c.y, c.z],
                distance: gap,
                diameter: diag,
            });
        }
    }
    out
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

/// What one pass over the close pairs of a packing found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ClosePairs {
    /// Pairs with centre distance < r_i + r_j.
    pub overlaps: usize,
    /// The largest overlap divided by the smaller radius (0 without overlaps).
    pub max_relative: f64,
    /// Two spheres with the same centre, (first, later): `later` is the smallest index that
    /// repeats an earlier centre, `first` the first sphere with that centre.
    pub duplicate: Option<(usize, usize)>,
}

/// Counts pairs with centre distance < r_i + r_j and finds repeated centres, in O(N) expected
/// time: the spheres are bucketed (counting sort) into a uniform grid of cells no smaller than
/// 2·r_max (larger when the box is sparse, so the grid has at most ~8N cells) and copied in
/// cell order, so each grid cell's spheres are contiguous; each grid cell is then compared with
/// itself and its 13 "forward" neighbours (every neighbouring pair once), in parallel.
pub(crate) fn close_pairs(packing: &Packing) -> ClosePairs {
    let n = packing.len();
    let (_, r_max) = packing.radius_range();
    let bbox = packing.extents();
    let ext = bbox.extent();
    let mut h = 2.0 * r_max;
    let dims_for = |h: f64| -> [usize; 3] {
        std::array::from_fn(|a| ((ext[a] / h).floor() as usize + 1).clamp(1, 1 << 20))
    };
    let mut dims = dims_for(h);
    while (dims[0] as f64) * (dims[1] as f64) * (dims[2] as f64) > 8.0 * n as f64 + 64.0 {
        h *= 1.25;
        dims = dims_for(h);
    }
    let cell_of = |c: &Vector3<f64>| -> [usize; 3] {
        std::array::from_fn(|a| (((c[a] - bbox.min[a]) / h) as usize).min(dims[a] - 1))
    };
    let linear = |g: [usize; 3]| g[0] + dims[0] * (g[1] + dims[1] * g[2]);
    let n_cells = dims[0] * dims[1] * dims[2];
    let cells: Vec<u32> = packing
        .centers
        .par_iter()
        .map(|c| linear(cell_of(c)) as u32)
        .collect();
    let mut start = vec![0u32; n_cells + 1];
    for &c in &cells {
        start[c as usize + 1] += 1;
    }
    for k in 0..n_cells {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    // x, y, z, r and the index, in grid-cell order (file order within a grid cell)
    let mut order = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        order[fill[c as usize] as usize] = i as u32;
        fill[c as usize] += 1;
    }
    drop(fill);
    drop(cells);
    // x, y, z, r in grid-cell order (one pass of random reads)
    let sorted: Vec<[f64; 4]> = order
        .par_iter()
        .with_min_len(1 << 12)
        .map(|&i| {
            let (c, r) = (packing.centers[i as usize], packing.radii[i as usize]);
            [c.x, c.y, c.z, r]
        })
        .collect();
    // Sphere `a` against the sorted spheres `lo..hi`. d = |c_j − c_i| and r_i + r_j are
    // symmetric in the pair, so its order matters only for naming a duplicate. A cheap,
    // conservative test without branches marks the spheres that may be close; only those are
    // tested exactly.
    let against = |acc: &mut ClosePairs, a: usize, lo: usize, hi: usize| {
        let [xa, ya, za, ra] = sorted[a];
        let range = &sorted[lo..hi];
        // up to 64 spheres at a time: a mask of those that may be close, without branches
        for base in (0..range.len()).step_by(64) {
            let top = (base + 64).min(range.len());
            let mut near = 0u64;
            for (k, &[xb, yb, zb, rb]) in range.iter().enumerate().take(top).skip(base) {
                let s = ra + rb;
                let (dx, dy, dz) = (xb - xa, yb - ya, zb - za);
                // no NaN arises (coordinates and radii are finite, ≤ 1e100)
                let close = dx * dx + dy * dy + dz * dz <= s * s * (1.0 + 1e-9);
                near |= (close as u64) << (k - base);
            }
            while near != 0 {
                let k = base + near.trailing_zeros() as usize;
                near &= near - 1;
                let b = lo + k;
                let ca = Vector3::new(xa, ya, za);
                let [xb, yb, zb, rb] = range[k];
                let cb = Vector3::new(xb, yb, zb);
                if ca == cb {
                    let (i, j) = (order[a].min(order[b]), order[a].max(order[b]));
                    acc.duplicate =
                        Some(earlier_duplicate(acc.duplicate, (i as usize, j as usize)));
                }
                let d = (cb - ca).norm();
                let s = ra + rb;
                if d < s {
                    acc.overlaps += 1;
                    acc.max_relative = acc.max_relative.max((s - d) / ra.min(rb));
                }
            }
        }
    };
    // Each grid cell is compared with itself and its 13 neighbours after it in linear order
    // (every neighbouring pair once): the next cell in x, and the rows of up to three cells
    // (x − 1, x, x + 1) at (y + 1, z), (y − 1, z + 1), (y, z + 1), (y + 1, z + 1). A row's
    // spheres are contiguous in the sorted arrays, as are a cell's and the next cell's.
    let rows: [[usize; 2]; 4] = [[2, 0], [0, 1], [1, 1], [2, 1]];
    // A row farther from sphere `a` (in y and z) than its reach r_a + r_max holds no sphere
    // close to it, nor does the cell before (after) its own in x when the reach ends inside
    // its own cell: those are skipped, unless radii are so small that squared distances
    // underflow (then the cheap test passes pairs the exact one must see).
    let prune = packing.radius_range().0 >= 1e-100;
    (0..n_cells)
        .into_par_iter()
        .with_min_len(64)
        .fold(ClosePairs::default, |mut acc, k| {
            let (lo, hi) = (start[k] as usize, start[k + 1] as usize);
            if lo == hi {
                return acc;
            }
            let g = [
                k % dims[0],
                (k / dims[0]) % dims[1],
                k / (dims[0] * dims[1]),
            ];
            // how far sphere `a` at `at` is from its cell's lower (offset 0) or upper (1) wall
            // on `axis`, less a slack for the rounding of the cell assignment
            let boundary = |axis: usize, offset: usize, at: f64| -> f64 {
                let wall = bbox.min[axis] + (g[axis] + offset) as f64 * h;
                let gap = if offset == 0 { at - wall } else { wall - at };
                let size = bbox.min[axis].abs() + wall.abs() + at.abs() + h;
                (gap - 1e-9 * size).max(0.0)
            };
            for (a, &[xa, ya, za, ra]) in sorted.iter().enumerate().take(hi).skip(lo) {
                let reach = (ra + r_max) * (1.0 + 1e-6);
                // the cells before and after its own in x that its reach may touch
                let (mut x0, mut x1) = (g[0].saturating_sub(1), (g[0] + 1).min(dims[0] - 1));
                if prune {
                    if boundary(0, 0, xa) > reach {
                        x0 = g[0];
                    }
                    if boundary(0, 1, xa) > reach {
                        x1 = g[0];
                    }
                }
                // the rest of its own cell, then the next one in x
                against(&mut acc, a, a + 1, start[k + (x1 - g[0]) + 1] as usize);
                for [dy, dz] in rows {
                    // dy is the offset in y plus one
                    let (y, z) = (g[1] + dy, g[2] + dz);
                    if y == 0 || y > dims[1] || z >= dims[2] {
                        continue;
                    }
                    if prune {
                        let gy = match dy {
                            0 => boundary(1, 0, ya),
                            2 => boundary(1, 1, ya),
                            _ => 0.0,
                        };
                        let gz = if dz == 1 { boundary(2, 1, za) } else { 0.0 };
                        if gy * gy + gz * gz > reach * reach {
                            continue;
                        }
                    }
                    let from = start[linear([x0, y - 1, z])] as usize;
                    let to = start[linear([x1, y - 1, z]) + 1] as usize;
                    if from < to {
                        against(&mut acc, a, from, to);
                    }
                }
            }
            acc
        })
        .reduce(ClosePairs::default, |a, b| ClosePairs {
            overlaps: a.overlaps + b.overlaps,
            max_relative: a.max_relative.max(b.max_relative),
            duplicate: match (a.duplicate, b.duplicate) {
                (x, Some(y)) => Some(earlier_duplicate(x, y)),
                (x, None) => x,
            },
        })
}

/// Of two duplicate pairs (first, later), the one a line-by-line reader meets first: the
/// smaller `later`, then the smaller `first`.
fn earlier_duplicate(a: Option<(usize, usize)>, b: (usize, usize)) -> (usize, usize) {
    match a {
        Some(a) if (a.1, a.0) <= (b.1, b.0) => a,
        _ => b,
    }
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

    /// A packing of `n` spheres on a jittered grid (some overlapping), with comments and blank
    /// lines, CRLF line ends here and there.
    fn grid_text(n: usize) -> String {
        let mut s = String::from("# header\n");
        for i in 0..n {
            let (x, y, z) = ((i % 17) as f64, ((i / 17) % 13) as f64, (i / 221) as f64);
            let r = 0.3 + 0.25 * ((i * 7919) % 101) as f64 / 101.0;
            let end = if i % 5 == 0 { "\r\n" } else { "\n" };
            s.push_str(&format!(
                "{:?} {:?} {:?} {:?}{end}",
                x + 1e-3 * (i % 3) as f64,
                y,
                z,
                r
            ));
            if i % 97 == 0 {
                s.push_str("\n# a comment\n");
            }
        }
        s
    }

    #[test]
    fn chunked_parsing_equals_one_chunk() {
        let text = grid_text(3000);
        let one = parse_in_chunks(&text, Path::new("t"), 1).unwrap();
        for n in [2, 7, 64, 1000] {
            assert_eq!(
                parse_in_chunks(&text, Path::new("t"), n).unwrap(),
                one,
                "{n} chunks"
            );
        }
        assert!(!one.1.is_empty(), "the grid has overlaps");
        // the first faulty line is reported whatever the chunking: two faults, lines far apart
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[2500] = "1 2 3".into();
        lines[400] = "1 2 x 4".into();
        let bad = lines.join("\n");
        for n in [1, 3, 50, 999] {
            let e = parse_in_chunks(&bad, Path::new("t"), n).unwrap_err();
            assert_eq!(
                e.to_string(),
                "t:401: column 3: cannot parse \"x\" as a number"
            );
        }
        // duplicates: the first repeat in file order, named by both lines
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[2000] = lines[10].clone();
        lines[1500] = lines[1200].clone();
        lines[2900] = lines[10].clone();
        let dup = lines.join("\n");
        for n in [1, 4, 333] {
            let e = parse_in_chunks(&dup, Path::new("t"), n).unwrap_err();
            assert!(
                matches!(
                    e,
                    PackingError::Duplicate {
                        line: 1501,
                        first_line: 1201,
                        ..
                    }
                ),
                "{n}: {e}"
            );
        }
    }

    /// A small deterministic generator for the tests below.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// What a chunk read, bit for bit, and its fault as its message.
    type ChunkSummary = (Vec<[u64; 4]>, Vec<u32>, usize, Option<(usize, String)>);

    fn summary(c: Chunk) -> ChunkSummary {
        let spheres = c
            .centers
            .iter()
            .zip(&c.radii)
            .map(|(p, r)| [p.x, p.y, p.z, *r].map(f64::to_bits))
            .collect();
        let fault = c
            .fault
            .map(|(i, f)| (i, f.at(Path::new("f"), i + 1).to_string()));
        (spheres, c.lines, c.n_lines, fault)
    }

    #[test]
    fn ascii_chunks_parse_as_the_line_by_line_parser_does() {
        let tokens = [
            "0", "1.5", "-2e-3", "0.25", "1e101", "-1", "nan", "inf", "x", "1e5", "#", "#c", "3.",
            ".5", "+4", "1,5", "0x1",
        ];
        let spaces = [" ", "  ", "\t", "\x0b", "\x0c", "\r", ""];
        let mut rng = Rng(0x9e3779b97f4a7c15);
        let mut lines: Vec<String> = Vec::new();
        for _ in 0..20000 {
            let mut line = String::new();
            // lines of four numbers are common enough to read on past them
            let fields = if rng.below(2) == 0 { 4 } else { rng.below(7) };
            for _ in 0..fields {
                line.push_str(spaces[rng.below(spaces.len())]);
                line.push_str(tokens[rng.below(tokens.len())]);
            }
            line.push_str(spaces[rng.below(spaces.len())]);
            lines.push(line);
        }
        for rel in ["n1000", "n5000", "loose30", "bench40k"] {
            let path = format!(
                "{}/reference-data/{rel}/packing.txt",
                env!("CARGO_MANIFEST_DIR")
            );
            let text = std::fs::read_to_string(path).unwrap();
            lines.extend(text.lines().map(String::from));
        }
        // runs of 1 to 30 lines, ended by \n or \r\n, the last with or without one
        let mut kinds = [0usize; 3];
        let mut at = 0;
        while at < lines.len() {
            let run = &lines[at..(at + 1 + rng.below(30)).min(lines.len())];
            at += run.len();
            let end = ["\n", "\r\n"][rng.below(2)];
            let mut text = run.join(end);
            if rng.below(2) == 0 {
                text.push_str(end);
            }
            let general = summary(parse_chunk_lines(&text));
            kinds[match &general.3 {
                None => 0,
                Some((i, _)) if *i == 0 => 1,
                Some(_) => 2,
            }] += 1;
            assert_eq!(summary(parse_chunk_ascii(&text)), general, "{text:?}");
        }
        // runs read to their end, runs faulty at the first line, and later
        assert!(kinds.iter().all(|&k| k > 100), "{kinds:?}");
    }

    /// Overlaps and the first duplicate by comparing every pair.
    fn close_pairs_brute(p: &Packing) -> ClosePairs {
        let mut out = ClosePairs::default();
        for j in 0..p.len() {
            for i in 0..j {
                let (ci, cj) = (p.centers[i], p.centers[j]);
                if ci == cj {
                    out.duplicate = Some(earlier_duplicate(out.duplicate, (i, j)));
                }
                let s = p.radii[i] + p.radii[j];
                let d = (cj - ci).norm();
                if d < s {
                    out.overlaps += 1;
                    let rel = (s - d) / p.radii[i].min(p.radii[j]);
                    out.max_relative = out.max_relative.max(rel);
                }
            }
        }
        out
    }

    #[test]
    fn close_pairs_equal_comparing_every_pair() {
        let mut rng = Rng(12345);
        let mut with = [0usize; 2];
        for case in 0..300 {
            let n = 2 + rng.below(400);
            // boxes from flat to cubic, radii from uniform to widely spread
            let ext = [
                1.0 + 9.0 * rng.unit(),
                0.05 + 9.0 * rng.unit(),
                1.0 + 4.0 * rng.unit(),
            ];
            let spread = [0.0, 1.0, 5.0][case % 3];
            let r0 = 0.05 + 0.3 * rng.unit();
            let mut centers = Vec::with_capacity(n);
            let mut radii = Vec::with_capacity(n);
            for i in 0..n {
                if i > 0 && rng.below(40) == 0 {
                    let k = rng.below(i);
                    centers.push(centers[k]);
                } else {
                    centers.push(Vector3::new(
                        ext[0] * rng.unit(),
                        ext[1] * rng.unit(),
                        ext[2] * rng.unit(),
                    ));
                }
                radii.push(r0 * (1.0 + spread * rng.unit()));
            }
            let p = Packing::new(centers, radii);
            let brute = close_pairs_brute(&p);
            assert_eq!(close_pairs(&p), brute, "case {case}: n = {n}");
            with[0] += (brute.overlaps > 0) as usize;
            with[1] += brute.duplicate.is_some() as usize;
        }
        assert!(with.iter().all(|&k| k > 50), "{with:?}");
    }

    #[test]
    fn large_files_read_in_pieces_as_whole() {
        let dir = std::env::temp_dir().join(format!("twophase-read-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut rng = Rng(99);
        // sizes about the piece size, past the threshold, not a multiple of a piece
        for len in [(16 << 20) - 1, 16 << 20, (21 << 20) + 12345] {
            let bytes: Vec<u8> = (0..len).map(|_| rng.below(256) as u8).collect();
            let path = dir.join("f.bin");
            std::fs::write(&path, &bytes).unwrap();
            assert!(read_file(&path).unwrap() == bytes, "{len}");
        }
        assert!(read_file(&dir.join("missing")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Real packings (spheres in contact, a wide PSD) and lattices of touching spheres whose
    /// contacts fall on the grid's cell walls: the same count, largest overlap and duplicate
    /// as comparing every pair.
    #[test]
    fn close_pairs_of_packings_and_lattices_equal_comparing_every_pair() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for rel in [
            "reference-data/n1000/packing.txt",
            "reference-data/n5000/packing.txt",
        ] {
            let (p, _) = read_packing(&root.join(rel)).unwrap();
            let brute = close_pairs_brute(&p);
            assert!(brute.overlaps > p.len(), "{rel}: {brute:?}");
            assert_eq!(close_pairs(&p), brute, "{rel}");
        }
        let lattices = [(1.0, 0.0), (0.1, 0.0), (1e-3, 1e5), (7.3, -2.2)];
        for ((scale, offset), larger) in lattices.into_iter().flat_map(|l| [(l, 1.0), (l, 1.01)]) {
            let (mut centers, mut radii) = (Vec::new(), Vec::new());
            for i in 0..9 {
                for j in 0..8 {
                    for k in 0..7 {
                        let c = Vector3::new(i as f64, j as f64, k as f64) * (2.0 * scale);
                        centers.push(c.add_scalar(offset));
                        // touching (on the grid's cell walls: the cells are 2·r_max wide),
                        // or every eighth sphere a little larger, overlapping its neighbours
                        radii.push(scale * if (i + j + k) % 8 == 0 { larger } else { 1.0 });
                    }
                }
            }
            let p = Packing::new(centers, radii);
            let brute = close_pairs_brute(&p);
            assert!(larger == 1.0 || brute.overlaps > 100, "{brute:?}");
            assert_eq!(
                close_pairs(&p),
                brute,
                "lattice × {scale} + {offset}, {larger}"
            );
        }
    }

    #[test]
    fn error_messages_name_line_and_value() {
        let e = parse("0 0 0 0.1\n1 0 0 -0.3\n").unwrap_err();
        assert_eq!(e.to_string(), "test.txt:2: radius -0.3 must be > 0");
    }
}
