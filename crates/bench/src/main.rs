//! `prefsched-bench`: harnesses that reproduce the paper's measurements and write tables.
#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use prefsched_cp::{cpsat::CpSat, pumpkin::Pumpkin, Backend};
use prefsched_model::{load_problem, Problem};
use prefsched_plan::{diverse, DiverseConfig, Limit, NoTerms, RoundStart, TieBreak};

mod balance;
mod latent;
mod makespan;
mod people;
mod search;
mod selection;
mod table1;

#[derive(Parser)]
#[command(about = "Benchmarks of prefsched that write Markdown tables")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Prove the optimal makespan of every instance with each solver, beside the Python
    /// CP-SAT reference (`--python`): instance JSON folders/files and job-shop files
    /// (JSPLIB / OR-Library, Taillard).
    Makespan {
        /// Folders or files of instances (`.json`) and job-shop files (anything else).
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// Per-solve time limit in seconds.
        #[arg(long, default_value_t = 60.0)]
        time_limit: f64,
        /// Workers per solve (every solver, the reference included, gets as many).
        #[arg(long, default_value_t = 1)]
        workers: usize,
        /// Repetitions per solve; the median time is reported.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Our solvers, comma-separated: portfolio, cpsat, pumpkin; `cpsat:VARIANT` for a model
        /// variant (nostrategy, plain, plain-nostrategy: docs/makespan-benchmark.md);
        /// `portfolio:SPLIT` for the portfolio with that split (shared, over, overlap=SECONDS,
        /// head=SECONDS).
        #[arg(long, default_value = "cpsat,pumpkin")]
        solvers: String,
        /// The portfolio's split of the workers: default (a quarter second of overlap), shared,
        /// over, head, head=SECONDS, overlap, overlap=SECONDS.
        #[arg(long, default_value = "default")]
        split: String,
        /// A Python with ortools==9.15.6755: runs scripts/reference_makespan.py on each
        /// instance right after ours.
        #[arg(long)]
        python: Option<PathBuf>,
        /// Also write the table to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Table I of the paper: Algorithm 1 on every instance, metrics after rounds 1, 5 and 10.
    Table1 {
        /// Folder of instance JSON files.
        dir: PathBuf,
        /// Rounds.
        #[arg(long, default_value_t = 10)]
        k: usize,
        /// Seconds per round.
        #[arg(long, default_value_t = 2.0)]
        round_time: f64,
        /// Backends, comma-separated.
        #[arg(long, default_value = "cpsat,pumpkin")]
        backends: String,
        /// How rounds start: paper, hint-last or far-hint.
        #[arg(long, default_value = "far-hint")]
        start: RoundStart,
        /// Also write the table to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Algorithm 1 at the reference's settings (5 rounds × 2 s, α = 1.2, one worker) against
    /// data/reference-python-cpsat.md: round-best diversity, unique plans, empty rounds.
    Reference {
        /// Folder of instance JSON files.
        dir: PathBuf,
        /// The reference table.
        #[arg(long)]
        reference: PathBuf,
        /// Backend.
        #[arg(long, default_value = "cpsat")]
        backend: String,
        /// How rounds start (comma-separated to compare several).
        #[arg(long, default_value = "far-hint")]
        start: String,
        /// Tie-break stage: none (default) or max-min.
        #[arg(long, default_value = "none")]
        tie_break: String,
        /// Hill-climbing steps of the far hint per round.
        #[arg(long, default_value_t = 0)]
        climb_steps: usize,
        /// Rounds.
        #[arg(long, default_value_t = 5)]
        k: usize,
        /// Seconds per round.
        #[arg(long, default_value_t = 2.0)]
        round_time: f64,
        /// Also write the table to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Stage timings of selecting 20 plans (graphs, WL, PV-DBOW, linkage, choice), per thread
    /// count, with a determinism check across thread counts.
    Selection {
        /// Plans file (JSON, optionally .gz).
        plans: PathBuf,
        /// The instance the plans belong to.
        #[arg(long)]
        instance: PathBuf,
        /// Features of interest.
        #[arg(long, default_value = "assembly,low_stock,inspection")]
        features: String,
        /// Thread counts to time, comma-separated.
        #[arg(long, default_value = "1,2")]
        threads: String,
        /// Repetitions; the median is reported.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Also write the table to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Equal weights, scale-free vs raw: pairs of simple preferences (early / late / grouped per
    /// feature value) solved both ways and against a long reference solve.
    Balance {
        /// Instance files.
        instances: Vec<PathBuf>,
        /// Pairs per instance.
        #[arg(long, default_value_t = 8)]
        pairs: usize,
        /// Deterministic seconds per solve (one worker).
        #[arg(long, default_value_t = 5.0)]
        dtime: f64,
        /// Deterministic seconds of the reference solve.
        #[arg(long, default_value_t = 60.0)]
        reference_dtime: f64,
        /// Workers of the reference solve.
        #[arg(long, default_value_t = 2)]
        workers: usize,
        /// Also write the table to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write the schedule graphs of the first plans as JSON (labels, edges): the input of
    /// scripts/graph2vec_oracle.py.
    ExportGraphs {
        /// Plans file (JSON, optionally .gz).
        plans: PathBuf,
        /// The instance the plans belong to.
        #[arg(long)]
        instance: PathBuf,
        /// Features of interest.
        #[arg(long, default_value = "assembly,low_stock,inspection")]
        features: String,
        /// How many plans.
        #[arg(long, default_value_t = 200)]
        limit: usize,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
    /// The paper's case study: three rounds (none, P1 + P2, P1–P3 in force), each a
    /// deterministic diverse run and selections; coverage tables, scatter plots and Gantt charts.
    Casestudy {
        /// The case-study instance.
        instance: PathBuf,
        /// Rounds of Algorithm 1 per elicitation round.
        #[arg(long, default_value_t = 10)]
        k: usize,
        /// Deterministic seconds per round.
        #[arg(long, default_value_t = 1.0)]
        round_dtime: f64,
        /// Plans shown.
        #[arg(long, default_value_t = 20)]
        n: usize,
        /// Seeds of the random baseline.
        #[arg(long, default_value_t = 20)]
        random_seeds: u64,
        /// Linkage of `cluster`: ward, average, complete or single.
        #[arg(long, default_value = "ward")]
        linkage: String,
        /// Folder for the SVGs.
        #[arg(long, default_value = "docs/casestudy")]
        svg_dir: PathBuf,
        /// Folder caching each round's plans (the runs are deterministic).
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Also measure the variants of `cluster`.
        #[arg(long)]
        variants: bool,
        /// Also write the report to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Capture of the simple preferences not said yet by a round's plans (pool and shown),
    /// ours against the paper's method (docs/diverse.md).
    Latent {
        /// Instance files or folders of them.
        #[arg(default_values = ["data/case-study.json", "data/instances/t50-low-s1.json", "data/instances/t100-med-s2.json", "data/instances/t150-high-s3.json"])]
        instances: Vec<PathBuf>,
        /// Session seeds (one run of each arm per seed), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0,1")]
        seeds: Vec<u64>,
        /// Rounds of Algorithm 1.
        #[arg(long, default_value_t = 5)]
        k: usize,
        /// Deterministic seconds per diverse round (the demo's budget).
        #[arg(long, default_value_t = 0.5)]
        round_dtime: f64,
        /// Wall seconds per diverse round instead (Table I: 2).
        #[arg(long)]
        round_time: Option<f64>,
        /// Deterministic seconds of the seed solve.
        #[arg(long, default_value_t = 2.5)]
        seed_dtime: f64,
        /// Deterministic seconds of each preference's best-alone solve.
        #[arg(long, default_value_t = 2.0)]
        best_dtime: f64,
        /// Plans shown.
        #[arg(long, default_value_t = 20)]
        shown: usize,
        /// Deterministic seconds of each aimed solve in our arm (default: the session
        /// default).
        #[arg(long)]
        aim_dtime: Option<f64>,
        /// Also write the report to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Simulated people with hidden weighted preferences run real sessions (ours and the
    /// paper's method): they pick the shown plan of least hidden cost and say their costliest
    /// preference through the offline translator; regret per round against the optimum.
    People {
        #[command(flatten)]
        draw: Draw,
        /// Rounds of Algorithm 1 per session round.
        #[arg(long, default_value_t = 5)]
        k: usize,
        /// Deterministic seconds per diverse round (CP-SAT's deterministic time runs several
        /// wall seconds per unit on these models: 0.1 keeps the default run near 25 minutes on
        /// one core).
        #[arg(long, default_value_t = 0.1)]
        round_dtime: f64,
        /// Deterministic seconds of the seed solves.
        #[arg(long, default_value_t = 1.0)]
        seed_dtime: f64,
        /// Plans shown per round.
        #[arg(long, default_value_t = 20)]
        shown: usize,
        /// Deterministic seconds of each person's optimum solve.
        #[arg(long, default_value_t = 5.0)]
        optimum_dtime: f64,
        /// People run at once (each session has one solver worker).
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Latent directions aimed at per round in our arm (default: the session default; 0:
        /// no aimed solves, to measure what they add).
        #[arg(long)]
        aim: Option<usize>,
        /// Deterministic seconds of each aimed solve in our arm (default: the session
        /// default).
        #[arg(long)]
        aim_dtime: Option<f64>,
        /// Run only these people of each instance (repeatable; indices below `--people`, so
        /// person k is the same as in a full run): to look into one person's rounds.
        #[arg(long = "person")]
        persons: Vec<usize>,
        /// Also write the report to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// One plain solve, one from a warm start improved by group moves, and large-neighbourhood
    /// search, at the same deterministic budget, on the hidden objectives of the `people`
    /// bench's simulated people.
    Search {
        #[command(flatten)]
        draw: Draw,
        /// Deterministic budgets compared, comma-separated.
        #[arg(long, default_value = "0.25,1")]
        budgets: String,
        /// Deterministic seconds of the preference-free solve.
        #[arg(long, default_value_t = 1.0)]
        seed_dtime: f64,
        /// Also write the report to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The simulated people of `people` and `search`: where, how many, which draw.
#[derive(clap::Args, Debug)]
struct Draw {
    /// Instance files or folders of them (default: the case study and two small grid
    /// instances).
    #[arg(default_values = ["data/case-study.json", "data/instances/t50-low-s1.json", "data/instances/t50-med-s1.json"])]
    instances: Vec<PathBuf>,
    /// People per instance.
    #[arg(long, default_value_t = 8)]
    people: usize,
    /// Seed of the hidden preferences.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Makespan {
            paths,
            time_limit,
            workers,
            repeat,
            solvers,
            split,
            python,
            out,
        } => {
            let settings = makespan::Settings {
                time_limit,
                workers: workers.max(1),
                repeat: repeat.max(1),
                solvers: solvers.split(',').map(|x| x.trim().to_string()).collect(),
                split: makespan::parse_split(&split)?,
                python,
            };
            let table = makespan::table(&paths, &settings)?;
            emit(&table, out)
        }
        Command::Table1 {
            dir,
            k,
            round_time,
            backends,
            start,
            out,
        } => {
            let table = table1::table1(
                &instances(&dir)?,
                &parse_backends(&backends)?,
                start,
                Settings {
                    k,
                    round_time,
                    tie_break: TieBreak::None,
                    climb_steps: 0,
                },
            )?;
            emit(&table, out)
        }
        Command::Reference {
            dir,
            reference,
            backend,
            start,
            tie_break,
            climb_steps,
            k,
            round_time,
            out,
        } => {
            let tie = match tie_break.as_str() {
                "max-min" => TieBreak::MaxMin,
                "none" => TieBreak::None,
                other => bail!("unknown tie break {other:?}"),
            };
            let starts = start
                .split(',')
                .map(|s| s.trim().parse::<RoundStart>().map_err(anyhow::Error::msg))
                .collect::<Result<Vec<_>>>()?;
            let b = parse_backends(&backend)?
                .into_iter()
                .next()
                .context("one backend")?;
            let table = table1::versus_reference(
                &instances(&dir)?,
                &reference,
                b.as_ref(),
                &starts,
                Settings {
                    k,
                    round_time,
                    tie_break: tie,
                    climb_steps,
                },
            )?;
            emit(&table, out)
        }
        Command::Balance {
            instances,
            pairs,
            dtime,
            reference_dtime,
            workers,
            out,
        } => {
            let backend = CpSat::load()?;
            let mut table = String::from("## Equal weights: scale-free against raw\n\n");
            for path in &instances {
                let p = load_problem(path)?;
                table.push_str(&balance::balance_table(
                    &p.name,
                    &p,
                    &backend,
                    pairs,
                    dtime,
                    reference_dtime,
                    workers,
                )?);
            }
            emit(&table, out)
        }
        Command::Selection {
            plans,
            instance,
            features,
            threads,
            repeat,
            out,
        } => {
            let p = load_problem(&instance)?;
            let plans = selection::read_plans(&p, &plans)?;
            let threads = threads
                .split(',')
                .map(|t| t.trim().parse::<usize>().context("thread count"))
                .collect::<Result<Vec<_>>>()?;
            let features: Vec<String> = features.split(',').map(|f| f.trim().to_string()).collect();
            let table = selection::timing_table(&p, &plans, &features, &threads, repeat)?;
            emit(&table, out)
        }
        Command::ExportGraphs {
            plans,
            instance,
            features,
            limit,
            out,
        } => {
            let p = load_problem(&instance)?;
            let plans = selection::read_plans(&p, &plans)?;
            let features: Vec<String> = features.split(',').map(|f| f.trim().to_string()).collect();
            let labels = prefsched_select::node_labels(&p, &features)?;
            let graphs: Vec<serde_json::Value> = plans
                .iter()
                .take(limit)
                .map(|s| {
                    let g = prefsched_select::schedule_graph(&p, &labels, s);
                    let edges: Vec<[usize; 2]> = g
                        .succ
                        .iter()
                        .enumerate()
                        .flat_map(|(i, v)| v.iter().map(move |&j| [i, j]))
                        .collect();
                    serde_json::json!({"labels": g.labels, "edges": edges})
                })
                .collect();
            std::fs::write(&out, serde_json::json!({ "graphs": graphs }).to_string())
                .with_context(|| format!("writing {}", out.display()))?;
            Ok(())
        }
        Command::Casestudy {
            instance,
            k,
            round_dtime,
            n,
            random_seeds,
            linkage,
            svg_dir,
            cache,
            variants,
            out,
        } => {
            let p = load_problem(&instance)?;
            let backend = CpSat::load()?;
            let report = selection::case_study(
                &p,
                &backend,
                &selection::CaseStudy {
                    k,
                    round_dtime,
                    n,
                    random_seeds,
                    linkage: linkage.parse().map_err(anyhow::Error::msg)?,
                    cache,
                    variants,
                },
                &svg_dir,
            )?;
            emit(&report, out)
        }
        Command::Latent {
            instances: paths,
            seeds,
            k,
            round_dtime,
            round_time,
            seed_dtime,
            best_dtime,
            shown,
            aim_dtime,
            out,
        } => {
            let list = instance_list(&paths)?;
            let backend = CpSat::load()?;
            let round_limit = match round_time {
                Some(s) => Limit::Wall(Duration::from_secs_f64(s)),
                None => Limit::Deterministic(round_dtime),
            };
            let report = latent::latent(
                &list,
                &backend,
                &latent::LatentConfig {
                    seeds,
                    k,
                    round_limit,
                    seed_dtime,
                    best_dtime,
                    shown,
                    aim_dtime,
                },
            )?;
            emit(&report, out)
        }
        Command::People {
            draw:
                Draw {
                    instances: paths,
                    people,
                    seed,
                },
            k,
            round_dtime,
            seed_dtime,
            shown,
            optimum_dtime,
            jobs,
            aim,
            aim_dtime,
            persons,
            out,
        } => {
            let list = instance_list(&paths)?;
            let backend = CpSat::load()?;
            let report = people::people(
                &list,
                &backend,
                &people::PeopleConfig {
                    people,
                    seed,
                    k,
                    round_dtime,
                    seed_dtime,
                    shown,
                    optimum_dtime,
                    jobs,
                    aim,
                    aim_dtime,
                    persons,
                },
            )?;
            emit(&report, out)
        }
        Command::Search {
            draw:
                Draw {
                    instances: paths,
                    people,
                    seed,
                },
            budgets,
            seed_dtime,
            out,
        } => {
            let list = instance_list(&paths)?;
            let backend = CpSat::load()?;
            let budgets = budgets
                .split(',')
                .map(|b| b.trim().parse::<f64>().context("--budgets: a number"))
                .collect::<Result<Vec<_>>>()?;
            let table = search::search(
                &list,
                &backend,
                &search::SearchConfig {
                    people,
                    seed,
                    budgets,
                    seed_dtime,
                },
            )?;
            emit(&table, out)
        }
    }
}

fn emit(table: &str, out: Option<PathBuf>) -> Result<()> {
    print!("{table}");
    if let Some(out) = out {
        std::fs::write(&out, table).with_context(|| format!("writing {}", out.display()))?;
    }
    Ok(())
}

fn parse_backends(list: &str) -> Result<Vec<Box<dyn Backend>>> {
    list.split(',')
        .map(|b| -> Result<Box<dyn Backend>> {
            match b.trim() {
                "cpsat" => Ok(Box::new(CpSat::load()?)),
                "pumpkin" => Ok(Box::new(Pumpkin)),
                other => bail!("unknown backend {other:?}"),
            }
        })
        .collect()
}

/// Settings of a benchmark run of Algorithm 1 (the rest are the paper's defaults).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Settings {
    /// Rounds.
    pub k: usize,
    /// Wall seconds per round.
    pub round_time: f64,
    /// Tie-break stage.
    pub tie_break: TieBreak,
    /// Hill-climbing steps of the far hint.
    pub climb_steps: usize,
}

/// Algorithm 1 with the given settings and no preferences.
pub(crate) fn run_diverse(
    problem: &Problem,
    backend: &dyn Backend,
    start: RoundStart,
    s: Settings,
) -> Result<prefsched_plan::DiverseOutcome> {
    let config = DiverseConfig {
        k: s.k,
        round_limit: Limit::Wall(Duration::from_secs_f64(s.round_time)),
        start,
        tie_break: s.tie_break,
        climb_steps: s.climb_steps,
        ..DiverseConfig::default()
    };
    Ok(diverse(problem, backend, &config, &NoTerms, &mut |_| {})?)
}

/// The paper's method as session settings, from ours: raw weights, unhinted rounds, Ward
/// medoids, nothing carried, no aimed solves (the arm the benchmarks compare against).
pub(crate) fn paper_arm(ours: prefsched_session::Settings) -> prefsched_session::Settings {
    prefsched_session::Settings {
        weighting: prefsched_prefs::Weighting::Raw,
        start: RoundStart::Paper,
        method: prefsched_select::Method::Paper,
        carry: false,
        aim: 0,
        ..ours
    }
}

/// Instances from files and folders of them, named by file stem.
fn instance_list(paths: &[PathBuf]) -> Result<Vec<(String, Problem)>> {
    let mut list = Vec::new();
    for p in paths {
        if p.is_dir() {
            list.extend(instances(p)?);
        } else {
            let name = p.file_stem().unwrap_or_default().to_string_lossy();
            list.push((name.into_owned(), load_problem(p)?));
        }
    }
    Ok(list)
}

fn instances(dir: &Path) -> Result<Vec<(String, Problem)>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort_by_key(|p| natural_key(p));
    if files.is_empty() {
        bail!("no .json instances in {}", dir.display());
    }
    files
        .into_iter()
        .map(|f| Ok((stem(&f), load_problem(&f)?)))
        .collect()
}

/// A file's stem as text (its instance name).
pub(crate) fn stem(p: &Path) -> String {
    p.file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned()
}

/// Sort t50 before t100 before t150, then by name.
fn natural_key(p: &Path) -> (usize, String) {
    let name = p
        .file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let n = name
        .trim_start_matches(|c: char| !c.is_ascii_digit())
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|d| d.parse().ok())
        .unwrap_or(0);
    (n, name)
}
