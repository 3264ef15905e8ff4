//! The prefsched web UI: elicitation sessions in the browser.
//!
//! Server-side rendered HTML with inline SVG charts (drawn by `prefsched-render`), forms for
//! every action and one small script for round progress; no external resources, so it works
//! offline. Sessions live in a [`prefsched_session::Store`] (SQLite), so killing the server
//! loses nothing that was answered: on restart every session is there and its next round
//! continues from the stored ones.
//!
//! ```no_run
//! # async fn run() -> Result<(), prefsched_web::WebError> {
//! let config = prefsched_web::WebConfig::new("sessions.db".into(), 8080);
//! let server = prefsched_web::Server::bind(config).await?;
//! println!("listening on http://{}", server.addr());
//! server.run().await
//! # }
//! ```
//!
//! Solves run on a bounded pool of blocking workers ([`WebConfig::workers`]), never on the
//! request threads: starting a round registers it and returns at once, the page polls its
//! progress (`/sessions/{id}/status`) and can cancel it (a `StopToken`; the plans found so
//! far are kept). See `routes` for the pages and forms.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod charts;
mod html;
mod jobs;
mod pages;
mod routes;

use std::net::{Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;

use prefsched_prefs::LlmConfig;
use prefsched_session::{Settings, Store};

pub use jobs::RoundProgress;

/// How the server runs.
#[derive(Clone, Debug)]
pub struct WebConfig {
    /// The SQLite session database (created when missing).
    pub db: PathBuf,
    /// Port on 127.0.0.1 (0: any free port; [`Server::addr`] tells which).
    pub port: u16,
    /// Solves running at once; further rounds wait for a free worker.
    pub workers: usize,
    /// Settings of new sessions (rounds, limits, backend, shown plans).
    pub settings: Settings,
    /// The language model behind the preference box's "language model" choice, or why there
    /// is none (shown when someone chooses it).
    pub llm: Result<LlmConfig, String>,
}

impl WebConfig {
    /// The defaults: one solve per core, the default session settings, the language model
    /// configured in the environment (`PREFSCHED_LLM_*`, see `prefsched_prefs::LlmConfig`).
    pub fn new(db: PathBuf, port: u16) -> WebConfig {
        WebConfig {
            db,
            port,
            workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
            settings: Settings::default(),
            llm: LlmConfig::from_env().map_err(|e| e.to_string()),
        }
    }
}

/// Why the server could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    /// The session database could not be opened.
    #[error("session database {}", path.display())]
    Store {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: prefsched_session::SessionError,
    },
    /// The port could not be bound, or serving failed.
    #[error("serving on {addr}")]
    Io {
        /// The address.
        addr: SocketAddr,
        /// What went wrong.
        #[source]
        source: std::io::Error,
    },
}

/// What every request handler shares.
#[derive(Clone)]
pub(crate) struct AppState {
    pub(crate) store: Store,
    pub(crate) jobs: jobs::Jobs,
    pub(crate) config: Arc<WebConfig>,
}

/// A bound, not yet running server.
pub struct Server {
    listener: tokio::net::TcpListener,
    state: AppState,
    addr: SocketAddr,
}

impl std::fmt::Debug for Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Server")
            .field("addr", &self.addr)
            .field("store", &self.state.store)
            .finish_non_exhaustive()
    }
}

impl Server {
    /// Open the database and bind 127.0.0.1:`config.port`.
    pub async fn bind(config: WebConfig) -> Result<Server, WebError> {
        let db = config.db.clone();
        let store = tokio::task::spawn_blocking(move || Store::open(&db))
            .await
            .map_err(|e| WebError::Io {
                addr: SocketAddr::from((Ipv4Addr::LOCALHOST, config.port)),
                source: std::io::Error::other(e),
            })?
            .map_err(|source| WebError::Store {
                path: config.db.clone(),
                source,
            })?;
        let want = SocketAddr::from((Ipv4Addr::LOCALHOST, config.port));
        let listener = tokio::net::TcpListener::bind(want)
            .await
            .map_err(|source| WebError::Io { addr: want, source })?;
        let addr = listener
            .local_addr()
            .map_err(|source| WebError::Io { addr: want, source })?;
        let state = AppState {
            store,
            jobs: jobs::Jobs::new(config.workers),
            config: Arc::new(config),
        };
        Ok(Server {
            listener,
            state,
            addr,
        })
    }

    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Serve until the process ends.
    pub async fn run(self) -> Result<(), WebError> {
        let addr = self.addr;
        axum::serve(self.listener, routes::router(self.state))
            .await
            .map_err(|source| WebError::Io { addr, source })
    }
}
