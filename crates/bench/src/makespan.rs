//! `prefsched-bench makespan`: prove the optimal makespan of every instance (our JSON, or
//! job-shop files in the OR-Library / Taillard formats) with each solver, beside the Python
//! CP-SAT reference (`scripts/reference_makespan.py`, the paper's plain model) run on the same
//! instance right after ours, on the same cores: ratio per instance (times floored at 0.1 s),
//! geometric mean and worst ratio, and every makespan compared.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use prefsched_cp::cpsat::CpSat;
use prefsched_cp::portfolio::{Portfolio, Split};
use prefsched_cp::pumpkin::Pumpkin;
use prefsched_cp::{Backend, SolveParams};
use prefsched_model::{load_problem, parse_jobshop, parse_problem, JobShopFormat, Problem};
use prefsched_plan::{solve_makespan_variant, MakespanOptions, ModelVariant};

/// Times below this count as this much in ratios (a solve of 2 ms and one of 20 ms are both
/// "instant" to a person; the floor).
pub(crate) const FLOOR: f64 = 0.1;

/// One solve's outcome.
#[derive(Clone, Debug)]
pub(crate) struct Run {
    pub(crate) status: String,
    pub(crate) makespan: Option<i64>,
    pub(crate) seconds: f64,
}

impl Run {
    fn proven(&self) -> bool {
        self.status == "optimal"
    }
}

/// The settings of a makespan benchmark.
pub(crate) struct Settings {
    pub(crate) time_limit: f64,
    pub(crate) workers: usize,
    pub(crate) repeat: usize,
    /// Our solvers: portfolio, cpsat, pumpkin (in the order given).
    pub(crate) solvers: Vec<String>,
    /// How the portfolio splits the workers: default (overlap of a quarter second), shared,
    /// head, head=SECONDS, over, overlap, overlap=SECONDS.
    pub(crate) split: Split,
    /// A Python with ortools 9.15.6755: runs the reference after each instance.
    pub(crate) python: Option<PathBuf>,
}

/// The portfolio's split from its name.
pub(crate) fn parse_split(s: &str) -> Result<Split> {
    Ok(match s {
        "default" => Split::DEFAULT,
        "shared" => Split::Shared,
        "overlap" => Split::Overlap(prefsched_cp::portfolio::OVERLAP),
        "head" => Split::HEAD,
        "over" | "oversubscribed" => Split::Oversubscribed,
        _ => {
            let seconds = |prefix: &str| match s.strip_prefix(prefix).map(str::parse::<f64>) {
                Some(Ok(x)) if x.is_finite() && x >= 0.0 => Some(Duration::from_secs_f64(x)),
                _ => None,
            };
            if let Some(d) = seconds("head=") {
                Split::HeadStart(d)
            } else if let Some(d) = seconds("overlap=") {
                Split::Overlap(d)
            } else {
                bail!(
                    "unknown split {s:?}: default, shared, over, head, head=SECONDS, overlap or \
                     overlap=SECONDS"
                )
            }
        }
    })
}

/// Every instance under the paths given: `.json` instances, and job-shop files (any other
/// file), each as (name, problem, JSON text for the reference).
fn instances(paths: &[PathBuf]) -> Result<Vec<(String, Problem, String)>> {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut here: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("reading {}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && !f.ends_with("optima.json") && !f.ends_with("README.md"))
                .collect();
            here.sort_by_key(|f| {
                let stem = crate::stem(f);
                let grid =
                    stem.starts_with('t') && stem[1..].starts_with(|c: char| c.is_ascii_digit());
                (
                    grid,
                    if grid {
                        crate::natural_key(f)
                    } else {
                        (0, stem)
                    },
                )
            });
            files.extend(here);
        } else {
            files.push(p.clone());
        }
    }
    files
        .into_iter()
        .map(|f| {
            let name = crate::stem(&f);
            let label = f.display().to_string();
            if f.extension().is_some_and(|x| x == "json") {
                let text = std::fs::read_to_string(&f)?;
                Ok((name, load_problem(&f)?, text))
            } else {
                let text = std::fs::read_to_string(&f)?;
                let shop = parse_jobshop(&text, &label, JobShopFormat::Auto)?;
                let json = shop.to_instance_json(&name).to_string();
                let problem = parse_problem(&json, &label)?;
                Ok((name, problem, json))
            }
        })
        .collect()
}

