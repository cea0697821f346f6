//! S-57 records on top of ISO 8211: the dataset's identity and parameters (DSID, DSPM), the
//! vector records (nodes and edges: VRID, ATTV, VRPT, SG2D, SG3D) and the feature records
//! (FRID, FOID, ATTF, NATF, FSPT), and the updates of a cell applied to them in order (RUIN
//! insert / delete / modify, with the pointer and coordinate controls VRPC, SGCC, FSPC, FFPC).

use super::iso8211::{Record, Records, Value};
use std::collections::BTreeMap;

/// A vector record's kind (RCNM).
pub const ISOLATED_NODE: u8 = 110;
pub const CONNECTED_NODE: u8 = 120;
pub const EDGE: u8 = 130;
/// The record update instruction (RUIN).
const INSERT: i64 = 1;
const DELETE: i64 = 2;
const MODIFY: i64 = 3;
/// An attribute value of this character alone deletes the attribute (S-57 3.1 §8.4.2.2).
const DELETE_VALUE: &str = "\u{7f}";

/// DSID and DSPM.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DatasetInfo {
    pub name: String,
    pub edition: u32,
    pub update: u32,
    pub issue_date: String,
    /// The exchange purpose is a revision (EXPP 2): an update file, not a cell (a new edition
    /// or a re-issue, EXPP 1, is one).
    pub revision: bool,
    pub compilation_scale: u32,
    /// Coordinate and sounding multiplication factors.
    pub comf: f64,
    pub somf: f64,
}

/// A pointer from a vector or feature record to a vector record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pointer {
    pub rcnm: u8,
    pub rcid: u32,
    /// 1 forward, 2 reverse, 255 null.
    pub ornt: u8,
    /// 1 exterior, 2 interior, 3 exterior boundary truncated by the cell's limit.
    pub usag: u8,
    /// Vector pointers: 1 the beginning node, 2 the end node.
    pub topi: u8,
    pub mask: u8,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct VectorRecord {
    pub rver: u16,
    pub attributes: BTreeMap<u16, String>,
    pub pointers: Vec<Pointer>,
    /// (y, x) in units of COMF.
    pub coords: Vec<(i64, i64)>,
    /// (y, x, depth) in units of COMF and SOMF.
    pub soundings: Vec<(i64, i64, i64)>,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct FeatureRecord {
    pub rcid: u32,
    /// 1 point, 2 line, 3 area, 255 none.
    pub prim: u8,
    pub grup: u8,
    pub objl: u16,
    pub rver: u16,
    pub attributes: BTreeMap<u16, String>,
    pub national: BTreeMap<u16, String>,
    pub spatial: Vec<Pointer>,
}

/// A cell's records as they stand after its updates.
#[derive(Debug, Clone, Default)]
pub struct Dataset {
    pub info: DatasetInfo,
    pub vectors: BTreeMap<(u8, u32), VectorRecord>,
    pub features: BTreeMap<u32, FeatureRecord>,
}

fn first_row(records: &Records, r: &Record, tag: &str) -> Option<Vec<Value>> {
    records.rows(r, tag)?.into_iter().next()
}

fn int_at(row: &[Value], i: usize) -> i64 {
    row.get(i).and_then(Value::int).unwrap_or(0)
}

/// A 5-byte NAME (RCNM, then RCID little-endian).
fn name_of(v: &Value) -> Option<(u8, u32)> {
    let b = v.bytes();
    (b.len() >= 5).then(|| (b[0], u32::from_le_bytes([b[1], b[2], b[3], b[4]])))
}

/// The value of subfield `label` in `row` of field `tag`, as the DDR lays the field out.
fn labelled<'a>(records: &Records, tag: &str, row: &'a [Value], label: &str) -> Option<&'a Value> {
    let i = records.description(tag)?.labels.iter().position(|x| x == label)?;
    row.get(i)
}

