//! The `events` table: a session's history, one row per change.

use rusqlite::{params, Connection};

use super::Tx;
use crate::{SessionError, SessionId};

/// A stored event: when, what, and its detail as JSON text.
pub(crate) struct EventRow {
    pub(crate) at: i64,
    pub(crate) kind: String,
    pub(crate) detail: String,
}

impl Tx<'_> {
    /// Record an event of the session's history.
    pub(crate) fn event(&self, kind: &str, detail: &serde_json::Value) -> Result<(), SessionError> {
        insert(self.tx, self.id, kind, detail)
    }
}

pub(super) fn insert(
    conn: &Connection,
    id: SessionId,
    kind: &str,
    detail: &serde_json::Value,
) -> Result<(), SessionError> {
    conn.execute(
        "INSERT INTO events (session_id, at, kind, detail) VALUES (?1, ?2, ?3, ?4)",
        params![id.0, crate::now(), kind, detail.to_string()],
    )?;
    Ok(())
}

/// The history of session `id`, oldest first.
pub(super) fn read(conn: &Connection, id: SessionId) -> Result<Vec<EventRow>, SessionError> {
    let mut st =
        conn.prepare("SELECT at, kind, detail FROM events WHERE session_id = ?1 ORDER BY seq")?;
    let rows = st.query_map([id.0], |r| {
        Ok(EventRow {
            at: r.get(0)?,
            kind: r.get(1)?,
            detail: r.get(2)?,
        })
    })?;
    Ok(rows.collect::<Result<Vec<_>, _>>()?)
}
