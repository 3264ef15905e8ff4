//! `prefsched`: shape a human–robot team's schedule with the person's preferences.
//!
//! Exit codes: 0 success; 1 failure (no schedule found, solver unavailable, I/O);
//! 2 bad input (invalid instance, bad arguments).

mod diverse_cmd;
mod output;

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use prefsched_cp::{backend_for, BackendChoice, SolveParams, StopToken};
use prefsched_model::{load_problem, lower_bound, Problem};
use prefsched_plan::{solve_makespan, MakespanOptions};
use prefsched_render::{text_gantt, ColorKey, TextOptions};

/// An error in what the user gave us (exit code 2).
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

pub(crate) fn bad(msg: impl Into<String>) -> anyhow::Error {
    BadInput(msg.into()).into()
}

#[derive(Parser)]
#[command(name = "prefsched", version, about = "Human-robot task scheduling shaped by the person's preferences", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
pub(crate) struct SolverArgs {
    /// Solver: cpsat (OR-Tools CP-SAT), pumpkin (pure Rust), or auto (CP-SAT when its library loads).
    #[arg(long, default_value = "auto", value_parser = parse_backend)]
    pub(crate) backend: BackendChoice,
    /// Time limit in seconds (Ctrl-C also stops and keeps the best schedule so far).
    #[arg(long, value_name = "S", value_parser = parse_seconds)]
    pub(crate) time_limit: Option<f64>,
    /// Parallel workers (CP-SAT only; Pumpkin is single-threaded).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    pub(crate) workers: u16,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
}

#[derive(Subcommand)]
enum Command {
    /// Find a schedule of minimum makespan, print it as a Gantt chart, optionally write JSON/SVG.
    Solve {
        /// Instance JSON file (format: shared/bench/README.md).
        instance: PathBuf,
        #[command(flatten)]
        solver: SolverArgs,
        /// Write the schedule as JSON here.
        #[arg(long, value_name = "OUT")]
        json: Option<PathBuf>,
        /// Write an SVG Gantt chart here.
        #[arg(long, value_name = "OUT")]
        svg: Option<PathBuf>,
        /// Colour tasks by this feature (default: the first feature).
        #[arg(long, value_name = "FEATURE")]
        color_by: Option<String>,
        /// Never use colours in the terminal chart.
        #[arg(long)]
        no_color: bool,
    },
    /// Algorithm 1: the optimal makespan, then k rounds of diverse plans within ⌊α·t_opt⌋.
    Diverse(diverse_cmd::DiverseArgs),
    /// Only check an instance file; print every problem found.
    Validate {
        /// Instance JSON file.
        instance: PathBuf,
    },
}

fn parse_backend(s: &str) -> Result<BackendChoice, String> {
    s.parse()
}

pub(crate) fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{s:?} is not a positive number of seconds")),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            let bad_input = e.downcast_ref::<BadInput>().is_some();
            eprintln!("error: {e:#}");
            if bad_input {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Validate { instance } => {
            let p = load(&instance)?;
            println!("{}: valid", instance.display());
            println!("{}", describe(&p));
            Ok(ExitCode::SUCCESS)
        }
        Command::Solve {
            instance,
            solver,
            json,
            svg,
            color_by,
            no_color,
        } => solve(&instance, &solver, json, svg, color_by, no_color),
        Command::Diverse(args) => diverse_cmd::run(&args),
    }
}

/// Load an instance; every load error (unreadable file, malformed JSON, invalid content) is bad
/// input.
pub(crate) fn load(path: &std::path::Path) -> Result<Problem> {
    load_problem(path).map_err(|e| bad(e.to_string()))
}

pub(crate) fn describe(p: &Problem) -> String {
    let lb = lower_bound(p);
    format!(
        "{}: {} tasks, {} agents, {} precedence pairs ({} after transitive reduction), makespan lower bound {} (critical path {}, largest agent load {})",
        p.name,
        p.tasks.len(),
        p.agents.len(),
        p.precedence_count_full,
        p.precedences.len(),
        lb.value(),
        lb.critical_path,
        lb.agent_load
    )
}

