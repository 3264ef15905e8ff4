//! The schema: its migrations, the mark that a database file is ours, and connection settings.
//!
//! **Schema versions.** `PRAGMA user_version` is the number of migrations applied; opening a
//! database applies the missing ones from [`MIGRATIONS`] in order, each in its own
//! transaction together with the new `user_version` (so a migration is applied whole or not at
//! all, and two processes opening the same file at once apply it once). `PRAGMA
//! application_id` marks the file as ours; a database with other tables and no such mark is
//! refused, and so is one of a newer schema.

use std::time::Duration;

use rusqlite::{Connection, TransactionBehavior};

use crate::SessionError;

/// `PRAGMA application_id` of a prefsched session database ("PSes").
const APPLICATION_ID: i32 = 0x5053_6573;

/// The migrations, in order; `user_version` = how many are applied.
pub(super) const MIGRATIONS: &[&str] = &[
    // 1: sessions, utterances, preferences, rounds, events.
    r#"
CREATE TABLE sessions (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    name          TEXT    NOT NULL,
    created_at    INTEGER NOT NULL,
    updated_at    INTEGER NOT NULL,
    -- bumped by every change: a session object knows whether it is current
    version       INTEGER NOT NULL DEFAULT 0,
    -- the instance JSON (problem_to_json) and the task order plans are indexed by
    instance      TEXT    NOT NULL,
    task_ids      TEXT    NOT NULL,
    settings      TEXT    NOT NULL,
    chosen_round  INTEGER,
    chosen_plan   INTEGER,
    chosen_at     INTEGER,
    CHECK ((chosen_round IS NULL) = (chosen_plan IS NULL))
);
CREATE TABLE utterances (
    session_id    INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    idx           INTEGER NOT NULL,
    said_at       INTEGER NOT NULL,
    before_round  INTEGER NOT NULL,
    text          TEXT    NOT NULL,
    translator    TEXT    NOT NULL,
    verdict       TEXT    NOT NULL
                  CHECK (verdict IN ('pending', 'accepted', 'rejected', 'not_understood')),
    -- JSON array: per preference its meaning, echo and compiled size
    translation   TEXT    NOT NULL,
    error         TEXT,
    answered_at   INTEGER,
    PRIMARY KEY (session_id, idx)
);
CREATE TABLE preferences (
    session_id    INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    idx           INTEGER NOT NULL,
    utterance     INTEGER,
    -- the preference in the meaning format, weight and hard included
    meaning       TEXT    NOT NULL,
    origin        TEXT    NOT NULL,
    echo          TEXT    NOT NULL,
    tasks         INTEGER NOT NULL,
    active        INTEGER NOT NULL CHECK (active IN (0, 1)),
    added_before_round   INTEGER NOT NULL,
    removed_before_round INTEGER,
    PRIMARY KEY (session_id, idx),
    FOREIGN KEY (session_id, utterance) REFERENCES utterances(session_id, idx)
);
CREATE TABLE rounds (
    session_id    INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    idx           INTEGER NOT NULL,
    -- everything but the plans (settings, preferences in force, Π_b, shown, timings)
    meta          TEXT    NOT NULL,
    -- Π_all: a JSON array of start-time arrays
    plans         TEXT    NOT NULL,
    PRIMARY KEY (session_id, idx)
);
CREATE TABLE events (
    seq           INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id    INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    at            INTEGER NOT NULL,
    kind          TEXT    NOT NULL,
    detail        TEXT    NOT NULL
);
CREATE INDEX events_by_session ON events(session_id, seq);
"#,
];

/// The schema version this build writes (the number of migrations).
pub const SCHEMA_VERSION: i64 = MIGRATIONS.len() as i64;

/// Settings of every connection.
pub(super) fn configure(conn: &Connection) -> Result<(), SessionError> {
    conn.busy_timeout(Duration::from_secs(30))?;
    conn.pragma_update(None, "foreign_keys", true)?;
    Ok(())
}

/// Switch a database file (known to be ours) to the WAL journal; the mode stays with the
/// file.
pub(super) fn use_wal(conn: &Connection) -> Result<(), SessionError> {
    let mode: String = conn.query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))?;
    if !mode.eq_ignore_ascii_case("wal") {
        return Err(SessionError::Corrupt(format!(
            "could not switch the database to WAL mode (it is {mode})"
        )));
    }
    Ok(())
}

/// Apply the missing migrations (see the module documentation).
pub(super) fn migrate(conn: &mut Connection) -> Result<(), SessionError> {
    let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
    let version: i64 = tx.query_row("PRAGMA user_version", [], |r| r.get(0))?;
    let app: i32 = tx.query_row("PRAGMA application_id", [], |r| r.get(0))?;
    if version > SCHEMA_VERSION {
        return Err(SessionError::SchemaTooNew {
            found: version,
            known: SCHEMA_VERSION,
        });
    }
    if version == 0 {
        let tables: i64 = tx.query_row(
            "SELECT COUNT(*) FROM sqlite_master WHERE name NOT LIKE 'sqlite_%'",
            [],
            |r| r.get(0),
        )?;
        if tables > 0 {
            return Err(SessionError::Corrupt(
                "not a prefsched session database: it holds other tables".into(),
            ));
        }
        tx.pragma_update(None, "application_id", APPLICATION_ID)?;
    } else if app != APPLICATION_ID {
        return Err(SessionError::Corrupt(format!(
            "not a prefsched session database (application id {app:#x})"
        )));
    }
    if version == SCHEMA_VERSION {
        return Ok(()); // nothing to do; the transaction rolls back
    }
    for (i, m) in MIGRATIONS.iter().enumerate().skip(version as usize) {
        tx.execute_batch(m)?;
        tx.pragma_update(None, "user_version", i as i64 + 1)?;
    }
    tx.commit()?;
    Ok(())
}