impl DatasetInfo {
    /// From the file's DSID and DSPM records.
    pub fn of(records: &Records) -> Option<DatasetInfo> {
        let mut info = DatasetInfo {
            comf: 1e7,
            somf: 10.0,
            ..Default::default()
        };
        let mut found = false;
        for r in &records.records {
            if let Some(row) = first_row(records, r, "DSID") {
                let label = |l: &str| labelled(records, "DSID", &row, l);
                info.name = label("DSNM").map(Value::text).unwrap_or_default();
                info.edition = label("EDTN").and_then(Value::int).unwrap_or(0) as u32;
                info.update = label("UPDN").and_then(Value::int).unwrap_or(0) as u32;
                info.issue_date = label("ISDT").map(Value::text).unwrap_or_default();
                info.revision = label("EXPP").and_then(Value::int) == Some(2);
                found = true;
            }
            if let Some(row) = first_row(records, r, "DSPM") {
                let label = |l: &str| labelled(records, "DSPM", &row, l);
                info.compilation_scale = label("CSCL").and_then(Value::int).unwrap_or(0) as u32;
                info.comf = label("COMF").and_then(Value::int).filter(|v| *v > 0).unwrap_or(10_000_000) as f64;
                info.somf = label("SOMF").and_then(Value::int).filter(|v| *v > 0).unwrap_or(10) as f64;
            }
            if r.field("VRID").is_some() || r.field("FRID").is_some() {
                break;
            }
        }
        found.then_some(info)
    }
}

fn attributes(records: &Records, r: &Record, tag: &str) -> Vec<(u16, String)> {
    records
        .rows(r, tag)
        .unwrap_or_default()
        .iter()
        .map(|row| (int_at(row, 0) as u16, row.get(1).map(Value::text).unwrap_or_default()))
        .collect()
}

fn pointers(records: &Records, r: &Record, tag: &str) -> Vec<Pointer> {
    let vector = tag == "VRPT";
    records
        .rows(r, tag)
        .unwrap_or_default()
        .iter()
        .filter_map(|row| {
            let (rcnm, rcid) = name_of(row.first()?)?;
            let b = |i: usize| int_at(row, i) as u8;
            Some(if vector {
                Pointer {
                    rcnm,
                    rcid,
                    ornt: b(1),
                    usag: b(2),
                    topi: b(3),
                    mask: b(4),
                }
            } else {
                Pointer {
                    rcnm,
                    rcid,
                    ornt: b(1),
                    usag: b(2),
                    topi: 0,
                    mask: b(3),
                }
            })
        })
        .collect()
}

/// (update instruction, index from 1, count) of a control field (VRPC, SGCC, FSPC, FFPC).
fn control(records: &Records, r: &Record, tag: &str) -> Option<(i64, usize, usize)> {
    let row = first_row(records, r, tag)?;
    Some((int_at(&row, 0), int_at(&row, 1).max(1) as usize, int_at(&row, 2).max(0) as usize))
}

/// Inserts, deletes or replaces `count` items at `index` (from 1), as a control field says.
fn apply_control<T: Clone>(list: &mut Vec<T>, (how, index, count): (i64, usize, usize), new: &[T]) -> Result<(), String> {
    let at = index - 1;
    match how {
        INSERT if at <= list.len() => {
            list.splice(at..at, new.iter().cloned());
        }
        DELETE if at + count <= list.len() => {
            list.drain(at..at + count);
        }
        MODIFY if at + new.len().min(count) <= list.len() => {
            for (k, v) in new.iter().take(count).enumerate() {
                list[at + k] = v.clone();
            }
        }
        _ => return Err(format!("instruction {how} at {index} for {count} does not fit {} items", list.len())),
    }
    Ok(())
}

fn merge_attributes(into: &mut BTreeMap<u16, String>, updates: Vec<(u16, String)>) {
    for (code, value) in updates {
        if value == DELETE_VALUE {
            into.remove(&code);
        } else {
            into.insert(code, value);
        }
    }
}

fn coords(records: &Records, r: &Record) -> Vec<(i64, i64)> {
    records
        .rows(r, "SG2D")
        .unwrap_or_default()
        .iter()
        .map(|row| (int_at(row, 0), int_at(row, 1)))
        .collect()
}

fn soundings(records: &Records, r: &Record) -> Vec<(i64, i64, i64)> {
    records
        .rows(r, "SG3D")
        .unwrap_or_default()
        .iter()
        .map(|row| (int_at(row, 0), int_at(row, 1), int_at(row, 2)))
        .collect()
}

