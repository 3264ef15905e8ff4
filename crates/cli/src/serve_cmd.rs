//! `prefsched serve`: the web UI on 127.0.0.1, sessions kept in a SQLite file.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use prefsched_cp::BackendChoice;
use prefsched_plan::Limit;
use prefsched_web::{Server, WebConfig};

use crate::{bad, parse_backend, parse_seconds};

/// Arguments of `prefsched serve`.
#[derive(clap::Args)]
pub(crate) struct ServeArgs {
    /// Port on 127.0.0.1 (0: any free port; the address is printed).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Session database (SQLite; created when missing).
    #[arg(long, value_name = "FILE", default_value = "prefsched-sessions.db")]
    db: PathBuf,
    /// Rounds solving at once (default: one per core); further rounds wait for a free worker.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    workers: Option<u16>,
    /// Solver backend of new sessions: auto (CP-SAT when its library loads, else Pumpkin),
    /// cpsat, pumpkin or portfolio.
    #[arg(long, default_value = "auto", value_parser = parse_backend)]
    backend: BackendChoice,
    /// Diverse rounds (Algorithm 1's k) per elicitation round of new sessions.
    #[arg(long)]
    k: Option<usize>,
    /// Deterministic time per diverse round of new sessions (the seed solve gets 5×).
    #[arg(long, allow_negative_numbers = true, value_name = "D", value_parser = parse_seconds)]
    round_dtime: Option<f64>,
    /// Plans shown per round of new sessions.
    #[arg(long)]
    shown: Option<usize>,
}

pub(crate) fn run(args: &ServeArgs) -> Result<ExitCode> {
    if args.db.is_dir() {
        return Err(bad(format!(
            "--db {}: is a folder; give the path of a session database file",
            args.db.display()
        )));
    }
    let mut config = WebConfig::new(args.db.clone(), args.port);
    if let Some(w) = args.workers {
        config.workers = usize::from(w);
    }
    config.settings.backend = args.backend;
    if let Some(k) = args.k {
        config.settings.k = k;
    }
    if let Some(d) = args.round_dtime {
        config.settings.round_limit = Limit::Deterministic(d);
        config.settings.seed_limit = Limit::Deterministic(5.0 * d);
    }
    if let Some(n) = args.shown {
        if n == 0 {
            return Err(bad("--shown must be at least 1"));
        }
        config.settings.shown = n;
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    runtime.block_on(async {
        let server = Server::bind(config).await?;
        outln!(
            "prefsched: serving http://{} (sessions in {})",
            server.addr(),
            args.db.display()
        );
        let _ = std::io::stdout().flush();
        server.run().await
    })?;
    Ok(ExitCode::SUCCESS)
}
