//! The `sessions` table: one row per session (instance, settings, pick, version), and the
//! summaries a listing shows.

use rusqlite::{params, Connection, OptionalExtension};

use super::Tx;
use crate::{SessionError, SessionId};

/// The schedule the person picked: plan `plan` of round `round`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    /// The round.
    pub round: usize,
    /// Index into the round's plans.
    pub plan: usize,
    /// When (Unix seconds).
    pub at: i64,
}

/// A session in a listing.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionInfo {
    /// Its id.
    pub id: SessionId,
    /// Its name.
    pub name: String,
    /// Created (Unix seconds).
    pub created_at: i64,
    /// Last changed.
    pub updated_at: i64,
    /// Rounds run.
    pub rounds: usize,
    /// Preferences in force.
    pub active_preferences: usize,
    /// The pick, if made.
    pub chosen: Option<Choice>,
}

/// A stored session row (`instance`, `task_ids` and `settings` are JSON text).
pub(crate) struct SessionRow {
    pub(crate) name: String,
    pub(crate) created_at: i64,
    pub(crate) updated_at: i64,
    pub(crate) version: i64,
    pub(crate) instance: String,
    pub(crate) task_ids: String,
    pub(crate) settings: String,
    pub(crate) chosen: Option<Choice>,
}

impl Tx<'_> {
    /// Replace the settings of the rounds to come.
    pub(crate) fn set_settings(&self, settings: &str) -> Result<(), SessionError> {
        self.tx.execute(
            "UPDATE sessions SET settings = ?2 WHERE id = ?1",
            params![self.id.0, settings],
        )?;
        Ok(())
    }

    /// Record the pick.
    pub(crate) fn set_chosen(&self, c: Choice) -> Result<(), SessionError> {
        self.tx.execute(
            "UPDATE sessions SET chosen_round = ?2, chosen_plan = ?3, chosen_at = ?4
             WHERE id = ?1",
            params![self.id.0, c.round as i64, c.plan as i64, c.at],
        )?;
        Ok(())
    }
}

/// The version of session `id` (every change bumps it).
pub(super) fn version(conn: &Connection, id: SessionId) -> Result<i64, SessionError> {
    conn.query_row("SELECT version FROM sessions WHERE id = ?1", [id.0], |r| {
        r.get(0)
    })
    .optional()?
    .ok_or(SessionError::UnknownSession(id))
}

/// Set the version and the time of the last change.
pub(super) fn bump(conn: &Connection, id: SessionId, version: i64) -> Result<(), SessionError> {
    conn.execute(
        "UPDATE sessions SET version = ?2, updated_at = ?3 WHERE id = ?1",
        params![id.0, version, crate::now()],
    )?;
    Ok(())
}

/// Insert a new session; returns its id.
pub(super) fn insert(
    conn: &Connection,
    name: &str,
    instance: &str,
    task_ids: &str,
    settings: &str,
) -> Result<SessionId, SessionError> {
    conn.execute(
        "INSERT INTO sessions (name, created_at, updated_at, instance, task_ids, settings)
         VALUES (?1, ?2, ?2, ?3, ?4, ?5)",
        params![name, crate::now(), instance, task_ids, settings],
    )?;
    Ok(SessionId(conn.last_insert_rowid()))
}

/// Delete a session (its rows in the other tables go with it); returns whether it existed.
pub(super) fn delete(conn: &Connection, id: SessionId) -> Result<bool, SessionError> {
    Ok(conn.execute("DELETE FROM sessions WHERE id = ?1", [id.0])? > 0)
}

/// The row of session `id`.
pub(super) fn read(conn: &Connection, id: SessionId) -> Result<SessionRow, SessionError> {
    conn.query_row(
        "SELECT name, created_at, updated_at, version, instance, task_ids, settings,
                chosen_round, chosen_plan, chosen_at
         FROM sessions WHERE id = ?1",
        [id.0],
        |r| {
            Ok(SessionRow {
                name: r.get(0)?,
                created_at: r.get(1)?,
                updated_at: r.get(2)?,
                version: r.get(3)?,
                instance: r.get(4)?,
                task_ids: r.get(5)?,
                settings: r.get(6)?,
                chosen: choice(r, 7)?,
            })
        },
    )
    .optional()?
    .ok_or(SessionError::UnknownSession(id))
}

/// The pick stored in columns `at`, `at + 1` (round, plan) and `at + 2` (when).
fn choice(r: &rusqlite::Row, at: usize) -> rusqlite::Result<Option<Choice>> {
    Ok(
        match (
            r.get::<_, Option<i64>>(at)?,
            r.get::<_, Option<i64>>(at + 1)?,
        ) {
            (Some(round), Some(plan)) => Some(Choice {
                round: round as usize,
                plan: plan as usize,
                at: r.get::<_, Option<i64>>(at + 2)?.unwrap_or(0),
            }),
            _ => None,
        },
    )
}

/// The columns of a [`SessionInfo`] ([`info_row`] reads them).
const INFO_SELECT: &str = "SELECT s.id, s.name, s.created_at, s.updated_at, s.chosen_round,
        s.chosen_plan, s.chosen_at,
        (SELECT COUNT(*) FROM rounds r WHERE r.session_id = s.id),
        (SELECT COUNT(*) FROM preferences p WHERE p.session_id = s.id AND p.active = 1)
    FROM sessions s";

fn info_row(r: &rusqlite::Row) -> rusqlite::Result<SessionInfo> {
    Ok(SessionInfo {
        id: SessionId(r.get(0)?),
        name: r.get(1)?,
        created_at: r.get(2)?,
        updated_at: r.get(3)?,
        chosen: choice(r, 4)?,
        rounds: r.get::<_, i64>(7)? as usize,
        active_preferences: r.get::<_, i64>(8)? as usize,
    })
}

/// Every session's summary, newest first.
pub(super) fn list(conn: &Connection) -> Result<Vec<SessionInfo>, SessionError> {
    let mut st = conn.prepare(&format!("{INFO_SELECT} ORDER BY s.id DESC"))?;
    let rows = st.query_map([], info_row)?;
    Ok(rows.collect::<Result<Vec<_>, _>>()?)
}

/// One session's summary.
pub(super) fn info(conn: &Connection, id: SessionId) -> Result<SessionInfo, SessionError> {
    conn.query_row(&format!("{INFO_SELECT} WHERE s.id = ?1"), [id.0], info_row)
        .optional()?
        .ok_or(SessionError::UnknownSession(id))
}
