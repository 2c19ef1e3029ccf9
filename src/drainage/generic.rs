//! Generic pore networks from two CSV files, the arrays OpenPNM users have:
//!
//! * `pores.csv`: `id,volume,is_inlet,is_outlet`
//! * `throats.csv`: `id,pore1,pore2,entry_pressure`
//!
//! or from the one file OpenPNM's `network_to_csv`/`project_to_csv` writes (pore and throat
//! columns side by side, the shorter table's rows left empty).
//!
//! Columns are found by header name (any order; other columns are ignored), each under any of
//! its names ([`PORE_COLUMNS`], [`THROAT_COLUMNS`]): ours, `pore_id`/`throat_id`, and
//! OpenPNM's export names (`pore.volume`, `pore.inlet`, `pore.outlet`, `throat.conns[0]`,
//! `throat.conns[1]`, `throat.entry_pressure`, also behind an object prefix such as
//! `net.pore.volume`). Without an id column, the ids are the row numbers 0, 1, 2, … (OpenPNM's
//! indices). A row whose wanted fields are all empty is skipped. Ids are integers (an integral
//! float such as `3.0`, as pandas writes a column with gaps, is accepted), unique per file;
//! `pore1`/`pore2` name pore ids. Booleans are `0/1` or `true/false` (any case).
//! Volumes must be finite and ≥ 0; entry pressures may be ±inf (`inf`: never invades) but not
//! NaN. There must be at least one inlet. Every error names the file, the line and the value.
//!
//! Semantics of the resulting [`DrainageNetwork`]: inlets are the NW reservoir (non-wetting from
//! the start), outlets the W reservoir; pores have no entry pressure of their own (the body
//! criterion is off); `sw` counts the pores that are neither inlet nor outlet, `sw_with_walls`
//! counts every pore (inlets non-wetting, outlets wetting). The invasion rules (`>` or `≥`,
//! whether the front passes through outlets) are chosen separately ([`super::Rules`]).

use super::network::DrainageNetwork;
use crate::output::text::clip;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A generic network with the ids it was read with.
#[derive(Clone, Debug, PartialEq)]
pub struct GenericNetwork {
    pub pore_ids: Vec<i64>,
    pub throat_ids: Vec<i64>,
    pub network: DrainageNetwork,
}

/// What can be wrong with generic network files.
#[derive(Debug, thiserror::Error)]
pub enum GenericError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: line {line}: {message}", path.display())]
    Csv {
        path: PathBuf,
        line: u64,
        message: String,
    },
    #[error("{}: missing column `{column}` (under any of the names `{names}`; header has: {})", path.display(), clip(.header))]
    MissingColumn {
        path: PathBuf,
        column: &'static str,
        names: String,
        header: String,
    },
    #[error("{}: line {line}: {column} `{}` {why}", path.display(), clip(.value))]
    BadValue {
        path: PathBuf,
        line: u64,
        column: &'static str,
        value: String,
        why: &'static str,
    },
    #[error("{}: line {line}: duplicate id {id} (first on line {first_line})", path.display())]
    DuplicateId {
        path: PathBuf,
        line: u64,
        id: i64,
        first_line: u64,
    },
    #[error("{}: line {line}: {column} {id} is not a pore id in pores.csv", path.display())]
    UnknownPore {
        path: PathBuf,
        line: u64,
        column: &'static str,
        id: i64,
    },
    #[error("{}: line {line}: throat {id} connects pore {pore} to itself", path.display())]
    SelfLoop {
        path: PathBuf,
        line: u64,
        id: i64,
        pore: i64,
    },
    #[error("{}: no pore has is_inlet set: drainage needs at least one inlet", path.display())]
    NoInlet { path: PathBuf },
    #[error("{}: no pores", path.display())]
    NoPores { path: PathBuf },
}

/// One wanted column: its names, the first ours (used in messages), and whether it may be
/// absent (then its fields are empty).
#[derive(Clone, Copy, Debug)]
pub struct Column {
    pub names: &'static [&'static str],
    pub optional: bool,
}

const fn col(names: &'static [&'static str], optional: bool) -> Column {
    Column { names, optional }
}

