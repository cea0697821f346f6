//! An import stored as a voyage (kind `import`), so that `lookout replay` and the debrief read a
//! real recording as they read a simulated one. What is stored is the import's events as they
//! are; nothing is re-timed or filtered here.

use super::{ImportError, Imported};
use crate::core::voyage::VoyageDb;

/// Stores an import as a voyage of kind `import`; returns its id.
pub fn write_voyage(db: &mut VoyageDb, name: &str, imported: &Imported, mut progress: impl FnMut(usize, usize)) -> Result<i64, ImportError> {
    let start = imported.report.first.unwrap_or_default();
    let mut rec = db.start_voyage(name, "import", None, start)?;
    rec.record_spokes(true);
    let total = imported.events.len();
    for (i, ev) in imported.events.iter().enumerate() {
        rec.event(ev)?;
        if i % 8192 == 0 {
            progress(i, total);
        }
    }
    progress(total, total);
    let id = rec.voyage_id;
    rec.finish()?;
    Ok(id)
}
