//! `prefsched import jsp|taillard FILE`: a job-shop file (OR-Library / JSPLIB, or Taillard's
//! format) as instance JSON — agents = machines, one sequential HTN node per job, feature
//! `job` — checked like any instance before it is written.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use prefsched_model::{parse_jobshop, parse_problem, JobShopFormat};

use crate::{bad, describe, output};

/// What `import` reads.
#[derive(clap::Subcommand)]
pub(crate) enum ImportKind {
    /// A job-shop file: OR-Library / JSPLIB (`J M`, then per job `machine duration` pairs,
    /// machines from 0) or, when it has a `Times` line, Taillard's format.
    Jsp(ImportArgs),
    /// A job-shop file in Taillard's format (`Times` and `Machines` blocks, machines from 1).
    Taillard(ImportArgs),
}

/// Arguments of `prefsched import jsp|taillard`.
#[derive(clap::Args)]
pub(crate) struct ImportArgs {
    /// The job-shop file.
    file: PathBuf,
    /// Its format: auto (default for `jsp`), orlib or taillard.
    #[arg(long, value_parser = parse_format)]
    format: Option<JobShopFormat>,
    /// The instance's name (default: the file's stem).
    #[arg(long)]
    name: Option<String>,
    /// Write the instance JSON here (default: standard output).
    #[arg(long, value_name = "OUT")]
    out: Option<PathBuf>,
}

fn parse_format(s: &str) -> Result<JobShopFormat, String> {
    s.parse()
}

pub(crate) fn run(kind: &ImportKind) -> Result<ExitCode> {
    let (args, default) = match kind {
        ImportKind::Jsp(a) => (a, JobShopFormat::Auto),
        ImportKind::Taillard(a) => (a, JobShopFormat::Taillard),
    };
    if let Some(path) = &args.out {
        output::check_writable(path, "--out")?;
    }
    if args.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        return Err(bad(
            "--name must not be empty (leave it out to name the instance \
                        after the file)"
                .to_string(),
        ));
    }
    let label = args.file.display().to_string();
    let text = std::fs::read_to_string(&args.file)
        .map_err(|e| bad(format!("could not read {label}: {e}")))?;
    let shop = parse_jobshop(&text, &label, args.format.unwrap_or(default))
        .map_err(|e| bad(e.to_string()))?;
    let name = args.name.clone().unwrap_or_else(|| {
        args.file
            .file_stem()
            .map_or("jobshop".into(), |s| s.to_string_lossy().into_owned())
    });
    let doc = shop.to_instance_json(&name);
    let text = serde_json::to_string_pretty(&doc)?;
    // What is written must read back as a valid instance.
    let problem = parse_problem(&text, &label).map_err(|e| bad(e.to_string()))?;
    match &args.out {
        Some(path) => {
            output::write_atomic(path, text.as_bytes())?;
            eprintln!("wrote {}: {}", path.display(), describe(&problem));
        }
        None => outln!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
