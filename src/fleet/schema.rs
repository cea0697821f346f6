//! The server's schema: versioned, migrated by the program, a newer one refused.
//!
//! `lookout.schema_version` holds one row per migration applied. Migrating takes an advisory
//! lock (the session's, before its transaction begins), so eight ships starting at once migrate
//! once. Creating the schema (and the PostGIS
//! extension) needs the owner's rights; a ship's role only reads and pushes (README).

use super::FleetError;
use postgres::{Client, GenericClient};

/// The schema this program writes and reads.
pub const SCHEMA_VERSION: i32 = 1;

/// Migration `k` takes the schema from version `k` to `k + 1`.
const MIGRATIONS: [&str; SCHEMA_VERSION as usize] = [include_str!("schema_v1.sql")];

/// An arbitrary key for the advisory lock migrations take.
const MIGRATION_LOCK: i64 = 0x004c_4f4f_4b4f_5554;

/// The version of the server's library; 0 when it has none.
pub fn server_version(client: &mut impl GenericClient, at: &str) -> Result<i32, FleetError> {
    let exists: bool = client
        .query_one("SELECT to_regclass('lookout.schema_version') IS NOT NULL", &[])
        .map_err(FleetError::sql(at, "reading the schema version"))?
        .get(0);
    if !exists {
        return Ok(0);
    }
    let v: Option<i32> = client
        .query_one("SELECT max(version) FROM lookout.schema_version", &[])
        .map_err(FleetError::sql(at, "reading the schema version"))?
        .get(0);
    Ok(v.unwrap_or(0))
}

fn newer(at: &str, found: i32) -> FleetError {
    FleetError::Library {
        at: at.into(),
        why: format!("the server's library has schema version {found}, and this Lookout knows versions up to {SCHEMA_VERSION}: update Lookout before using it"),
    }
}

/// Brings the server's library to [`SCHEMA_VERSION`], creating it when there is none; returns
/// the version it was at. A newer one is refused and left as it is.
pub fn migrate(client: &mut Client, at: &str) -> Result<i32, FleetError> {
    // A session lock taken before the transaction begins: a transaction that began before another
    // program's migration committed may still see the schema as absent in its catalog caches.
    client
        .execute("SELECT pg_advisory_lock($1)", &[&MIGRATION_LOCK])
        .map_err(FleetError::sql(at, "waiting for another migration"))?;
    let result = migrate_locked(client, at);
    let unlocked = client.execute("SELECT pg_advisory_unlock($1)", &[&MIGRATION_LOCK]);
    let was = result?;
    unlocked.map_err(FleetError::sql(at, "ending the migration"))?;
    Ok(was)
}

fn migrate_locked(client: &mut Client, at: &str) -> Result<i32, FleetError> {
    let mut tx = client.transaction().map_err(FleetError::sql(at, "starting the migration"))?;
    let was = server_version(&mut tx, at)?;
    if was > SCHEMA_VERSION {
        return Err(newer(at, was));
    }
    for v in was..SCHEMA_VERSION {
        tx.batch_execute(MIGRATIONS[v as usize]).map_err(|cause| {
            let hint = if cause.code() == Some(&postgres::error::SqlState::INSUFFICIENT_PRIVILEGE) {
                " (creating or migrating the library needs the owner's role; a ship's role only reads and pushes)"
            } else {
                ""
            };
            FleetError::Sql {
                at: at.into(),
                what: format!("migrating the schema to version {}{hint}", v + 1),
                cause,
            }
        })?;
        tx.execute("INSERT INTO lookout.schema_version (version) VALUES ($1)", &[&(v + 1)])
            .map_err(FleetError::sql(at, "recording the schema version"))?;
    }
    tx.commit().map_err(FleetError::sql(at, "committing the migration"))?;
    Ok(was)
}

/// Checks that the server's library is the version this program reads.
pub fn check(client: &mut Client, at: &str) -> Result<(), FleetError> {
    match server_version(client, at)? {
        SCHEMA_VERSION => Ok(()),
        0 => Err(FleetError::Library {
            at: at.into(),
            why: "the server has no Lookout library yet: push a voyage to it with the owner's role first".into(),
        }),
        v if v > SCHEMA_VERSION => Err(newer(at, v)),
        v => Err(FleetError::Library {
            at: at.into(),
            why: format!("the server's library has schema version {v}, older than this Lookout's {SCHEMA_VERSION}: a push with the owner's role migrates it"),
        }),
    }
}