impl Dataset {
    /// Applies the records of one file (the base cell, or an update) in order. A record that
    /// does not fit (a modify or delete of a record that is not there, a control out of range)
    /// is skipped and said in the returned notes with its number.
    pub fn apply(&mut self, records: &Records) -> Vec<String> {
        let mut notes = Vec::new();
        for (k, r) in records.records.iter().enumerate() {
            let result = if let Some(row) = first_row(records, r, "VRID") {
                self.vector(records, r, &row)
            } else if let Some(row) = first_row(records, r, "FRID") {
                self.feature(records, r, &row)
            } else {
                Ok(())
            };
            if let Err(why) = result {
                notes.push(format!("record {}: {why}", k + 1));
            }
        }
        notes
    }

    fn vector(&mut self, records: &Records, r: &Record, id: &[Value]) -> Result<(), String> {
        let key = (int_at(id, 0) as u8, int_at(id, 1) as u32);
        let rver = int_at(id, 2) as u16;
        match int_at(id, 3) {
            INSERT => {
                let mut v = VectorRecord { rver, ..Default::default() };
                merge_attributes(&mut v.attributes, attributes(records, r, "ATTV"));
                v.pointers = pointers(records, r, "VRPT");
                v.coords = coords(records, r);
                v.soundings = soundings(records, r);
                self.vectors.insert(key, v);
            }
            DELETE => {
                self.vectors
                    .remove(&key)
                    .ok_or_else(|| format!("vector {key:?} to delete is not in the cell"))?;
            }
            MODIFY => {
                let v = self
                    .vectors
                    .get_mut(&key)
                    .ok_or_else(|| format!("vector {key:?} to modify is not in the cell"))?;
                v.rver = rver;
                merge_attributes(&mut v.attributes, attributes(records, r, "ATTV"));
                if let Some(c) = control(records, r, "VRPC") {
                    apply_control(&mut v.pointers, c, &pointers(records, r, "VRPT")).map_err(|w| format!("vector {key:?} pointers: {w}"))?;
                }
                if let Some(c) = control(records, r, "SGCC") {
                    // a delete carries no coordinates: a sounding array is known by its own
                    if !v.soundings.is_empty() || r.field("SG3D").is_some() {
                        apply_control(&mut v.soundings, c, &soundings(records, r)).map_err(|w| format!("vector {key:?} soundings: {w}"))?;
                    } else {
                        apply_control(&mut v.coords, c, &coords(records, r)).map_err(|w| format!("vector {key:?} coordinates: {w}"))?;
                    }
                }
            }
            other => return Err(format!("vector {key:?}: update instruction {other} is not known")),
        }
        Ok(())
    }

    fn feature(&mut self, records: &Records, r: &Record, id: &[Value]) -> Result<(), String> {
        let rcid = int_at(id, 1) as u32;
        let rver = int_at(id, 5) as u16;
        match int_at(id, 6) {
            INSERT => {
                let mut f = FeatureRecord {
                    rcid,
                    prim: int_at(id, 2) as u8,
                    grup: int_at(id, 3) as u8,
                    objl: int_at(id, 4) as u16,
                    rver,
                    ..Default::default()
                };
                merge_attributes(&mut f.attributes, attributes(records, r, "ATTF"));
                merge_attributes(&mut f.national, attributes(records, r, "NATF"));
                f.spatial = pointers(records, r, "FSPT");
                self.features.insert(rcid, f);
            }
            DELETE => {
                self.features
                    .remove(&rcid)
                    .ok_or_else(|| format!("feature {rcid} to delete is not in the cell"))?;
            }
            MODIFY => {
                let f = self
                    .features
                    .get_mut(&rcid)
                    .ok_or_else(|| format!("feature {rcid} to modify is not in the cell"))?;
                f.rver = rver;
                merge_attributes(&mut f.attributes, attributes(records, r, "ATTF"));
                merge_attributes(&mut f.national, attributes(records, r, "NATF"));
                if let Some(c) = control(records, r, "FSPC") {
                    apply_control(&mut f.spatial, c, &pointers(records, r, "FSPT")).map_err(|w| format!("feature {rcid} spatial pointers: {w}"))?;
                }
            }
            other => return Err(format!("feature {rcid}: update instruction {other} is not known")),
        }
        Ok(())
    }
}
