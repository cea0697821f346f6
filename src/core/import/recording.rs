//! A recording opened as it is: a voyage database, a network capture or an NMEA log, whatever
//! the user has. A capture or a log is imported once into a voyage database kept beside it
//! (`<file>.lookout.db`, or in the cache when its folder cannot be written), and that database is
//! used the next time while it is newer than the recording.

use super::{ImportError, import_nmea_log, import_pcap, write_voyage};
use crate::core::voyage::VoyageDb;
use std::io::Read;
use std::path::{Path, PathBuf};

/// What a file is, from its first bytes (inside gzip when it is gzip).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordingKind {
    VoyageDb,
    Capture,
    NmeaLog,
}

/// How far an import has got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImportProgress {
    /// Reading the recording: datagrams (a capture) so far.
    Reading { datagrams: u64 },
    /// Writing the voyage database: events written of all.
    Writing { done: usize, total: usize },
}

const PCAP_MAGICS: [[u8; 4]; 5] = [
    [0xd4, 0xc3, 0xb2, 0xa1],
    [0xa1, 0xb2, 0xc3, 0xd4],
    [0x4d, 0x3c, 0xb2, 0xa1],
    [0xa1, 0xb2, 0x3c, 0x4d],
    [0x0a, 0x0d, 0x0d, 0x0a],
];

/// What `path` holds. A file that is none of the three is an error naming it.
pub fn kind_of(path: &Path) -> Result<RecordingKind, ImportError> {
    let io = |source| ImportError::Io {
        file: path.to_path_buf(),
        source,
    };
    // 512 bytes: a log's first '$' may come after a timestamp or a TAG block
    let mut head = [0u8; 512];
    let mut f = std::fs::File::open(path).map_err(io)?;
    let n = f.read(&mut head).map_err(io)?;
    let mut head = head[..n].to_vec();
    if head.starts_with(&[0x1f, 0x8b]) {
        let f = std::fs::File::open(path).map_err(io)?;
        let mut inner = vec![0u8; 512];
        let n = flate2::read::MultiGzDecoder::new(f).read(&mut inner).unwrap_or(0);
        head = inner[..n].to_vec();
    }
    if head.starts_with(crate::core::voyage::SQLITE_HEADER) {
        Ok(RecordingKind::VoyageDb)
    } else if PCAP_MAGICS.iter().any(|m| head.starts_with(m)) {
        Ok(RecordingKind::Capture)
    } else if head.iter().take(256).any(|b| matches!(b, b'$' | b'!' | b'\\')) && looks_like_text(&head) {
        Ok(RecordingKind::NmeaLog)
    } else {
        Err(ImportError::Empty {
            file: path.to_path_buf(),
            why: "not a voyage database, a pcap/pcapng capture or an NMEA 0183 log".into(),
        })
    }
}

/// UTF-8 text without control characters but whitespace; the head may cut the last character.
fn looks_like_text(head: &[u8]) -> bool {
    let text = match std::str::from_utf8(head) {
        Ok(t) => t,
        Err(e) if e.error_len().is_none() => std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or_default(),
        Err(_) => return false,
    };
    text.chars().all(|c| !c.is_control() || c.is_whitespace())
}

/// Where the voyage database imported from `path` is kept: beside it, or (when that folder
/// cannot be written) in `fallback_dir`.
pub fn voyage_beside(path: &Path, fallback_dir: &Path) -> PathBuf {
    let name = format!(
        "{}.lookout.db",
        path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "recording".into())
    );
    let beside = path.with_file_name(&name);
    let writable = beside.parent().is_some_and(|d| {
        let probe = d.join(format!(".lookout-probe-{}", std::process::id()));
        let ok = std::fs::write(&probe, b"").is_ok();
        let _ = std::fs::remove_file(&probe);
        ok
    });
    if writable { beside } else { fallback_dir.join(name) }
}

