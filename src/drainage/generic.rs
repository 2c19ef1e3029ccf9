//! Generic pore networks from two CSV files, the arrays OpenPNM users have:
//!
//! * `pores.csv`: `id,volume,is_inlet,is_outlet`
//! * `throats.csv`: `id,pore1,pore2,entry_pressure`
//!
//! Columns are found by header name (any order; other columns are ignored). Ids are integers,
//! unique per file; `pore1`/`pore2` name pore ids. Booleans are `0/1` or `true/false` (any case).
//! Volumes must be finite and ≥ 0; entry pressures may be ±inf (`inf`: never invades) but not
//! NaN. There must be at least one inlet. Every error names the file, the line and the value.
//!
//! Semantics of the resulting [`DrainageNetwork`]: inlets are the NW reservoir (non-wetting from
//! the start), outlets the W reservoir; pores have no entry pressure of their own (the body
//! criterion is off); `sw` counts the pores that are neither inlet nor outlet, `sw_with_walls`
//! counts every pore (inlets non-wetting, outlets wetting). The invasion rules (`>` or `≥`,
//! whether the front passes through outlets) are chosen separately ([`super::Rules`]).

use super::network::DrainageNetwork;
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
    #[error("{}: missing column `{column}` (header has: {header})", path.display())]
    MissingColumn {
        path: PathBuf,
        column: &'static str,
        header: String,
    },
    #[error("{}: line {line}: {column} `{value}` {why}", path.display())]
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

struct Table {
    path: PathBuf,
    rows: Vec<(u64, csv::StringRecord)>,
    columns: Vec<usize>,
}

fn read_table(path: &Path, text: &str, wanted: &[&'static str]) -> Result<Table, GenericError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let csv_err = |e: csv::Error| GenericError::Csv {
        path: path.to_path_buf(),
        line: e.position().map(|p| p.line()).unwrap_or(0),
        message: e.to_string(),
    };
    let header = rdr.headers().map_err(csv_err)?.clone();
    let mut columns = Vec::with_capacity(wanted.len());
    for &w in wanted {
        let i = header
            .iter()
            .position(|h| h == w)
            .ok_or_else(|| GenericError::MissingColumn {
                path: path.to_path_buf(),
                column: w,
                header: header.iter().collect::<Vec<_>>().join(","),
            })?;
        columns.push(i);
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        rows.push((line, rec));
    }
    Ok(Table {
        path: path.to_path_buf(),
        rows,
        columns,
    })
}

impl Table {
    fn field<'r>(&self, rec: &'r csv::StringRecord, c: usize) -> &'r str {
        rec.get(self.columns[c]).unwrap_or("")
    }

    fn bad(&self, line: u64, column: &'static str, value: &str, why: &'static str) -> GenericError {
        GenericError::BadValue {
            path: self.path.clone(),
            line,
            column,
            value: value.to_string(),
            why,
        }
    }

    fn int(
        &self,
        line: u64,
        rec: &csv::StringRecord,
        c: usize,
        name: &'static str,
    ) -> Result<i64, GenericError> {
        let v = self.field(rec, c);
        v.parse::<i64>()
            .map_err(|_| self.bad(line, name, v, "is not an integer"))
    }

    fn float(
        &self,
        line: u64,
        rec: &csv::StringRecord,
        c: usize,
        name: &'static str,
    ) -> Result<f64, GenericError> {
        let v = self.field(rec, c);
        let x = v
            .parse::<f64>()
            .map_err(|_| self.bad(line, name, v, "is not a number"))?;
        if x.is_nan() {
            return Err(self.bad(line, name, v, "is NaN"));
        }
        Ok(x)
    }

    fn boolean(
        &self,
        line: u64,
        rec: &csv::StringRecord,
        c: usize,
        name: &'static str,
    ) -> Result<bool, GenericError> {
        let v = self.field(rec, c);
        match v.to_ascii_lowercase().as_str() {
            "1" | "true" => Ok(true),
            "0" | "false" => Ok(false),
            _ => Err(self.bad(line, name, v, "is not a boolean (0/1/true/false)")),
        }
    }
}

/// Reads `pores.csv` and `throats.csv` from `dir`.
pub fn read_generic(dir: &Path) -> Result<GenericNetwork, GenericError> {
    let read = |name: &str| -> Result<(PathBuf, String), GenericError> {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).map_err(|source| GenericError::Io {
            path: path.clone(),
            source,
        })?;
        Ok((path, text))
    };
    let (pp, pt) = read("pores.csv")?;
    let (tp, tt) = read("throats.csv")?;
    parse_generic(&pp, &pt, &tp, &tt)
}