fn ours(
    problem: &Problem,
    backend: &dyn Backend,
    params: &SolveParams,
    variant: ModelVariant,
    repeat: usize,
) -> Result<Run> {
    let opts = MakespanOptions {
        params: params.clone(),
        makespan_bound: None,
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeat {
        let out = solve_makespan_variant(problem, backend, &opts, variant)?;
        times.push(out.seconds);
        last = Some(out);
    }
    let out = last.context("repeat ≥ 1")?;
    Ok(Run {
        status: out.status.as_str().to_string(),
        makespan: out.schedule.map(|s| s.makespan),
        seconds: median(times),
    })
}

/// The Python reference on one instance (its JSON text on the script's standard input).
fn reference(python: &Path, json: &str, s: &Settings) -> Result<Run> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/reference_makespan.py");
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..s.repeat {
        let mut child = Command::new(python)
            .arg(&script)
            .args(["--one", "-"])
            .args(["--workers", &s.workers.to_string()])
            .args(["--time-limit", &s.time_limit.to_string()])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("running {}", python.display()))?;
        if let Some(mut stdin) = child.stdin.take() {
            stdin.write_all(json.as_bytes())?;
        }
        let out = child.wait_with_output()?;
        if !out.status.success() {
            bail!(
                "the Python reference failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).with_context(|| {
            format!(
                "the Python reference said: {}",
                String::from_utf8_lossy(&out.stdout)
            )
        })?;
        times.push(v["seconds"].as_f64().unwrap_or(f64::NAN));
        last = Some(v);
    }
    let v = last.context("repeat ≥ 1")?;
    Ok(Run {
        status: v["status"].as_str().unwrap_or("?").to_lowercase(),
        makespan: v["makespan"].as_i64(),
        seconds: median(times),
    })
}

/// The median of the times of repeated runs (the upper one of an even count).
fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn geomean(xs: &[f64]) -> f64 {
    (xs.iter().map(|x| x.max(1e-6).ln()).sum::<f64>() / xs.len().max(1) as f64).exp()
}

fn floored_ratio(a: f64, b: f64) -> f64 {
    a.max(FLOOR) / b.max(FLOOR)
}

