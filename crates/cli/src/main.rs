//! `prefsched`: shape a human–robot team's schedule with the person's preferences.
//!
//! Exit codes: 0 success; 1 failure (no schedule found, solver unavailable, I/O);
//! 2 bad input (invalid instance, bad arguments).
#![forbid(unsafe_code)]

/// `println!` for the program's standard output, but a closed output (`prefsched select … |
/// head -1`) is not a panic: what is left to print is dropped and the command goes on (its
/// files are still written). See [`output::print_out`].
macro_rules! outln {
    () => {
        $crate::output::print_out(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::print_out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` with the same care as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::print_out(format_args!($($arg)*))
    };
}

mod demo_cmd;
mod diverse_cmd;
mod import_cmd;
mod output;
mod prefs_cmd;
mod select_cmd;
mod serve_cmd;
mod session_cmd;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use prefsched_cp::{backend_for, BackendChoice, CpError, SolveParams, StopToken};
use prefsched_model::{load_problem, lower_bound, words::count, Problem};
use prefsched_plan::{Baseline, PlanError};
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
    /// Solver: auto (for `solve` the portfolio, CP-SAT and Pumpkin racing on the workers;
    /// elsewhere CP-SAT when its library loads, else Pumpkin), cpsat (OR-Tools CP-SAT), pumpkin
    /// (pure Rust) or portfolio.
    #[arg(long, default_value = "auto", value_parser = parse_backend)]
    pub(crate) backend: BackendChoice,
    /// Time limit in seconds (Ctrl-C also stops and keeps the best schedule so far).
    #[arg(long, allow_negative_numbers = true, value_name = "S", value_parser = parse_seconds)]
    pub(crate) time_limit: Option<f64>,
    /// Parallel workers (CP-SAT only; Pumpkin is single-threaded). Default 1, except `solve`:
    /// every core (the portfolio of `--backend auto` races CP-SAT and Pumpkin on them).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub(crate) workers: Option<u16>,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
}

impl SolverArgs {
    /// Workers asked for, else 1.
    pub(crate) fn workers(&self) -> usize {
        self.workers.map_or(1, usize::from)
    }

    /// The backend parameters these arguments ask for (limits, workers, seed, a stop token).
    pub(crate) fn params(&self, stop: Option<StopToken>) -> SolveParams {
        SolveParams {
            time_limit: self.time_limit.map(Duration::from_secs_f64),
            workers: self.workers(),
            seed: self.seed,
            stop,
            ..SolveParams::default()
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Find a schedule of minimum makespan, print it as a Gantt chart, optionally write JSON/SVG.
    Solve {
        /// Instance JSON file (format: docs/formats.md).
        instance: PathBuf,
        #[command(flatten)]
        solver: SolverArgs,
        /// Write the schedule as JSON here.
        #[arg(long, value_name = "OUT")]
        json: Option<PathBuf>,
        /// Write an SVG Gantt chart here.
        #[arg(long, value_name = "OUT")]
        svg: Option<PathBuf>,
        /// Colour tasks by this feature (default: the first feature in name order).
        #[arg(long, value_name = "FEATURE")]
        color_by: Option<String>,
        /// Never use colours in the terminal chart.
        #[arg(long)]
        no_color: bool,
        #[command(flatten)]
        prefs: prefs_cmd::PrefArgs,
        /// With preferences: keep the makespan within ⌊α·t_opt⌋.
        #[arg(long, allow_negative_numbers = true, default_value_t = 1.2)]
        alpha: f64,
    },
    /// Algorithm 1: the optimal makespan, then k rounds of diverse plans within ⌊α·t_opt⌋.
    Diverse(diverse_cmd::DiverseArgs),
    /// Choose a few plans to show out of many: graph2vec + clustering, or a baseline.
    Select(select_cmd::SelectArgs),
    /// The web UI on 127.0.0.1: sessions in the browser, kept in a SQLite file.
    Serve(serve_cmd::ServeArgs),
    /// The elicitation loop in the terminal: see schedules, say what you want, pick one.
    Session(session_cmd::SessionArgs),
    /// The paper's case-study story end to end, without input; writes an HTML report.
    Demo(demo_cmd::DemoArgs),
    /// What each preference costs in a given schedule (and whether the schedule is valid).
    Explain {
        /// Instance JSON file.
        instance: PathBuf,
        /// A schedule JSON file (as written by `solve --json`).
        schedule: PathBuf,
        #[command(flatten)]
        prefs: prefs_cmd::PrefArgs,
        /// The run's makespan bound ⌊α·t_opt⌋ (the horizon of "as late as possible"), e.g. the
        /// `bound` of a `diverse --json` file. Default: the schedule file's `bound`, else
        /// solved (optimal makespan, then ⌊α·t_opt⌋).
        #[arg(long, allow_negative_numbers = true, value_name = "T")]
        bound: Option<i64>,
        /// When the bound is solved: keep the makespan within ⌊α·t_opt⌋.
        #[arg(long, allow_negative_numbers = true, default_value_t = 1.2)]
        alpha: f64,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Turn a job-shop benchmark file (JSPLIB / OR-Library, Taillard) into instance JSON.
    #[command(subcommand)]
    Import(import_cmd::ImportKind),
    /// Only check an instance file; print every problem found.
    Validate {
        /// Instance JSON file.
        instance: PathBuf,
    },
}

pub(crate) fn parse_backend(s: &str) -> Result<BackendChoice, String> {
    s.parse()
}

pub(crate) fn parse_seconds(s: &str) -> Result<f64, String> {
    // At most a day: the one rule for limits (`check_seconds`), also the sessions' and Python's.
    let x: f64 = s
        .parse()
        .map_err(|_| format!("{s:?} is not a number of seconds"))?;
    prefsched_plan::check_seconds(x)
        .map(|_| x)
        .map_err(|e| format!("{s:?}: {e}"))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        // The reader of our output went away (`prefsched session … | head`): done.
        Err(e) if output::is_broken_pipe(&e) => ExitCode::SUCCESS,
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
            outln!("{}: valid", instance.display());
            outln!("{}", describe(&p));
            Ok(ExitCode::SUCCESS)
        }
        Command::Solve {
            instance,
            solver,
            json,
            svg,
            color_by,
            no_color,
            prefs,
            alpha,
        } => solve(
            &instance,
            &solver,
            Outputs {
                json,
                svg,
                color_by,
                no_color,
            },
            &prefs,
            alpha,
        ),
        Command::Diverse(args) => diverse_cmd::run(&args),
        Command::Select(args) => select_cmd::run(&args),
        Command::Serve(args) => serve_cmd::run(&args),
        Command::Session(args) => session_cmd::run(&args),
        Command::Demo(args) => demo_cmd::run(&args),
        Command::Import(kind) => import_cmd::run(&kind),
        Command::Explain {
            instance,
            schedule,
            prefs,
            bound,
            alpha,
            solver,
        } => explain(&instance, &schedule, &prefs, bound, alpha, &solver),
    }
}

/// Load an instance; every load error (unreadable file, malformed JSON, invalid content) is bad
/// input.
pub(crate) fn load(path: &Path) -> Result<Problem> {
    load_problem(path).map_err(|e| bad(e.to_string()))
}

pub(crate) fn describe(p: &Problem) -> String {
    let lb = lower_bound(p);
    format!(
        "{}: {}, {}, {} ({} after transitive reduction), makespan lower bound {} (critical path {}, largest agent load {})",
        p.name,
        count(p.tasks.len(), "task"),
        count(p.agents.len(), "agent"),
        count(p.precedence_count_full, "precedence pair"),
        p.precedences.len(),
        lb.value(),
        lb.critical_path,
        lb.agent_load
    )
}

/// Pick the colour feature: the one asked for (must exist) or the first one.
pub(crate) fn color_feature(p: &Problem, asked: Option<String>) -> Result<Option<String>> {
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

/// Where and how `solve` writes its schedule.
struct Outputs {
    json: Option<PathBuf>,
    svg: Option<PathBuf>,
    color_by: Option<String>,
    no_color: bool,
}

fn solve(
    instance: &Path,
    solver: &SolverArgs,
    outputs: Outputs,
    prefs: &prefs_cmd::PrefArgs,
    alpha: f64,
) -> Result<ExitCode> {
    let Outputs {
        json,
        svg,
        color_by,
        no_color,
    } = outputs;
    let p = load(instance)?;
    let feature = color_feature(&p, color_by)?;
    check_alpha(alpha)?;
    for (path, flag) in [(&json, "--json"), (&svg, "--svg")] {
        if let Some(path) = path {
            output::check_writable(path, flag)?;
        }
    }
    let gathered = prefs_cmd::gather(&p, prefs)?;
    for line in gathered.understood(&p) {
        eprintln!("{line}");
    }
    let preferences = gathered.preferences;
    // One optimisation: `auto` is the portfolio, on every core unless told otherwise.
    let (backend, note) = prefsched_cp::solve_backend_for(solver.backend)?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    let workers = solver
        .workers
        .map_or_else(prefsched_cp::all_cores, usize::from);
    if solver.workers.is_some() && workers > 1 && !backend.capabilities().parallel {
        eprintln!(
            "note: the {} backend is single-threaded; --workers {workers} is ignored",
            backend.name(),
        );
    }
    let stop = ctrl_c_token();
    let params = SolveParams {
        workers,
        ..solver.params(Some(stop.clone()))
    };
    // The makespan, then (with preferences) the best plan for them within ⌊α·t_opt⌋ of it,
    // hinted with the makespan plan: the preferences are compiled and, scale-free, probed
    // against that bound inside (plan's one rule).
    let spinner = output::spinner(&format!("solving {} with {}", p.name, backend.name()));
    let solved = prefsched_plan::solve_then_preferred(
        &p,
        backend.as_ref(),
        &prefsched_prefs::Uncompiled::new(&preferences).weighted(prefs.weighting),
        alpha,
        &params,
    );
    spinner.finish_and_clear();
    let (out, preferred_outcome) = planned(solved, "solving")?;
    outln!("{}", describe(&p));
    outln!(
        "backend {}  status {}{}  makespan {}  lower bound {}  best bound {}  time {:.3} s",
        if out.backend == out.raw.solver || out.raw.solver.is_empty() {
            out.backend.to_string()
        } else {
            format!("{} ({})", out.backend, out.raw.solver)
        },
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
    let mut extra = serde_json::Map::new();
    let preferred;
    let schedule = match preferred_outcome {
        Some(r) => {
            outln!(
                "with preferences: status {}  makespan {}  (bound {} = ⌊{alpha}·{}⌋)  time {:.3} s",
                r.status,
                r.schedule
                    .as_ref()
                    .map_or("-".into(), |s| s.makespan.to_string()),
                r.bound.bound,
                r.bound.t_opt,
                r.seconds
            );
            let Some(starts) = r.starts.clone() else {
                let spinner = output::spinner("looking for the conflicting preferences");
                let why = prefsched_prefs::conflict::why_no_plan(
                    &p,
                    backend.as_ref(),
                    &preferences,
                    &r,
                    &params,
                );
                spinner.finish_and_clear();
                // Numbers too large for the solver come from the input: exit 2, like bad
                // input; no plan within the bound is an answer: exit 1.
                if r.status == prefsched_cp::Status::ModelInvalid {
                    return Err(bad(why));
                }
                eprintln!("error: {why}");
                return Ok(ExitCode::from(1));
            };
            let echoes = prefs_cmd::echo_lines(&p, &preferences);
            outln!("satisfaction ({}):", prefsched_prefs::report::PERCENT_MEANS);
            for line in prefs_cmd::satisfaction_lines(&p, &echoes, &r.terms, &starts, prefs.details)
            {
                outln!("  {line}");
            }
            let names = prefsched_prefs::whatif::names(&preferences, &echoes);
            if let Some(t) = prefsched_prefs::whatif::tension(&r.terms, &starts, &names) {
                outln!("  {t}");
            }
            extra.insert(
                "penalties".into(),
                prefs_cmd::penalties_json(&r.terms, &starts),
            );
            extra.insert(
                "preferences".into(),
                prefs_cmd::preferences_json(&echoes, &r.terms, &starts),
            );
            extra.insert(
                "weighting".into(),
                serde_json::json!(prefs.weighting.as_str()),
            );
            extra.insert("t_opt".into(), serde_json::json!(r.bound.t_opt));
            extra.insert("bound".into(), serde_json::json!(r.bound.bound));
            // The schedule is the preference solve's: so are its status, solver and time.
            // Its objective is not the makespan, so the makespan's best bound is the first
            // solve's, which `makespan_solve` reports with the rest of that solve.
            extra.insert("status".into(), serde_json::json!(r.status.as_str()));
            extra.insert("solver".into(), serde_json::json!(r.solver));
            extra.insert("seconds".into(), serde_json::json!(r.seconds));
            extra.insert("best_bound".into(), serde_json::Value::Null);
            extra.insert(
                "makespan_solve".into(),
                serde_json::json!({
                    "status": out.status.as_str(),
                    "solver": out.raw.solver,
                    "makespan": out.schedule.as_ref().map(|s| s.makespan),
                    "best_bound": out.best_bound,
                    "seconds": out.seconds,
                }),
            );
            preferred = r.schedule;
            preferred.as_ref()
        }
        None => out.schedule.as_ref(),
    };
    let Some(schedule) = schedule else {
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
    out!(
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
    // Both files or neither.
    let mut files: Vec<(&Path, Vec<u8>)> = Vec::new();
    if let Some(path) = &json {
        let mut doc = out.document(&p, schedule);
        if let serde_json::Value::Object(m) = &mut doc {
            m.extend(extra);
        }
        files.push((path, serde_json::to_string_pretty(&doc)?.into_bytes()));
    }
    if let Some(path) = &svg {
        let title = format!(
            "{} — makespan {} ({}, {})",
            p.name, schedule.makespan, out.backend, out.status
        );
        files.push((
            path,
            prefsched_render::svg_gantt(&p, schedule, &key, &title).into_bytes(),
        ));
    }
    let refs: Vec<(&Path, &[u8])> = files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    output::write_all_atomic(&refs)?;
    for (path, _) in &files {
        eprintln!("wrote {}", path.display());
    }
    let _ = stop;
    Ok(ExitCode::SUCCESS)
}

/// `prefsched explain`: the checker's verdict and each preference's penalty on a schedule,
/// with the preferences compiled for the run's bound (so the penalties are those `solve`,
/// `diverse` and a session report for the same plan).
fn explain(
    instance: &Path,
    schedule_path: &Path,
    prefs: &prefs_cmd::PrefArgs,
    bound: Option<i64>,
    alpha: f64,
    solver: &SolverArgs,
) -> Result<ExitCode> {
    let p = load(instance)?;
    let doc = prefs_cmd::read_json(schedule_path)?;
    let written_bound = doc.get("bound").and_then(serde_json::Value::as_i64);
    let written_scales = doc.get("preferences").cloned();
    let written_instance = doc
        .get("instance")
        .and_then(serde_json::Value::as_str)
        .map(str::to_string);
    let schedule = prefsched_model::parse_schedule(doc)
        .map_err(|e| bad(format!("{}: not a schedule: {e}", schedule_path.display())))?;
    let violations = prefsched_model::check(&p, &schedule, None);
    if !violations.is_empty() {
        // A schedule of another instance: say that first, not one line per foreign task.
        let other = written_instance
            .filter(|name| *name != p.name)
            .map(|name| format!(" (it is a schedule of instance \"{name}\")"))
            .unwrap_or_default();
        const SHOWN: usize = 10;
        let mut list: Vec<String> = violations
            .iter()
            .take(SHOWN)
            .map(|v| format!("  {v}"))
            .collect();
        if violations.len() > SHOWN {
            list.push(format!("  … and {} more", violations.len() - SHOWN));
        }
        return Err(bad(format!(
            "{} is not a valid schedule of {}{other}:\n{}",
            schedule_path.display(),
            p.name,
            list.join("\n")
        )));
    }
    let starts = schedule.starts(&p).ok_or_else(|| {
        bad(format!(
            "{} does not list every task once",
            schedule_path.display()
        ))
    })?;
    let preferences = prefs_cmd::gather(&p, prefs)?.preferences;
    outln!(
        "{}: valid schedule of {}, makespan {}",
        schedule_path.display(),
        p.name,
        schedule.makespan
    );
    if preferences.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    check_alpha(alpha)?;
    if bound.is_some_and(|b| b < 1) {
        return Err(bad(format!(
            "--bound must be positive, got {}",
            bound.unwrap_or(0)
        )));
    }
    // Below the makespan's lower bound no plan exists: the bound is wrong, not the search.
    let lb = lower_bound(&p).value();
    if let Some((b, from)) = bound
        .map(|b| (b, "--bound".to_string()))
        .or_else(|| written_bound.map(|b| (b, format!("the bound in {}", schedule_path.display()))))
        .filter(|&(b, _)| b < lb)
    {
        return Err(bad(format!(
            "{from} ({b}) is below the makespan's lower bound {lb}: no schedule can keep it"
        )));
    }
    // The bound and the preference-free plan the satisfactions are measured against: the
    // bound given (flag, else the file's) with a preference-free plan within it, else solved.
    let (backend, _) = backend_for(solver.backend)?;
    let params = solver.params(Some(ctrl_c_token()));
    let spinner = output::spinner("solving the preference-free plan (the baseline)");
    let (baseline, source) = match (bound, written_bound) {
        (Some(b), _) => (
            Baseline::within(&p, backend.as_ref(), b, &params),
            "--bound".to_string(),
        ),
        (None, Some(b)) => (
            Baseline::within(&p, backend.as_ref(), b, &params),
            format!("the bound in {}", schedule_path.display()),
        ),
        (None, None) => {
            let b = prefsched_plan::solve_baseline(&p, backend.as_ref(), alpha, &params);
            let source = b.as_ref().map_or(String::new(), |b| {
                format!(
                    "⌊{alpha}·{}⌋, t_opt {}",
                    b.bound.t_opt, b.bound.t_opt_status
                )
            });
            (b, source)
        }
    };
    spinner.finish_and_clear();
    let baseline = match baseline {
        Err(PlanError::NoPlan { status }) => {
            eprintln!("error: no plan within the bound ({status})");
            return Ok(ExitCode::from(1));
        }
        other => other.context("solving the baseline")?,
    };
    let bound = baseline.bound.bound;
    outln!(
        "bound {bound} ({source}){}",
        if schedule.makespan > bound {
            "; this schedule is longer than the bound"
        } else {
            ""
        }
    );
    let probe = prefsched_plan::probe_params(&params);
    let spinner = output::spinner("measuring each preference's best within the bound");
    let compiled = prefsched_plan::CompileTerms::compile(
        &prefsched_prefs::Uncompiled::new(&preferences).weighted(prefs.weighting),
        &p,
        &baseline.context(backend.as_ref(), &probe),
    );
    spinner.finish_and_clear();
    let compiled = planned(compiled, "measuring the preferences")?;
    let echoes = prefs_cmd::echo_lines(&p, &preferences);
    // The same plan, the same percentages: a preference the file measured at this bound
    // (`solve --json`, a session's schedules) keeps the file's 100 % and 0 % values instead
    // of those of this run's own baseline and probes.
    let (compiled, reused) = match written_scales
        .as_ref()
        .filter(|_| written_bound == Some(bound))
    {
        Some(rows) => prefsched_prefs::report::reuse_scales(compiled, &echoes, rows),
        None => (compiled, 0),
    };
    if reused > 0 {
        outln!(
            "({reused} of {} preferences measured as in {})",
            preferences.len(),
            schedule_path.display()
        );
    }
    outln!("satisfaction ({}):", prefsched_prefs::report::PERCENT_MEANS);
    for line in prefs_cmd::satisfaction_lines(&p, &echoes, &compiled, &starts, prefs.details) {
        outln!("  {line}");
    }
    let spinner = output::spinner("re-solving without each preference");
    let whatif = prefsched_prefs::whatif::without_each(
        &p,
        backend.as_ref(),
        &compiled,
        &baseline.bound,
        &params,
        Some(&starts),
    );
    spinner.finish_and_clear();
    let whatif = planned(whatif, "re-solving without each preference")?;
    outln!("what each preference costs (best plan found without it, same bound):");
    let now = compiled.satisfaction(&starts);
    // Each preference by its sentence (its echo where it has none), as the session's `why`.
    let names = prefsched_prefs::whatif::names(&preferences, &echoes);
    for w in &whatif {
        outln!(
            "  {}",
            prefsched_prefs::whatif::describe_without(w, &names, &now, schedule.makespan)
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The result of a run of `plan`: preferences that do not compile for the run's bound are bad
/// input (exit 2); any other failure is the run's, under `what`.
pub(crate) fn planned<T>(r: Result<T, PlanError>, what: &'static str) -> Result<T> {
    match r {
        Err(PlanError::Terms(e)) => Err(bad(e.to_string())),
        // Numbers of the instance too large for the backend's integers: the input's doing.
        Err(PlanError::Cp(e @ CpError::Overflow { .. })) => Err(bad(format!(
            "{e}: use smaller time units, or --backend cpsat (64-bit)"
        ))),
        other => other.context(what),
    }
}

/// α must be a finite number ≥ 1.
pub(crate) fn check_alpha(alpha: f64) -> Result<()> {
    prefsched_plan::check_alpha(alpha).map_err(|e| bad(format!("--alpha {e}")))
}
