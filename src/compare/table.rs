//! Reading the CSV tables of a results directory: the header, typed fields with errors that
//! name file, line, column and value, and sorted id keys.
//!
//! Columns are found by name, so column order does not matter and unknown extra columns are
//! ignored. Header names and fields are trimmed of surrounding whitespace (by hand: csv's own
//! trimming allocates a record per row).

use super::error::CompareError;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

/// A column found in a header.
#[derive(Clone, Debug)]
pub(crate) struct Column {
    pub index: usize,
    pub name: String,
}

/// One open CSV file, positioned after its header.
pub(crate) struct CsvTable {
    path: PathBuf,
    reader: csv::Reader<BufReader<File>>,
    header: Vec<String>,
}

impl CsvTable {
    pub fn open(path: &Path) -> Result<Self, CompareError> {
        let file = File::open(path).map_err(|source| CompareError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(BufReader::with_capacity(1 << 16, file));
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| csv_error(path, e))?
            .iter()
            .map(|h| h.trim().to_owned())
            .collect();
        for (i, name) in header.iter().enumerate() {
            if header[..i].contains(name) {
                return Err(CompareError::DuplicateColumn {
                    file: path.to_path_buf(),
                    column: name.clone(),
                });
            }
        }
        Ok(CsvTable {
            path: path.to_path_buf(),
            reader,
            header,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The column `name`, which the contract requires.
    pub fn column(&self, name: &str) -> Result<Column, CompareError> {
        self.optional(name)
            .ok_or_else(|| CompareError::MissingColumn {
                file: self.path.clone(),
                column: name.to_owned(),
                header: self.header.join(","),
            })
    }

    /// The column `name` if the header has it.
    pub fn optional(&self, name: &str) -> Option<Column> {
        self.header
            .iter()
            .position(|h| h == name)
            .map(|index| Column {
                index,
                name: name.to_owned(),
            })
    }

    /// Calls `f` on every data row, in file order.
    pub fn for_each_row(
        &mut self,
        mut f: impl FnMut(&Row<'_>) -> Result<(), CompareError>,
    ) -> Result<(), CompareError> {
        let mut record = csv::StringRecord::new();
        loop {
            match self.reader.read_record(&mut record) {
                Ok(false) => return Ok(()),
                Ok(true) => {
                    let line = record.position().map_or(0, |p| p.line());
                    f(&Row {
                        file: &self.path,
                        line,
                        record: &record,
                    })?;
                }
                Err(e) => return Err(csv_error(&self.path, e)),
            }
        }
    }
}

fn csv_error(path: &Path, e: csv::Error) -> CompareError {
    let line = e.position().map_or(0, |p| p.line());
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("found {len} fields, but the header has {expected_len}"),
        csv::ErrorKind::Utf8 { err, .. } => format!("invalid UTF-8: {err}"),
        _ => e.to_string(),
    };
    match e.into_kind() {
        csv::ErrorKind::Io(source) => CompareError::Io {
            file: path.to_path_buf(),
            source,
        },
        _ => CompareError::Csv {
            file: path.to_path_buf(),
            line,
            message,
        },
    }
}

/// One data row of a [`CsvTable`].
pub(crate) struct Row<'a> {
    file: &'a Path,
    line: u64,
    record: &'a csv::StringRecord,
}

impl Row<'_> {
    /// The 1-based line of the row in its file.
    pub fn line(&self) -> u64 {
        self.line
    }

    pub fn text(&self, column: &Column) -> &str {
        self.record.get(column.index).unwrap_or("").trim()
    }

    pub fn error(&self, column: &Column, value: &str, expected: &'static str) -> CompareError {
        CompareError::Parse {
            file: self.file.to_path_buf(),
            line: self.line,
            column: column.name.clone(),
            value: value.to_owned(),
            expected,
        }
    }

    /// A float; NaN and ±inf are accepted (the comparison flags them).
    pub fn f64(&self, column: &Column) -> Result<f64, CompareError> {
        let text = self.text(column);
        text.parse::<f64>()
            .map_err(|_| self.error(column, text, "a number"))
    }

    /// A finite float.
    pub fn finite_f64(&self, column: &Column) -> Result<f64, CompareError> {
        let text = self.text(column);
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(column, text, "a finite number")),
        }
    }

    /// Any integer.
    pub fn int(&self, column: &Column) -> Result<i64, CompareError> {
        let text = self.text(column);
        text.parse::<i64>()
            .map_err(|_| self.error(column, text, "an integer"))
    }

    /// An integer ≥ `min`.
    pub fn int_at_least(&self, column: &Column, min: i64) -> Result<i64, CompareError> {
        let text = self.text(column);
        match text.parse::<i64>() {
            Ok(v) if v >= min => Ok(v),
            _ => Err(self.error(
                column,
                text,
                if min == 0 {
                    "an integer >= 0"
                } else {
                    "an integer >= -1"
                },
            )),
        }
    }

    /// A sphere or wall id.
    pub fn id(&self, column: &Column) -> Result<u32, CompareError> {
        let text = self.text(column);
        text.parse::<u32>()
            .map_err(|_| self.error(column, text, "a vertex id (integer >= 0)"))
    }

    /// The ids in `columns`, sorted ascending; also says whether they were sorted in the file.
    /// Repeated ids are an error (a cell or facet has distinct vertices).
    pub fn sorted_key<const N: usize>(
        &self,
        columns: &[Column; N],
    ) -> Result<([u32; N], bool), CompareError> {
        let mut key = [0u32; N];
        for (k, c) in key.iter_mut().zip(columns) {
            *k = self.id(c)?;
        }
        let was_sorted = key.windows(2).all(|w| w[0] <= w[1]);
        key.sort_unstable();
        if key.windows(2).any(|w| w[0] == w[1]) {
            let text = columns
                .iter()
                .map(|c| self.text(c))
                .collect::<Vec<_>>()
                .join(",");
            let names = columns
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(",");
            return Err(CompareError::Parse {
                file: self.file.to_path_buf(),
                line: self.line,
                column: names,
                value: text,
                expected: "distinct vertex ids",
            });
        }
        Ok((key, was_sorted))
    }
}