/// Pick the colour feature: the one asked for (must exist) or the first one.
fn color_feature(p: &Problem, asked: Option<String>) -> Result<Option<String>> {
    let names = p.feature_names();
    match asked {
        Some(f) if names.contains(&f) => Ok(Some(f)),
        Some(f) => Err(bad(format!(
            "--color-by: the instance has no feature {f:?}; its features are: {}",
            if names.is_empty() {
                "(none)".into()
            } else {
                names.join(", ")
            }
        ))),
        None => Ok(names.into_iter().next()),
    }
}

/// Stop token set by Ctrl-C (the first press stops the search; a second one exits).
pub(crate) fn ctrl_c_token() -> StopToken {
    let token = StopToken::new();
    let t = token.clone();
    let _ = ctrlc::set_handler(move || {
        if t.is_stopped() {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: stopping the search, keeping the best schedule so far");
        t.stop();
    });
    token
}

fn solve(
    instance: &std::path::Path,
    solver: &SolverArgs,
    json: Option<PathBuf>,
    svg: Option<PathBuf>,
    color_by: Option<String>,
    no_color: bool,
) -> Result<ExitCode> {
    let p = load(instance)?;
    let feature = color_feature(&p, color_by)?;
    let (backend, note) = backend_for(solver.backend)?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    if solver.workers > 1 && !backend.capabilities().parallel {
        eprintln!(
            "note: the {} backend is single-threaded; --workers {} is ignored",
            backend.name(),
            solver.workers
        );
    }
    let stop = ctrl_c_token();
    let params = SolveParams {
        time_limit: solver.time_limit.map(Duration::from_secs_f64),
        workers: solver.workers as usize,
        seed: solver.seed,
        stop: Some(stop.clone()),
        ..SolveParams::default()
    };
    let spinner = output::spinner(&format!("solving {} with {}", p.name, backend.name()));
    let out = solve_makespan(
        &p,
        backend.as_ref(),
        &MakespanOptions {
            params,
            makespan_bound: None,
        },
    );
    spinner.finish_and_clear();
    let out = out.context("solving")?;
    println!("{}", describe(&p));
    println!(
        "backend {}  status {}{}  makespan {}  lower bound {}  best bound {}  time {:.3} s",
        out.backend,
        out.status,
        if out.raw.stopped {
            " (interrupted)"
        } else {
            ""
        },
        out.schedule
            .as_ref()
            .map_or("-".into(), |s| s.makespan.to_string()),
        out.lower_bound.value(),
        out.best_bound.map_or("-".into(), |b| b.to_string()),
        out.seconds
    );
    let Some(schedule) = &out.schedule else {
        eprintln!(
            "error: no schedule found ({}){}",
            out.status,
            if json.is_some() || svg.is_some() {
                "; nothing written"
            } else {
                ""
            }
        );
        return Ok(ExitCode::from(1));
    };
    let key = ColorKey::new(&p, feature.as_deref());
    let color =
        !no_color && std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let width = output::terminal_width()
        .saturating_sub(p.agents.iter().map(|a| a.id.len()).max().unwrap_or(5) + 2);
    print!(
        "{}",
        text_gantt(
            &p,
            schedule,
            &key,
            &TextOptions {
                width: width.clamp(40, 160),
                color
            }
        )
    );
    if let Some(path) = &json {
        let doc = output::schedule_json(&p, schedule, &out);
        output::write_atomic(path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &svg {
        let title = format!(
            "{} — makespan {} ({}, {})",
            p.name, schedule.makespan, out.backend, out.status
        );
        output::write_atomic(
            path,
            prefsched_render::svg_gantt(&p, schedule, &key, &title).as_bytes(),
        )?;
        eprintln!("wrote {}", path.display());
    }
    let _ = stop;
    Ok(ExitCode::SUCCESS)
}
