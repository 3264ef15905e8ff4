//! The SQLite store: schema migrations, connections, and reading and writing sessions.
//!
//! **Schema versions.** `PRAGMA user_version` is the number of migrations applied; opening a
//! database applies the missing ones from [`MIGRATIONS`] in order, each in its own
//! transaction together with the new `user_version` (so a migration is applied whole or not at
//! all, and two processes opening the same file at once apply it once). `PRAGMA
//! application_id` marks the file as ours; a database with other tables and no such mark is
//! refused, and so is one of a newer schema.
//!
//! **Concurrency.** A file store keeps a few idle connections (WAL journal, so readers never
//! wait for a writer, and a busy time-out for writers); every operation borrows one for a
//! single transaction and gives it back. Writes start `BEGIN IMMEDIATE`, so two writers queue
//! instead of failing on a lock upgrade. No connection and no lock is held while a round
//! solves: a round is computed first and stored in one transaction at the end.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use prefsched_model::{parse_problem, problem_to_json, Problem};
use rusqlite::{params, Connection, OptionalExtension, Transaction, TransactionBehavior};
use serde_json::Value;

use crate::session::{Choice, Event, PreferenceEntry, Session, SessionInfo, Utterance};
use crate::{Round, SessionError, SessionId, Settings};

/// `PRAGMA application_id` of a prefsched session database ("PSes").
const APPLICATION_ID: i32 = 0x5053_6573;

/// The migrations, in order; `user_version` = how many are applied.
const MIGRATIONS: &[&str] = &[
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

/// Idle connections a file store keeps.
const IDLE: usize = 8;

enum Kind {
    File {
        path: PathBuf,
        idle: Mutex<Vec<Connection>>,
    },
    Memory(Mutex<Connection>),
}

/// A session database. Clone it freely: clones share the database (and, for a file, its
/// connections); it is `Send + Sync`.
#[derive(Clone)]
pub struct Store {
    inner: Arc<Kind>,
}

impl std::fmt::Debug for Store {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &*self.inner {
            Kind::File { path, .. } => write!(f, "Store({})", path.display()),
            Kind::Memory(_) => f.write_str("Store(in memory)"),
        }
    }
}

/// Settings of every connection.
fn configure(conn: &Connection) -> Result<(), SessionError> {
    conn.busy_timeout(Duration::from_secs(30))?;
    conn.pragma_update(None, "foreign_keys", true)?;
    Ok(())
}

/// Switch a database file (known to be ours) to the WAL journal; the mode stays with the
/// file.
fn use_wal(conn: &Connection) -> Result<(), SessionError> {
    let mode: String = conn.query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))?;
    if !mode.eq_ignore_ascii_case("wal") {
        return Err(SessionError::Corrupt(format!(
            "could not switch the database to WAL mode (it is {mode})"
        )));
    }
    Ok(())
}

