//! Where Lookout keeps what it can build again: the demo's libraries, imported recordings, the
//! parsed charts.

use std::path::PathBuf;

/// `$XDG_CACHE_HOME/lookout` or `~/.cache/lookout`, or the system temporary directory.
pub fn cache_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return PathBuf::from(d).join("lookout");
    }
    if let Some(h) = std::env::var_os("HOME").filter(|d| !d.is_empty()) {
        return PathBuf::from(h).join(".cache").join("lookout");
    }
    std::env::temp_dir().join("lookout")
}
