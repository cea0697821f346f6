//! The ISO/IEC 8211 record layer that S-57 files are written in: a data descriptive record (DDR)
//! that describes each field's subfields and their binary formats, then data records, each a
//! 24-byte leader, a directory of (tag, length, position) and the field area.
//!
//! Written here rather than taken from the `iso8211` crate (0.1.5): that crate reads a whole
//! file or fails, so one damaged record loses the chart, and its errors name no record or
//! offset. Here a damaged record ends the reading with an error that names the record and the
//! byte, and every record before it is kept ([`Records::error`]). Subfields are decoded from
//! the DDR's own format controls (`(b11,b14,2b24)`, `B(40)`, `A`, `R(4)` …), so a field this
//! module has never heard of is still read.

use std::fmt;

const FIELD_TERMINATOR: u8 = 0x1e;
const UNIT_TERMINATOR: u8 = 0x1f;

/// Where and why a file could not be read further.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordError {
    /// The record's number in the file (the DDR is 0).
    pub record: usize,
    /// The byte offset in the file.
    pub offset: usize,
    pub why: String,
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "record {} (byte {}): {}", self.record, self.offset, self.why)
    }
}

/// One subfield's binary or text format.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Format {
    /// `b1w` unsigned / `b2w` signed little-endian integer of `w` bytes.
    Int { signed: bool, bytes: usize },
    /// `B(n)`: a bit string of `n` bits.
    Bits(usize),
    /// `A(n)`, `I(n)`, `R(n)`: `n` characters; `None`: up to a unit terminator.
    Text(Option<usize>),
}

/// A subfield's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Int(i64),
    Bytes(Vec<u8>),
    Text(String),
}

impl Value {
    pub fn int(&self) -> Option<i64> {
        match self {
            Value::Int(v) => Some(*v),
            Value::Text(t) => t.trim().parse().ok(),
            Value::Bytes(_) => None,
        }
    }
    pub fn text(&self) -> String {
        match self {
            Value::Text(t) => t.clone(),
            Value::Int(v) => v.to_string(),
            Value::Bytes(b) => String::from_utf8_lossy(b).into_owned(),
        }
    }
    pub fn bytes(&self) -> &[u8] {
        match self {
            Value::Bytes(b) => b,
            Value::Text(t) => t.as_bytes(),
            Value::Int(_) => &[],
        }
    }
}

/// How a field is laid out: its subfield labels and formats, repeated to the end of the field
/// when the labels start with `*`.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldDescription {
    pub tag: String,
    pub labels: Vec<String>,
    pub formats: Vec<Format>,
    pub repeats: bool,
}

/// A data record: its fields in order, each with its raw bytes (less the terminator).
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub fields: Vec<(String, Vec<u8>)>,
}

impl Record {
    pub fn field(&self, tag: &str) -> Option<&[u8]> {
        self.fields.iter().find(|(t, _)| t == tag).map(|(_, b)| b.as_slice())
    }
}

/// A file's records: all that could be read, and why reading stopped early, if it did.
#[derive(Debug, Clone, Default)]
pub struct Records {
    pub descriptions: Vec<FieldDescription>,
    pub records: Vec<Record>,
    pub error: Option<RecordError>,
}

impl Records {
    pub fn description(&self, tag: &str) -> Option<&FieldDescription> {
        self.descriptions.iter().find(|d| d.tag == tag)
    }

    /// The subfields of field `tag` of `record`, as rows (one row per repetition), each row in
    /// the order of the field's labels. `None` when the record has no such field or the DDR
    /// does not describe it; a row cut short by the end of the field is left out.
    pub fn rows(&self, record: &Record, tag: &str) -> Option<Vec<Vec<Value>>> {
        let bytes = record.field(tag)?;
        let d = self.description(tag)?;
        Some(decode(d, bytes))
    }
}

