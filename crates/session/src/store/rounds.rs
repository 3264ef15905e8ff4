//! The `rounds` table: each round's record (`meta`) and its plans Π_all, as JSON text.

use rusqlite::{params, Connection, OptionalExtension};

use super::Tx;
use crate::{SessionError, SessionId};

/// A stored round.
pub(crate) struct RoundRow {
    pub(crate) idx: usize,
    pub(crate) meta: String,
    pub(crate) plans: String,
}

impl Tx<'_> {
    /// How many rounds are stored.
    pub(crate) fn round_count(&self) -> Result<usize, SessionError> {
        let n: i64 = self.tx.query_row(
            "SELECT COUNT(*) FROM rounds WHERE session_id = ?1",
            [self.id.0],
            |r| r.get(0),
        )?;
        Ok(n as usize)
    }

    /// Whether round `idx` is stored.
    pub(crate) fn round_exists(&self, idx: usize) -> Result<bool, SessionError> {
        let found: Option<i64> = self
            .tx
            .query_row(
                "SELECT 1 FROM rounds WHERE session_id = ?1 AND idx = ?2",
                params![self.id.0, idx as i64],
                |r| r.get(0),
            )
            .optional()?;
        Ok(found.is_some())
    }

    /// Store a round.
    pub(crate) fn insert_round(&self, row: &RoundRow) -> Result<(), SessionError> {
        self.tx.execute(
            "INSERT INTO rounds (session_id, idx, meta, plans) VALUES (?1, ?2, ?3, ?4)",
            params![self.id.0, row.idx as i64, row.meta, row.plans],
        )?;
        Ok(())
    }
}

/// Every round of session `id`, in order.
pub(super) fn read(conn: &Connection, id: SessionId) -> Result<Vec<RoundRow>, SessionError> {
    let mut st =
        conn.prepare("SELECT idx, meta, plans FROM rounds WHERE session_id = ?1 ORDER BY idx")?;
    let rows = st.query_map([id.0], |r| {
        Ok(RoundRow {
            idx: r.get::<_, i64>(0)? as usize,
            meta: r.get(1)?,
            plans: r.get(2)?,
        })
    })?;
    Ok(rows.collect::<Result<Vec<_>, _>>()?)
}
