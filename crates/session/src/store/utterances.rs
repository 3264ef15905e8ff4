//! The `utterances` table: everything the person said, with its translation and verdict.

use rusqlite::{params, Connection};

use super::{next_idx, Tx};
use crate::{SessionError, SessionId};

/// A stored utterance (`translation` is JSON text; `verdict` its stored name).
#[derive(Clone, Debug)]
pub(crate) struct UtteranceRow {
    pub(crate) idx: usize,
    pub(crate) said_at: i64,
    pub(crate) before_round: usize,
    pub(crate) text: String,
    pub(crate) translator: String,
    pub(crate) verdict: String,
    pub(crate) translation: String,
    pub(crate) error: Option<String>,
    pub(crate) answered_at: Option<i64>,
}

impl Tx<'_> {
    /// Insert `row` with the next index (its `idx` is ignored); returns the index.
    pub(crate) fn insert_utterance(&self, row: &UtteranceRow) -> Result<usize, SessionError> {
        let idx = next_idx(self.tx, "utterances", self.id)?;
        self.tx.execute(
            "INSERT INTO utterances (session_id, idx, said_at, before_round, text,
                 translator, verdict, translation, error)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
            params![
                self.id.0,
                idx as i64,
                row.said_at,
                row.before_round as i64,
                row.text,
                row.translator,
                row.verdict,
                row.translation,
                row.error
            ],
        )?;
        Ok(idx)
    }

    /// Set the verdict of utterance `idx` if it is still pending; returns whether it was.
    pub(crate) fn answer_utterance(&self, idx: usize, verdict: &str) -> Result<bool, SessionError> {
        let n = self.tx.execute(
            "UPDATE utterances SET verdict = ?3, answered_at = ?4
             WHERE session_id = ?1 AND idx = ?2 AND verdict = 'pending'",
            params![self.id.0, idx as i64, verdict, crate::now()],
        )?;
        Ok(n > 0)
    }
}

/// Every utterance of session `id`, in order.
pub(super) fn read(conn: &Connection, id: SessionId) -> Result<Vec<UtteranceRow>, SessionError> {
    let mut st = conn.prepare(
        "SELECT idx, said_at, before_round, text, translator, verdict, translation,
                error, answered_at
         FROM utterances WHERE session_id = ?1 ORDER BY idx",
    )?;
    let rows = st.query_map([id.0], |r| {
        Ok(UtteranceRow {
            idx: r.get::<_, i64>(0)? as usize,
            said_at: r.get(1)?,
            before_round: r.get::<_, i64>(2)? as usize,
            text: r.get(3)?,
            translator: r.get(4)?,
            verdict: r.get(5)?,
            translation: r.get(6)?,
            error: r.get(7)?,
            answered_at: r.get(8)?,
        })
    })?;
    Ok(rows.collect::<Result<Vec<_>, _>>()?)
}