/// Reads every record of `data`, stopping at the first that cannot be read.
pub fn read(data: &[u8]) -> Records {
    let mut out = Records::default();
    let (ddr, mut at) = match record_at(data, 0, 0) {
        Ok(r) => r,
        Err(e) => {
            out.error = Some(e);
            return out;
        }
    };
    for (tag, bytes) in &ddr.fields {
        match describe(tag, bytes) {
            Ok(d) => out.descriptions.push(d),
            Err(why) => {
                out.error = Some(RecordError {
                    record: 0,
                    offset: 0,
                    why: format!("field {tag}: {why}"),
                });
                return out;
            }
        }
    }
    while at < data.len() {
        match record_at(data, at, out.records.len() + 1) {
            Ok((r, next)) => {
                out.records.push(r);
                at = next;
            }
            Err(e) => {
                out.error = Some(e);
                break;
            }
        }
    }
    out
}

fn digits(b: &[u8], what: &str) -> Result<usize, String> {
    let s = std::str::from_utf8(b).map_err(|_| format!("{what} is not ASCII digits"))?;
    s.trim().parse().map_err(|_| format!("{what} '{s}' is not a number"))
}

/// The record starting at `at`, and where the next one starts.
fn record_at(data: &[u8], at: usize, number: usize) -> Result<(Record, usize), RecordError> {
    let err = |offset: usize, why: String| RecordError { record: number, offset, why };
    let leader = data
        .get(at..at + 24)
        .ok_or_else(|| err(at, format!("a 24-byte leader expected, {} bytes left", data.len() - at)))?;
    let length = digits(&leader[0..5], "the record length").map_err(|w| err(at, w))?;
    let base = digits(&leader[12..17], "the field area's address").map_err(|w| err(at + 12, w))?;
    let size = |i: usize| (leader[i] as char).to_digit(10).map(|d| d as usize).filter(|d| *d > 0);
    let (Some(len_size), Some(pos_size), Some(tag_size)) = (size(20), size(21), size(23)) else {
        return Err(err(
            at + 20,
            format!("entry map '{}' is not four digits", String::from_utf8_lossy(&leader[20..24])),
        ));
    };
    if length < 24 || base < 24 || base > length {
        return Err(err(at, format!("record length {length} and field area at {base} do not fit")));
    }
    let record = data
        .get(at..at + length)
        .ok_or_else(|| err(at, format!("the record is {length} bytes, {} are left: the file is truncated", data.len() - at)))?;
    let entry = tag_size + len_size + pos_size;
    let mut fields = Vec::new();
    let mut i = 24;
    while i < base && record[i] != FIELD_TERMINATOR {
        let e = record
            .get(i..i + entry)
            .ok_or_else(|| err(at + i, "a directory entry runs past the record".into()))?;
        let tag = String::from_utf8_lossy(&e[..tag_size]).into_owned();
        let flen = digits(&e[tag_size..tag_size + len_size], "a field length").map_err(|w| err(at + i, w))?;
        let fpos = digits(&e[tag_size + len_size..], "a field position").map_err(|w| err(at + i, w))?;
        let bytes = record
            .get(base + fpos..base + fpos + flen)
            .ok_or_else(|| err(at + i, format!("field {tag} ({flen} bytes at {fpos}) runs past the record")))?;
        let bytes = bytes.strip_suffix(&[FIELD_TERMINATOR]).unwrap_or(bytes);
        fields.push((tag, bytes.to_vec()));
        i += entry;
    }
    Ok((Record { fields }, at + length))
}

/// A DDR field: field controls, name, array descriptor (labels) and format controls.
fn describe(tag: &str, bytes: &[u8]) -> Result<FieldDescription, String> {
    // the file control field "0000" has no subfields to decode
    let parts: Vec<&[u8]> = bytes.split(|b| *b == UNIT_TERMINATOR).collect();
    let text = |i: usize| parts.get(i).map(|p| String::from_utf8_lossy(p).into_owned()).unwrap_or_default();
    let (labels, formats) = (text(1), text(2));
    let repeats = labels.starts_with('*');
    let labels: Vec<String> = labels.trim_start_matches('*').split('!').filter(|l| !l.is_empty()).map(String::from).collect();
    let formats = if tag == "0000" { Vec::new() } else { parse_formats(&formats)? };
    Ok(FieldDescription {
        tag: tag.to_string(),
        labels,
        formats,
        repeats,
    })
}