/// The columns of the pore table: id (optional), volume, is_inlet, is_outlet.
pub const PORE_COLUMNS: [Column; 4] = [
    col(&["id", "pore_id", "pore.id"], true),
    col(&["volume", "pore.volume"], false),
    col(&["is_inlet", "pore.inlet", "pore.is_inlet"], false),
    col(&["is_outlet", "pore.outlet", "pore.is_outlet"], false),
];

/// The columns of the throat table: id (optional), pore1, pore2, entry_pressure.
pub const THROAT_COLUMNS: [Column; 4] = [
    col(&["id", "throat_id", "throat.id"], true),
    col(&["pore1", "throat.conns[0]"], false),
    col(&["pore2", "throat.conns[1]"], false),
    col(&["entry_pressure", "throat.entry_pressure"], false),
];

/// Whether header `h` is the column `name`: equal, or (for OpenPNM's dotted names) `name`
/// behind an object prefix (`net.pore.volume`, as `project_to_csv` writes).
fn is_column(h: &str, name: &str) -> bool {
    h == name
        || (name.contains('.')
            && h.len() > name.len()
            && h.ends_with(name)
            && h.as_bytes()[h.len() - name.len() - 1] == b'.')
}

/// Streams the rows of one table: `row(line, fields)` gets each record's wanted fields (trimmed)
/// in the order of `wanted` (an absent optional column gives empty fields; a row whose fields
/// are all empty is skipped). A structural CSV error anywhere in the file is reported before a
/// value error of an earlier row (as when the whole table is read first): after `row` fails,
/// the rest of the file is still scanned for one.
fn for_each_row(
    path: &Path,
    text: &str,
    wanted: &[Column],
    mut row: impl FnMut(u64, &[&str]) -> Result<(), GenericError>,
) -> Result<usize, GenericError> {
    // Fields are trimmed of ASCII whitespace here rather than by the reader (whose trimming
    // builds a new record per row).
    let mut rdr = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let csv_err = |e: csv::Error| GenericError::Csv {
        path: path.to_path_buf(),
        line: e.position().map(|p| p.line()).unwrap_or(0),
        message: e.to_string(),
    };
    let header: Vec<String> = rdr
        .byte_headers()
        .map_err(csv_err)?
        .iter()
        .map(|h| trim(h).to_string())
        .collect();
    let columns = find_columns(path, &header, wanted)?;
    let mut rec = csv::ByteRecord::new();
    let mut rows = 0usize;
    loop {
        match rdr.read_byte_record(&mut rec) {
            Err(e) => return Err(csv_err(e)),
            Ok(false) => return Ok(rows),
            Ok(true) => {}
        }
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        let mut fields = [""; 8];
        for (k, &c) in columns.iter().enumerate() {
            fields[k] = trim(rec.get(c).unwrap_or(b""));
        }
        if fields.iter().all(|f| f.is_empty()) {
            continue;
        }
        rows += 1;
        if let Err(e) = row(line, &fields[..columns.len()]) {
            loop {
                match rdr.read_byte_record(&mut rec) {
                    Err(c) => return Err(csv_err(c)),
                    Ok(false) => return Err(e),
                    Ok(true) => {}
                }
            }
        }
    }
}

/// The index in `header` of each wanted column (`usize::MAX` for an absent optional one).
fn find_columns<S: AsRef<str>>(
    path: &Path,
    header: &[S],
    wanted: &[Column],
) -> Result<Vec<usize>, GenericError> {
    let mut columns = Vec::with_capacity(wanted.len());
    for w in wanted {
        let found = w
            .names
            .iter()
            .find_map(|name| header.iter().position(|h| is_column(h.as_ref(), name)));
        match found {
            Some(i) => columns.push(i),
            None if w.optional => columns.push(usize::MAX),
            None => {
                return Err(GenericError::MissingColumn {
                    path: path.to_path_buf(),
                    column: w.names[0],
                    names: w.names.join("`, `"),
                    header: header
                        .iter()
                        .map(|h| h.as_ref())
                        .collect::<Vec<_>>()
                        .join(","),
                })
            }
        }
    }
    assert!(columns.len() <= 8, "at most 8 wanted columns");
    Ok(columns)
}

