//! The parsed chart, kept: a cell read once is not read again while its files are the same.
//!
//! Two levels. In the process, a cell opened twice (the drill and the display, the route check
//! and the anti-grounding) is one `Arc`. On disk, the cell as built — updates applied,
//! geometry assembled, notes kept — is written under the cache directory
//! (`$XDG_CACHE_HOME/lookout/enc`) in postcard, named by a hash of the program (its version
//! and its build) and of every file's path and bytes, so that a new update or edition, or
//! another build of Lookout, is a miss and never a stale chart. A cache file that cannot be read is taken as a miss, parsed anew
//! and written again; one that cannot be written costs only the next start's time.

use super::{Cell, EncError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock, Weak};

/// Bumped when what is cached changes shape or meaning.
const CACHE_FORMAT: &str = "lookout-enc-cache-1";

/// What names the cell's files as they are now: their paths and bytes, and this program (its
/// version and its build). The standard library's hasher may change with the compiler, which
/// is a new build and so a miss anyway.
fn key_of(cell_path: &Path) -> Result<u64, EncError> {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (CACHE_FORMAT, env!("CARGO_PKG_VERSION")).hash(&mut h);
    // this very build: a reader changed and rebuilt is a miss, whatever the version says
    if let Some((meta, exe)) = std::env::current_exe().ok().and_then(|e| Some((std::fs::metadata(&e).ok()?, e))) {
        let built = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .unwrap_or_default();
        (exe, built, meta.len()).hash(&mut h);
    }
    for f in super::cell_files(cell_path) {
        let bytes = std::fs::read(&f).map_err(|source| EncError::Io { file: f.clone(), source })?;
        // the whole path: the cell keeps the paths it was read from
        (&f, &bytes).hash(&mut h);
    }
    Ok(h.finish())
}

fn opened() -> &'static Mutex<HashMap<u64, Weak<Cell>>> {
    static OPENED: OnceLock<Mutex<HashMap<u64, Weak<Cell>>>> = OnceLock::new();
    OPENED.get_or_init(Default::default)
}

/// Where the parsed cells are kept: `enc` in the user's cache directory.
pub fn default_dir() -> PathBuf {
    crate::core::dirs::cache_dir().join("enc")
}

/// [`Cell::open`], kept in the process and in the user's cache directory.
pub fn open(path: &Path) -> Result<Arc<Cell>, EncError> {
    open_in(path, &default_dir())
}

/// Where a cell is cached on disk, and whether it came from there.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    Process,
    Disk(PathBuf),
    /// Parsed, and written to this file (or not, with why).
    Parsed(Result<PathBuf, String>),
}

/// [`open`] with the cache in `dir`.
pub fn open_in(path: &Path, dir: &Path) -> Result<Arc<Cell>, EncError> {
    open_telling(path, dir).map(|(cell, _)| cell)
}

/// [`open_in`], saying where the cell came from.
pub fn open_telling(path: &Path, dir: &Path) -> Result<(Arc<Cell>, Source), EncError> {
    let key = key_of(path)?;
    if let Some(cell) = opened().lock().ok().and_then(|m| m.get(&key).and_then(Weak::upgrade)) {
        return Ok((cell, Source::Process));
    }
    let file = dir.join(format!("{}{key:016x}.postcard", name_of(path)));
    let from_disk = std::fs::read(&file).ok().and_then(|b| decode(&b)).filter(well_formed);
    let (cell, source) = match from_disk {
        Some(cell) => {
            // used: kept from the pruning of unused files
            let _ = std::fs::File::options()
                .append(true)
                .open(&file)
                .and_then(|f| f.set_modified(std::time::SystemTime::now()));
            (Arc::new(cell), Source::Disk(file))
        }
        None => {
            let cell = Arc::new(Cell::open(path)?);
            let written = write(&cell, dir, &file).map(|()| file);
            (cell, Source::Parsed(written))
        }
    };
    if let Ok(mut m) = opened().lock() {
        m.retain(|_, w| w.strong_count() > 0);
        m.insert(key, Arc::downgrade(&cell));
    }
    Ok((cell, source))
}

/// The start of a cache file's name for the cell at `path`: its stem and a hash of the whole
/// path, so that cells of the same name in other folders keep their own files.
fn name_of(path: &Path) -> String {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    path.hash(&mut h);
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    format!("{stem}-{:08x}-", h.finish() as u32)
}

/// A cache file is the postcard of the cell and, after it, eight bytes of its hash: a file
/// changed on disk is a miss, not a wrong chart.
fn encode(cell: &Cell) -> Result<Vec<u8>, String> {
    let mut bytes = postcard::to_stdvec(cell).map_err(|e| e.to_string())?;
    let sum = checksum(&bytes);
    bytes.extend(sum.to_le_bytes());
    Ok(bytes)
}

fn decode(bytes: &[u8]) -> Option<Cell> {
    let (payload, sum) = bytes.split_at_checked(bytes.len().checked_sub(8)?)?;
    (checksum(payload).to_le_bytes() == sum).then(|| postcard::from_bytes::<Cell>(payload).ok())?
}

