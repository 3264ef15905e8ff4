//! The `preferences` table: the session's preferences, removed ones included.

use rusqlite::{params, Connection};

use super::{next_idx, Tx};
use crate::{SessionError, SessionId};

/// A stored preference (`meaning` is JSON text in the `meaning` format).
#[derive(Clone, Debug)]
pub(crate) struct PreferenceRow {
    pub(crate) idx: usize,
    pub(crate) utterance: Option<usize>,
    pub(crate) meaning: String,
    pub(crate) origin: String,
    pub(crate) echo: String,
    pub(crate) tasks: usize,
    pub(crate) active: bool,
    pub(crate) added_before_round: usize,
    pub(crate) removed_before_round: Option<usize>,
}

impl Tx<'_> {
    /// Insert `row` as a new active preference with the next index (its `idx`, `active` and
    /// `removed_before_round` are ignored); returns the index.
    pub(crate) fn insert_preference(&self, row: &PreferenceRow) -> Result<usize, SessionError> {
        let idx = next_idx(self.tx, "preferences", self.id)?;
        self.tx.execute(
            "INSERT INTO preferences (session_id, idx, utterance, meaning, origin, echo, tasks,
                 active, added_before_round)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 1, ?8)",
            params![
                self.id.0,
                idx as i64,
                row.utterance.map(|u| u as i64),
                row.meaning,
                row.origin,
                row.echo,
                row.tasks as i64,
                row.added_before_round as i64
            ],
        )?;
        Ok(idx)
    }

    /// Take preference `idx` out of force; returns whether it was in force.
    pub(crate) fn remove_preference(
        &self,
        idx: usize,
        before_round: usize,
    ) -> Result<bool, SessionError> {
        let n = self.tx.execute(
            "UPDATE preferences SET active = 0, removed_before_round = ?3
             WHERE session_id = ?1 AND idx = ?2 AND active = 1",
            params![self.id.0, idx as i64, before_round as i64],
        )?;
        Ok(n > 0)
    }

    /// Replace the meaning and echo of preference `idx`; returns whether it was in force.
    pub(crate) fn edit_preference(
        &self,
        idx: usize,
        meaning: &str,
        echo: &str,
    ) -> Result<bool, SessionError> {
        let n = self.tx.execute(
            "UPDATE preferences SET meaning = ?3, echo = ?4
             WHERE session_id = ?1 AND idx = ?2 AND active = 1",
            params![self.id.0, idx as i64, meaning, echo],
        )?;
        Ok(n > 0)
    }
}

/// Every preference of session `id`, in order.
pub(super) fn read(conn: &Connection, id: SessionId) -> Result<Vec<PreferenceRow>, SessionError> {
    let mut st = conn.prepare(
        "SELECT idx, utterance, meaning, origin, echo, tasks, active,
                added_before_round, removed_before_round
         FROM preferences WHERE session_id = ?1 ORDER BY idx",
    )?;
    let rows = st.query_map([id.0], |r| {
        Ok(PreferenceRow {
            idx: r.get::<_, i64>(0)? as usize,
            utterance: r.get::<_, Option<i64>>(1)?.map(|u| u as usize),
            meaning: r.get(2)?,
            origin: r.get(3)?,
            echo: r.get(4)?,
            tasks: r.get::<_, i64>(5)? as usize,
            active: r.get(6)?,
            added_before_round: r.get::<_, i64>(7)? as usize,
            removed_before_round: r.get::<_, Option<i64>>(8)?.map(|x| x as usize),
        })
    })?;
    Ok(rows.collect::<Result<Vec<_>, _>>()?)
}
