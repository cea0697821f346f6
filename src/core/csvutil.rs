//! Line numbers for CSV errors, from byte offsets: right for LF and CRLF files alike (the csv
//! crate's own line counter is one short on CRLF files such as the Solent AIS extract), and
//! [`read_table`]: a whole CSV file with required columns, errors naming file, line and column.

use std::path::Path;
use thiserror::Error;

/// Byte offsets of every line start of a text.
#[derive(Debug, Clone)]
pub struct LineIndex {
    starts: Vec<u64>,
}

impl LineIndex {
    pub fn new(bytes: &[u8]) -> Self {
        let mut starts = vec![0];
        starts.extend(bytes.iter().enumerate().filter(|(_, b)| **b == b'\n').map(|(i, _)| i as u64 + 1));
        Self { starts }
    }

    /// 1-based line holding byte `offset`. On a CRLF file csv puts a record's start on the
    /// `\n` that ends the line before it; that byte counts as the start of the next line.
    pub fn line_of(&self, offset: u64) -> u64 {
        let o = if self.starts.binary_search(&(offset + 1)).is_ok() {
            offset + 1
        } else {
            offset
        };
        self.starts.partition_point(|&s| s <= o) as u64
    }

    /// 1-based line of a csv record.
    pub fn line_of_record(&self, rec: &csv::StringRecord) -> u64 {
        rec.position().map(|p| self.line_of(p.byte())).unwrap_or(0)
    }
}

#[derive(Debug, Error)]
pub enum CsvError {
    #[error("{file}: cannot read: {source}")]
    Io { file: String, source: std::io::Error },
    #[error("{file}:{line}: {what}")]
    Bad { file: String, line: u64, what: String },
}

/// A CSV file read whole: header and rows with their line numbers.
pub struct Table {
    pub file: String,
    pub rows: Vec<(u64, Vec<String>)>,
    pub header: Vec<String>,
}

/// Reads `path`, requiring the `required` columns; returns the table and their indices.
pub fn read_table(path: &Path, required: &[&str]) -> Result<(Table, Vec<usize>), CsvError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CsvError::Io { file: file.clone(), source })?;
    let lines = LineIndex::new(&bytes);
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_reader(bytes.as_slice());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| CsvError::Bad {
            file: file.clone(),
            line: 1,
            what: e.to_string(),
        })?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cols = Vec::new();
    for r in required {
        cols.push(header.iter().position(|h| h == r).ok_or_else(|| CsvError::Bad {
            file: file.clone(),
            line: 1,
            what: format!("no column '{r}' (expected {})", required.join(",")),
        })?);
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| CsvError::Bad {
            file: file.clone(),
            line: e.position().map(|p| lines.line_of(p.byte())).unwrap_or(0),
            what: e.to_string(),
        })?;
        rows.push((lines.line_of_record(&rec), rec.iter().map(str::to_string).collect()));
    }
    Ok((Table { file, rows, header }, cols))
}

impl Table {
    /// Field `col` of `row` as a finite number, or an error naming file, line and column.
    pub fn num(&self, row: &(u64, Vec<String>), col: usize) -> Result<f64, CsvError> {
        let s = row.1.get(col).map(String::as_str).unwrap_or("");
        s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| CsvError::Bad {
            file: self.file.clone(),
            line: row.0,
            what: format!("{} '{s}' is not a number", self.header[col]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_of_lf_and_crlf_files() {
        for text in ["a,b\n1,2\n3,4\n", "a,b\r\n1,2\r\n3,4\r\n"] {
            let idx = LineIndex::new(text.as_bytes());
            let mut rdr = csv::Reader::from_reader(text.as_bytes());
            let lines: Vec<u64> = rdr.records().map(|r| idx.line_of_record(&r.unwrap())).collect();
            assert_eq!(lines, vec![2, 3], "{text:?}");
        }
    }
}