/// `(b11,b14,2b11,3A,2A(8),R(4),2(b12,A))` → the formats, repeat counts expanded.
pub fn parse_formats(s: &str) -> Result<Vec<Format>, String> {
    let inner = s
        .trim()
        .strip_prefix('(')
        .and_then(|t| t.strip_suffix(')'))
        .ok_or_else(|| format!("format controls '{s}' are not in parentheses"))?;
    let mut out = Vec::new();
    expand(inner, &mut out, 0)?;
    if out.len() > 4096 {
        return Err(format!("format controls '{s}' expand to {} subfields", out.len()));
    }
    Ok(out)
}

fn expand(s: &str, out: &mut Vec<Format>, depth: usize) -> Result<(), String> {
    if depth > 4 {
        return Err("format groups nested too deep".into());
    }
    let mut rest = s.trim();
    while !rest.is_empty() {
        let count_len = rest.bytes().take_while(u8::is_ascii_digit).count();
        let count: usize = if count_len == 0 {
            1
        } else {
            rest[..count_len].parse().map_err(|_| format!("repeat count in '{rest}'"))?
        };
        let count = count.min(4096);
        rest = &rest[count_len..];
        let (item, after) = if let Some(group) = rest.strip_prefix('(') {
            let close = matching_paren(group).ok_or_else(|| format!("unclosed group in '{s}'"))?;
            (&rest[..close + 2], &group[close + 1..])
        } else {
            let end = item_end(rest);
            (&rest[..end], &rest[end..])
        };
        for _ in 0..count {
            if let Some(group) = item.strip_prefix('(') {
                expand(&group[..group.len() - 1], out, depth + 1)?;
            } else {
                out.push(one_format(item)?);
            }
            if out.len() > 4096 {
                return Err("format controls expand to too many subfields".into());
            }
        }
        rest = after.trim_start_matches(',').trim_start();
    }
    Ok(())
}

fn matching_paren(s: &str) -> Option<usize> {
    let mut depth = 1;
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
    }
    None
}

/// The end of one format item (`b14`, `A(8)`, `B(40)`): at its closing parenthesis or comma.
fn item_end(s: &str) -> usize {
    match s.find(['(', ',']) {
        Some(i) if s.as_bytes()[i] == b'(' => s[i..].find(')').map_or(s.len(), |j| i + j + 1),
        Some(i) => i,
        None => s.len(),
    }
}

fn one_format(item: &str) -> Result<Format, String> {
    let width = |s: &str| -> Result<Option<usize>, String> {
        match s.strip_prefix('(').and_then(|t| t.strip_suffix(')')) {
            Some(w) => w.parse::<usize>().map(Some).map_err(|_| format!("width in '{item}'")),
            None if s.is_empty() => Ok(None),
            None => Err(format!("format '{item}' is not known")),
        }
    };
    let mut chars = item.chars();
    match chars.next() {
        Some('b') => {
            let (sign, bytes) = (item.as_bytes().get(1), item.as_bytes().get(2));
            match (sign, bytes) {
                (Some(b'1'), Some(n @ (b'1' | b'2' | b'4'))) => Ok(Format::Int {
                    signed: false,
                    bytes: (n - b'0') as usize,
                }),
                (Some(b'2'), Some(n @ (b'1' | b'2' | b'4'))) => Ok(Format::Int {
                    signed: true,
                    bytes: (n - b'0') as usize,
                }),
                _ => Err(format!("binary format '{item}' is not known")),
            }
        }
        Some('B') => match width(chars.as_str())? {
            Some(bits) if bits % 8 == 0 && bits > 0 => Ok(Format::Bits(bits)),
            _ => Err(format!("bit-string format '{item}' needs a width in whole bytes")),
        },
        Some('A' | 'I' | 'R' | 'S' | 'C') => Ok(Format::Text(width(chars.as_str())?)),
        _ => Err(format!("format '{item}' is not known")),
    }
}

/// The field's rows of values.
fn decode(d: &FieldDescription, mut bytes: &[u8]) -> Vec<Vec<Value>> {
    let mut rows = Vec::new();
    if d.formats.is_empty() {
        return rows;
    }
    loop {
        let before = bytes.len();
        let mut row = Vec::with_capacity(d.formats.len());
        for f in &d.formats {
            let Some((v, rest)) = value(*f, bytes) else { return rows };
            row.push(v);
            bytes = rest;
        }
        rows.push(row);
        // a row of zero-width subfields (`A(0)`) would repeat for ever
        if !d.repeats || bytes.is_empty() || bytes.len() == before {
            return rows;
        }
    }
}