/// Parses the two tables (paths only name them in errors).
pub fn parse_generic(
    pores_path: &Path,
    pores_text: &str,
    throats_path: &Path,
    throats_text: &str,
) -> Result<GenericNetwork, GenericError> {
    let pt = read_table(
        pores_path,
        pores_text,
        &["id", "volume", "is_inlet", "is_outlet"],
    )?;
    let n = pt.rows.len();
    if n == 0 {
        return Err(GenericError::NoPores {
            path: pores_path.to_path_buf(),
        });
    }
    let mut pore_ids = Vec::with_capacity(n);
    let mut index: HashMap<i64, (u32, u64)> = HashMap::with_capacity(n);
    let mut volume = Vec::with_capacity(n);
    let mut inlet = Vec::with_capacity(n);
    let mut outlet = Vec::with_capacity(n);
    for (line, rec) in &pt.rows {
        let line = *line;
        let id = pt.int(line, rec, 0, "id")?;
        let v = pt.float(line, rec, 1, "volume")?;
        if !v.is_finite() {
            return Err(pt.bad(line, "volume", pt.field(rec, 1), "is not finite"));
        }
        if v < 0.0 {
            return Err(pt.bad(line, "volume", pt.field(rec, 1), "is negative"));
        }
        let i = pt.boolean(line, rec, 2, "is_inlet")?;
        let o = pt.boolean(line, rec, 3, "is_outlet")?;
        if let Some(&(_, first_line)) = index.get(&id) {
            return Err(GenericError::DuplicateId {
                path: pt.path.clone(),
                line,
                id,
                first_line,
            });
        }
        index.insert(id, (pore_ids.len() as u32, line));
        pore_ids.push(id);
        volume.push(v);
        inlet.push(i);
        outlet.push(o);
    }
    if !inlet.iter().any(|&b| b) {
        return Err(GenericError::NoInlet {
            path: pores_path.to_path_buf(),
        });
    }

    let tt = read_table(
        throats_path,
        throats_text,
        &["id", "pore1", "pore2", "entry_pressure"],
    )?;
    let mut throat_ids = Vec::with_capacity(tt.rows.len());
    let mut seen: HashMap<i64, u64> = HashMap::with_capacity(tt.rows.len());
    let mut throat_pores = Vec::with_capacity(tt.rows.len());
    let mut entry = Vec::with_capacity(tt.rows.len());
    for (line, rec) in &tt.rows {
        let line = *line;
        let id = tt.int(line, rec, 0, "id")?;
        let mut ends = [0u32; 2];
        let mut raw = [0i64; 2];
        for (k, name) in [(1usize, "pore1"), (2, "pore2")] {
            let pid = tt.int(line, rec, k, name)?;
            raw[k - 1] = pid;
            ends[k - 1] = index
                .get(&pid)
                .ok_or(GenericError::UnknownPore {
                    path: tt.path.clone(),
                    line,
                    column: name,
                    id: pid,
                })?
                .0;
        }
        if ends[0] == ends[1] {
            return Err(GenericError::SelfLoop {
                path: tt.path.clone(),
                line,
                id,
                pore: raw[0],
            });
        }
        let e = tt.float(line, rec, 3, "entry_pressure")?;
        if let Some(&first_line) = seen.get(&id) {
            return Err(GenericError::DuplicateId {
                path: tt.path.clone(),
                line,
                id,
                first_line,
            });
        }
        seen.insert(id, line);
        throat_ids.push(id);
        throat_pores.push(ends);
        entry.push(e);
    }

    let reservoir: Vec<bool> = (0..n).map(|p| inlet[p] || outlet[p]).collect();
    Ok(GenericNetwork {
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
    })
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
            "throats.csv: missing column `pore2` (header has: id,pore1,entry_pressure)"
        );
        assert_eq!(
            err(PORES, "id,pore1,pore2,entry_pressure\n0,7.5,8,1\n"),
            "throats.csv: line 2: pore1 `7.5` is not an integer"
        );
        assert!(err(PORES, "id,pore1,pore2,entry_pressure\n0,7,8\n")
            .starts_with("throats.csv: line 2:"));
    }

    #[test]
    fn missing_files_are_reported_by_path() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_generic(dir.path()).unwrap_err();
        assert!(matches!(e, GenericError::Io { .. }));
        assert!(e.to_string().contains("pores.csv"));
    }
}