/// The benchmark table (Markdown) over `paths`.
pub(crate) fn table(paths: &[PathBuf], s: &Settings) -> Result<String> {
    let cpsat = CpSat::load()?;
    let mut solvers: Vec<(String, Box<dyn Backend>, ModelVariant)> = Vec::new();
    for name in &s.solvers {
        let (backend, variant) = name.split_once(':').unwrap_or((name, ""));
        // `portfolio:SPLIT` (shared, over, overlap=SECONDS, head=SECONDS, …) races with that
        // split, so that splits compare in one run on the same machine.
        let (split, variant) = match (backend, parse_split(variant)) {
            ("portfolio", Ok(split)) => (split, ""),
            _ => (s.split, variant),
        };
        let b: Box<dyn Backend> = match backend {
            "portfolio" => Box::new(Portfolio::with_split(cpsat.clone(), split)),
            "cpsat" => Box::new(cpsat.clone()),
            "pumpkin" => Box::new(Pumpkin),
            other => bail!("unknown solver {other:?}: portfolio, cpsat or pumpkin"),
        };
        let variant = match variant {
            "" => ModelVariant::OURS,
            "nostrategy" => ModelVariant {
                start_strategy: false,
                ..ModelVariant::OURS
            },
            "plain" => ModelVariant {
                tightened: false,
                ..ModelVariant::OURS
            },
            "plain-nostrategy" => ModelVariant {
                tightened: false,
                start_strategy: false,
            },
            other => {
                bail!("unknown model variant {other:?}: nostrategy, plain or plain-nostrategy")
            }
        };
        solvers.push((name.clone(), b, variant));
    }
    let params = SolveParams {
        time_limit: Some(Duration::from_secs_f64(s.time_limit)),
        workers: s.workers,
        ..SolveParams::default()
    };
    let mut names: Vec<String> = solvers.iter().map(|(n, _, _)| n.clone()).collect();
    if s.python.is_some() {
        names.push("python".into());
    }
    let mut t = String::new();
    write!(t, "| instance | n | lower bound |")?;
    for n in &names {
        write!(t, " {n} | {n} s |")?;
    }
    if s.python.is_some() {
        for n in &names[..names.len() - 1] {
            write!(t, " {n}/python |")?;
        }
    }
    writeln!(t)?;
    writeln!(
        t,
        "|{}",
        "---|".repeat(
            3 + 2 * names.len()
                + if s.python.is_some() {
                    names.len() - 1
                } else {
                    0
                }
        )
    )?;
    let mut runs_all: Vec<Vec<Run>> = Vec::new();
    let insts = instances(paths)?;
    for (name, p, json) in &insts {
        let mut runs = Vec::new();
        for (_, b, variant) in &solvers {
            runs.push(ours(p, b.as_ref(), &params, *variant, s.repeat)?);
        }
        if let Some(py) = &s.python {
            runs.push(reference(py, json, s)?);
        }
        let proven: Vec<i64> = runs
            .iter()
            .filter(|r| r.proven())
            .filter_map(|r| r.makespan)
            .collect();
        if proven.windows(2).any(|w| w[0] != w[1]) {
            bail!("{name}: the solvers disagree on the optimum: {proven:?}");
        }
        write!(
            t,
            "| {name} | {} | {} |",
            p.tasks.len(),
            prefsched_model::lower_bound(p).value()
        )?;
        for r in &runs {
            write!(
                t,
                " {} {} | {:.3} |",
                r.status,
                r.makespan.map_or("-".into(), |m| m.to_string()),
                r.seconds
            )?;
        }
        if s.python.is_some() {
            let py = &runs[runs.len() - 1];
            for r in &runs[..runs.len() - 1] {
                write!(t, " {:.2} |", floored_ratio(r.seconds, py.seconds))?;
            }
        }
        writeln!(t)?;
        eprintln!(
            "{name}: {}",
            names
                .iter()
                .zip(&runs)
                .map(|(n, r)| format!("{n} {} {:?} {:.3}s", r.status, r.makespan, r.seconds))
                .collect::<Vec<_>>()
                .join(", ")
        );
        runs_all.push(runs);
    }
    writeln!(t)?;
    for (k, n) in names.iter().enumerate() {
        let times: Vec<f64> = runs_all.iter().map(|r| r[k].seconds).collect();
        let proven = runs_all.iter().filter(|r| r[k].proven()).count();
        write!(
            t,
            "- {n}: proven {proven}/{}, geometric-mean seconds {:.4} (floored at {FLOOR} s: {:.4})",
            insts.len(),
            geomean(&times),
            geomean(&times.iter().map(|x| x.max(FLOOR)).collect::<Vec<_>>())
        )?;
        if s.python.is_some() && k + 1 < names.len() {
            let py = names.len() - 1;
            let ratios: Vec<f64> = runs_all
                .iter()
                .map(|r| floored_ratio(r[k].seconds, r[py].seconds))
                .collect();
            let (worst, at) = ratios
                .iter()
                .zip(&insts)
                .fold((0.0f64, ""), |(w, at), (&x, i)| {
                    if x > w {
                        (x, i.0.as_str())
                    } else {
                        (w, at)
                    }
                });
            let slower = ratios.iter().filter(|&&x| x > 1.0).count();
            let worse = runs_all
                .iter()
                .filter(|r| match (r[k].makespan, r[py].makespan) {
                    (Some(a), Some(b)) => a > b,
                    (None, Some(_)) => true,
                    _ => false,
                })
                .count();
            write!(
                t,
                "; against python: geometric-mean ratio {:.2}, worst {worst:.2} ({at}), slower on {slower}, worse makespan on {worse}",
                geomean(&ratios)
            )?;
        }
        writeln!(t)?;
    }
    writeln!(
        t,
        "\n{} worker(s), time limit {} s, median of {} run(s), machine with {} cores; the portfolio's split: {:?}.",
        s.workers,
        s.time_limit,
        s.repeat,
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        s.split,
    )?;
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_names_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_split("default").unwrap(), Split::DEFAULT);
        assert_eq!(parse_split("shared").unwrap(), Split::Shared);
        assert_eq!(parse_split("over").unwrap(), Split::Oversubscribed);
        assert_eq!(
            parse_split("overlap=0.5").unwrap(),
            Split::Overlap(Duration::from_millis(500))
        );
        assert_eq!(
            parse_split("head=2").unwrap(),
            Split::HeadStart(Duration::from_secs(2))
        );
        for bad in ["", "overlap=-1", "head=x", "overlap=inf", "nostrategy"] {
            assert!(parse_split(bad).is_err(), "{bad:?} accepted");
        }
    }
}
