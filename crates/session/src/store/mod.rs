//! The SQLite store: every SQL statement of the crate, a module per table (its row struct, its
//! reads, its writes), the schema and the connections. Nothing outside this module touches
//! rusqlite: a change is a closure over a [`Tx`] (one write transaction on one session), and a
//! load reads a session's rows ([`StoredRows`]) that `session` turns into a `Session`.
//!
//! **Concurrency.** A file store keeps a few idle connections (WAL journal, so readers never
//! wait for a writer, and a busy time-out for writers); every operation borrows one for a
//! single transaction and gives it back. Writes start `BEGIN IMMEDIATE`, so two writers queue
//! instead of failing on a lock upgrade. No connection and no lock is held while a round
//! solves: a round is computed first and stored in one transaction at the end.

mod events;
mod preferences;
mod rounds;
mod schema;
mod sessions;
mod utterances;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

use rusqlite::{Connection, Transaction, TransactionBehavior};

pub(crate) use events::EventRow;
pub(crate) use preferences::PreferenceRow;
pub(crate) use rounds::RoundRow;
pub use schema::SCHEMA_VERSION;
pub(crate) use sessions::SessionRow;
pub use sessions::{Choice, SessionInfo};
pub(crate) use utterances::UtteranceRow;

use crate::{SessionError, SessionId};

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

/// One write transaction on one session: the statements of every table module are methods of
/// it (`insert_utterance`, `remove_preference`, `insert_round`, `event`, …).
pub(crate) struct Tx<'a> {
    tx: &'a Transaction<'a>,
    id: SessionId,
}

impl Tx<'_> {
    /// The session written.
    pub(crate) fn id(&self) -> SessionId {
        self.id
    }
}

/// The next free `idx` of a session's rows in `table`.
fn next_idx(conn: &Connection, table: &str, id: SessionId) -> Result<usize, SessionError> {
    let n: i64 = conn.query_row(
        &format!("SELECT COALESCE(MAX(idx) + 1, 0) FROM {table} WHERE session_id = ?1"),
        [id.0],
        |r| r.get(0),
    )?;
    Ok(n as usize)
}

/// Everything stored of one session, as read in one transaction (a consistent snapshot).
pub(crate) struct StoredRows {
    pub(crate) session: SessionRow,
    pub(crate) utterances: Vec<UtteranceRow>,
    pub(crate) preferences: Vec<PreferenceRow>,
    pub(crate) rounds: Vec<RoundRow>,
    pub(crate) events: Vec<EventRow>,
}

impl Store {
    /// Open (or create) the database file at `path`, applying missing migrations. A file that
    /// is not a prefsched database, a damaged one or one of a newer schema is an error.
    pub fn open(path: &Path) -> Result<Store, SessionError> {
        let mut conn = Connection::open(path)?;
        schema::configure(&conn)?;
        // Check that the file is ours (and bring its schema up to date) before changing its
        // journal mode.
        schema::migrate(&mut conn)?;
        schema::use_wal(&conn)?;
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
        schema::configure(&conn)?;
        schema::migrate(&mut conn)?;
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
    fn with<T>(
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
                        schema::configure(&c)?;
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
        f: impl FnOnce(&Tx) -> Result<T, SessionError>,
    ) -> Result<(T, i64), SessionError> {
        self.with(|conn| {
            let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
            let version = sessions::version(&tx, id)?;
            let out = f(&Tx { tx: &tx, id })?;
            sessions::bump(&tx, id, version + 1)?;
            tx.commit()?;
            Ok((out, version + 1))
        })
    }

    /// The schema version of the database (`PRAGMA user_version`).
    pub fn schema_version(&self) -> Result<i64, SessionError> {
        self.with(|c| Ok(c.query_row("PRAGMA user_version", [], |r| r.get(0))?))
    }

    /// Insert a new session row with its `created` event; returns its id.
    pub(crate) fn insert_session(
        &self,
        name: &str,
        instance: &str,
        task_ids: &str,
        settings: &str,
        created: &serde_json::Value,
    ) -> Result<SessionId, SessionError> {
        self.with(|conn| {
            let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
            let id = sessions::insert(&tx, name, instance, task_ids, settings)?;
            events::insert(&tx, id, "created", created)?;
            tx.commit()?;
            Ok(id)
        })
    }

    /// Every row of session `id`, read in one transaction.
    pub(crate) fn read(&self, id: SessionId) -> Result<StoredRows, SessionError> {
        self.with(|conn| {
            let tx = conn.transaction()?;
            Ok(StoredRows {
                session: sessions::read(&tx, id)?,
                utterances: utterances::read(&tx, id)?,
                preferences: preferences::read(&tx, id)?,
                rounds: rounds::read(&tx, id)?,
                events: events::read(&tx, id)?,
            })
        })
    }

    /// The history of session `id` alone.
    pub(crate) fn read_events(&self, id: SessionId) -> Result<Vec<EventRow>, SessionError> {
        self.with(|conn| events::read(conn, id))
    }

    /// Every session, newest first.
    pub fn list(&self) -> Result<Vec<SessionInfo>, SessionError> {
        self.with(|conn| sessions::list(conn))
    }

    /// One session's summary, without loading it (cheap enough to poll).
    pub fn info(&self, id: SessionId) -> Result<SessionInfo, SessionError> {
        self.with(|conn| sessions::info(conn, id))
    }

    /// Delete a session and everything in it.
    pub fn delete(&self, id: SessionId) -> Result<(), SessionError> {
        self.with(|conn| {
            if sessions::delete(conn, id)? {
                Ok(())
            } else {
                Err(SessionError::UnknownSession(id))
            }
        })
    }
}
