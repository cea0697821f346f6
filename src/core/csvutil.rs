//! Line numbers for CSV errors, from byte offsets: right for LF and CRLF files alike (the csv
//! crate's own line counter is one short on CRLF files such as the Solent AIS extract).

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