/// A field without its surrounding ASCII whitespace (the text is a `str`, and the reader
/// splits only at ASCII bytes, so a field is UTF-8).
fn trim(f: &[u8]) -> &str {
    std::str::from_utf8(f)
        .unwrap_or("")
        .trim_matches(|c: char| c.is_ascii_whitespace())
}

/// Names the file of a value error.
struct Fields<'a> {
    path: &'a Path,
}

impl Fields<'_> {
    fn bad(&self, line: u64, column: &'static str, value: &str, why: &'static str) -> GenericError {
        GenericError::BadValue {
            path: self.path.to_path_buf(),
            line,
            column,
            value: value.to_string(),
            why,
        }
    }

    fn int(&self, line: u64, v: &str, name: &'static str) -> Result<i64, GenericError> {
        int_value(v).ok_or_else(|| self.bad(line, name, v, "is not an integer"))
    }

    /// The id in `v`, or the row number when the table has no id column.
    fn id(&self, line: u64, v: &str, row: usize) -> Result<i64, GenericError> {
        if v.is_empty() {
            Ok(row as i64)
        } else {
            self.int(line, v, "id")
        }
    }

    fn float(&self, line: u64, v: &str, name: &'static str) -> Result<f64, GenericError> {
        let x = float_value(v).ok_or_else(|| self.bad(line, name, v, "is not a number"))?;
        if x.is_nan() {
            return Err(self.bad(line, name, v, "is NaN"));
        }
        Ok(x)
    }

    fn boolean(&self, line: u64, v: &str, name: &'static str) -> Result<bool, GenericError> {
        bool_value(v).ok_or_else(|| self.bad(line, name, v, "is not a boolean (0/1/true/false)"))
    }
}