fn checksum(bytes: &[u8]) -> u64 {
    use std::hash::Hasher;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    h.write(bytes);
    h.finish()
}

/// What a file that passes its checksum could still hold that the chart would trip on (one
/// written by a faulty build): an edge naming a feature the cell does not have.
fn well_formed(cell: &Cell) -> bool {
    cell.area_edges.iter().flat_map(|e| &e.areas).all(|&a| a < cell.features.len())
}

/// How long a cell's file for another build or other bytes is kept: the installed Lookout and
/// a developer's test builds each have their own, and each is used again within days.
const KEPT_S: u64 = 7 * 24 * 3600;

/// Written beside and renamed into place, so that a reader never sees half a file; the same
/// cell's files not used for a week, and parts of writes left by a crash, are taken away.
fn write(cell: &Cell, dir: &Path, file: &Path) -> Result<(), String> {
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let bytes = encode(cell)?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let n = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let part = file.with_extension(format!("part{}-{n}", std::process::id()));
    std::fs::write(&part, bytes).map_err(|e| format!("{}: {e}", part.display()))?;
    std::fs::rename(&part, file).map_err(|e| format!("{}: {e}", file.display()))?;
    let cell_name = file
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.get(..n.len().checked_sub(16 + ".postcard".len())?));
    if let (Some(cell_name), Ok(entries)) = (cell_name, std::fs::read_dir(dir)) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let unused_s = e
                .metadata()
                .ok()
                .and_then(|m| m.modified().ok())
                .and_then(|t| t.elapsed().ok())
                .map_or(0, |d| d.as_secs());
            let stale = name.starts_with(cell_name) && name.ends_with(".postcard") && unused_s > KEPT_S;
            let crashed = name.contains(".part") && unused_s > 24 * 3600;
            if (stale || crashed) && e.path() != file {
                // another process may be reading it: it has the file open, and this is a cache
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::enc::tests::cell_path;

    /// The cell from the cache is the cell parsed; a damaged cache file (cut short, or one byte
    /// changed) is parsed anew and mended; a changed update is a miss; the cell's files unused
    /// for a week go.
    #[test]
    fn the_cached_cell_is_the_parsed_cell_and_a_change_is_a_miss() {
        let work = tempfile::tempdir().unwrap();
        let dir = work.path().join("cache");
        // a copy of the cell in a directory of its own, so that its update can be changed and
        // no other test holds it in the process
        let cells = work.path().join("cells");
        std::fs::create_dir_all(&cells).unwrap();
        for n in 0..=3 {
            std::fs::copy(cell_path().with_extension(format!("{n:03}")), cells.join(format!("CACHETST.{n:03}"))).unwrap();
        }
        let base = cells.join("CACHETST.000");
        let parsed = Cell::open(&base).unwrap();
        let (first, source) = open_telling(&base, &dir).unwrap();
        let Source::Parsed(Ok(file)) = source else { panic!("{source:?}") };
        assert_eq!(*first, parsed);
        // the same process: the same Arc
        let (again, source) = open_telling(&base, &dir).unwrap();
        assert!(Arc::ptr_eq(&first, &again) && source == Source::Process);
        drop((first, again));
        // from disk, equal to the parsed cell
        let (disk, source) = open_telling(&base, &dir).unwrap();
        assert_eq!(source, Source::Disk(file.clone()));
        assert_eq!(*disk, parsed);
        drop(disk);
        // a damaged cache file: parsed anew, and mended
        let bytes = std::fs::read(&file).unwrap();
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 3] ^= 0x10;
        for damaged in [bytes[..bytes.len() / 2].to_vec(), flipped] {
            std::fs::write(&file, &damaged).unwrap();
            let (mended, source) = open_telling(&base, &dir).unwrap();
            assert!(matches!(source, Source::Parsed(Ok(_))), "{source:?}");
            assert_eq!(*mended, parsed);
            assert_eq!(std::fs::read(&file).unwrap(), bytes);
        }
        // the last update taken away: another key, and the cell of two updates
        std::fs::remove_file(cells.join("CACHETST.003")).unwrap();
        let (two, source) = open_telling(&base, &dir).unwrap();
        assert!(matches!(source, Source::Parsed(Ok(ref f)) if *f != file), "{source:?}");
        assert_eq!(two.info.update, 2);
        drop(two);
        assert!(file.exists(), "the file of three updates is kept a while");
        // unused for eight days: the next write takes it away, and keeps the one just used
        let days_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(8 * 24 * 3600);
        std::fs::File::options().append(true).open(&file).unwrap().set_modified(days_ago).unwrap();
        std::fs::remove_file(cells.join("CACHETST.002")).unwrap();
        let (one, source) = open_telling(&base, &dir).unwrap();
        assert!(matches!(source, Source::Parsed(Ok(_))) && one.info.update == 1, "{source:?}");
        assert!(!file.exists(), "the file unused for a week is taken away");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2, "the two used this week stay");
    }
}