/// The voyage database to replay `path` from: the file itself when it is one, the one kept
/// beside it when that is newer, or a new import (with `progress` as it goes).
pub fn open_as_voyage(path: &Path, fallback_dir: &Path, mut progress: impl FnMut(ImportProgress)) -> Result<PathBuf, ImportError> {
    let kind = kind_of(path)?;
    if kind == RecordingKind::VoyageDb {
        return Ok(path.to_path_buf());
    }
    let db_path = voyage_beside(path, fallback_dir);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if let (Some(db), Some(src)) = (modified(&db_path), modified(path)) {
        if db >= src && VoyageDb::open_read_only(&db_path).is_ok_and(|d| d.voyages().is_ok_and(|v| !v.is_empty())) {
            return Ok(db_path);
        }
    }
    let imported = match kind {
        RecordingKind::Capture => import_pcap(path, |datagrams| progress(ImportProgress::Reading { datagrams }))?,
        _ => import_nmea_log(path, None)?,
    };
    if let Some(dir) = db_path.parent() {
        std::fs::create_dir_all(dir).map_err(|source| ImportError::Io {
            file: dir.to_path_buf(),
            source,
        })?;
    }
    // built beside and renamed, so an interrupted import leaves no half database to reuse
    let tmp = db_path.with_extension(format!("importing-{}", std::process::id()));
    let _ = std::fs::remove_file(&tmp);
    {
        let mut db = VoyageDb::create(&tmp)?;
        let name = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        write_voyage(&mut db, &name, &imported, |done, total| progress(ImportProgress::Writing { done, total }))?;
        db.checkpoint()?;
    }
    std::fs::rename(&tmp, &db_path).map_err(|source| ImportError::Io { file: db_path.clone(), source })?;
    Ok(db_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recording_is_known_by_its_bytes_and_imported_once_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("trip.log");
        let line = |b: &str| format!("${b}*{:02X}\r\n", crate::core::nmea::checksum(b));
        let text =
            line("GPRMC,120000.00,A,5310.740,N,00516.061,E,6.0,308.0,111224,,,A") + &line("GPRMC,120001.00,A,5310.741,N,00516.061,E,6.0,308.0,111224,,,A");
        std::fs::write(&log, text).unwrap();
        assert_eq!(kind_of(&log).unwrap(), RecordingKind::NmeaLog);
        // a logger's timestamp before the first sentence, and a head that cuts a character
        let stamped = dir.path().join("stamped.txt");
        std::fs::write(
            &stamped,
            format!(
                "{} 2024-06-01T12:00:00.000Z {}",
                "#".repeat(40),
                line("GPRMC,120000.00,A,5310.740,N,00516.061,E,6.0,308.0,111224,,,A")
            ),
        )
        .unwrap();
        assert_eq!(kind_of(&stamped).unwrap(), RecordingKind::NmeaLog);
        let cut = dir.path().join("cut.txt");
        std::fs::write(&cut, format!("{}{}", "$".repeat(511), "한국어")).unwrap();
        assert_eq!(kind_of(&cut).unwrap(), RecordingKind::NmeaLog);
        let junk = dir.path().join("junk.bin");
        std::fs::write(&junk, [0u8, 1, 2, 3, 200, 201]).unwrap();
        let e = kind_of(&junk).unwrap_err().to_string();
        assert!(e.contains("junk.bin") && e.contains("not a voyage database"), "{e}");
        let mut steps = 0;
        let db = open_as_voyage(&log, dir.path(), |_| steps += 1).unwrap();
        assert_eq!(db, dir.path().join("trip.log.lookout.db"));
        assert!(steps > 0);
        assert_eq!(kind_of(&db).unwrap(), RecordingKind::VoyageDb);
        assert_eq!(open_as_voyage(&db, dir.path(), |_| ()).unwrap(), db, "a database is used as it is");
        // the second time the database beside it is used, not a new import
        let mut again = 0;
        assert_eq!(open_as_voyage(&log, dir.path(), |_| again += 1).unwrap(), db);
        assert_eq!(again, 0);
    }
}