/// The columns `names` of `table`, all required.
pub(crate) fn columns<const N: usize>(
    table: &CsvTable,
    names: [&str; N],
) -> Result<[Column; N], CompareError> {
    let mut out = Vec::with_capacity(N);
    for name in names {
        out.push(table.column(name)?);
    }
    Ok(out.try_into().unwrap_or_else(|_| unreachable!()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::File::create(&path)
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
        path
    }

    #[test]
    fn finds_columns_by_name_and_reads_rows_with_lines() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "t.csv", "b, a ,extra\n1,2.5,x\n3, nan ,y\n");
        let mut t = CsvTable::open(&path).unwrap();
        let [a, b] = columns(&t, ["a", "b"]).unwrap();
        assert!(t.optional("missing").is_none());
        let mut seen = Vec::new();
        t.for_each_row(|row| {
            seen.push((row.line(), row.f64(&a)?, row.id(&b)?));
            Ok(())
        })
        .unwrap();
        assert_eq!(seen.len(), 2);
        assert_eq!((seen[0].0, seen[0].1, seen[0].2), (2, 2.5, 1));
        assert_eq!(seen[1].0, 3);
        assert!(seen[1].1.is_nan());
    }

    #[test]
    fn parse_errors_name_file_line_column_and_value() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "t.csv", "a\n1\n2\nabc\n");
        let mut t = CsvTable::open(&path).unwrap();
        let a = t.column("a").unwrap();
        let err = t.for_each_row(|row| row.f64(&a).map(|_| ())).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("t.csv:4:"), "{text}");
        assert!(text.contains("column a"), "{text}");
        assert!(text.contains("\"abc\""), "{text}");
    }

    #[test]
    fn ragged_rows_and_duplicate_columns_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "r.csv", "a,b\n1,2\n3\n");
        let mut t = CsvTable::open(&path).unwrap();
        let err = t.for_each_row(|_| Ok(())).unwrap_err();
        assert!(matches!(err, CompareError::Csv { line: 3, .. }), "{err}");
        let path = write(dir.path(), "d.csv", "a,b,a\n1,2,3\n");
        assert!(matches!(
            CsvTable::open(&path),
            Err(CompareError::DuplicateColumn { .. })
        ));
        let t = CsvTable::open(&write(dir.path(), "m.csv", "a\n")).unwrap();
        let err = t.column("b").unwrap_err().to_string();
        assert!(err.contains("m.csv") && err.contains("\"b\""), "{err}");
    }

    #[test]
    fn sorted_key_sorts_and_rejects_repeated_ids() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "k.csv", "v0,v1,v2\n3,1,2\n1,2,3\n4,4,5\n");
        let mut t = CsvTable::open(&path).unwrap();
        let cols = columns(&t, ["v0", "v1", "v2"]).unwrap();
        let mut keys = Vec::new();
        let err = t
            .for_each_row(|row| {
                keys.push(row.sorted_key(&cols)?);
                Ok(())
            })
            .unwrap_err();
        assert_eq!(keys, vec![([1, 2, 3], false), ([1, 2, 3], true)]);
        let text = err.to_string();
        assert!(text.contains(":4:") && text.contains("4,4,5"), "{text}");
    }

    #[test]
    fn integers_are_range_checked() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "i.csv", "s,id\n-1,-1\n");
        let mut t = CsvTable::open(&path).unwrap();
        let [s, id] = columns(&t, ["s", "id"]).unwrap();
        t.for_each_row(|row| {
            assert_eq!(row.int_at_least(&s, -1)?, -1);
            assert!(row.int_at_least(&s, 0).is_err());
            assert!(row.id(&id).is_err());
            Ok(())
        })
        .unwrap();
    }
}