fn value(f: Format, b: &[u8]) -> Option<(Value, &[u8])> {
    match f {
        Format::Int { signed, bytes } => {
            let (v, rest) = (b.get(..bytes)?, &b[bytes..]);
            let mut x: u64 = 0;
            for (i, byte) in v.iter().enumerate() {
                x |= (*byte as u64) << (8 * i);
            }
            let x = if signed {
                let shift = 64 - 8 * bytes as u32;
                ((x << shift) as i64) >> shift
            } else {
                x as i64
            };
            Some((Value::Int(x), rest))
        }
        Format::Bits(bits) => Some((Value::Bytes(b.get(..bits / 8)?.to_vec()), &b[bits / 8..])),
        Format::Text(Some(n)) => Some((Value::Text(String::from_utf8_lossy(b.get(..n)?).into_owned()), &b[n..])),
        Format::Text(None) => {
            if b.is_empty() {
                return None;
            }
            let end = b.iter().position(|c| *c == UNIT_TERMINATOR).unwrap_or(b.len());
            let rest = if end < b.len() { &b[end + 1..] } else { &b[end..] };
            Some((Value::Text(String::from_utf8_lossy(&b[..end]).into_owned()), rest))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_controls_expand_repeats_and_groups() {
        let f = parse_formats("(b11,b14,2b11,3A,2A(8),R(4),B(40),2(b12,A))").unwrap();
        assert_eq!(f.len(), 1 + 1 + 2 + 3 + 2 + 1 + 1 + 4);
        assert_eq!(f[0], Format::Int { signed: false, bytes: 1 });
        assert_eq!(f[7], Format::Text(Some(8)));
        assert_eq!(f[10], Format::Bits(40));
        assert_eq!(f[11], Format::Int { signed: false, bytes: 2 });
        assert_eq!(f[12], Format::Text(None));
        assert!(parse_formats("(b13)").is_err() && parse_formats("b11").is_err() && parse_formats("(2(b11)").is_err());
    }

    #[test]
    fn signed_and_unsigned_integers_and_text_decode() {
        let d = FieldDescription {
            tag: "SG3D".into(),
            labels: vec!["YCOO".into(), "XCOO".into(), "VE3D".into()],
            formats: parse_formats("(3b24)").unwrap(),
            repeats: true,
        };
        let mut bytes = Vec::new();
        for v in [-5i32, 7, 123_456, 1, -2, 3] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let rows = decode(&d, &bytes);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0], vec![Value::Int(-5), Value::Int(7), Value::Int(123_456)]);
        // a row cut short is left out
        assert_eq!(decode(&d, &bytes[..20]).len(), 1);
        // zero-width subfields that repeat give one row, not rows for ever
        let empty = FieldDescription {
            tag: "XXXX".into(),
            labels: vec![],
            formats: parse_formats("(A(0))").unwrap(),
            repeats: true,
        };
        assert_eq!(decode(&empty, b"abc").len(), 1);
        let t = FieldDescription {
            tag: "ATTF".into(),
            labels: vec![],
            formats: parse_formats("(b12,A)").unwrap(),
            repeats: true,
        };
        let rows = decode(&t, b"\x57\x00DEEP\x1f\x75\x00\x1f");
        assert_eq!(
            rows,
            vec![
                vec![Value::Int(87), Value::Text("DEEP".into())],
                vec![Value::Int(117), Value::Text(String::new())]
            ]
        );
    }

    #[test]
    fn a_damaged_record_keeps_the_ones_before_and_says_which_and_where() {
        let data = std::fs::read(crate::core::enc::tests::cell_path()).unwrap();
        let whole = read(&data);
        assert!(whole.error.is_none(), "{:?}", whole.error);
        // cut in the middle of the 100th record
        let mut at = 0;
        let mut starts = Vec::new();
        while at < data.len() {
            starts.push(at);
            at += digits(&data[at..at + 5], "len").unwrap();
        }
        let cut = &data[..starts[100] + 30];
        let part = read(cut);
        assert_eq!(part.records.len(), 99, "the DDR and 99 whole records");
        let e = part.error.unwrap();
        assert_eq!((e.record, e.offset), (100, starts[100]));
        assert!(e.why.contains("truncated"), "{e}");
    }
}