/// Apply the missing migrations (see the module documentation).
fn migrate(conn: &mut Connection) -> Result<(), SessionError> {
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

fn corrupt(id: SessionId, what: impl std::fmt::Display) -> SessionError {
    SessionError::Corrupt(format!("session {id}: stored data is damaged: {what}"))
}

fn json_col(id: SessionId, what: &str, text: &str) -> Result<Value, SessionError> {
    serde_json::from_str(text).map_err(|e| corrupt(id, format!("{what}: {e}")))
}

/// Record an event of a session's history.
pub(crate) fn event(
    tx: &Transaction,
    id: SessionId,
    kind: &str,
    detail: Value,
) -> Result<(), SessionError> {
    tx.execute(
        "INSERT INTO events (session_id, at, kind, detail) VALUES (?1, ?2, ?3, ?4)",
        params![id.0, crate::now(), kind, detail.to_string()],
    )?;
    Ok(())
}

/// The history of session `id`, oldest first; `detail` decodes each event's detail.
pub(crate) fn read_events(
    conn: &Connection,
    id: SessionId,
    detail: impl Fn(&str) -> Result<Value, SessionError>,
) -> Result<Vec<Event>, SessionError> {
    let mut st =
        conn.prepare("SELECT at, kind, detail FROM events WHERE session_id = ?1 ORDER BY seq")?;
    let rows = st.query_map([id.0], |r| {
        Ok((
            r.get::<_, i64>(0)?,
            r.get::<_, String>(1)?,
            r.get::<_, String>(2)?,
        ))
    })?;
    let mut out = Vec::new();
    for row in rows {
        let (at, kind, text) = row?;
        out.push(Event {
            at,
            kind,
            detail: detail(&text)?,
        });
    }
    Ok(out)
}

impl Store {
    /// Open (or create) the database file at `path`, applying missing migrations. A file that
    /// is not a prefsched database, a damaged one or one of a newer schema is an error.
    pub fn open(path: &Path) -> Result<Store, SessionError> {
        let mut conn = Connection::open(path)?;
        configure(&conn)?;
        // Check that the file is ours (and bring its schema up to date) before changing its
        // journal mode.
        migrate(&mut conn)?;
        use_wal(&conn)?;
        Ok(Store {
            inner: Arc::new(Kind::File {
                path: path.to_path_buf(),
                idle: Mutex::new(vec![conn]),
            }),
        })
    }

    /// A database in memory (one connection; gone when the last clone is dropped).
    pub fn in_memory() -> Result<Store, SessionError> {
        let mut conn = Connection::open_in_memory()?;
        configure(&conn)?;
        migrate(&mut conn)?;
        Ok(Store {
            inner: Arc::new(Kind::Memory(Mutex::new(conn))),
        })
    }

    /// The database file (`None` in memory).
    pub fn path(&self) -> Option<&Path> {
        match &*self.inner {
            Kind::File { path, .. } => Some(path),
            Kind::Memory(_) => None,
        }
    }

    /// Run `f` with a connection of its own.
    pub(crate) fn with<T>(
        &self,
        f: impl FnOnce(&mut Connection) -> Result<T, SessionError>,
    ) -> Result<T, SessionError> {
        match &*self.inner {
            Kind::Memory(m) => f(&mut m.lock().unwrap_or_else(PoisonError::into_inner)),
            Kind::File { path, idle } => {
                let taken = idle.lock().unwrap_or_else(PoisonError::into_inner).pop();
                let mut conn = match taken {
                    Some(c) => c,
                    None => {
                        let c = Connection::open(path)?;
                        configure(&c)?;
                        c
                    }
                };
                let out = f(&mut conn);
                let mut idle = idle.lock().unwrap_or_else(PoisonError::into_inner);
                if idle.len() < IDLE && conn.is_autocommit() {
                    idle.push(conn);
                }
                out
            }
        }
    }

    /// One write transaction on session `id`: `f` runs inside it, then the session's version
    /// is bumped and the transaction commits. Returns `f`'s value and the new version.
    pub(crate) fn write<T>(
        &self,
        id: SessionId,
        f: impl FnOnce(&Transaction) -> Result<T, SessionError>,
    ) -> Result<(T, i64), SessionError> {
        self.with(|conn| {
            let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
            let version: i64 = tx
                .query_row("SELECT version FROM sessions WHERE id = ?1", [id.0], |r| {
                    r.get(0)
                })
                .optional()?
                .ok_or(SessionError::UnknownSession(id))?;
            let out = f(&tx)?;
            tx.execute(
                "UPDATE sessions SET version = ?2, updated_at = ?3 WHERE id = ?1",
                params![id.0, version + 1, crate::now()],
            )?;
            tx.commit()?;
            Ok((out, version + 1))
        })
    }

    /// The schema version of the database (`PRAGMA user_version`).
    pub fn schema_version(&self) -> Result<i64, SessionError> {
        self.with(|c| Ok(c.query_row("PRAGMA user_version", [], |r| r.get(0))?))
    }

    /// Start a session on `problem` (its settings validated against it).
    pub fn create(
        &self,
        problem: &Problem,
        settings: Settings,
        name: &str,
    ) -> Result<Session, SessionError> {
        let settings = settings.validate(problem)?;
        let instance = problem_to_json(problem);
        // What is stored must read back as the same problem, task order included.
        let back = parse_problem(&instance.to_string(), "instance")?;
        let ids: Vec<&str> = problem.tasks.iter().map(|t| t.id.as_str()).collect();
        if back
            .tasks
            .iter()
            .map(|t| t.id.as_str())
            .ne(ids.iter().copied())
        {
            return Err(SessionError::BadInput(
                "the instance does not read back with the same task order".into(),
            ));
        }
        let name = if name.trim().is_empty() {
            problem.name.as_str()
        } else {
            name.trim()
        };
        let now = crate::now();
        let id = self.with(|conn| {
            let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
            tx.execute(
                "INSERT INTO sessions (name, created_at, updated_at, instance, task_ids, settings)
                 VALUES (?1, ?2, ?2, ?3, ?4, ?5)",
                params![
                    name,
                    now,
                    instance.to_string(),
                    serde_json::json!(ids).to_string(),
                    settings.to_json().to_string()
                ],
            )?;
            let id = SessionId(tx.last_insert_rowid());
            event(
                &tx,
                id,
                "created",
                serde_json::json!({"name": name, "tasks": ids.len()}),
            )?;
            tx.commit()?;
            Ok(id)
        })?;
        self.load(id)
    }

    /// Start a session on an instance given as JSON text (`label` names it in errors); a
    /// broken instance is [`SessionError::BadInstance`] with every problem found.
    pub fn create_from_json(
        &self,
        text: &str,
        label: &str,
        settings: Settings,
        name: &str,
    ) -> Result<Session, SessionError> {
        let problem = parse_problem(text, label)?;
        self.create(&problem, settings, name)
    }

    /// Every session, newest first.
    pub fn list(&self) -> Result<Vec<SessionInfo>, SessionError> {
        self.with(|conn| {
            let mut st = conn.prepare(&format!("{INFO_SELECT} ORDER BY s.id DESC"))?;
            let rows = st.query_map([], info_row)?;
            Ok(rows.collect::<Result<Vec<_>, _>>()?)
        })
    }

    /// One session's summary, without loading it (cheap enough to poll).
    pub fn info(&self, id: SessionId) -> Result<SessionInfo, SessionError> {
        self.with(|conn| {
            conn.query_row(&format!("{INFO_SELECT} WHERE s.id = ?1"), [id.0], info_row)
                .optional()?
                .ok_or(SessionError::UnknownSession(id))
        })
    }

    /// Delete a session and everything in it.
    pub fn delete(&self, id: SessionId) -> Result<(), SessionError> {
        self.with(|conn| {
            let n = conn.execute("DELETE FROM sessions WHERE id = ?1", [id.0])?;
            if n == 0 {
                return Err(SessionError::UnknownSession(id));
            }
            Ok(())
        })
    }

    /// Load a session with everything in it (one read transaction: a consistent snapshot).
    pub fn load(&self, id: SessionId) -> Result<Session, SessionError> {
        self.with(|conn| {
            let tx = conn.transaction()?;
            let row = tx
                .query_row(
                    "SELECT name, created_at, updated_at, version, instance, task_ids, settings,
                            chosen_round, chosen_plan, chosen_at
                     FROM sessions WHERE id = ?1",
                    [id.0],
                    |r| {
                        Ok((
                            r.get::<_, String>(0)?,
                            r.get::<_, i64>(1)?,
                            r.get::<_, i64>(2)?,
                            r.get::<_, i64>(3)?,
                            r.get::<_, String>(4)?,
                            r.get::<_, String>(5)?,
                            r.get::<_, String>(6)?,
                            r.get::<_, Option<i64>>(7)?,
                            r.get::<_, Option<i64>>(8)?,
                            r.get::<_, Option<i64>>(9)?,
                        ))
                    },
                )
                .optional()?
                .ok_or(SessionError::UnknownSession(id))?;
            let (name, created_at, updated_at, version, instance, task_ids, settings) =
                (row.0, row.1, row.2, row.3, row.4, row.5, row.6);
            let problem = parse_problem(&instance, &format!("session {id} instance"))
                .map_err(|e| corrupt(id, e))?;
            let ids = json_col(id, "task ids", &task_ids)?;
            let same = ids.as_array().is_some_and(|a| {
                a.len() == problem.tasks.len()
                    && a.iter()
                        .zip(&problem.tasks)
                        .all(|(x, t)| x.as_str() == Some(t.id.as_str()))
            });
            if !same {
                return Err(corrupt(id, "the task order does not match the instance"));
            }
            let settings = Settings::from_json(&json_col(id, "settings", &settings)?)
                .map_err(|e| corrupt(id, e))?;
            let chosen = match (row.7, row.8) {
                (Some(round), Some(plan)) => Some(Choice {
                    round: round as usize,
                    plan: plan as usize,
                    at: row.9.unwrap_or(0),
                }),
                _ => None,
            };
            let utterances = {
                let mut st = tx.prepare(
                    "SELECT idx, said_at, before_round, text, translator, verdict, translation,
                            error, answered_at
                     FROM utterances WHERE session_id = ?1 ORDER BY idx",
                )?;
                let rows = st.query_map([id.0], |r| {
                    Ok((
                        r.get::<_, i64>(0)?,
                        r.get::<_, i64>(1)?,
                        r.get::<_, i64>(2)?,
                        r.get::<_, String>(3)?,
                        r.get::<_, String>(4)?,
                        r.get::<_, String>(5)?,
                        r.get::<_, String>(6)?,
                        r.get::<_, Option<String>>(7)?,
                        r.get::<_, Option<i64>>(8)?,
                    ))
                })?;
                let mut out = Vec::new();
                for row in rows {
                    let r = row?;
                    let translation = json_col(id, "translation", &r.6)?;
                    out.push(
                        Utterance::from_stored(
                            &problem,
                            r.0 as usize,
                            r.1,
                            r.2 as usize,
                            r.3,
                            r.4,
                            &r.5,
                            &translation,
                            r.7,
                            r.8,
                        )
                        .map_err(|e| corrupt(id, format!("utterance {}: {e}", r.0)))?,
                    );
                }
                out
            };
            let preferences = {
                let mut st = tx.prepare(
                    "SELECT idx, utterance, meaning, origin, echo, tasks, active,
                            added_before_round, removed_before_round
                     FROM preferences WHERE session_id = ?1 ORDER BY idx",
                )?;
                let rows = st.query_map([id.0], |r| {
                    Ok((
                        r.get::<_, i64>(0)?,
                        r.get::<_, Option<i64>>(1)?,
                        r.get::<_, String>(2)?,
                        r.get::<_, String>(3)?,
                        r.get::<_, String>(4)?,
                        r.get::<_, i64>(5)?,
                        r.get::<_, bool>(6)?,
                        r.get::<_, i64>(7)?,
                        r.get::<_, Option<i64>>(8)?,
                    ))
                })?;
                let mut out = Vec::new();
                for row in rows {
                    let r = row?;
                    let meaning = json_col(id, "meaning", &r.2)?;
                    let preference =
                        prefsched_prefs::preference_from_meaning(&problem, &meaning, &r.3)
                            .map_err(|e| corrupt(id, format!("preference {}: {e}", r.0)))?;
                    out.push(PreferenceEntry {
                        index: r.0 as usize,
                        utterance: r.1.map(|u| u as usize),
                        preference,
                        echo: r.4,
                        tasks: r.5 as usize,
                        active: r.6,
                        added_before_round: r.7 as usize,
                        removed_before_round: r.8.map(|x| x as usize),
                    });
                }
                out
            };
            let rounds = {
                let mut st = tx.prepare(
                    "SELECT idx, meta, plans FROM rounds WHERE session_id = ?1 ORDER BY idx",
                )?;
                let rows = st.query_map([id.0], |r| {
                    Ok((
                        r.get::<_, i64>(0)?,
                        r.get::<_, String>(1)?,
                        r.get::<_, String>(2)?,
                    ))
                })?;
                let mut out: Vec<Round> = Vec::new();
                for row in rows {
                    let (idx, meta, plans) = row?;
                    let meta = json_col(id, "round", &meta)?;
                    let plans = json_col(id, "plans", &plans)?;
                    let round = Round::from_stored(&problem, &meta, &plans)
                        .map_err(|e| corrupt(id, format!("round {idx}: {e}")))?;
                    if round.index != out.len() || idx as usize != out.len() {
                        return Err(corrupt(id, format!("round {idx} is out of order")));
                    }
                    out.push(round);
                }
                out
            };
            if let Some(c) = &chosen {
                let ok = rounds.get(c.round).is_some_and(|r| c.plan < r.plans.len());
                if !ok {
                    return Err(corrupt(id, "the chosen plan does not exist"));
                }
            }
            let history = read_events(&tx, id, |d| json_col(id, "event", d))?;
            Ok(Session {
                store: self.clone(),
                id,
                version,
                name,
                created_at,
                updated_at,
                problem,
                instance,
                settings,
                utterances,
                preferences,
                rounds,
                chosen,
                history,
            })
        })
    }
}

/// The columns of a [`SessionInfo`] ([`info_row`] reads them).
const INFO_SELECT: &str = "SELECT s.id, s.name, s.created_at, s.updated_at, s.chosen_round,
        s.chosen_plan, s.chosen_at,
        (SELECT COUNT(*) FROM rounds r WHERE r.session_id = s.id),
        (SELECT COUNT(*) FROM preferences p WHERE p.session_id = s.id AND p.active = 1)
    FROM sessions s";

fn info_row(r: &rusqlite::Row) -> rusqlite::Result<SessionInfo> {
    let chosen = match (r.get::<_, Option<i64>>(4)?, r.get::<_, Option<i64>>(5)?) {
        (Some(round), Some(plan)) => Some(Choice {
            round: round as usize,
            plan: plan as usize,
            at: r.get::<_, Option<i64>>(6)?.unwrap_or(0),
        }),
        _ => None,
    };
    Ok(SessionInfo {
        id: SessionId(r.get(0)?),
        name: r.get(1)?,
        created_at: r.get(2)?,
        updated_at: r.get(3)?,
        chosen,
        rounds: r.get::<_, i64>(7)? as usize,
        active_preferences: r.get::<_, i64>(8)? as usize,
    })
}