/// An integer field: an integer, or an integral float (pandas writes an integer column with
/// gaps as floats: `3.0`).
fn int_value(v: &str) -> Option<i64> {
    v.parse::<i64>().ok().or_else(|| match v.parse::<f64>() {
        Ok(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => Some(x as i64),
        _ => None,
    })
}

/// A float field (NaN included).
fn float_value(v: &str) -> Option<f64> {
    v.parse::<f64>().ok()
}

/// A boolean field: `0/1` or `true/false` (any case).
fn bool_value(v: &str) -> Option<bool> {
    match v.as_bytes() {
        b"1" => Some(true),
        b"0" => Some(false),
        _ if v.eq_ignore_ascii_case("true") => Some(true),
        _ if v.eq_ignore_ascii_case("false") => Some(false),
        _ => None,
    }
}

/// Ids to row indices: while the ids are 0, 1, 2, … (OpenPNM's), the id is the index and
/// nothing is stored; from the first other id on, a hash map (with the line of each id).
#[derive(Default)]
struct IdIndex {
    /// Rows so far.
    n: usize,
    /// The lines of the rows while the ids are dense (to name a duplicate's first line).
    lines: Vec<u64>,
    map: Option<HashMap<i64, (u32, u64)>>,
}

impl IdIndex {
    /// Adds the next row's id; the line of its first occurrence if it is a repeat.
    fn insert(&mut self, id: i64, line: u64) -> Result<(), u64> {
        if self.map.is_none() {
            if id == self.n as i64 {
                self.lines.push(line);
                self.n += 1;
                return Ok(());
            }
            let map: HashMap<i64, (u32, u64)> = self
                .lines
                .iter()
                .enumerate()
                .map(|(i, &l)| (i as i64, (i as u32, l)))
                .collect();
            self.map = Some(map);
            self.lines = Vec::new();
        }
        let map = self.map.as_mut().expect("just made");
        if let Some(&(_, first)) = map.get(&id) {
            return Err(first);
        }
        map.insert(id, (self.n as u32, line));
        self.n += 1;
        Ok(())
    }

    /// The row of `id`.
    fn get(&self, id: i64) -> Option<u32> {
        match &self.map {
            None => (0..self.n as i64).contains(&id).then_some(id as u32),
            Some(m) => m.get(&id).map(|&(i, _)| i),
        }
    }
}

/// Reads `pores.csv` and `throats.csv` from the directory `dir`, or both tables from the one
/// file `dir` (OpenPNM's `network_to_csv` export).
pub fn read_generic(dir: &Path) -> Result<GenericNetwork, GenericError> {
    let read = |path: PathBuf| -> Result<(PathBuf, String), GenericError> {
        let text = std::fs::read_to_string(&path).map_err(|source| GenericError::Io {
            path: path.clone(),
            source,
        })?;
        Ok((path, text))
    };
    if dir.is_file() {
        let (p, t) = read(dir.to_path_buf())?;
        return parse_generic(&p, &t, &p, &t);
    }
    let (pp, pt) = read(dir.join("pores.csv"))?;
    let (tp, tt) = read(dir.join("throats.csv"))?;
    parse_generic(&pp, &pt, &tp, &tt)
}

/// Parses the two tables (paths only name them in errors).
///
/// Tables without quotes (as OpenPNM and pandas write numbers) are parsed in parallel over
/// runs of whole lines ([`fast`]); any table that path does not take, and any fault it meets,
/// goes to the line-by-line reader below, so the result and every message are the reader's.
pub fn parse_generic(
    pores_path: &Path,
    pores_text: &str,
    throats_path: &Path,
    throats_text: &str,
) -> Result<GenericNetwork, GenericError> {
    if let Some(g) = fast::parse(pores_text, throats_text) {
        return Ok(g);
    }
    parse_serial(pores_path, pores_text, throats_path, throats_text)
}

/// [`parse_generic`] with the `csv` reader, one row after the other.
fn parse_serial(
    pores_path: &Path,
    pores_text: &str,
    throats_path: &Path,
    throats_text: &str,
) -> Result<GenericNetwork, GenericError> {
    let f = Fields { path: pores_path };
    let mut pore_ids = Vec::new();
    let mut index = IdIndex::default();
    let mut volume = Vec::new();
    let mut inlet = Vec::new();
    let mut outlet = Vec::new();
    let guess = pores_text.len() / 24;
    pore_ids.reserve(guess);
    volume.reserve(guess);
    let n = for_each_row(pores_path, pores_text, &PORE_COLUMNS, |line, r| {
        let id = f.id(line, r[0], pore_ids.len())?;
        let v = f.float(line, r[1], "volume")?;
        if !v.is_finite() {
            return Err(f.bad(line, "volume", r[1], "is not finite"));
        }
        if v < 0.0 {
            return Err(f.bad(line, "volume", r[1], "is negative"));
        }
        let i = f.boolean(line, r[2], "is_inlet")?;
        let o = f.boolean(line, r[3], "is_outlet")?;
        index
            .insert(id, line)
            .map_err(|first_line| GenericError::DuplicateId {
                path: pores_path.to_path_buf(),
                line,
                id,
                first_line,
            })?;
        pore_ids.push(id);
        volume.push(v);
        inlet.push(i);
        outlet.push(o);
        Ok(())
    })?;
    if n == 0 {
        return Err(GenericError::NoPores {
            path: pores_path.to_path_buf(),
        });
    }
    if !inlet.iter().any(|&b| b) {
        return Err(GenericError::NoInlet {
            path: pores_path.to_path_buf(),
        });
    }

    let f = Fields { path: throats_path };
    let guess = throats_text.len() / 32;
    let mut throat_ids = Vec::with_capacity(guess);
    let mut seen = IdIndex::default();
    let mut throat_pores = Vec::with_capacity(guess);
    let mut entry = Vec::with_capacity(guess);
    for_each_row(throats_path, throats_text, &THROAT_COLUMNS, |line, r| {
        let id = f.id(line, r[0], throat_ids.len())?;
        let mut ends = [0u32; 2];
        let mut raw = [0i64; 2];
        for (k, name) in [(1usize, "pore1"), (2, "pore2")] {
            let pid = f.int(line, r[k], name)?;
            raw[k - 1] = pid;
            ends[k - 1] = index.get(pid).ok_or(GenericError::UnknownPore {
                path: throats_path.to_path_buf(),
                line,
                column: name,
                id: pid,
            })?;
        }
        if ends[0] == ends[1] {
            return Err(GenericError::SelfLoop {
                path: throats_path.to_path_buf(),
                line,
                id,
                pore: raw[0],
            });
        }
        let e = f.float(line, r[3], "entry_pressure")?;
        seen.insert(id, line)
            .map_err(|first_line| GenericError::DuplicateId {
                path: throats_path.to_path_buf(),
                line,
                id,
                first_line,
            })?;
        throat_ids.push(id);
        throat_pores.push(ends);
        entry.push(e);
        Ok(())
    })?;

    Ok(assemble(
        pore_ids,
        throat_ids,
        volume,
        inlet,
        outlet,
        throat_pores,
        entry,
    ))
}

/// The network of the tables' columns.
fn assemble(
    pore_ids: Vec<i64>,
    throat_ids: Vec<i64>,
    volume: Vec<f64>,
    inlet: Vec<bool>,
    outlet: Vec<bool>,
    throat_pores: Vec<[u32; 2]>,
    entry: Vec<f64>,
) -> GenericNetwork {
    let n = volume.len();
    let reservoir: Vec<bool> = (0..n).map(|p| inlet[p] || outlet[p]).collect();
    GenericNetwork {
        pore_ids,
        throat_ids,
        network: DrainageNetwork {
            pore_volume: volume,
            pore_entry_pressure: vec![f64::NEG_INFINITY; n],
            touches_w: outlet,
            touches_nw: inlet,
            in_saturation: reservoir.iter().map(|&r| !r).collect(),
            in_saturation_with_walls: vec![true; n],
            throat_pores,
            throat_entry_pressure: entry,
        },
    }
}

/// The parallel reader of quote-free tables. It gives up (`None`) at anything it does not
/// handle exactly as the `csv` reader with [`for_each_row`] does, and at every fault (whose
/// message is then the serial reader's): a quote anywhere, a byte-order mark, a carriage
/// return other than before a line feed, a row whose field count differs from the header's,
/// more than [`fast::MAX_FIELDS`] columns, a missing column, any bad value, duplicate id,
/// unknown pore, self-loop, no pores, no inlet. What it accepts it reads as the serial reader
/// does: the same value parsers, the same skipped rows (blank lines; rows whose wanted fields
/// are all empty), the same id rules.
mod fast {
    use super::*;
    use rayon::prelude::*;

    /// The most columns a table read here may have.
    pub const MAX_FIELDS: usize = 64;

    /// The wanted fields of the rows of one run of lines, parsed by `row`.
    fn rows<T: Send>(
        text: &str,
        n_fields: usize,
        columns: &[usize],
        row: impl Fn(&[&str]) -> Option<T> + Sync,
    ) -> Option<Vec<Vec<T>>> {
        let pieces = line_runs(text, (text.len() >> 18).clamp(1, 4096));
        pieces
            .into_par_iter()
            .map(|piece| {
                let mut out = Vec::with_capacity(piece.len() / 32 + 1);
                let mut all = [""; MAX_FIELDS];
                let mut wanted = [""; 8];
                let bytes = piece.as_bytes();
                let mut at = 0;
                while at < bytes.len() {
                    // one line, split at commas in the same pass: it ends at a line feed (a
                    // carriage return just before it, or at the end, is dropped; one anywhere
                    // else goes to the serial reader)
                    let mut count = 0;
                    let mut field = at;
                    let mut i = at;
                    let end = loop {
                        match bytes.get(i) {
                            None | Some(b'\n') => break i,
                            Some(b'\r') if matches!(bytes.get(i + 1), None | Some(b'\n')) => {
                                break i
                            }
                            Some(b'\r') => return None,
                            Some(b',') => {
                                if count + 1 == n_fields {
                                    return None;
                                }
                                all[count] = &piece[field..i];
                                count += 1;
                                field = i + 1;
                            }
                            _ => {}
                        }
                        i += 1;
                    };
                    let next = if bytes.get(end) == Some(&b'\r') {
                        end + 2
                    } else {
                        end + 1
                    };
                    if end == at {
                        at = next;
                        continue;
                    }
                    all[count] = &piece[field..end];
                    count += 1;
                    at = next;
                    if count != n_fields {
                        return None;
                    }
                    for (k, &c) in columns.iter().enumerate() {
                        wanted[k] = if c == usize::MAX {
                            ""
                        } else {
                            trim_str(all[c])
                        };
                    }
                    let wanted = &wanted[..columns.len()];
                    if wanted.iter().all(|f| f.is_empty()) {
                        continue;
                    }
                    out.push(row(wanted)?);
                }
                Some(out)
            })
            .collect()
    }

    /// As [`trim`]: ASCII whitespace off both ends (bytes, not chars: the same here).
    fn trim_str(f: &str) -> &str {
        f.trim_ascii()
    }

    /// Splits `text` into about `n` runs of whole lines.
    fn line_runs(text: &str, n: usize) -> Vec<&str> {
        let bytes = text.as_bytes();
        let target = (bytes.len() / n.max(1)).max(1);
        let mut runs = Vec::with_capacity(n + 1);
        let mut start = 0;
        while start < bytes.len() {
            let mut end = (start + target).min(bytes.len());
            while end < bytes.len() && bytes[end - 1] != b'\n' {
                end += 1;
            }
            runs.push(&text[start..end]);
            start = end;
        }
        runs
    }

    /// The table's header fields, column indices of `wanted` and the text after the header.
    fn split_header<'a>(text: &'a str, wanted: &[Column]) -> Option<(usize, Vec<usize>, &'a str)> {
        if text.starts_with('\u{feff}') || text.contains('"') {
            return None;
        }
        let mut rest = text;
        loop {
            let (line, after) = rest.split_once('\n').unwrap_or((rest, ""));
            let line = line.strip_suffix('\r').unwrap_or(line);
            if line.contains('\r') {
                return None;
            }
            if !line.is_empty() {
                let header: Vec<&str> = line.split(',').map(trim_str).collect();
                if header.len() > MAX_FIELDS {
                    return None;
                }
                let columns = find_columns(Path::new(""), &header, wanted).ok()?;
                return Some((header.len(), columns, after));
            }
            if after.is_empty() {
                return None;
            }
            rest = after;
        }
    }

    pub fn parse(pores_text: &str, throats_text: &str) -> Option<GenericNetwork> {
        let (n_fields, columns, body) = split_header(pores_text, &PORE_COLUMNS)?;
        let chunks = rows(body, n_fields, &columns, |r| {
            let id = if r[0].is_empty() {
                None
            } else {
                Some(int_value(r[0])?)
            };
            let v = float_value(r[1])?;
            if !v.is_finite() || v < 0.0 {
                return None;
            }
            Some((id, v, bool_value(r[2])?, bool_value(r[3])?))
        })?;
        let n: usize = chunks.iter().map(Vec::len).sum();
        let mut index = IdIndex::default();
        let mut pore_ids = Vec::with_capacity(n);
        let mut volume = Vec::with_capacity(n);
        let mut inlet = Vec::with_capacity(n);
        let mut outlet = Vec::with_capacity(n);
        for (id, v, i, o) in chunks.into_iter().flatten() {
            let id = id.unwrap_or(pore_ids.len() as i64);
            index.insert(id, 0).ok()?;
            pore_ids.push(id);
            volume.push(v);
            inlet.push(i);
            outlet.push(o);
        }
        if n == 0 || !inlet.iter().any(|&b| b) {
            return None;
        }

        let (n_fields, columns, body) = split_header(throats_text, &THROAT_COLUMNS)?;
        let chunks = rows(body, n_fields, &columns, |r| {
            let id = if r[0].is_empty() {
                None
            } else {
                Some(int_value(r[0])?)
            };
            let (a, b) = (int_value(r[1])?, int_value(r[2])?);
            let e = float_value(r[3])?;
            if e.is_nan() {
                return None;
            }
            Some((id, a, b, e))
        })?;
        let m: usize = chunks.iter().map(Vec::len).sum();
        let mut seen = IdIndex::default();
        let mut throat_ids = Vec::with_capacity(m);
        let mut throat_pores = Vec::with_capacity(m);
        let mut entry = Vec::with_capacity(m);
        for (id, a, b, e) in chunks.into_iter().flatten() {
            let id = id.unwrap_or(throat_ids.len() as i64);
            let ends = [index.get(a)?, index.get(b)?];
            if ends[0] == ends[1] {
                return None;
            }
            seen.insert(id, 0).ok()?;
            throat_ids.push(id);
            throat_pores.push(ends);
            entry.push(e);
        }
        Some(assemble(
            pore_ids,
            throat_ids,
            volume,
            inlet,
            outlet,
            throat_pores,
            entry,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(p: &str, t: &str) -> Result<GenericNetwork, GenericError> {
        parse_generic(Path::new("pores.csv"), p, Path::new("throats.csv"), t)
    }

    const PORES: &str = "id,volume,is_inlet,is_outlet\n7,1.0,1,0\n8,2.5,0,0\n9,0.5,False,TRUE\n";
    const THROATS: &str = "id,pore1,pore2,entry_pressure\n0,7,8,1.5\n1,8,9,inf\n";

    #[test]
    fn reads_ids_flags_and_columns_in_any_order() {
        let g = parse(PORES, THROATS).unwrap();
        assert_eq!(g.pore_ids, vec![7, 8, 9]);
        assert_eq!(g.network.throat_pores, vec![[0, 1], [1, 2]]);
        assert_eq!(g.network.touches_nw, vec![true, false, false]);
        assert_eq!(g.network.touches_w, vec![false, false, true]);
        assert_eq!(g.network.in_saturation, vec![false, true, false]);
        assert_eq!(g.network.throat_entry_pressure[1], f64::INFINITY);
        let shuffled =
            "is_outlet,extra,volume,id,is_inlet\n0,x,1.0,7,1\n0,y,2.5,8,0\n1,z,0.5,9,0\n";
        assert_eq!(parse(shuffled, THROATS).unwrap().network, g.network);
    }

    fn err(p: &str, t: &str) -> String {
        parse(p, t).unwrap_err().to_string()
    }

    #[test]
    fn errors_name_file_line_and_value() {
        assert_eq!(
            err(
                "id,volume,is_inlet,is_outlet\n1,1.0,1,0\n2,abc,0,0\n",
                THROATS
            ),
            "pores.csv: line 3: volume `abc` is not a number"
        );
        assert_eq!(
            err("id,volume,is_inlet,is_outlet\n1,NaN,1,0\n", THROATS),
            "pores.csv: line 2: volume `NaN` is NaN"
        );
        assert_eq!(
            err("id,volume,is_inlet,is_outlet\n1,-0.5,1,0\n", THROATS),
            "pores.csv: line 2: volume `-0.5` is negative"
        );
        assert_eq!(
            err("id,volume,is_inlet,is_outlet\n1,1,1,0\n1,1,0,0\n", THROATS),
            "pores.csv: line 3: duplicate id 1 (first on line 2)"
        );
        assert_eq!(
            err("id,volume,is_inlet,is_outlet\n1,1,0,0\n2,1,0,1\n", THROATS),
            "pores.csv: no pore has is_inlet set: drainage needs at least one inlet"
        );
        assert_eq!(
            err("id,volume,is_inlet,is_outlet\n1,1,yes,0\n", THROATS),
            "pores.csv: line 2: is_inlet `yes` is not a boolean (0/1/true/false)"
        );
        assert_eq!(
            err(
                PORES,
                "id,pore1,pore2,entry_pressure\n0,7,8,1.5\n1,8,42,2\n"
            ),
            "throats.csv: line 3: pore2 42 is not a pore id in pores.csv"
        );
        assert_eq!(
            err(PORES, "id,pore1,pore2,entry_pressure\n0,7,8,nan\n"),
            "throats.csv: line 2: entry_pressure `nan` is NaN"
        );
        assert_eq!(
            err(PORES, "id,pore1,pore2,entry_pressure\n0,7,8,1\n0,8,9,1\n"),
            "throats.csv: line 3: duplicate id 0 (first on line 2)"
        );
        assert_eq!(
            err(PORES, "id,pore1,pore2,entry_pressure\n0,7,7,1\n"),
            "throats.csv: line 2: throat 0 connects pore 7 to itself"
        );
        assert_eq!(
            err(PORES, "id,pore1,entry_pressure\n0,7,1\n"),
            "throats.csv: missing column `pore2` (under any of the names `pore2`, `throat.conns[1]`; header has: id,pore1,entry_pressure)"
        );
        assert_eq!(
            err(PORES, "id,pore1,pore2,entry_pressure\n0,7.5,8,1\n"),
            "throats.csv: line 2: pore1 `7.5` is not an integer"
        );
        assert!(err(PORES, "id,pore1,pore2,entry_pressure\n0,7,8\n")
            .starts_with("throats.csv: line 2:"));
    }

    /// Random tables, mostly well formed, with the faults and forms the fast reader gives up
    /// at or must read as the `csv` reader does: CRLF, lone CR, blank lines, padded fields,
    /// quotes, missing or extra fields, columns in any order, no id column, bad values,
    /// repeated or unknown ids.
    fn random_tables(seed: u64) -> (String, String) {
        struct R(u64, usize);
        impl R {
            fn below(&mut self, n: usize) -> usize {
                self.0 ^= self.0 << 13;
                self.0 ^= self.0 >> 7;
                self.0 ^= self.0 << 17;
                (self.0 % n as u64) as usize
            }
            fn pick(&mut self, of: &[&str]) -> String {
                of[self.below(of.len())].to_string()
            }
            /// `good`, or now and then a form or fault around it.
            fn odd(&mut self, good: String) -> String {
                if self.1 == 0 {
                    return good;
                }
                match self.below(self.1) {
                    0 => String::new(),
                    1 => format!(" {good} "),
                    2 => format!("\"{good}\""),
                    3 => "x".into(),
                    4 => "nan".into(),
                    5 => "3.0".into(),
                    6 => "-1".into(),
                    _ => good,
                }
            }
            fn end(&mut self) -> &'static str {
                match self.below(40) {
                    0 => "\r\n\n",
                    1 if self.1 > 0 => "\r",
                    2..=6 => "\r\n",
                    _ => "\n",
                }
            }
        }
        // every other table is clean (the fast reader takes it), the others have faults
        let mut r = R(seed.wrapping_mul(0x9e3779b97f4a7c15) | 1, 0);
        r.1 = [0, 300, 60][r.below(3)];
        let n = 2 + r.below(30);
        let ids = r.below(3) > 0;
        let mut p = String::new();
        if r.below(10) == 0 {
            p.push('\n');
        }
        p.push_str(if ids {
            "is_outlet,id,volume,extra,is_inlet\n"
        } else {
            "is_outlet,volume,extra,is_inlet\n"
        });
        for i in 0..n {
            let good = r.pick(&["0", "1", "true"]);
            let mut f = vec![r.odd(good)];
            if ids {
                f.push(r.odd((i + 3).to_string()));
            }
            let v = format!("{}", r.below(100) as f64 / 7.0);
            f.push(r.odd(v));
            f.push(r.odd("e".into()));
            let good = r.pick(&["1", "0", "False"]);
            f.push(r.odd(good));
            if r.1 > 0 && r.below(r.1) == 0 {
                f.pop();
            }
            p.push_str(&f.join(","));
            p.push_str(r.end());
        }
        let mut t = String::from("id,pore1,pore2,entry_pressure\n");
        let shift = if ids { 3 } else { 0 };
        for i in 0..2 * n {
            let id = r.odd(i.to_string());
            let a0 = r.below(n);
            let a = (a0 + shift).to_string();
            let a = r.odd(a);
            let b = ((a0 + 1 + r.below(n - 1)) % n + shift).to_string();
            let b = r.odd(b);
            let e = r.pick(&["1.5", "inf", "-2e3", "0"]);
            let e = r.odd(e);
            t.push_str(&[id, a, b, e].join(","));
            t.push_str(r.end());
        }
        (p, t)
    }

    #[test]
    fn the_fast_reader_reads_as_the_serial_one() {
        let (pp, tp) = (Path::new("pores.csv"), Path::new("throats.csv"));
        let mut taken = [0usize; 2];
        for seed in 0..4000 {
            let (p, t) = random_tables(seed);
            let serial = parse_serial(pp, &p, tp, &t);
            match fast::parse(&p, &t) {
                Some(g) => {
                    taken[0] += 1;
                    assert_eq!(serial.as_ref().ok(), Some(&g), "{p}\n{t}");
                }
                None => taken[1] += 1,
            }
            let whole = parse_generic(pp, &p, tp, &t);
            assert_eq!(
                whole.map_err(|e| e.to_string()),
                serial.map_err(|e| e.to_string())
            );
        }
        assert!(taken.iter().all(|&k| k > 200), "{taken:?}");
    }

    #[test]
    fn missing_files_are_reported_by_path() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_generic(dir.path()).unwrap_err();
        assert!(matches!(e, GenericError::Io { .. }));
        assert!(e.to_string().contains("pores.csv"));
    }
}
